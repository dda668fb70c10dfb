"""`amdesign dh`, `amdesign fk`, `amdesign ik`: the arm's kinematics on the command line.

The typer registrations (options and help); the bodies are
:mod:`amdesign.cli.kinematics_out`, which the fast path (:mod:`amdesign.cli.fast`) runs
without typer. The options declared here are the ones the fast path parses; a test holds
the two lists equal.
"""

from __future__ import annotations

from typing import Annotated

import typer

from amdesign.cli.app import app, handle_errors
from amdesign.cli.kinematics_out import dh_output, fk_output, ik_output
from amdesign.cli.options import (
    ConfigDegreesOpt,
    DesignOpt,
    EeFrameOpt,
    JsonOpt,
    LengthsOpt,
    UrdfOpt,
)
from amdesign.cli.strict import IntOption


@app.command("dh")
@handle_errors
def dh_command(
    design: DesignOpt = None,
    lengths: LengthsOpt = None,
    urdf: UrdfOpt = None,
    ee_frame: EeFrameOpt = None,
    json_output: JsonOpt = False,
) -> None:
    """Standard DH table (theta = q + offset) with the base and tool transforms."""
    dh_output(design, lengths, urdf, ee_frame, json_output)


@app.command("fk")
@handle_errors
def fk_command(
    config: Annotated[
        str, typer.Option("--config", help="Joint values q1,q2,... (rad, or deg with --degrees).")
    ],
    degrees: ConfigDegreesOpt = False,
    design: DesignOpt = None,
    lengths: LengthsOpt = None,
    urdf: UrdfOpt = None,
    ee_frame: EeFrameOpt = None,
    json_output: JsonOpt = False,
) -> None:
    """End-effector pose in the body frame and its Jacobian (LOCAL_WORLD_ALIGNED)."""
    fk_output(config, degrees, design, lengths, urdf, ee_frame, json_output)


@app.command("ik")
@handle_errors
def ik_command(
    target: Annotated[
        str, typer.Option("--target", help="End-effector position x,y,z in the body frame [m].")
    ],
    method: Annotated[
        str, typer.Option("--method", help="auto (analytic for RRR), analytic or numeric.")
    ] = "auto",
    seed: Annotated[int, IntOption("--seed", help="Seed of the numeric restarts.")] = 0,
    design: DesignOpt = None,
    lengths: LengthsOpt = None,
    urdf: UrdfOpt = None,
    ee_frame: EeFrameOpt = None,
    json_output: JsonOpt = False,
) -> None:
    """Every joint configuration that puts the tool tip on --target (within the limits)."""
    ik_output(target, method, seed, design, lengths, urdf, ee_frame, json_output)
