"""Contact of the whole vehicle with the wall: every collision body of the URDF.

The tool meets the wall through its compliant mechanism (:mod:`.contact`: the tip's spring,
end stop and pad friction). Every other collision body of the URDF — the vehicle's frame,
its rotor discs, the arm links — is rigid against the wall plane: when one reaches it, that
is a **collision**. The model stops it and the run names it (the body, the time it first
touched, how deep and how hard), so a run can no longer draw the vehicle through the wall.

- **Bodies**: the collision geometry of the :class:`~amdesign.robot.Robot` (its
  ``collision_model``), on the joints of the free flyer (the fixed base's universe is the
  free flyer's root body). The bodies rigid with the tool frame (the last link and what it
  carries) are the tool's: its contact is the compliant one, so they are left out here.
  A rotor whose disc the URDF does not carry (no cylinder of the root body centred within
  :data:`ROTOR_MATCH_M` of it) gets one from the rotor layout, of the propeller's radius:
  a spinning propeller is a disc for the wall whatever the URDF draws.
- **Geometry**: each body is convex (box, cylinder, sphere, capsule, or a mesh by its
  convex hull's vertices); its depth into the wall is its support along the wall normal,
  δ = max over the body of (x − wall point) · n, reached at its deepest point.
- **Force**: at that point, along −n, F = max(0, k δ + c min(1, δ / 1 mm) δ̇) (δ̇ the
  point's normal velocity; the damping ramped in over the first millimetre: no force step
  at the instant of contact), frictionless (a collision ends the task; what matters is
  that it is stopped and named). k is the wall's stiffness
  (:data:`.contact.WALL_STIFFNESS_N_PER_M`) or less for a light body: at most m_eff ω_c²
  with ω_c = :data:`COLLISION_BANDWIDTH_RAD_S` (m_eff the body's effective mass along n at
  the reference pose, J M⁻¹ Jᵀ), the stiffest spring the integration step resolves, as the
  joints' end stops; c critically damps it.

The stored energy of a collision is ½ k δ² (δ is a function of the pose whose rate is the
deepest point's normal velocity, so the spring's force is its gradient), what its damper
takes is the rest of the force's power (:mod:`.plant`'s energy balance).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from amdesign.fullsystem.wholebody.contact import WALL_STIFFNESS_N_PER_M, Wall
from amdesign.fullsystem.wholebody.freeflyer import WholeBody, cross3
from amdesign.fullsystem.wholebody.rotors import RotorSet

COLLISION_BANDWIDTH_RAD_S = 200.0
"""Largest natural frequency of a body on the wall, sqrt(k / m_eff), rad/s (the joints'
end stops use the same bound, :data:`.plant.SERVO_MAX_BANDWIDTH_RAD_S`)."""
ROTOR_MATCH_M = 0.01
"""A root-body cylinder centred this close to a rotor (m) is that rotor's disc."""
DAMPING_RAMP_M = 1e-3
"""A collision's damping grows from zero over its first millimetre of depth, m: a damper
acting at once would put a force step at the instant of contact, which the fixed-step
integrator does not resolve (its energy balance showed a 1 % error per impact)."""
WATCH_DISTANCE_M = 0.1
"""A joint whose bodies are all further from the wall than this at a step's first stage is
not checked in the step's other stages, m (25 m/s over a 4 ms step: beyond the speeds at
which a run is stopped as diverged)."""
ROTOR_DISC_HALF_THICKNESS_M = 0.005
"""Half thickness of a rotor disc added from the rotor layout, m."""


@dataclass(frozen=True)
class CollisionBody:
    """One rigid body against the wall (local to its joint, SI).

    ``kind`` 'box' (``size`` = half extents), 'cylinder' / 'capsule' (``size`` = radius,
    half length; axis local z), 'sphere' (radius) or 'points' (``points``, the hull's
    vertices, m). ``placement`` is the body's frame in its joint's frame."""

    name: str
    link: str
    joint: int
    placement: pin.SE3
    kind: str
    size: tuple
    points: np.ndarray | None = None
    stiffness_N_per_m: float = WALL_STIFFNESS_N_PER_M
    damping_N_s_per_m: float = 0.0
    bound_m: float = 0.0
    """Radius of a sphere about the body's frame origin that holds it, m (a quick reject)."""

    def support(self, n_local: np.ndarray) -> float:
        """The body's extent along the unit direction ``n_local`` (its own frame) from its
        centre, m (the support function: how far past its centre it reaches)."""
        if self.kind == "box":
            h = self.size
            return (h[0] * abs(float(n_local[0])) + h[1] * abs(float(n_local[1]))
                    + h[2] * abs(float(n_local[2])))
        if self.kind in ("cylinder", "capsule"):
            r, h = self.size
            nz = float(n_local[2])
            side = math.sqrt(max(1.0 - nz * nz, 0.0)) if self.kind == "cylinder" else 1.0
            return h * abs(nz) + r * side
        if self.kind == "sphere":
            return float(self.size[0])
        return float(np.max(self.points @ n_local))

    def deepest_local(self, n_local: np.ndarray) -> np.ndarray:
        """The body's deepest point along the unit direction ``n_local`` (its own frame)
        from its centre, in its own frame, m (:meth:`deepest` without the placement)."""
        if self.kind == "box":
            return np.sign(n_local) * np.asarray(self.size)
        if self.kind in ("cylinder", "capsule"):
            r, h = self.size
            nz = float(n_local[2])
            p = np.array([0.0, 0.0, h if nz >= 0.0 else -h])
            if self.kind == "capsule":
                return p + r * n_local
            side = n_local - np.array([0.0, 0.0, nz])
            norm = math.sqrt(max(float(side @ side), 0.0))
            return p + (r / norm) * side if norm > 1e-12 else p
        if self.kind == "sphere":
            return self.size[0] * n_local
        return self.points[int(np.argmax(self.points @ n_local))].copy()

    def deepest(self, R: np.ndarray, c: np.ndarray, n: np.ndarray) -> tuple[float, np.ndarray]:
        """(support of the body along n from its centre, m; the deepest point, world) for the
        body's frame at rotation ``R`` and origin ``c`` (world): :meth:`deepest_local` at
        the normal in the body's frame, placed."""
        p = c + R @ self.deepest_local(R.T @ n)
        return float((p - c) @ n), p


def _shape(geometry) -> tuple[str, tuple, np.ndarray | None]:
    """Kind, size and hull points of a coal geometry."""
    name = type(geometry).__name__
    if name == "Box":
        return "box", tuple(float(v) for v in geometry.halfSide), None
    if name == "Cylinder":
        return "cylinder", (float(geometry.radius), float(geometry.halfLength)), None
    if name == "Capsule":
        return "capsule", (float(geometry.radius), float(geometry.halfLength)), None
    if name == "Sphere":
        return "sphere", (float(geometry.radius),), None
    try:
        pts = np.asarray(geometry.vertices(), dtype=float).reshape(-1, 3)
    except (AttributeError, TypeError, RuntimeError):
        geometry.computeLocalAABB()
        lo, hi = np.asarray(geometry.aabb_local.min_), np.asarray(geometry.aabb_local.max_)
        pts = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])
    if pts.shape[0] > 8:
        from scipy.spatial import ConvexHull, QhullError  # lazy: only mesh bodies need it

        try:
            pts = pts[ConvexHull(pts).vertices]
        except QhullError:  # flat or degenerate: every point is kept
            pass
    return "points", (), pts


def _bound(kind: str, size: tuple, points) -> float:
    if kind == "box":
        return float(np.linalg.norm(size))
    if kind in ("cylinder", "capsule"):
        return float(math.hypot(size[0], size[1]) + (size[0] if kind == "capsule" else 0.0))
    if kind == "sphere":
        return float(size[0])
    return float(np.max(np.linalg.norm(points, axis=1))) if points.size else 0.0


def collision_bodies(robot, wb: WholeBody, rotors: RotorSet, propeller_radius_m: float,
                     locked_arm=None, include_tool: bool = False) -> list[CollisionBody]:
    """The bodies of the module docstring (tool bodies left out unless ``include_tool``:
    the drawings show them), unstiffened. ``locked_arm`` (rad): the arm is locked there in
    ``wb`` (one rigid body), so every body rides on the root joint at its place for that
    configuration."""
    tool_joint = robot.model.frames[robot.ee_frame_id].parentJoint
    fixed = None
    if locked_arm is not None:
        data = robot.model.createData()
        pin.forwardKinematics(robot.model, data, np.asarray(locked_arm, float))
        fixed = data.oMi
    out, root_cylinders = [], []
    for go in robot.collision_model.geometryObjects:
        if go.parentJoint == tool_joint and tool_joint != 0 and not include_tool:
            continue  # rigid with the tool: the compliant contact's
        placement = go.placement
        if fixed is not None:
            joint, placement = 1, fixed[go.parentJoint] * go.placement
        else:
            joint = 1 if go.parentJoint == 0 else wb.model.getJointId(
                robot.model.names[go.parentJoint])
        kind, size, pts = _shape(go.geometry)
        link = robot.model.frames[go.parentFrame].name
        name = go.name
        if go.parentJoint == 0 and kind == "cylinder":
            centre = np.asarray(go.placement.translation)
            d = np.linalg.norm(rotors.positions_m - centre[None, :], axis=1)
            if d.size and float(d.min()) <= ROTOR_MATCH_M:
                i = int(np.argmin(d))
                root_cylinders.append(i)
                name = f"rotor {i + 1} disc ({go.name})"
        out.append(CollisionBody(name=name, link=link, joint=joint, placement=placement,
                                 kind=kind, size=size, points=pts,
                                 bound_m=_bound(kind, size, pts)))
    root_link = robot.model.frames[1].name if robot.model.nframes > 1 else "root"
    for i in range(rotors.count):
        if i in root_cylinders:
            continue
        a = rotors.axes[i] / np.linalg.norm(rotors.axes[i])
        R = _rotation_z_to(a)
        size = (float(propeller_radius_m), ROTOR_DISC_HALF_THICKNESS_M)
        out.append(CollisionBody(
            name=f"rotor {i + 1} disc (rotor layout)", link=root_link, joint=1,
            placement=pin.SE3(R, np.asarray(rotors.positions_m[i], float)), kind="cylinder",
            size=size, bound_m=_bound("cylinder", size, None)))
    return out


def _rotation_z_to(a: np.ndarray) -> np.ndarray:
    """A rotation taking local z to the unit vector ``a``."""
    z = np.array([0.0, 0.0, 1.0])
    v = np.cross(z, a)
    s, c = float(np.linalg.norm(v)), float(z @ a)
    if s < 1e-12:
        return np.eye(3) if c > 0.0 else np.diag([1.0, -1.0, -1.0])
    return pin.exp3(v / s * math.atan2(s, c))


class WallCollisions:
    """The collision forces of :func:`collision_bodies` against one wall, stiffened for
    the free flyer at its reference configuration ``q0`` (module docstring)."""

    def __init__(self, wb: WholeBody, bodies: list[CollisionBody], wall: Wall, q0) -> None:
        self.wb = wb
        self.n = np.asarray(wall.normal, dtype=float)  # kept when the wall moves
        self.wall = wall
        self.bodies = [self._stiffen(b, q0) for b in bodies]
        self.names = [b.name for b in self.bodies]
        self._watched = list(self._groups)

    def _stiffen(self, body: CollisionBody, q0) -> CollisionBody:
        wb, n = self.wb, self.n
        pin.forwardKinematics(wb.model, wb.data, q0)
        M = pin.crba(wb.model, wb.data, q0)
        M = np.triu(M) + np.triu(M, 1).T
        oM = wb.data.oMi[body.joint] * body.placement
        _, p = body.deepest(oM.rotation, oM.translation, n)
        pin.computeJointJacobians(wb.model, wb.data, q0)
        J = pin.getJointJacobian(wb.model, wb.data, body.joint, pin.LOCAL_WORLD_ALIGNED)
        r = p - wb.data.oMi[body.joint].translation
        Jp = J[:3] - np.cross(r[None, :], J[3:].T).T  # v_p = v_o + ω × r
        inv_m = float(n @ Jp @ np.linalg.solve(M, Jp.T) @ n)
        m_eff = 1.0 / inv_m if inv_m > 0.0 else math.inf
        k = min(WALL_STIFFNESS_N_PER_M, m_eff * COLLISION_BANDWIDTH_RAD_S ** 2)
        c = 2.0 * math.sqrt(k * m_eff) if math.isfinite(m_eff) else 0.0
        return CollisionBody(**{**body.__dict__, "stiffness_N_per_m": float(k),
                                "damping_N_s_per_m": float(c)})

    def contacts(self, data, refresh: bool = True
                 ) -> list[tuple[int, float, np.ndarray, float, float]]:
        """Bodies in the wall at the kinematics in ``data`` (forward kinematics with
        velocities done): (body index, depth δ m, deepest point world, its normal
        velocity δ̇ m/s, force magnitude N) for each body with δ > 0. A joint's bodies
        are skipped at once when the sphere that holds them all is clear of the wall, each
        body when its own bounding sphere is; the depth is the body's support along the
        normal in its own frame. ``refresh`` (the first stage of a step) checks every joint
        and keeps those within :data:`WATCH_DISTANCE_M` of the wall; the step's other
        stages (``refresh`` False) check only those."""
        n, w0 = self.n, self._w0()
        out = []
        groups = self._groups if refresh else self._watched
        watched = []
        for group in groups:
            joint, centre, radius, members, T_local, bounds = group
            oMj = data.oMi[joint]
            R, o = oMj.rotation, oMj.translation
            Rn = R.T @ n  # the wall normal in the joint's frame
            base = float(o @ n) - w0
            reach = base + float(centre @ Rn) + radius
            if refresh and reach > -WATCH_DISTANCE_M:
                watched.append(group)
            if reach <= 0.0:
                continue
            heights = base + T_local @ Rn
            near = np.nonzero(heights + bounds > 0.0)[0]
            lin = None
            for k in near.tolist():
                i = members[k]
                b = self.bodies[i]
                R_l = self._R_local[i]
                n_l = Rn @ R_l  # the wall normal in the body's frame
                depth = float(heights[k]) + b.support(n_l)
                if depth <= 0.0:
                    continue
                # the deepest point in the joint's frame, then in the world
                r = T_local[k] + R_l @ b.deepest_local(n_l)
                p = o + R @ r
                if lin is None:
                    vj = data.v[joint]  # the joint's velocity in its own frame
                    lin, ang = vj.linear, vj.angular
                # δ̇ = n · R (v + ω × r): the point's velocity along the normal
                rate = float((lin + cross3(ang, r)) @ Rn)
                ramp = min(1.0, depth / DAMPING_RAMP_M)  # no force step at the touch
                F = max(0.0, b.stiffness_N_per_m * depth + ramp * b.damping_N_s_per_m * rate)
                out.append((i, depth, p, rate, F))
        if refresh:
            self._watched = watched
        return out

    @property
    def wall(self) -> Wall:
        """The wall the bodies meet (setting it moves them to that wall)."""
        return self._wall

    @wall.setter
    def wall(self, wall: Wall) -> None:
        self._wall = wall
        self._w0_m = float(wall.point_m @ self.n)

    def _w0(self) -> float:
        """The wall plane's offset along its normal, m (n · point)."""
        return self._w0_m

    def clearance_m(self, data) -> float:
        """The smallest distance of any body to the wall at the kinematics in ``data``, m
        (negative: that body is in the wall; inf: no bodies)."""
        return self.clearance_and_energy(data)[0]

    def clearance_and_energy(self, data) -> tuple[float, float]:
        """At the kinematics in ``data``: the smallest distance of any body to the wall, m
        (negative: in the wall; inf: no bodies), and the collisions' spring energy, ½ k δ²
        over the bodies in the wall, J, in one pass over the bodies (a run records both at
        every control instant)."""
        n, w0 = self.n, self._w0()
        best, energy = math.inf, 0.0
        for joint, _, _, members, T_local, _ in self._groups:
            oMj = data.oMi[joint]
            R, o = oMj.rotation, oMj.translation
            Rn = R.T @ n
            heights = (float(o @ n) - w0) + T_local @ Rn
            for k, i in enumerate(members):
                b = self.bodies[i]
                h = float(heights[k])
                depth = h + b.support(Rn @ self._R_local[i])
                best = min(best, -depth)
                if depth > 0.0:  # as contacts() finds it: the same depth, the same order
                    energy += 0.5 * b.stiffness_N_per_m * depth * depth
        return best, energy

    @property
    def _groups(self) -> list:
        """Per joint: (joint, centre of a sphere holding its bodies in the joint's frame,
        its radius, the bodies' indices, their origins (k, 3) and bounding radii (k,) in
        the joint's frame); computed once, with each body's rotation in its joint's frame
        (:attr:`_R_local`), as numpy arrays (a Pinocchio SE3's are rebuilt on each read)."""
        groups = getattr(self, "_groups_cache", None)
        if groups is None:
            groups = []
            self._R_local = [np.array(b.placement.rotation) for b in self.bodies]
            for joint in sorted({b.joint for b in self.bodies}):
                members = [i for i, b in enumerate(self.bodies) if b.joint == joint]
                T_local = np.array([self.bodies[i].placement.translation for i in members])
                bounds = np.array([self.bodies[i].bound_m for i in members])
                centre = T_local.mean(axis=0)
                radius = float(np.max(np.linalg.norm(T_local - centre, axis=1) + bounds))
                groups.append((joint, centre, radius, members, T_local, bounds))
            self._groups_cache = groups
        return groups
