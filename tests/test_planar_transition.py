"""Free flight -> contact: Schmitt trigger without chatter, pose condition, hand-over."""

from __future__ import annotations

import numpy as np
import pytest

from amdesign.errors import AmdesignError
from amdesign.fullsystem.planar.transition import (
    SchmittTrigger,
    pose_condition,
    schmitt,
    shaped_reference,
    simulate_transition,
    tool_elevation_rad,
)


def test_schmitt_trigger_does_not_chatter_on_noise():
    rng = np.random.default_rng(3)
    t = np.linspace(0, 4, 4001)
    ramp = np.clip(t, 0, 2) * 2.0  # slow rise through the 2.5 N threshold, then hold 4 N
    noisy = ramp + rng.normal(0, 0.3, t.size)
    raw = noisy >= 2.5
    raw_switches = int(np.count_nonzero(np.diff(raw.astype(int))))
    states = schmitt(noisy, on=2.5, off=1.0)
    switches = int(np.count_nonzero(np.diff(states.astype(int))))
    assert raw_switches > 10  # a plain threshold chatters
    assert switches == 1  # the trigger switches once
    on_at = t[np.argmax(states)]
    assert 0.8 < on_at < 1.4  # the ramp is within 3 σ of 2.5 N there


def test_schmitt_hysteresis():
    trig = SchmittTrigger(2.5, 1.0)
    assert [trig.update(v) for v in (0, 2.4, 2.5, 1.5, 1.0, 0.99, 2.0, 2.6)] == [
        False, False, True, True, True, False, False, True]
    with pytest.raises(AmdesignError, match="below"):
        SchmittTrigger(1.0, 2.0)


def test_pose_condition():
    """The tool's world elevation is its body elevation minus the pitch (θ > 0 lowers the
    nose): a tool raised 0.3 rad in the body is 0.18 rad above the wall normal at θ =
    0.12 (within 0.35), one lowered 0.3 rad is 0.42 below it (not)."""
    assert pose_condition(0.12, 0.0, True, 0.35, 0.09, 0.3)
    assert not pose_condition(0.05, 0.0, True, 0.35, 0.09, 0.3)  # too little lean
    assert not pose_condition(0.12, 0.0, False, 0.35, 0.09, 0.3)  # config outside limits
    assert pose_condition(0.12, 0.3, True, 0.35, 0.09, 0.3)  # tool up 0.3, nose down 0.12
    assert not pose_condition(0.12, -0.3, True, 0.35, 0.09, 0.3)  # tool 0.42 below


def test_shaped_reference_is_consistent():
    tau = np.linspace(0, 2, 2001)
    th, dth, ddth = (np.array(v) for v in zip(
        *[shaped_reference(0.3, -0.2, 0.5, float(x), 6.0) for x in tau], strict=True))
    assert th[0] == pytest.approx(0.1) and dth[0] == pytest.approx(0.5)
    assert np.gradient(th, tau)[5:-5] == pytest.approx(dth[5:-5], abs=1e-4)
    assert np.gradient(dth, tau)[5:-5] == pytest.approx(ddth[5:-5], abs=1e-3)
    assert th[-1] == pytest.approx(0.3, abs=1e-3)


@pytest.mark.parametrize("controller,causes", [("paper", ["force_not_reached"]),
                                               ("force", [])])
def test_transition_switches_once_and_is_feasible(params, controller, causes):
    """One clean switch under either law; the force loop ends on the desired force, the
    paper's law (a position loop towards x_d) is still short of it after 6 s (7.8 N of
    8.5 N), and says so."""
    r = simulate_transition(params, controller, duration_s=6.0, seed=0)
    assert r.mode_switches == 1
    assert r.trigger_toggles == 1
    assert r.raw_threshold_crossings > 1  # the noisy signal crosses 2.5 N many times
    assert r.first_contact_s < r.trigger_on_s <= r.switch_times_s[0]
    assert r.state_at_switch["theta_rad"] >= params.pitch_for_force(params.trigger_force_N)
    assert r.causes == causes and r.feasible == (not causes)
    assert (abs(r.final_contact_force_N - r.force_N) > 0.02 * r.force_N) \
        == bool(causes)
    s = r.series
    on = s["mode"] > 0.5
    assert on[-1] and np.all(s["trigger"][on] > 0.5)


def test_transition_is_deterministic_and_seeded(params):
    a = simulate_transition(params, seed=5)
    b = simulate_transition(params, seed=5)
    c = simulate_transition(params, seed=6)
    assert np.array_equal(a.series["measured_force"], b.series["measured_force"])
    assert a.to_dict() == b.to_dict()
    assert not np.array_equal(a.series["measured_force"], c.series["measured_force"])
    assert c.mode_switches == 1


def test_transition_bad_input(params):
    with pytest.raises(AmdesignError, match="noise"):
        simulate_transition(params, noise_N=-1.0)
    with pytest.raises(AmdesignError, match="duration_s = "):
        simulate_transition(params, duration_s=0.0)


def test_transition_on_both_planar_models(params):
    """The default hand-over runs on the x-z-θ model and holds the height; the paper's x-θ
    model keeps its single clean switch (force loop: both end on the force)."""
    xz = simulate_transition(params, "force", duration_s=6.0)
    assert xz.model == "xz" and xz.feasible and xz.mode_switches == 1
    assert 0.0 < xz.max_altitude_error_m < params.altitude_tolerance_m
    assert xz.height_error_min_m <= 0.0 <= xz.height_error_max_m
    assert xz.max_altitude_error_m == max(-xz.height_error_min_m, xz.height_error_max_m)
    paper = simulate_transition(params, "force", duration_s=4.0, model="paper")
    assert paper.model == "paper" and paper.mode_switches == 1 and paper.feasible
    assert paper.max_altitude_error_m == 0.0  # no vertical equation


def test_an_approach_that_never_switches_tumbles_and_is_called_diverged(params):
    """A tool the pose condition never accepts (raised 1 rad in the body): the free-flight
    law keeps leaning into the wall until the vehicle tumbles; the run stops there and is
    called diverged (with the drop named altitude loss, not a climb), instead of running
    on to θ 3.8 rad and a 58.9 m 'altitude loss' as before."""
    r = simulate_transition(params, "paper", tool_pitch_rad=1.0)
    assert r.mode_switches == 0 and r.diverged_at_s is not None
    assert "diverged" in r.causes and "no_touch" in r.causes
    assert r.series["t"][-1] <= r.diverged_at_s < 6.0
    assert np.all(np.abs(r.series["theta"][:-1]) <= 1.2)
    assert ("altitude_loss" in r.causes) == (r.height_error_min_m < -0.1)
    assert ("altitude_error" in r.causes) == (r.height_error_max_m > 0.1)


def test_report_and_cli_run_the_same_free_flight(robot, tmp_path):
    """The report's transition section and `simulate --from-free-flight` call the same
    function with the same inputs (the tool's body elevation at the contact pose, ~0.31
    rad on the default design, the joint-limit check, seed, noise, model, law) and give
    the same run, key for key."""
    import json

    from helpers import runner

    from amdesign.assessment import assess
    from amdesign.cli.app import app
    from amdesign.report.context import ReportContext
    from amdesign.report.sections.contact import transition_section

    ctx = ReportContext(assess(robot), tmp_path)
    report = transition_section(ctx).data["transition"]
    res = runner.invoke(app, ["simulate", "--from-free-flight", "--json"])
    assert res.exit_code == 0, res.output
    cli = json.loads(res.stdout)
    pitch = tool_elevation_rad(robot, ctx.a.planar.config_rad, ctx.a.task.tool_axis)
    assert pitch == pytest.approx(0.3056, abs=1e-3)
    assert cli["contact_config_rad"] == list(ctx.a.planar.config_rad)
    for key, value in report.items():
        assert cli[key] == value, key
    assert report["mode_switches"] == 1


def test_a_diverged_free_flight_states_when_it_stopped_not_its_last_forces():
    """A free flight that tumbled (diverged) has no final force: the table and the report
    say when it stopped (before: 'final force (Eq. 2) 55.94 N' and 'the contact force ends
    at 10.29 N' of a run that never reached contact mode, beside 'Peak thrust demand — N');
    a run that ends in contact states its forces as before."""
    from types import SimpleNamespace

    from amdesign.cli.simulate_cmd import _transition_end as table_end
    from amdesign.report.sections.contact import _transition_end as report_end

    tumbled = {"diverged_at_s": 4.86, "final_force_N": 55.94, "final_contact_force_N": 11.65,
               "max_thrust_demand_N": None, "feasible": False, "force_N": 6.0}
    held = {**tumbled, "diverged_at_s": None, "final_force_N": 8.51,
            "final_contact_force_N": 8.49, "max_thrust_demand_N": 17.2, "feasible": True}
    rows = table_end(SimpleNamespace(**tumbled))
    assert rows == {"final force (Eq. 2) [N]": "— (diverged at 4.86 s)",
                    "final contact force [N]": "— (diverged at 4.86 s)"}
    assert table_end(SimpleNamespace(**held)) == {"final force (Eq. 2) [N]": 8.51,
                                                   "final contact force [N]": 8.49}
    text = report_end(tumbled)
    assert text.startswith("Never in contact mode; the run diverged at 4.86 s")
    assert "11.65" not in text and "—" not in text
    assert report_end(held) == ("Peak thrust demand 17.2 N; the contact force ends at 8.49 N "
                                "of the task's 6 N (feasible as the verdict judges it).")
