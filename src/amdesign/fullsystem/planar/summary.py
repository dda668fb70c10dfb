"""The result of one planar contact simulation and the causes of a batch's infeasibility."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from amdesign.fullsystem.cases import InitialState
from amdesign.fullsystem.causes import FORCE_TOLERANCE, Cause, cause_list
from amdesign.fullsystem.planar.control import Gains
from amdesign.fullsystem.planar.params import PlanarParams
from amdesign.fullsystem.settling import settling_time
from amdesign.results import WithSeries


@dataclass(frozen=True)
class SimulationResult(WithSeries):
    """One closed-loop contact simulation (summary + time series).

    Summary fields (SI): see :meth:`to_dict`. ``max_altitude_error_m`` is the largest
    |z| (x–z–θ; None in the paper's model, which has no z), ``height_error_min_m`` /
    ``height_error_max_m`` its signed extremes and ``altitude_tolerance_m`` the limit they
    are judged against (a drop below −tolerance: altitude loss; a climb: altitude error).
    ``energy_J`` (initial, final, max) is the paper's closed-loop energy function (its
    Eq. 6, kinetic energy plus the PD gains' "potential" of the state errors, J), not a
    mechanical energy.
    ``series`` holds the time series sampled at the control rate: t, x, xdot, theta,
    thetadot, force (Eq. 2), contact_force (spring), T1_demand, T2_demand (before
    saturation), T1, T2 (what the plant got), energy, compression.
    """

    model: str
    controller: str
    initial_state: InitialState
    force_N: float
    x_desired_m: float
    theta_desired_rad: float
    x_wall_m: float
    duration_s: float
    max_thrust_demand_N: float
    min_thrust_demand_N: float
    thrust_limit_N: float
    saturated: bool
    max_pitch_rate_rad_per_s: float
    pitch_rate_limit_rad_per_s: float
    pitch_rate_exceeded: bool
    feasible: bool
    singular_steps: int
    rate_limited_steps: int
    contact_lost: bool
    bottomed_out: bool
    settling_time_s: dict
    settling_horizon_s: float
    max_altitude_error_m: float | None
    height_error_min_m: float | None
    height_error_max_m: float | None
    altitude_tolerance_m: float | None
    causes: list
    initial_force_N: float
    final_force_N: float
    initial_contact_force_N: float
    final_contact_force_N: float
    max_force_difference_N: float
    final_force_difference_N: float
    energy_J: dict
    params: PlanarParams
    gains: Gains
    series: dict = field(repr=False)


def run_causes(run, params: PlanarParams, force_N: float) -> dict[Cause, np.ndarray]:
    """Per-run infeasibility flags of a batch (arrays (N,)), one per :class:`Cause`:
    the demand and rate limits, contact and end stop, altitude loss (a drop) and altitude
    error (a climb) past the tolerance (x–z–θ), the final spring force off ``force_N``
    (N) by more than :data:`.causes.FORCE_TOLERANCE`, and a tumble (diverged)."""
    diverged = run.diverged
    flags = {
        Cause.THRUST_ABOVE_LIMIT: run.max_T_demand > params.thrust_limit_N,
        Cause.THRUST_BELOW_ZERO: run.min_T_demand < 0.0,
        Cause.CONTACT_LOST: run.contact_lost,
        Cause.SPRING_BOTTOMED: run.bottomed_out,
        Cause.RATE_LIMIT: run.max_abs_thetadot > params.pitch_rate_limit_rad_per_s,
        Cause.FORCE_NOT_REACHED: ~diverged & ~(np.abs(run.final_contact_force - force_N)
                                               <= FORCE_TOLERANCE * force_N),
        Cause.DIVERGED: diverged,
    }
    if run.max_altitude_drop is not None:
        tol = params.altitude_tolerance_m
        flags[Cause.ALTITUDE_LOSS] = run.max_altitude_drop > tol
        flags[Cause.ALTITUDE_ERROR] = run.max_altitude_climb > tol
    # a comparison with NaN is false: a run whose numbers overflowed would pass every test
    finite = (np.isfinite(run.max_T_demand) & np.isfinite(run.min_T_demand)
              & np.isfinite(run.max_abs_thetadot))
    if run.final_state is not None:
        finite &= np.all(np.isfinite(run.final_state), axis=0)
    flags[Cause.DIVERGED] = ~finite
    return flags


def summarise(run, params: PlanarParams, gains: Gains, controller: str,
              initial: InitialState, force_N: float, duration_s: float, i: int = 0,
              model: str = "paper") -> SimulationResult:
    """Build the :class:`SimulationResult` of run ``i`` of a recorded batch."""
    s = {k: v[:, i].copy() for k, v in run.series.items()}
    s["t"] = run.t.copy()
    t = run.t
    max_T = float(run.max_T_demand[i])
    min_T = float(run.min_T_demand[i])
    saturated = bool(max_T > params.thrust_limit_N or min_T < 0.0)
    max_thd = float(run.max_abs_thetadot[i])
    rate_exc = bool(max_thd > params.pitch_rate_limit_rad_per_s)
    x_d = run.x_d if run.x_desired is None else float(run.x_desired[i])
    settle = {
        "pitch": settling_time(t, s["theta"], run.theta_d),
        "force": settling_time(t, s["force"], force_N),
        "contact_force": settling_time(t, s["contact_force"], force_N),
        "x": settling_time(t, s["x"], x_d),
    }
    flags = {c: bool(v[i]) for c, v in run_causes(run, params, force_N).items()}
    flags[Cause.DIVERGED] |= not all(np.all(np.isfinite(v)) for v in s.values())
    causes = cause_list(flags)
    alt = None if run.max_altitude_error is None else float(run.max_altitude_error[i])
    drop = None if run.max_altitude_drop is None else float(run.max_altitude_drop[i])
    climb = None if run.max_altitude_climb is None else float(run.max_altitude_climb[i])
    diff = s["force"] - s["contact_force"]
    return SimulationResult(
        model=model,
        controller=controller,
        initial_state=initial,
        force_N=force_N,
        x_desired_m=x_d,
        theta_desired_rad=run.theta_d,
        x_wall_m=float(run.x_wall[i]),
        duration_s=float(t[-1]),
        max_thrust_demand_N=max_T,
        min_thrust_demand_N=min_T,
        thrust_limit_N=params.thrust_limit_N,
        saturated=saturated,
        max_pitch_rate_rad_per_s=max_thd,
        pitch_rate_limit_rad_per_s=params.pitch_rate_limit_rad_per_s,
        pitch_rate_exceeded=rate_exc,
        feasible=not causes,
        singular_steps=int(run.singular_steps[i]),
        rate_limited_steps=int(run.rate_limited_steps[i]),
        contact_lost=bool(run.contact_lost[i]),
        bottomed_out=bool(run.bottomed_out[i]),
        settling_time_s=settle,
        settling_horizon_s=float(t[-1]),
        max_altitude_error_m=alt,
        height_error_min_m=None if drop is None else -drop,
        height_error_max_m=climb,
        altitude_tolerance_m=None if alt is None else params.altitude_tolerance_m,
        causes=causes,
        initial_force_N=float(s["force"][0]),
        final_force_N=float(s["force"][-1]),
        initial_contact_force_N=float(s["contact_force"][0]),
        final_contact_force_N=float(s["contact_force"][-1]),
        max_force_difference_N=float(np.max(np.abs(diff))),
        final_force_difference_N=float(diff[-1]),
        energy_J={"initial": float(s["energy"][0]), "final": float(s["energy"][-1]),
                "max": float(np.max(s["energy"]))},
        params=params,
        gains=gains,
        series=s,
    )
