"""`amdesign simulate --model 3d`: the whole-body runs' input checks and output (a scenario
or a touch-down, the assessment's; with ``--sweep`` the touch-down envelope and the
recommended approach) with the verdict's findings on them (:mod:`amdesign.verdict`), and
the table helpers the planar outputs share."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from rich.markup import escape

from amdesign.assessment import Assessment
from amdesign.cli.app import console, print_json
from amdesign.cli.edge import usage_check
from amdesign.cli.progress import progress
from amdesign.cli.sweep_args import parse_ranges
from amdesign.cli.tables import table
from amdesign.cli.verdict_out import finish, print_findings
from amdesign.errors import AmdesignError, UsageError
from amdesign.formatting import JointUnits, number
from amdesign.fullsystem.cases import InitialState
from amdesign.fullsystem.causes import DESCRIPTIONS, Cause, causes_in_words, run_verdict_text
from amdesign.fullsystem.planar.control import check_controller
from amdesign.fullsystem.plotting import series_csv
from amdesign.fullsystem.wholebody.contact import check_wall_normal
from amdesign.fullsystem.wholebody.envelope import (
    DEFAULT_GRID,
    ENVELOPE_DURATION_S,
    ENVELOPE_VARIABLES,
    margin_text,
)
from amdesign.fullsystem.wholebody.figures import envelope_figure, scenario_figure
from amdesign.fullsystem.wholebody.keyframes import animation_gif, keyframes_figure
from amdesign.fullsystem.wholebody.scenario import Scenario
from amdesign.io import write_files
from amdesign.optimize.execution import runner
from amdesign.verdict import sort_findings
from amdesign.verdict.simulations import not_run_finding


def _fmt(v) -> str:
    return v if isinstance(v, str) else number(v, 4)


def table_of(title: str, rows: dict):
    """A two-column (quantity, value) table of ``rows``; numbers to 4 significant digits."""
    t = table(title, ("quantity", "value"))
    for k, v in rows.items():
        t.add_row(escape(k), escape(_fmt(v)))
    return t


def _not_flown(a: Assessment, mode: str, json_output: bool, strict: bool) -> bool:
    """When the runs that start from flight do not apply to ``a`` (it cannot hover at the
    contact pose, or no pose touches the wall: :meth:`.Assessment.not_flown`), say so as the
    report does (a WARN finding; JSON ``run`` false with the reason) and return True: a run
    from there would start inside the wall or in a fall, and its numbers would not
    describe the task."""
    why = a.not_flown()
    if why is None:
        return False
    start = "flight" if not a.flies else "that touch"
    items = [not_run_finding(f"{why}; the 3-D runs start from {start}, so they do not apply")]
    if json_output:
        print_json({"robot": a.vehicle.name, "task": a.task.to_dict(), "mode": mode,
                    "run": False, "reason": "cannot hover" if not a.flies
                    else "no application space",
                    "findings": [f.to_dict() for f in items]})
    else:
        print_findings(items)
    finish(items, strict)
    return True


def simulate_3d(a: Assessment, start: str, controller: str | None, state: InitialState,
                duration: float | None, phases: tuple, json_output: bool, out,
                strict: bool) -> None:
    """The 3-D run the options ask for on assessment ``a`` (its contact pose and task):
    ``start`` "touchdown" from ``state`` for ``duration`` s (3 s by default), else the
    scenario with ``phases`` = (hover, press, hold, retract) s (None: 1, 2, 4, 2 s); JSON
    summary (with its findings), CSV and figures; exit 1 under ``strict`` on a FAIL."""
    check_wall_normal(a.task.wall_normal)  # before any work (the library too)
    # the 3-D default is the library's (Scenario.controller): the force loop, since the
    # paper's law settles too slowly in 3-D to reach the force in the hold
    law = Scenario.controller if controller is None else controller
    usage_check(check_controller, law)  # not one of the choices: exit 2, as the planar path
    robot = a.vehicle
    if _not_flown(a, "touchdown-3d" if start == "touchdown" else "scenario-3d",
                  json_output, strict):
        return
    if start == "touchdown":
        dur = 3.0 if duration is None else duration
        res, sc = a.touchdown_3d(state, dur, law), None
        head = {"mode": "touchdown-3d", "duration_s": dur}
        title = f"3-D touch-down (θ0 {state.theta0:.3g} rad, θ̇0 {state.thetadot0:.3g} rad/s)"
    else:
        hover, press, hold, retract = (d if v is None else v for v, d in
                                       zip(phases, (1.0, 2.0, 4.0, 2.0), strict=True))
        sc = Scenario(hover_s=hover, press_s=press, hold_s=hold, retract_s=retract,
                      controller=law).check()
        res = a.scenario_3d(sc)
        head = {"mode": "scenario-3d",
                "scenario": {**sc.__dict__, "desired_force_N": res.desired_force_N}}
        title = "3-D scenario"
    doc = {"robot": robot.name, "task": a.task.to_dict(), **head, **res.to_dict()}
    written: list[str] = []
    if out is not None:
        written += [str(p) for p in write_files(Path(out), {
            "scenario3d.csv": series_csv(res.series), "scenario3d.png": scenario_figure(res),
            "keyframes3d.png": keyframes_figure(robot, res),
            "animation3d.gif": animation_gif(robot, res)})]
        doc["files"] = written
    items = sort_findings(a.findings_3d(res, sc))
    doc["findings"] = [f.to_dict() for f in items]
    if json_output:
        print_json(doc)
        finish(items, strict)
        return
    console.print(table_of(f"{title} — {robot.name} ({res.rotor_source})",
                           rows_3d(res, robot.joint_units)))
    for path in written:
        console.print(f"wrote {escape(path)}", highlight=False, soft_wrap=True)
    print_findings(items)
    finish(items, strict)


def _joints(values) -> str:
    return ", ".join(f"{v:.3f}" for v in values) or "none"


def rows_3d(res, units: JointUnits | None = None) -> dict:
    """The table of a 3-D run: every number the plant applied, its demand beside it (servo
    loads in N·m, N at a joint ``units`` names prismatic)."""
    u = "N·m" if units is None else units.efforts
    load = "torque" if units is None or not units.sliding else "load"
    static = res.static_equilibrium or {}
    conv = ("" if not static else
            f"; statics converged in {static['iterations']} steps to "
            f"{static['tolerance_rad']:.0e} rad" if static.get("converged") else
            f"; statics did NOT converge ({static.get('iterations')} steps, last step "
            f"{static.get('step_rad', float('nan')):.2g} rad)")
    eb = res.energy_balance
    return {
        "verdict": run_verdict_text(res.feasible, res.causes, res.run_causes,
                                    res.static_causes),
        "ruled out by the statics": (causes_in_words(res.static_causes) or "nothing") + (
            f" (holds {res.static_holdable_force_N:.2f} N)"
            if res.static_holdable_force_N is not None else "") + conv,
        "rotor thrust demand max / min [N]":
            f"{res.rotor_thrust_demand_max_N:.3f} / {res.rotor_thrust_demand_min_N:.3f}",
        "rotor thrust applied max / min / limit [N]":
            f"{res.rotor_thrust_applied_max_N:.3f} / {res.rotor_thrust_applied_min_N:.3f} / "
            f"{res.rotor_thrust_limit_N:.3f}",
        "final normal force / desired [N]":
            f"{res.final_normal_force_N:.3f} / {res.desired_force_N:.3f}",
        f"servo {load} applied peak [{u}]": _joints(res.servo_torque_peak_Nm),
        f"servo {load} applied RMS [{u}]": _joints(res.servo_torque_rms_Nm),
        f"servo {load} demand peak [{u}]": _joints(res.servo_torque_demand_peak_Nm),
        f"servo peak rating [{u}]": _joints(res.servo_peak_rating_Nm),
        "collisions": "; ".join(f"{c['body']} at {c['time_s']:.3f} s" for c in
                                res.collisions) or "none",
        "slip distance / tolerance [m]":
            f"{res.slip_distance_m:.4f} / {res.slip_tolerance_m:g}",
        "skid at the touch [m]": res.touch_slip_distance_m,
        "height error min / max / tolerance [m]":
            f"{res.height_error_min_m:.4f} / {res.height_error_max_m:.4f} / "
            f"±{res.altitude_tolerance_m:g}",
        "rotor induced (airflow) energy [J]": res.rotor_induced_energy_J,
        "supplied by rotors / servos [J]":
            f"{eb['supplied_by_rotors_J']:.4g} / {eb['supplied_by_servos_J']:.4g}",
        "energy balance residual [J]": f"{eb['residual_J']:.3g} (of {eb['scale_J']:.3g})",
    }


def parse_envelope(sweep: str, ranges: str | None) -> tuple[dict | None, tuple[str, ...]]:
    """``--sweep`` for the 3-D model: the three envelope variables (any order); ``--ranges``
    one ``lo:hi`` per variable in that order; (ranges by variable or None, the order)."""
    names = tuple(v.strip() for v in sweep.split(","))
    if sorted(names) != sorted(ENVELOPE_VARIABLES):
        raise UsageError(f"--sweep '{sweep}': the 3-D envelope sweeps "
                            f"{','.join(ENVELOPE_VARIABLES)} (all three, any order)")
    if ranges is None:
        return None, names
    out = parse_ranges(ranges, names)
    for name, (lo, hi) in out.items():
        if not (math.isfinite(lo) and math.isfinite(hi)) or lo >= hi:
            part = ranges.split(",")[names.index(name)]
            raise AmdesignError(f"--ranges: {name} {part}: need finite lo < hi")
    return out, names


def envelope_3d(a: Assessment, sweep: str, grid: int | None, ranges: str | None,
                duration: float | None, workers: int | None, dask: str | None,
                approach: bool, json_output: bool, out, strict: bool) -> None:
    """`--model 3d --sweep xdot0,theta0,thetadot0`: the touch-down envelope (and with
    ``approach`` the gentlest approach) of assessment ``a`` (its contact pose and task), on
    a process pool or Dask; JSON, table, files."""
    robot = a.vehicle
    check_wall_normal(a.task.wall_normal)
    rng, _ = parse_envelope(sweep, ranges)
    if dask is not None and not dask.strip():
        raise AmdesignError("--dask: give a scheduler address (tcp://host:port) or 'local'")
    if _not_flown(a, "envelope-3d", json_output, strict):
        return
    grid_n = DEFAULT_GRID if grid is None else (grid, grid, grid)
    total = int(np.prod(grid_n))
    with progress(json_output, "touch-downs", total, counts=True) as bar:
        env = a.envelope_3d(grid_n, rng, ENVELOPE_DURATION_S if duration is None
                            else duration, workers=workers, dask=dask, runner=runner,
                            progress=bar.done)
    ap = a.approach_3d(env, duration_s=env.duration_s, runner=runner, workers=workers,
                       dask=dask) if approach else None
    doc = {"robot": robot.name, "task": a.task.to_dict(), "mode": "envelope-3d",
           **env.to_dict()}
    if ap is not None:
        doc["approach"] = ap.to_dict()
    written: list[str] = []
    if out is not None:
        blobs = {"envelope3d.png": envelope_figure(env, ap),
                 "envelope3d.csv": _envelope_csv(env)}
        if ap is not None:
            blobs.update({"approach3d.csv": series_csv(ap.run.series),
                          "approach3d.png": scenario_figure(ap.run),
                          "approach_keyframes3d.png": keyframes_figure(robot, ap.run),
                          "approach_animation3d.gif": animation_gif(robot, ap.run)})
        written += [str(p) for p in write_files(Path(out), blobs)]
        doc["files"] = written
    items = a.findings_envelope(env, ap)
    doc["findings"] = [f.to_dict() for f in items]
    if json_output:
        print_json(doc)
        finish(items, strict)
        return
    console.print(table_of(f"3-D touch-down envelope — {robot.name}", _envelope_rows(env, ap)))
    for path in written:
        console.print(f"wrote {escape(path)}", highlight=False, soft_wrap=True)
    print_findings(items)
    finish(items, strict)


ENVELOPE_UNITS = {"xdot0": "m/s", "theta0": "rad", "thetadot0": "rad/s"}
"""The unit of each envelope variable (SI, as --ranges takes them)."""


def _envelope_rows(env, ap) -> dict:
    best = env.best
    rows = {
        "grid (ẋ0 × θ0 × θ̇0)": " × ".join(str(v.size) for v in env.values),
        "ranges": "; ".join(f"{n} {v[0]:g}..{v[-1]:g} {ENVELOPE_UNITS.get(n, '')}".rstrip()
                            for n, v in zip(env.variables, env.values, strict=True)),
        "survived": f"{int(env.feasible.sum())} of {env.feasible.size} "
                    f"({100 * env.feasible_fraction:.0f} %)",
        "causes (points)": ", ".join(f"{DESCRIPTIONS[Cause(c)]} {k}" for c, k in
                                     env.cause_counts.items()) or "none",
        "ruled out by the statics at rest": causes_in_words(env.static_causes) or "nothing",
        "largest margin at (ẋ0, θ0, θ̇0)":
            f"{best.xdot0:.3g} m/s, {best.theta0:.3g} rad, {best.thetadot0:.3g} rad/s: "
            f"{margin_text(best.margin)}",
        "run time": f"{env.wall_time_s:.1f} s on {env.executor} ({env.workers} worker(s)), "
                    f"{env.duration_s:g} s simulated per touch-down",
    }
    if ap is not None:
        rows.update({
            "recommended approach (ẋ0, θ0, θ̇0)":
                f"{ap.xdot0:.3g} m/s, {ap.theta0:.3g} rad, {ap.thetadot0:.3g} rad/s",
            "recommended arm pose [rad] / trigger [N]":
                f"{', '.join(f'{v:.4f}' for v in ap.contact_config_rad)} / "
                f"{ap.trigger_force_N:.3f}",
            "recommended margin": f"{margin_text(ap.margin)} (" + ", ".join(
                f"{k} {v:.2f}" for k, v in ap.margins.items()) + ")",
            "search": f"{ap.method}; {ap.evaluations} runs",
        })
    return rows


def _envelope_csv(env) -> str:
    keys = ("xdot0", "theta0", "thetadot0", "feasible", "margin",
            "rotor_thrust_demand_max_N", "rotor_thrust_demand_min_N", "slip_distance_m",
            "min_body_clearance_m", "final_normal_force_N")
    lines = [",".join((*keys, "first_cause"))]
    for p in env.points:
        lines.append(",".join([f"{float(getattr(p, k)):.9g}" for k in keys]
                              + [p.first_cause or ""]))
    return "\n".join(lines) + "\n"
