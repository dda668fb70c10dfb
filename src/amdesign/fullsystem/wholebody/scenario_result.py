"""The result of a 3-D contact run (:mod:`.scenario`, :mod:`.touchdown`): its summary from a
run's record.

Every torque, thrust and force a summary names is one the plant applied (the servo torque
after saturation at the peak rating, the rotor thrust after saturation and the motor lag),
and the demand beside it says what the controller asked for — the demand is what decides
the thrust and servo causes. Peaks and RMS come from the recorded series (the control
instants), so the tables and the figures drawn from the series show the same numbers.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from amdesign.fullsystem.causes import (
    ENERGY_RESIDUAL_LIMIT,
    FORCE_TOLERANCE,
    SLIP_TOLERANCE_M,
    Cause,
    cause_list,
)
from amdesign.fullsystem.wholebody.plant import ENERGY_FLOWS
from amdesign.fullsystem.wholebody.scenario_run import series_of
from amdesign.fullsystem.wholebody.servos import torque_statistics
from amdesign.results import WithSeries

STEADY_WINDOW_S = 1.0
"""The steady values (pitch, thrusts, servo torques) average the last second of the hold:
about one period of the slowest contact mode (5.5 rad/s, lightly damped)."""
STORED = ("kinetic_J", "potential_J", "tool_spring_and_pad_J", "joint_stops_J",
          "collision_springs_J")
"""The stored energies of a run's series, J."""

__all__ = ["FORCE_TOLERANCE", "STEADY_WINDOW_S", "Scenario3DResult", "energy_balance",
           "summarise"]


@dataclass(frozen=True)
class Scenario3DResult(WithSeries):
    """Summary of a 3-D run (SI) and its series (``series``: t, phase index, p, rpy,
    q0 … (the Pinocchio configuration), rotor thrusts T1… (applied) and T1_demand…, normal
    and tangential force, servo torques tau1… (applied) and tau1_demand…, height error
    (body in free flight, tool tip in contact), slipping (0/1), power, the energies).

    Thrusts (N) and servo torques (N·m): ``*_applied_*`` and ``servo_torque_peak_Nm`` /
    ``servo_torque_rms_Nm`` are what the plant applied; ``*_demand_*`` what the controller
    asked for. ``servo_peak_rating_Nm`` is each servo's peak rating, where it saturates.
    ``height_error_min_m`` / ``height_error_max_m``: the lowest and highest height against
    the reference (a drop below −``altitude_tolerance_m`` is altitude loss, a climb above
    it altitude error). ``slip_distance_m``: how far the tool slid along the wall while
    pressing (against ``slip_tolerance_m``). ``collisions``: each body other than the tool
    that reached the wall (body, link, first time s, deepest m, largest force N).
    ``cause_details``: per cause code, the first instant it held and what broke the limit.
    ``energy_balance``: the mechanical energy budget (:func:`energy_balance`);
    ``rotor_induced_energy_J``: the ideal (momentum-theory) induced energy of the rotors'
    airflow over the run — the aerodynamic lower bound on what the battery supplies, not
    a term of the mechanical budget."""

    robot: str
    rotor_source: str
    rotor_count: int
    rotor_thrust_demand_max_N: float
    rotor_thrust_demand_min_N: float
    rotor_thrust_applied_max_N: float
    rotor_thrust_applied_min_N: float
    rotor_thrust_limit_N: float
    final_normal_force_N: float
    desired_force_N: float
    friction_coefficient: float
    max_tangential_force_N: float
    servo_torque_peak_Nm: list
    servo_torque_rms_Nm: list
    servo_torque_demand_peak_Nm: list
    servo_peak_rating_Nm: list
    servo_saturation_time_s: list
    """Per joint, the first control instant (s) at which its demand passed its peak rating
    (the servo saturated), or None when it never did."""
    slip: bool
    slip_distance_m: float
    slip_tolerance_m: float
    touch_slip_distance_m: float
    """How far the tool slid from its first touch to the trigger, m (the pad skids while
    the vehicle pitches in against the preload step; reported, not a cause: the ``slip``
    cause is sliding in the press or the hold)."""
    collisions: list
    min_body_clearance_m: float
    """The smallest distance of a body other than the tool to the wall over the run (at
    the control instants), m; negative: a body was in the wall."""
    max_elastic_force_N: float
    """The tool spring's largest elastic force (preload + k_s δ, its end stop beyond the
    travel) over the run, every step, N: past preload + k · travel the spring bottomed."""
    static_causes: list
    """Causes the static equilibrium at the desired force shows before the run
    (:mod:`.precheck`; also in ``causes``)."""
    static_equilibrium: dict | None
    static_holdable_force_N: float | None
    """The largest force the rotors and servos hold at rest at the contact pose when the
    desired one is ruled out (N, to 1 %; :class:`.precheck.StaticCheck`), else None."""
    touch_time_s: float | None
    max_position_error_m: float
    max_attitude_error_rad: float
    height_error_min_m: float
    height_error_max_m: float
    altitude_tolerance_m: float
    max_com_height_change_m: float
    """Largest |z_CoM − z_CoM(first contact sample)| over the contact phases, m (the planar
    x–z–θ model's altitude error; pitching about a held tool moves the CoM by design)."""
    max_pitch_rate_rad_per_s: float
    pitch_rate_limit_rad_per_s: float
    steady_pitch_rad: float | None
    steady_rotor_thrusts_N: list | None
    steady_servo_torques_Nm: list | None
    energy_balance: dict
    rotor_induced_energy_J: float
    duration_s: float
    step_s: float
    """The RK4 step the run took, s (:meth:`.plant.Plant3D.stable_step`)."""
    feasible: bool
    causes: list
    run_causes: list
    """The causes the run itself showed (``causes`` without what only the statics at rest
    rule out)."""
    cause_details: dict
    contact_config_rad: list
    wall_x_m: float
    controller: str
    start: str
    """'scenario' (from hover), 'equilibrium' (at rest in contact) or 'touchdown'."""
    initial_state: dict | None
    """The touch-down state of a 'touchdown' run (x0, xdot0, theta0, thetadot0; SI)."""
    series: dict = field(repr=False)

    @property
    def max_altitude_error_m(self) -> float:
        """Largest |height error|, m."""
        return max(abs(self.height_error_min_m), abs(self.height_error_max_m))


def energy_balance(series: dict) -> dict:
    """The mechanical energy budget of a run from its series, J: each stored energy's
    change (kinetic, potential, the tool's spring and pad, the joints' stops, the
    collisions' springs) and each flow (supplied by the rotors and the servos, dissipated
    by the tool's damper, by friction and by the collisions), and ``residual_J`` = Δ stored
    − supplied + dissipated (zero for an exact integration), with ``scale_J`` the largest
    term and ``relative_residual`` their ratio."""
    out = {}
    for k in STORED:
        v = np.asarray(series[k], dtype=float)
        out[f"change_in_{k}"] = float(v[-1] - v[0]) if v.size else 0.0
    for k in ENERGY_FLOWS:
        v = np.asarray(series[k], dtype=float)
        out[k] = float(v[-1] - v[0]) if v.size else 0.0
    stored = sum(out[f"change_in_{k}"] for k in STORED)
    supplied = out["supplied_by_rotors_J"] + out["supplied_by_servos_J"]
    lost = (out["dissipated_by_tool_damper_J"] + out["dissipated_by_friction_J"]
            + out["dissipated_by_collisions_J"])
    residual = stored - supplied + lost
    scale = max([abs(v) for v in out.values()] + [1e-12])
    out.update(residual_J=float(residual), scale_J=float(scale),
               relative_residual=float(abs(residual) / scale))
    return out


def _torques(run, plant, n: int):
    if not plant.na:
        return np.zeros((n, 0)), np.zeros((n, 0))
    return np.asarray(run.arrays["tau"]), np.asarray(run.arrays["tau_demand"])


def saturation_times(t_s, tau_demand, limit_Nm) -> list[float | None]:
    """Per joint, the first time in ``t_s`` (s, (K,)) at which |``tau_demand``| ((K, n),
    N·m) passed ``limit_Nm`` ((n,), N·m), else None (the run's servo cause, per joint)."""
    tau = np.abs(np.asarray(tau_demand, dtype=float))
    lim = np.asarray(limit_Nm, dtype=float)
    if tau.ndim != 2 or tau.shape[0] == 0 or tau.shape[1] != lim.size:
        return [None] * int(lim.size)
    over = tau > lim[None, :]
    t = np.asarray(t_s, dtype=float)
    return [float(t[int(np.argmax(over[:, j]))]) if over[:, j].any() else None
            for j in range(lim.size)]


def summarise(robot, sc, run, diverged, F_d, q_c, rotors, plant, wall, plat
              ) -> Scenario3DResult:
    """The typed result of a finished run (``run``: the scenario's phase and recording
    state)."""
    s = series_of(run.rows)
    T = np.asarray(run.arrays["T"])
    Td = np.asarray(run.arrays["T_demand"])
    tau, tau_d = _torques(run, plant, len(T))
    for i in range(rotors.count):
        s[f"T{i + 1}"] = T[:, i]
        s[f"T{i + 1}_demand"] = Td[:, i]
    Q = np.asarray(run.arrays["q"])
    for k in range(Q.shape[1]):
        s[f"q{k}"] = Q[:, k]
    for j in range(plant.na):
        s[f"tau{j + 1}"] = tau[:, j]
        s[f"tau{j + 1}_demand"] = tau_d[:, j]
    flags = run.flags
    tol = float(plat.altitude_tolerance_m)
    h = s["height_error"]
    lo, hi = float(np.min(h)), float(np.max(h))
    if lo < -tol:
        run.flag(Cause.ALTITUDE_LOSS, float(s["t"][np.argmax(h < -tol)]), value=lo,
                 limit=-tol, unit="m")
    if hi > tol:
        run.flag(Cause.ALTITUDE_ERROR, float(s["t"][np.argmax(h > tol)]), value=hi,
                 limit=tol, unit="m")
    if diverged:
        run.flag(Cause.DIVERGED, float(s["t"][-1]))
    # over the rows recorded (a diverged run's too: a blow-up of the integration that lasts a
    # control period or more leaves the balance off by the order of every term, a physical
    # tumble closes it; a blow-up within the last period before the stop is not recorded)
    balance = energy_balance(s)
    if balance["relative_residual"] > ENERGY_RESIDUAL_LIMIT:
        run.flags[Cause.NOT_RESOLVED] = True
        run.details[Cause.NOT_RESOLVED] = {
            "where": f"energy balance off by {balance['relative_residual']:.2g} of its "
                     f"largest term at a {run.step * 1000:g} ms step"}
    hold = s["phase"] == 3
    final_force = float(s["normal_force"][hold][-1]) if hold.any() else 0.0
    if (run.judge_force and sc.hold_s > 0.0 and not diverged and not run.stopped
            and abs(final_force - F_d) > FORCE_TOLERANCE * F_d):
        run.flag(Cause.FORCE_NOT_REACHED, float(s["t"][-1]), value=final_force, limit=F_d,
                 unit="N")
    steady = hold & (s["t"] >= (s["t"][hold][-1] - STEADY_WINDOW_S)) if hold.any() else hold
    run_causes = cause_list(flags)
    static = run.static
    for code in (static.causes if static is not None else []):
        flags[Cause(code)] = True
        if Cause(code) not in run.details and static.details and code in static.details:
            run.details[Cause(code)] = static.details[code]
    causes = cause_list(flags)
    peak, rms = torque_statistics(tau)
    demand_peak, _ = torque_statistics(tau_d)
    dt = np.diff(s["t"], prepend=s["t"][0])
    return Scenario3DResult(
        robot=robot.name, rotor_source=rotors.source, rotor_count=rotors.count,
        rotor_thrust_demand_max_N=float(Td.max()), rotor_thrust_demand_min_N=float(Td.min()),
        rotor_thrust_applied_max_N=float(T.max()), rotor_thrust_applied_min_N=float(T.min()),
        rotor_thrust_limit_N=rotors.thrust_limit_N,
        final_normal_force_N=final_force, desired_force_N=F_d,
        friction_coefficient=float(wall.friction_coefficient),
        max_tangential_force_N=float(s["tangential_force"].max()),
        servo_torque_peak_Nm=peak, servo_torque_rms_Nm=rms,
        servo_torque_demand_peak_Nm=demand_peak,
        servo_peak_rating_Nm=[float(v) for v in plant.servo_limit],
        servo_saturation_time_s=saturation_times(s["t"], tau_d, plant.servo_limit),
        slip=flags[Cause.SLIP], slip_distance_m=run.slip_distance,
        slip_tolerance_m=SLIP_TOLERANCE_M,
        touch_slip_distance_m=run.touch_slip_distance,
        collisions=sorted(run.collisions.values(), key=lambda c: c["time_s"]),
        min_body_clearance_m=float(run.min_clearance), max_elastic_force_N=run.max_elastic_force,
        static_causes=list(static.causes) if static is not None else [],
        static_equilibrium=static.equilibrium.to_dict() if static is not None else None,
        static_holdable_force_N=static.holdable_force_N if static is not None else None,
        touch_time_s=run.touch,
        max_position_error_m=float(s["position_error"].max()),
        max_attitude_error_rad=float(s["attitude_error"].max()),
        height_error_min_m=lo, height_error_max_m=hi, altitude_tolerance_m=tol,
        max_com_height_change_m=_com_height_change(s),
        max_pitch_rate_rad_per_s=run.pitch_rate_max,
        pitch_rate_limit_rad_per_s=float(plat.pitch_rate_limit_rad_per_s),
        steady_pitch_rad=float(np.mean(s["pitch"][steady])) if steady.any() else None,
        steady_rotor_thrusts_N=[float(v) for v in T[steady].mean(axis=0)] if steady.any() else None,
        steady_servo_torques_Nm=([float(v) for v in tau[steady].mean(axis=0)]
                                 if steady.any() and plant.na else None),
        energy_balance=balance,
        rotor_induced_energy_J=float(np.sum(s["power_W"] * dt)),
        duration_s=float(s["t"][-1]), step_s=float(run.step),
        feasible=not causes, causes=causes, run_causes=run_causes,
        cause_details={str(c): run.details[c] for c in Cause if str(c) in causes
                       and c in run.details},
        contact_config_rad=[float(v) for v in q_c],
        wall_x_m=float(wall.point_m[0]), controller=sc.controller, start=run.start,
        initial_state=run.initial_state, series=s,
    )


def _com_height_change(s: dict) -> float:
    """Largest |z_CoM − z_CoM at the first contact sample| over the press and hold, m."""
    contact = (s["phase"] == 2) | (s["phase"] == 3)
    if not contact.any():
        return 0.0
    z = s["com_z"][contact]
    return float(np.max(np.abs(z - z[0])))
