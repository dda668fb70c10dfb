"""`amdesign compare`: several designs on one page, figures side by side, every finding."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape

from amdesign.assessment import assess
from amdesign.cli.app import app, console, handle_errors, print_json
from amdesign.cli.options import JsonOpt, resolve_design
from amdesign.cli.progress import progress
from amdesign.cli.report_cmd import report_options
from amdesign.cli.strict import IntOption
from amdesign.cli.tables import findings, table
from amdesign.errors import AmdesignError, UsageError
from amdesign.io import safe_file_name
from amdesign.report.differences import (
    SAME,
    changes_title,
    design_changes,
    differences,
    differences_title,
    estimates_title,
    servo_estimates,
)
from amdesign.robot import robot_from_design


@app.command("compare")
@handle_errors
def compare_command(
    designs: Annotated[list[Path], typer.Argument(
        help="Two or more design files (TOML) to compare.", show_default=False)],
    out: Annotated[
        Path | None,
        typer.Option("-o", "--out", help="Comparison folder (default: "
                     "reports/compare-<name>-vs-<name>/)."),
    ] = None,
    samples: Annotated[
        int, IntOption("--samples", help="Joint samples of the workspace and the "
                          "application space, per design.")
    ] = 200_000,
    seed: Annotated[int, IntOption("--seed", help="Seed of every sampled set.")] = 0,
    grid: Annotated[int, IntOption("--grid", help="Feasibility-map grid size.")] = 40,
    json_output: JsonOpt = False,
) -> None:
    """Report on each design and write one page comparing them: key numbers, every
    finding, each figure side by side (index.html, report.md, report.json)."""
    # the report machinery pulls in matplotlib, jinja2 and trimesh: imported here
    from amdesign.report.build import STEPS  # lazy: matplotlib (heavy), after the checks
    from amdesign.report.compare import build_comparison, design_labels  # lazy: as above
    from amdesign.report.writer import write_report_folder  # lazy: as above

    if len(designs) < 2:
        raise UsageError(f"compare needs at least two design files, got {len(designs)}")
    if samples < 1000:
        raise AmdesignError(f"--samples {samples}: the report needs at least 1000 samples")
    if not 5 <= grid <= 200:
        raise AmdesignError(f"--grid {grid}: allowed is 5 to 200")
    robots = [robot_from_design(resolve_design(path, None)) for path in designs]
    folder = out if out is not None else Path("reports") / safe_file_name(
        "compare-" + "-vs-".join(r.name for r in robots), 128)
    options = report_options(samples, seed, grid)
    assessments = [assess(r, options=options) for r in robots]
    diffs, estimates = differences(assessments), servo_estimates(assessments)
    changes = design_changes(assessments)
    started = time.perf_counter()
    with progress(json_output, "compare", len(STEPS) * len(robots)) as bar:
        doc = write_report_folder(folder, lambda tmp: build_comparison(assessments, tmp,
                                                                       bar.stage))
    elapsed = time.perf_counter() - started
    if json_output:
        print_json({"folder": str(folder), "index": str(folder / "index.html"),
                    "build_time_s": elapsed, "design_changes": changes, "differences": diffs,
                    "servo_estimates": estimates, **doc.to_dict()})
        return
    names = design_labels([r.name for r in robots])
    if changes:
        c = table(changes_title(len(changes)), ("field", *names))
        for row in changes:
            c.add_row(escape(row["what"]), *(escape(v) for v in row["values"]))
        console.print(c)
    if diffs:
        d = table(differences_title(len(diffs)), ("what", *names))
        for row in diffs:
            d.add_row(escape(row["what"]), *(escape(v) for v in row["values"]))
        console.print(d)
    else:
        console.print(SAME, highlight=False)
    if estimates:
        e = table(estimates_title(len(estimates)), ("what", *names))
        for row in estimates:
            e.add_row(escape(row["what"].removeprefix("assumption: ")),
                      *(escape(v) for v in row["values"]))
        console.print(e)
    key = next(t for s in doc.sections for t in s.tables if t.caption == "Key numbers")
    t = table(f"{doc.title} ({elapsed:.1f} s)", key.header)
    for row in key.rows:
        t.add_row(*(escape(c) for c in row))
    console.print(t)
    console.print(findings(doc.findings), highlight=False)
    console.print(f"wrote {escape(str(folder / 'index.html'))}", highlight=False,
                  soft_wrap=True)
