"""Application-space configurations of arms with spare joints, found by projection.

Uniform joint samples rarely put the tool axis of a 5- or 6-joint arm inside a narrow
cone about the wall normal (a 5° cone is 0.2 % of the sphere of directions). The samples
that are already ahead of the propeller tips with the tool nearest the wall normal are
therefore moved onto the cone: damped least squares on the error ``e = a × n`` (tool
axis ``a``, wall normal ``n``; e = 0 and a·n > 0 means aligned), with
``de/dq_i = (J_ω,i × a) × n`` from the ee frame's angular Jacobian (LOCAL_WORLD_ALIGNED),
steps clipped to the joint limits. The results are kept only when they pass every
application-space test (:meth:`Constraints.mask`), so they are application-space
configurations like any other; they are not uniform samples, and the analysis counts them
apart. Angles in rad, body frame.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from amdesign.robot import Robot
from amdesign.workspace.appspace import Constraints
from amdesign.workspace.geometry import smallest

STARTS = 400
"""Samples projected at most (the nearest to facing the wall among those ahead)."""
ITERATIONS = 12
DAMPING = 1e-3


def _step(robot: Robot, q: np.ndarray, tool: np.ndarray, n: np.ndarray
          ) -> tuple[np.ndarray, np.ndarray]:
    """(error a × n (3,), its Jacobian (3, nq)) at ``q``; ``tool`` the tool axis in the ee
    frame, ``n`` the wall normal in the body frame."""
    model, data, fid = robot.model, robot.data, robot.ee_frame_id
    pin.framesForwardKinematics(model, data, q)
    a = np.asarray(data.oMf[fid].rotation) @ tool
    J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[3:]
    da = np.cross(J.T, a)  # (nq, 3): d a / d q_i = J_ω,i × a
    return np.cross(a, n), np.cross(da, n).T


def facing_rows(cons: Constraints, P: np.ndarray, cos: np.ndarray, starts: int = STARTS
                ) -> np.ndarray:
    """Rows ahead of the propeller tips whose tool faces the wall best, at most ``starts``,
    best first (the projection's starting points)."""
    ahead = np.flatnonzero(P @ cons.wall_normal_body >= cons.tip_min_m)
    return ahead[smallest(-cos[ahead], starts)] if ahead.size else ahead


def project_onto_cone(robot: Robot, cons: Constraints, Q: np.ndarray) -> np.ndarray:
    """Application-space configurations (M, nq) rad found by moving the configurations
    ``Q`` (from :func:`facing_rows`) onto the orientation cone (see the module docstring);
    none for arms of fewer than 4 joints."""
    if robot.nq < 4 or Q.shape[0] == 0:
        return np.zeros((0, robot.nq))
    lo, hi = robot.q_lower, robot.q_upper
    tool, n = cons.tool_axis_ee, cons.wall_normal_body
    out = []
    for q in Q:
        q = q.copy()
        for _ in range(ITERATIONS):
            e, Je = _step(robot, q, tool, n)
            if float(e @ e) < 1e-16:
                break
            dq = Je.T @ np.linalg.solve(Je @ Je.T + DAMPING * np.eye(3), -e)
            q = np.clip(q + dq, lo, hi)
        out.append(q)
    Qp = np.array(out)
    Ms = [robot.ee_placement(q) for q in Qp]
    Pp = np.array([m.translation for m in Ms])
    Rp = np.array([m.rotation for m in Ms])
    # a few hundred CoMs: Pinocchio per configuration, not a batched plan built for them
    com = np.array([robot.com(q) for q in Qp]) if cons.vehicle is not None else None
    keep = cons.mask(Qp, Pp, Rp, com) & (cons.tool_cos(Rp) > 0.0)
    return Qp[keep]
