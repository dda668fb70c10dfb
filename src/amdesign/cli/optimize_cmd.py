"""`amdesign optimize`: the lightest build that does the task, over mount, lengths and tool
(servos chosen per design); the recommendation beside this design (the file given or the
default), with its checks."""

from __future__ import annotations

import math
from typing import Annotated

import typer
from rich.console import Group
from rich.markup import escape

from amdesign.cli.app import app, console, handle_errors, print_json
from amdesign.cli.options import (
    ClearanceOpt,
    CycleOpt,
    DesignOpt,
    ForceOpt,
    JsonOpt,
    MuOpt,
    OrientationToleranceOpt,
    OutOpt,
    PressOpt,
    TaskArgs,
    ToolAxisOpt,
    WallNormalOpt,
    resolve_design,
)
from amdesign.cli.progress import progress
from amdesign.cli.strict import FloatOption, IntOption
from amdesign.cli.tables import bullets, table
from amdesign.errors import AmdesignError, UsageError
from amdesign.formatting import number
from amdesign.io import check_output_folder, write_file_set
from amdesign.numbers import parse_number
from amdesign.optimize.breaks import BREAK_RULE
from amdesign.optimize.evaluation import MARGIN_WORDS, Evaluation
from amdesign.optimize.execution import expected_total, run_optimize
from amdesign.optimize.result import OptimizeResult
from amdesign.optimize.rule import feasible
from amdesign.optimize.space import (
    DEFAULT_COG_LIMIT_M,
    DEFAULT_GENERATIONS,
    DEFAULT_GRID,
    DEFAULT_OBJECTIVE,
    DEFAULT_POPULATION,
    DEFAULT_SAMPLES,
    OBJECTIVE_KEYS,
    VERIFY_SAMPLES,
    OptimizeOptions,
    design_space,
    parse_range,
)
from amdesign.optimize.variables import FLAGS, LABELS, POSITIVE, VARIABLES

RangeOpt = Annotated[str | None, typer.Option(help="Range a,b [m].")]


def _band(text: str | None) -> tuple[float, float] | None:
    if text is None:
        return None
    parts = text.split(",")
    try:
        lo, hi = (parse_number(p) for p in parts)
    except ValueError:
        raise AmdesignError(f"--height-band '{text}': expected two heights z_lo,z_hi in "
                            "metres (body frame)") from None
    return lo, hi


def _row(label: str, e: Evaluation, ok: bool, names: list[str]) -> list[str]:
    def f(v, scale=1.0):
        return number(None if v is None else v * scale)

    return [label, "/".join(number(e.values[k] * 1000) for k in names),
            f(e.arm_mass_kg, 1000), f(e.cog_shift_max_m, 1000), f(e.margin),
            f(e.application_area_m2, 1e4), "yes" if ok else "no"]


def _table(title: str, rows: list[tuple[str, Evaluation, bool]], names: list[str]):
    """The designs' numbers in a table, their servos listed under it (80 columns)."""
    t = table(title, ("", "/".join(LABELS[k] for k in names) + " [mm]", "arm [g]",
                      "CoG [mm]", "margin", "area [cm²]", "ok"), left=("ok",))
    for label, e, ok in rows:
        t.add_row(*_row(label, e, ok, names))
    servos = bullets([f"{label}: {' / '.join(e.servos)}" for label, e, _ in rows if e.servos],
                     bullet="servos", style="dim")
    return Group(t, bullets([MARGIN_WORDS], bullet="*", style="dim"), servos)


def _checks(r: OptimizeResult) -> list[str]:
    """The recommendation's checks in words."""
    out = []
    for b in r.bounds:
        out.append("bound: " + b["text"])
    if r.recommended is not None and not r.bounds:
        out.append("bound: no ranged variable is at an end of its range")
    if r.local is not None:
        steps = ", ".join(f"{LABELS[k]} {v * 1000:g} mm" for k, v in r.local.steps_m.items())
        n = len(r.local.neighbours)
        out.append(f"local optimum: {'yes' if r.local.local_optimum else 'NO'} — {n} "
                   f"neighbour(s) one step away ({steps}) re-evaluated, "
                   f"{sum(x['better'] for x in r.local.neighbours)} better"
                   + (f" ({nr} rejected at the re-assessment: not counted)"
                      if (nr := sum(x.get('rejected', False) for x in r.local.neighbours))
                      else "")
                   + (f"; moved {r.local.moves} step(s) from the search's pick"
                      if r.local.moves else ""))
    if r.robustness is not None:
        rb = r.robustness
        out.append(f"robustness (±{rb.band * 100:g} % force, friction, servo torque): worst "
                   f"margin {rb.worst_margin:.3f} (1 passes) at {rb.worst_case}; "
                   + ("FRAGILE: a check fails inside the band" if rb.fragile else
                      "every check passes inside the band"))
    out.append(r.verify_text())
    names = r.space.ranged
    for x in r.rejected:
        out.append("rejected (FAILs at the re-assessment's samples): "
                   + "/".join(f"{x['values'][k] * 1000:g}" for k in names) + " mm: "
                   + "; ".join(x["fails"][:1]))
    return out


def _space_text(r: OptimizeResult) -> str:
    """Each variable's range or fixed value and where it came from (cli / design file /
    default)."""
    sp = r.space
    parts = []
    for k in VARIABLES:
        if k in sp.ranges:
            lo, hi = sp.ranges[k]
            parts.append(f"{LABELS[k]} {lo * 1000:g}..{hi * 1000:g} mm ({sp.source_text(k)})")
        else:
            parts.append(f"{LABELS[k]} {sp.fixed[k] * 1000:g} mm fixed ({sp.source_text(k)})")
    return "ranges: " + "; ".join(parts)


def _breaks_text(r: OptimizeResult) -> list[str]:
    """The tolerance break points, one line each, and their rule."""
    return ([f"break point, {b.text}" for b in r.break_points]
            + [f"break points rule: {BREAK_RULE}"])


def _ranges(design, texts: dict[str, str | None]) -> dict:
    return {k: None if t is None else parse_range(t, FLAGS[k], positive=k in POSITIVE)
            for k, t in texts.items()}


@app.command("optimize")
@handle_errors
def optimize_command(
    design: DesignOpt = None,
    objective: Annotated[str, typer.Option(
        "--objective", help="What to minimise: mass (arm + servos), cog (CoG shift), margin "
        "(maximise the smallest servo margin) or area (maximise); the others become "
        "constraints.")] = DEFAULT_OBJECTIVE,
    grid: Annotated[int, IntOption("--grid", help="Grid values per ranged variable (with "
                                   "three or more: the resolution of the checks).")] =
    DEFAULT_GRID,
    samples: Annotated[int, IntOption("--samples", help="Joint samples per design.")] =
    DEFAULT_SAMPLES,
    seed: Annotated[int, IntOption("--seed", help="Seed of the samples and of NSGA-II.")] = 0,
    mount_x: Annotated[str | None, typer.Option("--mount-x", help="Arm mount x range a,b [m] "
                                                "(body frame; default: fixed).")] = None,
    mount_z: Annotated[str | None, typer.Option("--mount-z", help="Arm mount z range a,b [m] "
                                                "(body frame; default: fixed).")] = None,
    l1: Annotated[str | None, typer.Option("--l1", help="l1 range a,b [m] (default: "
                                           "fixed).")] = None,
    l2: Annotated[str | None, typer.Option("--l2", help="l2 range a,b [m] (default: 0.5..1.5 "
                                           "x the design's).")] = None,
    l3: Annotated[str | None, typer.Option("--l3", help="l3 range a,b [m] (default: 0.5..1.5 "
                                           "x the design's).")] = None,
    tool: Annotated[str | None, typer.Option("--tool", help="Tool length range a,b [m] "
                                             "(default: fixed).")] = None,
    population: Annotated[int, IntOption("--population", help="NSGA-II population (three "
                                         "or more ranged variables).")] = DEFAULT_POPULATION,
    generations: Annotated[int, IntOption("--generations", help="NSGA-II generations.")] =
    DEFAULT_GENERATIONS,
    verify_samples: Annotated[int, IntOption(
        "--verify-samples", help="Samples of the recommendation's re-assessment (the "
        "report's; 0: none).")] = VERIFY_SAMPLES,
    dask: Annotated[str | None, typer.Option(
        "--dask", help="Run on a Dask cluster: a scheduler address, or 'local' for a new "
        "LocalCluster.")] = None,
    workers: Annotated[int | None, IntOption(
        "--workers", help="Processes (default: all cores; 1 = in this process).")] = None,
    cog_limit: Annotated[float, FloatOption("--cog-limit", help="Largest CoG shift [m].")] =
    DEFAULT_COG_LIMIT_M,
    height_band: Annotated[str | None, typer.Option(
        "--height-band", help="Body-frame heights z_lo,z_hi [m] the application space must "
        "cover (default: this design's less 1 cm at each end).")] = None,
    min_area: Annotated[float | None, FloatOption(
        "--min-area", help="Required application area [cm²] (default: this design's "
        "less 10 %; 0: none).")] = None,
    json_output: JsonOpt = False,
    out: OutOpt = None,
    force: ForceOpt = None,
    mu: MuOpt = None,
    wall_normal: WallNormalOpt = None,
    tool_axis: ToolAxisOpt = None,
    orientation_tolerance: OrientationToleranceOpt = None,
    clearance: ClearanceOpt = None,
    degrees: Annotated[bool, typer.Option(
        "--degrees", help="--orientation-tolerance in degrees (default: radians).")] = False,
    press_time: PressOpt = None,
    cycle_time: CycleOpt = None,
) -> None:
    """Find the lightest build that does the task (servos chosen per design) over the arm's
    mount, link lengths and tool, beside this design (--design's, or the default), with its
    checks."""
    check_output_folder(out)  # before the work: a file there is refused at the end
    base = resolve_design(design, None)
    task = TaskArgs(force, mu, wall_normal, tool_axis, orientation_tolerance,
                    clearance, press_time, cycle_time, degrees=degrees).apply(base.task)
    d = base.model_copy(update={"task": task})  # the recommended design file carries it
    if objective not in OBJECTIVE_KEYS:
        raise UsageError(f"--objective {objective}: allowed are "
                            f"{', '.join(OBJECTIVE_KEYS)}")
    space = design_space(d, grid, _ranges(d, {"mount_x_m": mount_x, "mount_z_m": mount_z,
                                              "l1_m": l1, "l2_m": l2, "l3_m": l3,
                                              "tool_m": tool}))
    for flag, v in (("--population", population), ("--generations", generations)):
        if v < 1:
            raise AmdesignError(f"{flag} {v}: must be a whole number >= 1")
    if verify_samples < 0:
        raise AmdesignError(f"--verify-samples {verify_samples}: must be >= 0 (0: none)")
    if min_area is not None and not (math.isfinite(min_area) and min_area >= 0.0):
        raise AmdesignError(f"--min-area = {min_area:g}: must be an area >= 0 cm²")
    opts = OptimizeOptions(
        task=task, samples=samples, seed=seed, objective=objective, cog_limit_m=cog_limit,
        height_band_m=_band(height_band), population=population, generations=generations,
        verify_samples=verify_samples,
        min_application_area_m2=None if min_area is None else min_area * 1e-4)
    opts.check()
    if dask is not None and not dask.strip():
        raise AmdesignError("--dask: give a scheduler address (tcp://host:port) or 'local'")
    with progress(json_output, "designs", expected_total(space, opts, d), counts=True) as bar:
        result = run_optimize(d, space, opts, workers, dask, progress=bar.done)
    doc = {"task": task.to_dict(), **result.to_dict()}
    if out is not None:
        from amdesign.optimize.figures import write_all  # lazy: matplotlib (heavy), with -o

        doc["files"] = [str(p) for p in write_file_set(out, lambda tmp: write_all(result, d,
                                                                                   tmp))]
    if json_output:
        print_json(doc)
        return
    _print(result, doc)


def _print(result: OptimizeResult, doc: dict) -> None:
    """The human summary: the rule and requirements, the pick beside this design,
    its checks, the front."""
    r, req = result, result.requirements
    names = r.space.ranged or ["l2_m", "l3_m"]
    console.print(escape(f"rule: {r.options.rule}"), highlight=False)
    band = req.height_band_m
    console.print(escape(
        f"requirements: CoG shift <= {req.cog_limit_m * 1000:g} mm ({req.sources['cog_limit_m']})"
        f"; heights {'none' if band is None else f'{band[0]:g}..{band[1]:g} m'} "
        f"({req.sources['height_band_m']}); area >= {req.min_application_area_m2 * 1e4:.1f} cm² "
        f"({req.sources['min_application_area_m2']})"
        + ("" if req.max_arm_mass_kg is None else
           f"; arm <= {req.max_arm_mass_kg * 1000:.0f} g ({req.sources['max_arm_mass_kg']})")),
        highlight=False)
    console.print(escape(_space_text(r)), highlight=False)
    rows = []
    if r.recommended is not None:
        rows.append(("recommended", r.recommended, True))
    rows.append(("this design, servos chosen", r.reference, feasible(r.reference, req)))
    rows.append(("this design as given", r.given, feasible(r.given, req)))
    console.print(_table(f"Recommended design vs this design ({doc['design']})", rows, names))
    if r.recommended is None:
        console.print("[bold red]no design does the task[/] in the ranges: nothing is "
                      "recommended; widen the ranges or relax the requirements")
        near = r.nearest
        if near is not None:
            console.print(escape("nearest: " + "/".join(f"{near.values[k] * 1000:g}"
                                                        for k in names) + " mm: "
                                 + "; ".join(doc["nearest"]["violations"][:3])),
                          highlight=False)
    else:
        console.print(bullets(_checks(r), bullet="•", style="bold"))
    console.print(bullets(_breaks_text(r), bullet="•", style="bold"))
    ref = doc["reference"]
    if ref["violations"]:
        console.print(escape("this design (servos chosen): " + "; ".join(
            ref["violations"][:3])), highlight=False)
    ev = r.evaluations
    front_rows = [(str(i), ev[i], True) for i in r.front[:12]]
    console.print(_table(
        f"Pareto front (first {len(front_rows)}): {r.counts_text()} ({r.searched} evaluated in the "
        f"search, {len(ev) - r.searched} in the checks; {r.space.method}; {r.executor}, "
        f"{r.workers} worker(s), {r.wall_time_s:.1f} s)",
        front_rows, names))
    for f in doc.get("files", []):
        console.print(f"wrote {escape(f)}", highlight=False, soft_wrap=True)
