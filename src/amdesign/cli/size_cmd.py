"""`amdesign size`: servo sizing from contact loads (torques, check, capacity, selection)."""

from __future__ import annotations

from typing import Annotated

import typer
from rich.markup import escape

from amdesign.assessment import AssessOptions, assess
from amdesign.cli.app import app, console, handle_errors, print_json
from amdesign.cli.options import (
    ClearanceOpt,
    CycleOpt,
    DegreesOpt,
    DesignOpt,
    EeFrameOpt,
    ForceOpt,
    JsonOpt,
    LengthsOpt,
    LevelOpt,
    MuOpt,
    OrientationToleranceOpt,
    OutOpt,
    PressOpt,
    ServosOpt,
    StrictOpt,
    TaskArgs,
    ToolAxisOpt,
    UrdfOpt,
    WallNormalOpt,
    build_vehicle_and_task,
    parse_config,
)
from amdesign.cli.progress import progress
from amdesign.cli.strict import IntOption
from amdesign.cli.tables import table
from amdesign.cli.verdict_out import finish, print_verdict
from amdesign.errors import AmdesignError
from amdesign.formatting import JointUnits, angle, angles, fixed, margin, number
from amdesign.io import check_output_folder, write_file_set
from amdesign.servos import KGCM_TO_NM
from amdesign.sizing.analysis import SizingReport, torque_map_data
from amdesign.sizing.figures import write_torque_maps
from amdesign.sizing.rating import GRAVITY_SHARE
from amdesign.verdict import Verdict
from amdesign.workspace.analysis import DEFAULT_SAMPLES


def _rating(rating: float | None, unit: str) -> str:
    """A peak rating under the servo's name: N·m with kg·cm, or a force in N."""
    if rating is None:
        return ""
    if unit == "N":  # a prismatic joint's rating is a force
        return f"\n{fixed(rating)} N"
    return f"\n{fixed(rating)} N·m\n({fixed(rating / KGCM_TO_NM, 1)} kg·cm)"


def _joint_table(title: str, joints, show_config: bool, sf: float, units: JointUnits):
    """Per joint: servo and peak rating, contact/gravity/total torque (a force at a
    prismatic joint), the peak check; the worst configuration under the joint's name."""
    load = "torques" if not units.sliding else "loads"
    t = table(title + f" — {load} [{units.efforts}]; peak check: rating >= {sf:g} × total; "
              + GRAVITY_SHARE,
              ("joint", "servo, peak", "contact", "gravity ±", "total", "margin", "ok"),
              left=("servo, peak", "ok"))
    for j in joints:
        rated = _rating(j.peak_rating_Nm, units.effort_of(j.name))
        ok = "—" if j.ok is None else ("[green]yes[/]" if j.ok else "[bold red]NO[/]")
        name = escape(j.name) + (f"\n[dim]at {angles(j.config_rad, units=units)}[/]"
                                 if show_config else "")
        t.add_row(name, escape(j.servo or "effort limit") + rated, fixed(j.torque_contact_Nm),
                  fixed(j.torque_gravity_share_Nm), fixed(j.torque_total_Nm),
                  margin(j.margin, j.torque_total_Nm), ok)
    return t


def _heat_table(report: SizingReport, units: JointUnits):
    """Per joint the heat check over the duty cycle."""
    d = report.duty
    load = "torques" if not units.sliding else "loads"
    t = table(f"Heat over the duty cycle ({d.press_s:g} s pressing of every {d.cycle_s:g} s; "
              f"between touches {d.rest}, body level) — {load} [{units.efforts}]",
              ("joint", "press", "rest", "RMS", "continuous", "margin", "longest press [s]",
               "ok"), left=("ok",))
    for h in report.heat:
        ok = "—" if h.ok is None else ("[green]yes[/]" if h.ok else "[bold red]NO[/]")
        origin = "maker" if h.continuous_source == "maker" else "rule"
        cont = "—" if h.continuous_rating_Nm is None else (
            f"{fixed(h.continuous_rating_Nm)}\n({origin})")
        t.add_row(escape(h.name), fixed(h.press_torque_Nm), fixed(h.rest_torque_Nm),
                  fixed(h.rms_torque_Nm), cont, margin(h.heat_margin),
                  fixed(h.longest_press_s, 1), ok)
    return t


def _print_human(report: SizingReport, verdict: Verdict, units: JointUnits) -> None:
    ld = report.load
    normal = ", ".join(f"{v:.3f}" for v in ld.wall_normal)
    console.print(
        f"[bold]{escape(report.robot)}[/]: normal force {ld.force_N:.2f} N along "
        f"n = ({normal}) (world), friction up to {ld.friction_force_N:.2f} N "
        f"(μ = {ld.friction_coefficient:.3f}); "
        f"body pitch in contact {angle(ld.pitch_rad)}; safety factor "
        f"{report.safety_factor:g} on the peak check; ratings: {report.rating_source}"
    )
    console.print(escape(f"Contact pose {angles(report.contact_config_rad, units=units)}: "
                         f"{report.contact_rule}"), highlight=False)
    if report.mode == "config":
        console.print(_joint_table(
            f"Joint torques at q = {angles(report.config_rad, units=units)}",
            report.joints, False, report.safety_factor, units))
    else:
        a = report.application_space
        console.print(_joint_table(
            f"Worst case over the application space ({a.size} configurations: "
            f"{a.sampled} of {a.samples} samples, seed {a.seed}, and "
            f"{a.size - a.sampled} grid points; {a.source})", report.joints, True,
            report.safety_factor, units))
        console.print(_joint_table("Worst case over the whole workspace",
                                   report.workspace_joints or [], True, report.safety_factor,
                                   units))
    if report.mode != "config":
        console.print(_joint_table("At the contact pose", report.contact_joints, False,
                                   report.safety_factor, units))
    console.print(_heat_table(report, units))
    c = report.capacity
    console.print(escape(
        f"Force capacity within the peak check at {angles(c.config_rad, units=units)}: "
        f"{fixed(c.max_normal_force_N)} N normal "
        f"with μ = {c.mu:.3f} (limited by {c.limiting_joint or '—'}; cvxpy "
        f"{fixed(c.cvxpy_normal_force_N)} N, {'agrees' if c.agree else 'DISAGREES'})"),
        highlight=False)
    if c.min_over_set_N is not None:
        console.print(escape(
            f"Smallest capacity over the application space: {fixed(c.min_over_set_N)} N at "
            f"{angles(c.min_config_rad, units=units)} (limited by "
            f"{c.min_limiting_joint or '—'})"),
            highlight=False)
    m = report.mass_budget
    console.print(f"Mass budget: arm {m.arm_kg * 1000:.0f} g of {m.payload_limit_kg * 1000:.0f} g "
                  f"payload, margin {m.margin_kg * 1000:.0f} g", highlight=False)
    s = report.selection
    if s is not None:
        if s.feasible:
            # short headers: eight columns in 80, the servo's name whole (it was folded
            # to 'Dynamixe / l / MX-64AT')
            t = table(f"Servo selection (least mass; peak rating >= {s.safety_factor:g} × "
                      f"required, RMS within continuous; {s.catalogue_size} catalogue "
                      f"servos, {s.configurations} configurations; required: without the "
                      "safety factor; cont.: continuous rating)",
                      ("joint", "servo", "peak [N·m]", "mass [g]", "required [N·m]",
                       "margin", "cont. [N·m]", "heat margin"),
                      left=("servo",))
            for j in s.joints:
                t.add_row(escape(j.name), escape(j.servo), fixed(j.peak_rating_Nm),
                          fixed(j.servo_mass_kg * 1000, 1), fixed(j.required_Nm),
                          margin(j.margin, j.required_Nm), fixed(j.continuous_rating_Nm),
                          margin(j.heat_margin))
            console.print(t)
            console.print(escape(
                f"Selected arm mass {s.arm_mass_kg * 1000:.1f} g (servos "
                f"{s.servo_mass_kg * 1000:.1f} g); {s.message}; linear-model error "
                f"{number(s.model_error_Nm)} N·m; {s.iterations} MILP round(s)"),
                highlight=False)
        else:
            console.print(f"[bold red]Servo selection infeasible:[/] {escape(s.message)}")
    print_verdict(verdict)


@app.command("size")
@handle_errors
def size_command(
    design: DesignOpt = None,
    lengths: LengthsOpt = None,
    urdf: UrdfOpt = None,
    ee_frame: EeFrameOpt = None,
    config: Annotated[
        str | None,
        typer.Option("--config", help="Size at q1,..,qn (rad, or degrees with --degrees); "
                     "default: worst case over the application space and the workspace."),
    ] = None,
    degrees: DegreesOpt = False,
    force: ForceOpt = None,
    mu: MuOpt = None,
    wall_normal: WallNormalOpt = None,
    tool_axis: ToolAxisOpt = None,
    samples: Annotated[
        int, IntOption("--samples", help="Joint samples of the application space the worst "
                       "case searches (plus its grid; the same set as workspace and report).")
    ] = DEFAULT_SAMPLES,
    seed: Annotated[int, IntOption("--seed", help="Seed of the workspace samples.")] = 0,
    orientation_tolerance: OrientationToleranceOpt = None,
    clearance: ClearanceOpt = None,
    select: Annotated[
        bool, typer.Option("--select", help="Choose the lightest catalogue servo per joint.")
    ] = False,
    level: LevelOpt = False,
    press_time: PressOpt = None,
    cycle_time: CycleOpt = None,
    servos: ServosOpt = None,
    json_output: JsonOpt = False,
    out: OutOpt = None,
    strict: StrictOpt = False,
) -> None:
    """Servo torques from contact loads: per joint contact, gravity, total, margin; capacity."""
    check_output_folder(out)  # before the work: a file there is refused at the end
    if samples < 1:
        raise AmdesignError(f"--samples {samples}: need at least 1 sample")
    args = TaskArgs(force, mu, wall_normal, tool_axis, orientation_tolerance, clearance,
                    press_time, cycle_time, degrees=degrees)
    robot, task = build_vehicle_and_task(design, lengths, urdf, ee_frame, args, servos)
    q = None if config is None else tuple(parse_config(config, robot, degrees))
    a = assess(robot, task, AssessOptions(samples=samples, seed=seed, config_rad=q,
                                          select=select,
                                          attitude="level" if level else "contact"),
               overrides=tuple(args.describe()))
    with progress(json_output, "sizing", 2) as bar:
        bar.stage("application space")
        app = a.application
        bar.stage("torques" + (" and selection" if select else ""))
        report = a.sizing
    v = a.verdict(("contact", "sizing"))
    verdict = v.findings
    figures = []
    if out is not None:
        if app.size == 0:
            raise AmdesignError("-o: the application space is empty; nothing to map")
        data = torque_map_data(robot, app.configs, a.load, a.statics_engine)
        figures = [str(p) for p in write_file_set(out, lambda tmp: write_torque_maps(
            tmp, data.tip_m, data.base_m, data.total_Nm, robot.joint_names, data.peak_Nm,
            data.safety_factor,
            robot.joint_units.each_effort))]
    if json_output:
        doc = {"task": task.to_dict(), **report.to_dict(),
               "findings": [f.to_dict() for f in verdict], "verdict": v.to_dict()}
        if out is not None:
            doc["figures"] = figures
        print_json(doc)
    else:
        _print_human(report, v, robot.joint_units)
        for f in figures:
            console.print(f"wrote {escape(f)}", highlight=False, soft_wrap=True)
    finish(verdict, strict)
