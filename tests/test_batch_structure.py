"""Plans shared by chains of one structure (lengths, masses and levers as run-time
constants) give each chain its own numbers: Pinocchio's, and those of a plan compiled
from that chain's numbers alone."""

import math

import numpy as np
import pinocchio as pin
import pytest

from amdesign.design import default_design
from amdesign.kinematics._params import Table
from amdesign.kinematics._plan import bind
from amdesign.kinematics._structure import (
    chain_numbers,
    parameter_values,
    structure_key,
    structure_of,
)
from amdesign.kinematics.batch import BatchKinematics
from amdesign.robot import robot_from_design

REQUESTS = [dict(jacobian=True, com=True), dict(jacobian=False, com=True, joints=True),
            dict(jacobian=True, statics=True, levers=True), dict(jacobian=True, statics=True)]


def _own_plan(eng: BatchKinematics, req: dict):
    """The plan of ``req`` compiled from ``eng``'s numbers as plain constants."""
    statics = req.get("statics", False)
    return eng._build_plan(req.get("jacobian", True), req.get("com", False), statics, True,
                           (), req.get("joints", False) and not statics,
                           req.get("levers", False) and statics,
                           nums=chain_numbers(eng, float))


def _pinocchio(robot, Q):
    out = []
    for q in Q:
        pin.framesForwardKinematics(robot.model, robot.data, q)
        J = pin.computeFrameJacobian(robot.model, robot.data, q, robot.ee_frame_id,
                                     pin.LOCAL_WORLD_ALIGNED)
        g = pin.computeGeneralizedGravity(robot.model, robot.data, q)
        out.append((robot.data.oMf[robot.ee_frame_id].translation.copy(), J[:3].copy(),
                    robot.com(q), g.copy()))
    return out


@pytest.mark.parametrize("lengths", [[0.05, 0.41, 0.12], [0.2, 0.18, 0.36]])
def test_a_shared_plan_gives_each_chain_its_own_numbers(lengths):
    design = default_design()
    first = BatchKinematics(robot_from_design(design), threads=1)
    first.compute(np.zeros((1, first.nq)), jacobian=True, com=True)  # the structure's plans
    robot = robot_from_design(design.with_lengths(lengths))
    eng = BatchKinematics(robot, threads=1)
    assert structure_key(eng) == structure_key(first)
    rng = np.random.default_rng(11)
    Q = rng.uniform(robot.q_lower, robot.q_upper, size=(200, robot.nq))
    res = eng.compute(Q, jacobian=True, com=True, statics=True)
    for i, (p, J, c, g) in enumerate(_pinocchio(robot, Q)):
        np.testing.assert_allclose(res.p_ee_body[i], p, atol=1e-12)
        np.testing.assert_allclose(res.J_ee_world[i], J, atol=1e-12)
        np.testing.assert_allclose(res.com_body[i], c, atol=1e-12)
        np.testing.assert_allclose(res.gravity_Nm[i], g, atol=1e-10)
    # the same numbers as a plan compiled for this chain alone, output by output
    from amdesign.kinematics._plan import _run

    for req in REQUESTS:
        shared = eng._plan(req.get("jacobian", True), req.get("com", False),
                           req.get("statics", False), joints=req.get("joints", False),
                           levers=req.get("levers", False))
        own = _own_plan(eng, req)
        # a shared plan factors no run-time constant out of a sum: a few steps more
        assert len(shared.steps) <= 1.05 * len(own.steps) + 1
        outs = []
        for plan in (shared, own):
            views = {k: np.full(s, np.nan) for k, s in
                     (("p", (3, 200)), ("R", (3, 3, 200)), ("J", (3, eng.nq, 200)),
                      ("C", (3, 200)), ("Pj", (3, eng.nq, 200)), ("Aj", (3, eng.nq, 200)),
                      ("G", (eng.nq, 200)), ("V", (eng.nq, 3, 200)))}
            _run(plan, [np.ascontiguousarray(Q[:, k]) for k in range(eng.nq)], views)
            outs.append(views)
        for name in outs[0]:
            np.testing.assert_allclose(outs[0][name], outs[1][name], rtol=1e-13, atol=1e-15,
                                       err_msg=f"{req} {name}")


def test_candidates_of_a_run_compile_once():
    design = default_design()
    engines = [BatchKinematics(robot_from_design(design.with_lengths([0.1, l2, 0.3])),
                               threads=1) for l2 in (0.25, 0.3, 0.35)]
    with_plans = [e._plan(True, True) for e in engines]
    st = structure_of(engines[0])
    assert st is structure_of(engines[2])
    assert [len(p.steps) for p in with_plans] == [len(with_plans[0].steps)] * 3
    # the plans differ in their constants only: one compiled plan, three bindings
    assert len({p.steps for p in with_plans}) == 3


def test_a_chain_the_shared_plan_cannot_take_gets_its_own():
    """A run-time constant that is not finite for this chain (a division by a zero value)
    refuses the binding; the chain compiles its own plan and is still right."""
    robot = robot_from_design(default_design().with_lengths([0.12, 0.27, 0.31]))
    eng = BatchKinematics(robot, threads=1)
    eng._values = [math.nan] * len(parameter_values(eng))
    Q = np.random.default_rng(2).uniform(robot.q_lower, robot.q_upper, size=(50, robot.nq))
    res = eng.compute(Q, jacobian=True, com=True)
    for i, (p, J, c, _) in enumerate(_pinocchio(robot, Q)):
        np.testing.assert_allclose(res.p_ee_body[i], p, atol=1e-12)
        np.testing.assert_allclose(res.J_ee_world[i], J, atol=1e-12)
        np.testing.assert_allclose(res.com_body[i], c, atol=1e-12)


def test_symbols_keep_exact_zeros_and_never_pass_for_one():
    t = Table()
    a, b = t.param(2.0), t.param(-3.0)
    assert a + 0.0 is a and a * 1.0 is a and a * 0.0 == 0.0 and a / 1.0 is a
    assert (2.5 * a) - (2.5 * a) == 0.0 and a / a == 1.0 and (3.0 * a) / (6.0 * a) == 0.5
    assert a * b is a * b  # interned
    s = (a * b + 4.0) / a
    assert s.v == (2.0 * -3.0 + 4.0) / 2.0
    assert s != 1.0 and s != 0.0  # a symbol is never taken for a number
    f = t.evaluator([s, a * b])
    assert f([5.0, 7.0]) == ((5.0 * 7.0 + 4.0) / 5.0, 35.0)
    assert f([0.0, 7.0]) is None  # a division by zero: no values


def test_bind_refuses_non_finite_constants():
    robot = robot_from_design(default_design())
    eng = BatchKinematics(robot, threads=1)
    eng._plan(True, True)
    st = structure_of(eng)
    plan, evaluate = next(iter(st.plans.values()))
    assert plan.symbols, "the default design's plans take its lengths at run time"
    values = evaluate(eng._values)
    assert bind(plan, values) is not None
    assert bind(plan, (math.inf,) + tuple(values[1:])) is None
    assert bind(plan, None) is None


def test_a_nan_number_stays_nan_as_in_pinocchio():
    """A NaN placement is not an exact zero of the chain: the engine keeps it (the shared
    plan's binding refuses it and the chain's own plan computes NaN, as Pinocchio does)."""
    robot = robot_from_design(default_design())
    model = robot.model.copy()
    M = model.jointPlacements[3]
    model.jointPlacements[3] = pin.SE3(M.rotation, np.array([math.nan, 0.0, 0.0]))
    import dataclasses

    bad = dataclasses.replace(robot, model=model, data=model.createData())
    res = BatchKinematics(bad, threads=1).compute(np.zeros((2, bad.nq)), jacobian=True)
    assert np.all(np.isnan(res.p_ee_body[:, 0]))
