"""One task, one contact pose, one verdict: each contradiction of issue 10 as a test.

Every test here fails on the main before issue 10: three contact poses, two friction
coefficients and four forces; commands without a task; findings as parsed text; a
report folder that ignores overrides; stall torque called rated.
"""

from __future__ import annotations

import json
from pathlib import Path

import helpers
import numpy as np
import pytest
from typer.testing import CliRunner

from amdesign.cli.app import app
from amdesign.design import default_design
from amdesign.errors import AmdesignError
from amdesign.verdict import FAIL, OK, WARN, Finding, findings, has_fail

runner = CliRunner()


def _json(args):
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


@pytest.fixture(scope="module")
def docs():
    """The default design through every analysis command (small sample counts)."""
    return {
        "size": _json(["size", "--samples", "3000", "--json"]),
        "statics": _json(["statics", "--json"]),
        "simulate": _json(["simulate", "--duration", "1", "--json"]),
        "workspace": _json(["workspace", "--samples", "3000", "--json"]),
    }


def test_every_json_carries_the_one_task(docs, default_robot):
    task = default_robot.design.task.to_dict()
    for name, doc in docs.items():
        assert doc["task"] == task, name


def test_one_contact_pose_for_sizing_statics_and_simulation(docs):
    """On main: sizing (0, 35, -15)°, statics/simulation (0, 35, -35)°, typical pose a
    third; now one rule and every output names it."""
    pose = docs["size"]["contact_config_rad"]
    assert docs["workspace"]["contact_config_rad"] == pose
    assert docs["statics"]["contact_config_rad"] == pose
    assert docs["simulate"]["contact_config_rad"] == pose
    assert docs["statics"]["config_rad"] == pose
    assert docs["statics"]["equilibrium"]["config_rad"] == pose
    assert docs["simulate"]["params"]["config_rad"] == pose
    assert docs["statics"]["contact_pose"]["in_application_space"] is True


def test_one_friction_coefficient_and_one_force(docs, default_robot):
    """On main: sizing μ = 3.5/6, statics μ = 0.3; load 6 N, controller 8.5 N."""
    t = default_robot.design.task
    assert docs["size"]["load"]["friction_coefficient"] == t.friction_coefficient
    assert docs["statics"]["friction_coefficient"] == t.friction_coefficient
    assert docs["simulate"]["params"]["friction_coefficient"] == t.friction_coefficient
    assert docs["size"]["load"]["force_N"] == t.force_N
    assert docs["simulate"]["params"]["force_N"] == t.force_N
    assert docs["statics"]["equilibrium"]["force_N"] == t.force_N


def test_application_space_reports_its_pitch(docs):
    a = docs["workspace"]["application_space"]
    assert a["attitude"] == "contact" and a["body_pitch_rad"] == pytest.approx(
        docs["size"]["load"]["body_pitch_rad"], rel=1e-12)
    assert a["body_pitch_rad"] > 0.2 and a["area_m2"] != a["area_level_m2"]


def test_task_overrides_are_accepted_by_every_command():
    args = ["--force", "5", "--mu", "0.4", "--wall-normal", "1,0,0", "--tool-axis", "1,0,0",
            "--orientation-tolerance", "0.10471975511965977", "--clearance", "0.04"]
    for cmd in (["size", "--samples", "2000"], ["statics"], ["simulate", "--duration", "0.5"],
                ["workspace", "--samples", "2000"]):
        doc = _json([*cmd, *args, "--json"])
        assert doc["task"]["force_N"] == 5.0 and doc["task"]["friction_coefficient"] == 0.4
        assert doc["task"]["clearance_m"] == 0.04
        assert doc["task"]["orientation_tolerance_rad"] == pytest.approx(0.10471975511965977)
    from amdesign.cli.lazy import load_command

    for cmd in ("report", "optimize", "size", "statics", "simulate", "workspace"):
        flags = {o for p in load_command(cmd).params for o in p.opts}
        for flag in ("--force", "--mu", "--wall-normal", "--tool-axis",
                     "--orientation-tolerance", "--clearance"):
            assert flag in flags, (cmd, flag)


def test_findings_are_typed_and_strict_exits_one(docs):
    for name in ("size", "statics", "simulate", "workspace"):
        for f in docs[name]["findings"]:
            assert f["level"] in (OK, WARN, FAIL)
            assert set(f) == {"level", "code", "subject", "value", "limit", "unit", "figure",
                              "message", "fix"}
    assert any(f["level"] == FAIL for f in docs["size"]["findings"])
    res = runner.invoke(app, ["size", "--samples", "2000", "--strict", "--json"])
    assert res.exit_code == 1 and json.loads(res.stdout)["findings"]
    assert runner.invoke(app, ["size", "--samples", "2000", "--json"]).exit_code == 0
    assert runner.invoke(app, ["workspace", "--samples", "2000", "--strict"]).exit_code == 0


def test_a_feasible_simulation_does_not_hide_weak_servos(docs):
    """On main `simulate` called 8.5 N feasible although the servos cannot hold it; its
    verdict now carries the servo check at the contact pose."""
    f = {(x["code"], x["subject"]): x for x in docs["simulate"]["findings"]}
    assert f[("servo_margin_contact", "joint3")]["level"] == FAIL
    assert runner.invoke(app, ["simulate", "--duration", "0.5", "--strict"]).exit_code == 1
    assert runner.invoke(app, ["statics", "--strict"]).exit_code == 1


def test_verdict_reads_numbers_not_text():
    """The same numbers give the same levels whatever the words around them."""
    sizing = {
        "safety_factor": 1.5, "mode": "worst_case",
        "joints": [{"name": "j", "margin": 1.49, "peak_rating_Nm": 1.49,
                    "torque_total_Nm": 1.0, "servo": "x"}],
        "contact_joints": [{"name": "j", "margin": 1.5, "peak_rating_Nm": 1.5,
                            "torque_total_Nm": 1.0, "servo": "x"}],
        "workspace_joints": [], "load": {"force_N": 2.0},
        "capacity": {"min_over_set_N": 2.0, "min_limiting_joint": "j"},
        "mass_budget": {"arm_kg": 0.5, "payload_limit_kg": 0.4}, "selection": None,
    }
    out = {f.code: f for f in findings(default_design().task, sizing=sizing)}
    assert out["servo_margin"].level == FAIL and out["servo_margin"].value == 1.49
    assert out["servo_margin_contact"].level == OK  # the safety factor itself passes
    assert out["force_capacity"].level == OK
    assert out["mass_budget"].level == FAIL
    assert has_fail(list(out.values()))
    assert not has_fail([Finding(WARN, "x", "y", None, None, "", None, "only a warning")])


def test_the_peak_rating_is_the_stall_torque_and_the_margin_has_no_safety_factor():
    from amdesign.servos import get_servo

    s = get_servo("MKS HV777")
    assert s.continuous_source == "rule"  # the maker gives only stall
    assert s.continuous_torque_Nm == pytest.approx(0.2 * s.peak_torque_Nm, rel=1e-12)
    assert s.peak_torque_Nm == pytest.approx(s.stall_torque_Nm, rel=1e-12)
    doc = _json(["size", "--config", "0,35,-15", "--degrees", "--samples", "2000", "--select",
                 "--force", "1.5", "--json"])
    for j in doc["joints"]:
        assert j["peak_rating_Nm"] == pytest.approx(get_servo(j["servo"]).peak_torque_Nm)
        assert j["margin"] == pytest.approx(j["peak_rating_Nm"] / j["torque_total_Nm"])
    for c in doc["selection"]["joints"]:
        assert c["margin"] == pytest.approx(c["peak_rating_Nm"] / c["required_Nm"])
        assert c["margin"] >= doc["safety_factor"] - 1e-9


def test_report_folder_is_named_after_the_overrides_and_states_them(tmp_path, monkeypatch):
    """A report with a length override, a contact configuration and task options (one
    report for the folder's name and for the options reaching the document: this was two
    reports, here and in test_robot_source): the folder is named after every override,
    the page states each, the options are in the JSON."""
    from amdesign.cli.report_cmd import folder_name

    assert folder_name("m100-rrr", []) == "m100-rrr"
    assert folder_name("m100-rrr", ["--lengths 0.06,0.3,0.2", "--force 6"]) == \
        "m100-rrr__lengths-0.06,0.3,0.2__force-6"
    monkeypatch.chdir(tmp_path)
    res = runner.invoke(app, ["report", "--lengths", "0.06,0.3,0.2", "--samples", "1000",
                              "--grid", "5", "--config", "0,35,-15", "--degrees",
                              "--clearance", "0.08", "--orientation-tolerance", "8",
                              "--force", "6", "--mu", "0.2", "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)  # one JSON document on stdout, naming the page it wrote
    overrides = ["--lengths 0.06,0.3,0.2", "--force 6", "--mu 0.2",
                 "--orientation-tolerance 8 --degrees", "--clearance 0.08",
                 "--config 0,35,-15 --degrees"]
    assert doc["options"]["overrides"] == overrides
    assert doc["folder"] == ("reports/m100-rrr__lengths-0.06,0.3,0.2__force-6__mu-0.2__"
                             "orientation-tolerance-8_--degrees__clearance-0.08__"
                             "config-0,35,-15_--degrees")
    page = (tmp_path / doc["folder"] / "index.html").read_text()
    for stated in overrides:
        assert stated in page, f"the page does not state {stated!r}"
    # the config and task options reach the document
    assert Path(doc["index"]) == Path(doc["folder"]) / "index.html"
    assert (tmp_path / doc["index"]).is_file()
    assert doc["sizing"]["load"]["force_N"] == 6.0
    assert doc["sizing"]["mode"] == "config"
    assert doc["workspace"]["application_space"]["clearance_m"] == 0.08
    np.testing.assert_allclose(doc["sizing"]["config_rad"],
                               np.radians([0, 35, -15]), atol=1e-12)
    # a design file inside the folder the report replaces is refused, not deleted
    inside = tmp_path / doc["folder"] / "mine.toml"
    inside.write_text((tmp_path / doc["folder"] / "robot.urdf").read_text()[:0])
    res = runner.invoke(app, ["report", "--design", str(inside), "--out", doc["folder"]])
    assert res.exit_code != 0 and inside.exists()


def test_old_contact_section_names_its_replacement(tmp_path, default_toml):
    old = default_toml.replace("[task]", "[contact]")
    path = tmp_path / "old.toml"
    path.write_text(old)
    res = runner.invoke(app, ["size", "--design", str(path)])
    assert res.exit_code != 0 and "[task]" in res.output


def test_a_command_s_verdict_says_what_it_does_not_check():
    """A command checks its own analyses: its headline does not say that the design does its
    task when nothing failed there, and names what it left out (the report checks all)."""
    from amdesign.verdict import verdict

    ok = Finding(OK, "workspace_area", "workspace", 1.0, 0.0, "", None, "area fine")
    fail = Finding(FAIL, "servo_margin", "joint3", 0.4, 1.5, "", None, "joint3 short")
    whole = verdict([ok], []).headline
    assert whole == "The design does its task: every check passes."
    # warnings are said beside it (before: "every check passes" above 7 WARNs)
    warn = Finding(WARN, "cog_shift", "arm", 21.0, 20.0, "", None, "CoG shift 21 mm")
    assert verdict([ok, warn, warn], []).headline == (
        "The design does its task: every check passes (no FAIL; 2 warnings below).")
    assert verdict([warn], [], unchecked=("the statics",)).headline.startswith(
        "Every check of this command passes (no FAIL; 1 warning below); it does not check")
    scoped = verdict([ok], [], unchecked=("the servo sizing", "the statics")).headline
    assert "does its task" not in scoped and "every check passes" not in scoped
    assert "does not check the servo sizing or the statics" in scoped
    assert "amdesign report checks them all" in scoped
    v = verdict([ok], [], unchecked=("the statics",))
    assert v.does_task and v.to_dict()["unchecked"] == ["the statics"]  # the JSON says so
    assert verdict([ok], []).to_dict()["unchecked"] == []
    failing = verdict([fail], [], unchecked=("the workspace",)).headline
    assert failing.startswith("The design does not do its task: 1 blocking finding on joint3.")
    assert "does not check the workspace" in failing


def test_a_command_s_verdict_rests_only_on_the_assumptions_its_checks_use(robot):
    """workspace checks no servo (its verdict rests on no rating, safety factor or duty
    cycle), statics the peaks at the contact pose (ratings and safety factor, no duty
    cycle), size both checks (all of them); a servo's mass counts everywhere."""
    a = helpers.assessment(robot, samples=2000)
    names = {scope: {x.name for x in a.verdict(scope, with_fixes=False).assumptions}
             for scope in (("workspace", "contact"), ("contact", "servos", "statics"),
                           ("contact", "sizing"))}
    rated = {"servo ratings", "safety factor"}
    assert not names[("workspace", "contact")] & (rated | {"duty cycle"})
    assert rated <= names[("contact", "servos", "statics")]
    assert "duty cycle" not in names[("contact", "servos", "statics")]
    assert rated | {"duty cycle"} <= names[("contact", "sizing")]
    assert {"force", "friction"} <= names[("workspace", "contact")]
    masses = {n for n in names[("contact", "sizing")] if n.endswith(": mass")}
    assert masses and masses <= names[("workspace", "contact")]


def test_the_headline_counts_blocks_and_says_what_the_other_fails_are():
    """A joint's peak check failing over the application space and at the contact pose is
    one blocking finding; the headline says what the findings' other FAIL is."""
    from amdesign.verdict import verdict

    app_space = Finding(FAIL, "servo_margin", "joint2", 0.9, 1.5, "", None, "over the set")
    at_pose = Finding(FAIL, "servo_margin_contact", "joint2", 1.2, 1.5, "", None, "at pose")
    v = verdict([app_space, at_pose], [])
    assert [f.code for b in v.blocking for f in b.findings] == ["servo_margin"]
    assert v.headline == ("The design does not do its task: 1 blocking finding on joint2. "
                          "The 1 other FAIL in the findings is the same peak check at the "
                          "contact pose.")
    assert "other FAIL" not in verdict([app_space], []).headline


def test_the_servo_fix_headline_says_what_it_did_not_recheck():
    """The servo fix re-assesses the static scopes, not the runs: a verdict blocked by a run
    does not promise that the new servos pass it."""
    from amdesign.sizing.fixes import ServoFix
    from amdesign.verdict import verdict

    fix = ServoFix(["A", "B", "C"], 0.5, 0.017, 0.004, [], "")
    servo = Finding(FAIL, "servo_margin", "joint3", 0.4, 1.5, "", None, "joint3 short")
    run = Finding(FAIL, "simulation_3d", "3-D run", None, None, "", None, "rotor 1 short")
    static_only = verdict([servo], [], None, fix).headline
    assert static_only.endswith("With A / B / C it would: every check passes.")
    blocked = verdict([servo, run], [], None, fix).headline
    assert "every check passes" not in blocked
    assert "the runs that block (3-D run) were not repeated with them" in blocked
    # what the fix is called where it is shown: all only when nothing it leaves blocks
    assert verdict([servo], [], None, fix).servo_fix_label == "fix for all"
    assert verdict([servo, run], [], None, fix).servo_fix_label == "other servos"
    none = ServoFix([], None, None, None, [], "no catalogue servo reaches 14.7 N·m")
    assert verdict([servo], [], None, none).servo_fix_label == "other servos"
    left = ServoFix(["A", "B", "C"], 0.5, 0.017, 0.004, ["the application space is empty"],
                    "")
    assert not left.passes
    assert verdict([servo], [], None, left).servo_fix_label == "other servos"
    # a re-check that passes with warnings says so where the pass is stated
    warned = ServoFix(["A", "B", "C"], 0.5, 0.021, 0.004, [], "",
                      ["arm: CoG shift 21.0 mm > the paper's 20 mm", "joint1: short",
                       "arm: another"], ["arm", "joint1", "arm"])
    assert warned.passes
    v = verdict([servo], [], None, warned)
    assert v.headline.endswith("it would: every check passes (re-checked: no FAIL; 3 warnings).")
    assert v.servo_fix_text.endswith("statics pass with 3 warnings, on arm, joint1)")
    assert "warning" not in verdict([servo], [], None, fix).servo_fix_text


def test_a_given_contact_pose_keeps_the_application_space_check_beside_it(default_robot):
    """A given pose decides the servo verdict (the paper's τ = JᵀF at a stated θ), but the
    worst case over the application space that the default pose's sizing judges is said
    beside it as WARNs, not dropped (before: report --config lost joint3's FAIL and every
    whole-workspace WARN without a word)."""
    import math

    a = helpers.assessment(default_robot, samples=3000)
    given = helpers.assessment(default_robot, samples=3000,
                               config_rad=(0.0, math.radians(35.0), math.radians(-15.0)))
    assert given.sizing.mode == "config" and a.sizing.mode == "worst_case"
    app = given.sizing.application_joints
    assert [j.margin for j in app] == [j.margin for j in a.sizing.joints]
    assert given.sizing.workspace_joints is not None
    warned = {f.subject for f in given.findings(("sizing",))
              if f.code == "servo_margin_application"}
    failed = {f.subject for f in a.findings(("sizing",)) if f.code == "servo_margin"
              and f.level == FAIL}
    assert warned == failed and failed
    assert all(f.level == WARN for f in given.findings(("sizing",))
               if f.code == "servo_margin_application")
    # the force held is judged where the servos are: at the given pose (review)
    cap = next(f for f in given.findings(("sizing",)) if f.code == "force_capacity")
    assert "at the configuration" in cap.message
    assert cap.value == given.sizing.capacity.max_normal_force_N
    # and its fix states the same peak figure (before: 2.87 N judged, 'peak check 2.12 N',
    # the application space's, in its fix)
    assert given.fixes.capacity_peak_N == cap.value
    assert a.fixes.capacity_peak_N == a.sizing.capacity.min_over_set_N
    judged = next(f for f in given.verdict().findings if f.code == "force_capacity")
    assert f"peak check {cap.value:.2f} N" in judged.fix


def test_a_force_held_beyond_the_tool_says_so():
    """The vehicle or the servos may hold more than the tool's spring does before its end
    stop (a task above it is refused): a finding that states such a force says what the
    tool holds (before: 'holds up to 13.53 N' beside a 9.5 N tool)."""
    from amdesign.verdict.stages import statics_findings

    st = {"max_static_force_N": 12.2, "limiting": "T1 > T_max"}
    (above,) = statics_findings(st, 8.5, 9.5)
    assert above.message.endswith("(≥ the task's 8.5 N; the tool's spring holds at most "
                                  "9.50 N before its end stop)")
    (below,) = statics_findings({**st, "max_static_force_N": 9.2}, 8.5, 9.5)
    assert "spring" not in below.message
    (unknown,) = statics_findings(st, 8.5)
    assert "spring" not in unknown.message
    import math

    from amdesign.verdict.stages import beyond_tool

    assert beyond_tool(math.inf, 9.5) == "" and beyond_tool(None, 9.5) == ""
    assert beyond_tool(9.501, 9.5).endswith("at most 9.500 N before its end stop")


def test_a_planar_run_s_subject_is_in_words():
    """The run's subject shows in the verdict's tables ('What already passes'): words,
    not the key (before: 'case_a_force')."""
    from amdesign.verdict.simulations import simulation_finding

    d = {"feasible": True, "thrust_limit_N": 21.0, "max_thrust_demand_N": 17.0}
    assert simulation_finding("case_a_force", d, "c").subject == "case A, force feedback"
    assert simulation_finding("transition", d, "c").subject == "free flight"
    assert simulation_finding("case_z_other", d, "c").subject == "case z other"


def test_the_statics_verdict_does_not_fail_where_the_planar_model_does_not_apply(
        default_robot, monkeypatch):
    """The statics' findings carry the planar model's notes (where L and T_max come from)
    when its parameters exist; where the planar model refuses the robot (its error is the
    simulations' to report), the statics' verdict stands (the default robot has no such
    notes; a robot with some keeps them, from the robot alone: test_wholebody_rotors)."""

    def refuse(*args, **kwargs):
        raise AmdesignError("robot 'x': the CoM x offset lies outside the rotor pair")

    monkeypatch.setattr("amdesign.assessment.planar_params", refuse)
    a = helpers.assessment(default_robot, samples=2000)
    found = a.findings(("statics",))
    assert any(f.code == "static_force" for f in found)
    assert not any(f.code == "contact_model" for f in found)
    assert any(f.code == "static_force" for f in a.findings())  # no runs: not refused
    with pytest.raises(AmdesignError, match="outside the rotor pair"):
        a.findings(("simulations",), simulations={})
