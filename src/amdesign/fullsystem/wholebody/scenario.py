"""The 3-D contact scenario: hover -> approach -> touch -> press -> hold -> retract.

The vehicle starts level in hover at the origin with the arm at the contact configuration,
the tool ``gap_m`` short of the wall (plane x = const, normal +x into it). Phases:

- hover (``hover_s``): hold the start;
- approach: the position reference moves towards the wall at ``approach_speed_m_s`` until
  the tool first reads a force (the spring leaves its preload stop: F_n ≥ preload); from
  that first touch the contact law of :mod:`.control` runs with the trigger force as its
  reference, the tool tip holding the first-touch point in the wall plane, until the
  measured force reaches the trigger (touch) — or ``approach_timeout_s``;
- press (``press_s``): the contact law with a force reference that rises smoothly from the
  trigger to the desired force (smoothstep); height and lateral position of the tip held;
- hold (``hold_s``): the desired force;
- retract (``retract_s``): position control moving away from the wall at the approach
  speed (losing the wall here is the plan, not a failure).

Why the contact law from the first touch (and not from the trigger): the preload is a step
of 2 N at the first touch, and the force balance needs the vehicle pitched in by
atan(F / M g) at once. Under the free-flight position loop the vehicle pitches about its
CoM, which drags the sticking tool down the wall (the tip is 0.44 m ahead of the CoM); with
the contact law and the tip-pivot gains it pitches about the tool. On the strong-servo
fixture (tests) at the task's 8.5 N, μ = 3.5/6 the tool slid 22 mm at 2.5–4 N during the
press before (the pitch-about-tip mode at 5.6 rad/s with ζ = 0.04, excited at the touch);
now it does not slide, the largest |f_t| / μ F_n in the press being 0.81.

Fixed-step RK4 (:mod:`.freeflyer`) at 4 ms or 2 ms, whichever the plant's fast modes allow
(:meth:`.plant.Plant3D.stable_step`), with the controller at 250 Hz (zero-order hold).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin

from amdesign.errors import InvalidValue
from amdesign.fullsystem.causes import DIVERGED_PITCH_RAD
from amdesign.fullsystem.integrate import rk4_step_array
from amdesign.fullsystem.wholebody.collision import WallCollisions, collision_bodies
from amdesign.fullsystem.wholebody.contact import Wall, check_wall_normal
from amdesign.fullsystem.wholebody.control import Controller3D, Gains3D
from amdesign.fullsystem.wholebody.equilibrium import Equilibrium3D, deflected_equilibrium
from amdesign.fullsystem.wholebody.freeflyer import WholeBody, pitch_quaternion, whole_body
from amdesign.fullsystem.wholebody.plant import STEPS_S, Plant3D
from amdesign.fullsystem.wholebody.precheck import static_check
from amdesign.fullsystem.wholebody.rotors import RotorSet, robot_rotors
from amdesign.fullsystem.wholebody.scenario_result import (  # noqa: F401 (re-exported)
    FORCE_TOLERANCE,
    STEADY_WINDOW_S,
    Scenario3DResult,
    summarise,
)
from amdesign.fullsystem.wholebody.scenario_run import (  # noqa: F401 (re-exported)
    CONTACT_BLEND_S,
    INTEGRAL_SHARE,
    RECORDED,
    _Run,
)
from amdesign.fullsystem.wholebody.servos import servo_peak_limits
from amdesign.robot import Robot
from amdesign.task import Task

PHASES = ("hover", "approach", "press", "hold", "retract")
DIVERGED_SPEED = 30.0
"""The last resort: a body speed (m/s) or rate (rad/s) above this stops the run as
``diverged`` (no multirotor in contact gets near it; the causes found first say why)."""
STEP_S = STEPS_S[-1]
"""The smallest integration step, s; a run takes the largest of :data:`.plant.STEPS_S`
its plant resolves (:meth:`.plant.Plant3D.stable_step`; the controller runs every
``round(1 / (rate · step))`` steps)."""


@dataclass(frozen=True)
class Scenario:
    """Phase durations (s), approach, forces; ``controller`` 'force' (default: the force
    loop, which holds the task force within 2 % after the 4 s hold) or 'paper' (the paper's
    law, force through pitch and position: lightly damped in sticking contact, ζ = 0.06
    at 4.7 rad/s; with the contact law from the first touch it ends the default scenario at
    8.58 N on the default design with servos that hold the force, swinging ±0.2 N). The
    CLI's ``--model 3d`` uses this default."""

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
    """Start at rest in the static contact equilibrium (:mod:`.equilibrium`) and hold."""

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


def task_contact(task: Task, force_N: float | None, friction_coefficient: float | None,
                 wall_normal) -> tuple[float, float, np.ndarray]:
    """The contact task of a 3-D run: (desired normal force N, friction coefficient, wall
    normal), each the argument when given, else ``task``'s (the caller's: the
    assessment's); checked (the wall normal must be one the model simulates,
    :func:`.contact.check_wall_normal`)."""
    F_d = float(task.force_N if force_N is None else force_N)
    if not math.isfinite(F_d) or F_d <= 0.0:
        raise InvalidValue("desired_force_N", F_d, "must be a positive force in N")
    mu = float(task.friction_coefficient if friction_coefficient is None
               else friction_coefficient)
    if not math.isfinite(mu) or mu < 0.0:
        raise InvalidValue("friction_coefficient", mu, "must be a number >= 0")
    n = check_wall_normal(task.wall_normal if wall_normal is None else wall_normal)
    return F_d, mu, n


def make_wall(robot: Robot, point_m, normal, friction_coefficient: float) -> Wall:
    """The wall plane through ``point_m`` (m, world) with the design's tool spring."""
    ee = robot.design.end_effector
    return Wall(point_m=np.asarray(point_m, dtype=float), normal=np.asarray(normal, float),
                stiffness_N_per_m=ee.stiffness_N_per_m, preload_N=ee.preload_N,
                damping_N_s_per_m=ee.damping_N_s_per_m, travel_m=ee.travel_m,
                friction_coefficient=float(friction_coefficient))


def make_plant(robot: Robot, wb: WholeBody, rotors: RotorSet, q_ref, wall: Wall,
               locked_arm=None) -> Plant3D:
    """The plant of a 3-D run: servos saturating at their peak ratings
    (:func:`.servos.servo_peak_limits`; none for a locked arm), the tool's contact on
    ``wall``, and every other body of the URDF against it (:mod:`.collision`)."""
    limits = np.zeros(0) if locked_arm is not None else servo_peak_limits(robot)
    plant = Plant3D(wb, rotors, limits, q_ref, wall)
    bodies = collision_bodies(robot, wb, rotors, robot.design.platform.propeller_radius_m,
                              locked_arm)
    q0 = wb.configuration(np.zeros(3), [0.0, 0.0, 0.0, 1.0], q_ref)
    plant.collisions = WallCollisions(wb, bodies, wall, q0)
    return plant


def set_wall(plant: Plant3D, wall: Wall) -> None:
    """Move the plant's wall (the tool's contact and the collisions')."""
    plant.wall = wall
    if plant.collisions is not None:
        plant.collisions.wall = wall


def run_scenario(robot: Robot, scenario: Scenario | None = None, q_contact=None,
                 gains: Gains3D | None = None, friction_coefficient: float | None = None,
                 wall_normal=None, in_application_space: bool = True, *, task: Task
                 ) -> Scenario3DResult:
    """Simulate the scenario on ``robot`` at the contact configuration ``q_contact`` (rad:
    the assessment's contact pose; ``in_application_space`` whether it is in the
    application space) for ``task`` (the caller's: its trigger force, and its force,
    friction and wall unless given): pressing the scenario's desired force (None: the
    task's) with the friction coefficient and on the wall normal given (None: the task's;
    a wall normal the model does not simulate is refused, InvalidValue)."""
    sc = (scenario or Scenario()).check()
    F_d, mu, n = task_contact(task, sc.desired_force_N, friction_coefficient, wall_normal)
    trigger = float(task.trigger_force_N)
    design = robot.design
    plat = design.platform
    q_c = contact_configuration(robot, q_contact)
    wb = whole_body(robot)
    rotors = robot_rotors(robot)
    g = float(np.linalg.norm(wb.model.gravity.linear))
    com, J = wb.com_and_inertia(q_c)
    ctrl = Controller3D(wb.mass_kg, com, J, rotors, g, gains)
    q0 = wb.configuration(np.zeros(3), [0.0, 0.0, 0.0, 1.0], q_c)
    pin.framesForwardKinematics(wb.model, wb.data, q0)
    tip0 = np.array(wb.data.oMf[wb.ee_frame_id].translation)
    wall = make_wall(robot, tip0 + sc.gap_m * n, n, mu)
    plant = make_plant(robot, wb, rotors, q_c, wall)
    static = static_check(wb, rotors, q_c, F_d, mu, plant.kp, plant.servo_limit,
                          wall.preload_N, in_application_space, n)
    if sc.start_in_contact:
        return _from_equilibrium(robot, sc, wb, plant, ctrl, wall, F_d, q_c, rotors, plat,
                                 static, trigger)
    hover = ctrl.thrusts(np.array([wb.mass_kg * g, 0.0, 0.0, 0.0]))
    plant.T_cmd = hover
    y = plant.state(q0, np.zeros(wb.nv), hover)
    return _loop(robot, sc, wb, plant, ctrl, y, wall, F_d, q_c, rotors, plat, trigger,
                 static=static)


def _from_equilibrium(robot, sc, wb, plant, ctrl, wall, F_d, q_c, rotors, plat, static,
                      trigger_force_N: float):
    """Start at rest in contact: the arm deflected by its servo torques (the converged
    fixed point of q = q_ref − τ(q) / K_p), the body at the equilibrium pitch with the pad
    unloaded (no friction load at rest: μ = 0 in the equilibrium), the wall where the
    tool presses F_d, the rotors at their equilibrium thrusts; then hold and retract."""
    eq = deflected_equilibrium(wb, rotors, q_c, F_d, 0.0, plant.kp, wall.normal)
    q0 = wb.configuration(np.zeros(3), pitch_quaternion(eq.pitch_rad), eq.config_rad)
    pin.framesForwardKinematics(wb.model, wb.data, q0)
    tip = np.array(wb.data.oMf[wb.ee_frame_id].translation)
    # the tip just inside the wall when F_d is the preload (δ = 0 is no contact)
    delta = max((F_d - wall.preload_N) / wall.series_stiffness_N_per_m, 1e-12)
    wall = replace(wall, point_m=tip - delta * wall.normal)
    set_wall(plant, wall)
    T = np.asarray(eq.rotor_thrusts_N)
    plant.T_cmd = T
    y = plant.state(q0, np.zeros(wb.nv), T)
    sc = replace(sc, hover_s=0.0, press_s=0.0)
    return _loop(robot, sc, wb, plant, ctrl, y, wall, F_d, q_c, rotors, plat,
                 trigger_force_N, start=(3, tip, F_d), static=static)


def _loop(robot, sc, wb, plant, ctrl, y, wall, F_d, q_c, rotors, plat,
          trigger_force_N: float, start=None, static=None, touchdown=None,
          stop_at_first_cause: bool = False) -> Scenario3DResult:
    """The fixed-step loop: controller at its rate, RK4 in between; then the summary.
    ``trigger_force_N``: the task's trigger, N (the approach ends at it).
    ``start`` = (phase, tip touch point, touch force) starts in contact; ``touchdown`` =
    (InitialState, wall x) marks a touch-down run (:mod:`.touchdown`);
    ``stop_at_first_cause`` ends the run at the first control instant after a cause holds
    (a map needs what broke first, not the rest of a failed run)."""
    step_s = plant.stable_step()
    every = max(1, int(round(1.0 / (ctrl.g.control_rate_hz * step_s))))
    Tc = every * step_s
    run = _Run(sc, wb, plant, ctrl, wall, F_d, float(trigger_force_N),
               plat.propeller_radius_m, float(plat.pitch_rate_limit_rad_per_s))
    run.static, run.step = static, step_s
    if start is not None:
        run.phase, run.tip_touch, run.F_touch = start[0], start[1].copy(), start[2]
        run.touch = run.first_touch = 0.0
        run.start = "equilibrium"
    if touchdown is not None:
        run.start = "touchdown"
        run.initial_state = touchdown[0].to_dict()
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
            run.record(t, q, T, T_cmd, last, e_att, y)
            if stop_at_first_cause and any(run.flags.values()):
                run.stopped = True  # what broke first is known; the end is not judged
                break
        run.watch(t, last, v[3:6])
        y = rk4_step_array(plant.rhs, y, step_s, k1)
        qx, qy, qz, qw = y[3:7].tolist()
        norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
        t += step_s
        step += 1
        R = last["R"]
        # a NaN fails every comparison: `not norm > 0` and `not speed <= limit` catch it
        if (not norm > 0.0 or not math.isfinite(float(y.sum()))
                or abs(math.atan2(R[0, 2], R[2, 2])) > DIVERGED_PITCH_RAD
                or not float(np.abs(v[:6]).max()) <= DIVERGED_SPEED):
            diverged = True
            break
        y[3:7] *= 1.0 / norm
    return summarise(robot, sc, run, diverged, F_d, q_c, rotors, plant, wall, plat)


def contact_configuration(robot: Robot, q_contact) -> np.ndarray:
    """The contact configuration the 3-D runs press at (rad): the assessment's contact pose,
    given by the caller; checked against the joint limits."""
    if q_contact is None:
        raise InvalidValue("q_contact", None, "the 3-D runs need the contact configuration "
                           "(the assessment's contact pose, Assessment.contact_config)")
    return robot.require_within_limits(np.asarray(q_contact, dtype=float), "q_contact")


def rest_equilibrium(robot: Robot, force_N: float, q_contact=None,
                     friction_coefficient: float = 0.0) -> Equilibrium3D:
    """The static contact equilibrium of ``robot`` with its arm where the servos hold it,
    pressing ``force_N`` (N) with friction ``friction_coefficient`` · F downward (0: the
    state the scenario's ``start_in_contact`` starts from, the pad unloaded)."""
    q_c = contact_configuration(robot, q_contact)
    wb = whole_body(robot)
    rotors = robot_rotors(robot)
    kp = Plant3D(wb, rotors, servo_peak_limits(robot), q_c).kp
    return deflected_equilibrium(wb, rotors, q_c, force_N, friction_coefficient, kp)
