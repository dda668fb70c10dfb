"""`amdesign statics`: pitch and thrusts that hold a contact force (paper Fig. 3)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

from rich.markup import escape

from amdesign.assessment import AssessOptions, assess
from amdesign.cli.app import app, console, handle_errors, print_json
from amdesign.cli.options import (
    ClearanceOpt,
    ConfigOpt,
    DegreesOpt,
    DesignOpt,
    EeFrameOpt,
    ForceOpt,
    JsonOpt,
    LengthsOpt,
    MuOpt,
    OrientationToleranceOpt,
    OutOpt,
    StrictOpt,
    TaskArgs,
    ToolAxisOpt,
    UrdfOpt,
    WallNormalOpt,
    build_vehicle_and_task,
    parse_config,
)
from amdesign.cli.strict import FloatOption, IntOption
from amdesign.cli.tables import table
from amdesign.cli.verdict_out import finish, print_verdict
from amdesign.formatting import ANGLE_DECIMALS, fixed, number
from amdesign.fullsystem.planar.figures import statics_figure
from amdesign.fullsystem.plotting import series_csv
from amdesign.io import check_output_folder, write_files


@app.command("statics")
@handle_errors
def statics_command(
    design: DesignOpt = None,
    lengths: LengthsOpt = None,
    urdf: UrdfOpt = None,
    ee_frame: EeFrameOpt = None,
    config: ConfigOpt = None,
    degrees: DegreesOpt = False,
    max_force: Annotated[
        float, FloatOption("--max-force", help="Largest contact force [N].")
    ] = 20.0,
    points: Annotated[int, IntOption("--points", help="Number of forces (>= 10).")] = 41,
    json_output: JsonOpt = False,
    out: OutOpt = None,
    force: ForceOpt = None,
    mu: MuOpt = None,
    wall_normal: WallNormalOpt = None,
    tool_axis: ToolAxisOpt = None,
    orientation_tolerance: OrientationToleranceOpt = None,
    clearance: ClearanceOpt = None,
    strict: StrictOpt = False,
) -> None:
    """Static equilibrium in contact: pitch, T1 and T2 against the contact force."""
    check_output_folder(out)  # before the work: a file there is refused at the end
    robot, task = build_vehicle_and_task(design, lengths, urdf, ee_frame, TaskArgs(
        force, mu, wall_normal, tool_axis, orientation_tolerance, clearance, degrees=degrees))
    q = tuple(parse_config(config, robot, degrees)) if config is not None else None
    a = assess(robot, task, AssessOptions(config_rad=q, statics_max_force_N=max_force,
                                          statics_points=points))
    result, pose = a.statics, a.contact
    v = a.verdict(("contact", "servos", "statics"))
    verdict = v.findings
    doc = {"robot": robot.name, "task": task.to_dict(),
           "contact_config_rad": pose.config_rad, "contact_pose": pose.to_dict(),
           "equilibrium": a.equilibrium.to_dict(), **result.to_dict(),
           "findings": [f.to_dict() for f in verdict], "verdict": v.to_dict()}
    written: list[str] = []
    if out is not None:
        folder = Path(out)
        csv = series_csv({"force_N": result.force_N, "pitch_rad": result.pitch_rad,
                          "T1_N": result.T1_N, "T2_N": result.T2_N},
                         ["force_N", "pitch_rad", "T1_N", "T2_N"])
        written = [str(p) for p in write_files(folder, {"statics.csv": csv,
                                                         "statics.png": statics_figure(result)})]
        doc["files"] = written
    if json_output:
        print_json(doc)
        finish(verdict, strict)
        return
    n = len(result.force_N)
    step = max(1, n // 10)
    shown = (f"; one in {step} of the {n} points (all: --json, or statics.csv with -o)"
             if step > 1 else "")
    t = table(f"Statics in contact — {robot.name}, μ = {number(result.friction_coefficient)}"
              + shown, ("F_H [N]", "θ [rad]", "T1 [N]", "T2 [N]"), label_column=False)
    for i in range(0, n, step):
        t.add_row(fixed(result.force_N[i]), fixed(result.pitch_rad[i], ANGLE_DECIMALS),
                  fixed(result.T1_N[i]), fixed(result.T2_N[i]))
    console.print(t)
    fmax = result.max_static_force_N
    console.print(
        escape("max static force: "
        + (f"{fmax:.2f} N (limited by {result.limiting})" if fmax is not None else "none"))
    )
    for path in written:
        console.print(f"wrote {escape(path)}", highlight=False, soft_wrap=True)
    print_verdict(v)
    finish(verdict, strict)
