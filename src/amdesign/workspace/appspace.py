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

from amdesign.errors import AmdesignError
from amdesign.robot import Robot
from amdesign.sampling import joint_samples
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
        corners = np.array([[a, b, c] for a in (lo[0], hi[0]) for b in (lo[1], hi[1])
                            for c in (lo[2], hi[2])])
        pts = corners @ np.asarray(g.placement.rotation).T + np.asarray(g.placement.translation)
        out.append((g.name, pts))
    return out


def propeller_reach(robot: Robot, direction_body) -> float:
    """Furthest extent of the rotors along a unit direction (body frame), m.

    For a generated design, the rotor disks (centres at the rotor arm in the rotor plane,
    radius the propeller's): max_k c_k·u + r ‖u_xy‖ — also for a design file around a URDF
    that gives ``platform.wheelbase_m`` and ``platform.propeller_radius_m`` itself; for any
    other URDF, the corners of the root link's collision geometry (axis-aligned bounding
    boxes; links fixed to the root, rotor links say, are part of it).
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
    return max(xs) if xs else 0.0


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
    vehicle: object = None
    _kin: object = field(default=None, repr=False)

    @property
    def pitch_rad(self) -> float:
        """The body pitch the constraints are evaluated at, rad (0 for the level variant)."""
        from amdesign.equilibrium import pitch_of

        return pitch_of(self.R_body_world)

    @property
    def tip_x_min_m(self) -> float:
        """Smallest tool-tip extent along the wall normal, m (kept name: +x wall)."""
        return self.tip_min_m

    @classmethod
    def of(cls, robot: Robot, orientation_tolerance_rad: float | None = None,
           clearance_m: float | None = None, attitude: str = "contact",
           checker: CollisionChecker | None = None) -> Constraints:
        """The constraints of ``robot`` for its design's task; ``None`` tolerance or
        clearance mean the task's, ``attitude`` one of :data:`ATTITUDES`; ``checker``:
        a collision checker of the same kinematics and geometry, if one is at hand."""
        from amdesign.equilibrium import VehicleGeometry, contact_attitude

        task = robot.design.task
        if orientation_tolerance_rad is None:
            orientation_tolerance_rad = task.orientation_tolerance_rad
        if clearance_m is None:
            clearance_m = task.clearance_m
        check_options(orientation_tolerance_rad, clearance_m)
        if attitude not in ATTITUDES:
            raise AmdesignError(f"attitude '{attitude}': must be one of {', '.join(ATTITUDES)}")
        R = contact_attitude(robot)[0] if attitude == "contact" else np.eye(3)
        n_body = R.T @ np.asarray(task.wall_normal, dtype=float)
        geom = VehicleGeometry.of(robot) if attitude == "contact" else None
        return cls(robot, float(orientation_tolerance_rad), float(clearance_m),
                   checker or CollisionChecker(robot), propeller_reach(robot, n_body) + clearance_m,
                   attitude, R, n_body, np.asarray(task.tool_axis, dtype=float), geom)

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
        from amdesign.kinematics.batch import BatchKinematics

        if self._kin is None:
            self._kin = BatchKinematics(self.robot)
        return self.thrust_ok(P, self._kin.com(Q))

    def thrust_ok(self, P: np.ndarray, com: np.ndarray) -> np.ndarray:
        """:meth:`thrust_mask` from the tool tips P (N,3) m and whole-vehicle CoMs (N,3) m,
        body frame, when they are known already."""
        if self.vehicle is None or P.shape[0] == 0:
            return np.ones(P.shape[0], dtype=bool)
        from amdesign.equilibrium import equilibria

        task = self.robot.design.task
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


def application_space_configs(
    robot: Robot,
    samples: int,
    seed: int = 0,
    orientation_tolerance_rad: float | None = None,
    clearance_m: float | None = None,
    sampler: str = "uniform",
    engine=None,
    attitude: str = "contact",
) -> np.ndarray:
    """The application-space configurations (M, nq) rad among ``samples`` seeded joint
    samples. Tolerance and clearance default to the design's task."""
    from amdesign.kinematics.batch import BatchKinematics

    cons = Constraints.of(robot, orientation_tolerance_rad, clearance_m, attitude)
    return _sampled_configs(cons, engine or BatchKinematics(robot), samples, seed, sampler)


def _sampled_configs(cons: Constraints, engine, samples: int, seed: int, sampler: str
                     ) -> np.ndarray:
    robot = cons.robot
    Q = joint_samples(robot.q_lower, robot.q_upper, samples, seed, sampler)
    res = engine.compute(Q, jacobian=False)
    return Q[cons.mask(Q, res.p_ee_body, res.R_ee_body)]


def application_configs(
    robot: Robot,
    samples: int,
    seed: int = 0,
    orientation_tolerance_rad: float | None = None,
    clearance_m: float | None = None,
    sampler: str = "uniform",
    attitude: str = "contact",
) -> np.ndarray:
    """The application space as ``amdesign workspace`` uses it for its statistics: the
    sampled application-space configurations plus the valid configurations of the
    application-region grid, (M, nq) rad."""
    from amdesign.kinematics.batch import BatchKinematics
    from amdesign.workspace.geometry import YAW_PLANAR, detect_structure

    cons = Constraints.of(robot, orientation_tolerance_rad, clearance_m, attitude)
    engine = BatchKinematics(robot)
    sampled = _sampled_configs(cons, engine, samples, seed, sampler)
    region = application_region(robot, engine, cons, detect_structure(robot).kind == YAW_PLANAR)
    return np.vstack([sampled, region.configs]) if region.configs.size else sampled


# --- the application-space region -------------------------------------------------------


def pitch_parametrisation(robot: Robot, fixed: dict[int, float]):
    """For chains whose moving joints (those not in ``fixed``) all turn about body ±y:
    (free joint indices, solved joint index, phi0, signs) such that the tool pitch is
    ``phi0 + sum(signs * q)`` (rad); None for any other chain."""
    from amdesign.workspace.geometry import joint_axes_world

    q = np.zeros(robot.nq)
    for i, v in fixed.items():
        q[i] = v
    _, axes, revolute = joint_axes_world(robot, q)
    moving = [i for i in range(robot.nq) if i not in fixed]
    if len(moving) < 2 or not all(revolute[i] and abs(abs(axes[i][1]) - 1) < 1e-5
                                  for i in moving):
        return None
    R = np.asarray(robot.ee_placement(q).rotation)
    if abs(R[1, 0]) > 1e-5:
        return None
    phi0 = math.atan2(R[2, 0], R[0, 0])
    signs = np.zeros(robot.nq)
    for i in moving:
        signs[i] = -np.sign(axes[i][1])
    return moving[:-1], moving[-1], phi0, signs


def band_grid(robot: Robot, fixed: dict[int, float], tol: float, cells: int,
              band_cells: int, center: float = 0.0) -> np.ndarray | None:
    """Corner configurations (*grid, nq) that keep the tool pitch (body frame) in
    [center - tol, center + tol]: a grid over the free joints and the pitch, the last
    moving joint solved; None if not applicable.
    Each pitch offset by 2 pi k that meets the solved joint's range is its own sheet."""
    par = pitch_parametrisation(robot, fixed)
    if par is None:
        return None
    free, solved, phi0, signs = par
    lo, hi = robot.q_lower, robot.q_upper
    axes = [np.linspace(lo[i], hi[i], cells + 1) for i in free]
    axes.append(np.linspace(center - tol, center + tol, band_cells + 1))
    G = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    sheets = []
    for k in (-1, 0, 1):
        Q = np.zeros(G.shape[:-1] + (robot.nq,))
        for i, v in fixed.items():
            Q[..., i] = v
        s_free = np.zeros(G.shape[:-1])
        for n, i in enumerate(free):
            Q[..., i] = G[..., n]
            s_free += signs[i] * G[..., n]
        Q[..., solved] = (G[..., -1] + 2.0 * math.pi * k - phi0 - s_free) / signs[solved]
        qs = Q[..., solved]
        if np.any((qs >= lo[solved]) & (qs <= hi[solved])):
            sheets.append(Q)
    return np.stack(sheets) if sheets else None


@dataclass(frozen=True)
class Region:
    """The application space found on a joint-space grid: its X-Z region (shapely, m),
    the grid configurations that satisfy every constraint (M, nq) rad and their ee
    positions (M, 3) m."""

    section: object
    configs: np.ndarray
    positions: np.ndarray
    method: str


def application_region(robot: Robot, engine, cons: Constraints, yaw_planar: bool,
                       cells: int = 192, band_cells: int = 12, budget: int = 9216) -> Region:
    """The X-Z application region from grid cells whose corners all satisfy every constraint.

    yaw+planar chains: base yaw 0, a grid over joint 2 and the tool pitch within the
    tolerance of the wall normal's elevation in body axes (tool axis = ee x) with joint 3
    solved (the band is resolved however narrow the tolerance). Other chains
    whose joints all turn about body y: the same with the last joint solved. Any other
    chain: a grid over the whole joint box (``budget`` cells), projected on X-Z.
    """
    return region_grid(robot, engine, cons, yaw_planar, cells, band_cells, budget).region()


@dataclass(frozen=True)
class RegionGrid:
    """:func:`application_region` before the union of its cells: per grid sheet the X-Z
    images of the corners (*g, 2) m and which corners hold (*g,), and the valid corner
    configurations (M, nq) rad with their ee positions (M, 3) m. :meth:`region` unites
    the cells (the costly part, so a caller that needs only the configurations skips it)."""

    sheets: tuple
    configs: np.ndarray
    positions: np.ndarray
    method: str

    def section(self):
        """The X-Z region (shapely, m): the union of the valid cells of every sheet."""
        import shapely

        from amdesign.workspace.cells import cells_union

        if not self.sheets:
            return shapely.Polygon()
        parts = [cells_union(P2, ok) for P2, ok in self.sheets]
        return shapely.make_valid(shapely.union_all(parts))

    def region(self) -> Region:
        return Region(self.section(), self.configs, self.positions, self.method)


def region_grid(robot: Robot, engine, cons: Constraints, yaw_planar: bool,
                cells: int = 192, band_cells: int = 12, budget: int = 9216) -> RegionGrid:
    """The grid of :func:`application_region` (same arguments) and its constraint mask,
    without the union of the cells."""
    fixed = {0: 0.0} if yaw_planar else {}
    n_b, u = cons.wall_normal_body, cons.tool_axis_ee
    in_plane = abs(n_b[1]) < 1e-12 and np.allclose(u, WALL_NORMAL, atol=1e-12)
    sheets = band_grid(robot, fixed, cons.orientation_tolerance_rad, cells, band_cells,
                       math.atan2(n_b[2], n_b[0])) if in_plane else None
    if sheets is not None:
        method = "pitch band grid (last joint solved for the tool pitch)"
    elif robot.nq > GRID_MAX_JOINTS:
        return RegionGrid((), np.zeros((0, robot.nq)), np.zeros((0, 3)),
                          f"sampled configurations only (a joint-box grid over {robot.nq} "
                          "joints is too coarse to resolve the region)")
    else:
        n = max(2, int(budget ** (1.0 / robot.nq)))
        axes = [np.linspace(robot.q_lower[i], robot.q_upper[i], n + 1) for i in range(robot.nq)]
        sheets = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)[None]
        method = "joint-box grid projected on X-Z"
    parts, Qs, Ps = [], [], []
    for G in sheets:
        Q = G.reshape(-1, robot.nq)
        res = engine.compute(Q, jacobian=False)
        ok = cons.mask(Q, res.p_ee_body, res.R_ee_body)
        P = res.p_ee_body.reshape(G.shape[:-1] + (3,))
        parts.append((P[..., [0, 2]], ok.reshape(G.shape[:-1])))
        Qs.append(Q[ok])
        Ps.append(res.p_ee_body[ok])
    return RegionGrid(tuple(parts), np.vstack(Qs), np.vstack(Ps), method)
