"""What each joint can deliver and the two servo checks, as motors are sized.

- **Peak**: the worst required torque (the load's worst case over a configuration set)
  times the safety factor must not exceed the servo's peak rating (its stall torque; a
  URDF's effort limit). ``margin`` = peak rating / required (no safety factor): the joint
  passes when it is at least the safety factor.
- **Heat**: the RMS torque over the task's duty cycle (the press at the contact pose for
  ``press_s``, the rest of the cycle holding the rest pose, body level, gravity only) must
  not exceed the continuous rating (the maker's continuous torque, else the rule ×
  stall). ``heat_margin`` = continuous / RMS: the joint passes when it is at least 1; the
  longest press per cycle the joint allows is solved from the same balance.

Torques in N·m, times in s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from amdesign.errors import ConfigurationError
from amdesign.results import dataclass_dict
from amdesign.robot import Robot
from amdesign.sizing.loads import (
    BatchStatics,
    LoadCase,
    TorqueSet,
    torques,
)


@dataclass(frozen=True)
class Rating:
    """What each joint can deliver.

    Attributes:
        servo: servo names (None for a URDF joint).
        peak_Nm: peak ratings (stall torque; URDF effort limit), N·m (NaN: unknown).
        continuous_Nm: continuous ratings, N·m (NaN: unknown).
        continuous_source: per joint "maker" or "rule".
        safety_factor: the peak check's factor; continuous_rule: the rule used, and
            rule_source: where it comes from.
        source: the ratings in words.
    """

    servo: tuple[str | None, ...]
    peak_Nm: np.ndarray
    continuous_Nm: np.ndarray
    continuous_source: tuple[str, ...]
    safety_factor: float
    continuous_rule: float
    rule_source: str
    source: str

    @property
    def torque_Nm(self) -> np.ndarray:
        """The peak ratings, N·m (what the peak check and the force capacity divide by)."""
        return self.peak_Nm


def ratings(robot: Robot) -> Rating:
    """The design's servos (peak and continuous ratings from its catalogue; for a bare URDF
    with servos fitted, :attr:`.Robot.fitted_servos`, those), or the URDF effort limits as
    the peak ratings with the continuous rule of the design's task."""
    d = robot.design
    sf = float(d.arm.safety_factor)
    rule, rule_source = d.continuous_rule
    short = rule_source.split(" (")[0]
    if robot.from_design or robot.fitted_servos is not None:
        names = tuple(d.arm.servos if robot.fitted_servos is None else robot.fitted_servos)
        servos = [d.servo_named(s) for s in names]
        return Rating(servo=names, peak_Nm=np.array([s.peak_torque_Nm for s in servos]),
                      continuous_Nm=np.array([s.continuous_torque_Nm for s in servos]),
                      continuous_source=tuple(s.continuous_source for s in servos),
                      safety_factor=sf, continuous_rule=rule, rule_source=rule_source,
                      source="peak: the servo's stall torque; continuous: the maker's "
                      f"continuous torque where published, else {rule:g} × stall ({short})")
    eff = np.array(robot.effort_limit_Nm, dtype=float)
    eff = np.where(np.isfinite(eff) & (eff > 0.0), eff, np.nan)
    return Rating(servo=(None,) * robot.nq, peak_Nm=eff, continuous_Nm=rule * eff,
                  continuous_source=("rule",) * robot.nq, safety_factor=sf,
                  continuous_rule=rule, rule_source=rule_source,
                  source=f"peak: the URDF's effort limits; continuous: {rule:g} × effort "
                  f"({short})")


GRAVITY_SHARE = ("gravity ± = total − contact, what gravity adds to (−: takes from) the "
                 "contact's torque (JSON torque_gravity_share_Nm; torque_gravity_Nm is g(q) "
                 "itself); total = |g + F_n Jᵀn| + F_f‖(I − nnᵀ)J‖")
"""How the tables split a joint's required torque (a signed g(q) beside a contact magnitude
would not add up: gravity relieves the contact on some joints)."""


@dataclass(frozen=True)
class JointSizing:
    """One joint's torques and its peak check (N·m; margin = peak rating / required):
    ``torque_contact_Nm`` |F_n Jᵀn| + F_f‖(I − nnᵀ)J‖, ``torque_gravity_Nm`` g(q) signed,
    ``torque_total_Nm`` the exact worst case |g + F_n Jᵀn| + F_f‖(I − nnᵀ)J‖; the JSON
    also carries ``torque_gravity_share_Nm``, the tables' 'gravity ±'."""

    name: str
    torque_contact_Nm: float
    torque_gravity_Nm: float
    torque_total_Nm: float
    servo: str | None
    peak_rating_Nm: float | None
    margin: float | None
    ok: bool | None
    config_rad: list[float]

    @property
    def torque_gravity_share_Nm(self) -> float:
        """What gravity adds to the contact's torque (negative: it relieves it), N·m: total
        − contact, the tables' 'gravity ±' (:data:`GRAVITY_SHARE`)."""
        return self.torque_total_Nm - self.torque_contact_Nm

    def to_dict(self) -> dict:
        return {**dataclass_dict(self), "torque_gravity_share_Nm": self.torque_gravity_share_Nm}


def check_joints(robot: Robot, rating: Rating, q_rows: np.ndarray, contact: np.ndarray,
                 gravity: np.ndarray, total: np.ndarray) -> list[JointSizing]:
    """Per joint: the torques at its own configuration row and the peak check.

    ``q_rows``: (nq, nq) configuration at which joint i is evaluated (row i);
    ``contact``, ``gravity``, ``total``: (nq,) torques at those configurations. The margin
    is peak rating / total (the required torque, no safety factor); ok when margin >= SF.
    """
    out = []
    for i, name in enumerate(robot.joint_names):
        total_i = float(total[i])
        peak = float(rating.peak_Nm[i])
        if np.isfinite(peak):
            margin = peak / total_i if total_i > 0.0 else float("inf")
            ok = bool(margin >= rating.safety_factor)
        else:
            margin, ok = None, None
        out.append(JointSizing(
            name=name, torque_contact_Nm=float(contact[i]), torque_gravity_Nm=float(gravity[i]),
            torque_total_Nm=total_i, servo=rating.servo[i],
            peak_rating_Nm=peak if np.isfinite(peak) else None, margin=margin, ok=ok,
            config_rad=[float(x) for x in q_rows[i]],
        ))
    return out


def size_at_config(robot: Robot, q, load: LoadCase) -> list[JointSizing]:
    """Torques and the peak check at one configuration ``q`` (rad)."""
    q = robot.check_q(q)
    ts = torques(robot, q[None, :], load)
    rows = np.repeat(q[None, :], robot.nq, axis=0)
    return check_joints(robot, ratings(robot), rows, ts.contact[0], ts.gravity[0], ts.total[0])


# --- the heat check ----------------------------------------------------------------------


def rms_torque(press_Nm, rest_Nm, duty: float):
    """RMS torque over a cycle pressing ``press_Nm`` for the fraction ``duty`` of it and
    holding ``rest_Nm`` the rest, N·m (arrays ok): sqrt(d τp² + (1 − d) τr²)."""
    p, r = np.asarray(press_Nm, dtype=float), np.asarray(rest_Nm, dtype=float)
    return np.sqrt(duty * p * p + (1.0 - duty) * r * r)


def longest_press_s(press_Nm: float, rest_Nm: float, continuous_Nm: float,
                    cycle_s: float) -> float:
    """The longest press per cycle (s) whose RMS stays at the continuous rating:
    p = T (τc² − τr²) / (τp² − τr²), within [0, T]; 0 when resting alone overheats, T
    when even a whole cycle of pressing does not."""
    tp, tr, tc = abs(press_Nm), abs(rest_Nm), abs(continuous_Nm)
    if tr >= tc:
        return 0.0
    if tp <= tc:
        return float(cycle_s)
    return float(cycle_s * (tc * tc - tr * tr) / (tp * tp - tr * tr))


@dataclass(frozen=True)
class HeatSizing:
    """One joint's heat check over the duty cycle (N·m, s).

    Attributes:
        press_torque_Nm: the worst-case torque at the contact pose (the press).
        rest_torque_Nm: |gravity torque| at the rest pose, body level.
        rms_torque_Nm: over the cycle; continuous_rating_Nm, continuous_source.
        heat_margin: continuous / RMS (pass >= 1); ok.
        longest_press_s: the longest press per cycle this joint allows.
    """

    name: str
    servo: str | None
    press_torque_Nm: float
    rest_torque_Nm: float
    rms_torque_Nm: float
    continuous_rating_Nm: float | None
    continuous_source: str
    heat_margin: float | None
    ok: bool | None
    longest_press_s: float | None

    def to_dict(self) -> dict:
        return dataclass_dict(self)


def heat_check(robot: Robot, rating: Rating, press_Nm: np.ndarray, rest_Nm: np.ndarray,
               press_s: float, cycle_s: float) -> list[HeatSizing]:
    """Per joint the RMS torque over the duty cycle against the continuous rating."""
    duty = press_s / cycle_s
    rms = rms_torque(press_Nm, rest_Nm, duty)
    out = []
    for i, name in enumerate(robot.joint_names):
        cont = float(rating.continuous_Nm[i])
        known = math.isfinite(cont)
        margin = (cont / float(rms[i]) if rms[i] > 0 else float("inf")) if known else None
        out.append(HeatSizing(
            name=name, servo=rating.servo[i], press_torque_Nm=float(press_Nm[i]),
            rest_torque_Nm=float(rest_Nm[i]), rms_torque_Nm=float(rms[i]),
            continuous_rating_Nm=cont if known else None,
            continuous_source=rating.continuous_source[i], heat_margin=margin,
            ok=None if margin is None else bool(margin >= 1.0),
            longest_press_s=longest_press_s(float(press_Nm[i]), float(rest_Nm[i]), cont,
                                            cycle_s) if known else None))
    return out


# --- the worst case over a set -----------------------------------------------------------


@dataclass(frozen=True)
class WorstCase:
    """Per joint the largest total torque over a set of configurations.

    Attributes:
        index: (nq,) row of the worst configuration per joint.
        q: (nq, nq) those configurations, rad (row i for joint i).
        contact, gravity, total: (nq,) torques there, N·m.
        binding_index: the configuration with the smallest servo margin over all joints
            (largest total / rated; largest total when ratings are unknown).
        count: number of configurations searched.
    """

    index: np.ndarray
    q: np.ndarray
    contact: np.ndarray
    gravity: np.ndarray
    total: np.ndarray
    binding_index: int
    count: int


def worst_case(robot: Robot, configs, load: LoadCase, rated_Nm=None,
               engine: BatchStatics | None = None) -> WorstCase:
    """Worst total torque per joint over an (N, nq) array of configurations (rad)."""
    configs = np.asarray(configs, dtype=float)
    if configs.ndim != 2 or configs.shape[0] == 0:
        raise ConfigurationError(
            f"worst case needs a non-empty (N, {robot.nq}) configuration array, got "
            f"shape {configs.shape}"
        )
    return worst_of(torques(robot, configs, load, engine), rated_Nm)


def worst_of(ts: TorqueSet, rated_Nm=None) -> WorstCase:
    """:func:`worst_case` from torques already computed (a non-empty set)."""
    total = ts.total
    nq = total.shape[1]
    idx = np.argmax(total, axis=0)
    cols = np.arange(nq)
    if rated_Nm is not None and np.all(np.isfinite(rated_Nm)) and np.all(np.asarray(rated_Nm) > 0):
        util = np.max(total / np.asarray(rated_Nm)[None, :], axis=1)
    else:
        util = np.max(total, axis=1)
    return WorstCase(index=idx, q=ts.q[idx], contact=ts.contact[idx, cols],
                     gravity=ts.gravity[idx, cols], total=total[idx, cols],
                     binding_index=int(np.argmax(util)), count=int(total.shape[0]))
