"""`amdesign compare`: several designs on one page, figures side by side, every finding."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape

from amdesign.assessment import assess
from amdesign.assumptions import assumptions
from amdesign.cli.app import app, console, handle_errors, print_json
from amdesign.cli.options import JsonOpt, resolve_design
from amdesign.cli.progress import progress
from amdesign.cli.report_cmd import report_options
from amdesign.cli.strict import IntOption
from amdesign.cli.tables import findings, table
from amdesign.errors import AmdesignError, UsageError
from amdesign.io import safe_file_name
from amdesign.robot import robot_from_design

NOT_USED = "(servo not used)"
"""A servo figure's cell for a design without that servo."""


def _stated(assessments) -> tuple[dict[str, list[str]], set[str]]:
    """Every task field and assumption per design, in the order the first design states
    them: {what: one value per design, '(not stated)' or :data:`NOT_USED` where the design
    has none}, and which of them are a servo's estimated figures."""
    rows: dict[str, list[str]] = {}
    servo_rows: set[str] = set()
    for k, a in enumerate(assessments):
        stated = {f"task.{f}": (repr(v), None) for f, v in a.task.to_dict().items()}
        stated |= {f"assumption: {x.name}": (x.value, x.servo)
                   for x in assumptions(a.vehicle, a.task, a.overrides)}
        for what, (value, servo) in stated.items():
            if servo is not None:
                servo_rows.add(what)
            rows.setdefault(what, [None] * len(assessments))[k] = value
    for what, values in rows.items():
        blank = NOT_USED if what in servo_rows else "(not stated)"
        rows[what] = [blank if v is None else v for v in values]
    return rows, servo_rows


def differences(assessments) -> list[dict]:
    """Every task field and every assumption whose value differs between the designs, in
    the order the first design states them: {what, values (one per design, as stated)}.
    Read before any number: designs asked different things are not comparable as-is. A
    servo's estimated figure differs only where two designs use that servo with different
    figures: a servo one design uses and another does not is a design choice, listed by
    :func:`servo_estimates`."""
    rows, servo_rows = _stated(assessments)
    out = []
    for what, values in rows.items():
        used = [v for v in values if v != NOT_USED] if what in servo_rows else values
        if len(set(used)) > 1:
            out.append({"what": what, "values": values})
    return out


def servo_estimates(assessments) -> list[dict]:
    """The estimated figures of each design's own servos that differences() leaves out
    (used by one design and not another, or by all with one value): {what, values}, one
    value per design (:data:`NOT_USED` where the design has no such servo). Each design's
    numbers rest on its own."""
    rows, servo_rows = _stated(assessments)
    listed = {d["what"] for d in differences(assessments)}
    return [{"what": w, "values": v} for w, v in rows.items()
            if w in servo_rows and w not in listed]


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
    from amdesign.report.compare import build_comparison  # lazy: as above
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
    started = time.perf_counter()
    with progress(json_output, "compare", len(STEPS) * len(robots)) as bar:
        doc = write_report_folder(folder, lambda tmp: build_comparison(assessments, tmp,
                                                                       bar.stage))
    elapsed = time.perf_counter() - started
    if json_output:
        print_json({"folder": str(folder), "index": str(folder / "index.html"),
                    "build_time_s": elapsed, "differences": diffs,
                    "servo_estimates": estimates, **doc.to_dict()})
        return
    names = [r.name for r in robots]
    if diffs:
        d = table(f"The designs answer different tasks or rest on different assumptions "
                  f"({len(diffs)}): read the numbers below with these in mind",
                  ("what", *names))
        for row in diffs:
            d.add_row(escape(row["what"]), *(escape(v) for v in row["values"]))
        console.print(d)
    else:
        console.print("same task and assumptions for every design", highlight=False)
    if estimates:
        e = table(f"Servo figures that are estimates ({len(estimates)}: the catalogue's "
                  "estimates or the continuous-torque rule), of the servos each design "
                  "uses: each design's numbers rest on its own", ("what", *names))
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
