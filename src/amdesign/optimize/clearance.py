"""A conservative, vectorised pre-test for the application space's collision check.

:class:`~amdesign.workspace.appspace.Constraints` checks every candidate configuration
with Pinocchio's geometry model (coal), one configuration at a time (~3 µs each). Most
candidates of an application space hold the arm far from the vehicle; this pre-test
proves that in one pass over the batch, and only the configurations it cannot clear go
to coal. The answers are the same by construction:

- each arm link's collision geometry lies inside a *capsule*: the segment from the link's
  joint origin to its child joint's origin (the end-effector frame's origin for the last
  link), with the radius of the farthest corner of the geometries' bounding boxes from
  that segment (a rigid distance, computed once at the neutral configuration);
- each vehicle (root-link) geometry lies inside its axis-aligned box in the body frame
  (:func:`~amdesign.workspace.appspace.root_collision_corners`);
- a capsule and a box are disjoint when, along one body axis, the capsule's extent
  (endpoints ± radius) ends before the box starts, with a margin of
  :data:`MARGIN_M` — then the geometries inside them cannot touch (and, for the pairs
  whose bounding boxes meet, along one of the axes d × e_k: a separating-axis test);
- the other way round, a configuration certainly collides when the axis of an arm
  cylinder (on its link's segment) runs through the inside of a vehicle box that is its
  own bounding box (an axis-aligned box), by more than the margin: coal is not asked.

Lengths in m, body frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

from amdesign.robot import Robot
from amdesign.workspace.appspace import (
    ANGLE_SLACK,
    Constraints,
    box_corners,
    root_collision_corners,
)

MARGIN_M = 1e-6
"""Gap (m) a capsule and a box must keep along an axis to count as apart."""


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances of points ``p`` (K, 3) from the segment ``a``-``b`` (m), (K,)."""
    ab = b - a
    L2 = float(ab @ ab)
    t = np.zeros(p.shape[0]) if L2 == 0.0 else np.clip((p - a) @ ab / L2, 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * ab), axis=1)


@dataclass(frozen=True)
class Capsules:
    """The arm links' capsules (Pinocchio joint ids of the two segment ends, -1 = the
    end-effector origin; radii m) and the vehicle geometries' boxes (lo, hi (K, 3) m)."""

    start: tuple[int, ...]
    end: tuple[int, ...]
    radius: np.ndarray
    box_lo: np.ndarray
    box_hi: np.ndarray
    axes: tuple = ()
    """The arm cylinders whose axis lies on their link's segment a → b: (start, end, t0,
    t1), the axis being a + t (b − a) for t in [t0, t1]."""
    exact: np.ndarray | None = None
    """Per vehicle box, whether it is the geometry itself (an axis-aligned box)."""

    @classmethod
    def of(cls, robot: Robot, checker) -> Capsules | None:
        """The capsules of the arm geometries ``checker`` (a CollisionChecker) pairs with
        the vehicle; None when a link's child is not unique (no segment to use)."""
        model = robot.model
        objs = list(checker.geometry_model.geometryObjects)
        arm_joints = sorted({objs[p.second].parentJoint
                             for p in checker.geometry_model.collisionPairs})
        data = model.createData()
        pin.framesForwardKinematics(model, data, pin.neutral(model))
        ee = model.frames[robot.ee_frame_id]
        start, end, radius, axes = [], [], [], []
        for j in arm_joints:
            children = [c for c in range(1, model.njoints) if model.parents[c] == j]
            if len(children) > 1 or (not children and ee.parentJoint != j):
                return None
            a = np.array(data.oMi[j].translation)
            b = np.array(data.oMi[children[0]].translation if children
                         else data.oMf[robot.ee_frame_id].translation)
            e = children[0] if children else -1
            rho = 0.0
            for g in objs:
                if g.parentJoint != j:
                    continue
                g.geometry.computeLocalAABB()
                lo = np.asarray(g.geometry.aabb_local.min_)
                hi = np.asarray(g.geometry.aabb_local.max_)
                M = data.oMi[j] * g.placement
                corners = box_corners(lo, hi)
                world = corners @ np.asarray(M.rotation).T + np.asarray(M.translation)
                rho = max(rho, float(np.max(_segment_distance(world, a, b))))
                t = _axis_on_segment(g, M, a, b - a)
                if t is not None:
                    axes.append((j, e, *t))
            start.append(j)
            end.append(e)
            radius.append(rho)
        boxes = [c for _, c in root_collision_corners(robot)]
        if not boxes or not start:
            return None
        exact = [isinstance(g.geometry, coal.Box) and float(np.max(np.abs(
            np.asarray(g.placement.rotation) - np.eye(3)))) <= 1e-12
                 for g in robot.collision_model.geometryObjects if g.parentJoint == 0]
        return cls(tuple(start), tuple(end), np.array(radius),
                   np.array([c.min(axis=0) for c in boxes]),
                   np.array([c.max(axis=0) for c in boxes]), tuple(axes),
                   np.array(exact, dtype=bool))

    def clear(self, joint_pos: np.ndarray, ee_pos: np.ndarray, first_id: int = 0
              ) -> np.ndarray:
        """(N,) True where every capsule is apart from every box: joint origins
        ``joint_pos`` (N, nj, 3) by Pinocchio joint id (the first column is joint
        ``first_id``), end-effector origins (N, 3), m (see :meth:`clear_rows`)."""
        return self.clear_rows(np.transpose(joint_pos, (2, 1, 0)), np.transpose(ee_pos),
                               first_id)

    def clear_rows(self, joint_pos: np.ndarray, ee_pos: np.ndarray, first_id: int = 0
                   ) -> np.ndarray:
        """:meth:`clear` on component-major arrays: ``joint_pos`` (3, nj, N) and
        ``ee_pos`` (3, N), m (the batched engine's layout).

        A capsule and a box are apart when, along some unit axis, the segment's and the
        box's projections are more than the radius (plus :data:`MARGIN_M`) apart: the
        body axes first (the capsule's bounding box misses the box), then, for the pairs
        left, the axes d × e_k (d the segment's direction), along which the segment is
        one point — a separating-axis test, conservative since a projection never
        exceeds the distance."""
        n = ee_pos.shape[1]
        blocked = np.zeros(n, dtype=bool)
        lo_b, hi_b = self.box_lo, self.box_hi  # (K, 3)
        for s, e, rho in zip(self.start, self.end, self.radius, strict=True):
            a = joint_pos[:, s - first_id]
            b = ee_pos if e < 0 else joint_pos[:, e - first_id]
            m = rho + MARGIN_M
            lo, hi = np.minimum(a, b) - m, np.maximum(a, b) + m  # (3, N)
            apart = np.zeros((lo_b.shape[0], n), dtype=bool)
            for i in range(3):
                apart |= lo[i] > hi_b[:, i, None]
                apart |= hi[i] < lo_b[:, i, None]
            boxes, rows = np.nonzero(~apart)
            if rows.size:
                sep = _cross_axes_apart(a[:, rows], b[:, rows], lo_b[boxes].T, hi_b[boxes].T,
                                        m)
                blocked[rows[~sep]] = True
        return ~blocked

    def hit_rows(self, joint_pos: np.ndarray, ee_pos: np.ndarray, first_id: int = 0
                 ) -> np.ndarray:
        """(N,) True where an arm cylinder's axis runs through an exact vehicle box shrunk
        by :data:`MARGIN_M` (component-major arrays as :meth:`clear_rows`): the two
        geometries overlap, so coal would say they collide."""
        n = ee_pos.shape[1]
        boxes = np.flatnonzero(self.exact) if self.exact is not None else []
        if not len(boxes) or not self.axes or n == 0:
            return np.zeros(n, dtype=bool)
        ends = []  # every axis' ends side by side: one slab test for all axes and boxes
        for s, e, t0, t1 in self.axes:
            p, q = joint_pos[:, s - first_id], ee_pos if e < 0 else joint_pos[:, e - first_id]
            ends.append((p + t0 * (q - p), p + t1 * (q - p)))
        a = np.concatenate([x for x, _ in ends], axis=1)[:, None, :]  # (3, 1, A·N)
        b = np.concatenate([y for _, y in ends], axis=1)[:, None, :]
        lo = (self.box_lo[boxes] + MARGIN_M).T[:, :, None]  # (3, K, 1)
        hi = (self.box_hi[boxes] - MARGIN_M).T[:, :, None]
        inside = _segment_in_box(a, b, lo, hi).reshape(len(boxes), len(self.axes), n)
        return np.any(inside, axis=(0, 1))


def _axis_on_segment(g, M: pin.SE3, a: np.ndarray, d: np.ndarray):
    """(t0, t1) with the cylinder geometry ``g``'s axis = a + t d for t in [t0, t1] (``M``
    its placement at the neutral configuration), or None (not a cylinder, not on the
    segment a → a + d)."""
    L2 = float(d @ d)
    if not isinstance(g.geometry, coal.Cylinder) or L2 == 0.0:
        return None
    h = float(g.geometry.halfLength)
    z, c = np.asarray(M.rotation)[:, 2], np.asarray(M.translation)
    ends = np.array([c - h * z, c + h * z])  # the axis' two ends
    t = (ends - a) @ d / L2
    if float(np.max(np.abs(ends - (a + t[:, None] * d)))) > 1e-9:
        return None
    return float(t.min()), float(t.max())


def _segment_in_box(a: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray
                    ) -> np.ndarray:
    """True where the segment a-b passes through the open box (lo, hi): slabs along the
    three axes. The first axis of every argument is x, y, z; the others broadcast (a, b
    (3, P) and lo, hi (3,) give (P,); a, b (3, 1, P) and lo, hi (3, K, 1) give (K, P))."""
    d = b - a
    shape = np.broadcast_shapes(a.shape[1:], lo.shape[1:])
    t_lo, t_hi = np.zeros(shape), np.ones(shape)
    inside = np.ones(shape, dtype=bool)
    with np.errstate(divide="ignore", invalid="ignore"):
        for i in range(3):
            flat = np.abs(d[i]) < 1e-15  # parallel to the slab: inside it or never
            inside &= ~flat | ((a[i] > lo[i]) & (a[i] < hi[i]))
            u, v = (lo[i] - a[i]) / d[i], (hi[i] - a[i]) / d[i]
            t_lo = np.maximum(t_lo, np.where(flat, -np.inf, np.minimum(u, v)))
            t_hi = np.minimum(t_hi, np.where(flat, np.inf, np.maximum(u, v)))
    return inside & (t_lo < t_hi)


def _cross_axes_apart(a: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                      margin: float) -> np.ndarray:
    """(P,) True where segment a-b (3, P) and the box [lo, hi] (3, P) are more than
    ``margin`` (m) apart along one of the axes w = d × e_k (d = b − a): along such an
    axis the segment projects to the point a·w, the box to c·w ± Σ|w_i| h_i."""
    d, r = b - a, a - 0.5 * (lo + hi)
    h = 0.5 * (hi - lo)
    sep = np.zeros(a.shape[1], dtype=bool)
    for k in range(3):  # w_i = d_j, w_j = -d_i, w_k = 0
        i, j = (k + 1) % 3, (k + 2) % 3
        norm = np.sqrt(d[i] * d[i] + d[j] * d[j])
        gap = np.abs(d[j] * r[i] - d[i] * r[j]) - (np.abs(d[j]) * h[i] + np.abs(d[i]) * h[j])
        sep |= (norm > 1e-12) & (gap > margin * norm)
    return sep


@dataclass
class PretestedConstraints(Constraints):
    """:class:`Constraints` whose collision test first runs the capsule pre-test on the
    batch (``positions(Q) -> (joint_pos, ee_pos)`` gives the joint origins), then coal on
    the configurations the pre-test could not clear. Same answers as the base class."""

    capsules: Capsules | None = None
    positions: object = None

    @classmethod
    def wrap(cls, cons: Constraints, positions) -> Constraints:
        caps = Capsules.of(cons.robot, cons.checker) if cons.checker.pairs else None
        if caps is None:
            return cons
        fields = {k: getattr(cons, k) for k in cons.__dataclass_fields__}
        return cls(**fields, capsules=caps, positions=positions)

    @classmethod
    def like(cls, cons: Constraints, other: Constraints) -> Constraints:
        """``cons`` with ``other``'s collision checker and pre-test: ``other`` is of a
        robot with the same kinematics and collision geometry (masses alone differ)."""
        fields = {k: getattr(cons, k) for k in cons.__dataclass_fields__}
        fields["checker"] = other.checker
        if not isinstance(other, PretestedConstraints):
            return Constraints(**fields)
        return cls(**fields, capsules=other.capsules, positions=other.positions)

    def cheap_mask(self, Q: np.ndarray, P: np.ndarray, R: np.ndarray) -> np.ndarray:
        """The base class's limits, orientation and clearance, row by row on the batch's
        component-major arrays (a tenth of the time of its (N, 3, 3) products; the same
        tests, the cosine summed in another order: ~1e-16)."""
        r = self.robot
        ok = np.ones(Q.shape[0], dtype=bool)
        for k in range(Q.shape[1]):
            ok &= Q[:, k] >= r.q_lower[k] - 1e-12
            ok &= Q[:, k] <= r.q_upper[k] + 1e-12
        n, u = self.wall_normal_body, self.tool_axis_ee
        Rc, Pc = np.moveaxis(R, 0, -1), P.T  # (3, 3, N), (3, N): views of the batch
        cos = along = 0.0
        for i in np.flatnonzero(n):
            tool_i = sum(u[j] * Rc[i, j] for j in np.flatnonzero(u))  # (R u)_i
            cos = cos + tool_i * n[i]
            along = along + Pc[i] * n[i]
        ok &= cos >= math.cos(self.orientation_tolerance_rad) - ANGLE_SLACK
        ok &= along >= self.tip_min_m
        return ok

    def mask(self, Q: np.ndarray, P: np.ndarray, R: np.ndarray,
             com: np.ndarray | None = None) -> np.ndarray:
        """Every constraint, in the base class's order; coal only where the pre-test
        cannot clear a configuration. ``com`` (N, 3) m: the CoMs when known (the base
        class's thrust test from them, where it has one)."""
        ok = self.cheap_mask(Q, P, R)
        # the batch P comes from: its CoMs and joint origins are there already
        last = getattr(self._kin, "last", None)
        batch = last if last is not None and last.p_ee_body is P else None
        if com is None and batch is not None:
            com = batch.com_body
        idx = np.flatnonzero(ok)
        if idx.size:
            ok[idx] = self.thrust_mask(Q[idx], P[idx]) if com is None \
                else self.thrust_ok(P[idx], com[idx])
        idx = np.flatnonzero(ok)
        if idx.size:
            if batch is not None and batch.joint_pos_body is not None:  # (3, nj, N) rows
                jp, ee, first = np.transpose(batch.joint_pos_body, (2, 1, 0))[:, :, idx], \
                    P.T[:, idx], 1
            else:
                joint_pos, ee_pos = self.positions(Q[idx])
                jp, ee, first = np.transpose(joint_pos, (2, 1, 0)), ee_pos.T, 0
            unsure = np.flatnonzero(~self.capsules.clear_rows(jp, ee, first))
            if unsure.size:
                hit = self.capsules.hit_rows(jp[:, :, unsure], ee[:, unsure], first)
                ok[idx[unsure[hit]]] = False
                for i in idx[unsure[~hit]]:
                    if self.checker.collides(Q[i]):
                        ok[i] = False
        return ok
