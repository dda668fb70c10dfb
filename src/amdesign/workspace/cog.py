"""Centre-of-gravity shift and manipulability over sets of configurations.

CoG shift: the horizontal distance (m) between the whole-vehicle CoM (root body
included) and the vertical axis through the multirotor body's own CoM
(``robot.platform_com_m``), body frame with the body level.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from amdesign.robot import Robot
from amdesign.workspace.geometry import refine_extremum, smallest


def horizontal_shift(com: np.ndarray, platform_com: np.ndarray) -> np.ndarray:
    """Horizontal distance (m) of CoMs (N,3) from the vertical through ``platform_com``."""
    d = com[:, :2] - np.asarray(platform_com)[:2]
    return np.hypot(d[:, 0], d[:, 1])


def com_jacobian_function(robot: Robot):
    """:func:`com_and_jacobian` of ``robot`` as a function of q alone, the root body's
    numbers read once (the refinements ask it tens of times)."""
    model, data = robot.model, robot.data
    root = model.inertias[0]
    m_root, lever = float(root.mass), np.asarray(root.lever)
    pin.jacobianCenterOfMass(model, data, pin.neutral(model), False)
    m_arm = float(data.mass[0])
    m_total = m_arm + m_root

    def com_jac(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        Jc = pin.jacobianCenterOfMass(model, data, q, False)
        c = (m_arm * np.asarray(data.com[0]) + m_root * lever) / m_total
        return c, (m_arm / m_total) * np.asarray(Jc)

    return com_jac


def com_and_jacobian(robot: Robot, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Whole-vehicle CoM (3,) m and its Jacobian (3, nq) m/rad at ``q``, root body included.

    Pinocchio's fixed-base ``centerOfMass`` covers the bodies on joints 1..n (mass
    ``data.mass[0]``); the root body (``model.inertias[0]``) is added back by hand.
    """
    return com_jacobian_function(robot)(q)


@dataclass(frozen=True)
class CogStats:
    """CoG shift over a set: max (m), the configuration that attains it (rad), CoM bounds
    [[xmin, xmax], [ymin, ymax], [zmin, zmax]] (m, body frame), and whether refined."""

    shift_max_m: float
    shift_config_rad: np.ndarray
    bounds_m: np.ndarray
    refined: bool


def cog_stats(robot: Robot, Q: np.ndarray, com: np.ndarray, refine: bool = True,
              starts: int = 3, shift_only: bool = False) -> CogStats:
    """CoG shift and CoM bounds over the configurations ``Q`` with CoMs ``com`` (N,3).

    With ``refine`` each extremum is polished within the joint limits
    (:func:`~amdesign.workspace.geometry.refine_extremum`) from the ``starts`` best
    samples (whole-vehicle CoM by :meth:`Robot.com`), never worse than the best sample.
    ``shift_only``: refine the shift, leave the bounds at the samples' (the optimiser
    needs the shift only; the shift is the same either way).
    """
    if Q.shape[0] == 0:
        return CogStats(math.nan, np.full(robot.nq, math.nan), np.full((3, 2), math.nan), False)
    c0 = robot.platform_com_m
    # the squared shift orders the samples as the shift does (a hypot over every sample
    # costs more than the rest); the best sample's own shift by horizontal_shift
    dx, dy = com[:, 0] - c0[0], com[:, 1] - c0[1]
    s2 = dx * dx + dy * dy
    i_best = int(np.argmax(s2))
    best = float(horizontal_shift(com[i_best:i_best + 1], c0)[0])
    q_best = Q[i_best].copy()
    bounds = np.stack([com.min(axis=0), com.max(axis=0)], axis=1)
    if refine:
        lo, hi = robot.q_lower, robot.q_upper
        com_jac = com_jacobian_function(robot)

        def neg_shift_sq(q):
            c, Jc = com_jac(q)
            d = c[:2] - c0[:2]
            return -float(d @ d), -2.0 * (d @ Jc[:2])

        v, q = refine_extremum(neg_shift_sq, Q[smallest(-s2, starts)], lo, hi)
        if math.sqrt(max(-v, 0.0)) > best:
            best, q_best = math.sqrt(-v), q
        for axis in range(0 if shift_only else 3):
            for side, sign in ((0, 1.0), (1, -1.0)):
                def coord(q, a=axis, sg=sign):
                    c, Jc = com_jac(q)
                    return sg * float(c[a]), sg * Jc[a]

                v, _ = refine_extremum(coord, Q[smallest(sign * com[:, axis], starts)],
                                       lo, hi)
                val = sign * v
                bounds[axis, side] = min(bounds[axis, side], val) if side == 0 else \
                    max(bounds[axis, side], val)
    return CogStats(best, q_best, bounds, refine)


def shift_independent_joints(robot: Robot, q: np.ndarray, points: int = 7,
                             tol_m: float = 1e-9) -> list[int]:
    """Indices of the joints the CoG shift does not depend on around ``q`` (rad).

    Each joint is swept over ``points`` values across its range (a full turn when the
    range is unbounded), the others held at ``q``; a joint whose sweep moves the
    horizontal shift by less than ``tol_m`` (m) is independent — e.g. a base yaw about
    the vertical through the platform's CoM.
    """
    q = np.asarray(q, dtype=float)
    if not np.all(np.isfinite(q)):
        return []
    c0 = robot.platform_com_m
    free = []
    for i in range(robot.nq):
        lo, hi = float(robot.q_lower[i]), float(robot.q_upper[i])
        if not (math.isfinite(lo) and math.isfinite(hi)):
            lo, hi = -math.pi, math.pi
        Q = np.repeat(q[None, :], points, axis=0)
        Q[:, i] = np.linspace(lo, hi, points)
        shifts = horizontal_shift(np.array([robot.com(qk) for qk in Q]), c0)
        if float(np.ptp(shifts)) < tol_m:
            free.append(i)
    return free


def manipulability_unit(prismatic: tuple[bool, ...]) -> str:
    """The unit of :func:`manipulability` for joints that are ``prismatic`` (m/m columns)
    or revolute (m/rad): ``m^r/rad^r`` with r revolute joints when nq <= 3 (a prismatic
    column is dimensionless; ``""`` when none is revolute); for nq > 3, ``m^3/rad^3`` when
    all are revolute, ``""`` when none is, and ``mixed`` otherwise (det(J Jᵀ) then adds
    products of columns of different units: the number has no one unit)."""
    nq, r = len(prismatic), sum(1 for p in prismatic if not p)
    if nq > 3:
        return "m^3/rad^3" if r == nq else "" if r == 0 else "mixed (rad and m joints)"
    if r == 0:
        return ""
    return "m/rad" if r == 1 else f"m^{r}/rad^{r}"


def manipulability(J: np.ndarray) -> np.ndarray:
    """Yoshikawa translational manipulability of Jacobians (N,3,nq): sqrt(det(J Jᵀ)) for
    nq >= 3, sqrt(det(Jᵀ J)) for nq < 3 (m³/rad³, m²/rad² or m/rad)."""
    if J.shape[0] == 0:
        return np.zeros(0)
    if J.shape[2] == 3:  # sqrt(det(J Jᵀ)) = |det J|, by cofactors (no 3x3 loop)
        a, b, c = J[:, :, 0], J[:, :, 1], J[:, :, 2]
        return np.abs(a[:, 0] * (b[:, 1] * c[:, 2] - b[:, 2] * c[:, 1])
                      - a[:, 1] * (b[:, 0] * c[:, 2] - b[:, 2] * c[:, 0])
                      + a[:, 2] * (b[:, 0] * c[:, 1] - b[:, 1] * c[:, 0]))
    if J.shape[2] > 3:
        M = np.einsum("nij,nkj->nik", J, J)
    else:
        M = np.einsum("nji,njk->nik", J, J)
    return np.sqrt(np.maximum(np.linalg.det(M), 0.0))
