"""The 3-D plant's energy budget (issue 25, item 2): what each energy figure measures, and
that they balance."""

from __future__ import annotations

import helpers
import numpy as np
import pytest

from amdesign.fullsystem.cases import CASE_B
from amdesign.fullsystem.wholebody.plant import ENERGY_FLOWS
from amdesign.fullsystem.wholebody.scenario_result import STORED, energy_balance
from amdesign.fullsystem.wholebody.touchdown import run_touchdown


def test_a_touchdown_with_friction_balances_kinetic_potential_springs_and_losses(robot):
    """Case B on the default design, 0.8 s with the task's friction (the pad sticks, then
    slides): the tool's damper, the friction and the collisions only ever take energy
    (their integrals never decrease), the rotors supply it, the budget — Δ(kinetic +
    potential + tool spring and pad + joint stops + collision springs) = supplied by the
    rotors and servos − dissipated — closes to 2e-4 of its largest term (the residual is
    the integrator's error: 1.7e-4 J of 5 J on the default 3 s case B), and the summary's
    balance is the series' (the same numbers, the same sign convention)."""
    res = run_touchdown(robot, CASE_B, duration_s=0.8, q_contact=helpers.q_contact(robot),
                        task=robot.design.task)
    s = res.series
    for k in ("dissipated_by_tool_damper_J", "dissipated_by_friction_J",
              "dissipated_by_collisions_J"):
        assert np.all(np.diff(s[k]) >= -1e-12), k
    assert s["dissipated_by_friction_J"][-1] > 0.0 and res.slip_distance_m > 0.0
    assert s["supplied_by_rotors_J"][-1] > 0.0
    eb = res.energy_balance
    assert eb == energy_balance(s)
    stored = sum(s[k][-1] - s[k][0] for k in STORED)
    flows = {k: s[k][-1] - s[k][0] for k in ENERGY_FLOWS}
    by_hand = (stored - flows["supplied_by_rotors_J"] - flows["supplied_by_servos_J"]
               + flows["dissipated_by_tool_damper_J"] + flows["dissipated_by_friction_J"]
               + flows["dissipated_by_collisions_J"])
    assert eb["residual_J"] == pytest.approx(by_hand, abs=1e-12)
    assert eb["relative_residual"] < 2e-4 and eb["scale_J"] > 1.0
    # the rotors' induced (airflow) energy is not a term of the budget, and says so
    assert res.rotor_induced_energy_J > 10.0 * eb["scale_J"]


def test_an_end_stop_pushes_back_with_its_spring_and_stores_its_energy(robot):
    """Past a joint's limit the end stop's torque is K (limit − q) on that joint alone
    (the servos' torques beside it unchanged), its stored energy is ½ K over², whose
    derivative (central differences) is minus that torque; within the limits neither
    acts."""
    from amdesign.fullsystem.wholebody.freeflyer import whole_body
    from amdesign.fullsystem.wholebody.plant import Plant3D
    from amdesign.fullsystem.wholebody.rotors import robot_rotors

    wb = whole_body(robot)
    q_ref = helpers.q_contact(robot)
    plant = Plant3D(wb, robot_rotors(robot), np.full(3, 3.0), q_ref)
    v = np.zeros(wb.nv)

    def at(q_arm):
        y = plant.state(wb.configuration(np.zeros(3), [0.0, 0.0, 0.0, 1.0], q_arm), v,
                        np.zeros(4))
        plant.rhs(y, True)
        last = plant.last
        return last["tau"][6:] - last["servo"], plant.stored_energy(y)["joint_stops_J"]

    stop, energy = at(q_ref)
    assert np.all(stop == 0.0) and energy == 0.0
    for j, side in ((1, plant.q_upper), (2, plant.q_lower)):
        q = q_ref.copy()
        past = 0.01 if side is plant.q_upper else -0.01
        q[j] = side[j] + past
        stop, energy = at(q)
        K = plant.k_stop[j]
        assert stop[j] == pytest.approx(-K * past, rel=1e-12)
        assert np.all(np.delete(stop, j) == 0.0)
        assert energy == pytest.approx(0.5 * K * past * past, rel=1e-12)
        h = 1e-6
        up, down = q.copy(), q.copy()
        up[j] += h
        down[j] -= h
        slope = (at(up)[1] - at(down)[1]) / (2 * h)
        assert slope == pytest.approx(-stop[j], rel=1e-6)
