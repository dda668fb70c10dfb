"""The report's optimisation section (``amdesign report --optimize``).

It runs the same :func:`amdesign.optimize.execution.run_optimize` as ``amdesign optimize``
and shows its recommendation beside this design, the checks and the front; its findings
are the verdict's (:func:`amdesign.verdict.optimization_findings`).
"""

from __future__ import annotations

from pathlib import Path

from amdesign.design import Design
from amdesign.optimize.breaks import BREAK_RULE
from amdesign.optimize.evaluation import MARGIN_WORDS
from amdesign.optimize.figures import write_all
from amdesign.optimize.result import OptimizeResult
from amdesign.optimize.rule import feasible
from amdesign.optimize.variables import LABELS, VARIABLES
from amdesign.report.context import Part
from amdesign.report.document import Figure, Section, Table, cell
from amdesign.verdict import optimization_findings


def optimization_section(result: OptimizeResult, design: Design, folder: Path) -> Part:
    """Describe an optimisation of ``design`` and write its figures and files into
    ``folder``: section, data, files (its findings are the verdict's)."""
    write_all(result, design, folder / "figures")
    names = result.space.ranged or ["l2_m", "l3_m"]
    req = result.requirements

    def row(label: str, e) -> list[str]:
        return [label, ", ".join(cell(e.values[k], 4) for k in names),
                cell(None if e.arm_mass_kg is None else e.arm_mass_kg * 1000),
                cell(None if e.cog_shift_max_m is None else e.cog_shift_max_m * 1000),
                cell(e.margin),
                cell(None if e.application_area_m2 is None else e.application_area_m2 * 1e4),
                " / ".join(e.servos or []), "yes" if feasible(e, req) else "no"]

    header = ["", ", ".join(LABELS[k] for k in names) + " [m]", "arm [g]", "CoG shift [mm]",
              "margin", "application [cm²]", "servos", "does the task"]
    picks = []
    if result.recommended is not None:
        picks.append(row("recommended", result.recommended))
    picks.append(row("this design, servos chosen", result.reference))
    picks.append(row("this design as given", result.given))
    front_rows = [row(str(i), result.evaluations[i]) for i in result.front[:15]]
    checks = [b["text"] for b in result.bounds]
    if result.local is not None:
        checks.append("local optimum: " + ("yes" if result.local.local_optimum else "no")
                      + f" ({len(result.local.neighbours)} neighbours one step away)")
    if result.robustness is not None:
        rb = result.robustness
        checks.append(f"robustness ±{rb.band * 100:g} %: worst margin {rb.worst_margin:.3f} (1 "
                      "passes) "
                      f"at {rb.worst_case}" + ("; fragile" if rb.fragile else ""))
    checks.append(result.verify_text()[0].upper() + result.verify_text()[1:] + ".")
    space = result.space
    ranges = "; ".join(
        (f"{LABELS[k]} {space.ranges[k][0]:g}..{space.ranges[k][1]:g} m" if k in space.ranges
         else f"{LABELS[k]} {space.fixed[k]:g} m fixed") + f" ({space.source_text(k)})"
        for k in VARIABLES)
    breaks = [f"Break point, {b.text}." for b in result.break_points]
    section = Section(
        id="optimization", title="Design optimisation",
        paragraphs=[
            f"{result.space.method} over {', '.join(LABELS[k] for k in names)}, each design "
            f"with the lightest servos that pass both servo checks, "
            f"{result.options.samples} samples (seed {result.options.seed}): "
            f"{result.counts_text()}; {result.wall_time_s:.1f} s on {result.workers} "
            "worker(s).",
            f"Rule: {result.options.rule}.",
            f"Ranges: {ranges}.",
            *checks,
            *breaks,
            f"Break points rule: {BREAK_RULE}.",
            "The recommended design is written as figures/best_design.toml; "
            "`amdesign report --design figures/best_design.toml` reports on it.",
        ],
        tables=[Table(f"Recommended design against this one ({MARGIN_WORDS})", header, picks),
                Table(f"Pareto front (first {len(front_rows)} of {len(result.front)})",
                      header, front_rows)],
        figures=[Figure("fig-pareto", "figures/pareto.png", result.counts_text() + "."),
                 Figure("fig-map", "figures/map.png", "Objective and feasibility over "
                        "the first two ranged variables.")],
    )
    data = {"optimization": result.to_dict()}
    files = ["figures/pareto.png", "figures/map.png", "figures/evaluations.csv"]
    if result.best is not None:
        files.append("figures/best_design.toml")
    data["optimization"]["files"] = files
    return Part([section], optimization_findings(result), data, files)
