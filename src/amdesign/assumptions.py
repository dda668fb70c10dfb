"""The assumptions a verdict rests on, listed where the verdict is shown.

The force and where it comes from, the friction and its direction, the servo rating rule,
the safety factor, the duty cycle, and every estimated figure of the servos the sizing
uses, each with its value and, where a servo check fails, the value at which the answer
changes (from :mod:`amdesign.sizing.fixes`). Where a URDF's effort limits rate the joints,
the rating row gives, pass or fail, the effort limits with which every joint's peak and
heat checks pass: a figure taken at face value from a URDF (often a placeholder) is then
one a user can hold against the real servo's datasheet. Nothing is judged here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from amdesign.formatting import NO_LOAD_NM, number, number_up
from amdesign.results import dataclass_dict
from amdesign.robot import Robot
from amdesign.robot_source import ARM_BORROWED
from amdesign.sizing.analysis import SizingReport
from amdesign.sizing.fixes import CONTACT_PEAK, HELD, HELD_ASSUMPTIONS, Fixes, least_ratings
from amdesign.sizing.rating import Rating, ratings
from amdesign.task import Task


@dataclass(frozen=True)
class Assumption:
    """One assumption: what, its value, where it comes from, whether it is an estimate, the
    values at which failing checks would pass (or None), and the servo whose figure it is
    (None: the task's or the sizing's, shared by any design)."""

    name: str
    value: str
    source: str
    estimate: bool = False
    break_even: str | None = None
    servo: str | None = None
    limits: list[dict] | None = None
    """The figures of ``break_even`` where it gives a URDF-rated arm's effort limits: per
    joint ``joint``, ``value`` (exact, at the sizing's contact pose; N·m, or N at a slide),
    ``unit``, ``check`` ("peak" or "heat": the one that decides) and ``now`` (the URDF's);
    None elsewhere (and left out of the JSON)."""

    @property
    def short_source(self) -> str:
        """The source's first clause (the terminal's line; the report has it whole)."""
        text = self.source
        for stop in (": '", " (", "; "):
            i = text.find(stop)
            if 0 < i:
                text = text[:i]
        return text if len(text) <= 100 else text[:text.rfind(" ", 0, 99)] + " …"

    def to_dict(self) -> dict:
        d = dataclass_dict(self)
        d["short_source"] = self.short_source
        if self.limits is None:
            del d["limits"]
        return d


def _break_even(fixes: Fixes | None, assumption: str, unit: str,
                checks: frozenset[str] = frozenset({"peak", CONTACT_PEAK, "heat"})
                ) -> str | None:
    """'joint3 peak passes at 0.21; joint2 heat passes at 0.4' for one assumption over the
    ``checks`` the verdict made, or None. A joint's contact-pose value is left out where
    the set's is shown (the contact pose is in the set: the set's values bind first)."""
    if fixes is None:
        return None
    parts = []
    found = False  # a value that passes (the HELD caveat is about such values)
    peak = {jf.joint for jf in fixes.joints if jf.check == "peak" and "peak" in checks}
    for jf in fixes.joints:
        if jf.check not in checks or (jf.check == CONTACT_PEAK and jf.joint in peak):
            continue
        for b in jf.break_even:
            if b.assumption == assumption:
                # a press of 0 s or less: resting between presses alone is too much
                if b.value is None or (assumption == "press_s" and b.value <= 0.0):
                    parts.append(f"{jf.joint} {jf.check}: no value in range passes")
                else:
                    parts.append(f"{jf.joint} {jf.check} passes at {b.value:.3g}{unit}")
                    found = True
    if found and fixes.held and assumption in HELD_ASSUMPTIONS:
        parts.append(HELD)  # the values keep the configurations of the task's F and μ
    return "; ".join(parts) or None


def _effort_break_even(robot: Robot, sizing: SizingReport | None, r: Rating
                       ) -> tuple[str, list[dict]] | None:
    """Where a URDF's effort limits rate the joints, the effort limits with which the peak
    and heat checks pass ('the peak and heat checks all pass with these effort limits or
    higher: shoulder 4.12 N·m (now 5; the peak check decides); …'), so that a verdict
    resting on the URDF's figures says what the real servos must give, and their figures
    (:attr:`Assumption.limits`), from the ratings ``r`` the verdict used; None without a
    sizing.

    With every joint at or above its value the checks pass in any proportions: at the
    contact pose the sizing chose every margin is then at least 1, and the pose of the
    largest minimum margin has no smaller one. Where that rule chose the pose, less can pass
    on a joint when the pose moves, so the values are said to suffice, not to be least;
    at a given or fallback pose each is the joint's own turning point."""
    if sizing is None:
        return None
    rule = r.continuous_rule
    least = least_ratings(sizing, rule)
    if not least:
        return None
    units = robot.joint_units
    now = dict(zip(robot.joint_names, r.peak_Nm, strict=True))

    def one(x) -> str:
        decides = f"the {x.check} check decides"
        if x.value_Nm < NO_LOAD_NM:  # a joint that carries nothing: any limit passes
            return f"{x.joint}: any (no load)"
        return (f"{x.joint} {number_up(x.value_Nm)} {units.effort_of(x.joint)} (now "
                f"{number(now[x.joint])}; {decides})")

    heat = any(h.heat_margin is not None for h in sizing.heat)
    rule_text = (f"the larger of safety factor {sizing.safety_factor:g} × its peak and its "
                 f"RMS over the duty cycle / {rule:g}" if heat else
                 f"safety factor {sizing.safety_factor:g} × its peak")
    moves = "largest minimum servo margin" in sizing.contact_rule
    held = (". Together they suffice; they are not each joint's least: with limits in other "
            "proportions the contact pose (the one of largest minimum margin) can move, and "
            "less may pass on a joint, or another joint fail: re-check at your values."
            if moves else
            f". The contact pose ({sizing.contact_rule}) does not move with the limits, so "
            "each is the joint's own: below it, that joint fails.")
    text = (f"the peak{' and heat' if heat else ''} checks all pass with these effort limits "
            "or higher: " + "; ".join(one(x) for x in least)
            + f". Each is {rule_text}, rounded up{held}")
    return text, [{"joint": x.joint, "value": x.value_Nm, "unit": units.effort_of(x.joint),
                   "check": x.check, "now": float(now[x.joint])} for x in least]


def assumptions(robot: Robot, task: Task, overrides: tuple[str, ...] = (),
                fixes: Fixes | None = None, servos: bool = True, heat: bool = True,
                sizing: SizingReport | None = None) -> list[Assumption]:
    """What the verdict of ``robot`` pressing ``task`` rests on (``overrides``: what the
    command line changed, in the user's words). ``servos``: the verdict checks the servos'
    peaks (their ratings and the safety factor count); ``heat``: it makes the heat check
    (the duty cycle and the continuous ratings count). A servo's mass counts for every
    verdict (the vehicle's mass, CoG and equilibrium). ``sizing``: the sizing the verdict
    judged, for the effort limits with which a URDF-rated arm's checks pass."""
    changed = {o.split(" ", 1)[0] for o in overrides}
    d = robot.design
    where = f"the design '{d.name}' ([task])" if robot.from_design or d.robot is not None \
        else f"the design '{d.name}' ([task]), borrowed for this URDF"

    def src(flag: str, field: str) -> str:
        return (f"the command line ({next(o for o in overrides if o.startswith(flag))})"
                if flag in changed else f"{where}: {field}")

    r = ratings(robot)
    # the checks this verdict made: the sizing's (the set, the contact pose, the heat) or
    # the servos at the contact pose alone
    made = (frozenset({"peak", CONTACT_PEAK, "heat"}) if heat
            else frozenset({CONTACT_PEAK}) if servos else frozenset())

    out = [
        Assumption("force", f"{task.force_N:g} N along the wall normal "
                   f"({', '.join(f'{v:.3g}' for v in task.wall_normal)})",
                   src("--force", "force_N, the force the tool holds in contact (the "
                       "controller's reference) and the sizing load"),
                   break_even=_break_even(fixes, "force_N", " N", made)),
        Assumption("friction", f"μ = {task.friction_coefficient:.3g}: up to "
                   f"{task.friction_force_N:.3g} N in each joint's worst direction in the wall "
                   "plane (servos), downward (the vehicle's equilibrium)",
                   src("--mu", "friction_coefficient"),
                   break_even=_break_even(fixes, "friction_coefficient", "", made)),
    ]
    urdf_rated = all(s is None for s in r.servo)
    unrated = [n for n, p in zip(robot.joint_names, r.peak_Nm, strict=True)
               if not math.isfinite(p)]
    rated_by = ("peak = the URDF's effort limits; continuous = "
                f"{r.continuous_rule:g} × effort" + (
                    f" (none for {', '.join(repr(n) for n in unrated)}: effort 0 or missing, "
                    "not checked)" if unrated else "")
                if urdf_rated else
                "peak = the stall torque; continuous = the maker's continuous torque where "
                f"published, else {r.continuous_rule:g} × stall")
    # a design file with [robot] has no [arm]: its safety factor is the default design's; a
    # bare URDF's is that of the design it borrows from (--design's, or the default)
    sf_borrowed = not robot.from_design and (
        d.robot is None or ARM_BORROWED in d.robot.borrowed)
    lender = "the default design" if d.robot is not None else f"the design '{d.name}'"
    limits = _effort_break_even(robot, sizing, r) if urdf_rated and heat \
        else None
    rating_rows = [
        Assumption("servo ratings", rated_by, r.rule_source,
                   break_even=None if limits is None else limits[0],
                   limits=None if limits is None else limits[1]),
        Assumption("safety factor", f"{r.safety_factor:g} on the peak check",
                   f"borrowed from {lender}" if sf_borrowed
                   else "the design's arm.safety_factor",
                   break_even=_break_even(fixes, "safety_factor", "", made)),
    ]
    out += rating_rows if servos or heat else []
    out += [] if not heat else [
        Assumption("duty cycle", f"{task.press_s:g} s pressing of every {task.cycle_s:g} s; "
                   "between touches the arm holds "
                   + ("the contact pose" if task.rest_config_rad is None else
                      "task.rest_config_rad") + " with the body level",
                   src("--press", "press_s, cycle_s (its file says why)"),
                   break_even=_break_even(fixes, "press_s", " s", made)),
    ]
    if robot.from_design:
        seen: set[str] = set()
        for name in d.arm.servos:
            if name in seen:
                continue
            seen.add(name)
            s = d.servo_named(name)
            counted = (("stall_torque",) if servos or heat else ()) + (
                ("continuous_torque",) if heat else ()) + ("mass",)
            for fig in counted:
                if s.estimated(fig):
                    out.append(Assumption(f"{name}: {fig.replace('_', ' ')}", _figure(s, fig),
                                          s.source(fig), estimate=True, servo=name))
            if heat and s.continuous_source == "rule" and not s.estimated("continuous_torque"):
                out.append(Assumption(f"{name}: continuous torque",
                                      _figure(s, "continuous_torque"),
                                      s.source("continuous_torque"), estimate=True,
                                      servo=name))
    return out


def _figure(servo, figure: str) -> str:
    """A servo figure's value in words."""
    if figure == "stall_torque":
        return f"{servo.peak_torque_Nm:.3g} N·m at {servo.voltage_V:g} V"
    if figure == "continuous_torque":
        return f"{servo.continuous_torque_Nm:.3g} N·m"
    return f"{servo.mass_kg * 1000:.0f} g"
