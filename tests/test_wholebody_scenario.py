"""The 3-D scenario reaches and holds the task force (issue 11), and the library and CLI
agree on the default contact law."""

from __future__ import annotations

import inspect

import helpers
import numpy as np
import pytest

from amdesign.cli.simulate_cmd import simulate_command
from amdesign.design import default_design, design_from_dict
from amdesign.fullsystem.causes import Cause
from amdesign.fullsystem.wholebody.scenario import FORCE_TOLERANCE, Scenario, run_scenario
from amdesign.robot import robot_from_design

SHORT = dict(hover_s=0.1, gap_m=0.02, press_s=2.0, hold_s=4.0, retract_s=0.0)


@pytest.fixture(scope="module")
def strong():
    """The default design with servos whose rated torque holds the task's 8.5 N (the
    paper's servos, derated from stall, hold 0.56 N)."""
    d = default_design().model_dump()
    d["arm"]["servos"] = ["Dynamixel XM540-W270", "Dynamixel XM540-W270",
                          "Dynamixel MX-64AT"]
    return robot_from_design(design_from_dict(d))


def test_force_loop_reaches_and_holds_the_task_force(strong):
    """Touch, press, hold 4 s at the task's 8.5 N and μ = 3.5/6: the force loop ends within
    2 % of 8.5 N; the tool slides less than the slip tolerance in the press and the hold
    (1.1 mm just after the touch with the servos saturating at their peak ratings, which
    pass more of the vehicle's motion to the tip than the 0.2 × stall limit did), the
    friction stays at or below μ F_n, and the run itself adds no cause to what the
    statics rule out (the front rotors would need 10.6 N of 10.5 N at rest with μ F
    downward: the planar equilibrium's conservative friction)."""
    res = run_scenario(strong, Scenario(controller="force", **SHORT),
        q_contact=helpers.q_contact(strong), task=strong.design.task)
    assert res.desired_force_N == pytest.approx(8.5)
    assert strong.design.task.friction_coefficient == pytest.approx(3.5 / 6)
    assert res.final_normal_force_N == pytest.approx(8.5, rel=FORCE_TOLERANCE)
    s = res.series
    pressing = (s["phase"] == 2) | (s["phase"] == 3)
    assert pressing.any()
    assert not res.slip and 0.0 <= res.slip_distance_m < res.slip_tolerance_m
    ratio = s["tangential_force"][pressing] / (3.5 / 6 * s["normal_force"][pressing])
    assert float(np.max(ratio)) <= 1.0 + 1e-4  # Coulomb: never above μ F_n
    assert res.touch_slip_distance_m < res.slip_tolerance_m  # the pad's skid at the touch
    assert set(res.causes) == set(res.static_causes)
    assert not res.collisions


def test_paper_law_is_named_when_it_falls_short(strong):
    """The paper's law (a 1 rad/s position loop on the tool) needs seconds to settle: after
    a 0.5 s press and a 0.3 s hold it is short, and the summary says so instead of passing
    a short force."""
    res = run_scenario(strong, Scenario(controller="paper", hover_s=0.1, gap_m=0.02,
                                        press_s=0.5, hold_s=0.3, retract_s=0.0),
                       q_contact=helpers.q_contact(strong), task=strong.design.task)
    short = abs(res.final_normal_force_N - 8.5) > FORCE_TOLERANCE * 8.5
    assert short == (Cause.FORCE_NOT_REACHED in res.causes)
    assert short


def test_library_and_cli_default_contact_law_agree():
    """`amdesign simulate --model 3d` without --controller runs Scenario()'s law."""
    default = inspect.signature(simulate_command).parameters["controller"].default
    assert default is None  # the CLI defers to the library for 3d
    assert Scenario().controller == Scenario.controller == "force"


def _finite_json(res) -> dict:
    """The summary as JSON: no NaN or inf anywhere (json refuses them)."""
    import json

    return json.loads(json.dumps({k: v for k, v in res.to_dict().items() if k != "series"},
                                 allow_nan=False))


@pytest.mark.parametrize("example,force,expected", [
    ("borinot", 8.5, {"thrust_below_zero"}),  # the rear rotors would have to pull
    ("hextilt", None, {"wall_unreachable", "force_below_preload"}),  # 1 N < 2 N preload
    ("borinot", None, set()),  # its own 3 N task: the statics hold
])
def test_examples_name_their_static_limits_before_the_run(example, force, expected):
    """Borinot and hextilt (examples/*.toml): what the static equilibrium at the desired
    force rules out is named before the run (``static_causes``, also in ``causes``); the
    summary stays finite whatever the run does."""
    from pathlib import Path

    from amdesign.design import load_design

    path = Path(__file__).resolve().parents[1] / "examples" / f"{example}.toml"
    robot = robot_from_design(load_design(path))
    res = run_scenario(robot, Scenario(hover_s=0.1, gap_m=0.02, press_s=0.4, hold_s=0.3,
                                       retract_s=0.0, desired_force_N=force),
                       q_contact=helpers.q_contact(robot),
                       in_application_space=helpers.assessment(robot).contact.in_application_space,
                           task=robot.design.task)
    doc = _finite_json(res)
    assert expected <= set(doc["static_causes"]) <= set(doc["causes"])
    if not expected:
        assert doc["static_causes"] == []
        assert Cause.DIVERGED not in res.causes and res.final_normal_force_N > 0.0
    eq = doc["static_equilibrium"]
    assert len(eq["rotor_thrusts_N"]) == res.rotor_count
    held = doc["static_holdable_force_N"]
    limited = expected & {"thrust_below_zero", "thrust_above_limit", "servo_torque"}
    assert (held is not None) == bool(limited)
    if held is not None:  # the largest force the rotors hold: below the task's, and held
        assert 0.0 < held < res.desired_force_N
        again = run_scenario(robot, Scenario(hover_s=0.0, gap_m=0.02, press_s=0.0,
                                             hold_s=0.0, retract_s=0.0,
                                             desired_force_N=held),
                             q_contact=helpers.q_contact(robot), task=robot.design.task)
        assert not limited & set(again.static_causes)


def test_the_step_follows_the_coupled_modes_and_the_energy_balance_shows_why(robot):
    """The step comes from the plant linearised with the servos, the tool pad and the
    light tip coupled: on the default design the servos (saturating at their peak
    ratings) against the held tip give a real pole near −850 /s, outside RK4's stability
    region at 4 ms, so the run takes 2 ms. Forced to 4 ms the integrator pumps energy into
    the arm and the energy balance shows it (a residual of the order of every term);
    at 2 ms and 1 ms the balance closes to < 1e-3 of its scale and the two steps agree."""
    from amdesign.fullsystem.cases import CASE_A
    from amdesign.fullsystem.wholebody import plant as plant3d
    from amdesign.fullsystem.wholebody.touchdown import run_touchdown, touchdown_start

    st = touchdown_start(robot, CASE_A, duration_s=0.6, q_contact=helpers.q_contact(robot),
                         task=robot.design.task)
    assert st.plant.stable_step() == 0.002
    lam = st.plant._modes(False, False)
    assert float(np.min(lam.real)) * 0.004 < -2.785  # RK4's real-axis bound
    runs = {}
    original = plant3d.Plant3D.stable_step
    try:
        for h in (0.004, 0.002, 0.001):
            plant3d.Plant3D.stable_step = lambda self, steps=None, h=h: h
            runs[h] = run_touchdown(robot, CASE_A, duration_s=0.6,
                q_contact=helpers.q_contact(robot), task=robot.design.task)
    finally:
        plant3d.Plant3D.stable_step = original
    bad, good, fine = (runs[h].energy_balance for h in (0.004, 0.002, 0.001))
    assert bad["relative_residual"] > 0.3
    assert good["relative_residual"] < 1e-3 and fine["relative_residual"] < 1e-3
    # the unresolved run says so: its numbers are not the design's (before: its FAILs read
    # as physics); the resolved ones do not
    assert "not_resolved" in runs[0.004].causes and not runs[0.004].feasible
    assert runs[0.004].cause_details["not_resolved"]["where"] == (
        f"energy balance off by {bad['relative_residual']:.2g} of its largest term at a 4 ms "
        "step")
    assert all("not_resolved" not in runs[h].causes for h in (0.002, 0.001))
    # and its verdict says so first, judging none of its physics (no servo peak findings)
    from amdesign.verdict.simulations import run_3d_findings

    (only,) = run_3d_findings(runs[0.004], 1.5, "the 3-D touch-down", list(robot.joint_names))
    assert only.message.startswith("The 3-D touch-down: not resolved: the integration at "
                                   "4 ms leaves its energy balance off by ")
    assert only.level == ("FAIL" if runs[0.004].static_causes else "WARN")
    assert len(run_3d_findings(runs[0.002], 1.5, "x", list(robot.joint_names))) > 1
    # the table's verdict and an envelope's point lead with it too (review: a map coloured
    # the point by its physical cause and the approach search could pick it)
    from amdesign.fullsystem.causes import run_verdict_text
    from amdesign.fullsystem.wholebody.envelope import UNRESOLVED_MARGIN, outcome_of

    r = runs[0.004]
    assert run_verdict_text(r.feasible, r.causes, r.run_causes, r.static_causes).startswith(
        "not resolved (its energy does not balance): shown, not judged: ")
    point = outcome_of(robot, CASE_A, r, robot.design.task)
    assert point.first_cause == "not_resolved" and point.margin == UNRESOLVED_MARGIN
    resolved = outcome_of(robot, CASE_A, runs[0.002], robot.design.task)
    assert resolved.first_cause != "not_resolved" and UNRESOLVED_MARGIN < resolved.margin
    assert runs[0.002].final_normal_force_N == pytest.approx(runs[0.001].final_normal_force_N,
                                                             rel=2e-3)


def test_hold_is_damped_linearised(strong):
    """The closed loop linearised about the 8.5 N hold (one control period of plant and
    controller, central differences): every mode below 30 rad/s has ζ > 0.15 (the pitch
    about the tool at ~5 rad/s had ζ = 0.04 with the earlier kd_f = 6, ki_f = 9)."""
    from amdesign.fullsystem.integrate import rk4_step_array
    from amdesign.fullsystem.wholebody import scenario as sc_mod
    from amdesign.fullsystem.wholebody.scenario_run import _Run

    captured = {}

    def capture(robot, sc, wb, plant, ctrl, y, wall, F_d, q_c, rotors, plat, trigger_force_N,
                start=None, static=None, touchdown=None):
        captured.update(sc=sc, wb=wb, plant=plant, ctrl=ctrl, y=y, wall=wall, tip=start[1])
        return None

    original = sc_mod._loop
    sc_mod._loop = capture
    try:
        run_scenario(strong, Scenario(start_in_contact=True, hold_s=1.0, retract_s=0.0),
                     q_contact=helpers.q_contact(strong), task=strong.design.task)
    finally:
        sc_mod._loop = original
    c = captured
    plant, ctrl = c["plant"], c["ctrl"]
    step = plant.stable_step()
    every = round(1.0 / (ctrl.g.control_rate_hz * step))
    Tc = every * step

    def period(z):
        y = z[:-1].copy()
        run = _Run(c["sc"], c["wb"], plant, ctrl, c["wall"], 8.5, 2.5, 0.2)
        run.phase, run.tip_touch, run.F_touch = 3, c["tip"].copy(), 8.5
        run.touch = run.first_touch = 0.0
        run.start, run.force_integral = "equilibrium", z[-1]
        plant.rhs(y, True)
        q, v, _ = plant.split(y)
        plant.T_cmd, _ = run.control(0.0, Tc, q, v, plant.last)
        for _ in range(every):
            y = rk4_step_array(plant.rhs, y, step)
        y[3:7] /= np.linalg.norm(y[3:7])
        return np.concatenate([y, [run.force_integral]])

    z = np.concatenate([c["y"], [0.0]])
    for _ in range(300):  # settle onto the discrete fixed point
        z = period(z)
    n, eps = z.size, 1e-7
    A = np.column_stack([(period(z + e) - period(z - e)) / (2 * eps)
                         for e in np.eye(n) * eps])
    s = np.log(np.linalg.eigvals(A).astype(complex)) / Tc
    slow = s[(np.abs(s) > 0.5) & (np.abs(s) < 30.0) & (s.imag > 0.1)]
    assert slow.size > 0
    zeta = -slow.real / np.abs(slow)
    assert float(zeta.min()) > 0.15


def test_a_stiffer_arm_takes_a_smaller_step_and_balances(borinot):
    """borinot's servos against its light arm give poles beyond RK4's bound at 2 ms
    (−1920 /s; the bound −2.785 / h is −1390 /s): the run takes 1 ms, its energy balance
    closes (before: 2 ms, the last step offered, a residual of the order of every term and
    rotor demands of hundreds of N read as the design's)."""
    from amdesign.fullsystem.cases import CASE_A
    from amdesign.fullsystem.wholebody.touchdown import run_touchdown, touchdown_start

    q = helpers.q_contact(borinot)
    st = touchdown_start(borinot, CASE_A, duration_s=0.4, q_contact=q, task=borinot.design.task)
    lam = st.plant._modes(False, False)
    assert float(np.min(lam.real)) * 0.002 < -2.785  # outside RK4's bound at 2 ms
    assert st.plant.stable_step() == 0.001
    res = run_touchdown(borinot, CASE_A, duration_s=0.4, q_contact=q, task=borinot.design.task)
    assert res.step_s == 0.001
    assert res.energy_balance["relative_residual"] < 1e-3 and "not_resolved" not in res.causes


def test_a_blow_up_that_diverges_is_not_resolved_and_says_so(robot):
    """A step far outside RK4's region (40 ms) blows the run up until it diverges: the
    energy balance over its recorded rows says the integration, not the design, did it
    (review: the divergence skipped the balance check, and its rotor demands read as
    physics); margins and the envelope's words say 'not resolved'."""
    from amdesign.fullsystem.cases import CASE_A
    from amdesign.fullsystem.wholebody import plant as plant3d
    from amdesign.fullsystem.wholebody.envelope import (
        UNRESOLVED_MARGIN,
        margin_text,
        outcome_of,
    )
    from amdesign.fullsystem.wholebody.touchdown import run_touchdown

    original = plant3d.Plant3D.stable_step
    try:
        plant3d.Plant3D.stable_step = lambda self, steps=None: 0.04
        res = run_touchdown(robot, CASE_A, duration_s=3.0, q_contact=helpers.q_contact(robot),
                            task=robot.design.task)
    finally:
        plant3d.Plant3D.stable_step = original
    assert "diverged" in res.causes and "not_resolved" in res.causes
    assert res.causes[0] == "not_resolved"  # first in ORDER
    point = outcome_of(robot, CASE_A, res, robot.design.task)
    assert point.margin == UNRESOLVED_MARGIN and "resolution" not in point.margins
    assert margin_text(point.margin) == "— (not resolved)" and margin_text(0.1234) == "0.123"
