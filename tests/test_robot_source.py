"""Design files around a URDF (``[robot]``) and the shipped examples, end to end."""

from __future__ import annotations

import html
import json
from pathlib import Path

import numpy as np
import pytest
from chains import SIX_DOF, chain_urdf
from helpers import check_report_folder
from typer.testing import CliRunner

from amdesign.cli.app import app
from amdesign.design import load_design
from amdesign.errors import DesignError
from amdesign.report.provenance import provenance
from amdesign.robot import example_robot_urdf, load_robot, robot_from_design
from amdesign.robot_source import unread_with_urdf

EXAMPLES = Path(__file__).parent.parent / "examples"
runner = CliRunner()


def _design(tmp_path, robot: str, extra: str = "") -> Path:
    (tmp_path / "arms").mkdir(exist_ok=True)
    (tmp_path / "arms" / "six.urdf").write_text(chain_urdf(SIX_DOF, name="six"))
    path = tmp_path / "mine.toml"
    path.write_text(f'name = "mine"\n[robot]\n{robot}\n{extra}')
    return path


def test_relative_urdf_mass_from_the_root_link_and_borrowed_fields(tmp_path):
    d = load_design(_design(tmp_path, 'urdf = "arms/six.urdf"\nee_frame = "tip"',
                            '[platform]\nname = "Mine"\nmax_takeoff_mass_kg = 5.0\n'))
    assert Path(d.robot.urdf) == (tmp_path / "arms" / "six.urdf").resolve()
    assert d.platform.mass_kg == 2.0 and d.robot.from_urdf == ["platform.mass_kg"]
    assert "platform.max_takeoff_mass_kg" not in d.robot.borrowed
    assert "platform.thrust_limit_N" in d.robot.borrowed
    assert "task.force_N" in d.robot.borrowed
    # what no analysis reads of a URDF vehicle is not said to be borrowed (before: the
    # generated body's box and motors, the design-built tool's length and mass were listed)
    assert not {"platform.body_size_m", "platform.body_com_m",
                "end_effector.length_m", "end_effector.mass_kg"} & set(d.robot.borrowed)
    assert "platform.motor_mass_kg" in d.robot.borrowed  # the platform's check reads it
    assert "end_effector.stiffness_N_per_m" in d.robot.borrowed  # the spring is read
    robot = robot_from_design(d)
    assert robot.name == "mine" and robot.nq == 6 and not robot.from_design
    assert robot.platform_mass_kg == 2.0 and robot.design.platform.name == "Mine"
    assert "borrowed from the default design" in robot.source_note


def test_the_json_names_the_robot_from_the_design(tmp_path):
    path = _design(tmp_path, 'urdf = "arms/six.urdf"\nee_frame = "tip"')
    res = runner.invoke(app, ["workspace", "--design", str(path), "--samples", "300",
                              "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["robot"] == "mine"


@pytest.mark.parametrize("robot,needle", [
    ('ee_frame = "tip"', "needs one of urdf"),
    ('urdf = "nope.urdf"\nee_frame = "tip"', "no such file"),
    ('urdf = "arms/six.urdf"\narm_urdf = "arms/six.urdf"\nee_frame = "tip"', "needs one of"),
    ('urdf = "arms/six.urdf"\nee_frame = "tip"\nborrowed = []', "written by amdesign"),
])
def test_bad_robot_sections(tmp_path, robot, needle):
    with pytest.raises(DesignError, match=needle):
        load_design(_design(tmp_path, robot))


def test_an_arm_section_is_refused(tmp_path):
    with pytest.raises(DesignError, match="remove the \\[arm\\] section"):
        load_design(_design(tmp_path, 'urdf = "arms/six.urdf"\nee_frame = "tip"',
                            "[arm]\nsafety_factor = 2.0\n"))


def test_lengths_do_not_apply(tmp_path):
    path = _design(tmp_path, 'urdf = "arms/six.urdf"\nee_frame = "tip"')
    res = runner.invoke(app, ["workspace", "--design", str(path), "--lengths", "0.1,0.2,0.2"])
    assert res.exit_code != 0 and "link lengths cannot be set" in res.stderr


def test_ee_frame_overrides_the_design_frame(tmp_path):
    path = _design(tmp_path, 'urdf = "arms/six.urdf"\nee_frame = "tip"')
    res = runner.invoke(app, ["fk", "--design", str(path), "--ee-frame", "l4", "--config",
                              "0,0,0,0,0", "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["frame"] == "l4"


def test_bare_urdf_says_what_it_borrowed(tmp_path):
    (tmp_path / "six.urdf").write_text(chain_urdf(SIX_DOF))
    res = runner.invoke(app, ["statics", "--urdf", str(tmp_path / "six.urdf"), "--ee-frame",
                              "tip", "--config", "0,0.3,0.3,0,0,0", "--json"])
    assert res.exit_code == 0, res.output
    notes = [ln for ln in res.stderr.splitlines() if ln.startswith("note:")]
    assert len(notes) == 1 and "borrowed from the default design 'm100-rrr'" in notes[0]
    # the report's one list of borrowed figures: what the analyses read, not what only the
    # design-built vehicle and tool read
    listed = provenance(load_robot(tmp_path / "six.urdf", "tip")).fields
    assert "platform.thrust_limit_N" in listed and "end_effector.travel_m" in listed
    assert not unread_with_urdf(whole=True) & listed
    # the borrowed task's figures to 3 significant digits, as every other printed number
    # (the default friction is 3.5 / 6 N: 0.583333 with :g)
    assert "(force 8.5 N, friction 0.583, clearance 0.05 m)" in notes[0], notes[0]
    json.loads(res.stdout)


def test_composed_arm_on_a_generated_body():
    d = load_design(EXAMPLES / "z1_m600.toml")
    # the generated body reads its box and motors (borrowed where a file leaves them out);
    # the arm URDF brings its own tool, whose length and mass nothing reads
    assert unread_with_urdf(whole=False) == {"end_effector.length_m", "end_effector.mass_kg"}
    assert unread_with_urdf(whole=True) == unread_with_urdf(whole=False) | {
        "platform.body_size_m", "platform.body_com_m"}
    assert not unread_with_urdf(whole=False) & set(d.robot.borrowed)
    robot = robot_from_design(d)
    assert robot.nq == 6 and robot.root_link == "body"
    assert robot.platform_mass_kg == pytest.approx(d.platform.mass_kg)
    z1 = __import__("yourdfpy").URDF.load(str(example_robot_urdf("z1_description/urdf/z1.urdf")),
                                          build_scene_graph=False, load_meshes=False)
    below = sum(link.inertial.mass for link in z1.robot.links
                if link.inertial is not None and link.name not in ("world", "gripperMover"))
    mover = z1.link_map["gripperMover"].inertial.mass
    # every z1 link below 'world' is on the vehicle (the gripper jaw locked at neutral)
    assert robot.arm_mass_kg == pytest.approx(below + mover, rel=1e-9)
    M = robot.ee_placement(np.zeros(6))
    assert M.translation[0] > d.robot.mount_xyz_m[0]


@pytest.mark.parametrize("name", ["borinot", "hextilt", "z1_m600"])
def test_report_on_each_example(tmp_path, name):
    res = runner.invoke(app, ["report", "--design", str(EXAMPLES / f"{name}.toml"),
                              "--samples", "1000", "--grid", "5", "-o", str(tmp_path / name),
                              "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)  # one JSON document on stdout, naming the page it wrote
    assert Path(doc["index"]) == tmp_path / name / "index.html" and Path(doc["index"]).is_file()
    assert doc["title"].endswith(load_design(EXAMPLES / f"{name}.toml").name)
    text = (tmp_path / name / "report.md").read_text()
    assert "Paper reference design" not in text and "Matrice 100" not in text.split("\n")[0]
    if name == "hextilt":
        assert any("short of the propeller tips" in f["message"] for f in doc["findings"])
        # no pose reaches the wall ahead of the rotors: nothing starts from a touch the arm
        # cannot make (the runs from its neutral pose diverged, at 160 rad/s)
        assert doc["dynamics"] == {"run": False, "reason": "no application space"}
        assert "fullsystem" not in doc and "simulation" not in doc
        assert not [f for f in doc["findings"] if f["code"].startswith("simulation")]
        assert "Not run: the tool cannot touch the wall ahead of the rotors" in text
    assert doc["sizing"]["joints"]


# ``report --config ... --degrees`` with task options (--clearance, --orientation-tolerance,
# --force, --mu): test_verdict's test_report_folder_is_named_after_the_overrides_and_states_them
# (one report for those options and the folder named after them).


def test_report_on_a_bare_urdf_names_it_and_what_it_borrowed(bare_urdf_report):
    """borinot's URDF given alone (``report --urdf --ee-frame``): the page says it is a
    third-party URDF and what it borrowed from the default design. The report is the shared
    bare-URDF report (shared_fixtures.py; its robot named like a path for test_fuzz_names, which
    checks the folder it lands in), read from its folder's report.json (the document
    ``--json`` prints, less the folder's paths)."""
    assert bare_urdf_report.code == 0, bare_urdf_report.stderr
    (folder,) = (bare_urdf_report.work / "reports").iterdir()
    check_report_folder(folder)
    text = (folder / "report.md").read_text()
    assert "Paper reference design" not in text and "third-party URDF" in text
    assert "third-party URDF" in (folder / "index.html").read_text()
    assert "borrowed from the default design 'm100-rrr'" in text
    doc = json.loads((folder / "report.json").read_text())
    a = doc["workspace"]["application_space"]
    # an application space, or the reason there is none
    assert a["sampled_configs"] > 0 or a["empty_reason"]
    assert doc["contact_config_rad"] is not None  # the report's one contact pose
    # the URDF's effort limits rate its joints: the rating row gives the limits that pass,
    # the same in the JSON, report.md and index.html (test_urdf_ratings: that they hold)
    (rating,) = [a for a in doc["verdict"]["assumptions"] if a["name"] == "servo ratings"]
    assert {x["joint"] for x in rating["limits"]} == {"flying_arm_2__j_bl_link1",
                                                      "flying_arm_2__j_link1_link2"}
    lead = "the peak and heat checks all pass with these effort limits or higher: "
    assert rating["break_even"].startswith(lead) and rating["break_even"] in text
    assert rating["break_even"] in html.unescape((folder / "index.html").read_text())


def test_rotor_tips_from_the_design_when_it_gives_them(tmp_path):
    """Without rotor fields the tips are the front of the body's collision box (0.15 m);
    with wheelbase and propeller radius given, 0.5 wheelbase cos(45°) + radius (x layout)."""
    import math

    from amdesign.workspace.appspace import propeller_tip_x

    bare = robot_from_design(load_design(_design(tmp_path, 'urdf = "arms/six.urdf"\n'
                                                 'ee_frame = "tip"')))
    assert propeller_tip_x(bare) == pytest.approx(0.15, abs=1e-12)
    given = robot_from_design(load_design(_design(
        tmp_path, 'urdf = "arms/six.urdf"\nee_frame = "tip"',
        "[platform]\nwheelbase_m = 0.5\npropeller_radius_m = 0.1\n")))
    assert propeller_tip_x(given) == pytest.approx(0.25 * math.cos(math.pi / 4) + 0.1, abs=1e-12)


def test_urdf_command_writes_the_urdf_a_robot_design_uses(tmp_path):
    from amdesign.robot import load_robot

    out = tmp_path / "z1.urdf"
    res = runner.invoke(app, ["urdf", "--design", str(EXAMPLES / "z1_m600.toml"), "-o",
                              str(out)])
    assert res.exit_code == 0, res.output
    d = load_design(EXAMPLES / "z1_m600.toml")
    robot, again = robot_from_design(d), load_robot(out, d.robot.ee_frame)
    assert again.nq == 6 and again.total_mass_kg() == pytest.approx(robot.total_mass_kg())


def test_workspace_says_why_there_is_no_application_space():
    res = runner.invoke(app, ["workspace", "--design", str(EXAMPLES / "hextilt.toml"),
                              "--samples", "1000"])
    assert res.exit_code == 0, res.output
    assert "no application space: the tool tip reaches" in " ".join(res.stdout.split())


def test_simulate_states_a_bare_urdf_s_borrowing_once_in_its_findings(tmp_path):
    """The planar model's notes are the verdict's contact-model findings: simulate prints
    them there, not also as 'note:' lines above its table (before: a bare URDF read its
    borrowing three times)."""
    (tmp_path / "six.urdf").write_text(chain_urdf(SIX_DOF))
    res = runner.invoke(app, ["simulate", "--urdf", str(tmp_path / "six.urdf"), "--ee-frame",
                              "tip", "--config", "0,0.3,0.3,0,0,0", "--duration", "0.2"])
    assert res.exit_code == 0, res.output
    assert res.output.count("the URDF carries no platform limits") == 1
