"""Whole-vehicle mass, CoM and inertia include the root body: checked against a free-flyer model."""

import dataclasses

import numpy as np
import pinocchio as pin
import pytest
from helpers import robot_fixture

from amdesign.cli.robot_args import build_robot
from amdesign.design import default_design
from amdesign.errors import FrameNotFound, UrdfError
from amdesign.robot import load_robot


def _free_flyer_reference(robot, q_arm):
    """Mass, CoM and inertia about the CoM of the free-flyer model of the same URDF,
    base at the identity (so world = body)."""
    ff = pin.buildModelFromUrdf(str(robot.urdf_file()), pin.JointModelFreeFlyer())
    data = ff.createData()
    q = pin.neutral(ff)  # identity base, other joints neutral (as the reduced model locks them)
    for name, value in zip(robot.joint_names, q_arm, strict=True):
        q[ff.idx_qs[ff.getJointId(name)]] = value
    com = pin.centerOfMass(ff, data, q)
    pin.ccrba(ff, data, q, np.zeros(ff.nv))
    return float(data.mass[0]), np.array(com), np.array(data.Ig.inertia)


robot = robot_fixture("default", "borinot")


def test_root_body_is_included(robot):
    rng = np.random.default_rng(11)
    for q in rng.uniform(robot.q_lower, robot.q_upper, size=(8, robot.nq)):
        mass, com, inertia = _free_flyer_reference(robot, q)
        assert robot.total_mass_kg() == pytest.approx(mass, rel=1e-12)
        np.testing.assert_allclose(robot.com(q), com, atol=1e-12)
        np.testing.assert_allclose(robot.inertia_about_com(q), inertia, atol=1e-12)


def test_fixed_base_com_alone_would_miss_the_root(robot):
    """Pinocchio's fixed-base centerOfMass leaves the root out: the difference is real."""
    q = robot.neutral()
    fixed = np.array(pin.centerOfMass(robot.model, robot.data, q))
    assert np.linalg.norm(fixed - robot.com(q)) > 1e-3
    assert robot.platform_mass_kg > 0.5 * robot.total_mass_kg()


def test_default_masses(default_robot):
    d = default_robot.design
    assert default_robot.platform_mass_kg == pytest.approx(d.platform.mass_kg)
    assert default_robot.joint_names == ["joint1", "joint2", "joint3"]
    np.testing.assert_allclose(default_robot.q_lower, d.arm.joint_lower_rad)
    np.testing.assert_allclose(default_robot.q_upper, d.arm.joint_upper_rad)


def test_check_q(default_robot):
    from amdesign.errors import ConfigurationError

    with pytest.raises(ConfigurationError, match="expected 3"):
        default_robot.check_q([0.0, 0.0])
    with pytest.raises(ConfigurationError, match="finite"):
        default_robot.check_q([0.0, np.nan, 0.0])


def test_missing_urdf(tmp_path):
    with pytest.raises(UrdfError, match="does not exist"):
        load_robot(tmp_path / "none.urdf", "ee")


def test_malformed_urdf(tmp_path):
    path = tmp_path / "bad.urdf"
    path.write_text("<robot name='x'><link name='a'></robot")
    with pytest.raises(UrdfError, match="bad.urdf"):
        load_robot(path, "ee")


def test_unknown_frame(default_robot):
    with pytest.raises(FrameNotFound, match="'tip'.*frames are: .*ee"):
        load_robot(default_robot.urdf_file(), "tip")


def test_frame_on_root_has_no_arm(default_robot):
    with pytest.raises(UrdfError, match="no arm joints"):
        load_robot(default_robot.urdf_file(), "body")


def test_public_api_names_resolve():
    import amdesign

    for name in amdesign.__all__:
        assert getattr(amdesign, name) is not None, name


def test_a_robot_is_frozen(default_robot):
    """No field of a Robot is reassigned (issue 23): a variant is a new Robot."""
    with pytest.raises(dataclasses.FrozenInstanceError):
        default_robot.design = default_robot.design  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        default_robot.name = "other"  # type: ignore[misc]


def test_a_bare_urdf_takes_its_own_body_mass(borinot_path):
    """A bare URDF borrows the default design's platform limits but keeps its body's mass:
    a new Robot with that design, the loaded one unchanged."""
    robot = build_robot(urdf=borinot_path, ee_frame="flying_arm_2__ee")
    assert robot.platform_mass_kg > 0.0
    assert robot.design.platform.mass_kg == robot.platform_mass_kg
    assert robot.design.platform.mass_kg != default_design().platform.mass_kg
    assert robot.design.platform.max_takeoff_mass_kg == \
        default_design().platform.max_takeoff_mass_kg
