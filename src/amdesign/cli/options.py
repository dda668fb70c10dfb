"""Options shared by every analysis command, defined once, and how they build a Robot."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.markup import escape

from amdesign.cli.app import note_on_success
from amdesign.design import Design, Task, load_design, parse_lengths
from amdesign.errors import AmdesignError, ConfigurationError
from amdesign.numbers import parse_number
from amdesign.robot import Robot, load_robot, robot_from_design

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
    bool, typer.Option("--degrees", help="Joint angles (--config) in degrees (default: radians).")
]
OutOpt = Annotated[
    Path | None, typer.Option("-o", "--out", help="Folder to write figures and data into.")
]


def resolve_design(design: Path | None, lengths: str | None) -> Design:
    """The design from ``--design`` (or the default) with ``--lengths`` applied."""
    d = load_design(design)
    if lengths is not None:
        d = d.with_lengths(parse_lengths(lengths))
    return d


def build_robot(
    design: Path | None = None,
    lengths: str | None = None,
    urdf: Path | None = None,
    ee_frame: str | None = None,
    task: TaskArgs | None = None,
) -> Robot:
    """Build the Robot the user asked for: from a URDF (+ frame) or from a design (which
    may itself point at a URDF with ``[robot]``; ``--ee-frame`` then overrides its frame),
    with the task overrides ``task`` applied to the design's ``[task]``. A bare URDF says
    on stderr, in one line, which platform limits and task it borrowed."""
    if urdf is not None:
        if ee_frame is None:
            raise AmdesignError("--urdf needs --ee-frame NAME, the end-effector frame in that URDF")
        if lengths is not None:
            raise AmdesignError("--lengths applies to designs, not to --urdf; drop one of them")
        d = load_design(design)
        where = f"design file {design}" if design is not None else "the default design"
        d = task.apply(d) if task else d
        t = d.task
        note = (f"{Path(urdf).name}: platform limits ({d.platform.name}: max take-off "
                f"{d.platform.max_takeoff_mass_kg:g} kg, thrust limit "
                f"{d.platform.thrust_limit_N:g} N per side) and task (force {t.force_N:g} N, "
                f"friction {t.friction_coefficient:g}, clearance {t.clearance_m:g} m) "
                f"borrowed from {where} '{d.name}'; a design file with [robot] sets them")
        robot = load_robot(urdf, ee_frame, design=d, from_design=False, source_note=note)
        note_on_success(note)
        return robot
    d = resolve_design(design, lengths)
    if ee_frame is not None:
        if d.robot is None:
            raise AmdesignError("--ee-frame goes with --urdf or a design with [robot]; a "
                                "generated design's end-effector frame is 'ee'")
        d = d.model_copy(update={"robot": d.robot.model_copy(update={"ee_frame": ee_frame})})
    return robot_from_design(task.apply(d) if task else d)


# --- the task's overrides, defined once for every analysis command ----------------------

ForceOpt = Annotated[
    float | None,
    typer.Option("--force", help="Task: desired normal force on the wall, N (default: the "
                 "design's task.force_N)."),
]
MuOpt = Annotated[
    float | None,
    typer.Option("--mu", help="Task: friction coefficient, friction load mu × force (default: "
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
StrictOpt = Annotated[
    bool, typer.Option("--strict", help="Exit 1 when any finding of the verdict is FAIL."),
]


@dataclass(frozen=True)
class TaskArgs:
    """The task overrides from the command line (None: the design's value).

    ``force_N`` N, ``mu``, ``wall_normal`` / ``tool_axis`` as typed ``x,y,z``,
    ``orientation_tolerance_deg`` degrees, ``clearance_m`` m.
    """

    force_N: float | None = None
    mu: float | None = None
    wall_normal: str | None = None
    tool_axis: str | None = None
    orientation_tolerance_deg: float | None = None
    clearance_m: float | None = None

    def changes(self) -> dict:
        """The task fields to replace, checked, in SI units."""
        out: dict = {}
        if self.force_N is not None:
            if not (math.isfinite(self.force_N) and self.force_N > 0.0):
                raise AmdesignError(f"--force {self.force_N}: must be a force > 0 N")
            out["force_N"] = float(self.force_N)
        if self.mu is not None:
            if not (math.isfinite(self.mu) and self.mu >= 0.0):
                raise AmdesignError(f"--mu {self.mu}: must be a friction coefficient >= 0")
            out["friction_coefficient"] = float(self.mu)
        for name, text in (("wall_normal", self.wall_normal), ("tool_axis", self.tool_axis)):
            if text is not None:
                v = parse_xyz(text, "--" + name.replace("_", "-"), "any unit (a direction)")
                if float(np.linalg.norm(v)) < 1e-9:
                    raise AmdesignError(f"--{name.replace('_', '-')} '{text}': must be a "
                                        "non-zero direction")
                out[name] = [float(x) for x in v]
        if self.orientation_tolerance_deg is not None:
            out["orientation_tolerance_rad"] = tolerance_rad(self.orientation_tolerance_deg)
        if self.clearance_m is not None:
            if not (math.isfinite(self.clearance_m) and self.clearance_m >= 0.0):
                raise AmdesignError(f"--clearance {self.clearance_m}: must be a length >= 0 m")
            out["clearance_m"] = float(self.clearance_m)
        return out

    def apply(self, design: Design) -> Design:
        """``design`` with the overrides in its task."""
        ch = self.changes()
        return design.with_task(**ch) if ch else design

    def describe(self) -> list[str]:
        """Each override as the user typed it, e.g. ``--force 6``."""
        out = []
        for flag, v in (("--force", self.force_N), ("--mu", self.mu),
                        ("--wall-normal", self.wall_normal), ("--tool-axis", self.tool_axis),
                        ("--orientation-tolerance", self.orientation_tolerance_deg),
                        ("--clearance", self.clearance_m)):
            if v is not None:
                out.append(f"{flag} {v:g}" if isinstance(v, float) else f"{flag} {v}")
        return out


ConfigOpt = Annotated[
    str | None,
    typer.Option("--config", help="Contact configuration q1,q2,... (rad; deg with --degrees). "
                 "Default: the one contact pose (application space, largest minimum servo "
                 "margin)."),
]
OrientationToleranceOpt = Annotated[
    float | None,
    typer.Option("--orientation-tolerance", help="Task: tool axis within this angle of the "
                 "wall normal, [deg] (default: the design's task.orientation_tolerance_rad)."),
]
ClearanceOpt = Annotated[
    float | None,
    typer.Option("--clearance", help="Task: rotor tips to wall [m] (default: the design's "
                 "task.clearance_m)."),
]
DEFAULT_ORIENTATION_TOLERANCE_DEG = round(
    math.degrees(Task.model_fields["orientation_tolerance_rad"].default), 9)
"""The task's default orientation tolerance, degrees (the library's; read from the task
model, so that the options do not import the workspace package)."""


def tolerance_rad(degrees: float) -> float:
    """``--orientation-tolerance`` in degrees, checked, in radians."""
    if not (math.isfinite(degrees) and 0.0 < degrees <= 180.0):
        raise AmdesignError(f"--orientation-tolerance {degrees}: must be an angle in (0, 180] "
                            "degrees")
    return math.radians(degrees)


# --- joint configurations from the command line ----------------------------------------


def parse_config(text: str, robot: Robot, degrees: bool = False) -> np.ndarray:
    """Parse ``--config q1,q2,...`` into a configuration (rad) of ``robot``.

    The count must equal the robot's joint count, every value must be a finite number,
    and ``degrees`` converts from degrees once, here. Raises ConfigurationError. Values
    read as radians that look like degrees (:func:`degrees_hint`) are an error naming
    ``--degrees`` when they are outside the joint limits, and a hint on stderr otherwise.
    """
    unit = "degrees" if degrees else "radians"
    names = ", ".join(robot.joint_names)
    parts = [p.strip() for p in text.split(",")]
    try:
        values = [parse_number(p) for p in parts]
    except ValueError:
        raise ConfigurationError(
            f"--config '{text}': expected {robot.nq} comma-separated numbers in {unit} "
            f"({names})"
        ) from None
    if len(values) != robot.nq:
        raise ConfigurationError(
            f"--config '{text}': expected {robot.nq} joint values ({names}), got {len(values)}"
        )
    for name, v in zip(robot.joint_names, values, strict=True):
        if not math.isfinite(v):
            raise ConfigurationError(
                f"--config: {name} = {v} is not allowed; joint values must be finite {unit}"
            )
    q = np.array(values, dtype=float)
    hint = None if degrees else degrees_hint(q, robot)
    if hint is not None and not robot.within_limits(q):
        raise ConfigurationError(f"--config '{text}' is outside the joint limits read as "
                                 f"radians {hint}")
    if hint is not None:
        from amdesign.cli.app import err_console
        from amdesign.cli.progress import quiet

        if not quiet():
            err_console.print(f"[yellow]hint:[/] {escape('--config is read in radians ' + hint)}",
                              highlight=False)
    return np.radians(q) if degrees else q


def degrees_hint(q_rad: np.ndarray, robot: Robot) -> str | None:
    """A hint when ``--config`` values given in radians look like degrees: a value beyond
    a full turn, or outside the joint limits as radians but inside them as degrees."""
    turn = bool(np.any(np.abs(q_rad) > 2 * math.pi))
    limits = (not robot.within_limits(q_rad)) and robot.within_limits(np.radians(q_rad))
    if not (turn or limits):
        return None
    big = float(q_rad[int(np.argmax(np.abs(q_rad)))])
    return f"({big:g} rad = {math.degrees(big):.0f}°); add --degrees if the values are degrees"


def parse_xyz(text: str, option: str, unit: str) -> np.ndarray:
    """``x,y,z`` from the CLI: three finite numbers (``unit`` says what, for the message)."""
    try:
        values = [parse_number(v) for v in text.split(",")]
    except ValueError:
        raise AmdesignError(f"{option} '{text}': expected three numbers x,y,z in {unit}") from None
    if len(values) != 3:
        raise AmdesignError(f"{option} '{text}': expected 3 values x,y,z, got {len(values)}")
    for name, v in zip("xyz", values, strict=True):
        if not math.isfinite(v):
            raise AmdesignError(f"{option}: {name} = {v} is not allowed; use finite numbers")
    return np.array(values)
