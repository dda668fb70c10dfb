"""The projected Newton method (workspace.box_newton): hand-solved box problems, and the
workspace's own refinement problems against SLSQP (what the workspace used before) from
the same seeded starts."""

from __future__ import annotations

import math

import numpy as np
import pytest
from chains import SIX_DOF, chain_urdf
from scipy.optimize import minimize

from amdesign.kinematics.batch import BatchKinematics
from amdesign.robot import load_robot
from amdesign.sampling import joint_samples
from amdesign.workspace.box_newton import minimize_in_box
from amdesign.workspace.cog import com_and_jacobian
from amdesign.workspace.geometry import _distance_sq, detect_structure, smallest


def _quadratic(A, c):
    A, c = np.asarray(A, dtype=float), np.asarray(c, dtype=float)
    return lambda x: (0.5 * float((x - c) @ A @ (x - c)), A @ (x - c))


def test_coupled_quadratic_with_one_bound_binding():
    # A = [[2,1],[1,2]], c = (2,-1), box [-1,1]^2. On x0 = 1: g = (x1 - 1, 2 x1 + 1), so
    # x1 = -1/2 and g0 = -3/2 < 0 pushes out of the upper bound: the KKT point (1, -1/2),
    # f = d^T A d / 2 with d = (-1, 1/2): 3/4.
    f, x = minimize_in_box(_quadratic([[2, 1], [1, 2]], [2, -1]), [0.0, 0.0],
                           [-1, -1], [1, 1])
    assert x == pytest.approx([1.0, -0.5], abs=1e-12)
    assert f == pytest.approx(0.75, abs=1e-14)


def _rosenbrock(x):
    a, b = float(x[0]), float(x[1])
    return ((1 - a) ** 2 + 100 * (b - a * a) ** 2,
            np.array([-2 * (1 - a) - 400 * a * (b - a * a), 200 * (b - a * a)]))


def test_rosenbrock_inside_and_on_a_bound():
    f, x = minimize_in_box(_rosenbrock, [-1.2, 1.0], [-2, -2], [2, 2])
    assert x == pytest.approx([1.0, 1.0], abs=1e-8) and f < 1e-16
    # with a <= 1/2 the minimum is on that bound: b = a^2 = 1/4, f = (1 - 1/2)^2
    f, x = minimize_in_box(_rosenbrock, [-1.2, 1.0], [-2, -2], [0.5, 2])
    assert x == pytest.approx([0.5, 0.25], abs=1e-10) and f == pytest.approx(0.25, abs=1e-14)


def test_linear_objective_goes_to_the_corner_and_a_flat_variable_stays():
    a = np.array([1.0, -2.0, 0.0])
    f, x = minimize_in_box(lambda x: (float(a @ x), a), [0.3, 0.1, 0.7], [0, -1, 0],
                           [1, 1, 1])
    assert list(x) == [0.0, 1.0, 0.7]  # the third variable does not change the value
    assert f == -2.0


def test_never_worse_than_the_start_and_clipped_into_the_box():
    f0 = _rosenbrock(np.array([1.0, 1.0]))[0]
    f, x = minimize_in_box(_rosenbrock, [1.0, 1.0], [-2, -2], [2, 2])
    assert f <= f0 and list(x) == [1.0, 1.0]  # an optimum start is kept as it is
    f, x = minimize_in_box(_quadratic(np.eye(2), [5, 5]), [9.0, -9.0], [0, 0], [1, 1])
    assert list(x) == [1.0, 1.0]


def _slsqp(fun_grad, q0, lo, hi):
    """The workspace's refinement before this module (SLSQP, ftol 1e-16)."""
    r = minimize(fun_grad, q0, jac=True, method="SLSQP", bounds=list(zip(lo, hi, strict=True)),
                 options={"maxiter": 200, "ftol": 1e-16})
    q = np.clip(r.x, lo, hi)
    return fun_grad(q)[0], q


def _problems(robot, n: int, seed: int) -> list:
    """The workspace's refinement problems (reach max/min, CoG shift, each CoM bound), each
    from its 3 best seeded samples, as analyse_workspace poses them."""
    Q = joint_samples(robot.q_lower, robot.q_upper, n, seed)
    res = BatchKinematics(robot, threads=1).compute(Q, jacobian=False, com=True)
    P, C = res.p_ee_body, res.com_body
    o = detect_structure(robot).base_origin_m
    d = np.linalg.norm(P - o, axis=1)
    c0 = robot.platform_com_m
    out = [(_distance_sq(robot, o, sign), Q[i])
           for sign, key in ((-1.0, -d), (1.0, d)) for i in smallest(key, 3)]

    def neg_shift(q):
        c, Jc = com_and_jacobian(robot, q)
        dd = c[:2] - c0[:2]
        return -float(dd @ dd), -2.0 * (dd @ Jc[:2])

    out += [(neg_shift, Q[i]) for i in smallest(-np.hypot(C[:, 0] - c0[0], C[:, 1] - c0[1]), 3)]
    for a in range(3):
        for sg in (1.0, -1.0):
            def coord(q, a=a, sg=sg):
                c, Jc = com_and_jacobian(robot, q)
                return sg * float(c[a]), sg * Jc[a]

            out += [(coord, Q[i]) for i in smallest(sg * C[:, a], 3)]
    return out


def test_the_default_designs_refinements_equal_slsqp(default_robot):
    """Same optimum value (1e-13 relative) and the same configuration (1e-6 rad: SLSQP stops
    ~1e-8 from the optimum, and a joint the value does not depend on stays at its start in
    both) from every start."""
    r = default_robot
    for fun_grad, q0 in _problems(r, 2000, 3):
        v_old, q_old = _slsqp(fun_grad, q0, r.q_lower, r.q_upper)
        v_new, q_new = minimize_in_box(fun_grad, q0, r.q_lower, r.q_upper)
        assert math.isclose(v_new, v_old, rel_tol=1e-13, abs_tol=1e-18)
        assert np.max(np.abs(q_new - q_old)) < 1e-6
        assert np.all(q_new >= r.q_lower) and np.all(q_new <= r.q_upper)


def test_a_six_joint_chains_refinements_reach_slsqps_values(tmp_path):
    """On a 6-joint chain the optima are degenerate (a roll joint with the arm straight
    changes nothing), so the configurations may differ; the values may not, and the
    Newton value is never worse."""
    path = tmp_path / "six.urdf"
    path.write_text(chain_urdf(SIX_DOF))
    r = load_robot(str(path), ee_frame="tip")
    for fun_grad, q0 in _problems(r, 1000, 5):
        v_old, _ = _slsqp(fun_grad, q0, r.q_lower, r.q_upper)
        v_new, _ = minimize_in_box(fun_grad, q0, r.q_lower, r.q_upper)
        assert v_new <= v_old + 1e-13 * abs(v_old) + 1e-18
        assert math.isclose(v_new, v_old, rel_tol=1e-12, abs_tol=1e-18)


def test_a_scalar_gradient_and_a_nan_gradient_are_results_not_crashes():
    # one variable whose gradient comes as a 0-d array (a one-joint Jacobian row)
    f, x = minimize_in_box(lambda x: (float((x[0] - 0.3) ** 2), np.float64(2 * (x[0] - 0.3))),
                           [1.0], [-1.0], [1.0])
    assert x == pytest.approx([0.3], abs=1e-12)
    # no slope to follow (a CoM of massless links): the start is returned as it is
    f, x = minimize_in_box(lambda x: (0.0, np.full(2, np.nan)), [0.1, 0.2], [0, 0], [1, 1])
    assert f == 0.0 and list(x) == [0.1, 0.2]
