"""The application space: where the tool can press the wall the right way, safely.

It is computed on the vehicle's static equilibrium in contact
(:mod:`amdesign.equilibrium`): pressing the task's force, the body tilts (for the
default +x wall, a pitch θ with tan θ = F / (M g + μ F)), so every test is made in the
world at that attitude. A configuration belongs to the application space when all of
these hold:

- joint limits;
- orientation: the tool axis (the task's ``tool_axis`` in the ee frame) is within
  ``orientation_tolerance_rad`` of the task's wall normal, in the world;
- wall clearance: along the wall normal, in the world, the tool tip is at least
  ``clearance_m`` ahead of the furthest propeller point, so the rotors keep that
  clearance from the wall it touches;
- thrusts: the equilibrium's front and rear thrusts are within [0, T_max] at this
  configuration (its CoM and contact point);
- no collision between the arm and the vehicle (body box and rotor disks), checked with
  Pinocchio's geometry model (coal) on pairs arm geometry x root-link geometry. Pairs
  with the link that is jointed directly to the root are left out (adjacent links touch
  at their mount by construction).

``attitude="level"`` is the named variant with the body level and no thrust test (the
paper's figure). The checks run in that order and collision only on the candidates that
passed the cheap ones. Lengths in m, angles in rad, body frame unless stated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from amdesign.equilibrium import VehicleGeometry, contact_attitude, equilibria, pitch_of
from amdesign.errors import AmdesignError
from amdesign.kinematics.batch import BatchKinematics
from amdesign.robot import Robot
from amdesign.sampling import check_memory, check_sample_count, joint_sample_block
from amdesign.task import Task
from amdesign.workspace.collision import CollisionChecker

WALL_NORMAL = np.array([1.0, 0.0, 0.0])
"""Default direction from the vehicle to the inspected wall (world +x)."""
DEFAULT_TOLERANCE_RAD = math.radians(5.0)
GRID_MAX_JOINTS = 3
"""Above this many joints (and no pitch band) the region comes from the samples alone."""
ATTITUDES = ("contact", "level")
"""Body attitudes the application space is computed at: the contact equilibrium, level."""
ANGLE_SLACK = 1e-12
"""Slack on the orientation test (cosine units) for configurations on the cone's edge."""


_CORNER_BITS = np.array([[(k >> 2) & 1, (k >> 1) & 1, k & 1] for k in range(8)], dtype=bool)
"""Which corners take the upper bound per axis (x slowest, z fastest)."""


def box_corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The 8 corners (8, 3) of the box [lo, hi], x slowest and z fastest."""
    return np.where(_CORNER_BITS, np.asarray(hi, dtype=float), np.asarray(lo, dtype=float))


def root_collision_corners(robot: Robot) -> list[tuple[str, np.ndarray]]:
    """Name and the 8 corners (8, 3) m, body frame, of the axis-aligned bounding box of
    every collision geometry on the root link (the body box, the rotor disks, ...)."""
    out = []
    for g in robot.collision_model.geometryObjects:
        if g.parentJoint != 0:
            continue
        geo = g.geometry
        geo.computeLocalAABB()
        lo, hi = np.asarray(geo.aabb_local.min_), np.asarray(geo.aabb_local.max_)
        corners = box_corners(lo, hi)
        pts = corners @ np.asarray(g.placement.rotation).T + np.asarray(g.placement.translation)
        out.append((g.name, pts))
    return out


def propeller_reach(robot: Robot, direction_body) -> float:
    """Furthest extent of the rotors along a unit direction (body frame), m.

    For a generated design, the rotor disks (centres at the rotor arm in the rotor plane,
    radius the propeller's): max_k c_k·u + r ‖u_xy‖ — also for a design file around a URDF
    that gives ``platform.wheelbase_m`` and ``platform.propeller_radius_m`` itself; for any
    other URDF, the corners of the root link's collision geometry (axis-aligned bounding
    boxes; links fixed to the root, rotor links say, are part of it): AmdesignError when
    a vehicle's has none (the README's requirement; a reach of 0 would pass every pose),
    0 (the root's origin) for a fixed-base arm without any (a massless root: no rotors).
    """
    u = np.asarray(direction_body, dtype=float)
    src = robot.design.robot
    given = src is not None and not {"platform.wheelbase_m",
                                     "platform.propeller_radius_m"} & set(src.borrowed)
    if robot.from_design or given:
        pf = robot.design.platform
        centres = [pf.rotor_arm_m * (math.cos(a) * u[0] + math.sin(a) * u[1])
                   for a in pf.rotor_angles_rad]
        return max(centres) + pf.propeller_radius_m * math.hypot(u[0], u[1])
    xs = [float((c @ u).max()) for _, c in root_collision_corners(robot)]
    if not xs and not robot.platform_mass_kg > 0.0 and src is None:
        return 0.0  # a bare fixed-base arm (no body, no rotors): clear of the root's origin
    if not xs:  # a vehicle with nothing to keep the tool clear of would pass everything
        raise AmdesignError(
            f"robot '{robot.name}': its root link '{robot.root_link}' has no collision "
            "geometry, so the propeller clearance cannot be checked; give the body "
            "<collision> geometry covering its rotors, or a design file with [robot] and "
            "platform.wheelbase_m and platform.propeller_radius_m")
    return max(xs)


def propeller_tip_x(robot: Robot) -> float:
    """Front-most x of the propellers with the body level (m): :func:`propeller_reach`
    along body +x."""
    return propeller_reach(robot, WALL_NORMAL)


def check_options(orientation_tolerance_rad: float, clearance_m: float) -> None:
    """Raise AmdesignError on a tolerance outside (0, pi] or a negative clearance."""
    if not (math.isfinite(orientation_tolerance_rad) and 0.0 < orientation_tolerance_rad
            <= math.pi):
        raise AmdesignError(f"orientation tolerance = {orientation_tolerance_rad} rad: must be "
                            "in (0, pi] (the CLI takes degrees in (0, 180])")
    if not (math.isfinite(clearance_m) and clearance_m >= 0.0):
        raise AmdesignError(f"clearance = {clearance_m} m: must be a finite length >= 0")


@dataclass
class Constraints:
    """The application-space constraints of one robot and task, evaluated on batches.

    ``R_body_world`` is the body attitude the tests are made at (the contact equilibrium,
    or identity for the level variant); ``wall_normal_body`` the task's wall normal in
    body axes at that attitude; ``tip_min_m`` the smallest tool-tip extent along it (the
    rotors' extent plus the clearance).
    """

    robot: Robot
    orientation_tolerance_rad: float
    clearance_m: float
    checker: CollisionChecker
    tip_min_m: float
    attitude: str = "contact"
    R_body_world: np.ndarray = field(default_factory=lambda: np.eye(3))
    wall_normal_body: np.ndarray = field(default_factory=lambda: WALL_NORMAL.copy())
    tool_axis_ee: np.ndarray = field(default_factory=lambda: WALL_NORMAL.copy())
    vehicle: VehicleGeometry | None = None
    task: Task | None = None
    """The task the constraints are of (its force and friction set the thrust test)."""
    _kin: object = field(default=None, repr=False)

    @property
    def pitch_rad(self) -> float:
        """The body pitch the constraints are evaluated at, rad (0 for the level variant)."""
        return pitch_of(self.R_body_world)

    @property
    def tip_x_min_m(self) -> float:
        """Smallest tool-tip extent along the wall normal, m (kept name: +x wall)."""
        return self.tip_min_m

    @classmethod
    def of(cls, robot: Robot, task: Task, attitude: str = "contact",
           checker: CollisionChecker | None = None) -> Constraints:
        """The constraints of ``robot`` pressing ``task`` (its tolerance, clearance, wall and
        tool axis), at ``attitude`` (one of :data:`ATTITUDES`); ``checker``: a collision
        checker of the same kinematics and geometry, if one is at hand."""
        check_options(task.orientation_tolerance_rad, task.clearance_m)
        if attitude not in ATTITUDES:
            raise AmdesignError(f"attitude '{attitude}': must be one of {', '.join(ATTITUDES)}")
        R = contact_attitude(robot, task)[0] if attitude == "contact" else np.eye(3)
        n_body = R.T @ np.asarray(task.wall_normal, dtype=float)
        geom = VehicleGeometry.of(robot) if attitude == "contact" else None
        return cls(robot, float(task.orientation_tolerance_rad), float(task.clearance_m),
                   checker or CollisionChecker(robot),
                   propeller_reach(robot, n_body) + task.clearance_m,
                   attitude, R, n_body, np.asarray(task.tool_axis, dtype=float), geom,
                   task=task)

    def cheap_mask(self, Q: np.ndarray, P: np.ndarray, R: np.ndarray) -> np.ndarray:
        """Limits, orientation and clearance for (N, nq) configs with ee positions/rotations."""
        r = self.robot
        ok = np.all((Q >= r.q_lower - 1e-12) & (Q <= r.q_upper + 1e-12), axis=1)
        # the region grid puts corners exactly on the cone's edge: a 1e-12 slack keeps them
        # in whatever the last bit of the FK arithmetic is
        tool_body = R @ self.tool_axis_ee
        ok &= tool_body @ self.wall_normal_body >= \
            math.cos(self.orientation_tolerance_rad) - ANGLE_SLACK
        ok &= P @ self.wall_normal_body >= self.tip_min_m
        return ok

    def tool_cos(self, R: np.ndarray) -> np.ndarray:
        """Cosine of the angle between the tool axis and the wall normal (body axes), (N,)."""
        return (R @ self.tool_axis_ee) @ self.wall_normal_body

    def diagnose(self, Q: np.ndarray, P: np.ndarray, R: np.ndarray, ok: np.ndarray
                 ) -> dict[str, float | int]:
        """Why the configurations failed, counted in the order :meth:`mask` checks
        (orientation, clearance, thrust, collision; ``ok`` is its answer); how many are
        ahead of the propeller tips, the largest tool-tip extent along the wall normal (m)
        and the best tool-axis cosine among those ahead."""
        r = self.robot
        lim = np.all((Q >= r.q_lower - 1e-12) & (Q <= r.q_upper + 1e-12), axis=1)
        cos = self.tool_cos(R)
        ori = lim & (cos >= math.cos(self.orientation_tolerance_rad) - ANGLE_SLACK)
        along = P @ self.wall_normal_body
        ahead = along >= self.tip_min_m
        both = np.flatnonzero(ori & ahead)
        thrust_ok = np.ones(Q.shape[0], dtype=bool)
        if both.size and self.vehicle is not None:
            thrust_ok[both] = self.thrust_mask(Q[both], P[both])
        return {"orientation_failed": int(np.sum(lim & ~ori)),
                "clearance_failed": int(np.sum(ori & ~ahead)),
                "thrust_failed": int(np.sum(ori & ahead & ~thrust_ok)),
                "collision_failed": int(np.sum(ori & ahead & thrust_ok & ~ok)),
                "accepted": int(np.sum(ok)),
                "ahead_of_rotors": int(np.sum(lim & ahead)),
                "tip_x_max_m": float(along.max()) if P.shape[0] else -math.inf,
                "best_cos_ahead": float(cos[lim & ahead].max()) if np.any(lim & ahead)
                else -math.inf}

    def thrust_mask(self, Q: np.ndarray, P: np.ndarray) -> np.ndarray:
        """Equilibrium thrusts within [0, T_max] at each configuration (all True if level)."""
        if self.vehicle is None or Q.shape[0] == 0:
            return np.ones(Q.shape[0], dtype=bool)
        if self._kin is None:
            self._kin = BatchKinematics(self.robot)
        return self.thrust_ok(P, self._kin.com(Q))

    def thrust_ok(self, P: np.ndarray, com: np.ndarray) -> np.ndarray:
        """:meth:`thrust_mask` from the tool tips P (N,3) m and whole-vehicle CoMs (N,3) m,
        body frame, when they are known already."""
        if self.vehicle is None or P.shape[0] == 0:
            return np.ones(P.shape[0], dtype=bool)
        task = self.task
        return equilibria(self.vehicle, P, com, task.force_N, task.friction_coefficient,
                          task.wall_normal).exists

    def mask(self, Q: np.ndarray, P: np.ndarray, R: np.ndarray,
             com: np.ndarray | None = None) -> np.ndarray:
        """Every constraint; thrusts and collisions only where the cheap ones hold.
        ``com`` (N,3) m: the whole-vehicle CoMs when known (else computed)."""
        ok = self.cheap_mask(Q, P, R)
        idx = np.flatnonzero(ok)
        if idx.size:
            ok[idx] = self.thrust_mask(Q[idx], P[idx]) if com is None \
                else self.thrust_ok(P[idx], com[idx])
        for i in np.flatnonzero(ok):
            if self.checker.collides(Q[i]):
                ok[i] = False
        return ok


SAMPLE_BLOCK = 65_536
"""Joint samples tested per block by :func:`sampled_configs` (the workspace sweep's chunk;
four times as many measured 15 % slower at 10^7 samples): memory is one block's, whatever
the sample count."""


def sampled_configs(cons: Constraints, engine: BatchKinematics, samples: int, seed: int,
                    sampler: str = "uniform", block: int = SAMPLE_BLOCK) -> np.ndarray:
    """The configurations (M, nq) rad among ``samples`` seeded joint samples that meet
    ``cons``, in sample order. The samples are drawn and tested ``block`` at a time
    (:func:`amdesign.sampling.joint_sample_block`: the same rows as one draw of them all,
    bit for bit; each test is of one configuration), so memory is one block's and the
    configurations kept, not the samples'. Refused before any block (InvalidValue) when
    the configurations kept could exceed the memory limit: every sample can pass."""
    robot = cons.robot
    check_sample_count(samples, sampler)
    check_memory(int(samples), 8 * robot.nq, "samples")  # the worst case: all kept
    kept = []
    for start in range(0, int(samples), int(block)):
        Q = joint_sample_block(robot.q_lower, robot.q_upper, seed, sampler, start,
                               min(int(block), int(samples) - start))
        res = engine.compute(Q, jacobian=False)
        kept.append(Q[cons.mask(Q, res.p_ee_body, res.R_ee_body)])
    return np.vstack(kept) if kept else np.zeros((0, robot.nq))
