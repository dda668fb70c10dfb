"""The batched engine agrees with Pinocchio, configuration by configuration."""

import numpy as np
import pinocchio as pin
import pytest
from helpers import robot_fixture

from amdesign.errors import ConfigurationError
from amdesign.kinematics.batch import BatchKinematics

robot = robot_fixture("default", "borinot")


def test_batch_equals_pinocchio(robot):
    rng = np.random.default_rng(7)
    Q = rng.uniform(robot.q_lower, robot.q_upper, size=(300, robot.nq))
    res = BatchKinematics(robot, threads=2).compute(Q, jacobian=True, com=True)
    for i, q in enumerate(Q):
        pin.framesForwardKinematics(robot.model, robot.data, q)
        J = pin.computeFrameJacobian(
            robot.model, robot.data, q, robot.ee_frame_id, pin.LOCAL_WORLD_ALIGNED
        )
        M = robot.data.oMf[robot.ee_frame_id]
        np.testing.assert_allclose(res.p_ee_body[i], M.translation, atol=1e-12)
        np.testing.assert_allclose(res.R_ee_body[i], M.rotation, atol=1e-12)
        np.testing.assert_allclose(res.J_ee_world[i], J[:3], atol=1e-12)
        np.testing.assert_allclose(res.com_body[i], robot.com(q), atol=1e-12)


def test_batch_is_independent_of_threads_and_chunks(robot, monkeypatch):
    import amdesign.kinematics.batch as batch

    rng = np.random.default_rng(3)
    Q = rng.uniform(robot.q_lower, robot.q_upper, size=(1000, robot.nq))
    one = BatchKinematics(robot, threads=1).compute(Q)
    monkeypatch.setattr(batch, "CHUNK", 97)
    many = BatchKinematics(robot, threads=2).compute(Q)
    assert np.array_equal(one.p_ee_body, many.p_ee_body)
    assert np.array_equal(one.J_ee_world, many.J_ee_world)


def test_batch_rejects_bad_shapes(robot):
    eng = BatchKinematics(robot)
    with pytest.raises(ConfigurationError, match="shaped"):
        eng.compute(np.zeros((4, robot.nq + 1)))
    with pytest.raises(ConfigurationError, match="finite"):
        eng.compute(np.full((2, robot.nq), np.nan))


def test_compute_into_writes_the_same_numbers_and_the_scalars(robot):
    """The sweep's entry: p, J and CoM bit for bit those of compute(); the scalars computed
    inside the plan equal their numpy formulas on compute()'s arrays."""
    from amdesign.kinematics.batch import Scalar

    rng = np.random.default_rng(5)
    Q = rng.uniform(robot.q_lower, robot.q_upper, size=(700, robot.nq))
    eng = BatchKinematics(robot, threads=1)
    n = np.array([0.8, 0.36, 0.48])
    t = np.array([0.0, 0.6, 0.8])
    o = np.array([0.05, -0.02, 0.1])
    sc = (Scalar("cos", "dot_R", tuple(n), tuple(t)), Scalar("along", "dot_p", tuple(n)),
          Scalar("d2", "dist2", tuple(o)))
    m = Q.shape[0]
    out = {"p": np.empty((3, m)), "J": np.empty((3, robot.nq, m)), "C": np.empty((3, m)),
           "cos": np.empty(m), "along": np.empty(m), "d2": np.empty(m)}
    scratch = [np.empty(m) for _ in range(eng.scratch_rows(True, True, sc))]
    eng.compute_into(Q, out, True, True, sc, scratch)
    ref = eng.compute(Q, jacobian=True, com=True)
    assert np.array_equal(out["p"].T, ref.p_ee_body)
    assert np.array_equal(out["J"].transpose(2, 0, 1), ref.J_ee_world)
    assert np.array_equal(out["C"].T, ref.com_body)
    np.testing.assert_allclose(out["cos"], (ref.R_ee_body @ t) @ n, atol=1e-15)
    np.testing.assert_allclose(out["along"], ref.p_ee_body @ n, atol=1e-15)
    np.testing.assert_allclose(out["d2"], np.sum((ref.p_ee_body - o) ** 2, axis=1), atol=1e-15)
    with pytest.raises(ValueError, match="kind"):
        Scalar("x", "dot_q", (1.0, 0.0, 0.0))


def test_det_scalar_is_the_manipulability(robot):
    """|det J| computed inside the plan against the cofactor formula on compute()'s J."""
    from amdesign.kinematics.batch import Scalar
    from amdesign.workspace.cog import manipulability

    rng = np.random.default_rng(6)
    Q = rng.uniform(robot.q_lower, robot.q_upper, size=(500, robot.nq))
    eng = BatchKinematics(robot, threads=1)
    sc = (Scalar("det", "det_J", (0.0, 0.0, 0.0)),)
    out = {"p": np.empty((3, 500)), "det": np.empty(500)}
    if robot.nq != 3:
        with pytest.raises(ValueError, match="3 joints"):
            eng.compute_into(Q, out, False, False, sc)
        return
    eng.compute_into(Q, out, False, False, sc)
    w = manipulability(eng.compute(Q, jacobian=True).J_ee_world)
    np.testing.assert_allclose(np.abs(out["det"]), w, rtol=1e-12, atol=1e-18)


def test_joint_origins_and_gravity_levers(robot):
    """``joints`` gives the joint origins of the statics pass (Pinocchio's oMi) and leaves
    the FK and CoM bits unchanged; ``levers`` gives V with −V g = Pinocchio's generalised
    gravity for any g (two tilted gravity vectors)."""
    rng = np.random.default_rng(11)
    Q = rng.uniform(robot.q_lower, robot.q_upper, size=(200, robot.nq))
    kin = BatchKinematics(robot, threads=1)
    plain = kin.compute(Q, jacobian=False, com=True)
    withj = kin.compute(Q, jacobian=False, com=True, joints=True)
    assert np.array_equal(plain.p_ee_body, withj.p_ee_body)
    assert np.array_equal(plain.R_ee_body, withj.R_ee_body)
    assert np.array_equal(plain.com_body, withj.com_body)
    lev = kin.compute(Q, jacobian=True, statics=True, levers=True)
    assert lev.gravity_Nm is None
    model = robot.model.copy()  # the shared robot's model keeps its gravity
    data = model.createData()
    for g in (np.array([0.0, 0.0, -9.81]), np.array([1.7, 0.4, -9.6])):
        model.gravity.linear = g
        for i in range(0, 200, 17):
            pin.forwardKinematics(model, data, Q[i])
            for j in range(1, model.njoints):
                np.testing.assert_allclose(withj.joint_pos_body[i, j - 1],
                                           data.oMi[j].translation, atol=1e-12)
            np.testing.assert_allclose(-lev.gravity_lever[i] @ g,
                                       pin.computeGeneralizedGravity(model, data, Q[i]),
                                       atol=1e-11)


def test_plans_prepared_from_one_chain_equal_their_own(robot):
    """``prepare`` compiles several requests from one symbolic chain: the same numbers as
    each request compiled on its own (to rounding)."""
    Q = np.random.default_rng(12).uniform(robot.q_lower, robot.q_upper, size=(300, robot.nq))
    fk = {"jacobian": False, "com": True, "joints": True}
    st = {"jacobian": True, "statics": True, "levers": True}
    shared = BatchKinematics(robot, threads=1)
    shared.prepare(fk, st)
    for req in (fk, st):
        a, b = shared.compute(Q, **req), BatchKinematics(robot, threads=1).compute(Q, **req)
        for name in ("p_ee_body", "R_ee_body", "J_ee_world", "com_body", "joint_pos_body",
                     "joint_axis_body", "gravity_lever"):
            x, y = getattr(a, name), getattr(b, name)
            assert (x is None) == (y is None)
            if x is not None:
                np.testing.assert_allclose(x, y, rtol=0, atol=1e-14)
