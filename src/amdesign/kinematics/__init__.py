"""Kinematics of the arm on Pinocchio: FK and Jacobians, DH table, IK, the batched engine.

Modules (one concept each):

- :mod:`.fk`: forward kinematics and Jacobians of the end-effector frame at one
  configuration (body frame, LOCAL_WORLD_ALIGNED).
- :mod:`.dh`: :func:`dh_table` — the standard DH table computed from the joint axes.
- :mod:`.ik`: :func:`solve_ik` — analytic IK for a yaw-pitch-pitch chain, numeric otherwise.
- :mod:`.batch`: :class:`BatchKinematics` — FK, translational Jacobians and CoM for N
  configurations, from a compiled plan (:mod:`._expr`, the symbolic chain;
  :mod:`._plan`, the compiler; :mod:`._params`, run-time constants; :mod:`._structure`,
  plans shared by chains that differ only in lengths and masses).
"""

from amdesign._lazy import lazy_dir, lazy_getattr

_LAZY = {
    "fk": "amdesign.kinematics.fk",
    "ee_position": "amdesign.kinematics.fk",
    "jacobian": "amdesign.kinematics.fk",
    "translational_jacobian": "amdesign.kinematics.fk",
    "dh_table": "amdesign.kinematics.dh",
    "solve_ik": "amdesign.kinematics.ik",
    "BatchKinematics": "amdesign.kinematics.batch",
}
__getattr__ = lazy_getattr(__name__, _LAZY)
__dir__ = lazy_dir(globals(), _LAZY)
__all__ = list(_LAZY)
