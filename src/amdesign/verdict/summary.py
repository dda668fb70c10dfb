"""The verdict a reader meets first (does the design do its task, the blocking findings per
subject, the fixes attached), one design's line in a comparison, and the optimiser's
verdict."""

from __future__ import annotations

from dataclasses import dataclass, replace

from amdesign.formatting import counted, digits_apart, number
from amdesign.sizing.fixes import CONTACT_PEAK, HELD, HELD_ASSUMPTIONS
from amdesign.verdict.finding import FAIL, LEVELS, OK, WARN, Finding


def design_summary(design: str, items: list[Finding], where: str) -> Finding:
    """One design's findings in one line, at the level of its worst (a comparison's row):
    value the number of FAILs; ``where`` its full report."""
    counts = {lv: sum(f.level == lv for f in items) for lv in LEVELS}
    worst = min((f.level for f in items), key=LEVELS.index, default=OK)
    return Finding(worst, "comparison", design, float(counts[FAIL]), 0.0, "", "cmp-findings",
                   f"{design}: {counts[FAIL]} failing, {counts[WARN]} warnings, {counts[OK]} "
                   f"passing; its full report is {where}.")


def optimization_findings(result) -> list[Finding]:
    """The verdict on an optimisation (an OptimizeResult): WARN when no design meets every
    constraint, the recommendation is fragile or it FAILs at the re-assessment (the cap of
    re-checks reached), else OK naming the recommended design."""
    if result.best is None:
        k = len(result.rejected)
        gone = (f" ({k} that did in the search FAILed at the re-assessment and were "
                "rejected)" if k else "")
        return [Finding(WARN, "optimization", "design space", None, None, "", "fig-pareto",
                        "No design in the ranges does the task and meets every requirement"
                        + gone + ".")]
    b = result.recommended
    rb = result.robustness
    v = result.verified
    fails_there = v is not None and bool(v["fails"])
    level = WARN if (rb is not None and rb.fragile) or fails_there else OK
    tail = (f"; fragile: worst margin {rb.worst_margin:.2f} at {rb.worst_case}"
            if rb is not None and rb.fragile else "")
    if fails_there:
        tail += (f"; {len(v['fails'])} FAIL(s) at the re-assessment's {v['samples']} "
                 "samples (the cap of re-checks reached)")
    return [Finding(level, "optimization", "recommended design", None, None, "", "fig-pareto",
                    f"Recommended link lengths {b.lengths} m with servos "
                    f"{' / '.join(b.servos or [])} (arm {b.arm_mass_kg * 1000:.0f} g, "
                    f"smallest servo margin {b.margin:.2f}){tail}.")]


ASSUMPTION_WORDS = {"friction_coefficient": ("μ", ""), "force_N": ("force", " N"),
                    "safety_factor": ("safety factor", ""), "press_s": ("press", " s")}


def _break_even_text(fix, held: bool = True) -> str:
    """A joint fix's break-even values in words: the values at which it passes, then the
    assumptions no value of which (down to 0) makes it pass."""
    found, none = [], []
    for b in fix.break_even:
        word, unit = ASSUMPTION_WORDS[b.assumption]
        if b.assumption == "press_s" and (b.value is None or b.value <= 0.0):
            none.append("no press length passes (the hold between touches alone is too much)")
        elif b.value is None:
            none.append(f"no {word} in [0, {number(b.current)}{unit}] passes")
        elif b.assumption == "press_s":
            found.append(f"presses of at most {b.value:.2f} s (now {b.current:g} s)")
        else:
            d = digits_apart(b.value, b.current)  # 6.7 N against 6.7 N reads as no change
            found.append(f"{word} ≤ {b.value:.{d}g}{unit} (now {b.current:.{d}g}{unit})")
    # the F and μ values found keep the task's configurations (when they move with F, μ)
    held = held and any(b.assumption in HELD_ASSUMPTIONS and b.value is not None
                        for b in fix.break_even)
    return "; ".join((["passes at " + ", or ".join(found)] if found else []) + none
                     + ([f"F and μ values {HELD}"] if held else []))


def _servo_fix_text(sf) -> str:
    """The lightest passing servos in words (a ServoFix)."""
    if not sf.servos:
        return f"no catalogue servos pass: {sf.message}"
    n = len(sf.remaining_fails)
    rest = ("re-checked, the workspace, contact, sizing and statics pass" if sf.passes
            else f"{counted(n, 'FAIL')} remain: "
            + "; ".join(sf.remaining_fails[:2]))
    if sf.passes and sf.remaining_warnings:  # a pass with warnings is not a clean one
        w = len(sf.remaining_warnings)
        rest += (f" with {counted(w, 'warning')}, on "
                 + ", ".join(dict.fromkeys(sf.warning_subjects)))
    cog = "" if sf.cog_shift_max_m is None else f", CoG shift {sf.cog_shift_max_m * 1000:.1f} mm"
    area = ("" if sf.application_area_m2 is None
            else f", application space {sf.application_area_m2 * 1e4:.1f} cm²")
    return (f"the lightest catalogue servos that pass: {' / '.join(sf.servos)} (arm "
            f"{sf.arm_mass_kg * 1000:.0f} g{cog}{area}; {rest})")


def attach_fixes(items: list[Finding], fixes=None) -> list[Finding]:
    """Each FAIL of a servo check or of the force capacity with what would make it pass
    (the break-even values of its assumptions, the force the build holds), from ``fixes``
    (:class:`~amdesign.sizing.fixes.Fixes`)."""
    out = []
    for f in items:
        if f.level != FAIL:
            out.append(f)
            continue
        parts = []
        check = {"servo_margin": "peak", "servo_margin_contact": CONTACT_PEAK,
                 "servo_heat": "heat"}.get(f.code)
        if check is not None and fixes is not None:
            jf = fixes.for_joint(f.subject, check)
            if jf is not None:
                parts.append(_break_even_text(jf, fixes.held))
        if f.code == "force_capacity" and fixes is not None and fixes.capacity_N is not None:
            parts.append(f"this build holds {fixes.capacity_N:.2f} N (peak check "
                         f"{_n(fixes.capacity_peak_N)}, heat check {_n(fixes.capacity_heat_N)})"
                         + (f" {HELD}" if fixes.held else ""))
        out.append(replace(f, fix="; ".join(parts)) if parts else f)
    return out


def _n(v) -> str:
    return "—" if v is None else f"{v:.2f} N"


PEAK_CODES = ("servo_margin", "servo_margin_contact")
"""The peak check's findings (over the application space, at the contact pose): a joint's
block shows the first that fails, the other stays among the findings."""

PEAK_SCOPE_WORDS = {"servo_margin": "over the application space",
                    "servo_margin_contact": "at the contact pose"}
"""Where each of :data:`PEAK_CODES` checks, in words."""


@dataclass(frozen=True)
class Block:
    """The blocking findings (FAILs) about one subject (a joint, the arm, the vehicle):
    one per check."""

    subject: str
    findings: list[Finding]

    def to_dict(self) -> dict:
        return {"subject": self.subject, "findings": [f.to_dict() for f in self.findings]}


@dataclass(frozen=True)
class Verdict:
    """The verdict a reader meets first: does the design do its task, the blocking
    findings grouped per subject (one per check), every finding, the assumptions it rests
    on, the fixes computed for the FAILs and the lightest servos that pass (re-checked).

    ``does_task``: no blocking finding among the checks made; ``unchecked``: what those
    checks leave out (a command's verdict; empty for the report's, which makes them
    all), so ``does_task`` with ``unchecked`` is a pass of those checks only."""

    does_task: bool
    headline: str
    blocking: list[Block]
    findings: list[Finding]
    assumptions: list
    fixes: object | None
    servo_fix: object | None
    unchecked: tuple[str, ...] = ()

    @property
    def servo_fix_text(self) -> str | None:
        """The lightest passing servos in words, when the verdict computed them."""
        return None if self.servo_fix is None else _servo_fix_text(self.servo_fix)

    @property
    def servo_fix_label(self) -> str | None:
        """What the servo fix is called where it is shown: 'fix for all' when its re-check
        passes and no run blocks (the re-check does not repeat the runs), else 'other
        servos' (none in the catalogue passes, FAILs remain that servos do not fix, such
        as an empty application space, or a run blocks)."""
        sf = self.servo_fix
        if sf is None:
            return None
        runs = any(f.code in RUN_CODES for b in self.blocking for f in b.findings)
        return ("fix for all" if sf is not None and sf.servos and sf.passes and not runs
                else "other servos")

    def to_dict(self) -> dict:
        return {"does_task": self.does_task, "unchecked": list(self.unchecked),
                "headline": self.headline,
                "blocking": [b.to_dict() for b in self.blocking],
                "findings": [f.to_dict() for f in self.findings],
                "assumptions": [a.to_dict() for a in self.assumptions],
                "fixes": None if self.fixes is None else self.fixes.to_dict(),
                "servo_fix": None if self.servo_fix is None else self.servo_fix.to_dict(),
                "servo_fix_text": self.servo_fix_text,
                "servo_fix_label": self.servo_fix_label}


def _listed(names: tuple[str, ...]) -> str:
    """'a', 'a or b', 'a, b or c'."""
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " or " + names[-1]


RUN_CODES = frozenset({"simulation", "simulation_3d", "servo_peak_dynamic", "envelope_3d",
                       "transition", "fullsystem_not_run"})
"""The findings of the dynamic runs, which the servo fix's re-check does not repeat (it
re-assesses the workspace, contact, sizing and statics scopes)."""


def verdict(items: list[Finding], assumptions: list, fixes=None, servo_fix=None,
            unchecked: tuple[str, ...] = ()) -> Verdict:
    """The verdict of ``items`` (sorted findings): the fixes attached, the headline, the
    FAILs grouped per subject in order of appearance, one per check (the peak check's
    first failing scope). ``unchecked``: what the findings leave out (a command checks its
    own analyses: the report checks them all), named in the headline, so that a command's
    "every check passes" is not read as the design's."""
    items = attach_fixes(items, fixes)
    blocks: dict[str, list[Finding]] = {}
    again: list[Finding] = []
    for f in items:
        if f.level != FAIL:
            continue
        group = blocks.setdefault(f.subject, [])
        if f.code in PEAK_CODES and any(g.code in PEAK_CODES for g in group):
            again.append(f)  # the same peak check failing in its other scope
            continue
        group.append(f)
    ok = not blocks
    every = "every check passes" if not unchecked else "every check here passes"
    warns = sum(1 for f in items if f.level == WARN)
    # a warning is no FAIL, but "every check passes" beside warnings reads as none
    warned = "" if not warns else f" (no FAIL; {counted(warns, 'warning')} below)"
    if ok:
        headline = (f"The design does its task: every check passes{warned}." if not unchecked
                    else f"Every check of this command passes{warned}; it does not check "
                    + _listed(unchecked) + " (amdesign report checks them all).")
    else:
        n = sum(len(v) for v in blocks.values())
        headline = (f"The design does not do its task: {counted(n, 'blocking finding')} on "
                    + ", ".join(blocks) + ".")
        if again:  # the findings list every FAIL: say why they hold more than n
            k = len(again)
            where = sorted({PEAK_SCOPE_WORDS[f.code] for f in again})
            headline += (f" The {counted(k, 'other FAIL')} in the findings "
                         f"{'is' if k == 1 else 'are'} the same peak check"
                         f"{'' if k == 1 else 's'} {' and '.join(where)}.")
        if unchecked:
            headline += (" This command does not check " + _listed(unchecked)
                         + " (amdesign report checks them all).")
        if servo_fix is not None and servo_fix.passes:
            runs = [k for k, v in blocks.items() if any(f.code in RUN_CODES for f in v)]
            if runs:  # the servo fix is re-checked without the runs: say what it leaves
                headline += (" With " + " / ".join(servo_fix.servos) + " the workspace, "
                             "contact, sizing and statics checks pass; the runs that block ("
                             + ", ".join(runs) + ") were not repeated with them.")
            else:
                w = len(servo_fix.remaining_warnings)
                warned = ("" if not w else
                          f" (re-checked: no FAIL; {counted(w, 'warning')})")
                headline += (" With " + " / ".join(servo_fix.servos)
                             + f" it would: {every}{warned}.")
    unrated = list(dict.fromkeys(f.subject for f in items if f.code == "servo_unrated"))
    if unrated:  # "every check passes" must not be read as covering them
        many = len(unrated) > 1
        headline += (f" Joint{'s' if many else ''} " + _listed(tuple(f"'{n}'" for n in unrated))
                     + f" {'have' if many else 'has'} no effort rating and "
                     f"{'are' if many else 'is'} not checked.")
    return Verdict(ok, headline, [Block(k, v) for k, v in blocks.items()], items,
                   list(assumptions), fixes, servo_fix, tuple(unchecked))


