"""Full-system contact: three models of one vehicle — the paper's planar x–θ, the planar
x–z–θ with vertical balance (the default), and the 3-D whole body from the URDF.

Two model families, each in its own package, over a few shared pieces:

- :mod:`.planar`: the paper's x–θ model and the x–z–θ model with vertical balance —
  parameters from the Robot, statics, plant, controllers, simulation, the touch-down
  feasibility map, the free-flight-to-contact transition and their figures.
- :mod:`.wholebody`: the 3-D whole body from the URDF — rotors, the Pinocchio free flyer,
  the wall contact, plant, controller, static equilibrium and pre-check, the scenario
  (hover -> approach -> press -> hold -> retract), the touch-down runs, key frames.
- shared: :mod:`.causes` (typed codes of why a run is infeasible), :mod:`.cases` (the
  paper's touch-down states), :mod:`.integrate` (the one RK4 step), :mod:`.settling`
  (settling times), :mod:`.spring` (the end stop), :mod:`.plotting` (PNG and CSV helpers).

Modelling decisions the paper leaves open are stated where they are made: the wall is
placed so that the measured force equals the trigger force at the initial state (the
contact controller starts when the trigger fires); the paper's case A needs a soft,
long-travel compliant mechanism (about 50 N/m, 0.15 m travel, 1 N·s/m): the paper's
x0 = −0.1 m -> x_d = 0 moves the tool 0.125 m into the wall while the force goes from the
2.5 N trigger to 8.5 N.
"""

from amdesign._lazy import lazy_dir, lazy_getattr

_LAZY = {
    "CASE_A": "amdesign.fullsystem.cases",
    "CASE_B": "amdesign.fullsystem.cases",
    "InitialState": "amdesign.fullsystem.cases",
    "Cause": "amdesign.fullsystem.causes",
    "Gains": "amdesign.fullsystem.planar.control",
    "PlanarParams": "amdesign.fullsystem.planar.params",
    "planar_params": "amdesign.fullsystem.planar.params",
    "SimulationResult": "amdesign.fullsystem.planar.summary",
    "simulate": "amdesign.fullsystem.planar.simulate",
    "SweepResult": "amdesign.fullsystem.planar.sweep",
    "run_sweep": "amdesign.fullsystem.planar.sweep",
    "TransitionResult": "amdesign.fullsystem.planar.transition",
    "simulate_transition": "amdesign.fullsystem.planar.transition",
    "free_flight_to_contact": "amdesign.fullsystem.planar.transition",
    "gentlest_approach": "amdesign.fullsystem.wholebody.approach",
    "run_envelope": "amdesign.fullsystem.wholebody.envelope",
    "servo_peak_limits": "amdesign.fullsystem.wholebody.servos",
    "Scenario": "amdesign.fullsystem.wholebody.scenario",
    "Scenario3DResult": "amdesign.fullsystem.wholebody.scenario_result",
    "run_scenario": "amdesign.fullsystem.wholebody.scenario",
    "run_touchdown": "amdesign.fullsystem.wholebody.touchdown",
}
__getattr__ = lazy_getattr(__name__, _LAZY)
__dir__ = lazy_dir(globals(), _LAZY)
__all__ = list(_LAZY)
