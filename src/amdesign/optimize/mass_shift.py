"""The whole-vehicle CoM of a robot whose masses alone differ from another's.

The as-built design (the design with its chosen servos) has the design's kinematics; only
its servo masses differ. Each servo housing sits at the origin of its joint, on the link
before it (:mod:`amdesign.sizing.selection`), so the as-built robot is the design plus a
point mass Δm_k at joint k's origin p_k(q) and a constant change of the root body (the
first servo, fixed to it). Its CoM at any configuration follows from the design's:

    c_built(q) = (M c(q) + Δ(m c)_root + Σ_k Δm_k p_k(q)) / M_built,

exact (to rounding) and with no second compiled plan. :meth:`MassShift.between` derives
Δm from the two Pinocchio models and returns None unless the difference is of this form
(other kinematics, or a body whose first mass moment changed otherwise). SI units, body
frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from amdesign.robot import Robot

_TOL = 1e-12
"""Largest mismatch (m, kg·m, kg) for two models' numbers to count as equal."""


def _close(x, y) -> bool:
    """Two arrays of model numbers equal within :data:`_TOL`."""
    return float(np.max(np.abs(np.asarray(x) - np.asarray(y)), initial=0.0)) <= _TOL


def _same_kinematics(a, b) -> bool:
    """Same joints, parents, placements, limits and end-effector frame (Pinocchio models)."""
    if a.njoints != b.njoints or list(a.parents) != list(b.parents) or a.nq != b.nq:
        return False
    for j in range(1, a.njoints):
        if a.joints[j].shortname() != b.joints[j].shortname():
            return False
        if not _close(a.jointPlacements[j].homogeneous, b.jointPlacements[j].homogeneous):
            return False
    return bool(np.array_equal(a.lowerPositionLimit, b.lowerPositionLimit)
                and np.array_equal(a.upperPositionLimit, b.upperPositionLimit))


def _total_mass(model) -> float:
    """Root body and every arm body, kg (the batched engine's sum, in its order)."""
    return float(model.inertias[0].mass) + sum(float(model.inertias[j].mass)
                                               for j in range(1, model.njoints))


@dataclass(frozen=True)
class MassShift:
    """Point masses ``dm`` (kg) at the origins of the engine joints ``joints`` (indices
    into :class:`~amdesign.kinematics.batch.BatchResult`'s ``joint_pos_body``, Pinocchio
    id − 1), a constant root first-moment change ``root_dmc`` (kg·m, body frame), and the
    two total masses (kg)."""

    joints: tuple[int, ...]
    dm: tuple[float, ...]
    root_dmc: np.ndarray
    mass_from_kg: float
    mass_to_kg: float

    @classmethod
    def between(cls, source: Robot, target: Robot) -> MassShift | None:
        """The shift from ``source``'s masses to ``target``'s, or None when the two differ
        otherwise (kinematics, end-effector frame, or a body's first mass moment that is
        not a point mass at its child joint's origin)."""
        a, b = source.model, target.model
        if not _same_kinematics(a, b) or source.ee_frame_id != target.ee_frame_id:
            return None
        fa, fb = a.frames[source.ee_frame_id], b.frames[target.ee_frame_id]
        if fa.parentJoint != fb.parentJoint or not _close(fa.placement.homogeneous,
                                                          fb.placement.homogeneous):
            return None
        joints, dm = [], []
        for j in range(1, a.njoints):
            ia, ib = a.inertias[j], b.inertias[j]
            d_m = float(ib.mass) - float(ia.mass)
            d_h = float(ib.mass) * np.asarray(ib.lever) - float(ia.mass) * np.asarray(ia.lever)
            if abs(d_m) <= _TOL and np.all(np.abs(d_h) <= _TOL):
                continue
            children = [c for c in range(1, a.njoints) if a.parents[c] == j]
            if len(children) != 1:
                return None
            t = np.asarray(a.jointPlacements[children[0]].translation)
            if not _close(d_h, d_m * t):
                return None
            joints.append(children[0] - 1)
            dm.append(d_m)
        ra, rb = a.inertias[0], b.inertias[0]
        root = float(rb.mass) * np.asarray(rb.lever) - float(ra.mass) * np.asarray(ra.lever)
        return cls(tuple(joints), tuple(dm), root, _total_mass(a), _total_mass(b))

    def com(self, com_from: np.ndarray, joint_pos: np.ndarray) -> np.ndarray:
        """The target's whole-vehicle CoMs (N, 3) m from the source's ``com_from`` (N, 3)
        and the joint origins ``joint_pos`` (N, nj, 3) m at the same configurations
        (computed component by component: the batch's arrays are component-major)."""
        out = np.empty((3, com_from.shape[0]))
        for i in range(3):
            first = com_from[:, i] * self.mass_from_kg + self.root_dmc[i]
            for k, d in zip(self.joints, self.dm, strict=True):
                first += d * joint_pos[:, k, i]
            np.divide(first, self.mass_to_kg, out=out[i])
        return out.T
