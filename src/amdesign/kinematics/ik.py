"""Inverse kinematics of the end-effector position: analytic for the RRR arm, numeric otherwise.

Analytic (the paper's method) for a yaw-pitch-pitch chain: joint 1's axis is
perpendicular to joints 2 and 3, which are parallel, and it meets joint 2's axis at the
shoulder; both planar links (shoulder to elbow, elbow to the ee origin) have a length, or
the planar RR arm has a free joint and the numeric IK takes it. The base yaw comes from
spherical decoupling (the angle of the target about joint 1's axis; two yaw solutions, a
half turn apart when the arm has no lateral offset), then the planar RR arm by the law
of cosines (both elbow branches). Every number is read from the Robot's Pinocchio model
at q = 0 (joint origins and axes), not assumed. Each solution within the joint limits is
returned with its FK residual.

Numeric for any other chain (or on request): position-only damped least squares on
Pinocchio, projected onto the joint limits, with seeded random restarts; a start that
does not converge so (joints at their limits at the solution) is finished by scipy's
bounded (dogbox) least squares.

Unreachable targets (too far, too near, outside the joint limits) and singular ones
(target on the yaw axis, arm fully stretched or folded) are reported in the result with
a reason and the distance out of reach (m); nothing is NaN. Positions in the body frame,
m; angles in rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from amdesign.errors import AmdesignError, InvalidValue, UrdfError
from amdesign.kinematics.dh import joint_axes
from amdesign.results import dataclass_dict
from amdesign.robot import Robot
from amdesign.sampling import check_seed

GEOMETRY_TOL = 1e-9
"""Tolerance for perpendicular / parallel / intersecting axes (unit vectors, m)."""
SINGULAR_TOL = 1e-9
"""Distance (m) from a singular set (yaw axis, reach boundary) treated as on it."""
SOLUTION_TOL = 1e-9
"""FK residual (m) below which a numeric solution counts as converged."""

IK_METHODS = ("auto", "analytic", "numeric")
"""The IK solvers :func:`solve_ik` takes (``method``)."""


def check_ik_method(method: str) -> str:
    """``method`` if it is one of :data:`IK_METHODS`, else InvalidValue naming them."""
    if method not in IK_METHODS:
        raise InvalidValue("ik_method", f"'{method}'", f"allowed are {', '.join(IK_METHODS)}")
    return method


@dataclass(frozen=True)
class IkSolution:
    """One joint configuration ``q`` (rad) that puts the ee origin on the target.

    ``branch``: "elbow up" / "elbow down" (analytic; which side of the shoulder-target
    line the elbow is on, along joint 1's axis) or "numeric"; ``yaw_index`` 0 or 1 for
    the two base-yaw solutions; ``residual_m`` the FK position error, m.
    """

    q: tuple[float, ...]
    branch: str
    yaw_index: int
    residual_m: float

    def to_dict(self) -> dict:
        return dataclass_dict(self)


@dataclass(frozen=True)
class IkResult:
    """All IK solutions of one target, or why there is none.

    ``reachable`` is True when ``solutions`` is not empty. ``reason`` says why a target
    has no solution (None otherwise); ``distance_out_of_reach_m`` how far the target is
    from the closest reachable point (0 when reachable). ``singular`` names a singular
    target (e.g. on the yaw axis: q1 is free and set to its neutral value).
    """

    target_m: tuple[float, float, float]
    method: str
    solutions: tuple[IkSolution, ...]
    reason: str | None
    distance_out_of_reach_m: float
    singular: str | None

    @property
    def reachable(self) -> bool:
        return len(self.solutions) > 0

    def to_dict(self) -> dict:
        out = dataclass_dict(self)
        out["reachable"] = self.reachable
        return out


@dataclass(frozen=True)
class _RRR:
    """Geometry of a yaw-pitch-pitch chain at q = 0 (body frame, m)."""

    o1: np.ndarray  # a point on joint 1's axis
    a1: np.ndarray  # joint 1's unit axis
    shoulder: np.ndarray  # where joint 1's axis meets joint 2's
    n: np.ndarray  # joint 2's unit axis (normal of the arm plane at q1 = 0)
    s3: float  # +1 when joint 3's axis points along joint 2's, -1 when opposite
    h: float  # lateral offset of the ee along n from the shoulder, m
    b0: np.ndarray  # shoulder -> elbow (joint 3's axis) in the plane, 2-D, m
    c0: np.ndarray  # elbow -> ee origin in the plane, 2-D, m
    e1: np.ndarray  # in-plane basis: e1, e2 = n × e1
    e2: np.ndarray


def _fk_position(robot: Robot, q: np.ndarray) -> np.ndarray:
    pin.framesForwardKinematics(robot.model, robot.data, q)
    return np.array(robot.data.oMf[robot.ee_frame_id].translation)


def rrr_geometry(robot: Robot) -> _RRR | None:
    """The yaw-pitch-pitch geometry of ``robot``, or None when the chain is not one (or
    a planar link is shorter than GEOMETRY_TOL: then the law of cosines has no triangle)."""
    if robot.nq != 3:
        return None
    try:
        origins, axes = joint_axes(robot)
    except UrdfError:
        return None
    a1, a2, a3 = axes
    if abs(float(a1 @ a2)) > GEOMETRY_TOL or np.linalg.norm(np.cross(a2, a3)) > GEOMETRY_TOL:
        return None
    # joint 1's axis must meet joint 2's: distance between the lines along a1 × a2
    m = np.cross(a1, a2)
    m /= np.linalg.norm(m)
    if abs(float((origins[1] - origins[0]) @ m)) > GEOMETRY_TOL:
        return None
    # shoulder: the point of joint 1's axis on joint 2's line
    w = origins[1] - origins[0]
    shoulder = origins[0] + float(w @ a1) * a1
    n = a2
    p_ee = _fk_position(robot, np.zeros(3))
    e1 = a1 - float(a1 @ n) * n  # a1 ⊥ n already; e1 = "up" in the arm plane
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)

    def plane(v: np.ndarray) -> np.ndarray:
        return np.array([float(v @ e1), float(v @ e2)])

    elbow = origins[2]
    b0, c0 = plane(elbow - shoulder), plane(p_ee - elbow)
    if min(np.linalg.norm(b0), np.linalg.norm(c0)) < GEOMETRY_TOL:
        return None
    return _RRR(
        o1=origins[0],
        a1=a1,
        shoulder=shoulder,
        n=n,
        s3=1.0 if float(a2 @ a3) > 0 else -1.0,
        h=float((p_ee - shoulder) @ n),
        b0=b0,
        c0=c0,
        e1=e1,
        e2=e2,
    )


def _rotate(v: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues rotation of ``v`` about the unit ``axis`` by ``angle`` (rad)."""
    c, s = math.cos(angle), math.sin(angle)
    return v * c + np.cross(axis, v) * s + axis * float(axis @ v) * (1.0 - c)


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


def _into_limits(value: float, lo: float, hi: float, tol: float = 1e-9) -> float | None:
    """``value`` shifted by a multiple of 2π into [lo, hi], or None when impossible."""
    for k in (0, -1, 1, -2, 2):
        v = value + 2.0 * math.pi * k
        if lo - tol <= v <= hi + tol:
            return min(max(v, lo), hi)
    return None


def _ang(v: np.ndarray) -> float:
    return math.atan2(float(v[1]), float(v[0]))


def _rot2(v: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def analytic_ik(robot: Robot, target) -> IkResult:
    """Closed-form IK of a yaw-pitch-pitch RRR arm; raises if the chain is not one."""
    geo = rrr_geometry(robot)
    if geo is None:
        raise AmdesignError(
            f"analytic IK needs a yaw-pitch-pitch RRR chain; '{robot.name}' has joints "
            f"{robot.joint_names}: use the numeric IK"
        )
    T = _check_target(target)
    tgt = tuple(float(v) for v in T)
    v = T - geo.shoulder
    z = float(v @ geo.a1)
    horiz = v - z * geo.a1
    rho = float(np.linalg.norm(horiz))
    singular = None
    # yaw: horiz · n(q1) = h with n(q1) = Rot(a1, q1) n
    u, w_ = geo.n, np.cross(geo.a1, geo.n)
    if rho < abs(geo.h) - SINGULAR_TOL:
        return IkResult(
            tgt, "analytic", (),
            f"too near the yaw axis: {rho:.6g} m from it, the lateral offset is "
            f"{abs(geo.h):.6g} m", abs(geo.h) - rho, None,
        )
    if rho < SINGULAR_TOL:
        singular = "target on the yaw axis: q1 is free (set to its neutral value)"
        q1_list = [float(robot.neutral()[0])]
    else:
        phi = math.atan2(float(horiz @ w_), float(horiz @ u))
        delta = math.acos(max(-1.0, min(1.0, geo.h / rho)))
        q1_list = [phi + delta, phi - delta] if delta > 1e-12 else [phi]
        # with h = 0 these are φ ± π/2: a half turn apart
    ρ2 = float(np.linalg.norm(geo.b0))
    ρ3 = float(np.linalg.norm(geo.c0))
    candidates: list[tuple[np.ndarray, str, int]] = []
    reasons: list[tuple[str, float]] = []
    for yaw_index, q1 in enumerate(q1_list):
        vr = _rotate(v, geo.a1, -q1)  # target in the q1 = 0 arm
        t = np.array([float(vr @ geo.e1), float(vr @ geo.e2)])
        D = float(np.linalg.norm(t))
        if D > ρ2 + ρ3 + SINGULAR_TOL:
            reasons.append(("too far", D - (ρ2 + ρ3)))
            continue
        if D < abs(ρ2 - ρ3) - SINGULAR_TOL:
            reasons.append(("too near", abs(ρ2 - ρ3) - D))
            continue
        cg = (D * D - ρ2 * ρ2 - ρ3 * ρ3) / (2.0 * ρ2 * ρ3)
        cg = max(-1.0, min(1.0, cg))
        g = math.acos(cg)
        if D > ρ2 + ρ3 - SINGULAR_TOL:
            singular = "arm fully stretched: the elbow branches coincide"
        elif D < abs(ρ2 - ρ3) + SINGULAR_TOL:
            singular = "arm fully folded: the elbow branches coincide"
        gammas = [g, -g] if g > 1e-12 and math.pi - g > 1e-12 else [g]
        gamma0 = _ang(geo.c0) - _ang(geo.b0)
        for gamma in gammas:
            q3 = geo.s3 * (gamma - gamma0)
            reach = geo.b0 + _rot2(geo.c0, gamma - gamma0)
            q2 = _ang(t) - _ang(reach) if D > SINGULAR_TOL else 0.0
            q = np.array([_wrap(q1), _wrap(q2), _wrap(q3)])
            candidates.append((q, _elbow_label(geo, q2, t), yaw_index))
    solutions = []
    outside = 0
    for q, label, yaw_index in candidates:
        fitted = [_into_limits(q[i], robot.q_lower[i], robot.q_upper[i]) for i in range(3)]
        if any(f is None for f in fitted):
            outside += 1
            continue
        qf = np.array(fitted, dtype=float)
        res = float(np.linalg.norm(_fk_position(robot, qf) - T))
        solutions.append(IkSolution(tuple(float(x) for x in qf), label, yaw_index, res))
    if solutions:
        return IkResult(tgt, "analytic", tuple(solutions), None, 0.0, singular)
    if candidates:  # reachable by the geometry, blocked by the joint limits
        dist = _nearest_within_limits(robot, T, seed=0)
        return IkResult(
            tgt, "analytic", (),
            f"outside the joint limits: all {outside} geometric solutions violate them; the "
            f"closest reachable point is {dist:.6g} m away", dist, singular,
        )
    kind, dist = min(reasons, key=lambda r: r[1])
    limit = ρ2 + ρ3 if kind == "too far" else abs(ρ2 - ρ3)
    word = "maximum" if kind == "too far" else "minimum"
    return IkResult(
        tgt, "analytic", (),
        f"{kind}: {dist:.6g} m out of reach (the planar arm's {word} reach from the shoulder "
        f"is {limit:.6g} m)", dist, singular,
    )


def _elbow_label(geo: _RRR, q2: float, t: np.ndarray) -> str:
    """Elbow up when the elbow lies on the +a1 side of the shoulder-target line."""
    elbow = _rot2(geo.b0, q2)
    side = float(t[0] * elbow[1] - t[1] * elbow[0])  # t × elbow (2-D)
    # e1 is "up"; the elbow is above the line when it lies to e1's side of t
    up = np.array([1.0, 0.0])
    ref = float(t[0] * up[1] - t[1] * up[0])
    if abs(ref) < 1e-15:  # target straight up or down: use e2 as "forward"
        return "elbow up" if elbow[1] >= 0 else "elbow down"
    return "elbow up" if side * ref > 0 else "elbow down"


def _check_target(target) -> np.ndarray:
    T = np.asarray(target, dtype=float).reshape(-1)
    if T.size != 3 or not np.all(np.isfinite(T)):
        raise AmdesignError(f"IK target must be three finite numbers x,y,z in metres, got {target}")
    return T


def _dls(
    robot: Robot, T: np.ndarray, q: np.ndarray, iters: int, damping: float
) -> tuple[np.ndarray, float]:
    """Projected damped least squares from ``q``: returns (q, residual m)."""
    model, data, fid = robot.model, robot.data, robot.ee_frame_id
    best_q, best_e = q.copy(), math.inf
    for _ in range(iters):
        pin.framesForwardKinematics(model, data, q)
        err = T - data.oMf[fid].translation
        e = float(np.linalg.norm(err))
        if e < best_e:
            best_q, best_e = q.copy(), e
        if e < 0.1 * SOLUTION_TOL:
            break
        J = np.asarray(
            pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
        ).reshape(6, -1)[:3]  # (6,) when nv = 1
        lam2 = damping * damping * min(1.0, e)  # weaker damping near the solution
        dq = J.T @ np.linalg.solve(J @ J.T + lam2 * np.eye(3), err)
        q = np.clip(q + dq, robot.q_lower, robot.q_upper)
    return best_q, best_e


def _at_a_limit(robot: Robot, q: np.ndarray, tol: float = 1e-9) -> bool:
    """Some joint of ``q`` on its lower or upper limit (rad or m, within ``tol``)."""
    return bool(np.any((q <= robot.q_lower + tol) | (q >= robot.q_upper - tol)))


def _bounded_polish(robot: Robot, T: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, float]:
    """Bounded least squares from ``q`` (scipy's dogbox): (q, residual m).

    The clipped DLS step stalls when the solution has joints at their limits (the full
    step points out of the box and is cut back every iteration). dogbox is an active-set
    trust region: it holds the joints at a limit and steps the free ones, so it lands on
    such a solution exactly (trf's strictly interior iterates only approach it, 2e-8 m).
    """
    from scipy.optimize import least_squares

    model, data, fid = robot.model, robot.data, robot.ee_frame_id
    lo, hi = np.asarray(robot.q_lower, float), np.asarray(robot.q_upper, float)
    hi = np.where(hi > lo, hi, lo + 1e-12)  # scipy needs lower < upper

    def residual(x: np.ndarray) -> np.ndarray:
        pin.framesForwardKinematics(model, data, x)
        return data.oMf[fid].translation - T

    def jacobian(x: np.ndarray) -> np.ndarray:
        return np.asarray(pin.computeFrameJacobian(model, data, x, fid, pin.LOCAL_WORLD_ALIGNED)
                          ).reshape(6, -1)[:3]

    sol = least_squares(residual, np.clip(q, lo, hi), jac=jacobian, bounds=(lo, hi),
                        method="dogbox", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=200)
    return sol.x, float(np.linalg.norm(residual(sol.x)))


def numeric_ik(
    robot: Robot,
    target,
    seed: int = 0,
    restarts: int = 24,
    iters: int = 200,
    damping: float = 1e-2,
    q_init=None,
) -> IkResult:
    """Position IK by damped least squares within the joint limits, seeded restarts (a
    start the clipped steps do not converge from is finished by bounded least squares).

    Starts from ``q_init`` (default: neutral) and then ``restarts`` configurations drawn
    uniformly within the limits from ``numpy.random.default_rng(seed)``; distinct
    converged configurations (residual < 1e-9 m) are returned, sorted by residual.
    """
    T = _check_target(target)
    rng = np.random.default_rng(check_seed(seed))
    starts = [robot.neutral() if q_init is None else robot.check_q(q_init, "q_init")]
    starts += list(rng.uniform(robot.q_lower, robot.q_upper, size=(restarts, robot.nq)))
    found: list[tuple[np.ndarray, float]] = []
    best = math.inf
    for q0 in starts:
        q, e = _dls(robot, T, np.array(q0, dtype=float), iters, damping)
        if e >= SOLUTION_TOL and _at_a_limit(robot, q):
            q_p, e_p = _bounded_polish(robot, T, q)
            if e_p < e:
                q, e = q_p, e_p
        best = min(best, e)
        if e < SOLUTION_TOL and not any(np.max(np.abs(q - f)) < 1e-6 for f, _ in found):
            found.append((q, e))
    tgt = tuple(float(v) for v in T)
    if found:
        found.sort(key=lambda item: item[1])
        sols = tuple(
            IkSolution(tuple(float(x) for x in q), "numeric", 0, e) for q, e in found
        )
        return IkResult(tgt, "numeric", sols, None, 0.0, None)
    return IkResult(
        tgt, "numeric", (),
        f"not reached within the joint limits from {len(starts)} starts: the closest point "
        f"found is {best:.6g} m away", best, None,
    )


def _nearest_within_limits(robot: Robot, T: np.ndarray, seed: int) -> float:
    return numeric_ik(robot, T, seed=seed).distance_out_of_reach_m


def solve_ik(robot: Robot, target, seed: int = 0, method: str = "auto") -> IkResult:
    """IK of the ee origin at ``target`` (body frame, m).

    ``method``: "auto" (analytic for a yaw-pitch-pitch RRR chain, numeric otherwise),
    "analytic" or "numeric". ``seed`` seeds the numeric restarts.
    """
    check_ik_method(method)
    if method == "analytic" or (method == "auto" and rrr_geometry(robot) is not None):
        return analytic_ik(robot, target)
    return numeric_ik(robot, target, seed=seed)
