"""How the command line's ``--design``, ``--lengths``, ``--urdf``, ``--ee-frame``,
``--config`` and ``--target`` become a Robot, a configuration and a point, without typer
(the kinematics fast path, :mod:`amdesign.cli.fast`, uses them too)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
from rich.markup import escape

from amdesign.cli.edge import err_console, note_on_success
from amdesign.cli.progress import quiet
from amdesign.cli.task_args import TaskArgs, parse_xyz  # noqa: F401 (parse_xyz re-exported)
from amdesign.design import Design, load_design, read_servo_entries
from amdesign.errors import (
    AmdesignError,
    ConfigurationError,
    ConfigurationFormError,
    DesignError,
    LengthsFormError,
    UrdfError,
)
from amdesign.formatting import ANGLE_DECIMALS, number
from amdesign.numbers import parse_number
from amdesign.robot import Robot, load_robot, robot_from_design
from amdesign.task import Task


def resolve_design(design: Path | None, lengths: str | None,
                   servos: Path | None = None) -> Design:
    """The design from ``--design`` (or the default) with ``--lengths`` applied and the
    ``[[servo]]`` tables of ``--servos`` added to its own."""
    entries = read_servo_entries(servos) if servos is not None else []
    # the entries join the design before it is checked: its arm.servos may name them
    d = load_design(design, entries, f"--servos {servos}")
    if lengths is not None:
        d = d.with_lengths(parse_lengths(lengths))
    return d


def build_robot(
    design: Path | None = None,
    lengths: str | None = None,
    urdf: Path | None = None,
    ee_frame: str | None = None,
    servos: Path | None = None,
    vehicle: bool = True,
) -> Robot:
    """Build the Robot the user asked for: from a URDF (+ frame) or from a design (which
    may itself point at a URDF with ``[robot]``; ``--ee-frame`` then overrides its frame).
    A bare URDF borrows the design's platform, end-effector and task but its body's mass,
    the URDF root link's (so the payload limit is the borrowed take-off mass less it).
    ``vehicle``: the command analyses the vehicle (its mass, attitude, thrusts), so a bare
    URDF whose root link has no mass (a fixed-base arm: not a multirotor body) is refused;
    without, it is analysed as an arm on a massless body, and its note says so."""
    if urdf is not None:
        if ee_frame is None:
            raise AmdesignError("--urdf needs --ee-frame NAME, the end-effector frame in that URDF")
        if lengths is not None:
            raise AmdesignError("--lengths applies to designs, not to --urdf; drop one of them")
        d = resolve_design(design, None, servos)
        where = f"design file {design}" if design is not None else "the default design"
        note = (f"{Path(urdf).name}: platform limits ({d.platform.name}: max take-off "
                f"{d.platform.max_takeoff_mass_kg:g} kg, thrust limit "
                f"{d.platform.thrust_limit_N:g} N per side) and task borrowed from {where} "
                f"'{d.name}'; a design file with [robot] sets them")
        robot = load_robot(urdf, ee_frame, design=d, from_design=False, source_note=note)
        if not robot.platform_mass_kg > 0.0:  # a world or mount link, not a vehicle
            if vehicle:
                raise UrdfError(
                    f"URDF '{urdf}': its root link '{robot.root_link}' has no mass, so it is "
                    "not a multirotor body (the root link is the vehicle: its mass, CoM and "
                    "inertia); give the body a mass, or a design file with [robot] urdf and "
                    "platform.mass_kg")
            return dataclasses.replace(robot, source_note=(  # the arm's kinematics only
                f"{note}; its root link '{robot.root_link}' has no mass, so every figure is "
                "the arm's on a massless body (the application space's attitude and the CoG "
                "shift too; without collision geometry there, the clearance counts from the "
                "root's origin)"))
        # the body is the URDF's: its mass, not the lender's
        return dataclasses.replace(robot, design=d.model_copy(update={
            "platform": d.platform.model_copy(update={"mass_kg": robot.platform_mass_kg})}))
    d = resolve_design(design, lengths, servos)
    if ee_frame is not None:
        if d.robot is None:
            raise AmdesignError("--ee-frame goes with --urdf or a design with [robot]; a "
                                "generated design's end-effector frame is 'ee'")
        d = d.model_copy(update={"robot": d.robot.model_copy(update={"ee_frame": ee_frame})})
    return robot_from_design(d)


def build_vehicle_and_task(
    design: Path | None = None,
    lengths: str | None = None,
    urdf: Path | None = None,
    ee_frame: str | None = None,
    task: TaskArgs | None = None,
    servos: Path | None = None,
    vehicle: bool = True,
) -> tuple[Robot, Task]:
    """The Robot (:func:`build_robot`) and the task: the design's ``[task]`` with the command
    line's overrides. A bare URDF says on stderr, in one line, which platform limits and
    task it borrowed."""
    robot = build_robot(design, lengths, urdf, ee_frame, servos, vehicle=vehicle)
    t = robot.design.task if task is None else task.apply(robot.design.task)
    if urdf is not None:
        note_on_success(f"{robot.source_note} (force {number(t.force_N)} N, friction "
                        f"{number(t.friction_coefficient)}, clearance {number(t.clearance_m)} m)")
    return robot, t


# --- joint configurations from the command line ----------------------------------------


def parse_config(text: str, robot: Robot, degrees: bool = False) -> np.ndarray:
    """Parse ``--config q1,q2,...`` into a configuration of ``robot`` (rad; m at a
    prismatic joint).

    The count must equal the robot's joint count, every value must be a finite number,
    and ``degrees`` converts the revolute joints' values from degrees once, here (a
    prismatic joint's value is in m either way). Raises ConfigurationError. Values read as
    radians that look like degrees (:func:`degrees_hint`) are an error naming
    ``--degrees`` when they are outside the joint limits, and a hint on stderr otherwise.
    """
    units = robot.joint_units
    unit = "degrees" if degrees else "radians"
    if units.sliding:
        unit += f" (m for {', '.join(units.sliding)})"
    names = ", ".join(robot.joint_names)
    parts = [p.strip() for p in text.split(",")]
    try:
        values = [parse_number(p) for p in parts]
    except ValueError:
        raise ConfigurationFormError(
            f"--config '{text}': expected {robot.nq} comma-separated numbers in {unit} "
            f"({names})"
        ) from None
    if len(values) != robot.nq:
        raise ConfigurationFormError(
            f"--config '{text}': expected {robot.nq} joint values ({names}), got {len(values)}"
        )
    for name, v in zip(robot.joint_names, values, strict=True):
        if not math.isfinite(v):
            raise ConfigurationError(
                f"--config: {name} = {v} is not allowed; joint values must be finite {unit}"
            )
    q = np.array(values, dtype=float)
    if not degrees:
        q = _onto_limits(q, robot)
    hint = None if degrees else degrees_hint(q, robot)
    if hint is not None and not robot.within_limits(q):
        raise ConfigurationError(f"--config '{text}' is outside the joint limits read as "
                                 f"radians ({_past_limit(q, robot)}) {hint}")
    if hint is not None:
        if not quiet():
            err_console.print(f"[yellow]hint:[/] {escape('--config is read in radians ' + hint)}",
                              highlight=False)
    return _from_degrees(q, robot) if degrees else q


PRINTED_SLACK = 0.5 * 10.0 ** -ANGLE_DECIMALS
"""How far past a joint limit a ``--config`` value in rad (m at a slide) is read as that
limit: half the last digit of a pose as the tool prints it (:data:`ANGLE_DECIMALS`), so
that a printed pose that sits on a limit is read back (borinot's contact pose prints
1.671 rad for its limit 1.6708). Any farther is outside the limits, as before."""


def _onto_limits(q: np.ndarray, robot: Robot) -> np.ndarray:
    """``q`` with each value past a limit by at most :data:`PRINTED_SLACK` set on that
    limit, said in a hint on stderr (unless ``-q``)."""
    out, moved = q.copy(), []
    units = robot.joint_units
    for i, name in enumerate(robot.joint_names):
        for limit, past in ((robot.q_upper[i], q[i] - robot.q_upper[i]),
                            (robot.q_lower[i], robot.q_lower[i] - q[i])):
            if 0.0 < past <= PRINTED_SLACK * (1.0 + 1e-9):
                out[i] = limit
                moved.append(f"{name} {q[i]:g} as its limit {limit:.6g} {units.value(i)}")
    if moved and not quiet():
        err_console.print("[yellow]hint:[/] " + escape(
            f"--config read {'; '.join(moved)} (within the printed poses' rounding, "
            f"{PRINTED_SLACK:g})"), highlight=False)
    return out


def _past_limit(q: np.ndarray, robot: Robot) -> str:
    """'j1 = 1.672 rad > its upper limit 1.6708' for the first joint of ``q`` outside its
    limits ('' when none is)."""
    units = robot.joint_units
    for i, name in enumerate(robot.joint_names):
        lo, hi, u = robot.q_lower[i], robot.q_upper[i], units.value(i)
        if q[i] > hi:
            return f"{name} = {q[i]:g} {u} > its upper limit {hi:.6g}"
        if q[i] < lo:
            return f"{name} = {q[i]:g} {u} < its lower limit {lo:.6g}"
    return ""


def _from_degrees(q: np.ndarray, robot: Robot) -> np.ndarray:
    """``q`` with its revolute joints' values converted from degrees to rad (a prismatic
    joint's value, m, unchanged)."""
    slides = np.array(robot.joint_units.prismatic, dtype=bool)
    return np.where(slides, q, np.radians(q))


def degrees_hint(q_rad: np.ndarray, robot: Robot) -> str | None:
    """A hint when ``--config`` values given in radians look like degrees: a revolute
    joint's value beyond a full turn, or outside the joint limits as radians but inside
    them as degrees (prismatic joints' values, m, are not angles)."""
    slides = np.array(robot.joint_units.prismatic, dtype=bool)
    angles_rad = np.where(slides, 0.0, q_rad)
    turn = bool(np.any(np.abs(angles_rad) > 2 * math.pi))
    limits = (not robot.within_limits(q_rad)) and robot.within_limits(_from_degrees(q_rad,
                                                                                    robot))
    if not (turn or limits):
        return None
    big = float(q_rad[int(np.argmax(np.abs(angles_rad)))])
    return f"({big:g} rad = {math.degrees(big):.0f}°); add --degrees if the values are degrees"


def parse_lengths(text: str) -> list[float]:
    """Parse ``l1,l2,l3`` (m) from the CLI; three positive finite numbers. Not three
    numbers: LengthsFormError (a malformed command line, exit 2); a length that is not positive
    and finite: DesignError (exit 1)."""
    parts = text.split(",")
    if len(parts) != 3:
        raise LengthsFormError(
            f"--lengths '{text}': expected 3 lengths (l1,l2,l3), got {len(parts)}")
    values = []
    for name, part in zip(("l1", "l2", "l3"), parts, strict=True):
        try:
            v = parse_number(part)
        except ValueError:
            raise LengthsFormError(
                f"--lengths '{text}': {name} = '{part}' is not a number; expected three "
                "numbers in metres, e.g. 0.06,0.32,0.205"
            ) from None
        if not math.isfinite(v) or v <= 0.0:
            raise DesignError(
                f"--lengths: {name} = {v} must be a positive finite length in metres"
            )
        values.append(v)
    return values
