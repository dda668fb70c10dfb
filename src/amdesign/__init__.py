"""amdesign: design aerial manipulators from one URDF or one design file.

The public API: load a design or a URDF into a :class:`Robot`, then ``assess(robot, task)``
and read the :class:`Assessment`'s stages (or call an analysis). Every result has
``to_dict()``; nothing here prints or reads files
beyond the design and URDF it is given. Everything but the errors is imported on first use
(Pinocchio, pydantic included), so ``import amdesign`` and ``amdesign --help`` stay quick.
"""

from amdesign._lazy import lazy_dir, lazy_getattr
from amdesign.errors import AmdesignError

_LAZY = {
    "Design": "amdesign.design",
    "default_design": "amdesign.design",
    "load_design": "amdesign.design",
    "Task": "amdesign.task",
    "Robot": "amdesign.robot",
    "assess": "amdesign.assessment",
    "Assessment": "amdesign.assessment",
    "AssessOptions": "amdesign.assessment",
    "example_robot_urdf": "amdesign.robot",
    "load_robot": "amdesign.robot",
    "robot_from_design": "amdesign.robot",
    "BatchKinematics": "amdesign.kinematics.batch",
    "analyse_workspace": "amdesign.workspace.analysis",
    "application_space": "amdesign.workspace.application",
    "make_load_case": "amdesign.sizing.loads",
    "size_robot": "amdesign.sizing.analysis",
    "select_servos": "amdesign.sizing.selection",
    "force_capacity": "amdesign.sizing.capacity",
    "planar_params": "amdesign.fullsystem.planar.params",
    "solve_statics": "amdesign.statics",
    "simulate": "amdesign.fullsystem.planar.simulate",
    "simulate_transition": "amdesign.fullsystem.planar.transition",
    "run_sweep": "amdesign.fullsystem.planar.sweep",
    "run_optimize": "amdesign.optimize.execution",
    "dh_table": "amdesign.kinematics.dh",
    "solve_ik": "amdesign.kinematics.ik",
    "build_report": "amdesign.report.build",
}

__getattr__ = lazy_getattr(__name__, _LAZY)
__dir__ = lazy_dir(globals(), _LAZY)

__all__ = ["AmdesignError", *_LAZY]
