"""Why a simulation (or a point of a feasibility map) is infeasible: typed cause codes, the
limits that define them, and a sentence for each.

Every full-system model (the paper's planar x–θ model, the planar x–z–θ model and the
3-D whole-body simulation) names each violated limit with one of these codes, so that
the verdict (:mod:`amdesign.verdict`) and the report never parse message text. The codes
are plain strings (a ``str`` enum), stable in JSON; people read :func:`sentence`.
"""

from __future__ import annotations

import math
from enum import StrEnum


class Cause(StrEnum):
    """A reason for infeasibility (value = the JSON code)."""

    THRUST_ABOVE_LIMIT = "thrust_above_limit"
    """A thrust demand (per side, or per rotor in 3-D) above its limit."""
    THRUST_BELOW_ZERO = "thrust_below_zero"
    """A thrust demand below zero: a rotor would have to pull."""
    CONTACT_LOST = "contact_lost"
    """The tool left the wall while the contact controller was holding it."""
    SPRING_BOTTOMED = "spring_bottomed"
    """The compliant end-effector reached the end stop of its travel."""
    RATE_LIMIT = "rate_limit"
    """The pitch rate exceeded its limit."""
    SERVO_TORQUE = "servo_torque"
    """An arm joint asked for more than its servo's peak rating (the servo saturated)."""
    COLLISION = "collision"
    """A body other than the tool (the vehicle's frame, a rotor disc, an arm link) reached
    the wall (3-D: :mod:`.wholebody.collision`)."""
    ALTITUDE_LOSS = "altitude_loss"
    """The vehicle dropped below its reference height by more than the tolerance."""
    ALTITUDE_ERROR = "altitude_error"
    """The vehicle climbed above its reference height by more than the tolerance."""
    SLIP = "slip"
    """The tool slid along the wall by more than :data:`SLIP_TOLERANCE_M` while pressing."""
    WALL_UNREACHABLE = "wall_unreachable"
    """The tool cannot face the wall ahead of the propeller tips (contact pose outside the
    application space)."""
    FORCE_BELOW_PRELOAD = "force_below_preload"
    """The desired force is below the tool spring's preload, the least force of a contact."""
    NO_TOUCH = "no_touch"
    """The tool never reached the trigger force during the approach."""
    FORCE_NOT_REACHED = "force_not_reached"
    """The normal force at the end of the run is off the desired force by more than
    :data:`FORCE_TOLERANCE` (every model)."""
    DIVERGED = "diverged"
    """The state left any physical range (non-finite, or the vehicle tumbled past the
    pitch at which its rotors still hold it up)."""
    NOT_RESOLVED = "not_resolved"
    """The integration did not resolve the run: its mechanical energy does not balance to
    within :data:`ENERGY_RESIDUAL_LIMIT` of its largest term (3-D model), so its other
    numbers say nothing of the design."""


FORCE_TOLERANCE = 0.02
"""Largest relative error of the normal force at the end of a run (2 %): the force the
task asks for is the force the run must end on."""

SLIP_TOLERANCE_M = 0.01
"""Largest distance the tool may slide along the wall while pressing, m: an inspection
reading is taken at one spot; 1 cm is a quarter of the default tool's 4 cm pad, about where
a contact probe's coupling to the surface breaks."""

ENERGY_RESIDUAL_LIMIT = 0.01
"""Largest residual of a 3-D run's energy balance (Δ stored − supplied + dissipated, as a
fraction of its largest term) for a run whose numbers stand: 1 %. A resolved run closes it
to 1e-5-1e-3 (the default design's runs: 7e-6-3e-5); a step outside RK4's stability
region leaves a residual of the order of every term (0.3-1.0)."""

DIVERGED_PITCH_RAD = 1.2
"""A pitch beyond this (rad, 69°) is a tumble: the run stops and is called ``diverged``
(a multirotor in contact never leans so far; the causes found first say why)."""


DESCRIPTIONS: dict[Cause, str] = {
    Cause.THRUST_ABOVE_LIMIT: "thrust demand above the limit",
    Cause.THRUST_BELOW_ZERO: "thrust demand below zero",
    Cause.CONTACT_LOST: "contact lost",
    Cause.SPRING_BOTTOMED: "spring at its end stop",
    Cause.RATE_LIMIT: "pitch rate above its limit",
    Cause.SERVO_TORQUE: "servo torque above its peak rating",
    Cause.COLLISION: "a body other than the tool hit the wall",
    Cause.ALTITUDE_LOSS: "height dropped beyond its tolerance",
    Cause.ALTITUDE_ERROR: "height climbed beyond its tolerance",
    Cause.SLIP: "tool slid along the wall",
    Cause.WALL_UNREACHABLE: "wall out of reach ahead of the rotors",
    Cause.FORCE_BELOW_PRELOAD: "desired force below the tool preload",
    Cause.NO_TOUCH: "no touch during the approach",
    Cause.FORCE_NOT_REACHED: "desired force not reached",
    Cause.DIVERGED: "simulation diverged",
    Cause.NOT_RESOLVED: "integration not resolved (energy does not balance)",
}
"""Short text for each cause (figure legends, narrow table cells)."""

SENTENCES: dict[Cause, str] = {
    Cause.THRUST_ABOVE_LIMIT: "A rotor was asked for more thrust than it can give.",
    Cause.THRUST_BELOW_ZERO: "A rotor was asked for negative thrust: it would have to pull.",
    Cause.CONTACT_LOST: "The tool left the wall while the contact controller held it.",
    Cause.SPRING_BOTTOMED: "The tool's compliant mechanism reached the end of its travel.",
    Cause.RATE_LIMIT: "The vehicle pitched faster than its pitch-rate limit.",
    Cause.SERVO_TORQUE: "An arm servo was asked for more than its peak torque and gave way.",
    Cause.COLLISION: "A part of the vehicle other than the tool hit the wall.",
    Cause.ALTITUDE_LOSS: "The vehicle dropped further below its reference height than "
                         "the tolerance allows.",
    Cause.ALTITUDE_ERROR: "The vehicle climbed further above its reference height than "
                          "the tolerance allows.",
    Cause.SLIP: "The tool slid along the wall further than an inspection spot allows.",
    Cause.WALL_UNREACHABLE: "The tool cannot face the wall ahead of the propeller tips at "
                            "this arm pose.",
    Cause.FORCE_BELOW_PRELOAD: "The desired force is below the tool spring's preload, the "
                               "least force any contact makes.",
    Cause.NO_TOUCH: "The tool never reached the trigger force during the approach.",
    Cause.FORCE_NOT_REACHED: "The run ended off the desired force by more than the "
                             "tolerance.",
    Cause.DIVERGED: "The simulation left any physical range: the vehicle tumbled or a "
                    "number blew up.",
    Cause.NOT_RESOLVED: "The integration did not resolve this run: its energy does not "
                        "balance, so its other numbers say nothing of the design.",
}
"""One sentence for each cause, for people (the JSON keeps the code)."""

ORDER: tuple[Cause, ...] = (Cause.NOT_RESOLVED,
                            *(c for c in Cause if c != Cause.NOT_RESOLVED))
"""Priority when one cause must stand for a point (first listed wins): an unresolved run
first (what else it shows is no result), then the enum's order."""


def cause_list(flags: dict[Cause, bool]) -> list[str]:
    """The codes whose flag is true, in :data:`ORDER` (JSON-ready strings)."""
    return [str(c) for c in ORDER if flags.get(c, False)]


def causes_in_words(causes: list) -> str:
    """Cause codes in words, comma-separated (:data:`DESCRIPTIONS`)."""
    return ", ".join(DESCRIPTIONS[Cause(c)] for c in causes)


def verdict_text(feasible: bool, causes: list) -> str:
    """"feasible", or "infeasible: " and the causes in words (the JSON keeps the codes)."""
    return "feasible" if feasible else "infeasible: " + causes_in_words(causes)


def run_verdict_text(feasible: bool, causes: list, run_causes: list,
                     static_causes: list) -> str:
    """A 3-D run's verdict in words, its causes split by where they were found: in the run,
    or only in the statics at rest (which take the task's full friction downward; a run's
    hold carries only the friction it needs, so its peak demand can be inside the limit)."""
    if Cause.NOT_RESOLVED in causes:  # the run says nothing: that first, the rest as shown
        shown = [c for c in run_causes if c != Cause.NOT_RESOLVED]
        static = list(static_causes)  # the statics at rest stand, whatever the run showed
        return ("not resolved (its energy does not balance): "
                + (f"shown, not judged: {causes_in_words(shown)}" if shown else "no result")
                + (f"; in the statics at rest: {causes_in_words(static)}" if static else ""))
    parts = ["in the run: " + causes_in_words(run_causes)] if run_causes else []
    static = [c for c in static_causes if c not in run_causes]
    if static:
        parts.append("in the statics at rest: " + causes_in_words(static))
    if feasible or not parts:
        return verdict_text(feasible, causes)
    return "infeasible: " + "; ".join(parts)


def _num(v: float) -> str:
    return f"{v:.3g}" if math.isfinite(v) else str(v)


def sentence(code: str, detail: dict | None = None) -> str:
    """The sentence for a cause ``code``, with what broke the limit when ``detail`` gives
    it (a run's ``cause_details`` entry: ``time_s``, ``value``, ``limit``, ``unit``,
    ``where``): e.g. "A rotor was asked for more thrust than it can give (rotor 1: 12.2 N
    against 10.5 N, first at 0.084 s)."."""
    base = SENTENCES[Cause(code)]
    if not detail:
        return base
    parts = []
    unit = detail.get("unit", "")
    if "value" in detail and "limit" in detail:
        parts.append(f"{_num(detail['value'])} {unit} against {_num(detail['limit'])} "
                     f"{unit}".replace("  ", " ").strip())
    elif "value" in detail:
        parts.append(f"{_num(detail['value'])} {unit}".strip())
    where = detail.get("where")
    head = f"{where}: " if where and parts else (f"{where}" if where else "")
    when = f"first at {detail['time_s']:.3g} s" if "time_s" in detail else ""
    inner = head + ", ".join(parts)
    inner = f"{inner}, {when}" if inner and when else (inner or when)
    return f"{base[:-1]} ({inner})." if inner else base
