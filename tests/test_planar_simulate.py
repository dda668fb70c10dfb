"""Closed-loop contact simulation: the paper's cases A and B, energy, determinism."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from amdesign.errors import AmdesignError
from amdesign.fullsystem.planar.control import Gains
from amdesign.fullsystem.planar.plant import contact_force
from amdesign.fullsystem.planar.simulate import (
    CASE_A,
    CASE_B,
    InitialState,
    run_batch,
    settling_time,
)
from amdesign.fullsystem.planar.simulate import simulate as _simulate


def simulate(*args, **kwargs):
    """These tests check the paper's x-θ model (its figures): `--model paper`."""
    return _simulate(*args, **{"model": "paper", **kwargs})


@pytest.fixture(scope="module")
def case_a(params):
    return simulate(params, CASE_A)


def test_case_a_meets_the_papers_statements(params, case_a):
    r = case_a
    assert r.feasible and not r.saturated
    assert r.max_thrust_demand_N < 21.0
    assert r.min_thrust_demand_N > 0.0
    assert r.max_pitch_rate_rad_per_s <= 2.0
    assert r.settling_time_s["pitch"] is not None and r.settling_time_s["pitch"] < 0.5
    assert r.settling_time_s["force"] is not None and r.settling_time_s["force"] < 0.5
    assert r.initial_force_N == pytest.approx(2.5, abs=0.3)
    assert r.final_force_N == pytest.approx(8.5, rel=0.02)
    assert r.initial_contact_force_N == pytest.approx(params.trigger_force_N, abs=1e-9)
    assert r.singular_steps == 0 and not r.contact_lost and not r.bottomed_out


def test_case_b_is_infeasible(params):
    r = simulate(params, CASE_B)
    assert r.max_thrust_demand_N > 21.0
    assert r.saturated and not r.feasible


def test_energy_decreases_to_near_zero_in_case_a(case_a):
    E = case_a.series["energy"]
    assert case_a.energy_J["initial"] == E[0] and case_a.energy_J["final"] == E[-1]
    assert E[-1] < 0.01 * E[0]
    assert E[-1] < E[len(E) // 2] < E[len(E) // 10] < E[0]


def test_force_outputs_differ_and_converge(case_a):
    s = case_a.series
    # Eq. 2 force and spring force: both start at the trigger, differ in the transient
    assert case_a.max_force_difference_N > 1.0
    assert np.max(np.abs(s["force"] - s["contact_force"])) == pytest.approx(
        case_a.max_force_difference_N)
    # Eq. 2 identity: M g tan θ − M ẍ with ẍ from the recorded velocity (finite difference)
    p = case_a.params
    acc = np.gradient(s["xdot"], s["t"])
    eq2 = p.mass_kg * p.gravity_m_s2 * np.tan(s["theta"]) - p.mass_kg * acc
    assert np.median(np.abs(eq2[5:-5] - s["force"][5:-5])) < 0.05


def test_force_controller_regulates_the_spring_force(params):
    r = simulate(params, CASE_A, controller="force", duration_s=6.0)
    assert r.feasible
    assert r.final_contact_force_N == pytest.approx(8.5, rel=0.02)
    paper = simulate(params, CASE_A, controller="paper", duration_s=6.0)
    assert abs(r.final_contact_force_N - 8.5) < abs(paper.final_contact_force_N - 8.5)


def test_simulation_is_deterministic(params, case_a):
    again = simulate(params, CASE_A)
    for k, v in case_a.series.items():
        assert np.array_equal(v, again.series[k]), k
    assert json.dumps(case_a.to_dict()) == json.dumps(again.to_dict())


def test_batch_matches_single_runs(params):
    th = np.array([0.04, 0.1, 0.2])
    batch = run_batch(params, Gains(), "paper", -0.1, 0.0, th, 1.0, record=False)
    for i, t0 in enumerate(th):
        one = simulate(params, InitialState(theta0=float(t0)))
        assert batch.max_T_demand[i] == pytest.approx(one.max_thrust_demand_N, rel=1e-9)
        assert batch.max_abs_thetadot[i] == pytest.approx(one.max_pitch_rate_rad_per_s,
                                                          rel=1e-9)


def test_wall_is_placed_at_the_trigger(params, case_a):
    F = contact_force(params, CASE_A.x0, CASE_A.xdot0, CASE_A.theta0, CASE_A.thetadot0,
                      case_a.x_wall_m)
    assert float(F) == pytest.approx(params.trigger_force_N, abs=1e-9)


def test_settling_time():
    t = np.linspace(0, 2, 201)
    y = 1.0 - np.exp(-10 * t)
    st = settling_time(t, y, 1.0)
    assert st == pytest.approx(-math.log(0.05) / 10, abs=0.011)
    assert settling_time(t, t, 0.5) is None  # still moving at the end


def test_settling_needs_a_horizon_that_confirms_it():
    """Issue 10: a signal that enters its band shortly before the horizon ends is 'not
    settled within T s', not settled at the crossing (the old 3 s cut of case A)."""
    t = np.linspace(0, 1, 101)
    y = 1.0 - np.exp(-10 * t)  # in its 5 % band from 0.3 s, but only 0.7 s of it is seen
    assert settling_time(t, y, 1.0) is None
    t2 = np.linspace(0, 4, 401)
    y2 = np.where(t2 < 2.0, 1.0 - np.exp(-10 * t2), 1.0 + 0.2 * np.sin(5 * t2))
    assert settling_time(t2, y2, 1.0) is None  # leaves the band again: never settled


def test_to_dict_is_json(case_a):
    d = case_a.to_dict()
    text = json.dumps(d, allow_nan=False)
    for key in ("max_thrust_demand_N", "min_thrust_demand_N", "thrust_limit_N", "saturated",
                "feasible", "settling_time_s", "initial_force_N", "final_force_N", "energy_J"):
        assert key in d
    assert set(d["settling_time_s"]) == {"pitch", "force", "contact_force", "x"}
    assert "series" not in d and "NaN" not in text


def test_bad_input(params):
    with pytest.raises(AmdesignError, match="duration_s = "):
        simulate(params, CASE_A, duration_s=-1.0)
    with pytest.raises(AmdesignError, match="controller = "):
        simulate(params, CASE_A, controller="pid")
    with pytest.raises(AmdesignError, match="force_N = "):
        simulate(params.with_limits(force_N=-2.0), CASE_A)
    with pytest.raises(AmdesignError, match="theta0"):
        simulate(params, InitialState(theta0=math.nan))


def test_losing_the_wall_is_infeasible(params):
    """Moving away from the wall fast: thrusts may stay in their limits, but the tool
    leaves the wall, which is no contact at all."""
    res = simulate(params, InitialState(x0=0.2, xdot0=-0.3, theta0=0.1, thetadot0=1.0))
    assert res.contact_lost
    assert not res.feasible
    assert res.settling_time_s["contact_force"] is None
