"""Run every section on one Robot and assemble the report document and its files.

The sections (:mod:`amdesign.report.sections`) are functions ``ctx -> Part`` run in
:data:`SECTIONS` order; each calls the same library function the matching command calls
(``workspace``, ``size``, ``statics``, ``simulate``), so a figure in the report is the
figure that command prints for the same design and options.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from amdesign.assessment import Assessment
from amdesign.report.context import Part, ReportContext
from amdesign.report.document import ReportDocument, Section
from amdesign.report.fullsystem_section import fullsystem_part
from amdesign.report.plots import write_plot_assets
from amdesign.report.sections.contact import (
    feasibility_section,
    simulation_section,
    statics_section,
    transition_section,
)
from amdesign.report.sections.design import design_section
from amdesign.report.sections.reconcile import reconcile_part
from amdesign.report.sections.sizing import sizing_section
from amdesign.report.sections.verdict import verdict_section
from amdesign.report.sections.view3d import view3d_section
from amdesign.report.sections.workspace import cog_section, workspace_section
from amdesign.verdict import sort_findings

__all__ = ["SECTIONS", "STEPS", "STEP_SECONDS", "build_report"]

SECTIONS: tuple[tuple[str, Callable[[ReportContext], Part]], ...] = (
    ("verdict", verdict_section),
    ("design", design_section),
    ("workspace", workspace_section),
    ("workspace", cog_section),
    ("3-D view", view3d_section),
    ("servo sizing", sizing_section),
    ("statics", statics_section),
    ("contact simulation", simulation_section),
    ("transition", transition_section),
    ("feasibility map", feasibility_section),
    ("full-system dynamics", fullsystem_part),
)
"""(progress step, section function) in report order."""

STEPS = tuple(dict.fromkeys(step for step, _ in SECTIONS))
"""The progress steps, in order (one tick each)."""

STEP_SECONDS = {"design": 1.0, "workspace": 1.6, "3-D view": 0.6, "servo sizing": 1.8,
                "statics": 0.3, "contact simulation": 2.0, "transition": 0.6,
                "feasibility map": 1.4, "full-system dynamics": 3.7, "optimisation": 20.0}
"""Each step's seconds on the default design (the stage log of ``amdesign report``, 2
cores; the optimisation's at ``--optimize-grid 8``): the progress bar's weights, from which
it tells the time left."""

IN_FLIGHT = ("contact simulation", "transition", "feasibility map", "full-system dynamics")
"""The steps whose sections fly the vehicle (touch-down, transition, feasibility map, 3-D
runs): not run for a vehicle that cannot hover with the arm at the contact pose, nor when
the application space is empty (no pose reaches the wall ahead of the rotors facing it:
every run would start from a touch the arm cannot make; a ``--config`` outside a non-empty
one still runs)."""


def grounded_part(a: Assessment, margin_N: float) -> Part:
    """What the report says instead of the in-flight sections when the vehicle cannot
    hover with the arm at the contact pose (``margin_N`` < 0,
    :func:`amdesign.equilibrium.hover_margin_N`)."""
    text = (f"Not run: {a.not_flown()}. The touch-down cases, the transition "
            "from free flight, the feasibility map and the full-system runs all start from "
            "flight, so they do not apply; a lighter arm, a pose nearer the body or a vehicle "
            "with more thrust would.")
    section = Section(id="dynamics", title="Contact dynamics (not run)", paragraphs=[text])
    return Part([section], [], {"dynamics": {"run": False, "reason": "cannot hover",
                                             "hover_margin_N": margin_N}})


def untouched_part(a: Assessment) -> Part:
    """What the report says instead of the in-flight sections when no pose is in the
    application space (:func:`amdesign.workspace.summary.empty_reason` says why)."""
    text = (f"Not run: {a.not_flown()}. The touch-down cases, the "
            "transition from free "
            "flight, the feasibility map and the full-system runs all start from that "
            "touch, so they do not apply; the workspace section says what would give an "
            "application space.")
    section = Section(id="dynamics", title="Contact dynamics (not run)", paragraphs=[text])
    return Part([section], [], {"dynamics": {"run": False,
                                             "reason": "no application space"}})


def build_report(
    a: Assessment,
    folder: Path,
    overrides: tuple[str, ...] = (),
    progress: Callable[[str], None] | None = None,
    extra_sections: Callable[[Path], Part] | None = None,
    design_file: str | None = None,
) -> ReportDocument:
    """Run the sections on assessment ``a``, write figures into ``folder``, return the
    document. ``overrides``: what the command line changed, in the user's words.
    ``extra_sections(folder)`` may add a part (e.g. the optimisation) after the others.
    ``design_file``: the design file the user gave, for the labels.
    """
    tick = progress or (lambda step: None)
    ctx = ReportContext(a, folder, tuple(overrides), design_file)
    ctx.figures  # noqa: B018 - create the folder even when no section writes a figure
    o = a.options
    whole = Part(data={"options": {
        "samples": o.samples,
        "seed": o.seed, "sweep_grid": o.sweep_grid, "overrides": list(overrides),
    }, "task": a.task.to_dict()})
    last = None
    parts = []
    margin, flies, runs = ctx.hover_margin_N, ctx.flies, ctx.runs
    for step, section in SECTIONS:
        if step != last:
            tick(step)
            last = step
        if step in IN_FLIGHT and not runs:
            if step == IN_FLIGHT[0]:
                parts.append(grounded_part(a, margin) if not flies else untouched_part(a))
            continue
        parts.append(section(ctx))
    if extra_sections is not None:
        tick("optimisation")
        parts.append(extra_sections(folder))
    fullsystem = next((p.data["fullsystem"] for p in parts if "fullsystem" in p.data), None)
    parts.insert(1, reconcile_part(a, fullsystem, runs))  # after the verdict: one story
    for part in parts:
        whole.sections += part.sections
        whole.findings += part.findings
        whole.data.update(part.data)
        whole.files += part.files
    if any(f.plot is not None for s in whole.sections for f in s.figures):
        whole.files += write_plot_assets(folder)
    whole.data["contact_pose"] = a.contact.to_dict()
    whole.data["contact_config_rad"] = a.contact.config_rad
    verdict = ctx.verdict.findings
    ids = {s.id for s in whole.sections} | {f.id for s in whole.sections for f in s.figures}
    whole.findings = sort_findings([
        f if f.figure is None or f.figure in ids else replace(f, figure=None)
        for f in verdict + whole.findings])
    return ReportDocument(
        title=f"amdesign report: {a.vehicle.name}", design=a.vehicle.name,
        sections=whole.sections, findings=whole.findings, data=whole.data,
        files=sorted(set(whole.files)),
    )
