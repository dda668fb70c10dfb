"""What the physics of a 3-D contact task rules out before any simulation runs.

The scenario (:mod:`.scenario`) asks these questions at the desired normal force F_d, on
the static contact equilibrium with the arm where its servos hold it
(:func:`.equilibrium3d.deflected_equilibrium`), and lists every "no" as a typed cause
(:class:`.causes.Cause`) next to whatever the run then does — so that a run that fails
shows why, not a numerical blow-up:

- ``wall_unreachable``: the contact configuration is not in the application space (the
  tool cannot face the wall ahead of the propeller tips with the clearance; the scenario
  then still runs with the tool as if it could, the rotors passing through the wall);
- ``force_below_preload``: F_d is below the tool spring's preload, the least force any
  contact makes;
- ``thrust_below_zero`` / ``thrust_above_limit``: a rotor would have to pull, or push past
  its limit, to hold the equilibrium (the rotors cannot make its pitching moment);
- ``servo_torque``: a servo would need more than its rated torque, g(q) − Jᵀf.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from amdesign.fullsystem.causes import Cause
from amdesign.fullsystem.equilibrium3d import Equilibrium3D, deflected_equilibrium
from amdesign.fullsystem.rotors import RotorSet
from amdesign.fullsystem.wholebody import WholeBody
from amdesign.results import dataclass_dict


@dataclass(frozen=True)
class StaticCheck:
    """The static verdict at the desired force: causes (JSON codes) and the equilibrium."""

    causes: list
    equilibrium: Equilibrium3D
    in_application_space: bool

    def to_dict(self) -> dict:
        return dataclass_dict(self)


def static_check(wb: WholeBody, rotors: RotorSet, q_contact, force_N: float,
                 servo_stiffness, servo_limit_Nm, preload_N: float,
                 in_application_space: bool, normal=(1.0, 0.0, 0.0)) -> StaticCheck:
    """The causes above for pressing ``force_N`` (N) at ``q_contact`` (rad)."""
    eq, _ = deflected_equilibrium(wb, rotors, q_contact, force_N, servo_stiffness, normal)
    T = np.asarray(eq.rotor_thrusts_N, dtype=float)
    tau = np.abs(np.asarray(eq.servo_torques_Nm, dtype=float))
    limit = np.asarray(servo_limit_Nm, dtype=float)
    flags = {
        Cause.WALL_UNREACHABLE: not in_application_space,
        Cause.FORCE_BELOW_PRELOAD: force_N < preload_N,
        Cause.THRUST_BELOW_ZERO: bool(np.any(T < 0.0)),
        Cause.THRUST_ABOVE_LIMIT: bool(np.any(T > rotors.thrust_limit_N)),
        Cause.SERVO_TORQUE: bool(tau.size and np.any(tau > limit)),
    }
    return StaticCheck(causes=[str(c) for c in Cause if flags.get(c, False)], equilibrium=eq,
                       in_application_space=bool(in_application_space))
