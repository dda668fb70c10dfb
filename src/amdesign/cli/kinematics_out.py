"""What `amdesign dh`, `fk` and `ik` print: the command bodies, without typer.

:mod:`amdesign.cli.kinematics_cmd` registers them on the typer application, and the fast
path (:mod:`amdesign.cli.fast`) calls them directly; both run them inside the same error
edge (:func:`amdesign.cli.edge.guard`), so the output is the same. Units: m, rad (a
prismatic joint's value in m).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from rich.markup import escape

from amdesign.cli.edge import console, fail, print_json, usage_check
from amdesign.cli.robot_args import build_robot, parse_config, parse_xyz
from amdesign.cli.tables import table
from amdesign.formatting import fixed, number
from amdesign.kinematics.fk import fk, jacobian
from amdesign.results import jsonable


def _matrix_table(title: str, M: np.ndarray):
    t = table(title, [str(k) for k in range(M.shape[1])], show_header=False,
              label_column=False)
    for row in M:
        t.add_row(*(fixed(v, 6) for v in row))
    return t


def dh_output(design: Path | None, lengths: str | None, urdf: Path | None,
              ee_frame: str | None, json_output: bool) -> None:
    """Print the standard DH table with the base and tool transforms (``--json``: one
    document)."""
    from amdesign.kinematics.dh import (  # lazy: start-up, `fk` does not need it
        DH_VARIABLE,
        dh_table,
    )

    robot = build_robot(design, lengths, urdf, ee_frame, vehicle=False)
    table_ = dh_table(robot)
    if json_output:
        print_json(table_.to_dict())
        return
    out = table(f"DH table of {robot.name}: A = Rz(θ)·Tz(d)·Tx(a)·Rx(α), "
                f"{table_.variable_rule}; the link "
                "length a is the 'r' of the JSON", ("i", "joint", "variable", "a (r) [m]",
                                                    "d [m]", "α [rad]", "α [deg]",
                                                    "θ offset [rad]"),
                left=("joint",))
    for i, row in enumerate(table_.rows, start=1):
        out.add_row(
            str(i), escape(row.joint), DH_VARIABLE[row.variable], number(row.r, 6),
            number(row.d, 6), fixed(row.alpha, 6), fixed(math.degrees(row.alpha), 3),
            fixed(row.theta_offset, 6),
        )
    console.print(out)
    console.print(_matrix_table("base: body → DH frame 0", table_.base))
    console.print(_matrix_table(f"tool: DH frame {len(table_.rows)} → {robot.ee_frame}",
                                table_.tool))


def fk_output(config: str, degrees: bool, design: Path | None, lengths: str | None,
              urdf: Path | None, ee_frame: str | None, json_output: bool) -> None:
    """Print the end-effector pose in the body frame and its Jacobian at ``config``."""
    robot = build_robot(design, lengths, urdf, ee_frame, vehicle=False)
    q = parse_config(config, robot, degrees)
    M = fk(robot, q)
    J = np.asarray(jacobian(robot, q)).reshape(6, -1)  # (6,) from Pinocchio when nv = 1
    within = robot.within_limits(q)
    if json_output:
        print_json(
            jsonable(
                {
                    "joints": robot.joint_names,
                    "q": q,
                    "within_limits": within,
                    "frame": robot.ee_frame,
                    "position": np.array(M.translation),
                    "rotation": np.array(M.rotation),
                    "jacobian": J,
                    "jacobian_frame": "LOCAL_WORLD_ALIGNED",
                }
            )
        )
        return
    units = robot.joint_units
    pos = table(f"{robot.ee_frame} in the body frame",
                ("joint", f"q [{units.values}]", "q [deg]"))
    for i, (name, v) in enumerate(zip(robot.joint_names, q, strict=True)):
        deg = "—" if units.prismatic[i] else fixed(math.degrees(v), 3)  # a length: no degrees
        pos.add_row(escape(name), fixed(v, 6), deg)
    console.print(pos)
    if not within:
        console.print("[yellow]warning:[/] the configuration is outside the joint limits")
    x, y, z = np.array(M.translation)
    console.print(escape(f"position [m]: x = {fixed(x, 6)}, y = {fixed(y, 6)}, "
                         f"z = {fixed(z, 6)}"), highlight=False)
    console.print(_matrix_table("rotation R_ee_body", np.array(M.rotation)))
    jt = table(f"Jacobian J_ee_world (LOCAL_WORLD_ALIGNED): rows vx vy vz "
               f"[{units.mixed('m/rad', 'm/m')}], wx wy wz [{units.mixed('rad/rad', 'rad/m')}]",
               ("row", *robot.joint_names))
    for label, row in zip(("vx", "vy", "vz", "wx", "wy", "wz"), J, strict=True):
        jt.add_row(label, *(fixed(v, 6) for v in row))
    console.print(jt)


def ik_output(target: str, method: str, seed: int, design: Path | None, lengths: str | None,
              urdf: Path | None, ee_frame: str | None, json_output: bool) -> None:
    """Print every joint configuration that puts the tool tip on ``target``; an
    unreachable target is a one-line error (``--json``: the error with the result)."""
    robot = build_robot(design, lengths, urdf, ee_frame, vehicle=False)
    xyz = parse_xyz(target, "--target", "metres, e.g. 0.4,0,0.2")
    from amdesign.kinematics.ik import check_ik_method, solve_ik  # lazy: `fk` needs neither

    usage_check(check_ik_method, method)  # not one of the choices: exit 2
    result = solve_ik(robot, xyz, seed=seed, method=method)
    doc = {**result.to_dict(), "joints": robot.joint_names}
    if not result.reachable:
        x, y, z = result.target_m
        message = f"--target ({x:g}, {y:g}, {z:g}) m is unreachable: {result.reason}"
        if json_output:  # one document: the error, and the result that explains it
            print_json({"error": message, **doc})
        raise fail(message, json_output=False)
    if json_output:
        print_json(doc)
        return
    where = ", ".join(f"{v:g}" for v in result.target_m)
    values = ("joint angles" if not robot.joint_units.sliding else "joint values") + \
        f" [{robot.joint_units.values}]"
    t = table(f"IK of ({where}) m, {result.method}; {values}",
              ("#", "branch", *robot.joint_names, "residual [m]"), left=("branch",))
    for i, sol in enumerate(result.solutions, start=1):
        label = sol.branch if result.method == "numeric" else f"yaw {sol.yaw_index}, {sol.branch}"
        t.add_row(str(i), escape(label), *(fixed(v, 6) for v in sol.q),
                  f"{sol.residual_m:.2e}")
    console.print(t)
    if result.singular:
        console.print(f"[yellow]singular:[/] {escape(str(result.singular))}")
