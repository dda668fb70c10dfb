"""What the physics of a 3-D contact task rules out before any simulation runs.

The scenario (:mod:`.scenario`) and the touch-down runs ask these questions at the desired
normal force F_d, on the static contact equilibrium with the arm where its servos hold it
(:func:`.equilibrium.deflected_equilibrium`, converged to its stated tolerance or reported
as not converged) and the task's friction stated as the planar equilibrium states it (μ F_d
downward in the wall plane, :mod:`amdesign.equilibrium`), and list every "no" as a typed
cause (:class:`.causes.Cause`) next to whatever the run then does — so that a run that
fails shows why, not a numerical blow-up:

- ``wall_unreachable``: the contact configuration is not in the application space (the
  tool cannot face the wall ahead of the propeller tips with the clearance);
- ``force_below_preload``: F_d is below the tool spring's preload, the least force any
  contact makes;
- ``thrust_below_zero`` / ``thrust_above_limit``: a rotor would have to pull, or push past
  its limit, to hold the equilibrium (the rotors cannot make its pitching moment);
- ``servo_torque``: a servo would need more than its peak rating, g(q) − Jᵀf
  (:func:`.servos.servo_peak_limits`; the safety factor is the verdict's, not physics).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from amdesign.formatting import number
from amdesign.fullsystem.causes import Cause
from amdesign.fullsystem.wholebody.contact import WALL_NORMAL
from amdesign.fullsystem.wholebody.equilibrium import Equilibrium3D, deflected_equilibrium
from amdesign.fullsystem.wholebody.freeflyer import WholeBody
from amdesign.fullsystem.wholebody.rotors import RotorSet
from amdesign.results import dataclass_dict


@dataclass(frozen=True)
class StaticCheck:
    """The static verdict at the desired force: causes (JSON codes), the equilibrium (with
    its convergence), and — when the rotors or servos rule the force out — the largest
    normal force they hold at that pose at rest with the same friction (N, to 1 % by
    bisection, which takes the limits to be crossed once between 0 and the desired force;
    None when the desired force is held or not even 1 % of it)."""

    causes: list
    equilibrium: Equilibrium3D
    in_application_space: bool
    holdable_force_N: float | None = None
    details: dict | None = None
    """Per cause code, what broke the limit at rest (``value``, ``limit``, ``unit``,
    ``where``), for :func:`amdesign.fullsystem.causes.sentence`."""

    def to_dict(self) -> dict:
        return dataclass_dict(self)


HOLD_LIMITS = (Cause.THRUST_BELOW_ZERO, Cause.THRUST_ABOVE_LIMIT, Cause.SERVO_TORQUE)
"""The causes at rest that limit the force held: the flags :func:`static_check` bisects on
(its ``limits``); the wall out of reach and a force below the spring's preload do not."""


def static_check(wb: WholeBody, rotors: RotorSet, q_contact, force_N: float,
                 friction_coefficient: float, servo_stiffness, servo_limit_Nm,
                 preload_N: float, in_application_space: bool, normal=WALL_NORMAL
                 ) -> StaticCheck:
    """The causes above for pressing ``force_N`` (N) at ``q_contact`` (rad) with friction
    ``friction_coefficient`` · F downward (servo limits: the peak ratings, N·m)."""
    limit = np.asarray(servo_limit_Nm, dtype=float)

    def limits(F: float):
        eq = deflected_equilibrium(wb, rotors, q_contact, F, friction_coefficient,
                                   servo_stiffness, normal)
        T = np.asarray(eq.rotor_thrusts_N, dtype=float)
        tau = np.abs(np.asarray(eq.servo_torques_Nm, dtype=float))
        return eq, {Cause.THRUST_BELOW_ZERO: bool(np.any(T < 0.0)),
                    Cause.THRUST_ABOVE_LIMIT: bool(np.any(T > rotors.thrust_limit_N)),
                    Cause.SERVO_TORQUE: bool(tau.size and np.any(tau > limit))}

    eq, flags = limits(force_N)
    holdable = None
    if any(flags.values()):
        lo, hi = 0.0, force_N  # bisection: the largest held force, to 1 % of force_N
        while hi - lo > 0.01 * force_N:
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if not any(limits(mid)[1].values()) else (lo, mid)
        holdable = lo if lo > 0.0 else None
    flags[Cause.WALL_UNREACHABLE] = not in_application_space
    flags[Cause.FORCE_BELOW_PRELOAD] = force_N < preload_N
    causes = [str(c) for c in Cause if flags.get(c, False)]
    return StaticCheck(causes=causes, equilibrium=eq,
                       in_application_space=bool(in_application_space),
                       holdable_force_N=holdable,
                       details=_details(causes, eq, rotors.thrust_limit_N, limit, force_N,
                                        preload_N, friction_coefficient))


def _details(causes, eq: Equilibrium3D, thrust_limit: float, servo_limit, force_N: float,
             preload_N: float, friction_coefficient: float = 0.0) -> dict:
    """What broke each static cause's limit (:attr:`StaticCheck.details`), at the state
    it was checked in: pressing ``force_N`` with the friction μ F downward (the worst
    case of the sizing; a run's hold carries only the friction it needs)."""
    T = np.asarray(eq.rotor_thrusts_N, dtype=float)
    friction = friction_coefficient * force_N
    at = f"at rest pressing {force_N:g} N" + (
        f" with {number(friction)} N of friction downward" if friction > 0.0 else "")
    out: dict = {}
    if str(Cause.THRUST_ABOVE_LIMIT) in causes:
        i = int(np.argmax(T))
        out[str(Cause.THRUST_ABOVE_LIMIT)] = {"value": float(T[i]), "limit": thrust_limit,
                                              "unit": "N", "where": f"rotor {i + 1} {at}"}
    if str(Cause.THRUST_BELOW_ZERO) in causes:
        i = int(np.argmin(T))
        out[str(Cause.THRUST_BELOW_ZERO)] = {"value": float(T[i]), "limit": 0.0, "unit": "N",
                                             "where": f"rotor {i + 1} {at}"}
    if str(Cause.SERVO_TORQUE) in causes:
        tau = np.abs(np.asarray(eq.servo_torques_Nm, dtype=float))
        j = int(np.argmax(tau / servo_limit))
        out[str(Cause.SERVO_TORQUE)] = {"value": float(tau[j]),
                                        "limit": float(servo_limit[j]), "unit": "N·m",
                                        "where": f"joint {j + 1} {at}"}
    if str(Cause.FORCE_BELOW_PRELOAD) in causes:
        out[str(Cause.FORCE_BELOW_PRELOAD)] = {"value": force_N, "limit": preload_N,
                                               "unit": "N"}
    return out
