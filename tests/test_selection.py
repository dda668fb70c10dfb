"""Servo selection: linear mass model exactness, MILP vs brute force, verification."""

from __future__ import annotations

import itertools

import helpers
import numpy as np
import pytest

from amdesign.robot import example_robot_urdf, load_robot
from amdesign.servos import get_servo, load_catalogue
from amdesign.sizing.loads import (
    make_load_case,
    torques,
)
from amdesign.sizing.selection import (
    _milp,
    brute_force_selection,
    required_lower_bound,
    select_servos,
    solve_selection,
    with_servos,
)
from amdesign.sizing.selection_model import selection_model
from amdesign.workspace.application import application_space


@pytest.fixture(scope="module")
def app_set(robot):
    return application_space(robot, robot.design.task, 4000, seed=3).configs


def test_gravity_is_affine_in_servo_masses(robot, app_set):
    """The linear model's gravity equals Pinocchio's on the rebuilt robot (servos swapped)."""
    load = make_load_case(robot, robot.design.task)
    model = selection_model(robot, app_set, load)
    names = ["Dynamixel XM540-W270", "Dynamixel MX-64AT", "Dynamixel XM430-W350"]
    rebuilt = with_servos(robot, names)
    m = np.array([get_servo(n).mass_kg for n in names])
    g_rebuilt = torques(rebuilt, app_set, load).gravity
    np.testing.assert_allclose(model.gravity(m), g_rebuilt, atol=1e-10)
    # servo k loads joints i < k only: column k of A is zero on rows >= k
    for k in range(3):
        assert np.all(model.A[:, k:, k] == 0.0)
    assert rebuilt.arm_mass_kg - robot.arm_mass_kg == pytest.approx(float(np.sum(m - model.m0)))


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_milp_equals_brute_force(robot, app_set, seed):
    rng = np.random.default_rng(seed)
    cat = list(load_catalogue())
    pick = rng.choice(len(cat), size=7, replace=False)
    sub = [cat[i] for i in sorted(pick)] + [get_servo("Dynamixel XM540-W270")]  # keep feasible
    scale = float(rng.uniform(0.3, 1.0))
    # up to the default task (8.5 N, μF = 4.96 N): some servos cannot carry it at the peak
    load = helpers.load_case(robot, force_N=8.5 * scale, friction_force_N=4.96 * scale)
    model = selection_model(robot, app_set, load)
    choice, _, _ = solve_selection(model, sub)
    best, best_mass = brute_force_selection(model, sub)
    assert (choice is None) == (best is None)
    mass = np.array([s.mass_kg for s in sub])
    tau = np.array([s.peak_torque_Nm for s in sub])
    assert mass[choice].sum() == pytest.approx(best_mass, abs=1e-12)
    assert np.all(tau[choice] >= model.required(mass[choice]) - 1e-9)


def test_milp_infeasible_matches_brute_force(robot, app_set):
    weak = [get_servo("TowerPro MG90S"), get_servo("Hitec HS-5055MG")]
    load = make_load_case(robot, robot.design.task)
    model = selection_model(robot, app_set, load)
    choice, _, _ = solve_selection(model, weak)
    best, _ = brute_force_selection(model, weak)
    assert choice is None and best is None
    sel = select_servos(robot, app_set, load, catalogue=weak)
    assert not sel.feasible and sel.joints == []
    # even the lightest arm needs more at joint 1 than the strongest of the two gives
    assert "no catalogue servo's peak rating reaches" in sel.message and "joint 1" in sel.message


def test_select_full_catalogue_verified(robot, app_set):
    load = helpers.load_case(robot, force_N=1.5)
    sel = select_servos(robot, app_set, load)
    assert sel.feasible and sel.verified
    assert sel.model_error_Nm < 1e-9
    assert sel.arm_mass_kg == pytest.approx(sel.arm_mass_model_kg, abs=1e-9)
    for j in sel.joints:
        assert j.ok and j.margin >= sel.safety_factor - 1e-9
    # least mass: no single-joint swap to a lighter servo keeps every joint feasible
    model = selection_model(robot, app_set, load)
    cat = list(load_catalogue())
    names = sel.servos
    for k in range(3):
        for s in cat:
            if s.mass_kg < get_servo(names[k]).mass_kg:
                trial = [get_servo(n) for n in names]
                trial[k] = s
                m = np.array([t.mass_kg for t in trial])
                tau = np.array([t.peak_torque_Nm for t in trial])
                assert np.any(tau < model.required(m) - 1e-9)


def test_select_on_a_urdf_adds_the_servo_masses_at_the_joints():
    """A URDF keeps its link masses; each servo is a point mass at its joint's origin. The
    re-massed model's CoM is the hand-weighted mean of the old CoM and those points."""
    from amdesign.design import default_design
    from amdesign.sizing.selection import with_added_servo_masses

    light = default_design().with_task(force_N=1.0, trigger_force_N=0.5)
    robot = load_robot(example_robot_urdf("borinot_description/urdf/borinot_flying_arm_2.urdf"),
                       "flying_arm_2__ee", design=light)
    q = np.array([0.4, -0.7])
    m = np.array([0.05, 0.02])
    heavier = with_added_servo_masses(robot, m)
    m0 = robot.total_mass_kg()
    assert heavier.total_mass_kg() == pytest.approx(m0 + m.sum(), abs=1e-12)
    points = [robot.joint_placement(q, n).translation for n in robot.joint_names]
    expected = (m0 * robot.com(q) + sum(mk * p for mk, p in zip(m, points, strict=True))) \
        / (m0 + m.sum())
    np.testing.assert_allclose(heavier.com(q), expected, atol=1e-12)
    sel = select_servos(robot, np.array([q, -q]), make_load_case(robot, robot.design.task))
    assert sel.feasible, sel.message
    assert sel.model_error_Nm < 1e-9 and "URDF link masses kept" in sel.message


@pytest.mark.parametrize("force", [1.5, 8.5])
def test_required_lower_bound_holds_for_every_combination(robot, app_set, force):
    """The bound that skips the MILP is below what every catalogue combination needs."""
    cat = list(load_catalogue())[:8]
    mass = np.array([s.mass_kg for s in cat])
    model = selection_model(robot, app_set, helpers.load_case(robot, force_N=force))
    bound = required_lower_bound(model, (float(mass.min()), float(mass.max())))
    need = np.array([model.required(mass[list(c)]) for c in
                     itertools.product(range(len(cat)), repeat=3)])
    assert np.all(need >= bound[None, :] - 1e-12)
    assert np.all(need.min(axis=0) <= bound * 1.5)  # and not vacuous


def test_skipped_milp_is_infeasible(robot, app_set):
    """At five times the default task's force and friction the bound proves no catalogue
    servo holds it; the MILP itself (every configuration a row) agrees."""
    cat = list(load_catalogue())
    model = selection_model(robot, app_set, helpers.load_case(robot, force_N=42.5,
                                                              friction_force_N=24.8))
    mass = np.array([s.mass_kg for s in cat])
    bound = required_lower_bound(model, (float(mass.min()), float(mass.max())))
    assert np.any(bound > max(s.peak_torque_Nm for s in cat))
    assert solve_selection(model, cat) == (None, 0, 0)
    every = [set(range(model.configs.shape[0]))] * 3
    assert _milp(model, cat, every) is None


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_enumeration_equals_highs(robot, app_set, seed, monkeypatch):
    """Each round's enumeration (the default below ENUMERATE_MAX combinations) finds a
    choice as light as HiGHS's on the same rounds, on seeded sub-catalogues and loads;
    among equally light ones it takes the strongest."""
    import amdesign.sizing.selection as selection

    rng = np.random.default_rng(10 + seed)
    cat = list(load_catalogue())
    sub = [cat[i] for i in sorted(rng.choice(len(cat), size=12, replace=False))]
    sub.append(get_servo("Dynamixel XM540-W270"))
    load = helpers.load_case(robot, force_N=float(rng.uniform(0.5, 1.5)),
                          friction_force_N=float(rng.uniform(0.0, 0.9)))
    model = selection_model(robot, app_set, load)
    mass = np.array([s.mass_kg for s in sub])
    tau = np.array([s.peak_torque_Nm for s in sub])
    fast, _, _ = solve_selection(model, sub)
    monkeypatch.setattr(selection, "ENUMERATE_MAX", 0)
    highs, _, _ = solve_selection(model, sub)
    assert (fast is None) == (highs is None)
    if fast is not None:
        assert mass[fast].sum() == pytest.approx(mass[highs].sum(), abs=1e-12)
        assert np.all(tau[fast] >= model.required(mass[fast]) - 1e-9)
        assert tau[fast].sum() >= tau[highs].sum() - 1e-12 or \
            mass[fast].sum() < mass[highs].sum() - 1e-12


def test_enumeration_breaks_ties_by_strength(robot, app_set):
    """Two servos of equal mass: the stronger one is taken wherever either would do."""
    from dataclasses import replace

    strong = get_servo("Dynamixel XM540-W270")
    twin = replace(strong, name="weaker twin", peak_torque_Nm=0.9 * strong.peak_torque_Nm,
                   continuous_torque_Nm=0.9 * strong.continuous_torque_Nm)
    assert twin.mass_kg == strong.mass_kg and twin.peak_torque_Nm < strong.peak_torque_Nm
    light = get_servo("Dynamixel XL330-M288")
    model = selection_model(robot, app_set, helpers.load_case(robot, force_N=8.5,
                                                           friction_force_N=4.96))
    alone, _, _ = solve_selection(model, [twin, light])  # the twin would do somewhere
    assert alone is not None and 0 in alone
    for cat in ([twin, strong, light], [strong, twin, light]):
        choice, _, _ = solve_selection(model, cat)
        assert choice is not None
        assert "weaker twin" not in [cat[k].name for k in choice]
