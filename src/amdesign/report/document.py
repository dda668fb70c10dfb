"""The report as data: sections of text, tables and figures, and plain-words findings.

One :class:`ReportDocument` is rendered to HTML and to Markdown by the same
templates' data, and saved as JSON with every number shown.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from amdesign.formatting import ANGLE_DECIMALS, angle, angles  # noqa: F401 - shared
from amdesign.formatting import number as cell  # noqa: F401 - the one number formatter
from amdesign.results import jsonable
from amdesign.verdict import Finding

__all__ = ["Figure", "Finding", "ReportDocument", "Section", "Table", "angle", "angles",
           "cell"]

@dataclass(frozen=True)
class Figure:
    """A figure file next to the report: ``path`` relative to the report folder; ``plot``:
    its interactive version in the HTML (:func:`amdesign.report.plots.spec`), or None."""

    id: str
    path: str
    caption: str
    plot: dict | None = None


@dataclass(frozen=True)
class Table:
    """A small table: header cells and rows of already formatted cells."""

    caption: str
    header: list[str]
    rows: list[list[str]]

    @staticmethod
    def is_text(cell: str) -> bool:
        """Whether a cell reads as text (left-aligned), not a number (right-aligned): its
        first character is none of :data:`NUMBER_START`."""
        return cell[:1] not in NUMBER_START

    @property
    def text_columns(self) -> list[bool]:
        """Per column: whether its cells are text (every cell but the missing '—' and ''),
        so that its header is aligned as they are."""
        out = []
        for i in range(len(self.header)):
            cells = [r[i] for r in self.rows if i < len(r) and r[i] not in ("", "—")]
            out.append(bool(cells) and all(self.is_text(c) for c in cells))
        return out


NUMBER_START = "0123456789-−—.+∞"
"""The first characters of a cell that reads as a number (or a missing one, '—')."""


@dataclass(frozen=True)
class Section:
    """One section of the report."""

    id: str
    title: str
    paragraphs: list[str] = field(default_factory=list)
    tables: list[Table] = field(default_factory=list)
    figures: list[Figure] = field(default_factory=list)
    viewer: dict | None = None
    """An interactive 3-D view: ``scene`` and ``script`` (paths of its two classic
    scripts) and ``layers`` (labels), see :mod:`amdesign.report.viewer`."""


@dataclass(frozen=True)
class ReportDocument:
    """The whole report: title, sections, findings and every number behind them (``data``)."""

    title: str
    design: str
    sections: list[Section]
    findings: list[Finding]
    data: dict
    files: list[str]

    @property
    def plots(self) -> list[dict]:
        """The interactive plots' specs, in page order."""
        return [f.plot for s in self.sections for f in s.figures if f.plot is not None]

    def to_dict(self) -> dict:
        """JSON-ready: the numbers (``data``, by section: ``design`` is the design
        section's), the findings and the files written; the design's name is
        ``design_name``."""
        return {
            "title": self.title,
            "design_name": self.design,
            "findings": [jsonable(f) for f in self.findings],
            "sections": [s.id for s in self.sections],
            "files": list(self.files),
            **jsonable(self.data),
        }


_KINDS = {".json": "every number in this report", ".md": "this report as Markdown",
          ".urdf": "the robot model", ".stl": "the 3-D workspace mesh (STL)",
          ".glb": "the 3-D scene (glTF)", ".csv": "the data behind a figure (CSV)",
          ".toml": "a design file", ".pdf": "this report as PDF"}
"""What each kind of file in a report folder holds, for the list of files."""


def downloads(files: list[str]) -> list[tuple[str, str]]:
    """The report's data files (not its pictures), ``(relative path, what it holds)``,
    ``report.json`` and ``report.md`` first."""
    out = [("report.json", _KINDS[".json"]), ("report.md", _KINDS[".md"])]
    for f in files:
        suffix = f[f.rfind("."):].lower() if "." in f else ""
        if suffix in _KINDS and f not in ("report.json", "report.md"):
            out.append((f, _KINDS[suffix]))
    return out
