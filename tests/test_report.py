"""The report: builds on the default design (a third-party URDF's report: test_robot_source),
references only files it wrote, round-trips its JSON, agrees with the analyses, and loads
in a browser."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from helpers import QUICK, check_report_folder
from typer.testing import CliRunner

from amdesign.assessment import assess
from amdesign.cli.app import app
from amdesign.errors import AmdesignError
from amdesign.fullsystem.planar.simulate import CASE_A, CASE_B, simulate
from amdesign.report.writer import MARKER, write_report_folder
from amdesign.results import jsonable


@pytest.fixture(scope="module")
def default_report(quick_report):
    """The shared quick report (shared_fixtures.py), as (folder, document)."""
    return quick_report.folder, quick_report.doc


def test_default_report_files(default_report):
    folder, doc = default_report
    parser = check_report_folder(folder)
    for section in ("design", "workspace", "cog", "sizing", "statics", "simulation",
                    "transition", "feasibility"):
        assert section in parser.ids
    assert sorted(doc.files) == doc.files
    for rel in doc.files:
        assert (folder / rel).is_file(), rel
    assert not [p for p in folder.parent.iterdir() if p.name.startswith(".")], "temp left"


def test_report_json_round_trips(default_report):
    folder, doc = default_report
    on_disk = json.loads((folder / "report.json").read_text())
    assert on_disk == json.loads(json.dumps(jsonable(doc.to_dict())))
    # the name and the design section's numbers under keys of their own
    assert on_disk["design_name"] == "m100-rrr"
    assert set(on_disk["design"]) >= {"mass_budget", "dh"}


def test_report_agrees_with_the_analyses(default_report, default_robot):
    """report.json holds the stages of an assessment with the same options, computed anew."""
    folder, _ = default_report
    rep = json.loads((folder / "report.json").read_text())
    a = assess(default_robot, options=QUICK)  # a new assessment, not the report's
    ws = a.workspace.to_dict()
    for key in ("reach_max_m", "xz_area_m2", "volume_m3", "cog_shift_max_m"):
        assert rep["workspace"][key] == pytest.approx(ws[key], rel=1e-12)
    sz = a.sizing.to_dict()
    for x, y in zip(rep["sizing"]["joints"], sz["joints"], strict=True):
        assert x["torque_total_Nm"] == pytest.approx(y["torque_total_Nm"], rel=1e-12)
    assert rep["sizing"]["selection"]["joints"] == sz["selection"]["joints"]
    params = a.planar
    for key, case in (("case_a_paper", CASE_A), ("case_b_paper", CASE_B)):
        sim = simulate(params, case, "paper", model="paper").to_dict()
        got = rep["simulation"][key]
        assert got["max_thrust_demand_N"] == pytest.approx(sim["max_thrust_demand_N"])
        assert got["feasible"] == sim["feasible"]
    # one contact pose everywhere: the report names it and statics/simulation use it
    assert rep["contact_config_rad"] == rep["sizing"]["contact_config_rad"]
    assert rep["statics"]["config_rad"] == rep["contact_config_rad"]
    assert list(params.config_rad) == pytest.approx(rep["contact_config_rad"], abs=0)
    assert rep["task"] == default_robot.design.task.to_dict()


def test_default_report_findings_name_the_paper_servo_shortfall(default_report):
    folder, doc = default_report
    fails = [f for f in doc.findings if f.level == "FAIL"]
    hs77 = [f for f in fails if f.code == "servo_margin" and f.subject == "joint3"]
    assert hs77 and "HS-77BB" in hs77[0].message and hs77[0].value < hs77[0].limit
    for f in doc.findings:  # each joint's finding points at that joint's torque map
        if f.code.startswith("servo_margin"):
            assert f.figure == f"fig-torque_map_{f.subject}"
    on_disk = json.loads((folder / "report.json").read_text())["findings"]
    assert [f["code"] for f in on_disk] == [f.code for f in doc.findings]
    for f in on_disk:
        assert {"level", "code", "subject", "value", "limit", "unit", "message"} <= set(f)


def test_report_never_replaces_a_folder_of_other_files(tmp_path):
    folder = tmp_path / "thesis"
    folder.mkdir()
    (folder / "thesis.txt").write_text("years of work")
    called = []
    with pytest.raises(AmdesignError, match="not an amdesign report"):
        write_report_folder(folder, lambda tmp: called.append(tmp))
    assert called == [], "the check must come before any work"
    assert (folder / "thesis.txt").read_text() == "years of work"


def test_failed_build_leaves_nothing_and_keeps_the_old_report(tmp_path):
    folder = tmp_path / "rep"
    folder.mkdir()
    (folder / "keep.txt").write_text("old")
    (folder / MARKER).write_text("an earlier report")

    def boom(tmp: Path):
        (tmp / "half.png").write_bytes(b"x")
        raise AmdesignError("stop here")

    with pytest.raises(AmdesignError):
        write_report_folder(folder, boom)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rep"]
    assert (folder / "keep.txt").read_text() == "old"


def test_cli_report_bad_options(tmp_path):
    """A bad option is one line and nothing is written (``report --json``'s document:
    test_verdict's report with config and task options)."""
    runner = CliRunner()
    res = runner.invoke(app, ["report", "-o", str(tmp_path / "x"), "--grid", "1"])
    assert res.exit_code != 0
    assert "--grid" in res.output and "Traceback" not in res.output
    assert not (tmp_path / "x").exists()


def test_report_loads_in_a_browser(default_report):
    from browser import find_chromium, load_page

    chromium = find_chromium()
    if chromium is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is not installed; .ci/run installs Debian's chromium")
        pytest.skip("chromium is not installed")
    folder, _ = default_report
    page = load_page(folder / "index.html", chromium)
    assert page.errors == []
    assert page.images, "no images on the page"
    broken = [i["src"] for i in page.images if not (i["complete"] and i["width"] > 0)]
    assert broken == []
    assert page.title.startswith("amdesign report")


def test_report_with_optimization_section(optimized_report):
    """``report --optimize``: the shared report of optimize's recommended design file
    (shared_fixtures.py's ``optimized_report``: ``--samples 3000 --grid 5 --optimize --optimize-grid
    3``, under ``--strict`` for test_cli_optimize; the design is the default's lengths with
    the servos the optimiser chose)."""
    res, out = optimized_report.report, optimized_report.report_folder
    assert res.exit_code == 0, res.output
    parser = check_report_folder(out)
    assert "optimization" in parser.ids
    assert "figures/pareto.png" in parser.src and "figures/map.png" in parser.src
    rep = json.loads((out / "report.json").read_text())
    opt = rep["optimization"]
    assert opt["evaluated"] == 9  # 3 x 3 over (l2, l3); the design itself is the reference
    # the recommendation is re-checked at the report's --samples, and the report says so
    assert opt["options"]["verify_samples"] == 3000
    # the grid holds the design itself, which passes with the servos chosen for it
    assert opt["best"] is not None
    assert opt["verified"]["samples"] == 3000
    md = (out / "report.md").read_text()
    assert "re-assessed at 3000 samples" in md.lower()
    # one break point per tolerance the task implies, each stated with its value in use
    points = {b["parameter"]: b for b in opt["break_points"]}
    assert set(points) == {"area_tolerance", "band_tolerance_m", "cog_limit_m"}
    for b in points.values():
        assert "in use" in b["text"] and b["holds_from"] is not None
        assert b["text"].split(": ", 1)[1][:40] in md
    for rel in opt["files"]:
        assert (out / rel).is_file(), rel
    assert (out / "figures" / "best_design.toml").is_file()


def test_report_optimize_needs_a_design(tmp_path, borinot_path):
    res = CliRunner().invoke(app, ["report", "-o", str(tmp_path / "x"), "--urdf",
                                   str(borinot_path), "--ee-frame", "flying_arm_2__ee",
                                   "--optimize"])
    assert res.exit_code != 0 and "--optimize" in res.output
    assert not (tmp_path / "x").exists()


def test_a_header_is_aligned_as_its_column():
    """Text columns are left-aligned under a left-aligned header, number columns under a
    right-aligned one (before: every header but the first was right-aligned, over text
    too); a missing '—' does not make a text column a number one."""
    import re

    from amdesign.report.document import ReportDocument, Section, Table
    from amdesign.report.writer import render_html

    t = Table("t", ["joint", "servo", "torque N·m", "note"],
              [["joint1", "MKS HV777", "3.02", "—"], ["joint2", "Hitec HS-77BB", "—", "held"],
               ["joint3", "Dynamixel XM430", "-0.5", "slides"]])
    assert t.text_columns == [True, True, False, True]
    doc = ReportDocument(title="t", design="d", sections=[Section("s", "S", tables=[t])],
                         findings=[], data={}, files=[])
    head = re.search(r"<thead><tr>(.*?)</tr></thead>", render_html(doc)).group(1)
    assert re.findall(r"<th( class=\"text\")?>", head) == [' class="text"', ' class="text"',
                                                            "", ' class="text"']


def test_the_contact_pose_rule_is_stated_in_full_twice_and_referred_to_elsewhere(
        default_report):
    """The searched contact pose's rule (three lines of text) in full where the reader meets
    the pose first: the verdict's finding and the section that reconciles the models; the
    side view and the sizing refer to it (before: in full four times in report.md, more
    in the HTML's captions)."""
    from amdesign.contact import RULE
    from amdesign.report.context import POSE_SECTION

    folder, doc = default_report
    md = (folder / "report.md").read_text()
    assert md.count(RULE) == 2
    reconcile = next(s for s in doc.sections if s.id == "reconcile")
    assert reconcile.title == POSE_SECTION and RULE in " ".join(reconcile.paragraphs)
    refer = f"the rule in full under '{POSE_SECTION}'"
    for sid in ("design", "sizing"):
        text = " ".join(next(s for s in doc.sections if s.id == sid).paragraphs)
        assert refer in text and RULE not in text, sid


def test_each_planar_run_names_its_model(default_report):
    """The touch-down cases run the paper's x–θ model and the free flight the x–z–θ one;
    each finding and caption says which (a user met 'case A feasible' here and
    'infeasible' from `amdesign simulate`, whose default is x–z–θ)."""
    _, doc = default_report
    sims = [f for f in doc.findings if f.message.startswith(("Paper case", "Free flight"))]
    assert len(sims) >= 3
    for f in sims:
        assert "x–θ model" in f.message or "x–z–θ model" in f.message, f.message


def test_every_servo_peak_finding_has_its_table_in_the_sizing_section(default_report):
    """A verdict's servo numbers can be traced: each peak-check finding (over the
    application space, at the contact pose, over the whole workspace) has a table in the
    sizing section whose row for that joint shows the same margin (before: the contact
    pose's margins and the whole-workspace WARNs appeared in the verdict only)."""
    from amdesign.formatting import margin

    _, doc = default_report
    sizing = next(s for s in doc.sections if s.id == "sizing")
    caption = {"servo_margin": "Peak check over the application space",
               "servo_margin_contact": "Peak check at the contact pose",
               "servo_margin_workspace": "Peak check over the whole workspace"}
    seen = set()
    for f in doc.findings:
        if f.code not in caption:
            continue
        table = next(t for t in sizing.tables if t.caption.startswith(caption[f.code]))
        row = next(r for r in table.rows if r[0] == f.subject)
        assert row[table.header.index("margin")] == margin(f.value), (f.code, f.subject)
        seen.add(f.code)
    assert seen == set(caption)  # the quick report states all three


def test_the_free_flight_finding_s_numbers_are_in_its_section(default_report):
    """The verdict's free-flight finding ('ends at 6.64 N of 8.5 N') can be read in the
    free-flight section with the same digits (before: the section had no final force)."""
    import re

    _, doc = default_report
    finding = next(f for f in doc.findings if f.message.startswith("Free flight"))
    text = " ".join(next(s for s in doc.sections if s.id == "transition").paragraphs)
    m = re.search(r"ends at (\d+\.\d\d) N of (\S+) N", finding.message)
    if m is None:  # only a feasible free flight states no final force in its finding
        assert finding.level == "OK", finding.message
    else:
        assert f"ends at {m.group(1)} N of the task's {m.group(2)} N" in text
