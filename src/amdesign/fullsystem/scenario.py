"""The 3-D contact scenario: hover -> approach -> touch -> press -> hold -> retract.

The vehicle starts level in hover at the origin with the arm at the contact configuration,
the tool ``gap_m`` short of the wall (plane x = const, normal +x into it). Phases:

- hover (``hover_s``): hold the start;
- approach: the position reference moves towards the wall at ``approach_speed_m_s`` until
  the measured normal force reaches the trigger (touch) — or ``approach_timeout_s``;
- press (``press_s``): the contact law of :mod:`.control3d` with a force reference that
  rises smoothly from the trigger to the desired force (smoothstep); height and lateral
  position held at their touch values;
- hold (``hold_s``): the desired force;
- retract (``retract_s``): position control moving away from the wall at the approach
  speed (losing the wall here is the plan, not a failure).

Fixed-step RK4 (:mod:`.wholebody`) at 4 ms or 2 ms, whichever the plant's fast modes allow
(:meth:`.plant3d.Plant3D.stable_step`), with the controller at 250 Hz (zero-order hold).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin

from amdesign.contact import contact_pose
from amdesign.errors import InvalidValue
from amdesign.fullsystem.causes import Cause
from amdesign.fullsystem.contact3d import Wall
from amdesign.fullsystem.control3d import Controller3D, Gains3D
from amdesign.fullsystem.equilibrium3d import Equilibrium3D, deflected_equilibrium
from amdesign.fullsystem.integrate import rk4_step_array
from amdesign.fullsystem.params import contact_config
from amdesign.fullsystem.plant3d import STEPS_S, Plant3D
from amdesign.fullsystem.precheck3d import static_check
from amdesign.fullsystem.rotors import induced_power_W, robot_rotors
from amdesign.fullsystem.scenario_result import (  # noqa: F401 (re-exported)
    FORCE_TOLERANCE,
    STEADY_WINDOW_S,
    Scenario3DResult,
    summarise,
)
from amdesign.fullsystem.wholebody import cross3, pitch_quaternion, whole_body
from amdesign.robot import Robot
from amdesign.sizing.rating import rated_torques

PHASES = ("hover", "approach", "press", "hold", "retract")
INTEGRAL_SHARE = 0.2
"""Anti-windup: the force loop's integral term is held within ±20 % of the desired force
(it removes a bias, it does not push the press; an arm that gives way cannot wind it up)."""
DIVERGED_SPEED = 30.0
"""The last resort: a body speed (m/s) or rate (rad/s) above this stops the run as
``diverged`` (no multirotor in contact gets near it; the causes found first say why)."""
STEP_S = STEPS_S[-1]
"""The smallest integration step, s; a run takes the largest of :data:`.plant3d.STEPS_S`
its plant resolves (:meth:`.plant3d.Plant3D.stable_step`; the controller runs every
``round(1 / (rate · step))`` steps)."""


@dataclass(frozen=True)
class Scenario:
    """Phase durations (s), approach, forces; ``controller`` 'force' (default: the force
    loop, which holds the task force within 2 % after the 4 s hold) or 'paper' (the paper's
    law, force through pitch and position: lightly damped in sticking contact, ζ = 0.06
    at 4.7 rad/s, it swings ±0.4 N about 8.5 N after 4 s and is within 2 % after ~7 s of
    hold on the default design with servos that hold the force). The CLI's ``--model 3d``
    uses this default."""

    hover_s: float = 1.0
    approach_timeout_s: float = 3.0
    press_s: float = 2.0
    hold_s: float = 4.0
    retract_s: float = 2.0
    gap_m: float = 0.08
    approach_speed_m_s: float = 0.05
    controller: str = "force"
    desired_force_N: float | None = None
    start_in_contact: bool = False
    """Start at rest in the static contact equilibrium (:mod:`.equilibrium3d`) and hold."""

    def check(self) -> Scenario:
        for name in ("hover_s", "press_s", "hold_s", "retract_s"):
            v = getattr(self, name)
            if not math.isfinite(v) or v < 0.0 or v > 120.0:
                raise InvalidValue(name, v, "must be between 0 and 120 s")
        for name in ("approach_timeout_s", "gap_m", "approach_speed_m_s"):
            v = getattr(self, name)
            if not math.isfinite(v) or v <= 0.0:
                raise InvalidValue(name, v, "must be positive")
        if self.controller not in ("force", "paper"):
            raise InvalidValue("controller", f"'{self.controller}'", "choose force or paper")
        return self


def _servo_limits(robot: Robot) -> np.ndarray:
    limit = np.asarray(rated_torques(robot).torque_Nm, dtype=float)
    return np.where(np.isfinite(limit) & (limit > 0.0), limit, np.inf)


def run_scenario(robot: Robot, scenario: Scenario | None = None, q_contact=None,
                 gains: Gains3D | None = None) -> Scenario3DResult:
    """Simulate the scenario on ``robot`` (contact configuration as the planar model's)."""
    sc = (scenario or Scenario()).check()
    design = robot.design
    ee, task, plat = design.end_effector, design.task, design.platform
    F_d = float(task.force_N if sc.desired_force_N is None else sc.desired_force_N)
    if not math.isfinite(F_d) or F_d <= 0.0:
        raise InvalidValue("desired_force_N", F_d, "must be a positive force in N")
    pose = contact_pose(robot, None if q_contact is None else np.asarray(q_contact, float))
    q_c = np.asarray(pose.config_rad, dtype=float)
    wb = whole_body(robot)
    rotors = robot_rotors(robot)
    g = float(np.linalg.norm(wb.model.gravity.linear))
    com, J = wb.com_and_inertia(q_c)
    ctrl = Controller3D(wb.mass_kg, com, J, rotors, g, gains)
    q0 = wb.configuration(np.zeros(3), [0.0, 0.0, 0.0, 1.0], q_c)
    pin.framesForwardKinematics(wb.model, wb.data, q0)
    tip0 = np.array(wb.data.oMf[wb.ee_frame_id].translation)
    n = np.array([1.0, 0.0, 0.0])
    wall = Wall(point_m=tip0 + sc.gap_m * n, normal=n, stiffness_N_per_m=ee.stiffness_N_per_m,
                preload_N=ee.preload_N, damping_N_s_per_m=ee.damping_N_s_per_m,
                travel_m=ee.travel_m, friction_coefficient=task.friction_coefficient)
    plant = Plant3D(wb, rotors, _servo_limits(robot), q_c, wall)
    static = static_check(wb, rotors, q_c, F_d, plant.kp, plant.servo_limit, wall.preload_N,
                          pose.in_application_space, n)
    if sc.start_in_contact:
        return _from_equilibrium(robot, sc, wb, plant, ctrl, wall, F_d, q_c, rotors, plat,
                                 static)
    hover = ctrl.thrusts(np.array([wb.mass_kg * g, 0.0, 0.0, 0.0]))
    plant.T_cmd = hover
    y = plant.state(q0, np.zeros(wb.nv), hover)
    return _loop(robot, sc, wb, plant, ctrl, y, wall, F_d, q_c, rotors, plat, static=static)


def _from_equilibrium(robot, sc, wb, plant, ctrl, wall, F_d, q_c, rotors, plat, static):
    """Start at rest in contact: the arm deflected by its servo torques (a fixed point of
    q = q_ref − τ(q) / K_p), the body at the equilibrium pitch, the wall where the tool
    presses F_d, the rotors at their equilibrium thrusts; then hold and retract."""
    eq, q_arm = deflected_equilibrium(wb, rotors, q_c, F_d, plant.kp, wall.normal)
    q0 = wb.configuration(np.zeros(3), pitch_quaternion(eq.pitch_rad), q_arm)
    pin.framesForwardKinematics(wb.model, wb.data, q0)
    tip = np.array(wb.data.oMf[wb.ee_frame_id].translation)
    delta = (F_d - wall.preload_N) / wall.series_stiffness_N_per_m
    wall = replace(wall, point_m=tip - delta * wall.normal)
    plant.wall = wall
    T = np.asarray(eq.rotor_thrusts_N)
    plant.T_cmd = T
    y = plant.state(q0, np.zeros(wb.nv), T)
    sc = replace(sc, hover_s=0.0, press_s=0.0)
    return _loop(robot, sc, wb, plant, ctrl, y, wall, F_d, q_c, rotors, plat,
                 start=(3, tip, F_d), static=static)


class _Run:
    """Phase logic, references and recording of one scenario run."""

    def __init__(self, sc: Scenario, wb, plant: Plant3D, ctrl: Controller3D, wall: Wall,
                 F_d: float, trigger: float, propeller_radius_m: float) -> None:
        self.sc, self.wb, self.plant, self.ctrl, self.wall = sc, wb, plant, ctrl, wall
        self.F_d, self.trigger, self.radius = F_d, trigger, propeller_radius_m
        self.phase, self.t_phase, self.touch = 0, 0.0, None
        self.p_ref = np.zeros(3)
        self.tip_touch = np.zeros(3)
        self.F_touch = trigger
        self.flags = dict.fromkeys(Cause, False)
        self.rec: dict[str, list] = {k: [] for k in RECORDED}
        self.arrays: dict[str, list] = {"T": [], "T_demand": [], "tau": [], "tau_demand": [],
                                        "q": []}
        self.pitch_rate_max = 0.0
        self.slip_distance = 0.0
        self.force_integral = 0.0  # ∫(F_ref − F̂_n) dt over the contact phases, N·s
        self.static = None  # the StaticCheck of the run (precheck3d)
        self.step = STEP_S  # the integration step of the run, s

    def advance_phase(self, t: float, F_n: float, p: np.ndarray, p_tip: np.ndarray) -> bool:
        """Move to the next phase when its condition holds; False when the run ends."""
        sc, ph, dt = self.sc, self.phase, t - self.t_phase
        if ph == 0 and t >= sc.hover_s:
            self.phase, self.t_phase = 1, t
        elif ph == 1 and F_n >= self.trigger:
            self.phase, self.t_phase, self.touch = 2, t, t
            self.tip_touch, self.F_touch = p_tip.copy(), F_n
        elif ph == 1 and dt > sc.approach_timeout_s:
            self.flags[Cause.NO_TOUCH] = True
            return False
        elif ph == 2 and dt >= sc.press_s:
            self.phase, self.t_phase = 3, t
        elif ph == 3 and dt >= sc.hold_s:
            self.phase, self.t_phase = 4, t
            self.p_ref = p.copy()
        elif ph == 4 and dt >= sc.retract_s:
            return False
        return True

    def force_reference(self, t: float) -> float:
        """Smoothstep from the touch force to the desired force over the press, N."""
        return self.F_touch + (self.F_d - self.F_touch) * self.press_progress(t)

    def press_progress(self, t: float) -> float:
        """Smoothstep of the press, 0 at the touch to 1 at its end (and in the hold)."""
        if self.phase == 3 or self.sc.press_s <= 0.0:
            return 1.0
        s = min(1.0, (t - self.t_phase) / self.sc.press_s)
        return s * s * (3.0 - 2.0 * s)

    def control(self, t: float, Tc: float, q, v, last) -> tuple[np.ndarray, float]:
        """Rotor thrust demand (N) and the attitude error (rad) at a control instant."""
        ctrl, wall = self.ctrl, self.wall
        R = last["R"]
        p, v_world, omega = q[:3], R @ v[:3], v[3:6]
        p_tip, v_tip = last["p_tip"], last["v_tip"]
        # the force sensor measures the normal force only (as the paper's); feeding the
        # friction forward through the zero-order hold would cancel its damping with a
        # delay and destabilise yaw and roll
        f_wall = -last["normal_force"] * wall.normal
        v_ref = np.zeros(3)
        if self.phase in (2, 3):  # tool-point control: the tip holds its touch point
            F_ref = self.force_reference(t)
            if self.sc.controller == "paper":
                # the paper's law has no force feedback: the force it means to press goes
                # through the pitch (thrust vector) as a model term, position feedback
                # does the rest; compensating the measured force instead cancels the
                # tool spring's own stiffness and leaves its mode undamped
                f_wall = -F_ref * wall.normal
            k = wall.series_stiffness_N_per_m
            x_tip = float(self.tip_touch @ wall.normal) + (self.F_d - self.F_touch) / k
            if self.phase == 3:  # no wind-up while the press ramps the reference
                # its thrust M k_if I / k within ±INTEGRAL_SHARE F_d
                bound = (INTEGRAL_SHARE * self.F_d * wall.stiffness_N_per_m
                         / (ctrl.M * max(ctrl.g.ki_f, 1e-12)))
                self.force_integral = min(bound, max(-bound, self.force_integral + (
                    F_ref - last["normal_force"]) * Tc))
            contact = (self.sc.controller, wall.normal, F_ref, last["normal_force"],
                       wall.stiffness_N_per_m, x_tip, v_world, self.force_integral)
            f_d = ctrl.thrust_vector(p_tip, v_tip, self.tip_touch, v_ref, f_wall, contact)
            ctrl.contact_gains(R.T @ (p_tip - p) - ctrl.c, self.press_progress(t))
        else:
            ctrl.free_flight_gains()
            if self.phase in (1, 4):
                sign = 1.0 if self.phase == 1 else -1.0
                v_ref = sign * self.sc.approach_speed_m_s * wall.normal
                self.p_ref = self.p_ref + v_ref * Tc
            f_d = ctrl.thrust_vector(p, v_world, self.p_ref, v_ref, f_wall)
        r_tip = p_tip - (p + R @ ctrl.c)
        wrench, Rd = ctrl.wrench(R, omega, f_d, R.T @ cross3(r_tip, f_wall))
        e_att = float(np.arccos(np.clip((np.trace(Rd.T @ R) - 1.0) / 2.0, -1.0, 1.0)))
        return ctrl.thrusts(wrench), e_att

    def record(self, t: float, q, T, T_cmd, last, e_att: float) -> None:
        R = last["R"]
        rpy = pin.rpy.matrixToRpy(R)
        F_n = last["normal_force"]
        ref = self.tip_touch if self.phase in (2, 3) else self.p_ref
        pos = last["p_tip"] if self.phase in (2, 3) else q[:3]
        err = (ref - pos) - float((ref - pos) @ self.wall.normal) * self.wall.normal
        height = float(pos[2] - ref[2])
        values = (t, self.phase, q[0], q[1], q[2], height, rpy[0], rpy[1], rpy[2], F_n,
                  float(np.linalg.norm(last["f_world"] + F_n * self.wall.normal)),
                  float(last["slipping"]), float(np.linalg.norm(err)),
                  e_att, float(np.sum(induced_power_W(T, self.radius))))
        for key, val in zip(RECORDED, values, strict=True):
            self.rec[key].append(float(val))
        dem = last["servo_demand"]
        for key, val in (("q", q), ("T", T), ("T_demand", T_cmd), ("tau_demand", dem),
                         ("tau", np.clip(dem, -self.plant.servo_limit, self.plant.servo_limit))):
            self.arrays[key].append(np.array(val, dtype=float))

    def watch(self, t: float, last, omega) -> None:
        """Contact-phase flags and the pitch rate, every step."""
        F_n = last["normal_force"]
        if self.phase in (2, 3):
            self.flags[Cause.CONTACT_LOST] |= F_n <= 0.0 and t - (self.touch or 0.0) > 0.05
            if F_n > 0.0 and last["slipping"]:
                self.flags[Cause.SLIP] = True
                u = last["anchor_rate"]
                self.slip_distance += math.sqrt(float(u @ u)) * self.step
            self.flags[Cause.SPRING_BOTTOMED] |= bool(last["bottomed"])
        self.pitch_rate_max = max(self.pitch_rate_max, abs(float(omega[1])))


RECORDED = ("t", "phase", "x", "y", "z", "height_error", "roll", "pitch", "yaw", "normal_force",
            "tangential_force", "slipping", "position_error", "attitude_error", "power_W")


def _loop(robot, sc, wb, plant, ctrl, y, wall, F_d, q_c, rotors, plat, start=None,
          static=None) -> Scenario3DResult:
    """The fixed-step loop: controller at its rate, RK4 in between; then the summary.
    ``start`` = (phase, tip touch point, touch force) starts in contact."""
    step_s = plant.stable_step()
    every = max(1, int(round(1.0 / (ctrl.g.control_rate_hz * step_s))))
    Tc = every * step_s
    run = _Run(sc, wb, plant, ctrl, wall, F_d, float(robot.design.task.trigger_force_N),
               plat.propeller_radius_m)
    run.static, run.step = static, step_s
    if start is not None:
        run.phase, run.tip_touch, run.F_touch = start[0], start[1].copy(), start[2]
        run.touch = 0.0
    end_total = sc.hover_s + sc.approach_timeout_s + sc.press_s + sc.hold_s + sc.retract_s
    t, step, diverged = 0.0, 0, False
    while t < end_total + 1e-12:
        k1 = plant.rhs(y, True)
        last = plant.last
        q, v, T = plant.split(y)
        if not run.advance_phase(t, last["normal_force"], q[:3], last["p_tip"]):
            break
        if step % every == 0:
            T_cmd, e_att = run.control(t, Tc, q, v, last)
            plant.T_cmd = T_cmd
            run.record(t, q, T, T_cmd, last, e_att)
        run.watch(t, last, v[3:6])
        y = rk4_step_array(plant.rhs, y, step_s, k1)
        qx, qy, qz, qw = y[3:7].tolist()
        norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
        t += step_s
        step += 1
        R = last["R"]
        # a NaN fails every comparison: `not norm > 0` and `not speed <= limit` catch it
        if (not norm > 0.0 or not math.isfinite(float(y.sum()))
                or abs(math.atan2(R[0, 2], R[2, 2])) > 1.2
                or not float(np.abs(v[:6]).max()) <= DIVERGED_SPEED):
            diverged = True
            break
        y[3:7] *= 1.0 / norm
    return summarise(robot, sc, run, diverged, F_d, q_c, rotors, plant, wall, plat)


def rest_equilibrium(robot: Robot, force_N: float, q_contact=None) -> Equilibrium3D:
    """The static contact equilibrium of ``robot`` with its arm where the servos hold it
    (the state the scenario's ``start_in_contact`` starts from)."""
    q_c = contact_config(robot, None if q_contact is None else np.asarray(q_contact, float))
    wb = whole_body(robot)
    rotors = robot_rotors(robot)
    kp = Plant3D(wb, rotors, _servo_limits(robot), q_c).kp
    return deflected_equilibrium(wb, rotors, q_c, force_N, kp)[0]
