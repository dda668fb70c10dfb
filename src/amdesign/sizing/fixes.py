"""What would make a failing servo check pass: the value of each deciding assumption at
which it turns OK, the largest force this build holds and the longest press per cycle.

Computed, not guessed. For a joint failing a check the break-even value of:

- the friction coefficient μ and the force F: the largest value in [0, the task's] at
  which the joint passes, found by bisection on the check itself, with the load case (its
  attitude too: tan θ = F / (Mg + μF)) recomputed for every value over the *same*
  configurations (the application space the sizing searched, or the given pose);
- the safety factor (peak check): the margin itself, peak rating / required;
- the press per cycle (heat check): the longest press the continuous rating allows.

The force this build holds is the smaller of the peak check's capacity over the
application space (the sizing's, at the task's attitude) and the heat check's at the
contact pose (bisection on F, the attitude following F). Forces N, torques N·m, times s.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from amdesign.results import dataclass_dict
from amdesign.robot import Robot
from amdesign.sizing.analysis import SizingReport, rest_torques
from amdesign.sizing.loads import (
    BatchStatics,
    gravity_vector,
    make_load_case,
    worst_torques,
)
from amdesign.sizing.rating import JointSizing, ratings, rms_torque
from amdesign.task import Task

HELD = ("with this application space and contact pose (both move with F and μ, through the "
        "body's pitch and thrusts: re-check at the value)")
"""What the force and friction break-even values and the force capacity assume, in words
(where they are shown): the configurations stay those of the task's F and μ."""

HELD_ASSUMPTIONS = ("force_N", "friction_coefficient")
"""The assumptions whose break-even values keep those configurations (:data:`HELD`)."""

CONTACT_PEAK = "contact peak"
"""The check name of the peak check at the contact pose alone (its margin and break-even
values are the pose's, not the application space's)."""

BISECTIONS = 40
"""Bisection steps (2^-40 of the range: far below what any figure prints)."""


@dataclass(frozen=True)
class BreakEven:
    """An assumption's value at which a check turns OK.

    Attributes:
        assumption: "friction_coefficient", "force_N", "safety_factor" or "press_s".
        current: the task's (or design's) value.
        value: the break-even value (the largest that passes; for the safety factor the
            largest the joint meets), or None when no value in [0, current] passes.
        unit: "", "N" or "s".
    """

    assumption: str
    current: float
    value: float | None
    unit: str

    def to_dict(self) -> dict:
        return dataclass_dict(self)


@dataclass(frozen=True)
class JointFix:
    """What would make one joint's failing check pass (``check``: "peak" over the
    configurations the sizing searched, :data:`CONTACT_PEAK` at the contact pose alone, or
    "heat")."""

    joint: str
    check: str
    break_even: list[BreakEven]

    def to_dict(self) -> dict:
        return dataclass_dict(self)


@dataclass(frozen=True)
class Fixes:
    """The computed fixes of a sizing: per failing joint and check the break-even values;
    the largest force the build holds (peak check over the application space, heat check
    at the contact pose, and the smaller), and the longest press per cycle over the joints
    (s), both with the task's other assumptions as they are."""

    joints: list[JointFix]
    capacity_peak_N: float | None
    capacity_heat_N: float | None
    capacity_N: float | None
    longest_press_s: float | None
    held: bool = True
    """Whether the F and μ values keep configurations that move with F and μ (the
    application space and the searched contact pose: :data:`HELD`); False at a given or
    fallback pose, where they are exact."""

    def for_joint(self, joint: str, check: str) -> JointFix | None:
        """The fix of ``joint``'s ``check``, if it fails."""
        return next((f for f in self.joints if f.joint == joint and f.check == check), None)

    def to_dict(self) -> dict:
        return dataclass_dict(self)


def _largest_passing(passes: Callable[[float], bool], hi: float) -> float | None:
    """The largest x in [0, hi] with ``passes(x)`` (monotone: passing below a value, failing
    above it), or None when even 0 fails."""
    if passes(hi):
        return hi
    if not passes(0.0):
        return None
    lo = 0.0
    for _ in range(BISECTIONS):
        mid = 0.5 * (lo + hi)
        if passes(mid):
            lo = mid
        else:
            hi = mid
    return lo


@dataclass(frozen=True)
class _Kinematics:
    """What the load does not change at a configuration set: the tool Jacobian J (N, 3,
    nq) m/rad and the gravity levers V (N, nq, 3) m·kg (gravity torque −V g for any g in
    body axes), computed once, so each value a bisection tries costs a few array products
    rather than a kinematics pass (for a 50-joint chain 18 ms each, ~3,300 of them)."""

    J: np.ndarray
    V: np.ndarray

    @staticmethod
    def of(engine: BatchStatics, Q: np.ndarray) -> _Kinematics:
        r = engine.kin.compute(np.asarray(Q, dtype=float), jacobian=True, statics=True,
                               levers=True)
        return _Kinematics(r.J_ee_world, r.gravity_lever)


def _torques_for(robot: Robot, task: Task, attitude: str, kin: _Kinematics,
                 engine: BatchStatics, **changes) -> np.ndarray:
    """Worst-case torques (N, nq) at ``kin``'s configurations for the task with
    ``changes`` (a force of 0 is a tiny force: the load case needs a positive one); as
    :func:`~amdesign.sizing.loads.torques`, the attitude following the force."""
    if "force_N" in changes:
        changes["force_N"] = max(float(changes["force_N"]), 1e-9)
    load = make_load_case(robot, task.replace(**changes), attitude)
    gravity = -(kin.V @ gravity_vector(engine, load))
    return worst_torques(kin.J, np.broadcast_to(load.wall_normal_body, (kin.J.shape[0], 3)),
                         load.force_N, load.friction_force_N, gravity)


def judged_peaks(sizing: SizingReport) -> list[tuple[JointSizing, str, bool]]:
    """The peak checks a verdict can fail on, as (row, check name, whether it is the contact
    pose's check beside a set): the check over the set the sizing searched, and at the
    contact pose on its own beside a set. A sizing at the contact pose or at a given
    configuration searched that pose alone: its check is the pose's, named as the contact
    one at the contact pose. (The workspace's and, at a given pose, the application
    space's checks only warn.)"""
    rows = [(j, CONTACT_PEAK if sizing.mode == "contact" else "peak", False)
            for j in sizing.joints]
    if sizing.mode == "worst_case":
        rows += [(j, CONTACT_PEAK, True) for j in sizing.contact_joints]
    return rows


def fixes(robot: Robot, task: Task, sizing: SizingReport, configs: np.ndarray,
          engine: BatchStatics) -> Fixes:
    """The fixes of ``sizing`` (of ``robot`` pressing ``task``) over ``configs`` (N, nq)
    rad, the configurations its peak check searched."""
    r = ratings(robot)
    sf = r.safety_factor
    attitude = sizing.load.attitude
    q_c = np.asarray(sizing.contact_config_rad, dtype=float)[None, :]
    at_set, at_contact = _Kinematics.of(engine, configs), _Kinematics.of(engine, q_c)
    rest = rest_torques(robot, np.asarray(sizing.duty.rest_config_rad, dtype=float), engine)
    duty = float(task.duty)
    mu0, F0 = float(task.friction_coefficient), float(task.force_N)
    out: list[JointFix] = []

    def peak_check(kin: _Kinematics) -> Callable[..., bool]:
        """The peak check of joint i over the configurations of ``kin``."""
        def passes(i: int, **ch) -> bool:
            req = np.max(_torques_for(robot, task, attitude, kin, engine, **ch)[:, i])
            return bool(r.peak_Nm[i] >= sf * req)
        return passes

    def heat_passes(i: int, **ch) -> bool:
        press = _torques_for(robot, task, attitude, at_contact, engine, **ch)[0, i]
        return bool(r.continuous_Nm[i] >= rms_torque(press, rest[i], duty))

    def task_break_evens(passes: Callable[..., bool], i: int) -> list[BreakEven]:
        """The friction coefficient's and the force's break-even values of a check."""
        return [BreakEven("friction_coefficient", mu0, _largest_passing(
                    lambda m: passes(i, friction_coefficient=m), mu0), ""),
                BreakEven("force_N", F0, _largest_passing(
                    lambda f: passes(i, force_N=f), F0), "N")]

    checks = {False: peak_check(at_set), True: peak_check(at_contact)}
    for j, check, beside in judged_peaks(sizing):
        passes = checks[beside]
        if j.ok is False:
            i = robot.joint_names.index(j.name)
            out.append(JointFix(j.name, check, task_break_evens(passes, i)
                                + [BreakEven("safety_factor", sf, j.margin, "")]))
    for h in sizing.heat:
        if h.ok is False:
            i = robot.joint_names.index(h.name)
            out.append(JointFix(h.name, "heat", task_break_evens(heat_passes, i) + [
                BreakEven("press_s", float(task.press_s), h.longest_press_s, "s")]))
    # the capacity the verdict judges: over the set searched, or at a given pose, which
    # decides (its set is then the application space, said beside it as a WARN)
    cap = sizing.capacity
    peak_cap = cap.min_over_set_N if cap.min_over_set_N is not None \
        and sizing.mode != "config" else cap.max_normal_force_N
    peak_cap = None if peak_cap is None or not math.isfinite(peak_cap) else float(peak_cap)
    heat_cap = _heat_capacity(robot, task, attitude, at_contact, rest, duty, r.continuous_Nm,
                              engine)
    caps = [c for c in (peak_cap, heat_cap) if c is not None]
    presses = [h.longest_press_s for h in sizing.heat if h.longest_press_s is not None]
    return Fixes(out, peak_cap, heat_cap, min(caps) if caps else None,
                 min(presses) if presses else None, held=sizing.mode == "worst_case")


@dataclass(frozen=True)
class LeastRating:
    """The least peak rating with which one joint rated by its URDF effort limit passes
    every servo check the sizing made, at its contact pose (the continuous rating the rule ×
    the effort, as
    :func:`~amdesign.sizing.rating.ratings` takes it): the larger of the safety factor ×
    its peak demand (the peak checks) and its RMS over the duty cycle / the rule (the heat
    check). ``value_Nm`` in N·m (N at a prismatic joint); ``check``: "peak" or "heat", the
    one that needs more."""

    joint: str
    value_Nm: float
    check: str


def least_ratings(sizing: SizingReport, rule: float) -> list[LeastRating]:
    """Per rated joint of ``sizing`` (unrated ones are not checked), the effort limit at
    which its checks turn at the sizing's contact pose (:class:`LeastRating`): the peak
    checks the verdict can fail on (over the configurations searched, and at the contact
    pose beside a set; not the WARN-only workspace and application-space ones) and the heat
    check (when the sizing made one) with continuous = ``rule`` × effort."""
    sf = float(sizing.safety_factor)
    peak: dict[str, float] = {}
    for j, _, _ in judged_peaks(sizing):
        if j.margin is not None:
            peak[j.name] = max(peak.get(j.name, 0.0), sf * abs(float(j.torque_total_Nm)))
    warm = {h.name: float(h.rms_torque_Nm) / rule for h in sizing.heat
            if rule > 0.0 and h.heat_margin is not None}
    out = []
    for name, p in peak.items():
        h = warm.get(name, -math.inf)
        out.append(LeastRating(name, max(p, h), "heat" if h > p else "peak"))
    return out


def _heat_capacity(robot: Robot, task: Task, attitude: str, at_contact: _Kinematics,
                   rest: np.ndarray, duty: float, continuous: np.ndarray,
                   engine: BatchStatics) -> float | None:
    """The largest force (N) at which every joint's RMS over the duty cycle at the contact
    pose stays within its continuous rating (up to 10 × the task's force), or None without
    continuous ratings; 0 when resting alone overheats a joint."""
    if not np.all(np.isfinite(continuous)):
        return None

    def passes(f: float) -> bool:
        press = _torques_for(robot, task, attitude, at_contact, engine, force_N=f)[0]
        return bool(np.all(continuous >= rms_torque(press, rest, duty)))

    hi = 10.0 * float(task.force_N)
    value = _largest_passing(passes, hi)
    return 0.0 if value is None else value


@dataclass(frozen=True)
class ServoFix:
    """The lightest catalogue servos that pass the sizing's checks, and the design they
    make, re-checked whole: its arm mass (kg), CoG shift (m), application area (m²), the
    FAIL findings left (none: it does the task) and the WARN findings it has (a pass with
    warnings is said to be one), with the subject of each (``warning_subjects``, e.g.
    'joint1'). ``servos`` is empty when no combination passes; ``message`` says why
    then."""

    servos: list[str]
    arm_mass_kg: float | None
    cog_shift_max_m: float | None
    application_area_m2: float | None
    remaining_fails: list[str]
    message: str
    remaining_warnings: list[str] = field(default_factory=list)
    warning_subjects: list[str] = field(default_factory=list)

    @property
    def passes(self) -> bool:
        """The re-checked design has no FAIL."""
        return bool(self.servos) and not self.remaining_fails

    def to_dict(self) -> dict:
        d = dataclass_dict(self)
        d["passes"] = self.passes
        return d
