"""Kinematics identities: DH product = FK, Jacobian = finite differences, IK round trips."""

import math

import numpy as np
import pytest
from helpers import random_configs, robot_fixture

from amdesign.design import default_design
from amdesign.errors import AmdesignError, UrdfError
from amdesign.kinematics.dh import dh_table, dh_transform, joint_axes
from amdesign.kinematics.fk import ee_position, fk, jacobian, translational_jacobian
from amdesign.kinematics.ik import analytic_ik, numeric_ik, rrr_geometry, solve_ik
from amdesign.robot import robot_from_design

robot = robot_fixture("default", "borinot")


# --- DH ------------------------------------------------------------------------------------


def test_dh_product_equals_pinocchio_fk(robot):
    table = dh_table(robot)
    for q in random_configs(robot, 50, seed=1):
        np.testing.assert_allclose(table.fk(q), fk(robot, q).homogeneous, atol=1e-12)


def test_dh_beyond_limits_too(robot):
    """The identity holds for any q, not only within the limits."""
    table = dh_table(robot)
    for q in np.random.default_rng(2).uniform(-math.pi, math.pi, size=(20, robot.nq)):
        np.testing.assert_allclose(table.fk(q), fk(robot, q).homogeneous, atol=1e-12)


def test_default_dh_has_table_one_structure(default_robot):
    l1, l2, l3 = default_robot.design.arm.lengths_m
    rows = dh_table(default_robot).rows
    expected = [(0.0, l1, math.pi / 2), (l2, 0.0, 0.0), (l3, 0.0, 0.0)]
    for row, (r, d, alpha) in zip(rows, expected, strict=True):
        assert row.r == pytest.approx(r, abs=1e-12)
        assert row.d == pytest.approx(d, abs=1e-12)
        assert row.alpha == pytest.approx(alpha, abs=1e-12)
        assert row.theta_offset == pytest.approx(0.0, abs=1e-12)


def test_dh_follows_other_lengths():
    robot = robot_from_design(default_design().with_lengths([0.05, 0.25, 0.15]))
    rows = dh_table(robot).rows
    assert [rows[0].d, rows[1].r, rows[2].r] == pytest.approx([0.05, 0.25, 0.15], abs=1e-12)


def test_dh_transform_is_the_standard_product():
    def rz(t):
        c, s = math.cos(t), math.sin(t)
        return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])

    def rx(a):
        c, s = math.cos(a), math.sin(a)
        return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])

    def tr(x, z):
        T = np.eye(4)
        T[0, 3], T[2, 3] = x, z
        return T

    th, d, r, a = 0.3, 0.1, 0.2, -0.7
    ref = rz(th) @ tr(0, d) @ tr(r, 0) @ rx(a)
    np.testing.assert_allclose(dh_transform(th, d, r, a), ref, atol=1e-15)


def test_dh_to_dict_shape(default_robot):
    doc = dh_table(default_robot).to_dict()
    assert doc["convention"] == "standard"
    assert set(doc["rows"][0]) == {"joint", "r", "d", "alpha", "theta_offset",
                                    "variable"}
    assert np.array(doc["base"]).shape == (4, 4) and np.array(doc["tool"]).shape == (4, 4)


# --- Jacobian ------------------------------------------------------------------------------


def test_jacobian_equals_finite_differences(robot):
    h = 1e-6
    for q in random_configs(robot, 10, seed=3):
        J = jacobian(robot, q)
        R0 = fk(robot, q).rotation
        for k in range(robot.nq):
            dq = np.zeros(robot.nq)
            dq[k] = h
            p_plus, p_minus = ee_position(robot, q + dq), ee_position(robot, q - dq)
            np.testing.assert_allclose(J[:3, k], (p_plus - p_minus) / (2 * h), atol=1e-8)
            # angular column: (R(q+h) R(q-h)^T) ≈ exp([w] 2h) in world axes
            dR = fk(robot, q + dq).rotation @ fk(robot, q - dq).rotation.T
            w = np.array([dR[2, 1] - dR[1, 2], dR[0, 2] - dR[2, 0], dR[1, 0] - dR[0, 1]]) / 2
            np.testing.assert_allclose(J[3:, k], w / (2 * h), atol=1e-8)
        np.testing.assert_allclose(translational_jacobian(robot, q), J[:3])
        assert R0.shape == (3, 3)


# --- analytic IK ---------------------------------------------------------------------------


def test_default_is_yaw_pitch_pitch(default_robot, borinot):
    assert rrr_geometry(default_robot) is not None
    assert rrr_geometry(borinot) is None
    with pytest.raises(AmdesignError, match="numeric"):
        analytic_ik(borinot, [0.1, 0.0, 0.0])


def test_ik_of_fk_returns_the_configuration_on_both_branches(default_robot):
    robot = default_robot
    branches_seen = set()
    for q in random_configs(robot, 60, seed=4):
        res = solve_ik(robot, ee_position(robot, q))
        assert res.method == "analytic" and res.reachable
        dists = [np.max(np.abs(np.array(s.q) - q)) for s in res.solutions]
        i = int(np.argmin(dists))
        assert dists[i] < 1e-9, (q, res)
        branches_seen.add(res.solutions[i].branch)
    assert branches_seen == {"elbow up", "elbow down"}


def test_both_elbow_branches_are_returned(default_robot):
    q = np.array([0.2, 0.6, -0.8])  # its mirror (q3 → +0.8) is within the limits too
    res = solve_ik(default_robot, ee_position(default_robot, q))
    assert {s.branch for s in res.solutions} == {"elbow up", "elbow down"}
    q3s = sorted(s.q[2] for s in res.solutions)
    assert q3s == pytest.approx([-0.8, 0.8], abs=1e-9)


def test_fk_of_ik_returns_the_target(default_robot):
    rng = np.random.default_rng(5)
    hits = 0
    for _ in range(100):
        target = rng.uniform([-0.1, -0.5, -0.3], [0.6, 0.5, 0.6])
        res = solve_ik(default_robot, target)
        for s in res.solutions:
            assert default_robot.within_limits(s.q)
            np.testing.assert_allclose(ee_position(default_robot, s.q), target, atol=1e-12)
            assert s.residual_m < 1e-12
            hits += 1
        if not res.reachable:
            assert res.reason and res.distance_out_of_reach_m > 0.0
    assert hits > 20


def test_two_yaw_solutions_when_limits_allow():
    d = default_design()
    data = d.model_dump()
    data["arm"]["joint_lower_rad"] = [-3.14, -3.14, -3.14]
    data["arm"]["joint_upper_rad"] = [3.14, 3.14, 3.14]
    from amdesign.design import design_from_dict

    robot = robot_from_design(design_from_dict(data))
    q = np.array([0.3, 0.5, -0.6])
    res = solve_ik(robot, ee_position(robot, q))
    yaws = sorted({round(s.q[0], 9) for s in res.solutions})
    assert yaws == pytest.approx([0.3 - math.pi, 0.3], abs=1e-9)
    assert len(res.solutions) == 4


def test_unreachable_too_far_reports_distance(default_robot):
    l1, l2, l3 = default_robot.design.arm.lengths_m
    shoulder_z = default_robot.design.arm.mount_xyz_m[2] + l1
    res = solve_ik(default_robot, [l2 + l3 + 0.1, 0.0, shoulder_z])
    assert not res.reachable and res.solutions == ()
    assert "too far" in res.reason
    assert res.distance_out_of_reach_m == pytest.approx(0.1, abs=1e-12)
    doc = res.to_dict()
    assert doc["solutions"] == [] and doc["reachable"] is False


def test_unreachable_too_near(default_robot):
    l1, l2, l3 = default_robot.design.arm.lengths_m
    shoulder_z = default_robot.design.arm.mount_xyz_m[2] + l1
    res = solve_ik(default_robot, [0.5 * (l2 - l3), 0.0, shoulder_z])
    assert "too near" in res.reason
    assert res.distance_out_of_reach_m == pytest.approx(0.5 * (l2 - l3), abs=1e-12)


def test_outside_joint_limits(default_robot):
    l1, l2, l3 = default_robot.design.arm.lengths_m
    shoulder_z = default_robot.design.arm.mount_xyz_m[2] + l1
    # straight behind the shoulder at full reach: yaw π is outside ±90°, and reaching back
    # over the top would need q2 = π > the 120° limit
    res = solve_ik(default_robot, [-(l2 + l3) + 1e-3, 0.0, shoulder_z])
    assert not res.reachable and "joint limits" in res.reason
    assert res.distance_out_of_reach_m > 0.01


def test_singular_targets_are_flagged(default_robot):
    l1, l2, l3 = default_robot.design.arm.lengths_m
    shoulder_z = default_robot.design.arm.mount_xyz_m[2] + l1
    on_axis = solve_ik(default_robot, [0.0, 0.0, shoulder_z + 0.3])
    assert on_axis.reachable and "yaw axis" in on_axis.singular
    stretched = solve_ik(default_robot, [0.6 * (l2 + l3), 0.8 * (l2 + l3), shoulder_z])
    assert stretched.reachable and "stretched" in stretched.singular
    assert len(stretched.solutions) == 1
    for res in (on_axis, stretched):
        for s in res.solutions:
            assert all(math.isfinite(v) for v in s.q) and s.residual_m < 1e-12


def test_bad_targets(default_robot):
    with pytest.raises(AmdesignError, match="three finite"):
        solve_ik(default_robot, [0.1, np.nan, 0.2])
    with pytest.raises(AmdesignError, match="three finite"):
        solve_ik(default_robot, [0.1, 0.2])
    with pytest.raises(AmdesignError, match="allowed"):
        solve_ik(default_robot, [0.1, 0.2, 0.3], method="magic")


# --- numeric IK ----------------------------------------------------------------------------


def test_numeric_ik_on_borinot_converges(borinot):
    for q in random_configs(borinot, 10, seed=6):
        target = ee_position(borinot, q)
        res = solve_ik(borinot, target, seed=0)
        assert res.method == "numeric" and res.reachable, res
        for s in res.solutions:
            np.testing.assert_allclose(ee_position(borinot, s.q), target, atol=1e-9)
            assert borinot.within_limits(s.q)


def test_numeric_ik_agrees_with_analytic(default_robot):
    q = np.array([-0.4, 0.7, -0.9])
    target = ee_position(default_robot, q)
    analytic = {tuple(np.round(s.q, 6)) for s in solve_ik(default_robot, target).solutions}
    numeric = {tuple(np.round(s.q, 6))
               for s in numeric_ik(default_robot, target, seed=1).solutions}
    assert numeric and numeric <= analytic


def test_numeric_ik_is_seeded(borinot):
    target = ee_position(borinot, np.array([0.3, -0.5]))
    a = numeric_ik(borinot, target, seed=3)
    b = numeric_ik(borinot, target, seed=3)
    assert a == b


def test_numeric_ik_unreachable(borinot):
    res = numeric_ik(borinot, [2.0, 0.0, 0.0], seed=0)
    assert not res.reachable and res.distance_out_of_reach_m > 1.0
    assert "not reached" in res.reason


def test_prismatic_joint_is_a_d_row_of_the_dh_table(tmp_path):
    """A slide along body x from the body origin, the tip 0.1 m further along it: one row
    whose variable is d (d = q + 0.1 m, r = 0), and the table's FK is Pinocchio's at any
    slide."""
    urdf = """<robot name="p">
  <link name="body"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0"
    iyz="0"/></inertial></link>
  <link name="a"><inertial><mass value="0.1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0"
    ixz="0" iyz="0"/></inertial></link>
  <link name="tip"/>
  <joint name="slide" type="prismatic"><parent link="body"/><child link="a"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.2" effort="10" velocity="1"/></joint>
  <joint name="fix" type="fixed"><parent link="a"/><child link="tip"/>
    <origin xyz="0.1 0 0"/></joint>
</robot>"""
    path = tmp_path / "p.urdf"
    path.write_text(urdf)
    from amdesign.robot import load_robot

    robot = load_robot(path, "tip")
    table = dh_table(robot)
    (row,) = table.rows
    assert row.variable == "d" and row.d == pytest.approx(0.1, abs=1e-12)
    assert row.r == pytest.approx(0.0, abs=1e-12)
    for q in (0.0, 0.05, 0.2, -0.3):
        np.testing.assert_allclose(table.fk([q]), fk(robot, [q]).homogeneous, atol=1e-12)
        assert table.fk([q])[:3, 3] == pytest.approx([0.1 + q, 0.0, 0.0], abs=1e-12)
    with pytest.raises(UrdfError, match="prismatic"):  # the analytic IK's geometry
        joint_axes(robot)
    res = solve_ik(robot, [0.15, 0.0, 0.0])  # numeric IK still works on it
    assert res.reachable and res.solutions[0].q[0] == pytest.approx(0.05, abs=1e-9)
