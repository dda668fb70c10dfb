"""The workspace and CoG sections: reach, X-Z section, volume, application space, CoG."""

from __future__ import annotations

import math

from amdesign.formatting import label, numbers
from amdesign.report.context import Part, ReportContext
from amdesign.report.document import Figure, Section, Table, angle, angles, cell
from amdesign.workspace.figures import (
    FLAT_WORKSPACE,
    cog_figure,
    volume_figure,
    write_mesh,
    xz_figure,
)


def _list(v) -> list | None:
    return None if v is None else [float(x) for x in v]


def area_text(a) -> str:
    """The application space's X-Z area in cm² with its error bound (the exact area lies
    within it), or that it has none."""
    if a.area_error_m2 is None:
        return f"{cell(a.area_m2 * 1e4)} cm² (no error bound)"
    return f"{cell(a.area_m2 * 1e4)} ± {cell(a.area_error_m2 * 1e4, 2)} cm²"


def workspace_section(ctx: ReportContext) -> Part:
    """Reach, the X-Z section and volume, the application space; the mesh file."""
    ws, robot = ctx.a.workspace, ctx.robot
    s = ws.summary
    drawn = ws.at_pose(robot, ctx.a.contact_config)  # the one contact pose
    xz_figure(drawn, robot, ctx.figures / "workspace_xz.png", pose_label="contact pose")
    volume_figure(drawn, robot, ctx.figures / "workspace_3d.png",
                  point_label="tool tip at the contact pose")
    write_mesh(ws, ctx.folder / "workspace.stl")
    a = s.application_space
    d = a.diagnosis
    section = Section(
        id="workspace", title="Workspace and application space",
        paragraphs=[
            f"Reach from the first joint: {cell(s.reach_max_m)} m at most, "
            f"{cell(s.reach_min_m)} m at least. X-Z section {cell(s.xz_area_m2)} m² "
            f"({s.section_method}), volume {cell(s.volume_m3)} m³ ({s.volume_method}).",
            f"Application space at the contact equilibrium (body pitch "
            f"{angle(a.body_pitch_rad)} pressing {cell(ctx.a.task.force_N)}"
            f" N; tool axis within "
            f"{angle(a.orientation_tolerance_rad)} of the wall normal in the "
            f"world, thrusts within limits, no collision with the vehicle or rotor disks, "
            f"tool tip at least {cell(a.clearance_m)} m ahead of the propeller tips along "
            f"the wall normal): {area_text(a)} in X-Z (level body: "
            f"{cell((a.other_area_m2 if a.attitude == 'contact' else a.area_m2) * 1e4)} cm²), "
            f"x in {numbers(a.x_range_m)} m, z in {numbers(a.z_range_m)} m (body frame; "
            f"along the wall normal at that attitude the propeller tips reach "
            f"{cell(a.propeller_tip_x_m)} m and the tool tip must reach "
            f"{cell(a.tool_tip_x_min_m)} m); the "
            f"figures draw the contact pose "
            f"{angles(ctx.a.contact.config_rad, units=ctx.robot.joint_units)}. Area: "
            f"{a.section_method}.",
            f"Of {d.samples} samples, {d.orientation_failed} had the tool outside the cone, "
            f"{d.clearance_failed} more were not ahead of the propeller tips, "
            f"{d.thrust_failed} more needed thrusts outside the limits, "
            f"{d.collision_failed} more hit the vehicle and {d.accepted} passed"
            + (f"; {a.projected_configs} more were moved onto the cone" if a.projected_configs
               else "") + ".",
        ] + [f"Note: {n}" for n in s.notes],
        tables=[Table("Workspace figures", ["quantity", "value"], [
            ["samples / seed", f"{s.samples} / {s.seed}"],
            ["reach max / min [m]", f"{cell(s.reach_max_m)} / {cell(s.reach_min_m)}"],
            ["X-Z area [m²]", cell(s.xz_area_m2)],
            ["volume [m³]", cell(s.volume_m3)],
            ["application area [cm²]", area_text(a).removesuffix(" cm²")],
            ["application volume [cm³]", cell(a.volume_m3 * 1e6)],
            [label("manipulability min / mean", s.manipulability.unit),
             f"{cell(s.manipulability.workspace_min)} / "
             f"{cell(s.manipulability.workspace_mean)}"],
        ])],
        figures=[Figure("fig-workspace", "figures/workspace_xz.png",
                        "X-Z workspace, application space, the vehicle and the contact pose "
                        f"{angles(ctx.a.contact.config_rad, units=ctx.robot.joint_units)}, "
                        "to scale."),
                 Figure("fig-workspace-3d", "figures/workspace_3d.png",
                        f"The 3-D workspace, {cell(s.volume_m3)} m³"
                        + ("" if s.volume_m3 else f": {FLAT_WORKSPACE}")
                        + " (the mesh is workspace.stl), with the tool tip at the contact "
                        "pose and the platform's CoM.")],
    )
    if a.empty_reason:
        section.paragraphs.append(f"No application space: {a.empty_reason}.")
    return Part([section], [], {"workspace": ws.to_dict(typical_pose=False)},
                ["figures/workspace_xz.png", "figures/workspace_3d.png", "workspace.stl"])


def cog_section(ctx: ReportContext) -> Part:
    """The whole-vehicle CoG shift over the workspace and the application space."""
    ws = ctx.a.workspace
    s = ws.summary
    cog_figure(ws, ctx.robot, ctx.figures / "cog_shift.png")
    cog_max = s.cog_shift_max_m
    cog_app = s.cog_application_space.shift_max_m
    free_names = s.cog_shift_independent_joints
    free = [s.joint_names.index(n) for n in free_names]
    independent = (f" The shift does not depend on {', '.join(free_names)} (shown as 'any')."
                   if free_names else "")
    section = Section(
        id="cog", title="Centre-of-gravity shift",
        paragraphs=[
            f"Largest horizontal distance of the whole-vehicle CoM from the vertical through "
            f"the platform's own CoM: {cell(cog_max * 1000)} mm at q = "
            f"{angles(_list(s.cog_shift_config_rad), free=free, units=ctx.robot.joint_units)}"
            " (the paper: at most 20 mm)."
            f"{independent} Over the application space: "
            + (f"{cell(cog_app * 1000)} mm." if math.isfinite(cog_app)
               else "none (the application space is empty)."),
        ],
        tables=[Table("CoM bounds (body frame)", ["axis", "min [mm]", "max [mm]"], [
            [k, cell(v[0] * 1000), cell(v[1] * 1000)] for k, v in s.cog_bounds_m.items()
        ])],
        figures=[Figure("fig-cog", "figures/cog_shift.png", "CoG shift over the workspace.")],
    )
    return Part([section], [], {}, ["figures/cog_shift.png"])
