"""Any serial chain through every command: the cases that used to crash, as tests.

Each case exits 0 with results or with one clear line, never a traceback. URDFs are
generated here (:mod:`chains`) or taken from example-robot-data.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from chains import ONE, RPR, SIX_DOF, chain_urdf, long_chain
from typer.testing import CliRunner

from amdesign.cli.app import app
from amdesign.design import default_design
from amdesign.errors import FrameNotFound, UrdfError
from amdesign.robot import example_robot_urdf, load_robot, robot_from_design
from amdesign.workspace.analysis import analyse_workspace

runner = CliRunner()


def _write(tmp_path, name: str, text: str):
    path = tmp_path / f"{name}.urdf"
    path.write_text(text)
    return path


def _ok_json(*args) -> dict:
    res = runner.invoke(app, [str(a) for a in args])
    assert res.exit_code == 0, res.output
    assert "Traceback" not in res.output
    return json.loads(res.stdout)


def _one_line_error(res, needle: str) -> str:
    assert res.exit_code != 0 and "Traceback" not in res.output, res.output
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and needle in lines[0], lines
    return lines[0]


CASES = {
    "six_dof": (SIX_DOF, {}),
    "rpr": (RPR, {}),
    "one_joint": (ONE, {}),
    "no_arm_inertials": (SIX_DOF, {"inertial": False}),
    "continuous": ([("continuous", "0 0 1"), ("revolute", "0 1 0"), ("revolute", "0 1 0")], {}),
}


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("command", ["workspace", "size"])
def test_generated_chains_run_workspace_and_size(tmp_path, case, command):
    spec, kw = CASES[case]
    path = _write(tmp_path, case, chain_urdf(spec, **kw))
    doc = _ok_json(command, "--urdf", path, "--ee-frame", "tip", "--samples", 600, "--json")
    if command == "workspace":
        assert doc["robot"] == "chain" and len(doc["joint_names"]) == len(spec)
        assert math.isfinite(doc["reach_max_m"]) and doc["reach_max_m"] > 0.0
        diag = doc["application_space"]["diagnosis"]
        assert diag["orientation_failed"] + diag["clearance_failed"] + \
            diag["collision_failed"] + diag["accepted"] == 600


def test_fifty_joints(tmp_path):
    """N >= 50: the sweep, the X-Z pixels, voxels and the refinements (L-BFGS-B)."""
    path = _write(tmp_path, "long", chain_urdf(long_chain(50), step=0.02))
    robot = load_robot(path, "tip")
    assert robot.nq == 50
    s = analyse_workspace(robot, robot.design.task, samples=400, seed=1).summary
    # full extension: 49 links of 0.02 m and the 0.02 m tip from the first joint
    assert s.reach_max_m <= 1.0 + 1e-9 and s.reach_max_m > 0.9
    assert s.volume_m3 > 0.0 and "pixels" in s.section_method
    doc = _ok_json("size", "--urdf", path, "--ee-frame", "tip", "--samples", 300, "--json")
    assert len(doc["joints"]) == 50


@pytest.mark.parametrize("relative,frame", [
    ("ur_description/urdf/ur5_robot.urdf", "tool0"),
    ("panda_description/urdf/panda.urdf", "panda_hand"),
    ("z1_description/urdf/z1.urdf", "gripperStator"),
])
def test_example_robot_data_arms(relative, frame):
    doc = _ok_json("workspace", "--urdf", example_robot_urdf(relative), "--ee-frame", frame,
                   "--samples", 500, "--json")
    assert doc["structure"] == "general" and doc["volume_m3"] > 0.0


def test_narrow_joint_limits_on_the_default_design(tmp_path, default_toml):
    text = default_toml.replace("joint_lower_rad = [-1.5708, -0.7854, -2.3562]",
                                "joint_lower_rad = [-0.01, 0.5, -0.51]")
    text = text.replace("joint_upper_rad = [1.5708, 2.0944, 2.3562]",
                        "joint_upper_rad = [0.01, 0.51, -0.5]")
    path = tmp_path / "narrow.toml"
    path.write_text(text)
    doc = _ok_json("workspace", "--design", path, "--samples", 500, "--json")
    assert doc["xz_area_m2"] < 1e-4


def test_massless_urdf_is_one_line(tmp_path):
    from chains import BODY
    path = _write(tmp_path, "massless", chain_urdf(SIX_DOF, inertial=False).replace(
        BODY, '<link name="body"><collision><geometry><box size="0.3 0.3 0.08"/></geometry>'
              '</collision></link>'))
    res = runner.invoke(app, ["workspace", "--urdf", str(path), "--ee-frame", "tip",
                              "--samples", "300"])
    _one_line_error(res, "no mass")


def test_a_body_without_collision_geometry_is_one_line(tmp_path):
    """No collision geometry on the body: the propeller clearance cannot be checked (a
    reach of 0 would have passed every pose), so the application space is refused by name;
    the kinematics alone still answer."""
    from chains import BODY
    bare = BODY.replace('<collision><geometry><box size="0.3 0.3 0.08"/></geometry>'
                        '</collision>', "")
    assert bare != BODY
    path = _write(tmp_path, "nocollision", chain_urdf(SIX_DOF).replace(BODY, bare))
    res = runner.invoke(app, ["workspace", "--urdf", str(path), "--ee-frame", "tip",
                              "--samples", "300"])
    _one_line_error(res, "no collision geometry")
    assert _ok_json("dh", "--urdf", path, "--ee-frame", "tip", "--json")


def test_a_massless_root_is_an_arm_for_the_workspace_and_refused_by_the_vehicle(tmp_path):
    """A root link without mass is not a multirotor body: the workspace analyses the arm on
    a massless body and says so; the commands that analyse the vehicle refuse it by name
    (before: the report ran with a 0 kg platform and the lender's payload limit)."""
    from chains import BODY
    body = ('<link name="body"><collision><geometry><box size="0.3 0.3 0.08"/></geometry>'
            '</collision></link>')
    path = _write(tmp_path, "fixedbase", chain_urdf(SIX_DOF).replace(BODY, body))
    res = runner.invoke(app, ["workspace", "--urdf", str(path), "--ee-frame", "tip",
                              "--samples", "300"])
    assert res.exit_code == 0, res.output
    assert "root link 'body' has no mass" in res.stderr.replace("\n", " ")
    for command in ("size", "statics", "simulate", "report"):
        out = tmp_path / command
        res = runner.invoke(app, [command, "--urdf", str(path), "--ee-frame", "tip", "-o",
                                  str(out)])
        _one_line_error(res, "not a multirotor body")
        assert not out.exists(), command


def test_zero_axis_is_one_line(tmp_path):
    path = _write(tmp_path, "zero", chain_urdf([("revolute", "0 0 1"), ("revolute", "0 0 0")]))
    for command in ("size", "workspace", "dh"):
        res = runner.invoke(app, [command, "--urdf", str(path), "--ee-frame", "tip"])
        _one_line_error(res, "non-zero vector")


# --- frames ---------------------------------------------------------------------------------


def test_a_name_shared_by_a_link_and_a_joint(tmp_path):
    path = _write(tmp_path, "shared", chain_urdf(SIX_DOF, tip_name="gripper",
                                                 tip_joint="gripper"))
    link = load_robot(path, "gripper")
    assert load_robot(path, "link:gripper").ee_frame_id == link.ee_frame_id
    joint = load_robot(path, "joint:gripper")
    q = np.full(6, 0.3)
    # the fixed joint and its child link sit at the same place
    np.testing.assert_allclose(joint.ee_placement(q).translation,
                               link.ee_placement(q).translation, atol=1e-12)
    doc = _ok_json("workspace", "--urdf", path, "--ee-frame", "gripper", "--samples", 300,
                   "--json")
    assert doc["robot"] == "chain"


def test_so100_gripper_loads():
    path = example_robot_urdf("so_arm_description/urdf/so100.urdf")
    assert load_robot(path, "gripper").nq == 5
    assert load_robot(path, "joint:gripper").nq == 6


def test_unknown_frame_lists_the_nearest_names(tmp_path):
    path = _write(tmp_path, "c", chain_urdf(SIX_DOF))
    with pytest.raises(FrameNotFound, match="nearest names: tip"):
        load_robot(path, "tipp")
    with pytest.raises(FrameNotFound, match="'link:j1'"):
        load_robot(path, "link:j1")


def test_continuous_joint_becomes_revolute_over_a_turn(tmp_path):
    path = _write(tmp_path, "cont", chain_urdf([("continuous", "0 0 1"), ("revolute", "0 1 0")]))
    robot = load_robot(path, "tip")
    assert robot.nq == 2
    assert robot.q_lower[0] == pytest.approx(-math.pi) and robot.q_upper[0] == pytest.approx(
        math.pi)


def test_bad_urdfs_raise_urdf_errors(tmp_path):
    path = _write(tmp_path, "zero", chain_urdf([("revolute", "0 0 0")]))
    with pytest.raises(UrdfError, match="j0"):
        load_robot(path, "tip")


# --- the chunked sweep ------------------------------------------------------------------------


def test_chunks_and_kept_samples_do_not_change_the_statistics(default_robot):
    whole = analyse_workspace(default_robot, default_robot.design.task, samples=3000, seed=4)
    parts = analyse_workspace(default_robot, default_robot.design.task, samples=3000, seed=4,
                              chunk=700, keep=1000)
    a, b = whole.to_dict(), parts.to_dict()
    a.pop("samples_kept"), b.pop("samples_kept")
    a.pop("notes"), b.pop("notes")
    assert a == b
    assert parts.Q.shape == (1000, 3) and whole.Q.shape == (3000, 3)
    np.testing.assert_array_equal(parts.Q, whole.Q[:1000])
    np.testing.assert_array_equal(parts.app_configs, whole.app_configs)


def test_chunked_general_chain_keeps_reach_cog_and_counts(tmp_path):
    robot = load_robot(_write(tmp_path, "six", chain_urdf(SIX_DOF)), "tip")
    a = analyse_workspace(robot, robot.design.task, samples=2000, seed=2).summary
    b = analyse_workspace(robot, robot.design.task, samples=2000, seed=2, chunk=300).summary
    assert a.reach_max_m == b.reach_max_m and a.cog_shift_max_m == b.cog_shift_max_m
    assert a.application_space.diagnosis == b.application_space.diagnosis
    assert a.manipulability.workspace_min == b.manipulability.workspace_min
    # the voxel and pixel grids are fixed by the first samples, not the first chunk
    assert b.volume_m3 == a.volume_m3 and b.xz_area_m2 == a.xz_area_m2
    assert a.to_dict() == b.to_dict()


# --- why there is no application space -------------------------------------------------------


def test_reach_shortfall_is_hand_computed(tmp_path):
    """One joint about y 0.2 m ahead, tip 0.1 m further: x at most 0.3 m (q = 0). The body
    box is 0.3 m long (propeller tip x = 0.15 m): with 0.5 m clearance the tool is
    0.15 + 0.5 - 0.3 = 0.35 m short."""
    from amdesign.workspace.summary import empty_reason

    robot = load_robot(_write(tmp_path, "one", chain_urdf(ONE)), "tip")
    s = analyse_workspace(robot, robot.design.task.replace(clearance_m=0.5), samples=500,
                          attitude="level").summary
    d = s.application_space.diagnosis
    assert d.tool_tip_x_max_m == pytest.approx(0.3, abs=1e-9)
    assert d.reach_shortfall_m == pytest.approx(0.35, abs=1e-9)
    assert d.accepted == 0 and d.ahead_of_rotors == 0
    assert "350 mm short" in empty_reason(s.application_space)


def test_default_design_has_no_reason(default_robot):
    from amdesign.workspace.summary import empty_reason

    s = analyse_workspace(default_robot, default_robot.design.task, samples=2000).summary
    assert empty_reason(s.application_space) == ""
    d = s.application_space.diagnosis
    assert d.accepted == s.application_space.sampled_configs


def test_tool_axis_changes_the_orientation_test(tmp_path):
    """A one-joint yaw arm whose tip frame's z axis is the link: with tool_axis z the tool
    faces the wall near q = 0; with the default x it never does (x stays vertical)."""
    text = chain_urdf([("revolute", "0 0 1")]).replace('<origin xyz="0.1 0 0"/></joint>',
                                   '<origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/></joint>')
    path = _write(tmp_path, "zt", text)
    robot = load_robot(path, "tip")
    x_axis = analyse_workspace(robot, robot.design.task, samples=500, attitude="level").summary
    z_task = robot.design.task.replace(tool_axis=[0.0, 0.0, 1.0])
    z_axis = analyse_workspace(robot, z_task, samples=500, attitude="level").summary
    assert x_axis.application_space.diagnosis.accepted == 0
    assert z_axis.application_space.diagnosis.accepted > 0


def test_robot_from_design_is_unchanged_by_the_source_field():
    d = default_design()
    assert d.robot is None and robot_from_design(d).from_design


def test_projected_configurations_pass_an_independent_check(tmp_path):
    """Six joints: samples moved onto the orientation cone are kept only when every
    application-space test holds, re-checked here with Pinocchio directly."""
    from amdesign.workspace.appspace import Constraints
    from amdesign.workspace.projection import project_onto_cone

    robot = load_robot(_write(tmp_path, "six", chain_urdf(SIX_DOF)), "tip")
    task = robot.design.task.replace(orientation_tolerance_rad=math.radians(2.0),
                                     clearance_m=0.05)
    cons = Constraints.of(robot, task, "level")
    Q = np.random.default_rng(3).uniform(robot.q_lower, robot.q_upper, (200, 6))
    Qp = project_onto_cone(robot, cons, Q)
    assert Qp.shape[0] > 0
    for q in Qp:
        M = robot.ee_placement(q)
        assert M.rotation[0, 0] >= math.cos(math.radians(2.0)) - 1e-12
        assert M.translation[0] >= cons.tip_x_min_m and robot.within_limits(q)
        assert not cons.checker.collides(q)
    s = analyse_workspace(robot, task, samples=1000, attitude="level").summary
    assert s.application_space.projected_configs > 0 and s.application_space.area_m2 > 0.0


def test_a_fixed_base_arm_with_a_bare_world_link_has_a_workspace(tmp_path):
    """A fixed-base arm's root is often an empty 'world' link (no mass, no geometry): the
    workspace analyses the arm (clearance from the root's origin) instead of asking for
    rotors it does not have."""
    from chains import BODY
    path = _write(tmp_path, "world", chain_urdf(SIX_DOF).replace(BODY, '<link name="body"/>'))
    doc = _ok_json("workspace", "--urdf", path, "--ee-frame", "tip", "--samples", 300,
                   "--json")
    assert doc["volume_m3"] > 0.0
    assert doc["application_space"]["propeller_tip_x_m"] == 0.0
