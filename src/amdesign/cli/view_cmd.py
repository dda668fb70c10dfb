"""`amdesign view`: the live 3-D viewer (viser) on 127.0.0.1, until Ctrl-C."""

from __future__ import annotations

import socket
import sys
import time
from typing import Annotated

import typer
from rich.markup import escape

from amdesign.assessment import AssessOptions, assess
from amdesign.cli.app import app, console, handle_errors
from amdesign.cli.options import (
    ConfigDegreesOpt,
    DesignOpt,
    EeFrameOpt,
    LengthsOpt,
    UrdfOpt,
    build_vehicle_and_task,
    parse_config,
)
from amdesign.cli.strict import IntOption
from amdesign.errors import AmdesignError

DEFAULT_PORT = 8080
"""Where the viewer listens by default (the next free port when it is taken)."""


def check_port(port: int, host: str) -> None:
    """Raise unless ``port`` is a valid TCP port that nothing on ``host`` listens on."""
    if not 1 <= port <= 65535:
        raise AmdesignError(f"--port {port}: allowed is 1 to 65535")
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        try:
            s.bind((host, port))
        except OSError as err:
            raise AmdesignError(f"--port {port}: cannot listen on {host}:{port} "
                                f"({err.strerror}); choose another port or leave --port out"
                                ) from None


@app.command("view")
@handle_errors
def view_command(
    design: DesignOpt = None,
    lengths: LengthsOpt = None,
    urdf: UrdfOpt = None,
    ee_frame: EeFrameOpt = None,
    config: Annotated[
        str | None,
        typer.Option("--config", help="Starting configuration q1,q2,... (rad; deg with "
                     "--degrees). Default: the contact pose of 'amdesign statics'."),
    ] = None,
    degrees: ConfigDegreesOpt = False,
    port: Annotated[
        int | None,
        IntOption("--port", help=f"Port on 127.0.0.1 (default: {DEFAULT_PORT}, or the next "
                     "free one)."),
    ] = None,
    samples: Annotated[
        int, IntOption("--samples", help="Joint samples of the workspace and application "
                       "space (the point cloud shows at most 20000).")
    ] = 200_000,
    seed: Annotated[int, IntOption("--seed", help="Seed of the workspace samples.")] = 0,
) -> None:
    """Live 3-D view: joint sliders, tool frame, CoM and contact equilibrium pitch."""
    from amdesign.report.live import LOOPBACK, LiveViewer  # lazy: viser (heavy), on a run only

    if port is not None:
        check_port(port, LOOPBACK)
    if not 100 <= samples <= 2_000_000:
        raise AmdesignError(f"--samples {samples}: allowed is 100 to 2000000")
    robot, task = build_vehicle_and_task(design, lengths, urdf, ee_frame)
    q = None
    if config is not None:
        q = tuple(robot.require_within_limits(parse_config(config, robot, degrees), "--config"))
    a = assess(robot, task, AssessOptions(samples=samples, seed=seed, config_rad=q))
    q0, ws = a.contact_config, a.workspace  # before the server binds: a bad value binds none
    viewer = LiveViewer(robot, task, ws, q0, port=port if port is not None else DEFAULT_PORT,
                        seed=seed)
    try:  # from here a Ctrl-C stops the server, also one that lands while the URL prints
        console.print(f"live viewer for [bold]{escape(robot.name)}[/] at "
                      f"{escape(viewer.url)} (Ctrl-C stops)", highlight=False, soft_wrap=True)
        sys.stdout.flush()
        while True:
            time.sleep(0.5)
    except KeyboardInterrupt:
        pass
    finally:
        viewer.stop()
