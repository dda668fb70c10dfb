"""`amdesign report`: every analysis on one design, as HTML, Markdown and JSON."""

from __future__ import annotations

import functools
import gc
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape

from amdesign.assessment import AssessOptions, assess
from amdesign.cli.app import app, console, handle_errors, print_json
from amdesign.cli.options import (
    ClearanceOpt,
    ConfigOpt,
    CycleOpt,
    DegreesOpt,
    DesignOpt,
    EeFrameOpt,
    ForceOpt,
    JsonOpt,
    LengthsOpt,
    MuOpt,
    OrientationToleranceOpt,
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
from amdesign.cli.verdict_out import finish, print_findings
from amdesign.errors import AmdesignError
from amdesign.io import safe_file_name
from amdesign.optimize.execution import run_optimize
from amdesign.optimize.space import OptimizeOptions, design_space
from amdesign.report.chromium import print_pdf, require_chromium


def report_options(samples: int, seed: int, grid: int, envelope: bool = False
                   ) -> AssessOptions:
    """What a report samples: ``samples`` joint samples seeded with ``seed`` (the workspace
    and the application space), the feasibility map ``grid`` per axis, the servo selection
    on; ``envelope``: the 3-D touch-down envelope and approach search too."""
    return AssessOptions(samples=samples, seed=seed, sweep_grid=grid, select=True,
                         envelope=envelope)


@contextmanager
def few_collections() -> Iterator[None]:
    """The report imports its libraries and builds a few million short-lived objects
    (matplotlib's artists, the documents): with the youngest generation collected every
    50,000 allocations rather than 700 and, once the libraries are in, what they made
    frozen (never traversed again), the collector's share of the default report fell from
    1.1 s to under 0.3 s of CPU (measured); the settings are restored afterwards."""
    threshold = gc.get_threshold()
    gc.set_threshold(50_000, 20, 50)
    try:
        yield
    finally:
        gc.set_threshold(*threshold)
        gc.unfreeze()


def collecting_less(func):
    """Run the command under :func:`few_collections`."""
    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        with few_collections():
            return func(*args, **kwargs)

    return wrapper


def folder_name(name: str, overrides: list[str]) -> str:
    """The report folder's name: the design's name and every override, e.g.
    ``m100-rrr`` or ``m100-rrr__lengths-0.06,0.3,0.2__force-6``. The name comes from the
    input (a URDF's robot name is anything): it is made a safe folder name
    (:func:`~amdesign.io.safe_file_name`), never a path, and the whole is at most 128
    characters."""
    parts = [safe_file_name(name)]
    for o in overrides:
        flag, _, value = o.partition(" ")
        slug = "".join(c if (c.isascii() and c.isalnum() or c in ".,-") else "_" for c in value)
        parts.append(f"{flag.lstrip('-')}-{slug}")
    return safe_file_name("__".join(parts), 128, "._,-")


@app.command("report")
@handle_errors
@collecting_less
def report_command(
    design: DesignOpt = None,
    lengths: LengthsOpt = None,
    urdf: UrdfOpt = None,
    ee_frame: EeFrameOpt = None,
    out: Annotated[
        Path | None,
        typer.Option("-o", "--out", help="Report folder (default: reports/<design-name>/)."),
    ] = None,
    samples: Annotated[
        int, IntOption("--samples",
                       help="Joint samples of the workspace and the application space.")
    ] = 200_000,
    seed: Annotated[int, IntOption("--seed", help="Seed of every sampled set.")] = 0,
    grid: Annotated[int, IntOption("--grid", help="Feasibility-map grid size.")] = 40,
    optimize: Annotated[
        bool, typer.Option("--optimize", help="Add a link-length optimisation section.")
    ] = False,
    envelope: Annotated[
        bool, typer.Option("--envelope", help="Add the 3-D touch-down envelope and the "
                           "gentlest approach (about a minute of CPU on the default design; "
                           "from --grid 12).")
    ] = False,
    optimize_grid: Annotated[
        int, IntOption("--optimize-grid", help="Grid per length for --optimize.")
    ] = 8,
    pdf: Annotated[
        bool, typer.Option("--pdf", help="Also print index.html to report.pdf (needs Chromium).")
    ] = False,
    config: ConfigOpt = None,
    degrees: DegreesOpt = False,
    json_output: JsonOpt = False,
    force: ForceOpt = None,
    mu: MuOpt = None,
    wall_normal: WallNormalOpt = None,
    tool_axis: ToolAxisOpt = None,
    orientation_tolerance: OrientationToleranceOpt = None,
    clearance: ClearanceOpt = None,
    press_time: PressOpt = None,
    cycle_time: CycleOpt = None,
    servos: ServosOpt = None,
    strict: StrictOpt = False,
) -> None:
    """Write the design report: index.html, report.md, report.json, figures, URDF, mesh."""
    # lazy: matplotlib, jinja2 and trimesh (heavy), after the options are checked
    from amdesign.report.build import STEP_SECONDS, STEPS, build_report  # lazy: see above
    from amdesign.report.writer import write_report_folder  # lazy: see above

    gc.freeze()  # what the imports made lives to the end: never traversed again

    if samples < 1000:
        raise AmdesignError(f"--samples {samples}: the report needs at least 1000 samples")
    if not 5 <= grid <= 200:
        raise AmdesignError(f"--grid {grid}: allowed is 5 to 200")
    if optimize and urdf is not None:
        raise AmdesignError("--optimize varies a design's link lengths; it does not apply to "
                            "--urdf")
    if not 2 <= optimize_grid <= 40:
        raise AmdesignError(f"--optimize-grid {optimize_grid}: allowed is 2 to 40")
    pdf_step = _pdf_step() if pdf else None
    task_args = TaskArgs(force, mu, wall_normal, tool_axis, orientation_tolerance, clearance,
                         press_time, cycle_time, degrees=degrees)
    robot, task = build_vehicle_and_task(design, lengths, urdf, ee_frame, task_args, servos)
    overrides = ([f"--lengths {lengths}"] if lengths is not None else []) + task_args.describe()
    if optimize and robot.design.robot is not None:
        raise AmdesignError("--optimize varies a design's link lengths; a design with [robot] "
                            "takes its arm from the URDF")
    q = None if config is None else robot.require_within_limits(
        parse_config(config, robot, degrees), "--config")
    if q is not None:
        overrides.append(f"--config {config}" + (" --degrees" if degrees else ""))
    extra = None
    if optimize:
        from amdesign.report.sections.optimization import (  # lazy: matplotlib (heavy)
            optimization_section,
        )

        def extra(folder: Path):
            base = robot.design.model_copy(update={"task": task})
            # the recommendation is re-checked at this report's --samples (its own report
            # at the same samples then passes --strict), the search at a tenth of them
            result = run_optimize(base, design_space(base, optimize_grid), OptimizeOptions(
                task=task, samples=max(1000, samples // 10), seed=seed,
                verify_samples=samples))
            return optimization_section(result, base, folder)

    folder = out if out is not None else Path("reports") / folder_name(robot.name, overrides)
    if design is not None and folder.resolve() in Path(design).resolve().parents:
        raise AmdesignError(f"--design {design} lies inside the report folder {folder}, which "
                            "the report replaces; copy it elsewhere or give --out")
    options = replace(report_options(samples, seed, grid, envelope),
                      config_rad=None if q is None else tuple(float(v) for v in q))
    a = assess(robot, task, options, overrides=tuple(overrides))
    started = time.perf_counter()
    weights = {k: v for k, v in STEP_SECONDS.items() if k in STEPS or optimize}
    with progress(json_output, "report", len(STEPS) + (1 if optimize else 0),
                  weights=weights) as bar:
        doc = write_report_folder(
            folder, lambda tmp: build_report(a, tmp, tuple(overrides), bar.stage, extra,
                                             None if design is None else str(design)),
            pdf_step)
    elapsed = time.perf_counter() - started
    if json_output:
        print_json({"folder": str(folder), "index": str(folder / "index.html"),
                    "pdf": str(folder / "report.pdf") if pdf else None,
                    "build_time_s": elapsed, **doc.to_dict()})
    else:
        console.print(f"report for [bold]{escape(robot.name)}[/] in {elapsed:.1f} s: "
                      + escape(str(folder / "index.html"))
                      + (f" and {escape(str(folder / 'report.pdf'))}" if pdf else ""),
                      highlight=False, soft_wrap=True)
        if overrides:
            console.print(escape("overrides: " + "; ".join(overrides)), highlight=False)
        v = doc.data.get("verdict", {})
        console.print(v.get("headline", ""), highlight=False)
        if v.get("servo_fix_text") and not v.get("does_task"):
            console.print(escape(f"{v['servo_fix_label']}: {v['servo_fix_text']}"),
                          highlight=False)
        print_findings(doc.findings)
    finish(doc.findings, strict)


def _pdf_step():
    """The step that prints index.html to report.pdf inside the report's temporary folder
    (checked for Chromium before any work, so a missing browser costs nothing)."""
    chromium = require_chromium("--pdf")

    def pdf_step(tmp: Path) -> None:
        (tmp / "report.pdf").write_bytes(print_pdf(tmp / "index.html", chromium))

    return pdf_step
