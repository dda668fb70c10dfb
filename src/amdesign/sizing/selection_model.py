"""The servo selection's affine torque model (:mod:`amdesign.sizing.selection`).

Over a configuration set, each joint's worst-case torque is affine in the servo masses m
(kg) inside the absolute value: f + |g(m0) + A (m − m0) + n| (N·m), the friction term f,
the normal-force term n, gravity g at the current masses m0 and A the gravity torque of
1 kg at each joint's origin. :class:`SelectionModel` holds it for the peak check,
:class:`DutyModel` at the press and rest poses for the heat check (RMS over the duty cycle).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from amdesign.errors import AmdesignError
from amdesign.robot import Robot
from amdesign.sizing.loads import (
    BatchStatics,
    LoadCase,
    StaticsBatch,
    contact_levers,
    gravity_vector,
    wall_normals,
)


@dataclass(frozen=True)
class DutyModel:
    """The heat check's affine model: at the contact pose (the press) the friction and
    signed normal-force terms, gravity at m0 and A (nq,), (nq, nq); at the rest pose (body
    level) gravity at m0 and A; ``duty`` the pressed fraction of the cycle."""

    friction: np.ndarray
    normal: np.ndarray
    gravity0: np.ndarray
    A: np.ndarray
    rest_gravity0: np.ndarray
    rest_A: np.ndarray
    duty: float

    def press_rest(self, dm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(press, rest) torques, N·m, for mass changes ``dm`` (..., nq) kg: (..., nq) each."""
        press = self.friction + np.abs(dm @ self.A.T + self.gravity0 + self.normal)
        rest = np.abs(dm @ self.rest_A.T + self.rest_gravity0)
        return press, rest

    def rms(self, dm: np.ndarray) -> np.ndarray:
        """RMS torque over the cycle, N·m (..., nq)."""
        p, r = self.press_rest(dm)
        return np.sqrt(self.duty * p * p + (1.0 - self.duty) * r * r)


@dataclass(frozen=True)
class SelectionModel:
    """The affine torque model over a configuration set (arrays over N configurations).

    friction, normal (N, nq) N·m (the friction term and the signed normal-force term);
    gravity0 (N, nq) N·m at the current masses m0 (nq,) kg; A (N, nq, nq) N·m/kg;
    safety_factor; configs (N, nq) rad; ``duty`` the heat check's model (None: no heat
    check).
    """

    configs: np.ndarray
    friction: np.ndarray
    normal: np.ndarray
    gravity0: np.ndarray
    A: np.ndarray
    m0: np.ndarray
    safety_factor: float
    duty: DutyModel | None = None

    def heat_ok(self, m, continuous_Nm, tol: float = 1e-9) -> np.ndarray:
        """Per joint: the RMS over the duty cycle within the continuous ratings (all True
        without a duty model)."""
        if self.duty is None:
            return np.ones(self.m0.size, dtype=bool)
        rms = self.duty.rms(np.asarray(m, dtype=float) - self.m0)
        return np.asarray(continuous_Nm) >= rms - tol

    def gravity(self, m) -> np.ndarray:
        """Gravity torque (N, nq) with servo masses ``m`` (kg)."""
        dm = np.asarray(m, dtype=float) - self.m0
        return self.gravity0 + self.A @ dm

    def load(self, m) -> np.ndarray:
        """Worst-case torque (N, nq) with servo masses ``m``, f + |g + n|, N·m."""
        return self.friction + np.abs(self.gravity(m) + self.normal)

    def required(self, m) -> np.ndarray:
        """SF × the worst torque per joint over the set, N·m (nq,): what T_i must reach."""
        return self.safety_factor * np.max(self.load(m), axis=0)


@dataclass(frozen=True)
class Duty:
    """The duty cycle the heat check needs: the press (contact) and rest configurations,
    rad, and the pressed fraction of the cycle."""

    press_config_rad: np.ndarray
    rest_config_rad: np.ndarray
    duty: float


def duty_model(robot: Robot, duty: Duty, load: LoadCase, engine: BatchStatics,
               joint_ids: list[int]) -> DutyModel:
    """The heat check's affine model of ``robot`` at the press (``load``'s attitude) and
    rest (body level) configurations."""
    gvec = gravity_vector(engine, load)
    bc = engine.compute(np.asarray(duty.press_config_rad, dtype=float)[None, :], gravity=gvec)
    a, t = contact_levers(bc.J, wall_normals(bc, load))
    Ac = engine.point_mass_gravity(bc, joint_ids, gravity=gvec)
    level = np.asarray(engine.g_vec, dtype=float)
    br = engine.compute(np.asarray(duty.rest_config_rad, dtype=float)[None, :], gravity=level)
    Ar = engine.point_mass_gravity(br, joint_ids, gravity=level)
    return DutyModel(friction=load.friction_force_N * t[0], normal=load.force_N * a[0],
                     gravity0=bc.gravity[0], A=Ac[0], rest_gravity0=br.gravity[0],
                     rest_A=Ar[0], duty=float(duty.duty))


def selection_model(robot: Robot, configs, load: LoadCase,
                    safety_factor: float | None = None,
                    engine: BatchStatics | None = None,
                    batch: StaticsBatch | None = None, levers=None,
                    duty: Duty | None = None) -> SelectionModel:
    """Build the affine model over ``configs`` (N, nq) rad. For a generated design m0 are
    its servos' masses; for a URDF m0 = 0: its link masses stay as they are and each chosen
    servo's mass is added at its joint's origin (see :func:`with_added_servo_masses`).
    ``batch``: ``engine``'s batch at ``configs`` and the load's gravity, if the caller
    has it already (it is not computed again); ``levers``: its
    :func:`~amdesign.sizing.loads.contact_levers` at the load's wall normal, likewise.
    ``duty``: the heat check's poses and duty (None: the peak check alone)."""
    engine = engine or BatchStatics(robot)
    configs = np.asarray(configs, dtype=float)
    if configs.ndim != 2 or configs.shape[0] == 0:
        raise AmdesignError("servo selection needs at least one configuration")
    gvec = gravity_vector(engine, load)
    b = engine.compute(configs, gravity=gvec) if batch is None else batch
    a, t = contact_levers(b.J, wall_normals(b, load)) if levers is None else levers
    joint_ids = [robot.model.getJointId(n) for n in robot.joint_names]
    A = engine.point_mass_gravity(b, joint_ids, gravity=gvec)
    m0 = np.array([robot.design.servo_named(s).mass_kg for s in robot.design.arm.servos]) \
        if robot.from_design else np.zeros(robot.nq)
    sf = float(robot.design.arm.safety_factor if safety_factor is None else safety_factor)
    heat = None if duty is None else duty_model(robot, duty, load, engine, joint_ids)
    return SelectionModel(configs=configs, friction=load.friction_force_N * t,
                          normal=load.force_N * a, gravity0=b.gravity, A=A, m0=m0,
                          safety_factor=sf, duty=heat)
