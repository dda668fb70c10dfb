"""The verdict on the dynamic runs (issue 23 item 4, issue 22 item 3): the planar runs name
every cause in words; a 3-D run's feasibility and each servo's dynamic peak against its
peak rating are judged in :mod:`amdesign.verdict`, from the assessment's 3-D result, and
the CLI and the report only show them."""

from __future__ import annotations

import json
from dataclasses import replace

import helpers
import numpy as np
import pytest
from typer.testing import CliRunner

from amdesign import assessment_3d
from amdesign.cli.app import app
from amdesign.fullsystem.cases import CASE_A
from amdesign.fullsystem.causes import DESCRIPTIONS, Cause
from amdesign.fullsystem.wholebody import scenario as scenario_mod
from amdesign.fullsystem.wholebody.scenario import Scenario
from amdesign.fullsystem.wholebody.scenario_result import saturation_times
from amdesign.verdict import FAIL, OK, WARN, run_3d_findings, run_3d_words

SHORT = Scenario(hover_s=0.1, gap_m=0.02, press_s=0.2, hold_s=0.2, retract_s=0.1)
"""A short scenario: the touch, a little press and hold (the physics is tested elsewhere)."""


@pytest.fixture(scope="module")
def a(robot):
    return helpers.assessment(robot, samples=3000)


def test_a_planar_run_that_misses_the_force_says_so_in_words(a):
    """Case A under the paper's law ends off the force (force_not_reached, and nothing
    else): the finding names that cause in words with the final force, not 'a rate or
    contact limit'."""
    run = a.simulation(CASE_A, "paper", "paper", 1.0)
    assert run.causes == [Cause.FORCE_NOT_REACHED]
    (f,) = [f for f in a.findings(("simulations",), {"case_a": run}) if f.code == "simulation"]
    assert f.level == WARN
    assert DESCRIPTIONS[Cause.FORCE_NOT_REACHED] in f.message
    assert f"ends at {run.final_contact_force_N:.2f} N of {run.force_N:g} N" in f.message
    # which force: the spring's, beside the paper's Eq. 2 force its figures plot (the
    # paper calls case A satisfactory on the latter)
    assert (f"the tool spring's force ends at {run.final_contact_force_N:.2f} N of "
            f"{run.force_N:g} N; the paper's Eq. 2 force ends at {run.final_force_N:.2f} N"
            in f.message)
    assert "rate or contact limit" not in f.message and "_" not in f.message


def test_every_planar_cause_is_named(robot):
    """Two causes: both in words, the thrust with its numbers."""
    d = {"feasible": False, "causes": ["thrust_above_limit", "force_not_reached"],
         "max_thrust_demand_N": 30.0, "min_thrust_demand_N": 1.0, "thrust_limit_N": 21.0,
         "final_contact_force_N": 4.0, "force_N": 8.5}
    from amdesign.verdict import findings

    (f,) = [f for f in findings(robot.design.task, simulations={"k": d})
            if f.code == "simulation"]
    assert "thrust demand 30.0 N above the 21 N limit" in f.message
    assert "desired force not reached (the tool spring's force ends at 4.00 N of 8.5 N)" \
        in f.message
    assert f.value == 30.0 and f.limit == 21.0
    # a final force past the desired one is no shortfall (borinot's case A: 4.79 N of 3 N)
    (over,) = [f for f in findings(robot.design.task, simulations={"k": {
        **d, "final_contact_force_N": 4.79, "force_N": 3.0}}) if f.code == "simulation"]
    assert "desired force overshot (the tool spring's force ends at 4.79 N of 3 N)" \
        in over.message


def test_saturation_times_per_joint():
    """The first instant each joint's demand passes its rating; None when it never does."""
    t = np.array([0.0, 0.1, 0.2, 0.3])
    tau = np.array([[0.0, 1.0], [0.5, -2.5], [2.1, 0.0], [0.0, 3.0]])
    assert saturation_times(t, tau, [2.0, 2.0]) == [0.2, 0.1]
    assert saturation_times(t, tau, [2.1, 3.0]) == [None, None]  # at the rating: not past
    assert saturation_times(t, np.zeros((4, 0)), []) == []


@pytest.fixture(scope="module")
def short_run(a):
    return a.scenario_3d(SHORT)


def test_dynamic_peak_levels_follow_the_numbers(a, short_run):
    """Per joint: OK when peak × safety factor ≤ rating, WARN just above it, FAIL when the
    servo saturated (with the time); value the largest applied torque, limit the rating."""
    res = short_run
    sf = float(a.vehicle.design.arm.safety_factor)
    names = list(a.vehicle.joint_names)
    out = {f.subject: f for f in a.findings_3d(res, SHORT) if f.code == "servo_peak_dynamic"}
    assert list(out) == names
    for j, name in enumerate(names):
        assert out[name].value == res.servo_torque_peak_Nm[j]
        assert out[name].limit == res.servo_peak_rating_Nm[j]
        assert f"{res.servo_torque_peak_Nm[j]:.2f} N·m" in out[name].message
        # why it can pass beside the peak check's FAIL: the run's load is not its worst case
        assert out[name].message.endswith("the run's own load, not the peak check's worst "
                                          "case (μ F in each joint's worst direction)")
    frictionless = run_3d_findings(replace(res, friction_coefficient=0.0), sf, "a run", names)
    assert not any("own load" in f.message for f in frictionless)
    peak = np.asarray(res.servo_torque_peak_Nm)
    j = int(np.argmax(peak))
    at = [float(v) for v in res.servo_peak_rating_Nm]
    for rating, level in ((sf * peak[j] * (1 + 1e-9), OK), (sf * peak[j] * (1 - 1e-9), WARN)):
        at[j] = rating
        probe = replace(res, servo_peak_rating_Nm=list(at),
                        servo_saturation_time_s=[None] * len(names))
        f = [f for f in run_3d_findings(probe, sf, "a run", names)
             if f.subject == names[j]][0]
        assert f.level == level, f.message
    sat = replace(res, servo_saturation_time_s=[None] * j + [0.25] + [None] * (len(names) - j - 1))
    f = [f for f in run_3d_findings(sat, sf, "a run", names) if f.subject == names[j]][0]
    assert f.level == FAIL and "first at 0.25 s" in f.message


def test_a_run_ruled_out_only_at_rest_says_with_what_friction_and_what_it_holds(a, short_run):
    """The default design's run as the default scenario ends (its causes the statics at rest
    only: the run's hold carries less friction than the task's μ F; the short run's own
    force shortfall taken out): the finding says that the statics take the full friction
    and how much they hold."""
    res = replace(short_run, run_causes=[], causes=list(short_run.static_causes))
    assert res.static_causes and res.static_holdable_force_N
    sf = float(a.vehicle.design.arm.safety_factor)
    (f,) = [f for f in run_3d_findings(res, sf, "a run", list(a.vehicle.joint_names))
            if f.code == "simulation_3d"]
    assert "the 3-D statics at rest with the task's full friction downward rule the task " \
           f"out; they hold at most {res.static_holdable_force_N:.2f} N." in f.message
    mu_F = a.task.friction_coefficient * a.task.force_N
    assert f"at rest pressing 8.5 N with {mu_F:.3g} N of friction downward" in f.message
    assert f.fix == (f"the 3-D statics at rest pass at force ≤ "
                     f"{res.static_holdable_force_N:.2f} N (now 8.5 N); the run was not "
                     "repeated there")
    assert [g.fix for g in run_3d_findings(short_run, sf, "a run", list(
        a.vehicle.joint_names)) if g.code == "simulation_3d"] == [None]  # a run cause too
    names = list(a.vehicle.joint_names)

    def only(**changes):
        probe = replace(res, **changes)
        (g,) = [g for g in run_3d_findings(probe, sf, "a run", names)
                if g.code == "simulation_3d"]
        return g

    # a wall out of reach (or a force below the preload) is no matter of friction or
    # force: neither is named, no force fix
    for causes in (["wall_unreachable"], ["servo_torque", "wall_unreachable"],
                   ["force_below_preload"]):
        g = only(static_causes=causes, causes=causes)
        assert "friction" not in g.message.split("The run itself")[-1] and g.fix is None
        assert "The run itself shows none of these: the 3-D statics at rest rule the " \
               "task out." in g.message
    # no friction: the force limit without the friction words
    g = only(friction_coefficient=0.0)
    assert "with the task's full friction" not in g.message and "friction the hold" \
        not in g.message and "they hold at most" in g.message and g.fix is not None


def test_a_servo_that_saturates_in_the_run_fails(robot, monkeypatch):
    """A weak elbow (0.3 N·m peak rating in the plant): the run saturates it and the
    verdict FAILs that joint at the time the run's own servo cause gives."""
    monkeypatch.setattr(scenario_mod, "servo_peak_limits",
                        lambda r: np.array([50.0, 0.3, 50.0][:r.nq]))
    a = helpers.assessment(robot, samples=3000)
    res = a.scenario_3d(SHORT)
    assert res.servo_saturation_time_s[1] is not None
    assert "servo_torque" in res.run_causes
    items = {(f.code, f.subject): f for f in a.findings_3d(res, SHORT)}
    f = items[("servo_peak_dynamic", robot.joint_names[1])]
    assert f.level == FAIL and f.value == pytest.approx(0.3)
    assert f"first at {res.servo_saturation_time_s[1]:.2f} s" in f.message
    assert items[("simulation_3d", "3-D run")].level == FAIL  # a cause during the run
    assert res.cause_details["servo_torque"]["time_s"] == res.servo_saturation_time_s[1]


def test_the_run_is_named_default_only_when_it_is(short_run):
    assert run_3d_words(short_run, None).startswith("the default 3-D scenario (hover 1 s")
    assert run_3d_words(short_run, SHORT).startswith("the 3-D scenario (hover 0.1 s")
    assert run_3d_words(short_run, replace(Scenario(), desired_force_N=6.0)).startswith(
        "the default 3-D scenario")


def test_the_report_verdict_carries_the_default_scenario(a, monkeypatch):
    """With ``scenario_3d`` the assessment's verdict judges its default 3-D scenario (the
    report's; here made short), once per joint; without it, not."""
    monkeypatch.setattr(scenario_mod, "Scenario", lambda: SHORT)
    monkeypatch.setattr(assessment_3d, "Scenario", lambda: SHORT)
    b = helpers.assessment(a.vehicle, samples=3000)
    codes = [f.code for f in b.findings(("simulations",), scenario_3d=True)]
    assert codes.count("servo_peak_dynamic") == a.vehicle.nq
    assert codes.count("simulation_3d") == 1
    assert "servo_peak_dynamic" not in [f.code for f in b.findings(("simulations",))]


def test_the_cli_shows_the_verdicts_3d_findings(tmp_path):
    """`simulate --model 3d --json` lists the verdict's findings: the run and each joint."""
    r = CliRunner().invoke(app, ["simulate", "--model", "3d", "--hover", "0.1", "--press",
                                 "0.2", "--hold", "0.2", "--retract", "0.1", "--json"])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    codes = sorted(f["code"] for f in doc["findings"])
    assert codes == ["servo_peak_dynamic"] * 3 + ["simulation_3d"]
    assert all("3-D scenario (hover 0.1 s" in f["message"] for f in doc["findings"]
               if f["code"] == "servo_peak_dynamic")


def test_a_joint_without_a_peak_rating_is_not_checked_in_a_run_and_says_so(a, short_run):
    """servo_peak_limits gives a joint without an effort rating an unlimited servo (inf):
    its dynamic peak was an OK '≤ its peak rating inf N·m'; it is a WARN saying it is not
    checked, with no limit in the JSON."""
    names = list(a.vehicle.joint_names)
    ratings = [float("inf")] + [float(v) for v in short_run.servo_peak_rating_Nm[1:]]
    probe = replace(short_run, servo_peak_rating_Nm=ratings,
                    servo_saturation_time_s=[None] * len(names))
    sf = float(a.vehicle.design.arm.safety_factor)
    (f,) = [f for f in run_3d_findings(probe, sf, "a run", names) if f.subject == names[0]]
    assert f.level == WARN and f.limit is None and "inf" not in f.message
    assert "no effort rating" in f.message and "not checked" in f.message
    assert f"{short_run.servo_torque_peak_Nm[0]:.2f} N·m" in f.message


def test_an_envelope_counts_its_unresolved_points_and_calls_no_unresolved_approach_failed():
    """Points the integration did not resolve are no result: the envelope's finding counts
    them, and an unresolved recommended approach is 'not resolved', not 'fails with margin
    -1000000.000' (review)."""
    from types import SimpleNamespace

    from amdesign.fullsystem.wholebody.envelope import UNRESOLVED_MARGIN
    from amdesign.verdict.simulations import envelope_findings

    env = SimpleNamespace(feasible=np.array([False, False, True]), feasible_fraction=1 / 3,
                          first_cause=np.array(["not_resolved", "slip", ""], dtype=object))
    ap = SimpleNamespace(feasible=False, causes=["not_resolved", "slip"],
                         margin=UNRESOLVED_MARGIN)
    (f,) = envelope_findings(env, ap)
    assert "(1 not resolved by the integration, no result)" in f.message
    assert f.message.endswith("the recommended approach is not resolved by the integration.")
    assert "-1000000" not in f.message
    ok = SimpleNamespace(feasible=True, causes=[], margin=0.25)
    (g,) = envelope_findings(env, ok)
    assert g.message.endswith("the recommended approach survives with margin 0.250.")
