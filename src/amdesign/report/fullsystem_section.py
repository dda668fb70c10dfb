"""The report's full-system section: the three models side by side, why a touch-down differs
in 3-D, the 3-D scenario, the touch-down envelope and the recommended approach.

Every number here is a stage of the assessment (no physics in the report): the planar runs
(:meth:`~amdesign.assessment.Assessment.simulation`), the 3-D touch-downs, scenario, rest
equilibrium and friction study, the envelope and the search
(:mod:`amdesign.assessment_3d`: ``touchdown_3d``, ``scenario_3d``, ``rest_3d``,
``friction_study_3d``, ``envelope_3d``, ``approach_3d``). Tables and figures of
a 3-D run are drawn from the same run, so they agree. The envelope's size and the search's
budget follow the report's sweep grid (:func:`envelope_size`).
"""

from __future__ import annotations

from pathlib import Path

from amdesign.assessment import Assessment
from amdesign.errors import InvalidValue
from amdesign.formatting import JointUnits, load_word, torque
from amdesign.fullsystem.cases import CASE_A, CASE_B
from amdesign.fullsystem.causes import (
    DESCRIPTIONS,
    Cause,
    causes_in_words,
    run_verdict_text,
    sentence,
    verdict_text,
)
from amdesign.fullsystem.wholebody.contact import check_wall_normal
from amdesign.fullsystem.wholebody.envelope import margin_text
from amdesign.fullsystem.wholebody.figures import envelope_figure, scenario_figure
from amdesign.fullsystem.wholebody.keyframes import animation_gif, keyframes_figure
from amdesign.fullsystem.wholebody.scenario import Scenario
from amdesign.io import atomic_write_bytes
from amdesign.optimize.execution import runner
from amdesign.report.context import Part, ReportContext
from amdesign.report.document import Figure, Finding, Section, Table, cell
from amdesign.verdict import not_run_finding

TOUCHDOWN_S = 3.0
"""Length of the 3-D touch-downs of the paper's cases, s (the planar runs' 3 s)."""
SCENARIO = Scenario()
"""The 3-D scenario the section runs (the library's default: the CLI's)."""
REPORT_GIF_FRAMES = (8, 24)
"""Frames of the scenario's animation in a quick report (sweep grid below 12) and in
another."""


def _verdict_3d(r) -> str:
    """A 3-D run's verdict cell (:func:`.causes.run_verdict_text`)."""
    return run_verdict_text(r.feasible, r.causes, r.run_causes, r.static_causes)


def _joints(values) -> str:
    """Per-joint torques, N·m (a rounding zero as 0)."""
    return " / ".join(torque(v, 3) for v in values) or "—"


def envelope_size(sweep_grid: int) -> tuple[int, int, int]:
    """(points per envelope axis, arm pose × trigger grid, Nelder–Mead runs) for the
    report's sweep grid: 3 per axis (27 touch-downs), a 3 × 3 grid and 6 runs at the
    default 40; none below 12, the small grids of a quick report (the command
    ``simulate --model 3d --sweep`` runs larger ones)."""
    n = max(0, min(4, sweep_grid // 12))
    search = sweep_grid >= 24
    return n, (3 if search else 0), (sweep_grid // 6 if search else 0)


def _touchdown_row(a: Assessment, case_name: str, case):
    """The 3-D touch-down of a case: its result, table row and data (thrusts per rotor;
    height: the tool tip's, which the verdict judges, and the CoM's)."""
    r = a.touchdown_3d(case, TOUCHDOWN_S)
    data = {"max_thrust_demand_N": r.rotor_thrust_demand_max_N,
            "min_thrust_demand_N": r.rotor_thrust_demand_min_N, "thrust_per": "rotor",
            "servo_torque_peak_Nm": r.servo_torque_peak_Nm,
            "servo_torque_rms_Nm": r.servo_torque_rms_Nm,
            "max_altitude_error_m": r.max_altitude_error_m,
            "max_com_height_change_m": r.max_com_height_change_m,
            "final_normal_force_N": r.final_normal_force_N,
            "slip_distance_m": r.slip_distance_m, "collisions": r.collisions,
            "controller": r.controller, "feasible": r.feasible, "causes": r.causes,
            "cause_details": r.cause_details}
    row = [f"case {case_name}", f"3d ({r.controller} law)", cell(r.rotor_thrust_demand_max_N),
           cell(r.rotor_thrust_demand_min_N), f"{cell(r.rotor_thrust_limit_N)} per rotor",
           f"{cell(r.max_altitude_error_m)} (tip; CoM {cell(r.max_com_height_change_m)})",
           f"{_joints(r.servo_torque_peak_Nm)} / RMS {_joints(r.servo_torque_rms_Nm)}",
           _verdict_3d(r)]
    return r, row, data


def _models_table(a: Assessment, res3d):
    """Cases A and B under the paper's, the x–z–θ and the 3-D model, then the scenario;
    with the 3-D case A run (reused by the friction study)."""
    rows, data, runs = [], {}, {}
    for case_name, case in (("A", CASE_A), ("B", CASE_B)):
        for model in ("paper", "xz"):
            r = a.simulation(case, "paper", model)
            data[f"case_{case_name.lower()}_{model}"] = {
                "max_thrust_demand_N": r.max_thrust_demand_N,
                "min_thrust_demand_N": r.min_thrust_demand_N,
                "max_altitude_error_m": r.max_altitude_error_m,
                "final_contact_force_N": r.final_contact_force_N,
                "feasible": r.feasible, "causes": r.causes}
            height = ("no z in the model" if r.max_altitude_error_m is None
                      else cell(r.max_altitude_error_m))
            rows.append([f"case {case_name}", model, cell(r.max_thrust_demand_N),
                         cell(r.min_thrust_demand_N), f"{cell(r.thrust_limit_N)} per side",
                         height, "— (arm rigid)", verdict_text(r.feasible, r.causes)])
        runs[case_name], row, data[f"case_{case_name.lower()}_3d"] = _touchdown_row(
            a, case_name, case)
        rows.append(row)
    rows.append(["3-D scenario", "3d", cell(res3d.rotor_thrust_demand_max_N),
                 cell(res3d.rotor_thrust_demand_min_N),
                 f"{cell(res3d.rotor_thrust_limit_N)} per rotor",
                 cell(res3d.max_altitude_error_m),
                 f"{_joints(res3d.servo_torque_peak_Nm)} / RMS "
                 f"{_joints(res3d.servo_torque_rms_Nm)}",
                 _verdict_3d(res3d)])
    units = a.vehicle.joint_units
    servos = (f"servo peak / RMS applied ({units.efforts})" if units.sliding
              else "servo peak / RMS N·m (applied)")
    header = ["case", "model", "peak thrust demand N", "min thrust demand N", "limit N",
              "height error m", servos, "verdict"]
    return Table("Paper cases under the three models (3-D: demand per rotor, servos "
                 "saturating at their peak ratings)", header, rows), data, runs


def _converged(converged: bool, iterations: int, tolerance_rad: float) -> str:
    """A servo-deflection fixed point's outcome in words."""
    return (f"converged in {iterations} steps to {tolerance_rad:.0e} rad" if converged
            else f"NOT converged after {iterations} steps")


def _steady_table(a: Assessment, res3d) -> tuple[Table, dict]:
    """The scenario's own hold (the figure's run, its last second) against the two static
    equilibria at rest: the pad unloaded (μ = 0: the state the scenario's hold starts
    from) and the task's full friction downward (the statics the verdict judges)."""
    eq = a.rest_3d(res3d.desired_force_N)
    full = res3d.static_equilibrium or {}
    n_r, n_j = len(eq.rotor_thrusts_N), len(eq.servo_torques_Nm)
    thrusts = full.get("rotor_thrusts_N") or [None] * n_r
    servos = full.get("servo_torques_Nm") or [None] * n_j
    rows = [["pitch rad", cell(eq.pitch_rad, 4), cell(full.get("pitch_rad"), 4),
             cell(res3d.steady_pitch_rad, 4)]]
    for i, (u, f, b) in enumerate(zip(eq.rotor_thrusts_N, thrusts,
                                      res3d.steady_rotor_thrusts_N or [None] * n_r,
                                      strict=True)):
        rows.append([f"rotor {i + 1} thrust N", cell(u, 4), cell(f, 4), cell(b, 4)])
    for j, (u, f, b) in enumerate(zip(eq.servo_torques_Nm, servos,
                                      res3d.steady_servo_torques_Nm or [None] * n_j,
                                      strict=True)):
        unit = a.vehicle.joint_units.effort(j)
        rows.append([f"servo {j + 1} {load_word(unit)} {unit}", torque(u, 4),
                     "—" if f is None else torque(f, 4), torque(b, 4)])
    data = {"equilibrium": eq.to_dict(), "equilibrium_friction_down": full or None,
            "steady_pitch_rad": res3d.steady_pitch_rad,
            "steady_rotor_thrusts_N": res3d.steady_rotor_thrusts_N,
            "steady_servo_torques_Nm": res3d.steady_servo_torques_Nm}
    conv = _converged(eq.converged, eq.iterations, eq.tolerance_rad)
    if full:
        conv = (f"{conv} (μ = 0), "
                + _converged(full["converged"], full["iterations"], full["tolerance_rad"])
                + " (friction down)")
    mu = full.get("friction_coefficient")
    friction = (f"the task's μ = {cell(mu, 3)}: μ F downward, what the verdict's statics "
                "judge" if mu is not None else "not computed")
    return Table(f"3-D steady contact at {res3d.desired_force_N:g} N: the statics at rest "
                 f"(RNEA, servo deflection {conv}) with the pad unloaded (μ = 0, where the "
                 f"hold starts) and with friction ({friction}), against the scenario's last "
                 "second of hold (the figure's run: it carries only the friction it needs)",
                 ["quantity", "statics, μ = 0", "statics, friction down",
                  "3-D scenario, hold"], rows), data


def _energy_table(res) -> Table:
    eb = res.energy_balance
    rows = [[k.replace("_", " ").replace(" J", ""), cell(v, 4)] for k, v in eb.items()
            if k.endswith("_J") and k not in ("residual_J", "scale_J")]
    rows.append(["residual (Δ stored − supplied + dissipated)",
                 f"{cell(eb['residual_J'], 3)} ({cell(eb['relative_residual'], 2)} of the "
                 "largest term)"])
    return Table("Energy of the 3-D scenario, J: the change of each stored energy, what the "
                 "rotors and servos supplied, what the tool's damper, friction and "
                 "collisions dissipated; the residual is the integration's error",
                 ["term", "J"], rows)


def _explanation(study, static_causes: list) -> str:
    w, wo = study.with_friction, study.without_friction
    state = study.initial_state
    return (
        f"Why case A differs in 3-D: the planar models have a frictionless wall and pitch "
        f"about the CoM. In 3-D the pad sticks (μ = {w['friction_coefficient']:.3g}): at "
        f"case A's touch-down (θ̇0 = {state['thetadot0']:g} rad/s) the tool tip runs along "
        f"the wall at {study.tip_tangential_speed_m_s:.2f} m/s (θ̇0 times its "
        f"{study.tip_lever_m:.2f} m lever about the CoM), which the pad must stop, and the "
        f"vehicle then pivots about the tool. With friction: rotor demand "
        f"{cell(w['rotor_thrust_demand_max_N'])} / {cell(w['rotor_thrust_demand_min_N'])} N "
        f"(limit 0–{cell(w['rotor_thrust_limit_N'])} N), slip "
        f"{cell(w['slip_distance_m'])} m, "
        + (causes_in_words(w["run_causes"]) or "nothing from the run") + "; with μ = 0: "
        f"{cell(wo['rotor_thrust_demand_max_N'])} / {cell(wo['rotor_thrust_demand_min_N'])} N, "
        + ("within the rotor limits" if study.within_rotor_limits_without_friction
           else "beyond the rotor limits") + ", "
        + (causes_in_words(wo["run_causes"]) or "nothing from the run") + "."
        + (f" At rest, with μ F downward (the planar equilibrium's statement), the statics "
           f"already rule out: {causes_in_words(static_causes)}." if static_causes else ""))


def _approach_table(ap, env, units: JointUnits) -> Table:
    rows = [["approach speed ẋ0 m/s", cell(ap.start["xdot0"]), cell(ap.xdot0)],
            ["pitch θ0 rad", cell(ap.start["theta0"]), cell(ap.theta0)],
            ["pitch rate θ̇0 rad/s", cell(ap.start["thetadot0"]), cell(ap.thetadot0)],
            [f"arm pose {units.values}", "/".join(cell(v, 4) for v in env.contact_config_rad),
             "/".join(cell(v, 4) for v in ap.contact_config_rad)],
            ["trigger force N", cell(ap.start["trigger_force_N"]), cell(ap.trigger_force_N)],
            ["margin (smallest)", margin_text(ap.start_margin), margin_text(ap.margin)]]
    rows += [[f"margin: {k.replace('_', ' ')}", "", cell(v, 3)] for k, v in ap.margins.items()]
    return Table(f"Recommended approach ({ap.method}; {ap.evaluations} runs): the envelope's "
                 "best point and the search's", ["quantity", "envelope best", "recommended"],
                 rows)


def _envelope_part(a: Assessment, sweep_grid: int, pool) -> dict:
    """The envelope and the recommended approach, as the section's pieces: a paragraph,
    tables, figures (id, file, caption), their files' bytes, findings and data; a sentence
    saying how to run them when the report's grid is too small for an envelope."""
    n, pose_grid, nm_runs = envelope_size(sweep_grid)
    if n == 0 or not a.options.envelope:
        why = ("not asked for" if not a.options.envelope else
               f"not run at this report's sweep grid ({sweep_grid}; from 12 up)")
        return {"paragraph": f"Touch-down envelope and recommended approach: {why}; "
                "`amdesign report --envelope` adds them (about a minute of CPU on the "
                "default design), `amdesign simulate --model 3d --sweep "
                "xdot0,theta0,thetadot0 --approach` runs them alone.",
                "tables": [], "figures": [], "files": {}, "findings": [],
                "data": {"envelope": None, "approach": None}}
    robot = a.vehicle
    env = a.envelope_3d(grid=(n, n, n), runner=pool)
    ap = a.approach_3d(env, max_runs=nm_runs, pose_grid=pose_grid, runner=pool)
    counts = ", ".join(f"{DESCRIPTIONS[Cause(c)]} {k}" for c, k in env.cause_counts.items())
    paragraph = (
        f"Touch-down envelope: {env.feasible.size} 3-D touch-downs over approach speed, "
        f"pitch and pitch rate at contact ({env.duration_s:g} s each, stopped at the first "
        f"cause), {env.wall_time_s:.1f} s on {env.executor} ({env.workers} worker(s)): "
        f"{100 * env.feasible_fraction:.0f} % survived" + (f"; causes: {counts}" if counts
                                                          else "") + ". "
        + (f"The statics at rest rule out {causes_in_words(env.static_causes)} for every point "
           "(beside the map, not in it). " if env.static_causes else "")
        + f"Recommended approach: ẋ0 {ap.xdot0:.3f} m/s, θ0 {ap.theta0:.3f} rad, θ̇0 "
        f"{ap.thetadot0:.3f} rad/s, trigger {ap.trigger_force_N:.2f} N, margin "
        f"{margin_text(ap.margin)} ({'survived' if ap.feasible else causes_in_words(ap.causes)}).")
    figures = [("fig-envelope3d", "envelope3d.png", "3-D touch-down envelope: the first "
                "cause of each touch-down (green: survived), its margin in the cell, the "
                "recommended approach starred."),
               ("fig-approach3d", "approach3d.png", "The recommended approach's "
                "touch-down: thrusts, forces, servo torques, height and pitch."),
               ("fig-approach-keyframes3d", "approach_keyframes3d.png",
                "The recommended approach's key frames to scale.")]
    findings = a.findings_envelope(env, ap)
    return {"paragraph": paragraph, "tables": [_approach_table(ap, env, robot.joint_units)],
            "figures": figures, "findings": findings,
            "files": {"envelope3d.png": envelope_figure(env, ap),
                      "approach3d.png": scenario_figure(ap.run),
                      "approach_keyframes3d.png": keyframes_figure(robot, ap.run)},
            "data": {"envelope": {k: v for k, v in env.to_dict().items() if k != "points"},
                     "approach": {k: v for k, v in ap.to_dict().items() if k != "run"},
                     "approach_run": {k: v for k, v in ap.run.to_dict().items()
                                      if k != "series"}}}


def fullsystem_section(a: Assessment, folder: Path, sweep_grid: int | None = None,
                       pool=None) -> tuple[list[Section], list[Finding], dict, list[str]]:
    """The planar and 3-D runs of assessment ``a`` (the 3-D scenario is its
    :meth:`~amdesign.assessment.Assessment.scenario_3d`, which its verdict judges), the
    envelope and the search; write figures; section, the envelope's findings (the
    verdict's), data, files (relative to ``folder``). ``sweep_grid`` None: the
    assessment's; ``pool``: where the envelope's and the search's grid points run (a
    runner, :meth:`~amdesign.assessment.Assessment.envelope_3d`; None: here)."""
    robot = a.vehicle
    sweep_grid = a.options.sweep_grid if sweep_grid is None else int(sweep_grid)
    figs = folder / "figures"
    figs.mkdir(parents=True, exist_ok=True)
    res3d = a.scenario_3d(SCENARIO)
    wall_s = a.scenario_3d_wall_s(SCENARIO)
    files = {"scenario3d.png": scenario_figure(res3d),
             "keyframes3d.png": keyframes_figure(robot, res3d),
             "animation3d.gif": animation_gif(robot, res3d,
                                              REPORT_GIF_FRAMES[int(sweep_grid >= 12)])}
    models, models_data, runs = _models_table(a, res3d)
    steady, steady_data = _steady_table(a, res3d)
    study = a.friction_study_3d(CASE_A, TOUCHDOWN_S)
    extra = _envelope_part(a, sweep_grid, pool)
    files.update(extra["files"])
    for name, blob in files.items():
        atomic_write_bytes(figs / name, blob)
    speed = res3d.duration_s / wall_s if wall_s > 0 else None
    why = " ".join(sentence(c, res3d.cause_details.get(c)) for c in res3d.causes)
    section = Section(
        id="fullsystem", title="Full-system dynamics",
        paragraphs=[
            "Three models of the same vehicle: the paper's planar x–θ model (no vertical "
            "equation), the planar x–z–θ model with altitude control (the default of "
            "`amdesign simulate`), and the whole-body 3-D simulation from the URDF (Pinocchio "
            "free flyer, rotors with allocation and motor lag, servos saturating at their "
            "peak ratings, the tool's compliant contact with Coulomb friction, and every "
            "other body of the URDF — frame, rotor discs, arm links — rigid against the "
            "wall, so a body that reaches it is a named collision).",
            _explanation(study, runs["A"].static_causes),
            f"3-D scenario hover → approach → touch → press → hold → retract "
            f"({res3d.duration_s:.1f} s simulated in {wall_s:.2f} s wall time, "
            f"{cell(speed)}× real time): {_verdict_3d(res3d)}. "
            + (why + " " if why else "")
            + f"Final normal force {res3d.final_normal_force_N:.2f} N of "
            f"{res3d.desired_force_N:g} N ({res3d.controller} law); rotors from "
            f"{res3d.rotor_source}.",
            extra["paragraph"],
        ],
        tables=[models, steady, _energy_table(res3d), *extra["tables"]],
        figures=[Figure("fig-scenario3d", "figures/scenario3d.png",
                        "3-D scenario: rotor thrusts applied (solid) and demanded (dotted) "
                        "with their limit, tool forces, applied servo torques with their "
                        "peak ratings, height error and pitch."),
                 Figure("fig-keyframes3d", "figures/keyframes3d.png",
                        "Key frames to scale: every collision body and rotor disc at the "
                        "end of each phase, beside the wall."),
                 Figure("fig-animation3d", "figures/animation3d.gif",
                        "The 3-D scenario animated, to scale with the wall."),
                 *[Figure(i, f"figures/{f}", c) for i, f, c in extra["figures"]]],
    )
    findings = list(extra["findings"])
    data = {"fullsystem": {
        "models": models_data,
        "scenario3d": {k: v for k, v in res3d.to_dict().items() if k != "series"},
        "scenario3d_wall_time_s": wall_s, "speed_ratio": speed, "steady_contact": steady_data,
        "friction_study": study.to_dict(), **extra["data"]}}
    return [section], findings, data, [f"figures/{name}" for name in files]


def fullsystem_part(ctx: ReportContext) -> Part:
    """The section as a report part (:data:`amdesign.report.build.SECTIONS`); the envelope
    runs on the optimiser's process pool when it is large enough to pay for one. A task on
    a wall the 3-D model does not simulate gets the refusal as the section's text and a
    WARN finding, not a failed report."""
    try:
        check_wall_normal(ctx.a.task.wall_normal)
    except InvalidValue as err:
        finding = not_run_finding(str(err))
        return Part(sections=[Section(id="fullsystem", title="Full-system dynamics",
                                      paragraphs=[finding.message])],
                    findings=[finding],
                    data={"fullsystem": {"not_run": str(err)}}, files=[])
    n, _, _ = envelope_size(ctx.a.options.sweep_grid)
    sections, findings, data, files = fullsystem_section(
        ctx.a, ctx.folder, pool=runner if n ** 3 >= 16 else None)
    return Part(sections=sections, findings=findings, data=data, files=files)

