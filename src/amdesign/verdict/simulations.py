"""The findings of the dynamic runs: the planar touch-downs and the free flight to contact,
the planar model's caveats, the 3-D runs (their causes and each servo's dynamic peak
against its peak rating) and the 3-D touch-down envelope.

Levels (the codes in :mod:`amdesign.verdict`):

- a planar run from the paper's fixed touch-down states that is infeasible: WARN (that
  approach must be gentler; ``static_force`` and the servo checks decide whether the
  vehicle holds the force);
- a 3-D run: OK when feasible; FAIL when the 3-D statics at rest rule the task out (the
  rotors or servos cannot hold the force at the contact pose) or when a 3-D scenario (from
  hover, the task's own approach) shows a cause during the run; WARN when only a
  touch-down from a fixed state shows causes during its run (that approach must be
  gentler, as for the planar runs);
- each servo's dynamic peak in a 3-D run: FAIL when the servo saturated (its demand passed
  its peak rating), WARN when the largest applied torque times the safety factor exceeds
  the peak rating without saturating, else OK;
- the 3-D envelope: WARN when no touch-down on its grid (nor the recommended approach)
  survives, else OK.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from amdesign.formatting import JointUnits, load_word
from amdesign.fullsystem.causes import (
    DESCRIPTIONS,
    ENERGY_RESIDUAL_LIMIT,
    Cause,
    causes_in_words,
    sentence,
)
from amdesign.fullsystem.planar.params import model_notes
from amdesign.fullsystem.wholebody.scenario import Scenario
from amdesign.verdict.finding import FAIL, OK, WARN, Finding
from amdesign.verdict.finding import get as _get
from amdesign.verdict.stages import effort_unit, unrated


def _cause_words(code: str, d) -> str:
    """One planar cause in words, with the run's numbers where it has them."""
    c = Cause(code)
    peak, low = _get(d, "max_thrust_demand_N"), _get(d, "min_thrust_demand_N")
    limit = _get(d, "thrust_limit_N")
    if c == Cause.THRUST_ABOVE_LIMIT and peak is not None and limit is not None:
        return f"thrust demand {peak:.1f} N above the {limit:g} N limit"
    if c == Cause.THRUST_BELOW_ZERO and low is not None:
        return f"thrust demand {low:.1f} N below zero"
    rate, rate_lim = _get(d, "max_pitch_rate_rad_per_s"), _get(d, "pitch_rate_limit_rad_per_s")
    if c == Cause.RATE_LIMIT and rate is not None and rate_lim is not None:
        return f"pitch rate {rate:.2f} rad/s above its {rate_lim:g} rad/s limit"
    final, force = _get(d, "final_contact_force_N"), _get(d, "force_N")
    if c == Cause.FORCE_NOT_REACHED and final is not None and force is not None:
        # the cause is a final force off the desired one either way: above it is no shortfall
        missed = "overshot" if final > force else "not reached"
        eq2 = _get(d, "final_force_N")  # the paper's Eq. 2 force, which its figures plot
        paper = "" if eq2 is None else f"; the paper's Eq. 2 force ends at {eq2:.2f} N"
        return (f"desired force {missed} (the tool spring's force ends at {final:.2f} N of "
                f"{force:g} N{paper})")
    return DESCRIPTIONS[c]


RUN_SUBJECTS = {"case_a_paper": "case A, paper's controller",
                "case_b_paper": "case B, paper's controller",
                "case_a_force": "case A, force feedback", "transition": "free flight"}
"""The subject of a planar run's finding, in words (a reader's table shows it), by key;
another key reads with spaces for its underscores."""


def simulation_finding(key: str, d, caption: str, fail_level: str = WARN) -> Finding:
    """A planar run (a SimulationResult, a TransitionResult or their dicts): OK when
    feasible, else ``fail_level`` naming every cause in words. Value: the peak thrust
    demand when feasible or above the limit, else the lowest demand (N); limit the thrust
    limit."""
    feasible = bool(_get(d, "feasible"))
    limit = _get(d, "thrust_limit_N")
    peak, low = _get(d, "max_thrust_demand_N"), _get(d, "min_thrust_demand_N")
    codes = [str(c) for c in (_get(d, "causes") or [])]
    words = "; ".join(_cause_words(c, d) for c in codes) or "no cause recorded"
    lowest = not feasible and Cause.THRUST_ABOVE_LIMIT not in codes and low is not None
    value = low if lowest else peak
    return Finding(OK if feasible else fail_level, "simulation",
                   RUN_SUBJECTS.get(key, key.replace("_", " ")),
                   None if value is None else float(value),
                   None if limit is None else float(limit), "N", f"fig-sim-{key}",
                   f"{caption}: feasible" if feasible else f"{caption} is infeasible: {words}")


def planar_findings(params, runs: bool = True) -> list[Finding]:
    """The planar contact model's caveats (where its numbers come from), WARN each;
    without ``runs`` (the statics alone) those the statics share."""
    return note_findings(model_notes(params, runs))


def note_findings(notes: list[str]) -> list[Finding]:
    """The contact model's caveats ``notes`` (:func:`.planar.params.model_notes` or
    :func:`.planar.params.statics_notes`), WARN each."""
    return [Finding(WARN, "contact_model", "planar model", None, None, "", "statics",
                    f"Contact model: {note}.") for note in notes]


def switch_findings(key: str, d) -> list[Finding]:
    """A free-flight run that switched mode other than once: WARN (chatter or no contact)."""
    n = _get(d, "mode_switches")
    if n is None or int(n) == 1:
        return []
    return [Finding(WARN, "transition", "mode switches", float(n), 1.0, "", f"fig-{key}",
                    f"The transition switched mode {int(n)} times (chatter or no contact).")]


def run_3d_words(res, scenario: Scenario | None = None) -> str:
    """The words naming a 3-D run: "the default 3-D scenario (...)" when ``scenario`` is
    None or the library's default phases and law (any force), another scenario with its
    phases, or the touch-down with its state."""
    if res.start == "touchdown":
        s = res.initial_state or {}
        return (f"the 3-D touch-down (θ0 {s.get('theta0', 0.0):.3g} rad, θ̇0 "
                f"{s.get('thetadot0', 0.0):.3g} rad/s, {res.duration_s:.2g} s)")
    sc = Scenario() if scenario is None else scenario
    phases = (f"hover {sc.hover_s:g} s, approach, press {sc.press_s:g} s, hold "
              f"{sc.hold_s:g} s, retract {sc.retract_s:g} s")
    if replace(sc, desired_force_N=None) == Scenario():
        return f"the default 3-D scenario ({phases})"
    return f"the 3-D scenario ({phases}, {sc.controller} law)"


FORCE_LIMITED = frozenset({"thrust_above_limit", "thrust_below_zero", "servo_torque"})
"""The static causes a smaller force removes (the statics at rest hold some force: their
largest is :attr:`Scenario3DResult.static_holdable_force_N`)."""


def _run_level(res) -> str:
    if res.feasible:
        return OK
    if Cause.NOT_RESOLVED in res.causes:  # the run says nothing; the statics at rest still do
        return FAIL if res.static_causes else WARN
    return FAIL if (res.static_causes or res.start != "touchdown") else WARN


def _unresolved(res, head: str) -> str:
    """A run the integration did not resolve, in words: that first, then what it showed,
    as no result of the design's."""
    eb = res.energy_balance
    shown = [c for c in res.run_causes if c != Cause.NOT_RESOLVED]
    statics = list(res.static_causes)
    return (f"{head}: not resolved: the integration at {res.step_s * 1000:g} ms leaves its "
            f"energy balance off by {eb['relative_residual']:.2g} of its largest term (a "
            f"resolved run: below {ENERGY_RESIDUAL_LIMIT:g}), so what it shows"
            + (f" ({causes_in_words(shown)})" if shown else "")
            + " and its numbers are not the design's"
            + (f"; the 3-D statics at rest, which need no integration, rule the task out "
               f"({causes_in_words(statics)})" if statics else "")
            + ". Its servo peaks are not judged.")


def run_3d_findings(res, safety_factor: float, run: str, joints: list[str],
                    units: JointUnits | None = None) -> list[Finding]:
    """The verdict of a 3-D run ``res`` (a Scenario3DResult) named ``run`` (words,
    :func:`run_3d_words`): its feasibility (``simulation_3d``) and, per arm joint (names
    ``joints``), its dynamic peak against the peak rating (``servo_peak_dynamic``): the
    largest applied servo torque, N·m (the plant saturates it at the peak rating); a force,
    N, at a joint ``units`` names prismatic."""
    level = _run_level(res)
    if Cause.NOT_RESOLVED in res.causes:
        head = run[0].upper() + run[1:]
        return [Finding(level, "simulation_3d", "3-D run", None, None, "", "fig-scenario3d",
                        _unresolved(res, head))]
    why = " ".join(sentence(c, res.cause_details.get(c)) for c in res.causes)
    static_only = not res.feasible and not res.run_causes
    held = res.static_holdable_force_N
    # the force the statics at rest hold bounds only their force causes (thrust, servos):
    # a wall out of reach or a force below the preload is no question of how hard to press
    by_force = bool(res.static_causes) and set(res.static_causes) <= FORCE_LIMITED
    friction = float(res.friction_coefficient) > 0.0
    tail = ""
    if static_only and by_force:
        tail = (" The run itself shows none of these"
                + (" (its pad carries only the friction the hold needs)" if friction else "")
                + ": the 3-D statics at rest"
                + (" with the task's full friction downward" if friction else "")
                + " rule the task out"
                + (f"; they hold at most {held:.2f} N." if held is not None else "."))
    elif static_only:
        tail = " The run itself shows none of these: the 3-D statics at rest rule the task out."
    head = run[0].upper() + run[1:]
    fix = (f"the 3-D statics at rest pass at force ≤ {held:.2f} N (now "
           f"{res.desired_force_N:g} N); the run was not repeated there"
           if static_only and by_force and held is not None else None)
    out = [Finding(level, "simulation_3d", "3-D run", None, None, "", "fig-scenario3d",
                   f"{head}: {'feasible.' if res.feasible else 'infeasible. ' + why}{tail} "
                   f"Final normal force {res.final_normal_force_N:.2f} N of "
                   f"{res.desired_force_N:g} N.", fix)]
    # beside the peak check's FAILs a reader needs why a joint can pass here: the run's
    # friction is what its motion needs, the check's μ F in the joint's worst direction
    own = ("; the run's own load, not the peak check's worst case (μ F in each joint's "
           "worst direction)" if friction else "")
    sat = list(getattr(res, "servo_saturation_time_s", None) or [None] * len(joints))
    for name, peak, rating, demand, t_sat in zip(
            joints, res.servo_torque_peak_Nm, res.servo_peak_rating_Nm,
            res.servo_torque_demand_peak_Nm, sat, strict=True):
        dyn = safety_factor * peak
        u = effort_unit(units, name)
        load = load_word(u)
        if not math.isfinite(rating):  # no effort rating: the plant did not limit it
            out.append(Finding(WARN, "servo_peak_dynamic", str(name), float(peak), None,
                               u, "fig-scenario3d",
                               f"{name}: dynamic peak in {run}: largest applied {load} "
                               f"{peak:.2f} {u}; {unrated(u)}"))
            continue
        if t_sat is not None:
            lv, text = FAIL, (f"saturated: it reached its peak rating {rating:.2f} {u} first "
                              f"at {t_sat:.2f} s (asked for up to {demand:.2f} {u})")
        else:
            lv = WARN if dyn > rating else OK
            text = (f"× safety factor {safety_factor:g} = {dyn:.2f} {u} "
                    f"{'>' if dyn > rating else '≤'} its peak rating {rating:.2f} {u}"
                    + (" (it did not saturate)" if dyn > rating else ""))
        out.append(Finding(lv, "servo_peak_dynamic", str(name), float(peak), float(rating),
                           u, "fig-scenario3d",
                           f"{name}: dynamic peak in {run}: largest applied {load} "
                           f"{peak:.2f} {u} {text}{own}"))
    return out


def envelope_findings(env, approach=None) -> list[Finding]:
    """The 3-D touch-down envelope (a TouchdownEnvelope) and the recommended ``approach``
    (an Approach or None): OK when a touch-down on the grid or the approach survives, else
    WARN (the states are approaches; the static and servo checks judge the task's force).
    Value: the surviving fraction."""
    survived = bool(env.feasible.any()) or (approach is not None and approach.feasible)
    unresolved = int(np.sum(env.first_cause == Cause.NOT_RESOLVED.value))
    tail = (f" ({unresolved} not resolved by the integration, no result)" if unresolved
            else "")
    if approach is not None:
        tail += ("; the recommended approach is not resolved by the integration"
                 if Cause.NOT_RESOLVED in approach.causes else
                 f"; the recommended approach {'survives' if approach.feasible else 'fails'} "
                 f"with margin {approach.margin:.3f}")
    return [Finding(OK if survived else WARN, "envelope_3d", "3-D touch-down envelope",
                    float(env.feasible_fraction), None, "", "fig-envelope3d",
                    f"3-D touch-down envelope: {100 * env.feasible_fraction:.0f} % of "
                    f"{env.feasible.size} touch-downs survived{tail}.")]


def not_run_finding(reason: str) -> Finding:
    """The full-system models were not run for the task (``reason``, one line): WARN."""
    return Finding(WARN, "fullsystem_not_run", "full-system dynamics", None, None, "", None,
                   f"The full-system models were not run for this task: {reason}.")
