"""Denavit-Hartenberg table of a serial chain of revolute and prismatic joints, computed
from its joint axes.

Standard (distal) convention: ``A_i(q_i) = Rz(θ_i) · Tz(d_i) · Tx(r_i) · Rx(α_i)``. A
revolute joint's variable is θ: ``θ_i = q_i + theta_offset_i`` (q in rad), ``d_i`` fixed; a
prismatic joint's variable is d: ``d_i = q_i + d`` (q in m; the row's ``d`` is its value at
q = 0), ``θ_i = theta_offset_i`` fixed. Each row's ``variable`` says which ("theta" or
"d"). DH frame ``i-1`` has its z axis along joint ``i``'s axis (pointing the way the
Pinocchio joint axis points, so a positive joint value is a positive DH θ or d), and its x
axis along the common normal from axis ``i-1`` to axis ``i``. A prismatic joint's axis is
a direction, not a line: the table takes the line through the joint's origin at q = 0
(any parallel line gives an equally valid table with other r and d):

- skew axes: the unique common normal, ``r_i`` > 0 its length;
- intersecting axes: ``x_i = z_{i-1} × z_i`` (so ``α_i`` ∈ (0, π)), ``r_i = 0``;
- parallel axes: the normal through the origin of frame ``i-1`` (so ``d_i = 0``).

Frame 0 sits at joint 1's origin with ``x_0`` along ``x_1`` at q = 0 (θ_1 offset 0).
The last frame ``n`` keeps ``z_n ∥ z_{n-1}`` (α_n = 0) and puts its x axis along the
perpendicular from the last joint axis to the end-effector origin, so ``r_n`` is the
last link's reach. Then ``T_ee_body(q) = base · Π A_i(q_i) · tool`` for every q, where
``base`` is the body → frame 0 transform and ``tool`` frame n → ee (both constant).
Lengths are in m, angles in rad. The axes are read at q = 0 from the Pinocchio model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from amdesign.errors import UrdfError
from amdesign.results import dataclass_dict
from amdesign.robot import Robot

PARALLEL_TOL = 1e-9
"""|z_{i-1} × z_i| below this counts as parallel axes."""
INTERSECT_TOL = 1e-9
"""Distance between axis lines (m) below this counts as intersecting."""
DH_VARIABLE = {"theta": "θ", "d": "d"}
"""How a row's joint variable prints (the CLI's and the report's DH tables)."""


@dataclass(frozen=True)
class DhRow:
    """One DH row: joint name, r (m), d (m), α (rad), θ offset (rad) and the joint
    variable: ``"theta"`` (revolute: θ = q + theta_offset, q in rad) or ``"d"`` (prismatic:
    d = q + d, q in m, θ = theta_offset)."""

    joint: str
    r: float
    d: float
    alpha: float
    theta_offset: float
    variable: str = "theta"

    def to_dict(self) -> dict:
        return dataclass_dict(self)

    def transform(self, q: float) -> np.ndarray:
        """``A_i(q)`` as a 4x4 homogeneous matrix; q in rad (θ) or m (d)."""
        if self.variable == "d":
            return dh_transform(self.theta_offset, self.d + q, self.r, self.alpha)
        return dh_transform(q + self.theta_offset, self.d, self.r, self.alpha)


@dataclass(frozen=True)
class DhTable:
    """DH rows of the chain plus the constant ``base`` (body → frame 0) and ``tool``
    (frame n → ee) 4x4 transforms."""

    rows: tuple[DhRow, ...]
    base: np.ndarray
    tool: np.ndarray
    convention: str = "standard"

    def to_dict(self) -> dict:
        return {
            "convention": self.convention,
            "rows": [row.to_dict() for row in self.rows],
            "base": _clean(self.base).tolist(),
            "tool": _clean(self.tool).tolist(),
        }

    @property
    def variable_rule(self) -> str:
        """How each row's variable is the joint value q, in words: ``θ = q + θ offset``, and
        the prismatic rows' ``d = q + d`` when the chain has one (the CLI's and the report's
        DH tables print it)."""
        if any(r.variable == "d" for r in self.rows):
            return ("θ = q + θ offset at a revolute joint (q in rad), d = q + d at a prismatic "
                    "one (q in m)")
        return "θ = q + θ offset"

    def fk(self, q) -> np.ndarray:
        """``T_ee_body(q) = base · Π A_i(q_i) · tool`` (4x4); q in rad for a θ row, m for
        a d row."""
        q = np.asarray(q, dtype=float).reshape(-1)
        if q.size != len(self.rows):
            raise ValueError(f"expected {len(self.rows)} joint values, got {q.size}")
        T = self.base.copy()
        for row, qi in zip(self.rows, q, strict=True):
            T = T @ row.transform(float(qi))
        return T @ self.tool


def dh_transform(theta: float, d: float, r: float, alpha: float) -> np.ndarray:
    """``Rz(θ) · Tz(d) · Tx(r) · Rx(α)`` (4x4); angles rad, lengths m."""
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, r * ct],
            [st, ct * ca, -ct * sa, r * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def _clean(M: np.ndarray, eps: float = 1e-15) -> np.ndarray:
    out = np.array(M, dtype=float)
    out[np.abs(out) < eps] = 0.0
    return out


def chain_axes(robot: Robot) -> tuple[list[np.ndarray], list[np.ndarray], list[bool]]:
    """Origins (m), unit axis directions (rotation axis of a revolute joint, translation
    direction of a prismatic one) in the body frame at q = 0, and whether each joint is
    prismatic. Raises :class:`UrdfError` on a non-serial chain."""
    model = robot.model
    for j in range(1, model.njoints):
        if model.parents[j] != j - 1:
            raise UrdfError(f"joint '{model.names[j]}' is not on a single serial chain")
    data = model.createData()
    q0 = np.zeros(model.nq)
    pin.forwardKinematics(model, data, q0)
    origins, axes, prismatic = [], [], []
    for j in range(1, model.njoints):
        jm = model.joints[j]
        jd = jm.createData()
        jm.calc(jd, q0)
        S = np.array(jd.S).reshape(6)  # motion subspace: linear, then angular
        slides = bool(np.linalg.norm(S[3:]) < 0.5)
        axis = S[:3] if slides else S[3:]
        axis = axis / np.linalg.norm(axis)
        M = data.oMi[j]
        origins.append(np.array(M.translation))
        axes.append(np.array(M.rotation) @ axis)
        prismatic.append(slides)
    return origins, axes, prismatic


def joint_axes(robot: Robot) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Origins (m) and unit axis directions of the chain's revolute joints at q = 0, in
    the body frame (the analytic IK's geometry). Raises :class:`UrdfError` on a prismatic
    joint or a non-serial chain."""
    origins, axes, prismatic = chain_axes(robot)
    for name, slides in zip(robot.joint_names, prismatic, strict=True):
        if slides:
            raise UrdfError(f"joint '{name}' is prismatic; the revolute-axis geometry "
                            "(analytic IK) takes revolute joints only")
    return origins, axes


def _signed_angle(a: np.ndarray, b: np.ndarray, about: np.ndarray) -> float:
    """Angle from unit vector a to unit vector b about the unit axis ``about``, rad."""
    return math.atan2(float(np.dot(np.cross(a, b), about)), float(np.dot(a, b)))


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _frame(x: np.ndarray, z: np.ndarray, o: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, np.cross(z, x), z, o
    return T


def _any_perpendicular(z: np.ndarray) -> np.ndarray:
    trial = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    return _unit(trial - np.dot(trial, z) * z)


def _common_normal(o_prev, z_prev, x_prev, a_next, z_next):
    """Common normal from the line (o_prev, z_prev) to the line (a_next, z_next).

    Returns (x_i, d_i, r_i, o_i): the normal's unit direction, its foot's offset along
    z_prev from o_prev, its length and its foot on the next axis.
    """
    cross = np.cross(z_prev, z_next)
    w = a_next - o_prev
    if np.linalg.norm(cross) < PARALLEL_TOL:
        perp = w - np.dot(w, z_prev) * z_prev
        r = float(np.linalg.norm(perp))
        if r < INTERSECT_TOL:  # the same line: keep the previous x
            return x_prev, 0.0, 0.0, o_prev.copy()
        x = perp / r
        return x, 0.0, r, o_prev + perp
    nn = float(cross @ cross)
    n = cross / math.sqrt(nn)
    dist = float(np.dot(w, n))
    # feet o_prev + t z_prev and a_next + s z_next, their difference along the cross
    # product c: t |c|² = (w × z_next)·c, s |c|² = (w × z_prev)·c. (Solving the normal
    # equations with z_prev·z_next instead fails on nearly parallel axes: the dot product
    # rounds to 1, the system is singular below ~1e-8 rad and loses digits up to ~1e-4.)
    t = float(np.cross(w, z_next) @ cross) / nn
    s = float(np.cross(w, z_prev) @ cross) / nn
    foot_next = a_next + s * z_next
    if abs(dist) < INTERSECT_TOL:
        return n, float(t), 0.0, foot_next
    x = n if dist > 0 else -n
    return x, float(t), abs(dist), foot_next


def dh_table(robot: Robot) -> DhTable:
    """The standard DH table of ``robot``'s arm chain (revolute and prismatic joints)."""
    origins, axes, prismatic = chain_axes(robot)
    n = len(axes)
    pin.framesForwardKinematics(robot.model, robot.data, np.zeros(robot.nq))
    ee = robot.data.oMf[robot.ee_frame_id]
    T_ee0 = np.array(ee.homogeneous)
    p_ee = np.array(ee.translation)
    o_prev, z_prev = origins[0], axes[0]
    x_prev = None
    frames: list[np.ndarray] = []
    params: list[tuple[float, float, float, np.ndarray]] = []  # (d, r, alpha, x_i)
    for i in range(n):
        if i + 1 < n:
            a_next, z_next = origins[i + 1], axes[i + 1]
        else:  # last frame: z_n ∥ z_{n-1}, x_n towards the ee origin
            a_next, z_next = p_ee, z_prev
        x_seed = x_prev if x_prev is not None else _any_perpendicular(z_prev)
        x_i, d_i, r_i, o_i = _common_normal(o_prev, z_prev, x_seed, a_next, z_next)
        if i + 1 == n:
            d_i = float(np.dot(p_ee - o_prev, z_prev))
            o_i = o_prev + d_i * z_prev + r_i * x_i
        alpha = _signed_angle(z_prev, z_next, x_i)
        if x_prev is None:  # frame 0: x_0 = x_1 at q = 0, so θ_1 has no offset
            x_prev = x_i
            frames.append(_frame(x_i, z_prev, o_prev))
        params.append((d_i, r_i, alpha, x_i))
        frames.append(_frame(x_i, z_next, o_i))
        o_prev, z_prev, x_prev = o_i, z_next, x_i
    rows = []
    for i, (d_i, r_i, alpha, x_i) in enumerate(params):
        x_before = frames[i][:3, 0]
        z_before = frames[i][:3, 2]
        offset = _signed_angle(x_before, x_i, z_before)
        rows.append(
            DhRow(
                joint=robot.joint_names[i],
                r=_tidy(r_i),
                d=_tidy(d_i),
                alpha=_tidy(alpha),
                theta_offset=_tidy(offset),
                variable="d" if prismatic[i] else "theta",
            )
        )
    base = frames[0]
    tool = np.linalg.inv(frames[n]) @ T_ee0
    return DhTable(rows=tuple(rows), base=base, tool=tool)


def _tidy(v: float, eps: float = 1e-14) -> float:
    return 0.0 if abs(v) < eps else float(v)
