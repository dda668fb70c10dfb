"""`amdesign workspace` through typer's CliRunner: JSON, files, URDFs, bad input."""

import json
from pathlib import Path

import numpy as np
import pytest
import trimesh
from helpers import runner

from amdesign.cli import workspace_cmd
from amdesign.cli.app import app
from amdesign.design import default_design
from amdesign.formatting import angles
from amdesign.robot import example_robot_urdf, robot_from_design
from amdesign.workspace.figures import POSE_LABEL, xz_plot

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
BORINOT = str(example_robot_urdf("borinot_description/urdf/borinot_flying_arm_2.urdf"))
KEYS = ["samples", "seed", "reach_max_m", "reach_min_m", "xz_area_m2", "volume_m3",
        "application_space", "cog_shift_max_m", "cog_shift_config_rad", "cog_bounds_m",
        "manipulability", "structure", "notes"]


def run_json(*args):
    res = runner.invoke(app, ["workspace", *args, "--json"])
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


@pytest.fixture(scope="module")
def default_doc():
    return run_json("--samples", "3000", "--seed", "1")


def test_json_has_every_key_and_the_default_figures(default_doc):
    d = default_doc
    for k in KEYS:
        assert k in d
    for k in ("area_m2", "volume_m3", "x_range_m", "z_range_m", "orientation_tolerance_rad"):
        assert k in d["application_space"]
    assert d["samples"] == 3000 and d["seed"] == 1 and d["structure"] == "yaw+planar"
    assert d["reach_max_m"] == pytest.approx(0.585, abs=1e-9)
    assert 0.0 < d["application_space"]["area_m2"] < d["xz_area_m2"]
    assert d["volume_m3"] == pytest.approx(d["volume_pappus_m3"], rel=2e-3)
    assert 0.005 < d["cog_shift_max_m"] < 0.02
    assert d["application_space"]["orientation_tolerance_rad"] == pytest.approx(
        np.radians(5.0))
    assert set(d["cog_bounds_m"]) == {"x", "y", "z"}
    assert "NaN" not in json.dumps(d)


def test_same_seed_same_document(default_doc):
    assert run_json("--samples", "3000", "--seed", "1") == default_doc
    other = run_json("--samples", "3000", "--seed", "2", "--sampler", "sobol")
    assert other["seed"] == 2 and other["sampler"] == "sobol"
    assert other["reach_max_m"] == pytest.approx(default_doc["reach_max_m"], abs=1e-9)


def test_options_change_the_application_space(default_doc):
    wide = run_json("--samples", "3000", "--seed", "1", "--orientation-tolerance", "15",
                    "--degrees", "--clearance", "0.0")
    assert wide["application_space"]["area_m2"] > default_doc["application_space"]["area_m2"]
    assert wide["application_space"]["clearance_m"] == 0.0


def test_out_folder_gets_figures_mesh_and_samples(tmp_path):
    d = run_json("--samples", "2000", "-o", str(tmp_path))
    names = sorted(p.split("/")[-1] for p in d["files"])
    assert names == ["cog_shift.png", "samples.npz", "workspace.glb", "workspace.stl",
                     "workspace_3d.png", "workspace_xz.png"]
    for png in ("workspace_xz.png", "cog_shift.png", "workspace_3d.png"):
        assert (tmp_path / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    mesh = trimesh.load(tmp_path / "workspace.stl")
    assert mesh.volume == pytest.approx(d["volume_m3"], rel=1e-6)
    z = np.load(tmp_path / "samples.npz")
    assert z["q"].shape == (2000, 3) and z["p_ee_body"].shape == (2000, 3)
    assert int(z["application"].sum()) == d["application_space"]["sampled_configs"]
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temp files


def test_any_urdf_works_and_says_its_structure(tmp_path):
    d = run_json("--urdf", BORINOT, "--ee-frame", "flying_arm_2__ee", "--samples", "2000",
                 "-o", str(tmp_path))
    assert d["structure"] == "general" and d["positional_rank"] == 2
    assert d["volume_m3"] == 0.0 and "zero" in d["volume_method"]
    # level body: the arm reaches the wall square; pressing the default task's 8.5 N the
    # light borinot pitches by ~0.5 rad, past what its two pitch joints bring back
    a = d["application_space"]
    assert d["xz_area_m2"] > 0.05 and a["area_level_m2"] > 0.0
    assert a["body_pitch_rad"] > 0.2 and a["area_m2"] >= 0.0
    assert any("general" in n for n in d["notes"])
    assert d["manipulability"]["kind"].endswith("sqrt(det(J^T J))")


def test_human_output_is_a_table():
    res = runner.invoke(app, ["workspace", "--samples", "1000"])
    assert res.exit_code == 0
    assert "reach max" in res.stdout and "CoG shift max" in res.stdout


def test_the_rejected_samples_and_the_accepted_ones_add_up(default_doc):
    """The table's rejections (orientation, clearance, thrust, collision) and the
    accepted samples make up every sample drawn (thrust was missing: the new-user review
    found 87 of the default design's 200,000 unaccounted)."""
    res = runner.invoke(app, ["workspace", "--samples", "3000", "--seed", "1"])
    rows = [line for line in res.stdout.splitlines() if "rejected:" in line]
    assert "orientation / clearance" in rows[0] and "thrust / collision" in rows[1]
    counts = [int(v) for row in rows for v in row.split()[-3::2]]
    diag = default_doc["application_space"]["diagnosis"]
    assert counts == [diag["orientation_failed"], diag["clearance_failed"],
                      diag["thrust_failed"], diag["collision_failed"]]
    assert sum(counts) + diag["accepted"] == diag["samples"] == 3000


def test_the_one_contact_pose_in_the_table_the_json_and_the_figure(default_doc, tmp_path,
                                                                  monkeypatch):
    """The command names the assessment's one contact pose (the report's), not the workspace
    analysis's own 'typical' pose (issue 27: two poses for one quantity): the table's row,
    the JSON (no 'typical' pose left in it) and the pose ``-o``'s figures draw (with
    POSE_LABEL, at the tool tip there); with no application space the fallback pose is
    said to be one and not drawn."""
    q = default_doc["contact_config_rad"]
    assert not [k for k in default_doc["application_space"] if k.startswith("typical")]
    res = runner.invoke(app, ["workspace", "--samples", "3000", "--seed", "1"])
    row = next(line for line in res.stdout.splitlines() if line.strip().startswith(
        "contact pose"))
    assert angles(q) in row and "typical" not in res.stdout
    drawn = []
    monkeypatch.setattr(workspace_cmd, "write_all",
                        lambda result, robot, tmp: drawn.append(result) or [])
    assert runner.invoke(app, ["workspace", "--samples", "3000", "--seed", "1", "-o",
                               str(tmp_path / "a")]).exit_code == 0
    robot = robot_from_design(default_design())
    (result,) = drawn
    assert list(result.typical_config_rad) == q
    fig = xz_plot(result, robot)
    pose = next(line for line in fig.axes[0].get_lines() if line.get_label() == POSE_LABEL)
    tip = robot.ee_placement(np.asarray(q)).translation
    assert pose.get_xdata()[-1] == pytest.approx(tip[0], abs=1e-9)
    assert pose.get_ydata()[-1] == pytest.approx(tip[2], abs=1e-9)
    # hextilt: no application space, its contact pose the neutral fallback
    hextilt = ["workspace", "--design", str(EXAMPLES / "hextilt.toml"), "--samples", "2000"]
    text = " ".join(runner.invoke(app, hextilt).stdout.split())
    assert "contact pose (0.000, 0.000, 0.000, 0.000, 0.000) rad (application space " \
           "empty: the neutral pose)" in text
    drawn.clear()
    runner.invoke(app, [*hextilt, "-o", str(tmp_path / "h")])
    assert drawn[0].typical_config_rad is None  # nothing drawn as a contact


@pytest.mark.parametrize("args,needle", [
    (["--samples", "0"], "--samples"),
    (["--sampler", "halton"], "--sampler"),
    (["--orientation-tolerance", "0"], "--orientation-tolerance"),
    (["--clearance", "-0.1"], "clearance"),
    (["--urdf", BORINOT], "--ee-frame"),
    (["--urdf", BORINOT, "--ee-frame", "nope"], "nope"),
    (["--lengths", "0.1,0.2"], "--lengths"),
])
def test_bad_input_is_one_line_and_nonzero(args, needle):
    res = runner.invoke(app, ["workspace", *args, "--samples", "100"] if "--samples" not in
                        args else ["workspace", *args])
    assert res.exit_code != 0
    assert "Traceback" not in res.output
    assert needle in res.output
    assert res.stdout.strip() == "" or res.stdout.count("\n") <= 3
