"""The 3-D scenario reaches and holds the task force (issue 11), and the library and CLI
agree on the default contact law."""

from __future__ import annotations

import inspect

import pytest

from amdesign.cli.simulate_cmd import simulate_command
from amdesign.design import default_design, design_from_dict
from amdesign.fullsystem.causes import Cause
from amdesign.fullsystem.scenario import FORCE_TOLERANCE, Scenario, run_scenario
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
    """Touch at the trigger, press, hold 4 s: the force loop ends within 2 % of 8.5 N with
    the tool sticking through the hold, within the rotor and servo limits."""
    res = run_scenario(strong, Scenario(controller="force", **SHORT))
    assert res.desired_force_N == pytest.approx(8.5)
    assert res.final_normal_force_N == pytest.approx(8.5, rel=FORCE_TOLERANCE)
    hold = res.series["phase"] == 3
    assert hold.any() and not res.series["slipping"][hold].any()
    assert Cause.FORCE_NOT_REACHED not in res.causes
    for c in (Cause.THRUST_ABOVE_LIMIT, Cause.SERVO_TORQUE, Cause.CONTACT_LOST,
              Cause.DIVERGED):
        assert c not in res.causes


def test_paper_law_is_named_when_it_falls_short(strong):
    """The paper's law (a 1 rad/s position loop on the tool) settles too slowly for the
    hold: the summary says so instead of passing a short force."""
    res = run_scenario(strong, Scenario(controller="paper", **SHORT))
    short = abs(res.final_normal_force_N - 8.5) > FORCE_TOLERANCE * 8.5
    assert short == (Cause.FORCE_NOT_REACHED in res.causes)
    assert short


def test_library_and_cli_default_contact_law_agree():
    """`amdesign simulate --model 3d` without --controller runs Scenario()'s law."""
    default = inspect.signature(simulate_command).parameters["controller"].default
    assert default is None  # the CLI defers to the library for 3d
    assert Scenario().controller == Scenario.controller == "force"
