"""Free flight -> contact: approach, Schmitt-trigger contact detection, pose condition.

The vehicle starts hovering at rest, its tool ``start_gap_m`` in front of the wall, and
flies towards it under a free-flight controller (cascade: the x velocity error asks for
an acceleration a, the pitch reference atan((M a + F̂)/(M g)) leans into the measured
contact force F̂ (zero before the touch); in the default x–z–θ model this is the cascade of
:mod:`.xz` with its altitude loop, in the paper's x–θ model a PD pitch loop with
T1 + T2 = M g / cos θ) at ``approach_speed_m_s``; when the wall stops the tool the same
law pushes, so the force builds up and the vehicle leans in.

Contact detection: a Schmitt trigger on the force sensor signal (spring force plus
seeded Gaussian noise of ``noise_N`` standard deviation): on at ``on_N`` (the design's
trigger force, ~2.5 N), off at ``off_N``. Pose condition (IK-free): the contact
configuration is within the joint limits and the tool axis, tilted with the pitch, is
within ``orientation_tol_rad`` of the wall normal, and the pitch is between the static
lean for the trigger force, atan(F_trigger / M g), and θ_d, with ẋ >= 0 (the paper's
discussion of θ0 and ẋ0: a touch-down at small pitch or while bouncing off the wall makes
the thrust demand explode). The contact controller takes over only when both
hold; it hands back to free flight when the trigger turns off. In contact, x_d
is the position at which the spring holds F_H,d at θ_d.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from amdesign.errors import InvalidValue
from amdesign.fullsystem.cases import check_force, check_run
from amdesign.fullsystem.causes import (
    DIVERGED_PITCH_RAD,
    FORCE_TOLERANCE,
    Cause,
    cause_list,
)
from amdesign.fullsystem.integrate import rk4_step
from amdesign.fullsystem.planar.control import Gains, check_controller
from amdesign.fullsystem.planar.handover import FreeFlightGains, _Laws
from amdesign.fullsystem.planar.loop import spring_contact
from amdesign.fullsystem.planar.params import PlanarParams
from amdesign.fullsystem.planar.simulate import (
    PLANAR_MODELS,
    _Limiter,
    check_model,
    plant_rhs,
)
from amdesign.fullsystem.planar.trigger import (
    SchmittTrigger,
    _Sensor,
    pose_condition,
    schmitt,
    shaped_reference,
)
from amdesign.fullsystem.planar.xz import _rhs as _xz_rhs
from amdesign.fullsystem.settling import settling_time
from amdesign.fullsystem.tool import tool_elevation_rad
from amdesign.results import WithSeries
from amdesign.sampling import check_seed

__all__ = ["FreeFlightGains", "SchmittTrigger", "TransitionResult", "free_flight_to_contact",
           "pose_condition", "schmitt", "shaped_reference", "simulate_transition",
           "tool_elevation_rad"]


@dataclass(frozen=True)
class TransitionResult(WithSeries):
    """Free flight -> contact run.

    Attributes:
        switch_times_s: times of every mode change (free->contact, contact->free), s.
        mode_switches: number of mode changes (1 for a clean touch-down).
        first_contact_s: first time the spring force was positive, s (None: never).
        trigger_on_s: first time the Schmitt trigger turned on, s.
        pose_ok_at_trigger: pose condition when the trigger first turned on.
        state_at_switch: x_m, xdot_m_s, theta_rad, thetadot_rad_s and contact_force_N at the
            first switch.
        trigger_toggles: number of Schmitt-trigger state changes.
        raw_threshold_crossings: how often the noisy signal crossed the on threshold
            (what a plain threshold would have switched).
        max_thrust_demand_N, min_thrust_demand_N, saturated, feasible, causes: as in a
            simulation, over the contact phase ('no_touch' when it never began).
        max_altitude_error_m: largest |z| (x–z–θ model; 0 in the paper's), m;
            height_error_min_m, height_error_max_m: its signed extremes, m, against
            altitude_tolerance_m (a drop past it: altitude loss; a climb: altitude error).
        force_N: the force the run must end on (force_not_reached otherwise).
        diverged_at_s: when the pitch passed :data:`.causes.DIVERGED_PITCH_RAD` (the run
            stops there: diverged), or None.
        final_force_N, final_contact_force_N: Eq. 2 force and spring force at the end, N.
        settling_time_s: pitch and contact_force after the switch (5 % band), s.
        noise_N, seed, on_N, off_N: the sensor model and trigger settings.
        series: t, x, xdot, z, theta, thetadot, contact_force, measured_force, trigger,
            pose_ok, mode (0 free, 1 contact), T1_demand, T2_demand, T1, T2, force.
    """

    model: str
    controller: str
    switch_times_s: list
    mode_switches: int
    first_contact_s: float | None
    trigger_on_s: float | None
    pose_ok_at_trigger: bool | None
    state_at_switch: dict | None
    trigger_toggles: int
    raw_threshold_crossings: int
    max_thrust_demand_N: float | None
    min_thrust_demand_N: float | None
    thrust_limit_N: float
    saturated: bool
    feasible: bool
    causes: list
    max_altitude_error_m: float
    height_error_min_m: float
    height_error_max_m: float
    altitude_tolerance_m: float
    force_N: float
    diverged_at_s: float | None
    final_force_N: float
    final_contact_force_N: float
    settling_time_s: dict
    x_wall_m: float
    noise_N: float
    seed: int
    on_N: float
    off_N: float
    duration_s: float
    series: dict = field(repr=False)


def _check_transition(approach_speed_m_s: float, start_gap_m: float, noise_N: float) -> None:
    for name, v in (("start_gap_m", start_gap_m), ("approach_speed_m_s", approach_speed_m_s)):
        if not math.isfinite(v) or v <= 0.0:
            raise InvalidValue(name, v, "must be positive")
    if not math.isfinite(noise_N) or noise_N < 0.0:
        raise InvalidValue("noise_N", noise_N, "must be >= 0 N")


TRANSITION_RECORDED = ("t", "x", "xdot", "z", "theta", "thetadot", "contact_force",
                       "measured_force", "trigger", "pose_ok", "mode", "T1_demand",
                       "T2_demand", "T1", "T2", "force")
"""Series of a transition run (z stays 0 in the paper's model)."""


def simulate_transition(
    params: PlanarParams,
    controller: str = "paper",
    gains: Gains | None = None,
    free_gains: FreeFlightGains | None = None,
    duration_s: float = 6.0,
    force_N: float | None = None,
    start_gap_m: float = 0.1,
    approach_speed_m_s: float = 0.15,
    noise_N: float = 0.3,
    seed: int = 0,
    off_N: float | None = None,
    orientation_tol_rad: float = 0.35,
    tool_pitch_rad: float = 0.0,
    config_within_limits: bool = True,
    min_pitch_rad: float | None = None,
    reference_rate_rad_s: float = 6.0,
    model: str = "xz",
) -> TransitionResult:
    """Simulate the approach, detection and hand-over to the contact controller.

    ``model``: 'xz' (default; the x–z–θ plant and cascade of :mod:`.xz`, altitude
    held in both modes) or 'paper' (the x–θ plant; after the switch the pitch reference
    moves from the switch state to θ_d along a critically damped path of rate
    ``reference_rate_rad_s``, the paper's Eq. 3 with ḣ_d, ḧ_d). ``tool_pitch_rad`` is the
    tool axis elevation in the body frame at the contact configuration and
    ``config_within_limits`` whether that configuration is inside the joint limits; both
    come from the Robot. ``min_pitch_rad`` (default: the static lean that holds the
    trigger force, atan(F_trigger / M g)) is the smallest pitch at which the contact
    controller may take over.
    """
    check_controller(controller)
    check_run(duration_s, 1)
    check_model(model, PLANAR_MODELS)
    _check_transition(approach_speed_m_s, start_gap_m, noise_N)
    gains = (gains or Gains()).check()
    p = params
    force_N = check_force(p.force_N if force_N is None else float(force_N))
    on_N = p.trigger_force_N
    off_N = 0.4 * on_N if off_N is None else float(off_N)
    rng = np.random.default_rng(check_seed(seed))
    Tc = 1.0 / gains.control_rate_hz
    K = max(1, int(round(duration_s / Tc)))
    sensor = _Sensor(on_N, off_N, rng.normal(0.0, noise_N, K + 1) if noise_N > 0.0
                     else np.zeros(K + 1))
    x_wall = p.lever_arms(0.0)[0] + start_gap_m
    theta_d = p.pitch_for_force(force_N)
    x_d = x_wall - p.lever_arms(theta_d)[0] + (force_N - p.preload_N) / p.stiffness_N_per_m
    laws = _Laws(p, model, controller, gains, free_gains or FreeFlightGains(),
                 approach_speed_m_s, x_d, force_N, theta_d, reference_rate_rad_s)
    min_pitch = p.pitch_for_force(on_N) if min_pitch_rad is None else float(min_pitch_rad)
    pose = (tool_pitch_rad, config_within_limits, orientation_tol_rad, min_pitch, theta_d)
    run = _run_transition(p, laws, sensor, K, Tc, x_wall, pose, model)
    return _transition_result(run, p, controller, model, sensor, x_wall, noise_N, seed,
                              on_N, off_N, theta_d, force_N)


def free_flight_to_contact(robot, params: PlanarParams, controller: str = "paper",
                           duration_s: float = 6.0, force_N: float | None = None,
                           noise_N: float = 0.3, seed: int = 0, model: str = "xz", *,
                           tool_axis) -> TransitionResult:
    """The one free-flight-to-contact run of ``robot`` with its planar model ``params``:
    :func:`simulate_transition` with the pose condition taken from the robot at the
    contact configuration ``params.config_rad`` — the task's ``tool_axis``'s body elevation
    (:func:`tool_elevation_rad`) and whether the configuration is within the joint limits.
    The report and ``amdesign simulate --from-free-flight`` both call this, so the same
    inputs give the same run (the report passed no tool pitch before: 0 instead of the
    default pose's 0.31 rad)."""
    qc = np.asarray(params.config_rad, dtype=float)
    return simulate_transition(params, controller, duration_s=duration_s, force_N=force_N,
                               noise_N=noise_N, seed=seed,
                               tool_pitch_rad=tool_elevation_rad(robot, qc, tool_axis),
                               config_within_limits=robot.within_limits(qc), model=model)


def _run_transition(p: PlanarParams, laws: _Laws, sensor: _Sensor, K: int, Tc: float,
                    x_wall: float, pose: tuple, model: str) -> dict:
    """The fixed-step loop: measure, switch, control, limit, integrate (RK4, held thrust)."""
    ops = laws.ops
    y = (0.0,) * (6 if model == "xz" else 4)
    rhs = _xz_rhs if model == "xz" else plant_rhs
    lim = _Limiter(p, ops, 0.0, Tc)
    rec = {k: np.empty(K + 1) for k in TRANSITION_RECORDED}
    out = {"switches": [], "first_contact": None, "pose_at_trigger": None,
           "state_at_switch": None, "max_T": -math.inf, "min_T": math.inf, "rec": rec,
           "diverged_s": None}
    mode, t_sw, e0, de0, integral = 0, 0.0, 0.0, 0.0, 0.0
    M, g = p.mass_kg, p.gravity_m_s2
    for k in range(K + 1):
        t = k * Tc
        x, xd, th, thd = y[0], y[1], y[-2], y[-1]
        F, _, s_th, r_z = spring_contact(p, ops, x, xd, th, thd, x_wall)
        F_meas, state = sensor.read(k, t, F)
        if out["first_contact"] is None and F > 0.0:
            out["first_contact"] = t
        pose_ok = pose_condition(th, *pose) and xd >= 0.0
        if state and sensor.trigger_on == t:
            out["pose_at_trigger"] = pose_ok
        new_mode = 1 if (state and pose_ok) else (0 if not state else mode)
        if new_mode != mode:
            out["switches"].append(t)
            t_sw, e0, de0 = t, th - laws.theta_d, thd
            if new_mode == 1 and out["state_at_switch"] is None:
                out["state_at_switch"] = {"x_m": x, "xdot_m_s": xd, "theta_rad": th,
                                          "thetadot_rad_s": thd, "contact_force_N": F}
            mode, integral = new_mode, 0.0
        if mode == 0:
            T1d, T2d = laws.free(y, F_meas, lim.T1 + lim.T2)
        else:
            T1d, T2d = laws.contact(y, F_meas, integral, t - t_sw, e0, de0, lim.T1 + lim.T2)
            out["max_T"] = max(out["max_T"], T1d, T2d)
            out["min_T"] = min(out["min_T"], T1d, T2d)
            integral += (laws.force_N - F_meas) * Tc
        lim.apply(T1d, T2d)
        xdd = ((lim.T1 + lim.T2) * s_th - F) / M
        for key, val in (("t", t), ("x", x), ("xdot", xd), ("z", y[2] if model == "xz" else 0.0),
                         ("theta", th), ("thetadot", thd), ("contact_force", F),
                         ("measured_force", F_meas), ("trigger", float(state)),
                         ("pose_ok", float(pose_ok)), ("mode", float(mode)),
                         ("T1_demand", T1d), ("T2_demand", T2d), ("T1", lim.T1),
                         ("T2", lim.T2), ("force", M * g * math.tan(th) - M * xdd)):
            rec[key][k] = val
        if k == K:
            break
        y = rk4_step(rhs(p, ops, lim.T1, lim.T2, x_wall), y, Tc)
        if not (math.isfinite(y[-2]) and abs(y[-2]) <= DIVERGED_PITCH_RAD):
            out["diverged_s"] = (k + 1) * Tc  # a tumble: stop, keep what was recorded
            for key in rec:
                rec[key] = rec[key][:k + 1]
            break
    return out


def _transition_result(run: dict, p: PlanarParams, controller: str, model: str,
                       sensor: _Sensor, x_wall: float, noise_N: float, seed: int, on_N: float,
                       off_N: float, theta_d: float, force_N: float) -> TransitionResult:
    rec, switches = run["rec"], run["switches"]
    in_contact = rec["mode"] > 0.5
    settle: dict = {"pitch": None, "contact_force": None}
    if switches and in_contact[-1]:
        i0 = int(np.nonzero(rec["t"] >= switches[-1])[0][0])
        tt = rec["t"][i0:] - rec["t"][i0]
        settle["pitch"] = settling_time(tt, rec["theta"][i0:], theta_d)
        settle["contact_force"] = settling_time(tt, rec["contact_force"][i0:],
                                                float(rec["contact_force"][-1]))
    has_contact = bool(in_contact.any())
    max_T, min_T = run["max_T"], run["min_T"]
    diverged = run["diverged_s"] is not None
    final_F = float(rec["contact_force"][-1])
    flags = {Cause.THRUST_ABOVE_LIMIT: has_contact and max_T > p.thrust_limit_N,
             Cause.THRUST_BELOW_ZERO: has_contact and min_T < 0.0,
             Cause.NO_TOUCH: not has_contact,
             Cause.FORCE_NOT_REACHED: has_contact and not diverged
             and abs(final_F - force_N) > FORCE_TOLERANCE * force_N,
             Cause.DIVERGED: diverged}
    if model == "xz":
        tol = p.altitude_tolerance_m
        flags[Cause.ALTITUDE_LOSS] = bool(np.min(rec["z"]) < -tol)
        flags[Cause.ALTITUDE_ERROR] = bool(np.max(rec["z"]) > tol)
    causes = cause_list(flags)
    saturated = bool(flags[Cause.THRUST_ABOVE_LIMIT] or flags[Cause.THRUST_BELOW_ZERO])
    return TransitionResult(
        model=model, controller=controller, switch_times_s=switches,
        mode_switches=len(switches), first_contact_s=run["first_contact"],
        trigger_on_s=sensor.trigger_on, pose_ok_at_trigger=run["pose_at_trigger"],
        state_at_switch=run["state_at_switch"], trigger_toggles=sensor.toggles,
        raw_threshold_crossings=sensor.raw_cross,
        max_thrust_demand_N=max_T if has_contact else None,
        min_thrust_demand_N=min_T if has_contact else None,
        thrust_limit_N=p.thrust_limit_N, saturated=saturated, feasible=not causes,
        causes=causes, max_altitude_error_m=float(np.max(np.abs(rec["z"]))),
        height_error_min_m=float(np.min(rec["z"])), height_error_max_m=float(np.max(rec["z"])),
        altitude_tolerance_m=float(p.altitude_tolerance_m), force_N=force_N,
        diverged_at_s=run["diverged_s"],
        final_force_N=float(rec["force"][-1]),
        final_contact_force_N=final_F, settling_time_s=settle,
        x_wall_m=x_wall, noise_N=float(noise_N), seed=int(seed), on_N=on_N, off_N=off_N,
        duration_s=float(rec["t"][-1]), series=rec,
    )
