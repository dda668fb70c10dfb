"""Full-system contact: three models of one vehicle — the paper's planar x–θ, the planar
x–z–θ with vertical balance (the default), and the 3-D whole body from the URDF.

Modules (one concept each):

- :mod:`.causes`: :class:`Cause` — typed codes for why a run or map point is infeasible.
- :mod:`.cases`: :class:`InitialState`, the paper's :data:`CASE_A` / :data:`CASE_B`.
- :mod:`.integrate`: the one RK4 step every model uses.
- :mod:`.settling`: settling times a long-enough horizon confirms.
- :mod:`.planar_xz`: the x–z–θ plant and its cascade (θ the intermediate input).
- :mod:`.planar_loop`: the one batch loop of both planar models (the model a parameter).
- :mod:`.summary`: :class:`SimulationResult` of a planar run.
- 3-D: :mod:`.rotors` (layout, allocation, motor lag), :mod:`.wholebody` (Pinocchio free
  flyer), :mod:`.contact3d` (wall, spring in series, elasto-plastic Coulomb friction),
  :mod:`.plant3d` (right-hand side with servos), :mod:`.control3d` (position -> attitude
  -> allocation), :mod:`.equilibrium3d` (static contact equilibrium by RNEA),
  :mod:`.precheck3d` (what that equilibrium rules out before a run), :mod:`.scenario`
  (:func:`run_scenario`: hover -> approach -> touch -> press -> hold -> retract),
  :mod:`.scenario_result` (its typed summary), :mod:`.keyframes` (the vehicle and arm
  drawn from the URDF).

- :mod:`.params`: :func:`planar_params` — M, I_yy, l_H, d_H, lever arms and limits of the
  planar model, read from the Robot at the contact configuration (tool axis horizontal
  for a design, neutral or ``--config`` for a URDF).
- :mod:`.statics`: :func:`solve_statics` — the paper's free-body equilibrium in contact.
- :mod:`.plant`: Eq. 1 with the compliant end-effector against a wall (physical sign of
  the contact moment; see the module docstring).
- :mod:`.control`: the paper's IO-linearisation + PD (Eqs. 3–5) and a force-feedback
  variant; documented default :class:`Gains`.
- :mod:`.simulate`: :func:`simulate` (``model`` 'xz' or 'paper') / :func:`run_batch` —
  fixed-step RK4 with a discrete controller (zero-order hold), saturation and rate
  limits, vectorised over states.
- :mod:`.sweep`: :func:`run_sweep` — the touch-down feasibility map.
- :mod:`.transition`: :func:`simulate_transition` — free flight -> contact with a
  Schmitt trigger on a noisy, seeded force signal and the pose condition.
- :mod:`.figures`: paper-style figures (PNG bytes) and CSV text.

Modelling decisions the paper leaves open are stated where they are made: the wall is
placed so that the measured force equals the trigger force at the initial state (the
contact controller starts when the trigger fires); the paper's case A needs a soft,
long-travel compliant mechanism (about 50 N/m, 0.15 m travel, 1 N·s/m): the paper's
x0 = −0.1 m -> x_d = 0 moves the tool 0.125 m into the wall while the force goes from the
2.5 N trigger to 8.5 N.
"""

from amdesign.fullsystem.causes import Cause
from amdesign.fullsystem.control import Gains
from amdesign.fullsystem.params import PlanarParams, planar_params
from amdesign.fullsystem.scenario import Scenario, Scenario3DResult, run_scenario
from amdesign.fullsystem.simulate import CASE_A, CASE_B, InitialState, SimulationResult, simulate
from amdesign.fullsystem.statics import StaticsResult, solve_statics
from amdesign.fullsystem.sweep import SweepResult, run_sweep
from amdesign.fullsystem.transition import TransitionResult, simulate_transition

__all__ = [
    "CASE_A",
    "CASE_B",
    "Cause",
    "Scenario",
    "Scenario3DResult",
    "run_scenario",
    "Gains",
    "InitialState",
    "PlanarParams",
    "SimulationResult",
    "StaticsResult",
    "SweepResult",
    "TransitionResult",
    "planar_params",
    "run_sweep",
    "simulate",
    "simulate_transition",
    "solve_statics",
]
