"""The verdict at the CLI edge: print the findings, and ``--strict`` turns a FAIL into exit 1."""

from __future__ import annotations

import typer
from rich.markup import escape
from rich.padding import Padding
from rich.text import Text

from amdesign.cli.app import console
from amdesign.cli.tables import findings as findings_table
from amdesign.formatting import counted
from amdesign.verdict import FAIL, Finding, Verdict, has_fail


def print_findings(items: list[Finding], title: str = "Findings") -> None:
    """The findings, FAIL first, one line each (wrapped under themselves)."""
    if not items:
        return
    console.print(f"[bold]{title}:[/]")
    console.print(findings_table(items), highlight=False)


def _indented(markup: str, indent: int) -> None:
    """One item at ``indent`` columns, its wrapped lines under it (not at column 0)."""
    console.print(Padding(Text.from_markup(markup), (0, 0, 0, indent), expand=False),
                  highlight=False)


def print_verdict(v: Verdict) -> None:
    """The verdict as a reader meets it: the headline, the blocking findings per subject
    with what would make each pass, the assumptions it rests on, then every finding."""
    style = "green" if v.does_task else "bold red"
    console.print(f"[{style}]{escape(v.headline)}[/]", highlight=False)
    for b in v.blocking:
        _indented(f"[bold]{escape(b.subject)}[/]:", 2)
        for f in b.findings:
            _indented(f"FAIL {escape(f.message)}", 4)
            if f.fix:
                _indented(f"[cyan]fix:[/] {escape(f.fix)}", 6)
    if v.servo_fix_text and not v.does_task:
        _indented(f"[cyan]{v.servo_fix_label}:[/] {escape(v.servo_fix_text)}", 2)
    if v.assumptions:
        console.print("[bold]Assumptions the verdict rests on:[/]")
        for a in v.assumptions:
            tag = " [yellow](estimate)[/]" if a.estimate else ""
            line = f"{escape(a.name)}: {escape(a.value)}{tag} — {escape(a.short_source)}"
            if a.break_even:
                line += f" [cyan](answer changes: {escape(a.break_even)})[/]"
            _indented(line, 2)
    print_findings(v.findings)


def finish(items: list[Finding], strict: bool) -> None:
    """Exit 1 under ``--strict`` when any finding is FAIL (after the output is printed)."""
    if strict and has_fail(items):
        n = sum(1 for f in items if f.level == FAIL)
        typer.echo(f"--strict: {counted(n, 'FAIL finding')}", err=True)
        raise typer.Exit(1)
