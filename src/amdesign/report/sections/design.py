"""The design section: mass budget, DH table and a side view drawn from the URDF."""

from __future__ import annotations

import shutil
from pathlib import Path

from amdesign.errors import UrdfError
from amdesign.figfiles import tight_png
from amdesign.fullsystem.plotting import pyplot
from amdesign.kinematics.dh import DH_VARIABLE, DhTable, dh_table
from amdesign.report.context import Part, ReportContext
from amdesign.report.document import Figure, Section, Table, angle, angles, cell
from amdesign.report.provenance import Provenance, provenance
from amdesign.report.render import draw_side_view
from amdesign.robot import Robot


def _side_view(robot: Robot, q, path: Path) -> None:
    """The side view, sized to the drawing (no empty canvas), its key below it."""
    fig, ax = pyplot().subplots(figsize=(7.5, 4.5), layout="constrained")
    draw_side_view(robot, q, ax)
    ax.margins(0.06)  # room for the axis arrows, which do not count as data
    (x0, z0), (x1, z1) = ax.dataLim.get_points()
    aspect = (z1 - z0) / max(x1 - x0, 1e-9)
    rows = (robot.model.njoints + 3) // 2
    fig.set_size_inches(7.5, min(max(6.5 * aspect, 2.0), 7.0) + 1.0 + 0.18 * rows)
    ax.set_title(f"{robot.name} at the contact pose q = {angles(q, units=robot.joint_units)}",
                 fontsize=11)
    fig.legend(loc="outside lower center", ncol=2, fontsize=8, frameon=False,
               handlelength=1.2)
    path.write_bytes(tight_png(fig, 120))
    import matplotlib  # lazy: with the figure (start-up time)

    # the SVG in the layout the PNG's draw made (the constrained layout laid out once,
    # not twice more for the SVG's tight box and its draw), cropped to that draw's tight
    # box: one SVG draw, ~0.1 s less (measured 2026-12-21: 0.26 s -> 0.15 s)
    box = fig.get_tightbbox(fig.canvas.get_renderer())
    fig.set_layout_engine("none")
    pad = matplotlib.rcParams["savefig.pad_inches"]
    # the same drawing gives the same file: no date, element ids from a fixed salt (else
    # random), so a re-run of an unchanged design rewrites the SVG byte for byte
    with matplotlib.rc_context({"svg.hashsalt": "amdesign"}):
        fig.savefig(path.with_suffix(".svg"), bbox_inches=box.padded(pad, pad),
                    metadata={"Date": None})


def design_section(ctx: ReportContext) -> Part:
    """The vehicle and arm: what it is, its mass budget, its DH table, a side view."""
    robot, design = ctx.robot, ctx.robot.design
    shutil.copyfile(robot.urdf_path, ctx.folder / "robot.urdf")
    budget = ctx.a.mass_budget
    prov = provenance(robot, ctx.design_file)
    dh_note = ""
    try:
        dh: DhTable | None = dh_table(robot)
    except UrdfError as err:  # a chain the DH convention cannot write: the report goes on
        dh, dh_note = None, f"No DH table: {err}."
    _side_view(robot, ctx.a.contact.config_rad, ctx.figures / "side_view.png")
    mass_rows = [
        ["platform", cell(robot.platform_mass_kg, 4)],
        ["arm (links, servos, end-effector)", cell(budget.arm_kg, 4)],
        ["whole vehicle", cell(robot.total_mass_kg(), 4)],
        ["max take-off" + prov.mark("platform.max_takeoff_mass_kg"),
         cell(design.platform.max_takeoff_mass_kg, 4)],
        ["payload limit" + prov.mark("platform.max_takeoff_mass_kg"),
         cell(budget.payload_limit_kg, 4)],
        ["payload margin", cell(budget.margin_kg, 4)],
    ]
    dh_tables = [] if dh is None else [_dh_table(dh)]
    around = design.robot is not None  # a design file around a URDF
    arm_urdf = design.robot.arm_urdf if around else None
    source = ("generated from the design file" if robot.from_design
              else f"arm URDF {Path(arm_urdf).name} on the design's platform, frame "
                   f"'{robot.ee_frame}'" if arm_urdf
              else f"URDF {robot.urdf_path.name}, frame '{robot.ee_frame}'")
    # a bare URDF borrows the default design's platform and task, never its description
    what = design.description if (robot.from_design or around) else "third-party URDF"
    section = Section(
        id="design", title="The design",
        paragraphs=[
            f"{robot.name}: {what or 'aerial manipulator'} ({source}). "
            f"Arm joints: {', '.join(robot.joint_names)}; platform: {prov.platform}.",
        ] + ([f"Where the figures come from: {robot.source_note}."] if robot.source_note
             else []) + [
            _task_text(ctx.a.task, prov),
            ("Overrides from the command line: " + "; ".join(ctx.overrides) + "."
             if ctx.overrides else "No overrides from the command line.")
            + (f" No design file: the platform, end-effector and task figures (but the "
               f"body's mass) are borrowed from {prov.lender}; those an analysis reads are "
               "marked 'borrowed' where used and listed below." if prov.design_file ==
               "no design file" else
               f" Source: {prov.design_file}" + (f"; the figures it leaves out are borrowed "
                                                 f"from {prov.lender} (listed below)."
                                                 if prov.borrowed else ".")),
            f"Side view at the contact pose "
            f"{angles(ctx.a.contact.config_rad, units=robot.joint_units)} "
            f"({ctx.pose_rule}), drawn from the URDF's visual geometry; "
            "red arrows are joint-frame x axes, blue z axes.",
        ] + ([dh_note] if dh_note else []),
        tables=[
            Table("Mass budget", ["item", "mass [kg]"], mass_rows),
            *_borrowed_table(prov),
            *dh_tables,
        ],
        figures=[Figure("fig-side-view", "figures/side_view.png",
                        "Side view of the vehicle and arm with the joint frames.")],
    )
    findings: list = []
    data = {"design": {"mass_budget": budget.to_dict(), "dh": None if dh is None else dh.to_dict(),
                       "lengths_m": list(design.arm.lengths_m) if robot.from_design else None}}
    return Part([section], findings, data,
                ["robot.urdf", "figures/side_view.png", "figures/side_view.svg"])


def _dh_table(dh: DhTable) -> Table:
    """The DH table: each row's joint variable (θ, rad, at a revolute joint; d, m, at a
    prismatic one), r, d (at q = 0), α and the θ offset."""
    rows = [[r.joint, DH_VARIABLE[r.variable], cell(r.r, 4), cell(r.d, 4), cell(r.alpha, 4),
             cell(r.theta_offset, 4)] for r in dh.rows]
    return Table("DH table (standard convention, A = Rz(θ)·Tz(d)·Tx(a)·Rx(α), "
                 f"{dh.variable_rule}; the link length a is the 'r' of report.json)",
                 ["joint", "variable", "a (r) [m]", "d [m]", "α [rad]", "θ offset [rad]"], rows)


def _borrowed_table(prov: Provenance) -> list[Table]:
    """The borrowed figures in one place (none: no table)."""
    if not prov.borrowed:
        return []
    return [Table(f"Borrowed from {prov.lender}", ["field", "value"],
                  [[f, ", ".join(cell(x) for x in v) if isinstance(v, list) else cell(v)
                    if not isinstance(v, str) else v] for f, v in prov.borrowed])]


def _task_text(task, prov: Provenance | None = None) -> str:
    """The contact task in words (SI, angles in rad); a figure the design borrowed is
    marked so (unless the command line set it)."""
    def b(field: str) -> str:
        return "" if prov is None else prov.mark(field, getattr(task, field[5:]))
    n = ", ".join(f"{v:.3g}" for v in task.wall_normal)
    u = ", ".join(f"{v:.3g}" for v in task.tool_axis)
    return (f"Task: press {task.force_N:g} N{b('task.force_N')} along the wall normal ({n})"
            f"{b('task.wall_normal')} (world), friction μ = {task.friction_coefficient:.3g}"
            f"{b('task.friction_coefficient')} (up to {task.friction_force_N:.3g} N), tool "
            f"axis ({u}){b('task.tool_axis')} in the end-effector frame within "
            f"{angle(task.orientation_tolerance_rad)}"
            f"{b('task.orientation_tolerance_rad')} of the normal, rotor-to-wall "
            f"clearance {task.clearance_m:g} m{b('task.clearance_m')}, trigger "
            f"{task.trigger_force_N:g} N{b('task.trigger_force_N')}.")
