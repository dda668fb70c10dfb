"""Options shared by every analysis command, defined once (typer annotations), and the task
overrides; how they build a Robot is :mod:`amdesign.cli.robot_args`."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

from amdesign.cli.robot_args import (  # noqa: F401 (the command modules import them here)
    build_robot,
    build_vehicle_and_task,
    degrees_hint,
    parse_config,
    parse_xyz,
    resolve_design,
)
from amdesign.cli.strict import FloatOption
from amdesign.cli.task_args import TaskArgs, tolerance_rad  # noqa: F401 (re-exported)
from amdesign.task import Task

DesignOpt = Annotated[
    Path | None,
    typer.Option("--design", help="Design file (TOML). Default: the paper's M100 RRR design."),
]
LengthsOpt = Annotated[
    str | None,
    typer.Option(
        "--lengths", help="Override link lengths l1,l2,l3 [m], e.g. 0.06,0.32,0.205."
    ),
]
UrdfOpt = Annotated[
    Path | None,
    typer.Option("--urdf", help="Analyse this URDF instead (root link = multirotor body)."),
]
EeFrameOpt = Annotated[
    str | None, typer.Option("--ee-frame", help="End-effector frame name in --urdf.")
]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON document and nothing else.")]
DegreesOpt = Annotated[
    bool, typer.Option("--degrees", help="Angles (--config, --orientation-tolerance) in "
                       "degrees (default: radians).")
]
ConfigDegreesOpt = Annotated[
    bool, typer.Option("--degrees", help="--config in degrees (default: radians).")
]
"""``--degrees`` of the commands whose only angle option is ``--config`` (fk, view)."""
OutOpt = Annotated[
    Path | None, typer.Option("-o", "--out", help="Folder to write figures and data into.")
]


# --- the task's overrides, defined once for every analysis command ----------------------

ForceOpt = Annotated[
    float | None,
    FloatOption("--force", help="Task: desired normal force on the wall, N (default: the "
                 "design's task.force_N)."),
]
MuOpt = Annotated[
    float | None,
    FloatOption("--mu", help="Task: friction coefficient, friction load mu × force (default: "
                 "the design's task.friction_coefficient)."),
]
WallNormalOpt = Annotated[
    str | None,
    typer.Option("--wall-normal", help="Task: wall normal x,y,z in the world frame, vehicle → "
                 "wall (default: the design's task.wall_normal, +x)."),
]
ToolAxisOpt = Annotated[
    str | None,
    typer.Option("--tool-axis", help="Task: tool axis x,y,z in the end-effector frame "
                 "(default: the design's task.tool_axis, x)."),
]
PressOpt = Annotated[
    float | None,
    FloatOption("--press-time", help="Task: duty cycle, seconds the tool presses per touch "
                "[s] (default: the design's task.press_s)."),
]
CycleOpt = Annotated[
    float | None,
    FloatOption("--cycle-time", help="Task: duty cycle, seconds of one touch and the move to "
                "the next [s] (default: the design's task.cycle_s)."),
]
ServosOpt = Annotated[
    Path | None,
    typer.Option("--servos", help="More servos for this design: a TOML file of [[servo]] "
                 "tables (the catalogue's schema)."),
]
LevelOpt = Annotated[
    bool,
    typer.Option("--level", help="Size with the body level (the paper's torque table) "
                 "instead of at the contact equilibrium's pitch."),
]
StrictOpt = Annotated[
    bool, typer.Option("--strict", help="Exit 1 when any finding of the verdict is FAIL."),
]


ConfigOpt = Annotated[
    str | None,
    typer.Option("--config", help="Contact configuration q1,q2,... (rad; deg with --degrees). "
                 "Default: the one contact pose (application space, largest minimum servo "
                 "margin)."),
]
OrientationToleranceOpt = Annotated[
    float | None,
    FloatOption("--orientation-tolerance", help="Task: tool axis within this angle of the "
                 "wall normal [rad] ([deg] with --degrees; default: the design's "
                 "task.orientation_tolerance_rad)."),
]
ClearanceOpt = Annotated[
    float | None,
    FloatOption("--clearance", help="Task: rotor tips to wall [m] (default: the design's "
                 "task.clearance_m)."),
]
DEFAULT_ORIENTATION_TOLERANCE_DEG = round(
    math.degrees(Task.model_fields["orientation_tolerance_rad"].default), 9)
"""The task's default orientation tolerance, degrees (the library's; read from the task
model, so that the options do not import the workspace package)."""
