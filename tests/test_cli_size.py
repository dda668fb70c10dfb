"""`amdesign size` through typer's CliRunner: exit codes, JSON, human output, bad input."""

from __future__ import annotations

import json

import helpers
import pytest
from helpers import runner

from amdesign.cli.app import app
from amdesign.robot import example_robot_urdf

PAPER = ["size", "--config", "0,35,-15", "--degrees"]


def run(args):
    return runner.invoke(app, args)


def test_paper_config_json():
    res = run([*PAPER, "--force", "6", "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)  # exactly one JSON document
    # the torques are the library's at the same task (6 N, the design's mu, contact pitch)
    from amdesign.design import default_design
    from amdesign.robot import robot_from_design
    from amdesign.sizing.rating import size_at_config

    robot = robot_from_design(default_design())
    ref = size_at_config(robot, doc["config_rad"], helpers.load_case(robot, 6.0))
    assert [j["torque_total_Nm"] for j in doc["joints"]] == pytest.approx(
        [j.torque_total_Nm for j in ref], rel=1e-12)
    assert doc["task"]["force_N"] == 6.0
    assert doc["contact_config_rad"] == pytest.approx(doc["config_rad"])
    for j in doc["joints"]:
        for key in ("name", "torque_contact_Nm", "torque_gravity_Nm", "torque_total_Nm",
                    "servo", "peak_rating_Nm", "margin", "ok"):
            assert key in j
    assert doc["config_rad"] == pytest.approx([0.0, 0.610865, -0.261799], abs=1e-5)
    assert doc["load"]["force_N"] == 6.0
    assert doc["load"]["friction_force_N"] == pytest.approx(3.5, rel=1e-9)
    assert "wall_normal" in doc["load"]
    assert doc["capacity"]["max_normal_force_N"] > 0
    assert set(doc["mass_budget"]) >= {"arm_kg", "payload_limit_kg", "margin_kg"}
    assert doc["mass_budget"]["arm_kg"] == pytest.approx(0.327, abs=0.005)
    assert "selection" not in doc
    fails = [f for f in doc["findings"] if f["level"] == "FAIL"]
    assert any(f["code"] == "servo_margin" and f["subject"] == "joint3" for f in fails)
    for f in doc["findings"]:
        assert set(f) == {"level", "code", "subject", "value", "limit", "unit", "figure",
                          "message", "fix"}


def test_worst_case_with_select_json():
    res = run(["size", "--samples", "3000", "--seed", "2", "--select", "--force", "1.5",
               "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["mode"] == "worst_case"
    assert doc["application_space"]["size"] > 0
    assert len(doc["workspace_joints"]) == 3
    sel = doc["selection"]
    assert sel["feasible"] and sel["verified"]
    assert len(sel["joints"]) == 3
    # worst over the application space is no larger than over the whole workspace
    for a, w in zip(doc["joints"], doc["workspace_joints"], strict=True):
        assert a["torque_total_Nm"] <= w["torque_total_Nm"] + 1e-12


def test_human_output_says_insufficient():
    res = run(PAPER)
    assert res.exit_code == 0, res.output
    assert "FAIL" in res.stdout and "HS-77BB" in res.stdout and "> its peak rating" in res.stdout
    assert "Force capacity" in res.stdout


def test_the_application_space_title_counts_samples_and_grid_points_apart():
    """The worst-case table's title: the configurations it searched are the samples that
    passed and the region grid's points (907 = 113 of 200,000 samples + 794 grid points on
    the default design): not '907 of 200000 samples'."""
    doc = json.loads(run(["size", "--samples", "3000", "--json"]).stdout)
    a = doc["application_space"]
    assert 0 < a["sampled"] < a["size"] and a["samples"] == 3000
    text = " ".join(run(["size", "--samples", "3000"]).stdout.split())
    assert (f"({a['size']} configurations: {a['sampled']} of 3000 samples, seed 0, and "
            f"{a['size'] - a['sampled']} grid points;") in text


def test_urdf_uses_effort_limits():
    urdf = example_robot_urdf("borinot_description/urdf/borinot_flying_arm_2.urdf")
    res = run(["size", "--urdf", str(urdf), "--ee-frame", "flying_arm_2__ee",
               "--config", "0.3,-0.2", "--wall-normal", "1,0,0", "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert [j["servo"] for j in doc["joints"]] == [None, None]
    assert [j["peak_rating_Nm"] for j in doc["joints"]] == pytest.approx([2.5, 2.5])


def test_figures(tmp_path):
    res = run(["size", "--samples", "2000", "-o", str(tmp_path), "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert len(doc["figures"]) == 3
    for name in ("joint1", "joint2", "joint3"):
        png = tmp_path / f"torque_map_{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "args, needle",
    [
        (["size", "--wall-normal", "0,0,0"], "non-zero"),
        (["size", "--wall-normal", "1,x,0"], "--wall-normal"),
        (["size", "--tool-axis", "0,0,0"], "--tool-axis"),
        (["size", "--force", "-1"], "--force"),
        (["size", "--mu", "-2"], "--mu"),
        (["size", "--clearance", "-0.1"], "--clearance"),
        (["size", "--config", "0,1"], "expected 3 joint values"),
        (["size", "--config", "a,b,c"], "--config"),
        (["size", "--config", "0,35,-15", "--degrees", "--select", "--urdf", "x.urdf"],
         "--ee-frame"),
        (["size", "--config", "0,200,0", "--degrees"], "outside the joint limits"),
        (["size", "--samples", "0"], "--samples"),
        (["size", "--orientation-tolerance", "0"], "--orientation-tolerance"),
    ],
)
def test_bad_input_one_line_error(args, needle):
    res = run([*args, "--json"])
    assert res.exit_code != 0
    assert json.loads(res.stdout) == {"error": res.stderr.strip().removeprefix("error: ")}
    err = res.stderr.strip()
    assert len(err.splitlines()) == 1, err
    assert needle in err
    assert "Traceback" not in res.output


def test_json_stdout_is_clean_at_fd_level():
    """HiGHS prints a banner from C; the real stdout must still hold only the JSON document."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    src = str(Path(__file__).resolve().parents[1] / "src")
    env = {**os.environ, "PYTHONPATH": src}
    proc = subprocess.run(
        [sys.executable, "-c", "from amdesign.cli.app import app; app()", "size", "--config",
         "0,35,-15", "--degrees", "--select", "--force", "1.5", "--json"],
        capture_output=True, text=True, env=env, timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert doc["selection"]["feasible"]


def test_the_torque_columns_add_up():
    """contact + gravity ± = total in every row of the joint tables, and the JSON keeps the
    signed g(q) with the exact worst case (before: an unsigned-looking gravity column that
    the total subtracted, 4.28 + 0.29 against 4.00)."""
    import re

    res = runner.invoke(app, ["size", "--samples", "3000"])
    assert res.exit_code == 0, res.output
    rows = re.findall(r"^ (joint\d)\s+.*?\s(-?\d+\.\d\d)\s+(-?\d+\.\d\d)\s+(-?\d+\.\d\d)\s+"
                      r"\d+\.\d\d\s+(?:yes|NO)\s*$", res.stdout, re.M)
    assert len(rows) >= 6, res.stdout  # the application space's and the workspace's
    for _, contact, share, total in rows:
        assert float(contact) + float(share) == pytest.approx(float(total), abs=0.011)
    assert "gravity ± = total − contact" in " ".join(res.stdout.split())
    doc = json.loads(runner.invoke(app, ["size", "--samples", "3000", "--json"]).stdout)
    printed = {name: float(share) for name, _, share, _ in rows[:len(doc["joints"])]}
    for j in doc["joints"]:  # the JSON's share is the printed column, to its digits
        assert j["torque_gravity_share_Nm"] == pytest.approx(
            j["torque_total_Nm"] - j["torque_contact_Nm"], abs=1e-12)
        assert round(j["torque_gravity_share_Nm"], 2) + 0.0 == printed[j["name"]]


def test_the_selection_table_keeps_each_servo_s_words_whole():
    """Eight columns in 80: each selected servo's name wraps at its spaces at most (before:
    'Dynamixe / l / MX-64AT')."""
    args = ["size", "--samples", "1000", "--select"]
    doc = json.loads(runner.invoke(app, [*args, "--json"]).stdout)
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    table = res.stdout[res.stdout.index("Servo selection"):].split("\n\n", 2)[1]
    words = {w for ln in table.splitlines() for w in ln.split()}
    for j in doc["selection"]["joints"]:
        assert set(j["servo"].split()) <= words, j["servo"]
