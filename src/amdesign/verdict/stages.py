"""The findings of the static stages: the servo peak and heat checks, the force capacity,
the mass budget, the application space, the CoG shift and the vehicle's statics (codes in
:mod:`amdesign.verdict`)."""

from __future__ import annotations

import math

from amdesign.formatting import NO_LOAD, JointUnits, angles, decimals_apart, load_word, torque
from amdesign.formatting import margin as margin_text
from amdesign.verdict.finding import FAIL, OK, WARN, Finding
from amdesign.verdict.finding import get as _get

PAPER_COG_SHIFT_M = 0.02
"""The paper's bound on the CoG shift over the configuration space, m."""


def effort_unit(units: JointUnits | None, name) -> str:
    """The effort unit of joint ``name``: N·m, N at a prismatic joint of ``units``."""
    return "N·m" if units is None else units.effort_of(str(name))


def servo_findings(joints, code: str, where: str, sf: float, fail: str,
                   units: JointUnits | None = None) -> list[Finding]:
    """The peak check of each joint (margin against ``sf``); loads and ratings in N·m, N
    at a joint ``units`` names prismatic."""
    out = []
    for j in joints or []:
        margin = _get(j, "margin")
        if margin is None:
            continue
        name = _get(j, "name")
        ok = margin >= sf
        peak, req = _get(j, "peak_rating_Nm"), _get(j, "torque_total_Nm")
        servo = _get(j, "servo") or "effort limit"
        # as many decimals as it takes for the printed values to compare as they do
        d = decimals_apart(sf * req, peak)
        m = decimals_apart(margin, sf)
        # equal to the last printed digit: at the limit, the margin's side decides
        sign = "≈" if f"{sf * req:.{d}f}" == f"{peak:.{d}f}" else "≤" if ok else ">"
        u = effort_unit(units, name)
        msg = (f"{name}: {servo} {where}: peak {req:.{d}f} {u} × safety factor {sf:g} = "
               f"{sf * req:.{d}f} {u} {sign} its peak rating {peak:.{d}f} {u} "
               f"(margin {margin_text(margin, req, m)})")
        if margin_text(margin, req) == NO_LOAD:
            msg = (f"{name}: {servo} {where}: peak rating {peak:.2f} {u}, no load (required "
                   f"{torque(req)} {u})")  # 'no load' also past a margin of 1e6
        out.append(Finding(OK if ok else fail, code, str(name), float(margin), float(sf), "",
                           f"fig-torque_map_{name}", msg))
    return out


def unrated(unit: str = "N·m") -> str:
    """What an unrated joint's finding says (``servo_unrated``), for a joint whose effort is
    in ``unit`` (N·m: a torque; N: a prismatic joint's force)."""
    return ("no effort rating (its URDF <limit effort> is 0 or missing): not checked — the "
            "peak and heat checks and the force capacity leave it out, and the 3-D runs let "
            f"it give any {load_word(unit)}")


def unrated_findings(joints, units: JointUnits | None = None) -> list[Finding]:
    """A WARN per joint without a peak rating (a URDF joint whose effort limit is 0 or
    missing: :func:`amdesign.sizing.rating.ratings` gives it NaN), so that a verdict that
    passes without checking it says so; ``units`` names the prismatic joints."""
    return [Finding(WARN, "servo_unrated", str(_get(j, "name")), None, None, "", None,
                    f"{_get(j, 'name')}: "
                    + unrated(effort_unit(units, _get(j, "name"))))
            for j in joints or [] if _get(j, "peak_rating_Nm") is None]


def _heat(heat, duty, units: JointUnits | None = None) -> list[Finding]:
    """The heat check of each joint: continuous rating / RMS over the duty cycle, FAIL < 1
    (N·m; N at a joint ``units`` names prismatic)."""
    if not heat:  # no heat check (no duty cycle given): nothing to judge
        return []
    out = []
    press_s, cycle_s = float(_get(duty, "press_s")), float(_get(duty, "cycle_s"))
    for h in heat or []:
        margin = _get(h, "heat_margin")
        if margin is None:
            continue
        name, servo = _get(h, "name"), _get(h, "servo") or "effort limit"
        ok = margin >= 1.0
        cont, rms = _get(h, "continuous_rating_Nm"), _get(h, "rms_torque_Nm")
        src = ("the maker's" if _get(h, "continuous_source") == "maker"
               else "the rule × stall" if _get(h, "servo") else "the rule × effort limit")
        press = _get(h, "longest_press_s")
        # as many decimals as it takes for the allowed press to compare with the task's
        # as it does (a FAIL at 4.97 s of 5 s is not 'up to 5.0 s')
        p = decimals_apart(press, press_s, 1)
        allows = (f"it allows presses of up to {press:.{p}f} s per cycle" if press > 0.0 else
                  "no press length passes: the hold between touches alone is above its "
                  "continuous rating")
        d = decimals_apart(rms, cont)
        u = effort_unit(units, name)
        msg = (f"{name}: {servo} heat over the duty cycle ({press_s:g} s pressing of every "
               f"{cycle_s:g} s): RMS {rms:.{d}f} {u} {'≤' if ok else '>'} its continuous "
               f"rating {cont:.{d}f} {u} ({src}); {allows}")
        out.append(Finding(OK if ok else FAIL, "servo_heat", str(name), float(margin), 1.0,
                           "", f"fig-torque_map_{name}", msg))
    return out


def beyond_tool(value_N: float | None, tool_limit_N: float | None) -> str:
    """'; the tool's spring holds at most 9.50 N before its end stop' when a finite force
    held (N) is above what the tool itself holds (N; None: not known), else ''."""
    if value_N is None or tool_limit_N is None or not math.isfinite(value_N) \
            or not value_N > tool_limit_N:
        return ""
    d = decimals_apart(value_N, tool_limit_N)
    return f"; the tool's spring holds at most {tool_limit_N:.{d}f} N before its end stop"


def sizing_findings(sz, tool_limit_N: float | None = None,
                    units: JointUnits | None = None) -> list[Finding]:
    """The sizing's findings: each servo check, heat, force capacity, mass budget and
    selection (``units``: the arm's joint units; None: every joint revolute)."""
    sf = float(_get(sz, "safety_factor"))
    a = _get(sz, "application_space")
    empty = []
    if a is not None and int(_get(a, "size")) == 0:
        empty = [Finding(FAIL, "application_space", "workspace", 0.0, 0.0, "m^2",
                         "fig-workspace", "the application space is empty: no configuration "
                         "presses the wall square, ahead of the rotors, within the thrust "
                         "limits; sized at the contact pose's fallback only")]
    where_joints = {"worst_case": "over the application space",
                    "contact": "at the contact pose"}.get(_get(sz, "mode"),
                                                          "at the given configuration")
    code = "servo_margin_contact" if _get(sz, "mode") == "contact" else "servo_margin"
    out = unrated_findings(_get(sz, "joints"), units)
    out += servo_findings(_get(sz, "joints"), code, where_joints, sf, FAIL, units)
    if _get(sz, "mode") == "worst_case":
        out += servo_findings(_get(sz, "contact_joints"), "servo_margin_contact",
                              "at the contact pose", sf, FAIL, units)
    # a given pose decides; the application space's worst case (the default pose's check)
    # is said beside it, not dropped
    out += [f for f in servo_findings(_get(sz, "application_joints"),
                                      "servo_margin_application",
                                      "over the application space (the given contact pose "
                                      "decides the verdict)", sf, WARN, units)
            if f.level != OK]
    out += [f for f in servo_findings(_get(sz, "workspace_joints"), "servo_margin_workspace",
                                      "over the whole workspace", sf, WARN, units)
            if f.level != OK]
    out += _heat(_get(sz, "heat"), _get(sz, "duty"), units)
    out = empty + out
    cap, load = _get(sz, "capacity"), _get(sz, "load")
    if cap is None:
        return out
    fn = float(_get(load, "force_N"))
    value = _get(cap, "min_over_set_N")
    where = "over the application space"
    if value is None or _get(sz, "mode") == "config":  # a given pose decides, as above
        value, where = _get(cap, "max_normal_force_N"), "at the configuration"
    if value is not None:
        value = float(value)
        ok = value >= fn
        joint = (_get(cap, "limiting_joint") if where == "at the configuration" else
                 _get(cap, "min_limiting_joint") or _get(cap, "limiting_joint"))
        out.append(Finding(OK if ok else FAIL, "force_capacity", "arm", value, fn, "N", "sizing",
                           f"within the peak check the servos hold at least {value:.2f} N "
                           f"{where} ({'≥' if ok else '<'} the task's {fn:g} N; limited by "
                           f"{joint}{beyond_tool(value, tool_limit_N)})"))
    budget = _get(sz, "mass_budget")
    if budget is None:
        return out
    arm, limit = float(_get(budget, "arm_kg")), float(_get(budget, "payload_limit_kg"))
    out.append(Finding(OK if arm <= limit else FAIL, "mass_budget", "arm", arm, limit, "kg",
                       "design", f"arm mass {arm:.3f} kg {'within' if arm <= limit else 'above'}"
                       f" the payload limit {limit:.3f} kg"))
    sel = _get(sz, "selection")
    if sel is not None and not _get(sel, "feasible"):
        out.append(Finding(WARN, "servo_selection", "catalogue", None, None, "", "sizing",
                           f"servo selection: {_get(sel, 'message')}"))
    return out


def workspace_findings(ws) -> list[Finding]:
    a = _get(ws, "application_space")
    area = float(_get(a, "area_m2"))
    out = [Finding(OK if area > 0 else FAIL, "application_space", "workspace", area, 0.0, "m^2",
                   "fig-workspace",
                   f"application space at the contact equilibrium (body pitch "
                   f"{_get(a, 'body_pitch_rad', 0.0):.3f} rad): {area * 1e4:.1f} cm² in X-Z"
                   if area > 0 else "the application space is empty: "
                   + (_get(a, "empty_reason") or "the tool cannot press the wall ahead of the "
                      "rotors with the desired orientation"))]
    cog = _get(ws, "cog_shift_max_m")
    if cog is not None:
        ok = cog <= PAPER_COG_SHIFT_M
        out.append(Finding(OK if ok else WARN, "cog_shift", "vehicle", float(cog),
                           PAPER_COG_SHIFT_M, "m", "fig-cog",
                           f"CoG shift at most {cog * 1000:.1f} mm ("
                           f"{'within' if ok else 'above'} the paper's 20 mm)"))
    return out


def statics_findings(st, force_N: float, tool_limit_N: float | None = None
                     ) -> list[Finding]:
    fmax = _get(st, "max_static_force_N")
    value = None if fmax is None else float(fmax)
    ok = value is not None and value >= force_N
    lim = _get(st, "limiting")
    return [Finding(OK if ok else FAIL, "static_force", "vehicle", value, float(force_N), "N",
                    "fig-statics",
                    (f"the vehicle holds up to {value:.2f} N statically before {lim}"
                     if lim in ("T1 > T_max", "T2 > T_max", "T1 < 0", "T2 < 0") else
                     f"the vehicle holds at least {value:.2f} N statically (no thrust limit "
                     "reached in the statics sweep)")
                    + f" ({'≥' if ok else '<'} the task's {force_N:g} N"
                    f"{beyond_tool(value, tool_limit_N)})" if value is not None
                    else "the vehicle cannot hold even zero contact force within its thrust "
                    "limits")]




def contact_finding(contact, units: JointUnits | None = None) -> Finding:
    """The contact pose (a ContactPose or its dict) in the application space: OK, else
    FAIL (rad; m at a joint ``units`` names prismatic)."""
    inside = bool(_get(contact, "in_application_space"))
    q = _get(contact, "config_rad")
    return Finding(OK if inside else FAIL, "contact_pose", "contact pose", None, None,
                   "rad" if units is None else units.values, "fig-side-view",
                   f"contact pose {angles(q, units=units)} "
                   f"({_get(contact, 'description')}) is "
                   f"{'inside' if inside else 'OUTSIDE'} the application space")
