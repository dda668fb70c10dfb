"""A URDF-rated arm's labels and its unrated joints (the new-user pass on a 2-joint pitch
arm): a joint whose ``effort`` is 0 has no peak rating, so no servo check runs on it; the
verdict says so (a ``servo_unrated`` WARN and its headline) instead of dropping it. The
assumptions say the ratings are the URDF's effort limits, as the header does; a design
file with ``[robot]`` borrows its safety factor and says so."""

from __future__ import annotations

import json
import re
from importlib import resources

import helpers
import pytest
from chains import BODY
from helpers import joint_xml, link_xml

import amdesign
import amdesign.optimize
import amdesign.sizing
import amdesign.workspace
from amdesign.design import load_design
from amdesign.formatting import JointUnits
from amdesign.report.provenance import provenance
from amdesign.robot import robot_from_design
from amdesign.verdict.stages import unrated_findings

DEFAULT_TOML = (resources.files("amdesign.data") / "default_design.toml").read_text()

LIMIT = '<limit lower="-2.0" upper="2.0" effort="5" velocity="3"/>'


def arm_urdf(elbow_effort: float = 5.0, shoulder_effort: float = 5.0) -> str:
    """A body with a fixed arm mount, joints ``shoulder`` and ``elbow`` (effort limits
    ``shoulder_effort`` and ``elbow_effort``, N·m), a fixed ``tip``."""
    links = BODY + "".join(link_xml(n, m) for n, m in (("arm_mount", 0.05), ("upper", 0.1),
                                                        ("fore", 0.1))) + link_xml("tip", None)
    elbow = joint_xml("elbow", "revolute", "upper", "fore", "0.2 0 0", "0 0 0", "0 1 0",
                      -2.0, 2.0).replace('effort="5"', f'effort="{elbow_effort!r}"')
    shoulder = joint_xml("shoulder", "revolute", "arm_mount", "upper", "0 0 0", "0 0 0",
                         "0 1 0", -1.5, 1.5).replace('effort="5"',
                                                     f'effort="{shoulder_effort!r}"')
    joints = (joint_xml("mount", "fixed", "body", "arm_mount", "0.1 0 -0.05", "0 0 0")
              + shoulder
              + elbow + joint_xml("tip_fixed", "fixed", "fore", "tip", "0.15 0 0", "0 0 0"))
    return f'<robot name="a2">{links}{joints}</robot>'


@pytest.fixture(scope="module")
def unrated_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("unrated") / "arm.urdf"
    path.write_text(arm_urdf(elbow_effort=0.0))
    return path


def _verdict(command: list[str]) -> dict:
    code, out, err = helpers.invoke_main(["-q", *command, "--json"])
    assert code == 0, err
    return json.loads(out)["verdict"]


@pytest.mark.parametrize("command", [["size", "--samples", "3000"], ["statics"]])
def test_a_joint_of_effort_0_is_named_unchecked_in_the_findings_and_headline(unrated_path,
                                                                             command):
    v = _verdict([*command, "--urdf", str(unrated_path), "--ee-frame", "tip"])
    unrated = [f for f in v["findings"] if f["code"] == "servo_unrated"]
    assert [(f["level"], f["subject"]) for f in unrated] == [("WARN", "elbow")]
    assert "no effort rating" in unrated[0]["message"] and "not checked" in \
        unrated[0]["message"]
    # the elbow has no other servo finding: the one above is all that is said of it
    assert not [f for f in v["findings"] if f["subject"] == "elbow"
                and f["code"] != "servo_unrated"]
    assert "Joint 'elbow' has no effort rating and is not checked." in v["headline"]
    (rating,) = [a for a in v["assumptions"] if a["name"] == "servo ratings"]
    assert "(none for 'elbow': effort 0 or missing, not checked)" in rating["value"]


def test_a_rated_urdf_arm_has_no_unrated_finding_and_the_urdfs_ratings(tmp_path):
    """The assumption said 'peak = the stall torque; continuous = the maker's continuous
    torque where published' for a URDF arm whose header says the effort limits."""
    path = tmp_path / "arm.urdf"
    path.write_text(arm_urdf())
    v = _verdict(["size", "--samples", "3000", "--urdf", str(path), "--ee-frame", "tip"])
    assert not [f for f in v["findings"] if f["code"] == "servo_unrated"]
    assert "no effort rating" not in v["headline"]
    (rating,) = [a for a in v["assumptions"] if a["name"] == "servo ratings"]
    assert rating["value"] == "peak = the URDF's effort limits; continuous = 0.2 × effort"
    assert "stall" not in rating["value"]
    (sf,) = [a for a in v["assumptions"] if a["name"] == "safety factor"]
    assert sf["source"] == "borrowed from the design 'm100-rrr'"
    # with --design the bare URDF borrows from that design, and the label says so (before:
    # 'the default design' whatever lent it)
    lender = tmp_path / "lender.toml"
    lender.write_text(DEFAULT_TOML.replace('name = "m100-rrr"', 'name = "my-lender"', 1)
                      .replace("safety_factor = 1.5", "safety_factor = 1.8", 1))
    v = _verdict(["size", "--samples", "3000", "--urdf", str(path), "--ee-frame", "tip",
                  "--design", str(lender)])
    (sf,) = [a for a in v["assumptions"] if a["name"] == "safety factor"]
    assert sf["source"] == "borrowed from the design 'my-lender'"
    assert sf["value"] == "1.8 on the peak check"



def _least(rating: dict) -> dict[str, tuple[float, str, str]]:
    """The effort limits the 'servo ratings' assumption gives, as printed: {joint: (value,
    unit, check that decides)}; the JSON's figures say the same (the value exact there, the
    text's rounded up, by at most 1 %)."""
    found = re.findall(r"(\w+) ([0-9.e+-]+) (N·m|N) \(now [^;]+; the (peak|heat) check "
                       r"decides\)", rating["break_even"])
    printed = {name: (float(value), unit, check) for name, value, unit, check in found}
    figures = {x["joint"]: x for x in rating["limits"]}
    assert set(figures) == set(printed), (figures, printed)
    for name, (value, unit, check) in printed.items():
        x = figures[name]
        assert (x["unit"], x["check"]) == (unit, check) and x["value"] <= value <= \
            1.01 * x["value"], (x, printed[name])
    return printed


SERVO_CHECKS = ("servo_margin", "servo_margin_contact", "servo_heat")
"""The servo checks a verdict can fail on (the workspace and application-space ones warn)."""


def _levels(run: list[str], path, shoulder: float, elbow: float) -> dict[tuple[str, str], str]:
    """{(joint, code): level} of the servo checks with those effort limits (N·m)."""
    path.write_text(arm_urdf(elbow_effort=elbow, shoulder_effort=shoulder))
    return {(f["subject"], f["code"]): f["level"] for f in _verdict(run)["findings"]
            if f["code"] in SERVO_CHECKS}


def _named(check: str) -> set[str]:
    return {"servo_heat"} if check == "heat" else {"servo_margin", "servo_margin_contact"}


def test_the_effort_limits_with_which_a_urdf_arm_s_checks_pass_are_given_and_hold(tmp_path):
    """A URDF-rated arm's verdict gives the effort limits with which its peak and heat
    checks pass (a figure taken at face value from the URDF is what the verdict rests on:
    say what the real servos must give), each rounded up, with the check that decides.
    Together they suffice: with both joints at their values every servo check passes. The
    pose of the largest minimum margin stays where every limit scales alike, so with both
    limits at one joint's value that joint's checks pass, and 1.5 % below it, it fails the
    check named. The arm's two joints are decided one by the peak check, one by heat."""
    path = tmp_path / "arm.urdf"
    run = ["size", "--samples", "3000", "--urdf", str(path), "--ee-frame", "tip"]
    path.write_text(arm_urdf())
    (rating,) = [a for a in _verdict(run)["assumptions"] if a["name"] == "servo ratings"]
    least = _least(rating)
    assert set(least) == {"shoulder", "elbow"}, rating["break_even"]
    assert {check for _, _, check in least.values()} == {"peak", "heat"}
    assert "(now 5; the " in rating["break_even"] and "Together they suffice" in \
        rating["break_even"]
    both = _levels(run, path, least["shoulder"][0], least["elbow"][0])
    assert len(both) == 6 and set(both.values()) == {"OK"}, both
    for joint, (value, _, check) in least.items():
        at = {c: lv for (s, c), lv in _levels(run, path, value, value).items() if s == joint}
        assert len(at) == 3 and set(at.values()) == {"OK"}, (joint, at)
        below = _levels(run, path, 0.985 * value, 0.985 * value)
        assert {c for (s, c), lv in below.items() if s == joint and lv == "FAIL"} & \
            _named(check), (joint, below)


def test_at_a_given_contact_pose_each_joint_s_effort_limit_is_its_own(tmp_path):
    """With ``--config`` the pose does not move with the limits: each joint passes at its
    value and fails 1.5 % below it, the other joint's limit as the URDF gives it."""
    path = tmp_path / "arm.urdf"
    run = ["size", "--samples", "3000", "--urdf", str(path), "--ee-frame", "tip",
           "--config=-0.4,0.1"]
    path.write_text(arm_urdf())
    (rating,) = [a for a in _verdict(run)["assumptions"] if a["name"] == "servo ratings"]
    least = _least(rating)
    assert set(least) == {"shoulder", "elbow"} and "(given, not searched) does not move" in \
        rating["break_even"], rating["break_even"]
    for joint, (value, _, check) in least.items():
        limits = {"shoulder": 5.0, "elbow": 5.0}
        at = _levels(run, path, **{**limits, joint: value})
        assert {lv for (s, _), lv in at.items() if s == joint} == {"OK"}, (joint, at)
        below = _levels(run, path, **{**limits, joint: 0.985 * value})
        assert {c for (s, c), lv in below.items() if s == joint and lv == "FAIL"} & \
            _named(check), (joint, below)


def test_an_unrated_joint_is_left_out_of_the_effort_limits(unrated_path):
    """The elbow (effort 0) is not checked, so no limit is given for it; the shoulder's
    says its own limit now."""
    v = _verdict(["size", "--samples", "3000", "--urdf", str(unrated_path), "--ee-frame",
                  "tip"])
    (rating,) = [a for a in v["assumptions"] if a["name"] == "servo ratings"]
    assert set(_least(rating)) == {"shoulder"} and "elbow" not in rating["break_even"]
    assert "shoulder" in rating["break_even"] and "(now 5; the " in rating["break_even"]

def test_the_default_design_keeps_its_servos_ratings_and_its_own_safety_factor():
    v = _verdict(["statics"])
    (rating,) = [a for a in v["assumptions"] if a["name"] == "servo ratings"]
    assert rating["value"].startswith("peak = the stall torque; continuous = the maker's")
    (sf,) = [a for a in v["assumptions"] if a["name"] == "safety factor"]
    assert sf["source"] == "the design's arm.safety_factor"


def test_a_robot_design_borrows_its_safety_factor_and_lists_it(tmp_path):
    """A design file with [robot] has no [arm] (it is refused): the safety factor is the
    default design's, so it is listed with the borrowed figures and its source says so
    (before: 'the design's arm.safety_factor', and missing from the borrowed table)."""
    (tmp_path / "arm.urdf").write_text(arm_urdf())
    toml = tmp_path / "mine.toml"
    toml.write_text('name = "mine"\n[robot]\nurdf = "arm.urdf"\nee_frame = "tip"\n')
    d = load_design(toml)
    assert "arm.safety_factor" in d.robot.borrowed
    p = provenance(robot_from_design(d), str(toml))
    assert ("arm.safety_factor", d.arm.safety_factor) in p.borrowed
    v = _verdict(["statics", "--design", str(toml)])
    (sf,) = [a for a in v["assumptions"] if a["name"] == "safety factor"]
    assert sf["source"] == "borrowed from the default design"


def test_dir_lists_the_lazy_api_and_every_name_resolves():
    names = dir(amdesign)
    assert {"assess", "Robot", "Assessment", "load_design", "AmdesignError"} <= set(names)
    assert set(amdesign.__all__) <= set(names)
    for name in names:
        getattr(amdesign, name)  # AttributeError if dir() lists a name that is not there
    for package in (amdesign.sizing, amdesign.workspace, amdesign.optimize,
                    amdesign.fullsystem, amdesign.kinematics):
        assert set(package.__all__) <= set(dir(package))


def test_the_unrated_text_names_a_torque_or_a_force_by_the_joint():
    """A slide gives a force, a revolute joint a torque (review: every unrated joint read
    'any torque (any force at a prismatic joint)')."""

    units = JointUnits(("shoulder", "extend"), (False, True))
    rows = [{"name": "shoulder", "peak_rating_Nm": None}, {"name": "extend",
                                                           "peak_rating_Nm": None}]
    sh, ex = unrated_findings(rows, units)
    assert sh.message.endswith("the 3-D runs let it give any torque")
    assert ex.message.endswith("the 3-D runs let it give any force")
