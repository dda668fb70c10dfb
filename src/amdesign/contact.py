"""The one contact pose every stage of an assessment uses (sizing, statics, simulation).

The rule, in order:

1. a configuration given (``--config``): that configuration (checked against the joint
   limits);
2. otherwise the configuration of the application space
   (:mod:`amdesign.workspace.application`, on the contact equilibrium; seeded samples plus
   the region grid) with the largest smallest servo margin over the joints and the two
   checks (:mod:`amdesign.sizing.rating`): peak_i / (SF × required_i) and continuous_i /
   RMS_i over the duty cycle, so 1 passes both exactly; the required torque is the exact
   worst case over the friction directions at the task's force
   (:mod:`amdesign.sizing.loads`). Without servo ratings (a bare URDF with no effort
   limits) the configuration with the smallest largest required torque. For a
   yaw+planar arm the candidates are those at base yaw 0 (the region grid's), in the
   vertical plane the planar contact model describes;
3. when the application space is empty: for a design's arm, the pose with the tool axis
   horizontal at the paper's shoulder angle of 35°; for a bare URDF the neutral pose —
   and the pose says it is outside the application space.

The torques come from the caller (the assessment's sizing batch), so this module needs
no analysis of its own. Angles in rad.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from amdesign.errors import ConfigurationError
from amdesign.results import dataclass_dict
from amdesign.robot import Robot
from amdesign.workspace.application import ApplicationSpace

RULE = ("the application-space configuration (at the contact equilibrium) with the largest "
        "minimum servo margin: min over the joints of peak rating / (safety factor × "
        "required) and continuous rating / RMS over the duty cycle (1 passes both)")

DEFAULT_SHOULDER_RAD = math.radians(35.0)
"""The paper's shoulder angle, rad: the fallback pose of a design's arm."""


@dataclass(frozen=True)
class ContactPose:
    """The contact configuration and how it was chosen.

    Attributes:
        config_rad: the configuration, rad.
        rule: "given", "largest minimum servo margin" or "fallback".
        description: the rule in words, for outputs.
        min_margin: the smallest servo margin there over the joints and both checks, 1
            passing exactly (None without ratings).
        in_application_space: the pose meets the application-space constraints.
        candidates: how many application-space configurations were compared.
    """

    config_rad: list[float]
    rule: str
    description: str
    min_margin: float | None
    in_application_space: bool
    candidates: int

    def to_dict(self) -> dict:
        return dataclass_dict(self)


def in_application_space(application: ApplicationSpace, q) -> bool:
    """Does ``q`` meet the application-space constraints (at their attitude)?"""
    robot = application.constraints.robot
    q = np.asarray(q, dtype=float)
    M = robot.ee_placement(q)
    return bool(application.constraints.mask(
        q.reshape(1, -1), np.asarray(M.translation).reshape(1, 3),
        np.asarray(M.rotation).reshape(1, 3, 3))[0])


def margins(total_Nm: np.ndarray, peak_Nm: np.ndarray, safety_factor: float,
            continuous_Nm: np.ndarray | None = None, rest_Nm: np.ndarray | None = None,
            duty: float | None = None) -> tuple[np.ndarray, bool]:
    """Per configuration (rows of ``total_Nm`` (N, nq), N·m) the smallest servo margin over
    the joints and both checks, and True: min(peak / (SF × total), continuous / RMS) with
    RMS = sqrt(d total² + (1 − d) rest²) (``rest_Nm`` (N, nq) or (nq,), ``duty`` d; the
    heat term only with all three given), 1 passing exactly. Without finite positive peak
    ratings minus the largest required torque, and False (the larger, the better)."""
    peak = np.asarray(peak_Nm, dtype=float)
    if not (np.all(np.isfinite(peak)) and np.all(peak > 0)):
        return -np.max(total_Nm, axis=1), False
    with np.errstate(divide="ignore"):
        m = np.min(peak[None, :] / (safety_factor * total_Nm), axis=1)
        if continuous_Nm is not None and rest_Nm is not None and duty is not None:
            rest = np.broadcast_to(np.asarray(rest_Nm, dtype=float), np.shape(total_Nm))
            rms = np.sqrt(duty * total_Nm * total_Nm + (1.0 - duty) * rest * rest)
            m = np.minimum(m, np.min(np.asarray(continuous_Nm)[None, :] / rms, axis=1))
    return m, True


Scorer = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, bool]]
"""(configurations (N, nq) rad, their total torques (N, nq) N·m) -> (margins (N,), rated)."""


def contact_pose(application: ApplicationSpace, total_Nm: np.ndarray,
                 torques_at: Callable[[np.ndarray], np.ndarray], score: Scorer,
                 config=None) -> ContactPose:
    """The contact pose by the module's rule.

    ``total_Nm`` (M, nq): the worst-case torques of ``application.configs`` at the task's
    load case; ``torques_at(Q)``: the same for other configurations (the given or fallback
    pose); ``score``: the margins of configurations and their torques (:func:`margins`
    with the ratings and the duty cycle); ``config``: a given configuration (rad), checked
    against the joint limits.
    """
    robot = application.constraints.robot
    if config is not None:
        q = robot.require_within_limits(config, "contact configuration")
        m, rated = score(q[None, :], torques_at(q[None, :]))
        return ContactPose([float(v) for v in q], "given", "given, not searched",
                           float(m[0]) if rated else None, in_application_space(application, q),
                           1)
    app, total = application.configs, total_Nm
    if app.shape[0] and application.yaw_planar:
        keep = np.abs(app[:, 0]) <= 1e-12
        if keep.any():
            app, total = app[keep], total[keep]
    if app.shape[0]:
        m, rated = score(app, total)
        k = int(np.argmax(m))
        return ContactPose([float(v) for v in app[k]], "largest minimum servo margin",
                           RULE, float(m[k]) if rated else None, True, int(app.shape[0]))
    if robot.from_design:
        q = horizontal_tool_config(robot)
        rule = "application space empty: tool axis horizontal at a 35° shoulder"
    else:
        q = robot.neutral()
        rule = "application space empty: the neutral pose"
    m, rated = score(q[None, :], torques_at(q[None, :]))
    return ContactPose([float(v) for v in q], "fallback", rule,
                       float(m[0]) if rated else None, in_application_space(application, q), 0)


def horizontal_tool_config(robot: Robot, shoulder_rad: float = DEFAULT_SHOULDER_RAD) -> np.ndarray:
    """A contact pose with the tool axis horizontal, for a design's RRR arm, rad.

    Joint 1 (yaw) at 0, joint 2 at ``shoulder_rad``, and the last joint solved (Brent on
    Pinocchio FK) so that the end-effector x axis has no vertical component. For the
    paper's arm this is θ3 = −θ2. Raises ConfigurationError when no such pose exists
    within the joint limits.
    """
    if robot.nq < 2:
        raise ConfigurationError(
            f"robot has {robot.nq} arm joint(s); give the contact configuration"
        )
    q = robot.neutral().copy()
    if robot.nq >= 3:
        q[0] = float(np.clip(0.0, robot.q_lower[0], robot.q_upper[0]))
    q[-2] = float(np.clip(shoulder_rad, robot.q_lower[-2], robot.q_upper[-2]))

    def tool_z(v: float) -> float:
        qq = q.copy()
        qq[-1] = v
        return float(robot.ee_placement(qq).rotation[2, 0])

    lo, hi = float(robot.q_lower[-1]), float(robot.q_upper[-1])
    grid = np.linspace(lo, hi, 73)
    vals = np.array([tool_z(v) for v in grid])
    from scipy.optimize import brentq  # lazy: scipy.optimize (~0.4 s), for this root only

    roots = []
    for i in range(grid.size - 1):
        if vals[i] == 0.0:
            roots.append(grid[i])
        elif vals[i] * vals[i + 1] < 0.0:
            roots.append(brentq(tool_z, grid[i], grid[i + 1], xtol=1e-12))
    # keep the roots whose tool axis points towards the wall (+x)
    good = []
    for r in roots:
        qq = q.copy()
        qq[-1] = r
        if robot.ee_placement(qq).rotation[0, 0] > 0.0:
            good.append(r)
    if not good:
        raise ConfigurationError(
            "no arm configuration with a horizontal tool axis towards the wall within the "
            "joint limits; give the contact configuration"
        )
    q[-1] = min(good, key=abs)
    return q
