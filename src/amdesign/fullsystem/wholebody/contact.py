"""Compliant contact of the tool tip with a wall plane, with regularised Coulomb friction.

The wall is the plane through ``point_m`` with unit normal ``normal`` pointing *into* the
wall (the direction the tool pushes; the task's wall normal, +x by default). The tool tip
(the end-effector frame origin, the end of the compliant end-effector at zero
compression) penetrates by δ = (p_tip − point) · n. The end-effector spring (stiffness k,
preload, damping c, travel) is in series with a stiff wall (k_w): the massless series
pair has the stiffness k k_w / (k + k_w), and the normal force is

    F_n = max(0, preload + k_s δ + c δ̇)   for δ > 0, else 0,

plus an end stop (100 k) once the spring's own share of the compression, k_s δ / k,
passes its travel (spring bottomed; the elastic share, not the damped force, so that the
stop is a spring with an energy).

Friction: an elasto-plastic (Dahl-type) regularisation of Coulomb's law. The tool pad is
tied to an anchor point on the wall by its lateral stiffness k_t (with a small damping
c_t): f_t = −k_t e − c_t v_t, e the tangential offset of the tip from the anchor. While
|f_t| < μ F_n the anchor stays (stick); at μ F_n the force saturates and the anchor slides
with the tip (slip, reported). The plain viscous regularisation, f_t = −μ F_n v_t / v_ε, is
stiff on the arm's light tool tip (27 g effective mass for the default design: μ F_n / (v_ε m)
is thousands per second) and explicit RK4 at the 2 ms step chatters; the pad spring gives a
mode of sqrt(k_t / m) ≈ 270 rad/s that the step resolves, and real sticking.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from amdesign.errors import InvalidValue
from amdesign.fullsystem.spring import STOP_STIFFNESS_FACTOR

WALL_STIFFNESS_N_PER_M = 2.0e4
"""Stiffness of the wall itself (concrete or steel behind a 2 cm contact pad), N/m."""

ZERO3 = np.zeros(3)
ZERO3.flags.writeable = False
"""The force of a wall the tool is off, and the anchor rate of a sticking pad: one read-only
zero vector, which :meth:`.plant.Plant3D.rhs` tests by identity (no contact wrench)."""

PAD_STIFFNESS_N_PER_M = 2000.0
"""Lateral stiffness k_t of the tool pad (rubber pad on the compliant mechanism), N/m."""

PAD_DAMPING_N_S_PER_M = 5.0
"""Lateral damping c_t of the tool pad, N·s/m."""

SUPPORTED_WALL_NORMALS = ((1.0, 0.0, 0.0),)
"""The wall normals the 3-D model simulates (world frame): the wall ahead of the vehicle,
+x. Its controller, touch-down states and figures are written in the x–z plane; another
wall is refused (:func:`check_wall_normal`), not simulated on the wrong wall."""

WALL_NORMAL = np.array([1.0, 0.0, 0.0])
"""The 3-D runs' wall normal (world frame): the wall ahead of the vehicle, +x."""


def check_wall_normal(normal) -> np.ndarray:
    """The task's wall normal (any length) when it is one the 3-D model simulates
    (:data:`SUPPORTED_WALL_NORMALS`), as a unit vector; InvalidValue otherwise: the runs
    would press on another wall than the task's."""
    n = np.asarray(normal, dtype=float).reshape(-1)
    norm = float(np.linalg.norm(n)) if n.size == 3 and np.all(np.isfinite(n)) else 0.0
    unit = n / norm if norm > 0.0 else n
    for allowed in SUPPORTED_WALL_NORMALS:
        if norm > 0.0 and np.allclose(unit, allowed, rtol=0.0, atol=1e-9):
            return np.array(allowed, dtype=float)
    shown = ",".join(f"{v:g}" for v in n)
    allowed = " or ".join(",".join(f"{v:g}" for v in a) for a in SUPPORTED_WALL_NORMALS)
    raise InvalidValue("wall_normal", shown, f"the 3-D model simulates a wall ahead of the "
                       f"vehicle only (normal {allowed})")


def simulated_wall(normal) -> bool:
    """Whether the 3-D model simulates a wall of ``normal`` (:func:`check_wall_normal`)."""
    try:
        check_wall_normal(normal)
    except InvalidValue:
        return False
    return True


@dataclass(frozen=True)
class Wall:
    """Wall plane and contact law (SI)."""

    point_m: np.ndarray
    normal: np.ndarray
    stiffness_N_per_m: float
    preload_N: float
    damping_N_s_per_m: float
    travel_m: float
    friction_coefficient: float
    wall_stiffness_N_per_m: float = WALL_STIFFNESS_N_PER_M
    pad_stiffness_N_per_m: float = PAD_STIFFNESS_N_PER_M
    pad_damping_N_s_per_m: float = PAD_DAMPING_N_S_PER_M

    @property
    def series_stiffness_N_per_m(self) -> float:
        k, kw = self.stiffness_N_per_m, self.wall_stiffness_N_per_m
        return k * kw / (k + kw)

    def penetration(self, p_tip) -> float:
        """δ, m (negative: not touching)."""
        return float((np.asarray(p_tip) - self.point_m) @ self.normal)

    def force(self, p_tip: np.ndarray, v_tip: np.ndarray, anchor: np.ndarray):
        """Force of the wall on the tool (world, N), normal force F_n (N), whether the pad
        slips, whether the spring is past its travel, the anchor's velocity (m/s) — the
        tip's tangential velocity while it slips or is off the wall, zero while it sticks —
        the power the contact dissipates, W: (by the tool's damper, by friction: the pad's
        damping and its sliding), and the spring's elastic force, N (:meth:`elastic_force`;
        what its end stop judges). Scalar arithmetic: it runs four times per step."""
        n0, n1, n2 = self._n
        w0, w1, w2 = self._p
        p0, p1, p2 = p_tip.tolist()
        u0, u1, u2 = v_tip.tolist()
        vn = u0 * n0 + u1 * n1 + u2 * n2
        t0, t1, t2 = u0 - vn * n0, u1 - vn * n1, u2 - vn * n2
        delta = (p0 - w0) * n0 + (p1 - w1) * n1 + (p2 - w2) * n2
        if delta <= 0.0:
            return ZERO3, 0.0, False, False, np.array([t0, t1, t2]), 0.0, 0.0, 0.0
        elastic = self.elastic_force(delta)
        bottomed = self.series_stiffness_N_per_m * delta > self.stiffness_N_per_m * self.travel_m
        F = max(elastic + self.damping_N_s_per_m * vn, 0.0)
        a0, a1, a2 = anchor.tolist()
        e0, e1, e2 = p0 - a0, p1 - a1, p2 - a2
        en = e0 * n0 + e1 * n1 + e2 * n2
        e0, e1, e2 = e0 - en * n0, e1 - en * n1, e2 - en * n2
        k, c = self.pad_stiffness_N_per_m, self.pad_damping_N_s_per_m
        f0, f1, f2 = -k * e0 - c * t0, -k * e1 - c * t1, -k * e2 - c * t2
        mag = math.sqrt(f0 * f0 + f1 * f1 + f2 * f2)
        limit = self.friction_coefficient * F
        slipping = mag > limit
        if slipping:
            scale = limit / mag if mag > 0.0 else 0.0
            f0, f1, f2 = f0 * scale, f1 * scale, f2 * scale
            anchor_rate = np.array([t0, t1, t2])
            # the anchor slides with the tip: the pad's spring keeps its energy
            friction_loss = -(f0 * t0 + f1 * t1 + f2 * t2)
        else:
            anchor_rate = ZERO3
            friction_loss = -(f0 * t0 + f1 * t1 + f2 * t2) - k * (e0 * t0 + e1 * t1 + e2 * t2)
        force = np.array([f0 - F * n0, f1 - F * n1, f2 - F * n2])
        return (force, F, slipping, bottomed, anchor_rate, (F - elastic) * vn,
                friction_loss, elastic)

    def elastic_force(self, delta: float) -> float:
        """The spring's elastic force at penetration δ > 0 (m): preload + k_s δ, and the
        end stop (:data:`.spring.STOP_STIFFNESS_FACTOR` · k) once the spring's own
        compression k_s δ / k passes its travel, N."""
        ks, k = self.series_stiffness_N_per_m, self.stiffness_N_per_m
        over = ks * delta / k - self.travel_m
        F = self.preload_N + ks * delta
        return F + STOP_STIFFNESS_FACTOR * k * over if over > 0.0 else F

    def stored_energy_J(self, p_tip, anchor) -> float:
        """Elastic energy of the tool's spring (with its end stop) and of the pad, J:
        ∫ elastic force dδ = preload δ + ½ k_s δ² (+ 100 k² / k_s · ½ (k_s δ / k −
        travel)² past the travel) and ½ k_t |e_t|² (e_t the tip's offset from the
        friction anchor in the wall plane)."""
        n = self.normal
        delta = float((np.asarray(p_tip) - self.point_m) @ n)
        e = np.asarray(p_tip, float) - np.asarray(anchor, float)
        e = e - float(e @ n) * n
        U = 0.5 * self.pad_stiffness_N_per_m * float(e @ e)
        if delta > 0.0:
            ks, k = self.series_stiffness_N_per_m, self.stiffness_N_per_m
            U += self.preload_N * delta + 0.5 * ks * delta * delta
            over = ks * delta / k - self.travel_m
            if over > 0.0:
                U += STOP_STIFFNESS_FACTOR * k * k / ks * 0.5 * over * over
        return U

    @cached_property
    def _n(self) -> list:
        """The normal as floats (read four times per step; a wall is never changed,
        only replaced)."""
        return self.normal.tolist()

    @cached_property
    def _p(self) -> list:
        return self.point_m.tolist()
