"""A comparison of designs on one page: ``amdesign compare A.toml B.toml [...]``.

Each design gets its full report in a sub-folder (the same sections, figures and files as
``amdesign report``); the comparison page puts their key numbers in one table, every
finding of every design in another, and each figure of the designs side by side; it opens
with what differs in their tasks and assumptions (:mod:`amdesign.report.differences`). The
whole folder is written at once by :func:`amdesign.report.writer.write_report_folder`.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from pathlib import Path

from amdesign.assessment import Assessment
from amdesign.formatting import number
from amdesign.report.build import build_report
from amdesign.report.differences import (
    SAME,
    changes_title,
    design_changes,
    differences,
    differences_title,
    estimates_title,
    servo_estimates,
)
from amdesign.report.document import Figure, ReportDocument, Section, Table
from amdesign.report.writer import render_html, render_markdown
from amdesign.verdict import FAIL, OK, WARN, design_summary

_ORDER = {FAIL: 0, WARN: 1, OK: 2}


def _get(d: dict, *keys, scale: float = 1.0):
    """``d[k1][k2]…`` × ``scale``, or None when any key is missing or the value is None."""
    for k in keys:
        if not isinstance(d, dict) or d.get(k) is None:
            return None
        d = d[k]
    return d * scale if isinstance(d, int | float) and not isinstance(d, bool) else d


def _sliding(data: dict) -> set[str]:
    """The prismatic joints of a report (the sizing's joint units, else the DH rows whose
    variable is d): their load is a force in N, not a torque."""
    units = _get(data, "sizing", "joint_units")
    if units:
        return {name for name, u in units.items() if u.get("effort") == "N"}
    rows = _get(data, "design", "dh", "rows") or []
    return {r.get("joint") for r in rows if r.get("variable") == "d"}


def _peak_torque(data: dict):
    """The largest torque over the revolute joints, N·m (a slide's force is no torque)."""
    joints = _get(data, "sizing", "joints") or []
    slides = _sliding(data)
    values = [j.get("torque_total_Nm") for j in joints
              if j.get("torque_total_Nm") is not None and j.get("name") not in slides]
    return max(values) if values else None


def _min_margin(data: dict):
    joints = _get(data, "sizing", "joints") or []
    values = [j.get("margin") for j in joints if j.get("margin") is not None]
    return min(values) if values else None


OVER_APPLICATION = "over the application space"
"""The words of a key number taken over the application space (none without one)."""


KEY_NUMBERS: tuple[tuple[str, Callable[[dict], object]], ...] = (
    ("arm mass [g]", lambda d: _get(d, "design", "mass_budget", "arm_kg", scale=1000)),
    ("payload margin [g]", lambda d: _get(d, "design", "mass_budget", "margin_kg", scale=1000)),
    ("reach max [m]", lambda d: _get(d, "workspace", "reach_max_m")),
    ("workspace volume [m³]", lambda d: _get(d, "workspace", "volume_m3")),
    ("application area [cm²]",
     lambda d: _get(d, "workspace", "application_space", "area_m2", scale=1e4)),
    ("CoG shift max [mm]", lambda d: _get(d, "workspace", "cog_shift_max_m", scale=1000)),
    ("peak joint torque [N·m]", _peak_torque),
    ("smallest servo margin (rating / required; passes ≥ the safety factor)", _min_margin),
    (f"force held, peak check {OVER_APPLICATION} (the verdict's) [N]",
     lambda d: _get(d, "sizing", "capacity", "min_over_set_N")),
    ("force held, peak check at the contact pose [N]",
     lambda d: _get(d, "sizing", "capacity", "max_normal_force_N")),
    ("max static force [N]", lambda d: _get(d, "statics", "max_static_force_N")),
    ("case A feasible (paper's x–θ model)",
     lambda d: _get(d, "simulation", "case_a_paper", "feasible")),
    ("case B feasible (paper's x–θ model)",
     lambda d: _get(d, "simulation", "case_b_paper", "feasible")),
)
"""The rows of the key-numbers table: label and how to read it from ``report.json``."""


def _key_cell(label: str, read: Callable[[dict], object], data: dict) -> str:
    """A key number of one design (``data`` its report.json) as the table shows it: a
    number over the application space is '— (no application space)' where that space is
    empty, not a bare '—' that reads as not computed (report.json keeps null)."""
    value = read(data)
    if (value is None and OVER_APPLICATION in label
            and _get(data, "workspace", "application_space", "area_m2") == 0):
        return f"{number(None)} (no application space)"
    return number(value)


def design_labels(names: list[str]) -> list[str]:
    """Column headings and keys for the designs: their names, each made unique with its
    folder where two designs share a name (a copied design file keeps the name)."""
    if len(set(names)) == len(names):
        return list(names)
    return [n if names.count(n) == 1 else f"{n} ({s}/)"
            for n, s in zip(names, _slugs(names), strict=True)]


def _slugs(names: list[str]) -> list[str]:
    """Folder names for the designs: the design name made file-safe, made unique."""
    out: list[str] = []
    for name in names:
        base = re.sub(r"[^A-Za-z0-9._-]+", "-", name).strip("-.") or "design"
        slug, k = base, 2
        while slug in out:
            slug, k = f"{base}-{k}", k + 1
        out.append(slug)
    return out


def _write_pages(folder: Path, doc: ReportDocument) -> None:
    """One design's pages in its sub-folder, as ``amdesign report`` writes them."""
    (folder / "index.html").write_text(render_html(doc), encoding="utf-8")
    (folder / "report.md").write_text(render_markdown(doc), encoding="utf-8")
    (folder / "report.json").write_text(json.dumps(doc.to_dict(), indent=2, allow_nan=False)
                                        + "\n", encoding="utf-8")


_OWN_NUMBERS = (re.compile(r" \((?:[-−]?\d+\.\d+, )+[-−]?\d+\.\d+\) "  # a pose, its units
                           r"(?:rad|m|\(rad; m for [^)]*\))"),
                re.compile(r", [-−]?\d+(?:\.\d+)? m³"))  # a volume
"""A design's own numbers in a figure's caption (its contact pose, its workspace volume):
the side-by-side heading leaves them out, each figure's own caption keeps them."""


def _generic(caption: str) -> str:
    """A figure's caption without its design's own numbers (:data:`_OWN_NUMBERS`): the
    heading over every design's figure (it read the first design's pose for all)."""
    for pattern in _OWN_NUMBERS:
        caption = pattern.sub("", caption)
    return caption


def _figure_sections(docs: list[ReportDocument], slugs: list[str], names: list[str]
                     ) -> list[Section]:
    """One section per figure, in the first design's order, the designs side by side
    (each captioned with its label in ``names``)."""
    order: dict[str, tuple[str, str]] = {}
    for doc in docs:
        for section in doc.sections:
            for fig in section.figures:
                order.setdefault(fig.id, (section.title, fig.caption))
    sections = []
    for fig_id, (title, caption) in order.items():
        figures = []
        for doc, slug, name in zip(docs, slugs, names, strict=True):
            for section in doc.sections:
                for fig in section.figures:
                    if fig.id == fig_id:
                        figures.append(Figure(f"{fig_id}-{slug}", f"{slug}/{fig.path}",
                                              f"{name}: {fig.caption}"))
        short = _generic(re.split(r"\. |; | at each ", caption, maxsplit=1)[0].rstrip("."))
        sections.append(Section(id=f"cmp-{fig_id}", title=f"{title}: {short}",
                                figures=figures))
    return sections


def build_comparison(assessments: list[Assessment], folder: Path,
                     progress: Callable[[str], None] | None = None) -> ReportDocument:
    """Report on each assessment in ``folder/<name>/`` and return the comparison document."""
    slugs = _slugs([a.vehicle.name for a in assessments])
    docs = []
    for a, slug in zip(assessments, slugs, strict=True):
        sub = folder / slug
        tick = (lambda step, name=a.vehicle.name: progress(f"{name}: {step}")) if progress \
            else None
        doc = build_report(a, sub, progress=tick)
        _write_pages(sub, doc)
        docs.append(doc)
    names = design_labels([d.design for d in docs])
    datas = [d.to_dict() for d in docs]
    key_rows = [[label, *(_key_cell(label, read, d) for d in datas)]
                for label, read in KEY_NUMBERS]
    finding_rows = [[name, f.level, f.message] for name, doc in zip(names, docs, strict=True)
                    for f in sorted(doc.findings, key=lambda f: _ORDER[f.level])]
    summary = [design_summary(name, doc.findings, f"{slug}/index.html")
               for doc, slug, name in zip(docs, slugs, names, strict=True)]
    diffs, estimates = differences(assessments), servo_estimates(assessments)
    changes = design_changes(assessments)
    first = [Table(changes_title(len(changes)), ["field", *names],
                   [[c["what"], *c["values"]] for c in changes])] if changes else []
    first += [Table(differences_title(len(diffs)), ["what", *names],
                    [[d["what"], *d["values"]] for d in diffs])] if diffs else []
    first += [Table(estimates_title(len(estimates)), ["what", *names],
                    [[e["what"].removeprefix("assumption: "), *e["values"]]
                     for e in estimates])] if estimates else []
    overview = Section(
        id="cmp-designs", title="The designs side by side",
        paragraphs=[f"{len(docs)} designs, each with the same analyses and options as "
                    "`amdesign report`; each design's full report is in its own folder: "
                    + ", ".join(f"{n} in {s}/" for n, s in zip(names, slugs, strict=True))
                    + "." + ("" if diffs else f" {SAME[0].upper()}{SAME[1:]}.")],
        tables=[*first, Table("Key numbers", ["quantity", *names], key_rows)],
    )
    findings = Section(id="cmp-findings", title="Every finding of every design",
                       tables=[Table("Findings", ["design", "level", "finding"],
                                     finding_rows)])
    files = [f"{slug}/{f}" for doc, slug in zip(docs, slugs, strict=True)
             for f in [*doc.files, "index.html", "report.md", "report.json"]]
    return ReportDocument(
        title=f"amdesign comparison: {' vs '.join(names)}", design=", ".join(names),
        sections=[overview, findings, *_figure_sections(docs, slugs, names)],
        findings=sorted(summary, key=lambda f: _ORDER[f.level]),
        data={"designs": [{"name": n, "folder": s, "report": d}
                          for n, s, d in zip(names, slugs, datas, strict=True)],
              "design_changes": changes, "differences": diffs,
              "servo_estimates": estimates,
              "key_numbers": {label: {n: read(d) for n, d in zip(names, datas, strict=True)}
                              for label, read in KEY_NUMBERS}},
        files=sorted(files),
    )
