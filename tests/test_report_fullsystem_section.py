"""The report's full-system section: the paper's cases under the three models, the friction
study, the envelope and the recommended approach (issues 11, 25)."""

from __future__ import annotations

import json

import helpers
import pytest

from amdesign.fullsystem.cases import CASE_A
from amdesign.fullsystem.wholebody.scenario import Scenario
from amdesign.fullsystem.wholebody.touchdown import run_touchdown
from amdesign.report import fullsystem_section as section_mod
from amdesign.report.fullsystem_section import envelope_size, fullsystem_section


@pytest.fixture(scope="module")
def quick(robot, tmp_path_factory):
    """The section of a quick report (grid 8: no envelope), with a short scenario and 1 s
    touch-downs (their physics is tested with the models; here: the section)."""
    folder = tmp_path_factory.mktemp("fullsystem")
    mp = pytest.MonkeyPatch()
    mp.setattr(section_mod, "SCENARIO", Scenario(hover_s=0.1, gap_m=0.02, press_s=0.2,
                                                   hold_s=0.2, retract_s=0.1))
    mp.setattr(section_mod, "TOUCHDOWN_S", 1.0)
    try:
        yield folder, fullsystem_section(helpers.assessment(robot), folder, sweep_grid=8)
    finally:
        mp.undo()


def test_models_table_has_the_three_models_for_both_cases(robot, quick):
    """Cases A and B under paper, xz and 3d (the 3-D touch-down from the same state, per
    rotor, with the servos' applied peak and RMS), then the scenario row; the data holds
    what the 3-D touch-down gives; verdicts in words, codes in the data."""
    _, (sections, _, data, _) = quick
    table = sections[0].tables[0]
    assert [r[:2] for r in table.rows[:6]] == [
        ["case A", "paper"], ["case A", "xz"], ["case A", "3d (force law)"],
        ["case B", "paper"], ["case B", "xz"], ["case B", "3d (force law)"]]
    assert table.rows[6][0] == "3-D scenario"
    assert "per rotor" in table.rows[2][4] and "per side" in table.rows[1][4]
    a3 = data["fullsystem"]["models"]["case_a_3d"]
    direct = run_touchdown(robot, CASE_A, 1.0, q_contact=helpers.q_contact(robot),
                           task=robot.design.task)
    assert a3["thrust_per"] == "rotor"
    assert a3["max_thrust_demand_N"] == direct.rotor_thrust_demand_max_N
    assert a3["servo_torque_peak_Nm"] == direct.servo_torque_peak_Nm
    assert a3["causes"] == direct.causes and a3["feasible"] == direct.feasible
    # the default design's servos cannot hold the task at rest (μ F down): a named result
    assert "servo_torque" in a3["causes"]
    assert "_" not in table.rows[2][-1]
    # each 3-D verdict says where its causes were found: in the run, or only in the
    # statics at rest (with the task's full friction: the run's hold needs less)
    for row, r in ((table.rows[2], direct),):
        verdict = row[-1]
        assert verdict.startswith("infeasible: ")
        assert ("in the run: " in verdict) == bool(r.run_causes)
        assert ("in the statics at rest: " in verdict) == bool(
            set(r.static_causes) - set(r.run_causes))
    detail = direct.cause_details["servo_torque"]["where"]
    mu_F = robot.design.task.friction_coefficient * robot.design.task.force_N
    assert detail.endswith(f"at rest pressing 8.5 N with {mu_F:.3g} N of friction downward")


def test_section_on_a_quick_report_is_complete_and_json(quick):
    """A quick report's grid (8) runs no envelope and says how to get one; the section still
    writes every figure it lists, explains case A with the tip's speed along the wall and
    the μ = 0 run, and its data is JSON."""
    assert envelope_size(8) == (0, 0, 0) and envelope_size(40) == (3, 3, 6)
    assert envelope_size(12) == (1, 0, 0)
    folder, (sections, findings, data, files) = quick
    for f in files:
        assert (folder / f).stat().st_size > 1000, f
    assert "figures/animation3d.gif" in files
    assert (folder / "figures/animation3d.gif").read_bytes()[:6] == b"GIF89a"
    text = " ".join(sections[0].paragraphs)
    fs = data["fullsystem"]
    study = fs["friction_study"]
    assert f"{study['tip_tangential_speed_m_s']:.2f} m/s" in text
    assert 0.3 < study["tip_tangential_speed_m_s"] < 0.8
    assert study["without_friction"]["friction_coefficient"] == 0.0
    assert fs["envelope"] is None and "--sweep xdot0,theta0,thetadot0" in text
    json.dumps(data, allow_nan=False)
    assert all(f.message and "_" not in f.message.split(".")[0] for f in findings)


def test_a_wall_the_3d_model_does_not_simulate_is_said_not_failed(tmp_path):
    """A task on a side wall: the section says the 3-D model refused it (its one-line
    reason) with a WARN finding, and the report goes on."""
    from amdesign.assessment import assess
    from amdesign.design import default_design, design_from_dict
    from amdesign.report.context import ReportContext
    from amdesign.robot import robot_from_design

    d = default_design().model_dump()
    d["task"]["wall_normal"] = [0.0, 1.0, 0.0]
    robot = robot_from_design(design_from_dict(d))
    part = section_mod.fullsystem_part(ReportContext(assess(robot), tmp_path))
    (text,) = part.sections[0].paragraphs
    assert "wall_normal = 0,1,0" in text and "1,0,0" in text and "\n" not in text
    assert [f.level for f in part.findings] == ["WARN"] and part.files == []


def test_the_envelope_is_asked_for_not_run_by_default(robot, monkeypatch):
    """At the default sweep grid (40) the envelope and the approach search run only with
    ``report --envelope`` (they were most of a default report's CPU): without it the
    section says how to get them and runs nothing."""
    import amdesign.assessment_3d as stages_3d
    import amdesign.report.fullsystem_section as fs

    monkeypatch.setattr(stages_3d, "run_envelope",
                        lambda *a, **k: pytest.fail("the envelope ran"))
    part = fs._envelope_part(helpers.assessment(robot, sweep_grid=40), 40, None)
    assert part["data"] == {"envelope": None, "approach": None}
    assert "not asked for" in part["paragraph"] and "report --envelope" in part["paragraph"]
    asked = helpers.assessment(robot, sweep_grid=40, envelope=True)
    assert asked.options.envelope and fs.envelope_size(asked.options.sweep_grid)[0] > 0
    # at a grid too small for an envelope the reason is the one that holds: not asked for,
    # or (asked for) the grid
    small = fs._envelope_part(helpers.assessment(robot, sweep_grid=10), 10, None)
    assert "not asked for" in small["paragraph"] and "grid" not in small["paragraph"]
    small_asked = fs._envelope_part(helpers.assessment(robot, sweep_grid=10, envelope=True),
                                    10, None)
    assert "not run at this report's sweep grid (10; from 12 up)" in small_asked["paragraph"]


def test_steady_table_and_its_data_hold_both_statics(quick):
    """The steady-contact table's two statics columns are in the data as well (before: the
    friction-down one was in the table only), the title states each solve's convergence,
    and the friction-down column is the data's, value for value."""
    _, (sections, _, data, _) = quick
    table = next(t for t in sections[0].tables if t.caption.startswith("3-D steady contact"))
    steady = data["fullsystem"]["steady_contact"]
    down = steady["equilibrium_friction_down"]
    assert down["friction_coefficient"] > 0.0 and steady["equilibrium"][
        "friction_coefficient"] == 0.0
    assert "(μ = 0), converged in" in table.caption and "(friction down)" in table.caption
    col = table.header.index("statics, friction down")
    rotor = [r for r in table.rows if r[0].startswith("rotor ")]
    # four significant digits in the table
    assert [float(r[col]) for r in rotor] == pytest.approx(down["rotor_thrusts_N"], rel=5e-4)
