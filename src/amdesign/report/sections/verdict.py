"""The verdict section, first in the report: does the design do its task, what blocks it,
what would make each blocking finding pass, and the assumptions it rests on."""

from __future__ import annotations

from amdesign.report.context import Part, ReportContext
from amdesign.report.document import Section, Table
from amdesign.verdict import OK

LONG_OK_CODES = frozenset({"contact_pose", "servo_peak_dynamic"})
"""OK findings left out of the verdict's 'what already passes' (the contact pose's rule
and the per-joint dynamic peaks: long, and in the findings list)."""


def verdict_section(ctx: ReportContext) -> Part:
    """The headline, the blocking findings per subject with their fixes, what already
    passes, the lightest passing servos (re-checked) and the assumptions, from the
    assessment's verdict."""
    v = ctx.verdict
    rows = [[b.subject, f.message, f.fix or "—"] for b in v.blocking for f in b.findings]
    paragraphs = [v.headline]
    if v.servo_fix_text and not v.does_task:
        paragraphs.append(f"{v.servo_fix_label.capitalize()}: {v.servo_fix_text}.")
    tables = []
    if rows:
        tables.append(Table("What blocks the task, and what would make it pass",
                            ["subject", "finding", "what would make it pass (computed)"],
                            rows))
    passes = [[f.subject, f.message] for f in v.findings
              if f.level == OK and f.code not in LONG_OK_CODES]
    if passes and not v.does_task:  # what the design does well, beside what blocks it
        tables.append(Table("What already passes (every finding is in 'All findings')",
                            ["subject", "finding"], passes))
    tables.append(Table(
        "The assumptions the verdict rests on (estimates marked; where a check fails, the "
        "value at which the answer changes; for a URDF's effort limits, those that pass)",
        ["assumption", "value", "source", "answer changes at"],
        [[a.name + (" (estimate)" if a.estimate else ""), a.value, a.source,
          a.break_even or "—"] for a in v.assumptions]))
    section = Section(id="verdict", title="Verdict", paragraphs=paragraphs, tables=tables)
    return Part([section], [], {"verdict": {k: val for k, val in v.to_dict().items()
                                            if k != "findings"}}, [])
