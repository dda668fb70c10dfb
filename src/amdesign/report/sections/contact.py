"""The full-system sections: statics in contact, touch-down simulations, the transition
from free flight and the touch-down feasibility map (the planar contact model)."""

from __future__ import annotations

from amdesign.fullsystem.planar.figures import (
    simulation_figure,
    statics_figure,
    sweep_figure,
    transition_figure,
)
from amdesign.fullsystem.planar.params import separation_note
from amdesign.fullsystem.plotting import series_csv
from amdesign.report.context import Part, ReportContext, save_png
from amdesign.report.document import Figure, Section, Table, angle, angles, cell
from amdesign.report.plots import panel, save_series, spec
from amdesign.report.runs import CAPTIONS, report_simulations  # noqa: F401 (re-exported)

SIMULATION_PANELS = [
    panel(["force", "contact_force"], "F_H [N]", ["force (Eq. 2)", "contact force (spring)"],
          dashed=["contact_force"]),
    panel(["theta"], "θ [rad]"), panel(["x"], "x [m]"),
    panel(["T1_demand", "T2_demand", "T1", "T2"], "thrust [N]",
          ["T1 demand", "T2 demand", "T1 applied", "T2 applied"],
          dashed=["T1_demand", "T2_demand"]),
    panel(["energy"], "E(t) [J]"),
]
"""The simulation figure's panels, interactive (the PNG's, from the run's CSV)."""

TRANSITION_PANELS = [
    panel(["measured_force", "contact_force", "force"], "F [N]",
          ["sensor (noisy)", "spring force", "force (Eq. 2)"]),
    panel(["trigger", "pose_ok", "mode"], "trigger, pose, mode",
          ["trigger", "pose condition", "contact mode"]),
    panel(["theta"], "θ [rad]"), panel(["T1", "T2"], "thrust [N]"),
]
"""The transition figure's panels, interactive."""

STATICS_PANELS = [panel(["T1_N", "T2_N"], "thrust [N]", ["T1 (front)", "T2 (rear)"]),
                  panel(["pitch_rad"], "pitch θ [rad]")]
"""The statics figure's panels, interactive (pitch in rad, the CSV's unit)."""


def statics_section(ctx: ReportContext) -> Part:
    """Thrusts and pitch against the contact force; the largest force held."""
    statics, params, eq = ctx.a.statics, ctx.a.planar, ctx.a.equilibrium
    save_png(statics_figure(statics), ctx.figures / "statics.png")
    columns = {"force_N": statics.force_N, "pitch_rad": statics.pitch_rad,
               "T1_N": statics.T1_N, "T2_N": statics.T2_N}
    data_files = save_series(ctx.folder, "statics", series_csv(columns, list(columns)))
    st = statics.to_dict()
    section = Section(
        id="statics", title="Statics in contact",
        paragraphs=[f"The contact equilibrium (amdesign.equilibrium) over the force, with "
                    f"friction μ = {st['friction_coefficient']:.3g}"
                    f" acting downward: the vehicle holds up to {cell(st['max_static_force_N'])} N "
                    f"before {st['limiting']}. Model: M = {cell(params.mass_kg)} kg, I_yy = "
                    f"{cell(params.inertia_yy_kgm2)} kg·m², l_H = "
                    f"{cell(params.contact_height_m)} m, rotor pair separation L = "
                    f"{cell(params.rotor_separation_m)} m"
                    + ("" if params.urdf_rotor_separation_m is None
                       else f" ({separation_note(params)})")
                    + " at the contact configuration "
                    f"{angles(params.config_rad, units=ctx.robot.joint_units)}. At the task's "
                    f"{cell(eq.force_N)} N the body pitches {angle(eq.pitch_rad)} (T1 = "
                    f"{cell(eq.T1_N)} N, T2 = {cell(eq.T2_N)} N)."],
        figures=[Figure("fig-statics", "figures/statics.png",
                        "Thrusts T1, T2 and pitch against the contact force.",
                        spec("statics", "force_N", "contact force F_H [N]", STATICS_PANELS))],
    )
    return Part([section], [], {"statics": st}, ["figures/statics.png", *data_files])


def simulation_section(ctx: ReportContext) -> Part:
    """The paper's two touch-down cases and the force-feedback variant."""
    runs = {k: v for k, v in report_simulations(ctx.a).items() if k != "transition"}
    part = Part(data={"simulation": {}})
    figures, rows = [], []
    for key, res in runs.items():
        save_png(simulation_figure(res), ctx.figures / f"sim_{key}.png")
        part.files += [f"figures/sim_{key}.png",
                       *save_series(ctx.folder, f"sim_{key}", series_csv(res.series))]
        figures.append(Figure(f"fig-sim-{key}", f"figures/sim_{key}.png", CAPTIONS[key] + ".",
                              spec(f"sim_{key}", "t", "t [s]", SIMULATION_PANELS,
                                   CAPTIONS[key])))
        d = res.to_dict()
        d.pop("series", None)
        part.data["simulation"][key] = d
        s = d["settling_time_s"]
        rows.append([key.replace("_", " "), cell(d["feasible"]), cell(d["max_thrust_demand_N"]),
                     cell(s["pitch"]), cell(s["force"]), cell(d["initial_force_N"]),
                     cell(d["final_force_N"]), cell(d["final_contact_force_N"]),
                     cell(d["max_force_difference_N"])])
    part.sections.append(Section(
        id="simulation", title="Contact simulation",
        paragraphs=["`force` is the paper's Eq. 2 (F_H = Mg tanθ − Mẍ); `contact force` is the "
                    "modelled spring of the compliant end-effector. They differ because the paper "
                    "regulates force only through pitch and position."],
        tables=[Table("Touch-down cases", ["case", "feasible", "peak thrust [N]",
                                           "settle θ [s]", "settle F [s]", "F0 [N]",
                                           "F end [N]", "spring end [N]",
                                           "max |F − spring| [N]"], rows)],
        figures=figures,
    ))
    return part


def _transition_end(trd: dict) -> str:
    """How the free flight ended, in words: its peak thrust demand (in contact mode) and
    final force, or when it diverged (a tumbled vehicle's last force is no result)."""
    judged = f"({'feasible' if trd['feasible'] else 'infeasible'} as the verdict judges it)"
    peak = (f"Peak thrust demand {cell(trd['max_thrust_demand_N'])} N"
            if trd["max_thrust_demand_N"] is not None else "Never in contact mode")
    if trd["diverged_at_s"] is not None:
        return (f"{peak}; the run diverged at {trd['diverged_at_s']:.2f} s (the vehicle "
                f"tumbled), so it has no final force {judged}.")
    return (f"{peak}; the contact force ends at {trd['final_contact_force_N']:.2f} N of the "
            f"task's {trd['force_N']:g} N {judged}.")


def transition_section(ctx: ReportContext) -> Part:
    """Free flight to contact: approach, the force trigger and the hand-over."""
    tr = ctx.a.free_flight()
    save_png(transition_figure(tr), ctx.figures / "transition.png")
    data_files = save_series(ctx.folder, "transition", series_csv(tr.series))
    trd = tr.to_dict()
    trd.pop("series", None)
    section = Section(
        id="transition", title="Free flight to contact",
        paragraphs=[f"Approach under a position controller, contact detected by a Schmitt "
                    f"trigger on a noisy force signal (on {trd['on_N']:g} N, off {trd['off_N']:g}"
                    f" N, noise {trd['noise_N']:g} N, seed {trd['seed']}): "
                    + (f"{trd['mode_switches']} mode switch(es) at "
                       f"{', '.join(f'{t:.3f}' for t in trd['switch_times_s'])} s; the "
                       if trd["switch_times_s"] else "no mode switch; the ")
                    + f"raw signal crossed the threshold {trd['raw_threshold_crossings']} times. "
                    + _transition_end(trd)],
        figures=[Figure("fig-transition", "figures/transition.png",
                        "Approach, trigger and hand-over to the contact controller.",
                        spec("transition", "t", "t [s]", TRANSITION_PANELS))],
    )
    return Part([section], [], {"transition": trd}, ["figures/transition.png", *data_files])


def feasibility_section(ctx: ReportContext) -> Part:
    """The touch-down feasibility map over initial pitch and pitch rate."""
    grid = ctx.a.options.sweep_grid
    sw = ctx.a.feasibility()
    save_png(sweep_figure(sw), ctx.figures / "feasibility.png")
    swd = sw.to_dict()
    summary = {k: v for k, v in swd.items()
               if k not in ("values", "peak_thrust_demand_N", "min_thrust_demand_N",
                            "max_pitch_rate_rad_per_s", "feasible")}
    section = Section(
        id="feasibility", title="Touch-down feasibility map",
        paragraphs=[f"A {grid} × {grid} grid of initial pitch θ0 and pitch "
                    f"rate θ̇0 (x0, ẋ0 as in case A): {swd['feasible_fraction'] * 100:.0f} % "
                    f"feasible; the smallest feasible θ0 is "
                    f"{cell(swd['smallest_feasible_theta0_rad'])} rad."],
        figures=[Figure("fig-feasibility", "figures/feasibility.png",
                        "Peak thrust demand and feasibility over (θ0, θ̇0).")],
    )
    return Part([section], [], {"feasibility_map": summary}, ["figures/feasibility.png"])
