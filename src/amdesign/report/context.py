"""What the report's sections share: the assessment, the folder, what the user changed.

A section is a function ``section(ctx) -> Part``: a view of the one
:class:`~amdesign.assessment.Assessment` (``ctx.a``). It reads the assessment's stages and
writes their figures and files; it never calls an analysis itself and never judges (the
findings are the assessment's verdict).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

from amdesign.assessment import Assessment
from amdesign.report.document import Finding, Section
from amdesign.report.runs import CAPTIONS, report_simulations
from amdesign.robot import Robot
from amdesign.verdict import Verdict

POSE_SECTION = "One contact pose, several models"
"""The title of the section that states the contact pose and its rule in full."""


@dataclass
class Part:
    """What one section contributes: its section(s), ``report.json`` data, files."""

    sections: list[Section] = field(default_factory=list)
    findings: list[Finding] = field(default_factory=list)
    data: dict = field(default_factory=dict)
    files: list[str] = field(default_factory=list)


@dataclass
class ReportContext:
    """The inputs of every section: the assessment, the folder, the overrides (what the
    command line changed from the design file, in the user's words) and the design file
    the user gave (None: the default design, or none for a bare URDF)."""

    a: Assessment
    folder: Path
    overrides: tuple[str, ...] = ()
    design_file: str | None = None

    def __post_init__(self) -> None:
        self.a.vehicle.urdf_file()  # the report ships the URDF: written once, here

    @property
    def pose_rule(self) -> str:
        """The contact pose's rule where a section repeats it: a searched pose's long rule
        in a few words and where it is in full (the verdict's finding and
        :data:`POSE_SECTION` state it), a given or fallback pose's own words."""
        c = self.a.contact
        if c.rule == "largest minimum servo margin":
            return (f"largest minimum servo margin in the application space; the rule in "
                    f"full under '{POSE_SECTION}'")
        return c.description

    @property
    def robot(self) -> Robot:
        """The vehicle (its URDF file written)."""
        return self.a.vehicle

    @property
    def hover_margin_N(self) -> float:
        """The vehicle's thrust margin hovering at the contact pose (N; < 0: it cannot)."""
        return self.a.hover_margin_N

    @property
    def flies(self) -> bool:
        """Whether the vehicle can hover at the contact pose."""
        return self.a.flies

    @property
    def runs(self) -> bool:
        """Whether the in-flight sections run (:attr:`.Assessment.runs_in_flight`)."""
        return self.a.runs_in_flight

    @cached_property
    def verdict(self) -> Verdict:
        """The whole report's verdict: every stage, the report's runs and the default 3-D
        scenario (when they run, :attr:`runs`), the fixes."""
        return self.a.verdict(simulations=report_simulations(self.a) if self.runs else None,
                              captions=CAPTIONS, scenario_3d=self.runs)

    @property
    def figures(self) -> Path:
        """The figures folder (created)."""
        path = self.folder / "figures"
        path.mkdir(parents=True, exist_ok=True)
        return path


def save_png(data: bytes, path: Path) -> None:
    """Write PNG bytes (the report folder is temporary until it is swapped in whole)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)
