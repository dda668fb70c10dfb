"""Application space: every point re-checked per sample with Pinocchio FK and coal."""

import math
import tracemalloc

import numpy as np
import pinocchio as pin
import pytest

from amdesign.errors import AmdesignError
from amdesign.kinematics.batch import BatchKinematics
from amdesign.sampling import joint_samples
from amdesign.workspace.application import application_space
from amdesign.workspace.appspace import (
    ANGLE_SLACK,
    CollisionChecker,
    Constraints,
    propeller_tip_x,
    sampled_configs,
)
from amdesign.workspace.region import application_region

TOL = math.radians(5.0)


def task(robot, tol=None, clearance=None):
    """The design's task with another orientation tolerance (rad) or clearance (m)."""
    return robot.design.task.replace(orientation_tolerance_rad=tol, clearance_m=clearance)


def cons_of(robot, tol, clearance, attitude="contact"):
    return Constraints.of(robot, task(robot, tol, clearance), attitude)


def application_space_configs(robot, samples, seed=0, orientation_tolerance_rad=None,
                              clearance_m=None, attitude="contact"):
    """The sampled application-space configurations (no region grid)."""
    cons = cons_of(robot, orientation_tolerance_rad, clearance_m, attitude)
    return sampled_configs(cons, BatchKinematics(robot), samples, seed)


def contact_pitch(robot):
    """The task's body pitch by hand: the thrust balances weight, −F x and friction μF down,
    tan θ = F / (M g + μ F), with M from Pinocchio's masses plus the root body."""
    t = robot.design.task
    mass = sum(float(i.mass) for i in robot.model.inertias)
    return math.atan2(t.force_N, mass * 9.80665 + t.friction_coefficient * t.force_N)


def rim_x(robot, R):
    """Largest world x over a dense set of points on the rotor disks' rims, m."""
    pf = robot.design.platform
    phi = np.linspace(0.0, 2.0 * math.pi, 3601)
    best = -math.inf
    for a in pf.rotor_angles_rad:
        c = pf.rotor_arm_m * np.array([math.cos(a), math.sin(a), 0.0])
        pts = c + pf.propeller_radius_m * np.stack([np.cos(phi), np.sin(phi), 0 * phi], 1)
        best = max(best, float((pts @ R.T)[:, 0].max()))
    return best


def independent_check(robot, q, tol, clearance, attitude="contact"):
    """Re-check one configuration with Pinocchio alone: limits, tool axis and clearance in
    the world at the contact pitch (or level), the equilibrium's thrusts, and the distance
    of every arm geometry (not on the root-adjacent link) to every body one."""
    model, data = robot.model, robot.model.createData()
    gm = robot.collision_model.copy()
    gm.removeAllCollisionPairs()
    adjacent = {j for j in range(1, model.njoints) if model.parents[j] == 0}
    objs = list(gm.geometryObjects)
    for a, ga in enumerate(objs):
        for b, gb in enumerate(objs):
            if gb.parentJoint == 0 and ga.parentJoint not in (0, *adjacent):
                gm.addCollisionPair(pin.CollisionPair(b, a))
    gd = pin.GeometryData(gm)
    pin.framesForwardKinematics(model, data, q)
    M = data.oMf[robot.ee_frame_id]
    assert np.all(q >= robot.q_lower - 1e-12) and np.all(q <= robot.q_upper + 1e-12)
    th = contact_pitch(robot) if attitude == "contact" else 0.0
    R = np.array([[math.cos(th), 0, math.sin(th)], [0, 1, 0], [-math.sin(th), 0, math.cos(th)]])
    cos_angle = float((R @ M.rotation[:, 0]) @ np.array([1.0, 0.0, 0.0]))
    assert cos_angle >= math.cos(tol) - ANGLE_SLACK
    tip = rim_x(robot, R) if robot.from_design else propeller_tip_x(robot)
    assert float((R @ M.translation)[0]) >= tip + clearance - 1e-6
    if attitude == "contact":
        from amdesign.equilibrium import contact_equilibrium

        assert contact_equilibrium(robot, task(robot), q).exists
    pin.computeDistances(model, data, gm, gd, q)
    assert min(r.min_distance for r in gd.distanceResults) > 0.0


def test_propeller_tip_of_the_default_design(robot):
    pf = robot.design.platform
    assert propeller_tip_x(robot) == pytest.approx(
        pf.rotor_arm_m * math.cos(math.pi / 4) + pf.propeller_radius_m, abs=1e-12)


def test_collision_pairs_are_arm_vs_body_without_the_adjacent_link(robot, borinot):
    pairs = CollisionChecker(robot).pairs
    assert len(pairs) == 5 * 3
    assert {b for b, _ in pairs} == {"body_0", "body_1", "body_2", "body_3", "body_4"}
    assert {a for _, a in pairs} == {"link2_0", "link3_0", "link3_1"}
    assert CollisionChecker(borinot).pairs == [("borinot__base_link_0",
                                                "flying_arm_2__link2_0")]


def test_collision_check_agrees_with_distances_and_finds_contacts(robot):
    checker = CollisionChecker(robot)
    rng = np.random.default_rng(11)
    Q = rng.uniform(robot.q_lower, robot.q_upper, size=(300, 3))
    hits = 0
    for q in Q:
        c = checker.collides(q)
        assert c == (checker.min_distance(q) <= 0.0)
        hits += c
    assert 0 < hits < len(Q)  # the arm does reach into the rotors somewhere


@pytest.mark.parametrize("tol_deg,clearance", [(5.0, 0.05), (20.0, 0.0)])
def test_every_application_config_satisfies_every_constraint(robot, tol_deg, clearance):
    tol = math.radians(tol_deg)
    Q = application_space_configs(robot, 40000, seed=2, orientation_tolerance_rad=tol,
                                  clearance_m=clearance)
    assert Q.shape[0] > 10 and Q.shape[1] == 3
    for q in Q:
        independent_check(robot, q, tol, clearance)


def test_region_grid_configs_satisfy_every_constraint(robot, borinot):
    for r, yaw_planar in ((robot, True), (borinot, False)):
        cons = cons_of(r, TOL, 0.05, "level" if r is borinot else "contact")
        region = application_region(r, BatchKinematics(r), cons, yaw_planar)
        assert region.configs.shape[0] > 10 and region.section.area > 0
        for q in region.configs[:: max(1, len(region.configs) // 150)]:
            independent_check(r, q, TOL, 0.05, cons.attitude)


def test_configs_are_seeded_and_rejected_ones_fail_a_constraint(robot):
    a = application_space_configs(robot, 20000, seed=4, orientation_tolerance_rad=0.3,
                                  clearance_m=0.0)
    b = application_space_configs(robot, 20000, seed=4, orientation_tolerance_rad=0.3,
                                  clearance_m=0.0)
    assert np.array_equal(a, b)
    wider = application_space_configs(robot, 20000, seed=4, orientation_tolerance_rad=0.6,
                                      clearance_m=0.0)
    assert wider.shape[0] > a.shape[0]
    # the samples it rejected fail at least one constraint when re-checked independently
    from amdesign.sampling import joint_samples

    Q = joint_samples(robot.q_lower, robot.q_upper, 20000, 4)
    kept = {q.tobytes() for q in a}
    rejected = [q for q in Q if q.tobytes() not in kept]
    assert len(rejected) == len(Q) - len(a)
    for q in rejected[:: max(1, len(rejected) // 60)]:
        with pytest.raises(AssertionError):
            independent_check(robot, q, 0.3, 0.0)


def test_bad_options_are_errors(robot):
    with pytest.raises(AmdesignError, match="orientation_tolerance_rad"):
        cons_of(robot, 0.0, 0.05)
    with pytest.raises(AmdesignError, match="clearance"):
        cons_of(robot, 0.1, -0.01)


def test_region_keeps_the_cone_edge(robot):
    """The region grid's outer pitch rows lie exactly on the orientation cone's edge; they
    belong to the application space and must survive the last bit of the FK arithmetic
    (the tool pitch of the default arm is q2 + q3; at the contact pitch θ the band is
    centred on θ, the tool raised in the body so that it meets the wall square)."""
    from amdesign.kinematics.batch import BatchKinematics

    tol = math.radians(5.0)
    for attitude, centre in (("level", 0.0), ("contact", contact_pitch(robot))):
        cons = cons_of(robot, tol, 0.05, attitude)
        region = application_region(robot, BatchKinematics(robot), cons, True)
        # tool elevation in the body frame: q2 + q3; it must be centre ± tol
        pitch = region.configs[:, 1] + region.configs[:, 2]
        assert pitch.max() == pytest.approx(centre + tol, abs=1e-9)
        assert pitch.min() == pytest.approx(centre - tol, abs=1e-9)


def test_level_body_space_stays_available_and_differs(robot):
    """The paper's level-body figure is a named variant; pressing pitches the body, so the
    space at the contact pitch is a different set (fails on a level-only application space)."""
    level = application_space(robot, task(robot), 5000, seed=1, attitude="level").configs
    contact = application_space(robot, task(robot), 5000, seed=1).configs
    assert level.shape[0] > 10 and contact.shape[0] > 10
    for q in level[::40]:
        independent_check(robot, q, TOL, robot.design.task.clearance_m, "level")
    for q in contact[::40]:
        independent_check(robot, q, TOL, robot.design.task.clearance_m, "contact")
    assert {q.tobytes() for q in level}.isdisjoint({q.tobytes() for q in contact})


@pytest.mark.parametrize("sampler", ["uniform", "sobol"])
def test_sampled_configs_in_blocks_are_those_of_one_draw(robot, sampler):
    # blocks that do not divide the count: the same rows, in the same order
    cons = Constraints.of(robot, robot.design.task, "contact")
    engine = BatchKinematics(robot)
    n = 40_000
    Q = joint_samples(robot.q_lower, robot.q_upper, n, 5, sampler)
    res = engine.compute(Q, jacobian=False)
    whole = Q[cons.mask(Q, res.p_ee_body, res.R_ee_body)]
    blocks = sampled_configs(cons, engine, n, 5, sampler, block=6_000)
    assert whole.shape[0] > 0 and np.array_equal(blocks, whole)


def test_sampled_configs_memory_does_not_grow_with_the_samples(robot):
    # one block at a time: four times the samples, about the same peak (one draw of them
    # all held every sample's position and rotation: ~130 bytes a sample)
    cons = Constraints.of(robot, robot.design.task, "contact")
    engine = BatchKinematics(robot)
    sampled_configs(cons, engine, 1_000, 0)  # compiled plans, caches
    peaks = []
    for n in (100_000, 400_000):
        tracemalloc.start()
        sampled_configs(cons, engine, n, 0, block=20_000)
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    assert peaks[1] < 1.5 * peaks[0] + 1e6, peaks
    assert peaks[1] < 300_000 * 130, peaks
