"""Servo sizing: contact loads and joint torques, force capacity, servo selection.

Modules (one concept each):

- :mod:`.loads`: the load case, joint torques and their worst case over configurations
  (:class:`BatchStatics` on the batched kinematics engine).
- :mod:`.capacity`: the largest normal force the servos can press with.
- :mod:`.selection`: the least-mass catalogue servo per joint that carries the load.
- :mod:`.combinations`: one round of the selection solved by checking every combination.
- :mod:`.analysis`: :func:`size_robot`, the entry point, returning a frozen
  :class:`SizingReport`.
- :mod:`.figures`: torque maps over a configuration set.

The servo catalogue itself is core data (:mod:`amdesign.servos`): designs name servos.
"""

from amdesign._lazy import lazy_dir, lazy_getattr

_LAZY = {
    "size_robot": "amdesign.sizing.analysis",
    "SizingReport": "amdesign.sizing.analysis",
    "make_load_case": "amdesign.sizing.loads",
    "force_capacity": "amdesign.sizing.capacity",
    "select_servos": "amdesign.sizing.selection",
}
__getattr__ = lazy_getattr(__name__, _LAZY)
__dir__ = lazy_dir(globals(), _LAZY)
__all__ = list(_LAZY)
