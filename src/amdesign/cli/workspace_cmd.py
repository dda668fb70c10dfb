"""`amdesign workspace`: reach, X-Z section, volume, application space, CoG shift."""

from __future__ import annotations

import math
from typing import Annotated

import typer
from rich.markup import escape

from amdesign.assessment import AssessOptions, assess
from amdesign.cli.app import app, console, handle_errors, print_json
from amdesign.cli.options import (
    ClearanceOpt,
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
)
from amdesign.cli.progress import progress
from amdesign.cli.strict import IntOption
from amdesign.cli.tables import table
from amdesign.cli.verdict_out import finish, print_verdict
from amdesign.contact import ContactPose
from amdesign.errors import AmdesignError, UsageError
from amdesign.formatting import JointUnits, angles, label, number, numbers
from amdesign.io import check_output_folder, write_file_set
from amdesign.sampling import SAMPLERS
from amdesign.workspace.analysis import DEFAULT_SAMPLES, STEPS
from amdesign.workspace.figures import write_all
from amdesign.workspace.summary import WorkspaceSummary, empty_reason


def _table(s: WorkspaceSummary, pose: ContactPose, units: JointUnits):
    app_ = s.application_space
    man = s.manipulability
    names = s.joint_names
    free = [names.index(n) for n in s.cog_shift_independent_joints]
    t = table(f"workspace of {s.robot} ({s.structure}, {s.samples} "
              f"{s.sampler} samples, seed {s.seed})", ("quantity", "value"))
    cog_app = s.cog_application_space.shift_max_m
    diag = app_.diagnosis
    rows = [
        ("reach max / min", f"{number(s.reach_max_m)} / {number(s.reach_min_m)}", "m"),
        ("X-Z area", number(s.xz_area_m2), "m²"),
        ("volume", number(s.volume_m3), "m³"),
        ("application area", number(app_.area_m2 * 1e4), "cm²"),
        ("application volume", number(app_.volume_m3 * 1e6), "cm³"),
        ("application x range", numbers(app_.x_range_m), "m"),
        ("application z range", numbers(app_.z_range_m), "m"),
        ("rejected: orientation / clearance",
         f"{diag.orientation_failed} / {diag.clearance_failed}", None),
        ("rejected: thrust / collision", f"{diag.thrust_failed} / {diag.collision_failed}",
         None),
        ("contact pose", angles(_list(pose.config_rad), units=units) + (
            "" if pose.in_application_space else f" ({pose.description})"), None),
        ("CoG shift max", number(s.cog_shift_max_m * 1000), "mm"),
        ("  at configuration", angles(_list(s.cog_shift_config_rad), free=free, units=units),
         None),
        ("CoG shift max (application)",
         number(None if not math.isfinite(cog_app) else cog_app * 1000), "mm"),
        ("manipulability min / mean",
         f"{number(man.workspace_min)} / {number(man.workspace_mean)}", man.unit),
        ("  application min / mean",
         f"{number(man.application_min)} / {number(man.application_mean)}", man.unit),
    ]
    for name, b in s.cog_bounds_m.items():
        rows.append((f"CoM {name} bounds", numbers(_list(b), scale=1000), "mm"))
    for name, value, unit in rows:
        t.add_row(escape(label(name, unit)), escape(value))
    return t


def _list(v) -> list | None:
    return None if v is None else [float(x) for x in v]


@app.command("workspace")
@handle_errors
def workspace_command(
    design: DesignOpt = None,
    lengths: LengthsOpt = None,
    urdf: UrdfOpt = None,
    ee_frame: EeFrameOpt = None,
    samples: Annotated[int, IntOption("--samples", help="Joint-space samples.")] =
    DEFAULT_SAMPLES,
    seed: Annotated[int, IntOption("--seed", help="Seed of the sampler.")] = 0,
    sampler: Annotated[str, typer.Option("--sampler", help="uniform or sobol.")] = "uniform",
    json_output: JsonOpt = False,
    out: OutOpt = None,
    level: Annotated[bool, typer.Option("--level", help="Application space with the body "
                                        "level (the paper's figure), not at the contact "
                                        "equilibrium.")] = False,
    force: ForceOpt = None,
    mu: MuOpt = None,
    wall_normal: WallNormalOpt = None,
    tool_axis: ToolAxisOpt = None,
    orientation_tolerance: OrientationToleranceOpt = None,
    clearance: ClearanceOpt = None,
    degrees: Annotated[bool, typer.Option(
        "--degrees", help="--orientation-tolerance in degrees (default: radians).")] = False,
    strict: StrictOpt = False,
) -> None:
    """Reach, X-Z workspace and volume, application space, CoG shift and manipulability."""
    check_output_folder(out)  # before the work: a file there is refused at the end
    if samples < 1:
        raise AmdesignError(f"--samples {samples}: must be at least 1")
    if sampler not in SAMPLERS:
        raise UsageError(f"--sampler '{sampler}': allowed are {', '.join(SAMPLERS)}")
    robot, task = build_vehicle_and_task(design, lengths, urdf, ee_frame, TaskArgs(
        force, mu, wall_normal, tool_axis, orientation_tolerance, clearance, degrees=degrees),
        vehicle=False)  # a fixed-base arm's reach and volume are answers too
    with progress(json_output, "workspace", len(STEPS)) as bar:
        a = assess(robot, task, AssessOptions(
            samples=samples, seed=seed, sampler=sampler,
            attitude="level" if level else "contact"), progress=bar.stage,
            sweep_progress=bar.part)
        result = a.workspace
    pose = a.contact
    v = a.verdict(("workspace", "contact"))
    verdict = v.findings
    # the one contact pose (the report's and every command's), not the workspace
    # analysis's own 'typical' pose of the application space
    doc = {"task": task.to_dict(), "contact_config_rad": pose.config_rad,
           "contact_pose": pose.to_dict(), **result.to_dict(typical_pose=False),
           "findings": [f.to_dict() for f in verdict], "verdict": v.to_dict()}
    if out is not None:
        # the contact pose drawn when it is a contact (a fallback pose is none)
        drawn = result.at_pose(robot, pose.config_rad) if pose.in_application_space else result
        doc["files"] = [str(p) for p in write_file_set(out, lambda tmp: write_all(drawn, robot,
                                                                                   tmp))]
    if json_output:
        print_json(doc)
    else:
        s = result.summary
        console.print(_table(s, pose, robot.joint_units))
        why = empty_reason(s.application_space)
        if why:
            console.print(escape(f"no application space: {why}"), highlight=False)
        if s.cog_shift_independent_joints:
            console.print(escape("the CoG shift does not depend on "
                                 + ", ".join(s.cog_shift_independent_joints)
                                 + " (shown as 'any')"), highlight=False)
        for note in s.notes:
            console.print(f"note: {escape(note)}", highlight=False)
        for f in doc.get("files", []):
            console.print(f"wrote {escape(f)}", highlight=False, soft_wrap=True)
        print_verdict(v)
    finish(verdict, strict)
