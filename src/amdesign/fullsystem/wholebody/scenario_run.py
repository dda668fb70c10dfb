"""One run of the 3-D contact scenario (:mod:`.scenario`): its phase logic, the contact
controller's references at each control instant, and what it records and watches.

Phases 0–4: hover, approach, press, hold, retract. The contact law runs from the first
touch (the tool reads a force) through the hold: the tangential channels regulate the tool
tip to its first-touch point (tool-point control), the wall-normal channel is the law of
:mod:`.control` with the trigger force as its reference until the trigger fires, then
the press's smoothstep to the desired force; the contact attitude gains blend in over
:data:`CONTACT_BLEND_S` from the first touch.

What a run records is what the plant applied: the rotor thrusts (lagged, saturated) beside
the controller's demand, the servo torques after saturation at the peak rating beside
their demand, every body that reached the wall (the first instant, the deepest, the
largest force), and the energy budget at each control instant (:mod:`.plant`). Each cause
keeps the instant it first held and the value that broke its limit (``details``).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from amdesign.fullsystem.causes import SLIP_TOLERANCE_M, Cause
from amdesign.fullsystem.wholebody.contact import Wall
from amdesign.fullsystem.wholebody.control import Controller3D
from amdesign.fullsystem.wholebody.freeflyer import cross3
from amdesign.fullsystem.wholebody.plant import ENERGY_FLOWS, STEPS_S, Plant3D
from amdesign.fullsystem.wholebody.rotors import induced_power_W

if TYPE_CHECKING:
    from amdesign.fullsystem.wholebody.scenario import Scenario

STEP_S = STEPS_S[-1]
"""The smallest integration step, s (a run sets its own, :meth:`.plant.Plant3D.stable_step`)."""
CONTACT_BLEND_S = 0.8
"""Time over which the contact attitude gains (:meth:`.control.Controller3D.contact_gains`)
blend in from the first touch, s: the tool pivots the vehicle from the instant it touches;
an abrupt switch (×3.6 stiffness, ×6.8 damping in pitch) puts a thrust spike above the
rotor limit, and blending over the whole press (the earlier rule) left the lightly damped
free-flight attitude about the tip (ζ 0.28 at 3.9 rad/s) through the low-force part of the
press, where the tool slid."""
INTEGRAL_SHARE = 0.2
"""Anti-windup: the force loop's integral term is held within ±20 % of the desired force
(it removes a bias, it does not push the press; an arm that gives way cannot wind it up)."""

class _Run:
    """Phase logic, references and recording of one scenario run."""

    def __init__(self, sc: Scenario, wb, plant: Plant3D, ctrl: Controller3D, wall: Wall,
                 F_d: float, trigger: float, propeller_radius_m: float,
                 rate_limit_rad_s: float = math.inf) -> None:
        self.sc, self.wb, self.plant, self.ctrl, self.wall = sc, wb, plant, ctrl, wall
        self.F_d, self.trigger, self.radius = F_d, trigger, propeller_radius_m
        self.phase, self.t_phase, self.touch = 0, 0.0, None
        self.p_ref = np.zeros(3)
        self.tip_touch = np.zeros(3)
        self.F_touch = trigger
        self.flags = dict.fromkeys(Cause, False)
        self.rows: list[tuple] = []  # one tuple of RECORDED's values per control instant
        self.arrays: dict[str, list] = {"T": [], "T_demand": [], "tau": [], "tau_demand": [],
                                        "q": []}
        self.pitch_rate_max = 0.0
        self.slip_distance = 0.0  # slid in the press and the hold, m
        self.touch_slip_distance = 0.0  # slid from the first touch to the trigger, m
        self.force_integral = 0.0  # ∫(F_ref − F̂_n) dt over the contact phases, N·s
        self.static = None  # the StaticCheck of the run (:mod:`.precheck`)
        self.step = STEP_S  # the integration step of the run, s
        self.first_touch: float | None = None  # the first instant with F_n > 0, s
        self.start = "scenario"  # or "equilibrium" (at rest in contact), "touchdown"
        self.judge_force = True  # the final force counts for the verdict
        self.initial_state: dict | None = None  # a touch-down run's InitialState
        self.details: dict[Cause, dict] = {}  # per cause: first instant, what broke
        self.collisions: dict[int, dict] = {}  # per body in the wall: name, time, depth
        self.min_clearance = math.inf  # the bodies' smallest distance to the wall, m
        self.stopped = False  # ended at its first cause (an envelope's point)
        self.max_elastic_force = 0.0  # the tool spring's largest elastic force, N
        self.rate_limit = float(rate_limit_rad_s)

    @property
    def in_contact(self) -> bool:
        """Under the contact law: from the first touch (the tool reads a force) through
        the hold."""
        return self.phase in (2, 3) or (self.phase == 1 and self.first_touch is not None)

    def advance_phase(self, t: float, F_n: float, p: np.ndarray, p_tip: np.ndarray) -> bool:
        """Move to the next phase when its condition holds; False when the run ends."""
        sc, ph, dt = self.sc, self.phase, t - self.t_phase
        if ph == 0 and t >= sc.hover_s:
            self.phase, self.t_phase = 1, t
        elif ph == 1 and F_n >= self.trigger:
            self.phase, self.t_phase, self.touch = 2, t, t
            if self.first_touch is None:
                self.first_touch, self.tip_touch = t, p_tip.copy()
            self.F_touch = F_n
        elif ph == 1 and F_n > 0.0 and self.first_touch is None:
            self.first_touch, self.tip_touch = t, p_tip.copy()
        elif ph == 1 and dt > sc.approach_timeout_s:
            self.flag(Cause.NO_TOUCH, t)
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
        """The trigger force from the first touch to the trigger, then a smoothstep from
        the touch force to the desired force over the press, N."""
        if self.phase == 1:
            return self.trigger
        return self.F_touch + (self.F_d - self.F_touch) * self.press_progress(t)

    def press_progress(self, t: float) -> float:
        """Smoothstep of the press, 0 at the touch to 1 at its end (and in the hold)."""
        if self.phase == 3 or self.sc.press_s <= 0.0:
            return 1.0
        if self.phase == 1:
            return 0.0
        s = min(1.0, (t - self.t_phase) / self.sc.press_s)
        return s * s * (3.0 - 2.0 * s)

    def contact_blend(self, t: float) -> float:
        """How far the contact attitude gains are blended in, 0 to 1: linearly over
        :data:`CONTACT_BLEND_S` from the first touch, at least the press's smoothstep."""
        since = t - (t if self.first_touch is None else self.first_touch)
        ramp = min(1.0, since / CONTACT_BLEND_S)
        if self.start == "touchdown":  # the first touch is t = 0; the hold from there
            return ramp
        return max(self.press_progress(t), ramp)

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
        if self.in_contact:  # tool-point control: the tip holds its first-touch point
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
            ctrl.contact_gains(R.T @ (p_tip - p) - ctrl.c, self.contact_blend(t))
        else:
            ctrl.free_flight_gains()
            if self.phase in (1, 4):
                sign = 1.0 if self.phase == 1 else -1.0
                v_ref = sign * self.sc.approach_speed_m_s * wall.normal
                self.p_ref = self.p_ref + v_ref * Tc
            f_d = ctrl.thrust_vector(p, v_world, self.p_ref, v_ref, f_wall)
        r_tip = p_tip - (p + R @ ctrl.c)
        wrench, Rd = ctrl.wrench(R, omega, f_d, R.T @ cross3(r_tip, f_wall))
        c = (float(np.trace(Rd.T @ R)) - 1.0) / 2.0
        if c > 1.0:  # clipped as np.clip would (a NaN passes), at a scalar's cost
            c = 1.0
        elif c < -1.0:
            c = -1.0
        e_att = float(np.arccos(c))
        return ctrl.thrusts(wrench), e_att

    def flag(self, cause: Cause, t: float, **detail) -> None:
        """Set ``cause``, keeping its first instant (s) and what broke the limit there
        (``value``, ``limit``, ``unit``, ``where``; the largest value is kept after)."""
        self.flags[cause] = True
        d = self.details.get(cause)
        if d is None:
            self.details[cause] = {"time_s": float(t), **detail}
        elif "value" in detail and abs(detail["value"]) > abs(d.get("value", 0.0)):
            d.update({k: v for k, v in detail.items() if k != "time_s"})

    def record(self, t: float, q, T, T_cmd, last, e_att: float, y) -> None:
        """One control instant: the series (applied and demanded thrusts and servo
        torques, the energy budget), and the thrust and servo causes of the demand."""
        R = last["R"]
        rpy = pin.rpy.matrixToRpy(R)
        F_n = last["normal_force"]
        ref = self.tip_touch if self.in_contact else self.p_ref
        pos = last["p_tip"] if self.in_contact else q[:3]
        err = (ref - pos) - float((ref - pos) @ self.wall.normal) * self.wall.normal
        height = float(pos[2] - ref[2])
        values = (t, self.phase, q[0], q[1], q[2], height, rpy[0], rpy[1], rpy[2], F_n,
                  float(np.linalg.norm(last["f_world"] + F_n * self.wall.normal)),
                  float(last["slipping"]), float(np.linalg.norm(err)),
                  e_att, float(np.sum(induced_power_W(T, self.radius))))
        com = q[:3] + R @ self.ctrl.c
        stored = self.plant.stored_energy(y)
        flows = self.plant.energy_flows(y)
        self.rows.append((*values, com[0], com[2], *stored.values(), *flows.values()))
        if self.plant.collisions is not None:  # found by stored_energy, at y
            self.min_clearance = min(self.min_clearance, self.plant.clearance_m)
        dem = last["servo_demand"]
        for key, val in (("q", q), ("T", T), ("T_demand", T_cmd), ("tau_demand", dem),
                         ("tau", last["servo"])):
            self.arrays[key].append(np.array(val, dtype=float))
        limit = self.plant.rotors.thrust_limit_N
        i_hi, i_lo = int(np.argmax(T_cmd)), int(np.argmin(T_cmd))
        if T_cmd[i_hi] > limit:
            self.flag(Cause.THRUST_ABOVE_LIMIT, t, value=float(T_cmd[i_hi]), limit=limit,
                      unit="N", where=f"rotor {i_hi + 1}")
        if T_cmd[i_lo] < 0.0:
            self.flag(Cause.THRUST_BELOW_ZERO, t, value=float(T_cmd[i_lo]), limit=0.0,
                      unit="N", where=f"rotor {i_lo + 1}")
        if self.plant.na and self.plant.servo_enabled:
            over = np.abs(dem) - self.plant.servo_limit
            j = int(np.argmax(over))
            if over[j] > 0.0:
                self.flag(Cause.SERVO_TORQUE, t, value=float(abs(dem[j])),
                          limit=float(self.plant.servo_limit[j]), unit="N·m",
                          where=f"joint {j + 1}")

    def watch(self, t: float, last, omega) -> None:
        """Contact-phase flags, collisions and the pitch rate, every step."""
        F_n = last["normal_force"]
        self.max_elastic_force = max(self.max_elastic_force, float(last["elastic_force"]))
        if self.phase in (2, 3):
            if F_n <= 0.0 and t - (self.touch or 0.0) > 0.05:
                self.flag(Cause.CONTACT_LOST, t)
            if last["bottomed"]:
                self.flag(Cause.SPRING_BOTTOMED, t, value=float(F_n), unit="N")
        if self.in_contact and F_n > 0.0 and last["slipping"]:
            u = last["anchor_rate"]
            slid = math.sqrt(float(u @ u)) * self.step
            if self.phase == 1:  # the pad skids while the touch force builds up
                self.touch_slip_distance += slid
            else:
                self.slip_distance += slid
                if self.slip_distance > SLIP_TOLERANCE_M:
                    self.flag(Cause.SLIP, t, value=self.slip_distance,
                              limit=SLIP_TOLERANCE_M, unit="m")
        for i, depth, _, _, force in last["collisions"]:
            c = self.collisions.get(i)
            if c is None:
                body = self.plant.collisions.bodies[i]
                c = self.collisions[i] = {"body": body.name, "link": body.link,
                                          "time_s": float(t), "max_depth_m": 0.0,
                                          "max_force_N": 0.0}
                self.flag(Cause.COLLISION, t, where=body.name)
            c["max_depth_m"] = max(c["max_depth_m"], float(depth))
            c["max_force_N"] = max(c["max_force_N"], float(force))
        rate = abs(float(omega[1]))
        self.pitch_rate_max = max(self.pitch_rate_max, rate)
        if rate > self.rate_limit:
            self.flag(Cause.RATE_LIMIT, t, value=rate, limit=self.rate_limit, unit="rad/s")


def series_of(rows: list[tuple]) -> dict[str, np.ndarray]:
    """The recorded series of a run, {name: (N,) float array}, from its rows (one tuple of
    :data:`RECORDED`'s values per control instant)."""
    table = np.array(rows, dtype=float).reshape(len(rows), len(RECORDED))
    return {k: table[:, i].copy() for i, k in enumerate(RECORDED)}


RECORDED = ("t", "phase", "x", "y", "z", "height_error", "roll", "pitch", "yaw", "normal_force",
            "tangential_force", "slipping", "position_error", "attitude_error", "power_W",
            "com_x", "com_z", "kinetic_J", "potential_J", "tool_spring_and_pad_J",
            "joint_stops_J", "collision_springs_J", *ENERGY_FLOWS)
"""Series of a run; ``com_x``, ``com_z``: the whole-vehicle CoM (at the arm's reference
pose, carried by the body), world, m; the energies (J): stored (kinetic, potential from
z = 0, the tool's spring and pad, the joints' end stops, the collisions' springs) and the
flows since the start (:data:`.plant.ENERGY_FLOWS`)."""
