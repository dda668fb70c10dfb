"""The servo-sizing section: worst-case torques, torque maps, capacity, selection."""

from __future__ import annotations

from amdesign.formatting import JointUnits, load_word, margin, torque
from amdesign.report.context import Part, ReportContext
from amdesign.report.document import Figure, Section, Table, angle, angles, cell
from amdesign.sizing.analysis import torque_map_data
from amdesign.sizing.figures import write_torque_maps
from amdesign.sizing.rating import GRAVITY_SHARE

PEAK_HEADER = ["joint", "servo", "peak rating [N·m]", "contact [N·m]", "gravity ± [N·m]",
               "total [N·m]", "margin", "ok"]
"""The columns of a peak-check table (one row per joint) of an all-revolute arm."""


def peak_header(units: JointUnits) -> list[str]:
    """:data:`PEAK_HEADER` in the arm's effort units (``N·m; N for extend`` with a
    prismatic joint)."""
    return [h.replace("N·m", units.efforts) for h in PEAK_HEADER]


def _peak_rows(joints: list[dict]) -> list[list[str]]:
    return [[j["name"], j.get("servo") or "—", cell(j["peak_rating_Nm"]),
             torque(j["torque_contact_Nm"]), torque(j["torque_gravity_share_Nm"]),
             torque(j["torque_total_Nm"]), margin(j["margin"], j["torque_total_Nm"]),
             cell(j["ok"])] for j in joints]


def _tables(sz: dict, load, units: JointUnits) -> list[Table]:
    """The section's tables: the peak checks, the heat check and the selection (loads in
    the arm's effort units)."""
    sf = sz["safety_factor"]
    header = peak_header(units)
    u = units.efforts
    over = ("at the given contact pose" if sz.get("mode") == "config"
            else "at the contact pose" if sz.get("mode") == "contact"
            else "over the application space")
    tables = [Table(f"Peak check {over} (F_n = {cell(load.force_N)} N, F_f = "
                    f"{cell(load.friction_force_N)} N): pass when peak rating >= {sf:g} × "
                    f"total; {GRAVITY_SHARE}", header, _peak_rows(sz["joints"]))]
    # every peak check the verdict states, with its numbers: the contact pose's (FAIL below
    # the safety factor), and the WARN-only ones (the application space beside a given
    # pose, the whole workspace)
    def rated(joints) -> bool:  # a check the verdict makes: some joint has a margin
        return bool(joints) and any(j.get("margin") is not None for j in joints)

    if sz.get("mode") == "worst_case" and rated(sz["contact_joints"]):
        tables.append(Table("Peak check at the contact pose "
                            f"{angles(sz['contact_config_rad'], units=units)} (the verdict's "
                            "contact-pose check; the same columns)", header,
                            _peak_rows(sz["contact_joints"])))
    if rated(sz.get("application_joints")):
        tables.append(Table("Peak check over the application space (the default pose's "
                            "check; a WARN beside the given pose, which decides)", header,
                            _peak_rows(sz["application_joints"])))
    if rated(sz.get("workspace_joints")):
        tables.append(Table("Peak check over the whole workspace (a WARN only: the task "
                            "presses inside the application space)", header,
                            _peak_rows(sz["workspace_joints"])))
    d = sz["duty"]
    tables.append(Table(
        f"Heat check over the duty cycle ({d['press_s']:g} s pressing of every "
        f"{d['cycle_s']:g} s; between touches {d['rest']}, body level): pass when RMS <= "
        "continuous rating",
        ["joint", f"press [{u}]", f"rest [{u}]", f"RMS [{u}]", f"continuous [{u}]", "margin",
         "longest press [s]", "ok"],
        [[h["name"], torque(h["press_torque_Nm"]), torque(h["rest_torque_Nm"]),
          torque(h["rms_torque_Nm"]), cell(h["continuous_rating_Nm"]) + (
              " (maker)" if h["continuous_source"] == "maker" else " (rule)"),
          margin(h["heat_margin"]), cell(h["longest_press_s"]), cell(h["ok"])]
         for h in sz["heat"]]))
    sel = sz.get("selection")
    if sel and sel["feasible"]:
        tables.append(Table(
            f"Lightest servos that pass both checks: arm {cell(sel['arm_mass_kg'])} kg, "
            f"{sel['message']}",
            ["joint", "servo", "peak [N·m]", "continuous [N·m]", "mass [kg]",
             "required [N·m] (no SF)", "margin", "heat margin"],
            [[c["name"], c["servo"], cell(c["peak_rating_Nm"]), cell(c["continuous_rating_Nm"]),
              cell(c["servo_mass_kg"]), torque(c["required_Nm"]),
              margin(c["margin"], c["required_Nm"]), margin(c["heat_margin"])]
             for c in sel["joints"]]))
    elif sel:
        tables.append(Table("Lightest servos that pass both checks", ["result"],
                            [[f"none in the catalogue: {sel['message']}"]]))
    return tables


def sizing_section(ctx: ReportContext) -> Part:
    """Servo torques for the contact load over the application space, and the selection."""
    robot, a = ctx.robot, ctx.a
    load, app = a.load, a.application
    sizing = a.sizing
    sz = sizing.to_dict()
    torque_figs: list[Figure] = []
    files: list[str] = []
    if app.size:
        tm = torque_map_data(robot, app.configs, load, a.statics_engine)
        paths = write_torque_maps(ctx.figures, tm.tip_m, tm.base_m, tm.total_Nm,
                                  robot.joint_names, tm.peak_Nm, tm.safety_factor,
                                  robot.joint_units.each_effort)
        for name, p in zip(robot.joint_names, paths, strict=True):
            rel = f"figures/{p.name}"
            files.append(rel)
            what = load_word(robot.joint_units.effort_of(name))
            torque_figs.append(Figure(
                f"fig-{p.stem}", rel,
                f"{name}: the {what} it must deliver (|g + F_n Jᵀn| + F_f‖(I − nnᵀ)J‖: "
                f"gravity adds to the contact's {what} or relieves it) at each tool-tip "
                "position of the application space; red: above its servo's limit (peak "
                "rating / safety factor)."))
    cap = sz["capacity"]
    section = Section(
        id="sizing", title="Servo sizing",
        paragraphs=[
            "The servo holds g(q) − Jᵀf at the contact equilibrium (gravity in the pitched "
            f"body frame, pitch {angle(load.pitch_rad)}); the total is its exact worst case "
            "over the friction cone's boundary, |g_i + F_n J_iᵀn| + F_f·‖(I − nnᵀ)J_i‖; the "
            "contact column is the contact part alone. Two checks per joint, as motors are "
            "sized: the peak check (margin = peak rating / total; pass when at least the "
            f"safety factor {sz['safety_factor']:g}) and the heat check (margin = continuous "
            "rating / RMS torque over the duty cycle; pass when at least 1). "
            f"Ratings: {sz['rating_source']}.",
            f"Contact pose {angles(sz['contact_config_rad'], units=robot.joint_units)} "
            f"({ctx.pose_rule}); force "
            f"capacity within the peak check there {cell(cap['max_normal_force_N'])} N "
            "(limited by "
            f"{cap.get('limiting_joint')}), at least {cell(cap['min_over_set_N'])} N over the "
            f"application space; arm mass {cell(a.mass_budget.arm_kg)} kg.",
        ],
        tables=_tables(sz, load, robot.joint_units), figures=torque_figs,
    )
    return Part([section], [], {"sizing": sz}, files)
