"""`amdesign simulate`: closed-loop contact, free-flight transition, feasibility sweep."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.markup import escape

from amdesign.assessment import AssessOptions, assess
from amdesign.cli.app import app, console, handle_errors, print_json
from amdesign.cli.edge import usage_check
from amdesign.cli.options import (
    ClearanceOpt,
    ConfigOpt,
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
from amdesign.cli.progress import progress
from amdesign.cli.simulate3d_out import envelope_3d, simulate_3d, table_of
from amdesign.cli.strict import FloatOption, IntOption
from amdesign.cli.sweep_args import parse_ranges, parse_variables
from amdesign.cli.verdict_out import finish, print_verdict
from amdesign.errors import AmdesignError, UsageError
from amdesign.formatting import number
from amdesign.fullsystem.cases import CASE_A, InitialState, check_run, check_state
from amdesign.fullsystem.causes import DESCRIPTIONS, Cause, verdict_text
from amdesign.fullsystem.planar.control import check_controller
from amdesign.fullsystem.planar.figures import (
    simulation_figure,
    sweep_figure,
    transition_figure,
)
from amdesign.fullsystem.planar.params import model_notes
from amdesign.fullsystem.planar.simulate import check_model
from amdesign.fullsystem.plotting import series_csv
from amdesign.fullsystem.settling import settling_text
from amdesign.io import check_output_folder, write_files

Num = Annotated[float, FloatOption()]


@app.command("simulate")
@handle_errors
def simulate_command(
    design: DesignOpt = None,
    lengths: LengthsOpt = None,
    urdf: UrdfOpt = None,
    ee_frame: EeFrameOpt = None,
    config: ConfigOpt = None,
    degrees: Annotated[bool, typer.Option(
        "--degrees", help="--config, --theta0, --thetadot0 and --orientation-tolerance in "
        "degrees (default: radians).")
    ] = False,
    x0: Annotated[float | None, FloatOption(
        "--x0", help=f"Initial x [m] (default {CASE_A.x0:g}); --model paper only (the "
        "other models place the wall where the tool touches).")] = None,
    xdot0: Annotated[float | None, FloatOption(
        "--xdot0", help=f"Initial ẋ [m/s] (default {CASE_A.xdot0:g}).")] = None,
    theta0: Annotated[float | None, FloatOption(
        "--theta0", help=f"Initial pitch [rad] ([deg] with --degrees; default "
        f"{CASE_A.theta0:g} rad).")] = None,
    thetadot0: Annotated[float | None, FloatOption(
        "--thetadot0", help=f"Initial pitch rate [rad/s] ([deg/s] with --degrees; default "
        f"{CASE_A.thetadot0:g} rad/s).")] = None,
    force: ForceOpt = None,
    duration: Annotated[
        float | None, FloatOption("--duration", help="Simulated time [s] (3; 6 from free flight).")
    ] = None,
    controller: Annotated[
        str | None, typer.Option("--controller", help="paper (IO-linearisation) or force "
                                 "(default: paper for the planar models, force for 3d).")
    ] = None,
    from_free_flight: Annotated[
        bool, typer.Option("--from-free-flight", help="Approach, detect contact, switch.")
    ] = False,
    noise: Annotated[float | None, FloatOption(
        "--noise", help="Force sensor noise σ [N] (default 0.3).")] = None,
    seed: Annotated[int | None, IntOption(
        "--seed", help="Seed of the sensor noise (default 0).")] = None,
    sweep: Annotated[
        str | None, typer.Option("--sweep", help="Two of x0,xdot0,theta0,thetadot0; with "
                                 "--model 3d all three of xdot0,theta0,thetadot0.")
    ] = None,
    grid: Annotated[int | None, IntOption(
        "--grid", help="Sweep grid points per axis (default 50; --model 3d: 5, 5 and "
        "4).")] = None,
    ranges: Annotated[
        str | None, typer.Option("--ranges", help="Sweep ranges lo:hi,lo:hi, one per swept "
                                 "variable (m, m/s, rad, rad/s).")
    ] = None,
    model: Annotated[
        str, typer.Option("--model", help="xz (vertical balance, default), paper (x-θ) or 3d.")
    ] = "xz",
    start: Annotated[str | None, typer.Option(
        "--start", help="3d: scenario (hover, approach, press, hold, retract; default) or "
        "touchdown (from --xdot0/--theta0/--thetadot0, as the planar models).")] = None,
    hover: Annotated[float | None, FloatOption(
        "--hover", help="3d scenario: hover time [s] (1).")] = None,
    press: Annotated[float | None, FloatOption(
        "--press", help="3d scenario: force ramp time [s] (2).")] = None,
    hold: Annotated[float | None, FloatOption(
        "--hold", help="3d scenario: hold time [s] (4).")] = None,
    retract: Annotated[float | None, FloatOption(
        "--retract", help="3d scenario: retract time [s] (2).")] = None,
    workers: Annotated[int | None, IntOption(
        "--workers", help="3d --sweep: processes (default: all cores; 1 = in this "
        "process).")] = None,
    dask: Annotated[str | None, typer.Option(
        "--dask", help="3d --sweep: run on a Dask cluster: a scheduler address, or 'local' "
        "for a new LocalCluster.")] = None,
    approach: Annotated[bool, typer.Option(
        "--approach", help="3d --sweep: then search the gentlest approach (speed, pitch, "
        "pitch rate, arm pose, trigger) for the largest margin.")] = False,
    json_output: JsonOpt = False,
    out: OutOpt = None,
    mu: MuOpt = None,
    wall_normal: WallNormalOpt = None,
    tool_axis: ToolAxisOpt = None,
    orientation_tolerance: OrientationToleranceOpt = None,
    clearance: ClearanceOpt = None,
    strict: StrictOpt = False,
) -> None:
    """Simulate the contact controller from a touch-down state (default: paper case A)."""
    check_output_folder(out)  # before the work: a file there is refused at the end
    usage_check(check_model, model)
    given = {"--x0": x0, "--xdot0": xdot0, "--theta0": theta0, "--thetadot0": thetadot0,
             "--duration": duration, "--hover": hover, "--press": press, "--hold": hold,
             "--retract": retract, "--start": start, "--from-free-flight": from_free_flight
             or None, "--sweep": sweep, "--grid": grid, "--ranges": ranges, "--noise": noise,
             "--seed": seed, "--workers": workers, "--dask": dask, "--approach": approach or None}
    start = _check_applies(model, start, {k for k, v in given.items() if v is not None})
    task_args = TaskArgs(force, mu, wall_normal, tool_axis, orientation_tolerance, clearance,
                         degrees=degrees)
    scale = math.pi / 180.0 if degrees else 1.0  # deg, deg/s -> rad, rad/s once, here
    x0 = CASE_A.x0 if x0 is None else x0
    xdot0 = CASE_A.xdot0 if xdot0 is None else xdot0
    theta0 = CASE_A.theta0 if theta0 is None else theta0 * scale
    thetadot0 = CASE_A.thetadot0 if thetadot0 is None else thetadot0 * scale
    if model == "3d":
        robot, task = build_vehicle_and_task(design, lengths, urdf, ee_frame, task_args)
        q = parse_config(config, robot, degrees) if config is not None else None
        a = assess(robot, task, AssessOptions(config_rad=None if q is None else tuple(q)))
        if sweep is not None:
            envelope_3d(a, sweep, grid, ranges, duration, workers, dask, approach,
                        json_output, out, strict)
            return
        simulate_3d(a, start, controller, InitialState(x0, xdot0, theta0, thetadot0),
                    duration, (hover, press, hold, retract), json_output, out, strict)
        return
    controller = "paper" if controller is None else controller
    noise, seed, grid = _or(noise, 0.3), _or(seed, 0), _or(grid, 50)
    usage_check(check_controller, controller)
    if from_free_flight and sweep is not None:
        raise AmdesignError("--from-free-flight and --sweep cannot be combined; choose one")
    for name, v in (("x0", x0), ("xdot0", xdot0), ("theta0", theta0),
                    ("thetadot0", thetadot0)):
        check_state(name, v)  # finite, within its range (named by its flag at the edge)
    dur = duration if duration is not None else (6.0 if from_free_flight else 3.0)
    check_run(dur, 1)
    variables = parse_variables(sweep) if sweep is not None else None
    if variables is not None and "x0" in variables and model != "paper":
        raise AmdesignError(f"--sweep x0: {X0_ONLY_PAPER}")
    rng = parse_ranges(ranges, variables) if (ranges is not None and variables) else None
    if ranges is not None and variables is None:
        raise AmdesignError("--ranges goes with --sweep")
    robot, task = build_vehicle_and_task(design, lengths, urdf, ee_frame, task_args)
    q = parse_config(config, robot, degrees) if config is not None else None
    a = assess(robot, task, AssessOptions(config_rad=None if q is None else tuple(q)))
    pose, params = a.contact, a.planar
    folder = Path(out) if out is not None else None
    written: list[str] = []
    base = {"robot": robot.name, "task": task.to_dict(),
            "contact_config_rad": pose.config_rad, "contact_pose": pose.to_dict(),
            "params": params.to_dict(), "notes": model_notes(params)}
    # the notes are the verdict's contact-model findings, printed with them below (before:
    # here too, so a bare URDF read its borrowing three times)

    state = InitialState(x0, xdot0, theta0, thetadot0)
    if variables is not None:
        with progress(json_output, f"sweep {grid}x{grid}", 1.0) as bar:
            res = a.feasibility(variables, grid, rng, state, controller, duration_s=dur,
                                model=model, progress=bar.done)
        doc, title, rows = _sweep_output(res, grid, folder, written)
    elif from_free_flight:
        res = a.free_flight(controller, model, duration_s=dur, noise_N=noise, seed=seed)
        doc, title, rows = _transition_output(res, folder, written)
    else:
        res = a.simulation(state, controller, model, duration_s=dur)
        doc, title, rows = _contact_output(res, folder, written)
        title = (f"{title} ({MODEL_WORDS.get(model, model)}, {controller} controller) — "
                 f"{robot.name}")
    doc = {**base, **doc}
    if written:
        doc["files"] = written
    sims = {} if doc.get("mode") == "sweep" else {doc["mode"]: doc}
    v = a.verdict(("contact", "servos", "simulations"), simulations=sims,
                       captions={"contact": f"touch-down under the {controller} controller",
                                 "transition": "free flight to contact"})
    items = v.findings
    doc["findings"] = [f.to_dict() for f in items]
    doc["verdict"] = v.to_dict()
    if json_output:
        print_json(doc)
        finish(items, strict)
        return
    console.print(table_of(title, rows))
    for path in written:
        console.print(f"wrote {escape(path)}", highlight=False, soft_wrap=True)
    print_verdict(v)
    finish(items, strict)


SCENARIO_OPTIONS = ("--hover", "--press", "--hold", "--retract")
TOUCHDOWN_OPTIONS = ("--x0", "--xdot0", "--theta0", "--thetadot0", "--duration")
PLANAR_OPTIONS = ("--from-free-flight", "--noise", "--seed")
ENVELOPE_OPTIONS = ("--workers", "--dask", "--approach")
"""Options of the 3-D envelope (with ``--model 3d --sweep``) only."""
STARTS = ("scenario", "touchdown")
X0_ONLY_PAPER = ("only --model paper depends on it: the xz and 3-D models place the wall "
                 "where the tool touches at t = 0, so the touch-down position does not "
                 "change their runs")


def _or(value, default):
    return default if value is None else value


def _check_applies(model: str, start: str | None, given: set[str]) -> str:
    """The 3-D start ('scenario' unless given), after refusing in one line every given
    option that does not apply to the model and start (an ignored option is a silent
    wrong answer)."""
    def refuse(names, why: str) -> None:
        bad = [n for n in names if n in given]
        if bad:
            raise AmdesignError(f"{', '.join(bad)}: {why}")

    if model != "paper":
        refuse(("--x0",), X0_ONLY_PAPER)
    if model != "3d":
        refuse(("--start", *SCENARIO_OPTIONS), f"only with --model 3d (the planar {model} "
               "model starts from the touch-down state)")
        refuse(ENVELOPE_OPTIONS, "only with --model 3d --sweep (the 3-D envelope)")
        return "touchdown"
    if start is not None and start not in STARTS:
        raise UsageError(f"--start '{start}': unknown; choose scenario or touchdown")
    refuse(PLANAR_OPTIONS, "only with the planar models (--model xz or paper)")
    if "--sweep" in given:  # the envelope: touch-downs from its grid of states
        refuse(("--start", *SCENARIO_OPTIONS, "--x0", "--xdot0", "--theta0", "--thetadot0"),
               "not with --sweep: the 3-D envelope sweeps xdot0, theta0 and thetadot0 "
               "(--duration is each touch-down's length)")
        return "touchdown"
    refuse(("--grid", "--ranges", *ENVELOPE_OPTIONS), "only with --model 3d --sweep (the "
           "3-D envelope)")
    start = start or "scenario"
    if start == "scenario":
        refuse(TOUCHDOWN_OPTIONS, "touch-down options: add --start touchdown to run the 3-D "
               "model from that state (the scenario starts in hover)")
    else:
        refuse(SCENARIO_OPTIONS, "scenario phases, not used by --start touchdown")
    return start


def _sweep_output(res, grid: int, folder: Path | None, written: list[str]):
    """JSON, files and table rows of a feasibility sweep."""
    if folder is not None:
        png = sweep_figure(res)
        A, B = np.meshgrid(res.values[0], res.values[1], indexing="ij")
        csv = series_csv({res.variables[0]: A.ravel(), res.variables[1]: B.ravel(),
                          "peak_thrust_demand_N": res.peak_thrust_demand_N.ravel(),
                          "feasible": res.feasible.ravel().astype(float)},
                         [res.variables[0], res.variables[1], "peak_thrust_demand_N",
                          "feasible"])
        written += [str(p) for p in write_files(folder, {"sweep.png": png, "sweep.csv": csv})]
    rows = {
        "model": res.model,
        "grid": f"{grid} x {grid}",
        "feasible fraction": res.feasible_fraction,
        "infeasible points by cause": ", ".join(f"{DESCRIPTIONS[Cause(k)]} {v}" for k, v in
                                                res.cause_counts.items()) or "none",
        "smallest feasible θ0 [rad]": res.smallest_feasible_theta0_rad,
        "lowest peak demand [N]": float(np.min(res.peak_thrust_demand_N)),
        "thrust limit [N]": res.thrust_limit_N,
    }
    return ({"mode": "sweep", **res.to_dict()},
            f"Feasibility sweep {res.variables[0]} x {res.variables[1]}", rows)


def _transition_end(res) -> dict:
    """The free flight's final forces, or, for a run that diverged, when it stopped: a
    tumbled vehicle's last forces are no result (before: 'final force 55.94 N' of a run
    that never reached contact mode)."""
    if res.diverged_at_s is not None:
        stopped = f"{number(None)} (diverged at {res.diverged_at_s:.2f} s)"
        return {"final force (Eq. 2) [N]": stopped, "final contact force [N]": stopped}
    return {"final force (Eq. 2) [N]": res.final_force_N,
            "final contact force [N]": res.final_contact_force_N}


def _transition_output(res, folder: Path | None, written: list[str]):
    """JSON, files and table rows of a free-flight -> contact run."""
    if folder is not None:
        written += [str(p) for p in write_files(folder, {
            "transition.csv": series_csv(res.series), "transition.png": transition_figure(res)})]
    rows = {
        "model": res.model,
        "verdict": verdict_text(res.feasible, res.causes),
        "switch times [s]": ", ".join(f"{t:.3f}" for t in res.switch_times_s) or "none",
        "mode switches": res.mode_switches,
        "trigger toggles": res.trigger_toggles,
        "raw threshold crossings": res.raw_threshold_crossings,
        "max thrust demand [N]": res.max_thrust_demand_N if res.max_thrust_demand_N
        is not None else f"{number(None)} (never in contact mode)",
        "height error min / max / tolerance [m]":
            f"{number(res.height_error_min_m, 4)} / {number(res.height_error_max_m, 4)} / "
            f"±{number(res.altitude_tolerance_m, 3)}",
        **_transition_end(res),
    }
    return {"mode": "transition", **res.to_dict()}, "Free flight -> contact", rows


MODEL_WORDS = {"xz": "x–z–θ model", "paper": "paper's x–θ model"}
"""A planar model's name in the table's title (``--model``'s values)."""


def _contact_output(res, folder: Path | None, written: list[str]):
    """JSON, files and table rows of a touch-down simulation."""
    if folder is not None:
        written += [str(p) for p in write_files(folder, {
            "simulation.csv": series_csv(res.series), "simulation.png": simulation_figure(res)})]
    st = res.settling_time_s
    rows = {
        "verdict": verdict_text(res.feasible, res.causes),
        "height error min / max / tolerance [m]":
            "no z in the paper's model" if res.max_altitude_error_m is None else
            f"{number(res.height_error_min_m, 4)} / {number(res.height_error_max_m, 4)} / "
            f"±{number(res.altitude_tolerance_m, 3)}",
        "max thrust demand [N]": res.max_thrust_demand_N,
        "min thrust demand [N]": res.min_thrust_demand_N,
        "thrust limit [N]": res.thrust_limit_N,
        "saturated": res.saturated,
        "max pitch rate / limit [rad/s]":
            f"{number(res.max_pitch_rate_rad_per_s, 3)} / "
            f"{number(res.pitch_rate_limit_rad_per_s, 3)}",
        "feasible": res.feasible,
        "singular steps": res.singular_steps,
        "settling pitch / force / contact / x":
            " / ".join(settling_text(st[k], res.settling_horizon_s)
                       for k in ("pitch", "force", "contact_force", "x")),
        "initial / final force (Eq. 2) [N]":
            f"{res.initial_force_N:.3f} / {res.final_force_N:.3f}",
        "initial / final contact force [N]":
            f"{res.initial_contact_force_N:.3f} / {res.final_contact_force_N:.3f}",
        "closed-loop energy (paper Eq. 6: kinetic + the PD gains' error terms) initial / "
        "final [J]":
            f"{number(res.energy_J['initial'], 4)} / {number(res.energy_J['final'], 4)}",
    }
    return {"mode": "contact", **res.to_dict()}, "Contact simulation", rows
