"""The 3-D plant: free-flyer dynamics with rotors (lagged), arm servos, the tool's compliant
contact and the rigid contact of every other body with the wall.

Flat state y = [p (3), quaternion x, y, z, w (4), q_arm (n_a), v (6 + n_a), rotor thrusts
(n_r), friction anchor on the wall (3, world; :mod:`.contact`), energy integrals (5, J:
:data:`ENERGY_FLOWS`)] (see :mod:`.freeflyer`). Generalised force: the rotors' body wrench
about the body origin on the free-flyer rows (Pinocchio's local-frame convention), the
servo torques on the arm rows, the tool's wall force and each colliding body's
(:mod:`.collision`) as external forces at their points.

Servos: position loops on the arm joints, τ = sat(K_p (q_ref − q) − K_d q̇, ±τ_peak), with
K_p = τ_peak / 2° (the servo reaches its peak rating at a 2° error; a prismatic joint's at
2 mm, :data:`SERVO_FULL_FORCE_ERROR_M`; at most m_eff · (200 rad/s)²,
:data:`SERVO_MAX_BANDWIDTH_RAD_S`) and K_d = 2 sqrt(K_p m_i) (critically damped
for the joint's own inertia m_i, the diagonal of the mass matrix at the reference pose);
τ_peak the peak rating (:func:`.servos.servo_peak_limits`: a catalogue servo's stall
torque, a URDF's effort limit; K_p = m_i ω_s² where neither exists). Joint limits: end
stops, a spring past the limit (K = m_eff (200 rad/s)²) — a servo at its peak gives way
to its stop, not through it. Rotors: Ṫ = (sat(T_cmd) − T) / τ_m.

Energy: the last five states integrate, with the same RK4 steps, the power the rotors
supply (their body wrench on the body twist), the servos supply (τ q̇, their damping
included), and what the tool's damper, the friction (pad damping and sliding) and the
collisions' dampers dissipate. With the stored energies (:meth:`Plant3D.stored_energy`:
kinetic, potential, the tool's spring and pad, the joints' stops, the collisions'
springs) they balance; the residual is the run's integration error (a test holds it).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from amdesign.fullsystem.spring import STOP_STIFFNESS_FACTOR
from amdesign.fullsystem.wholebody.collision import WallCollisions
from amdesign.fullsystem.wholebody.contact import ZERO3, Wall
from amdesign.fullsystem.wholebody.freeflyer import WholeBody, quat_derivative
from amdesign.fullsystem.wholebody.rotors import RotorSet
from amdesign.robot import slides

_EMPTY = np.zeros(0)

ENERGY_FLOWS = ("supplied_by_rotors_J", "supplied_by_servos_J", "dissipated_by_tool_damper_J",
                "dissipated_by_friction_J", "dissipated_by_collisions_J")
"""The energy integrals at the end of the state, J (module docstring)."""

SERVO_FULL_TORQUE_ERROR_RAD = 0.035
"""Position error at which a servo delivers its peak torque, rad (2°: a digital hobby
servo's proportional band)."""

SERVO_FULL_FORCE_ERROR_M = 0.002
"""Position error at which a prismatic joint's actuator delivers its peak force, m (2 mm:
a linear servo's proportional band, a few of its 0.1-0.3 mm steps; the 2° band taken as
35 mm would let a 20 N slide give 15 mm under 8.5 N)."""

SERVO_MAX_BANDWIDTH_RAD_S = 200.0
"""Largest servo bandwidth sqrt(K_p / m_eff), rad/s (m_eff the joint's inertia with the
vehicle and the other joints free): the 2 ms RK4 step resolves it (ω h = 0.4); light
links (borinot's, 0.1 g·m²) with a 2.5 N·m rating would otherwise ask for ~800 rad/s,
beyond any hobby servo and beyond the step's stability."""

STEPS_S = (0.004, 0.002, 0.001, 0.0005, 0.00025)
"""Integration steps the 3-D scenario chooses from, s (:meth:`Plant3D.stable_step`): the
controller's period (250 Hz) when the plant's modes allow it, else half of it, and so on
down to a sixteenth (a stiff servo against a light arm: −1860 /s to −2540 /s on users'
URDF arms, outside RK4's bound at 2 ms, −1390 /s; the default design takes 2 ms). A plant
no step resolves runs at the last, and its energy balance says so
(:data:`~amdesign.fullsystem.causes.ENERGY_RESIDUAL_LIMIT`)."""

RK4_ACCURATE_OMEGA_H = 1.2
"""Largest ω h of an oscillatory mode for an accurate RK4 step."""

SERVO_BANDWIDTH_RAD_S = 30.0
"""Servo bandwidth ω_s for joints without a torque rating (bare URDF without effort
limits), rad/s."""


def _rk4_ok(z: np.ndarray, accurate: bool) -> bool:
    """Are the z = λ h inside RK4's stability region (and, when ``accurate``, every
    oscillatory mode within :data:`RK4_ACCURATE_OMEGA_H`)?"""
    if z.size == 0:
        return True
    amp = np.abs(1.0 + z + z * z / 2.0 + z ** 3 / 6.0 + z ** 4 / 24.0)
    ok = bool(np.all(amp <= 1.0 + 1e-6))
    return ok and (not accurate or bool(np.all(np.abs(z.imag) <= RK4_ACCURATE_OMEGA_H)))


class Plant3D:
    """Right-hand side of the 3-D plant, with the inputs held by the controller.

    ``servo_limit_Nm``: the peak rating per joint (N·m; inf: none); ``q_ref``: the servos'
    references, rad; ``wall``: the tool's contact (None: free flight); ``collisions``: the
    other bodies against the wall (None: none)."""

    def __init__(self, wb: WholeBody, rotors: RotorSet, servo_limit_Nm, q_ref,
                 wall: Wall | None = None, servo_bandwidth_rad_s: float = SERVO_BANDWIDTH_RAD_S,
                 collisions: WallCollisions | None = None) -> None:
        self.wb, self.rotors, self.wall, self.collisions = wb, rotors, wall, collisions
        self.na, self.nr = wb.n_arm, rotors.count
        self.A_origin = rotors.allocation((0.0, 0.0, 0.0))
        self.q_ref = np.asarray(q_ref, dtype=float).copy()
        self.servo_limit = np.asarray(servo_limit_Nm, dtype=float)
        self._neg_limit = -self.servo_limit  # the servo's lower saturation (rhs)
        if self.na:
            q0 = wb.configuration(np.zeros(3), [0.0, 0.0, 0.0, 1.0], self.q_ref)
            Mfull = pin.crba(wb.model, wb.data, q0)
            Mfull = np.triu(Mfull) + np.triu(Mfull, 1).T
            Mdiag = np.diag(Mfull)[6:]
            # the joint's inertia with everything else free (vehicle and other joints)
            Meff = 1.0 / np.diag(np.linalg.inv(Mfull))[6:]
        else:
            Mdiag = Meff = np.zeros(0)
        w = servo_bandwidth_rad_s
        finite = np.isfinite(self.servo_limit)
        rated = np.where(finite, self.servo_limit, 0.0)
        band = np.array([SERVO_FULL_FORCE_ERROR_M if slides(wb.model.joints[j])
                         else SERVO_FULL_TORQUE_ERROR_RAD for j in range(2, wb.model.njoints)])
        kp = np.where(finite, rated / band, Mdiag * w * w) if self.na else np.zeros(0)
        self.kp = np.minimum(kp, Meff * SERVO_MAX_BANDWIDTH_RAD_S ** 2)
        self.kd = 2.0 * np.sqrt(self.kp * Mdiag)
        # mechanical end stops at the joint limits: the stiffest spring the step resolves
        # (SERVO_MAX_BANDWIDTH_RAD_S on the joint's free inertia), undamped — the servo's
        # damping acts there too, and more would put the overdamped fast pole of a light
        # joint (borinot's) past RK4's stability bound at the 2 ms step
        self.q_lower = np.asarray(wb.model.lowerPositionLimit[7:], dtype=float)
        self.q_upper = np.asarray(wb.model.upperPositionLimit[7:], dtype=float)
        self.k_stop = Meff * SERVO_MAX_BANDWIDTH_RAD_S ** 2
        self._lower_list, self._upper_list = self.q_lower.tolist(), self.q_upper.tolist()
        self.T_cmd = np.zeros(self.nr)
        self.servo_enabled = True
        self.last: dict = {}
        self.clearance_m = math.inf  # set by stored_energy
        n = wb.nq
        self._nq = n
        self._inv_tau = 1.0 / rotors.time_constant_s
        self.i_v = n
        self.i_T = n + wb.nv
        self.i_A = self.i_T + self.nr
        self.i_E = self.i_A + 3

    def stable_step(self, steps=STEPS_S) -> float:
        """The largest of ``steps`` (s) at which RK4 resolves the plant's fast modes, else
        the last. The modes are the eigenvalues λ of the plant linearised at the reference
        pose (level body, arm at its references) with the tool on the wall: the mass
        matrix M, stiffness K (each servo's K_p, with and without its end stop engaged —
        the fast real pole moves either way —, the tool pad's k_t across the wall and the
        spring along it, through the tip's Jacobian) and
        damping C (K_d, the pad's and the spring's dampers) — the servos, the pad and the
        light tip coupled (each on its own misses the fast real pole of a stiff servo
        against a held tip: −940 /s on the default design, outside RK4's bound at 4 ms,
        where the integrator pumped energy into the arm). A step is taken when every
        z = λ h lies in RK4's stability region (|1 + z + z²/2 + z³/6 + z⁴/24| ≤ 1), every
        oscillatory mode has |Im z| ≤ :data:`RK4_ACCURATE_OMEGA_H` (a few per cent phase
        error per step), and the modes with the spring at its end stop (100 k) are stable.
        (A collision's spring is bounded by :data:`.collision.COLLISION_BANDWIDTH_RAD_S`:
        0.8 at 4 ms.)"""
        normal = np.concatenate([self._modes(False, False), self._modes(False, True)])
        stop = self._modes(True, False) if self.wall is not None else np.zeros(0)
        for h in steps:
            if _rk4_ok(normal * h, accurate=True) and _rk4_ok(stop * h, accurate=False):
                return float(h)
        return float(steps[-1])

    def _modes(self, bottomed: bool, joint_stops: bool) -> np.ndarray:
        """Eigenvalues of the linearised plant (:meth:`stable_step`), 1/s; the tool's
        spring at its end stop when ``bottomed``, the joints at theirs when
        ``joint_stops``."""
        wb, nv = self.wb, self.wb.nv
        q0 = wb.configuration(np.zeros(3), [0.0, 0.0, 0.0, 1.0], self.q_ref)
        M = pin.crba(wb.model, wb.data, q0)
        M = np.triu(M) + np.triu(M, 1).T
        K, C = np.zeros((nv, nv)), np.zeros((nv, nv))
        if self.na:
            K[6:, 6:] += np.diag(self.kp + (self.k_stop if joint_stops else 0.0))
            C[6:, 6:] += np.diag(self.kd)
        if self.wall is not None:
            w = self.wall
            J = pin.computeFrameJacobian(wb.model, wb.data, q0, wb.ee_frame_id,
                                         pin.LOCAL_WORLD_ALIGNED)[:3]
            nn = np.outer(w.normal, w.normal)
            k_n = (STOP_STIFFNESS_FACTOR * w.stiffness_N_per_m if bottomed
                   else w.series_stiffness_N_per_m)
            K += J.T @ (w.pad_stiffness_N_per_m * (np.eye(3) - nn) + k_n * nn) @ J
            C += J.T @ (w.pad_damping_N_s_per_m * (np.eye(3) - nn)
                        + w.damping_N_s_per_m * nn) @ J
        Minv = np.linalg.inv(M)
        A = np.block([[np.zeros((nv, nv)), np.eye(nv)], [-Minv @ K, -Minv @ C]])
        lam = np.linalg.eigvals(A)
        return lam[np.abs(lam) > 1e-6]  # the free flyer's rigid-body modes are at 0

    def state(self, q, v, T) -> np.ndarray:
        """The flat state from q, v and rotor thrusts, the friction anchor at the tool tip,
        the energy integrals at zero."""
        pin.framesForwardKinematics(self.wb.model, self.wb.data, q)
        tip = np.array(self.wb.data.oMf[self.wb.ee_frame_id].translation)
        return np.concatenate([q, v, T, tip, np.zeros(len(ENERGY_FLOWS))])

    @property
    def T_cmd(self) -> np.ndarray:
        """The held rotor thrust command, N (the plant lags towards it, clipped)."""
        return self._T_cmd

    @T_cmd.setter
    def T_cmd(self, value) -> None:
        self._T_cmd = np.asarray(value, dtype=float).copy()
        self._T_sat = np.minimum(np.maximum(self._T_cmd, 0.0), self.rotors.thrust_limit_N)

    def split(self, y):
        """(q for Pinocchio, v, rotor thrusts) of a state."""
        q = y[: self.wb.nq].copy()
        x, yy, z, w = q[3:7].tolist()
        q[3:7] *= 1.0 / math.sqrt(x * x + yy * yy + z * z + w * w)
        return q, y[self.i_v : self.i_T], y[self.i_T : self.i_A]

    def energy_flows(self, y) -> dict:
        """The energy integrals of a state (:data:`ENERGY_FLOWS`), J."""
        return {k: float(v) for k, v in zip(ENERGY_FLOWS, y[self.i_E:], strict=True)}

    def _within_limits(self, q_arm: np.ndarray) -> bool:
        """Whether every arm joint of ``q_arm`` (rad) lies within its limits (no end stop
        acts: its spring's force and energy are zero), in scalar arithmetic (it runs four
        times per step)."""
        for x, lo, hi in zip(q_arm.tolist(), self._lower_list, self._upper_list, strict=True):
            if not lo <= x <= hi:  # a NaN is outside too: the numpy path handles it
                return False
        return True

    def stored_energy(self, y) -> dict:
        """The energies a state holds, J: kinetic, potential (gravity, from z = 0), the
        tool's spring and pad (:meth:`.contact.Wall.stored_energy_J`), the joints' end
        stops (½ K over²) and the collisions' springs (½ k δ²). Sets :attr:`clearance_m`,
        the smallest distance of any collision body to the wall there (m; inf: none),
        found in the same pass."""
        wb = self.wb
        q, v, _ = self.split(y)
        pin.forwardKinematics(wb.model, wb.data, q, v)
        out = {"kinetic_J": float(pin.computeKineticEnergy(wb.model, wb.data, q, v)),
               "potential_J": float(pin.computePotentialEnergy(wb.model, wb.data, q))}
        tool = 0.0
        if self.wall is not None:  # the kinematics of (q, v) are in wb.data still
            tip = pin.updateFramePlacement(wb.model, wb.data, wb.ee_frame_id).translation
            tool = self.wall.stored_energy_J(tip, y[self.i_A:self.i_E])
        out["tool_spring_and_pad_J"] = tool
        if self._within_limits(q[7:]):
            out["joint_stops_J"] = 0.0
        else:
            over = (np.maximum(q[7:] - self.q_upper, 0.0)
                    + np.minimum(q[7:] - self.q_lower, 0.0))
            out["joint_stops_J"] = float(0.5 * np.sum(self.k_stop * over * over))
        coll, self.clearance_m = 0.0, math.inf
        if self.collisions is not None:
            self.clearance_m, coll = self.collisions.clearance_and_energy(wb.data)
        out["collision_springs_J"] = coll
        return out

    def rhs(self, y: np.ndarray, keep: bool = False) -> np.ndarray:
        """dy/dt; ``keep`` stores the contact forces, tip state and servo torques in
        :attr:`last` (the loop asks for it at the start of a step) and refreshes which
        bodies are near the wall (:meth:`.collision.WallCollisions.contacts`; the step's
        other stages check only those). Written for speed (it runs four times per step):
        Pinocchio's own kinematics, the servo and end-stop torques in one pass, the
        contact wrenches only while touching."""
        wb, nq, i_v, i_T, i_A, i_E = self.wb, self._nq, self.i_v, self.i_T, self.i_A, self.i_E
        q = y[:nq].copy()
        x, yy, z, w = q[3:7].tolist()
        q[3:7] *= 1.0 / math.sqrt(x * x + yy * yy + z * z + w * w)
        v = y[i_v:i_T]
        T = y[i_T:i_A]
        model, data = wb.model, wb.data
        pin.forwardKinematics(model, data, q, v)
        R = data.oMi[1].rotation
        F_n, slipping, bottomed = 0.0, False, False
        d_damper = d_friction = elastic = 0.0
        p_tip = v_tip = None
        f = ZERO3
        anchor_rate = ZERO3
        if self.wall is not None:
            p_tip = pin.updateFramePlacement(model, data, wb.ee_frame_id).translation
            v_tip = pin.getFrameVelocity(model, data, wb.ee_frame_id,
                                         pin.LOCAL_WORLD_ALIGNED).linear
            f, F_n, slipping, bottomed, anchor_rate, d_damper, d_friction, elastic = \
                self.wall.force(p_tip, v_tip, y[i_A:i_E])
        hits = self.collisions.contacts(data, keep) if self.collisions is not None else []
        demand = servo = _EMPTY
        if self.na:
            q_arm = q[7:]
            if self.servo_enabled:
                demand = self.kp * (self.q_ref - q_arm) - self.kd * v[6:]
                servo = np.minimum(np.maximum(demand, self._neg_limit), self.servo_limit)
            else:
                servo = np.zeros(self.na)
            if self._within_limits(q_arm):  # no end stop pushes: the servos alone
                tau = np.concatenate((self.A_origin @ T, servo))
            else:  # end stops: the part of q past its limits
                stop = self.k_stop * (np.minimum(np.maximum(q_arm, self.q_lower),
                                                 self.q_upper) - q_arm)
                tau = np.concatenate((self.A_origin @ T, servo + stop))
        else:
            tau = self.A_origin @ T
        d_coll = 0.0
        if f is not ZERO3 or hits:  # wb.fext is zero here: cleared after each use
            if f is not ZERO3:
                wb.add_force(wb.ee_joint, p_tip, f)
            for i, depth, p, rate, Fc in hits:
                body = self.collisions.bodies[i]
                wb.add_force(body.joint, p, -Fc * self.collisions.n)
                d_coll += (Fc - body.stiffness_N_per_m * depth) * rate
            a = pin.aba(model, data, q, v, tau, wb.fext)
            wb.fext_clear()
        else:
            a = pin.aba(model, data, q, v, tau)
        if keep:
            self.last = {"f_world": f, "normal_force": F_n, "elastic_force": elastic,
                         "slipping": slipping,
                         "anchor_rate": anchor_rate, "collisions": hits,
                         "bottomed": bottomed, "servo_demand": demand, "servo": servo,
                         "tau": tau, "p_tip": None if p_tip is None else np.array(p_tip),
                         "v_tip": None if v_tip is None else np.array(v_tip), "R": R.copy()}
        # [ṗ, q̇uat, q̇_arm, v̇, Ṫ, anchor rate, the energy flows (ENERGY_FLOWS' order)]
        flows = (float(tau[:6] @ v[:6]), float(servo @ v[6:]) if self.na else 0.0,
                 d_damper, d_friction, d_coll)
        return np.concatenate((R @ v[:3], quat_derivative(y[3:7], v[3:6]), v[6:], a,
                               (self._T_sat - T) * self._inv_tau, anchor_rate, flows))

