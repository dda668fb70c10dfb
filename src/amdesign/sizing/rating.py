"""Rated torques and the servo check: what each joint can deliver, per-joint margins at a
configuration, and the worst case over a set of configurations.

Margin = rated / required (required without the safety factor); a joint passes when its
margin is at least the safety factor. Torques in N·m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from amdesign.errors import ConfigurationError
from amdesign.results import dataclass_dict
from amdesign.robot import Robot
from amdesign.servos import get_servo
from amdesign.sizing.loads import (
    BatchStatics,
    LoadCase,
    TorqueSet,
    torques,
)


@dataclass(frozen=True)
class Rating:
    """What each joint can deliver: servo names (or None) and rated torques, N·m."""

    servo: tuple[str | None, ...]
    torque_Nm: np.ndarray
    source: str
    safety_factor: float


def rated_torques(robot: Robot) -> Rating:
    """The design's servos (catalogue rated torque), or the URDF effort limits."""
    sf = float(robot.design.arm.safety_factor)
    if robot.from_design:
        names = tuple(robot.design.arm.servos)
        servos = [get_servo(s) for s in names]
        return Rating(servo=names, torque_Nm=np.array([s.rated_torque_Nm for s in servos]),
                      source="catalogue rated torque: " + "; ".join(sorted(
                          {s.rated_source for s in servos})), safety_factor=sf)
    eff = np.array(robot.effort_limit_Nm, dtype=float)
    eff = np.where(np.isfinite(eff) & (eff > 0.0), eff, np.nan)
    return Rating(servo=(None,) * robot.nq, torque_Nm=eff, source="URDF effort limits",
                  safety_factor=sf)


@dataclass(frozen=True)
class JointSizing:
    """One joint's torques and servo check (N·m; margin = rated / required)."""

    name: str
    torque_contact_Nm: float
    torque_gravity_Nm: float
    torque_total_Nm: float
    servo: str | None
    servo_torque_Nm: float | None
    margin: float | None
    ok: bool | None
    config_rad: list[float]

    def to_dict(self) -> dict:
        return dataclass_dict(self)


def check_joints(robot: Robot, rating: Rating, q_rows: np.ndarray, contact: np.ndarray,
                 gravity: np.ndarray, total: np.ndarray) -> list[JointSizing]:
    """Per joint: the torques at its own configuration row and the servo margin.

    ``q_rows``: (nq, nq) configuration at which joint i is evaluated (row i);
    ``contact``, ``gravity``, ``total``: (nq,) torques at those configurations. The margin
    is rated / total (the required torque, no safety factor); ok when margin >= SF.
    """
    out = []
    for i, name in enumerate(robot.joint_names):
        total_i = float(total[i])
        rated = float(rating.torque_Nm[i])
        if np.isfinite(rated):
            margin = rated / total_i if total_i > 0.0 else float("inf")
            ok = bool(margin >= rating.safety_factor)
        else:
            margin, ok = None, None
        out.append(JointSizing(
            name=name, torque_contact_Nm=float(contact[i]), torque_gravity_Nm=float(gravity[i]),
            torque_total_Nm=total_i, servo=rating.servo[i],
            servo_torque_Nm=rated if np.isfinite(rated) else None, margin=margin, ok=ok,
            config_rad=[float(x) for x in q_rows[i]],
        ))
    return out


def size_at_config(robot: Robot, q, load: LoadCase) -> list[JointSizing]:
    """Torques and servo check at one configuration ``q`` (rad)."""
    q = robot.check_q(q)
    ts = torques(robot, q[None, :], load)
    rows = np.repeat(q[None, :], robot.nq, axis=0)
    return check_joints(robot, rated_torques(robot), rows, ts.contact[0], ts.gravity[0],
                        ts.total[0])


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
