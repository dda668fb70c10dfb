"""A URDF's structure is checked before urdfdom reads it (amdesign.urdf_tree): a link of
two parent joints crashed Pinocchio's parser (segmentation fault, exit 139); two roots, a
joint naming a missing link and a revolute joint without <limit> said only "does not
contain a valid URDF model". Each is now one line naming the elements, exit 1."""

from __future__ import annotations

import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import helpers
import pytest
from chains import BODY
from helpers import joint_xml, link_xml

import amdesign
from amdesign.errors import UrdfError
from amdesign.urdf_tree import check_tree

LIMIT = '<limit lower="-2.0" upper="2.0" effort="5" velocity="3"/>'


def arm(extra: str = "", first: str = "revolute") -> str:
    """The new-user pass's 2-joint pitch arm: the body (chains.BODY: mass, collision box),
    a fixed ``arm_mount``, joints ``j0`` (``first``) and ``j1`` to links ``l0``, ``l1``, a
    fixed ``tip``; ``extra`` elements added."""
    links = BODY + "".join(link_xml(n, m) for n, m in (("arm_mount", 0.05), ("l0", 0.1),
                                                        ("l1", 0.1))) + link_xml("tip", None)
    axis = "1 0 0" if first == "prismatic" else "0 1 0"
    joints = (joint_xml("mount", "fixed", "body", "arm_mount", "0.1 0 -0.05", "0 0 0")
              + joint_xml("j0", first, "arm_mount", "l0", "0 0 0", "0 0 0", axis, -2.0, 2.0)
              + joint_xml("j1", "revolute", "l0", "l1", "0.2 0 0", "0 0 0", "0 1 0", -2.0, 2.0)
              + joint_xml("tip_fixed", "fixed", "l1", "tip", "0.15 0 0", "0 0 0"))
    return f'<robot name="a2">{links}{joints}{extra}</robot>'


LOOP = '<joint name="loop_j" type="fixed"><parent link="l1"/><child link="arm_mount"/></joint>'

CASES = {
    "two-roots": (arm(link_xml("stray", 0.1)),
                  ["link 'stray' is the child of no joint besides the root link 'body'",
                   "one root link"]),
    "missing-child": (arm(joint_xml("ghost", "fixed", "l1", "nowhere", "0 0 0", "0 0 0")),
                      ["joint 'ghost' <child link=\"nowhere\">", "no link 'nowhere'"]),
    "missing-parent": (arm(link_xml("orphan", 0.1)
                           + joint_xml("ghost", "fixed", "nowhere", "orphan", "0 0 0", "0 0 0")),
                       ["joint 'ghost' <parent link=\"nowhere\">", "no link 'nowhere'"]),
    "cycle": (arm(link_xml("c1", 0.1) + link_xml("c2", 0.1)
                  + joint_xml("cj1", "fixed", "c1", "c2", "0 0 0", "0 0 0")
                  + joint_xml("cj2", "fixed", "c2", "c1", "0 0 0", "0 0 0")),
              ["joints 'cj1', 'cj2' form a cycle"]),
    "self-loop": (arm(link_xml("c1", 0.1) + joint_xml("cj", "fixed", "c1", "c1", "0 0 0",
                                                      "0 0 0")),
                  ["joint 'cj' has link 'c1' as its parent and its child"]),
    "no-limit": (arm().replace(LIMIT, "", 1),
                 ["revolute joint 'j0' has no <limit>",
                  'needs <limit lower="…" upper="…" effort="…" velocity="…">',
                  "a continuous joint needs none"]),
    "prismatic-no-limit": (arm(first="prismatic").replace(LIMIT, "", 1),
                           ["prismatic joint 'j0' has no <limit>"]),
    "no-effort": (arm().replace(LIMIT, '<limit lower="-2" upper="2" velocity="3"/>', 1),
                  ["revolute joint 'j0' <limit> has no effort"]),
    # urdfdom reads a <limit> on any joint (review: a continuous joint's <limit velocity>
    # alone and a fixed joint's <limit lower upper> reached its unnamed refusal)
    "continuous-limit-no-effort": (
        arm(first="continuous").replace('<limit effort="5" velocity="3"/>',
                                        '<limit velocity="5.0"/>', 1),
        ["continuous joint 'j0' <limit> has no effort",
         "a continuous joint needs no <limit>: remove it, or give it effort and velocity"]),
    "fixed-limit": (
        arm().replace('type="fixed"><parent link="body"/>',
                      'type="fixed"><parent link="body"/><limit lower="0" upper="0"/>', 1),
        ["fixed joint 'mount' <limit> has no effort or velocity"]),
    "duplicate-link": (arm(link_xml("l0", 0.1)), ["link 'l0' is defined twice"]),
    "unknown-type": (arm().replace('type="revolute"', 'type="hinge"', 1),
                     ["joint 'j0' has type 'hinge'", "revolute, continuous, prismatic"]),
}


@pytest.mark.parametrize("case", sorted(CASES))  # a crash in-process: a subprocess below
def test_a_urdf_that_is_no_tree_is_one_line_naming_its_elements(tmp_path, case):
    text, needles = CASES[case]
    path = tmp_path / "bad.urdf"
    path.write_text(text)
    code, _, err = helpers.invoke_main(["-q", "dh", "--urdf", str(path), "--ee-frame", "tip"])
    assert code == 1 and "Traceback" not in err, err
    assert err.count("\n") == 1 and err.startswith("error: "), err
    for needle in needles:
        assert needle in err, (needle, err)
    assert "valid URDF model" not in err


def _console(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    """``amdesign ARGS`` in a child process: a native crash there is a return code."""
    code = "import sys; from amdesign.cli import console; sys.argv[0] = 'amdesign'; " \
           "sys.exit(console())"
    env = {**os.environ, "PYTHONPATH": str(Path(amdesign.__file__).resolve().parents[1])}
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True,
                          text=True, timeout=300, cwd=cwd, env=env)


@pytest.mark.parametrize("command", [["workspace", "--samples", "500"],
                                     ["size", "--samples", "500"], ["dh"],
                                     ["report", "--samples", "1000", "--grid", "5"]])
def test_a_link_of_two_parent_joints_is_refused_not_a_crash(tmp_path, command):
    """The brief's bad_loop.urdf: a fixed joint makes the arm's first link the child of a
    second joint; every command died with a segmentation fault (exit 139 / -11)."""
    path = tmp_path / "bad_loop.urdf"
    path.write_text(arm(LOOP))
    run = _console(["-q", *command, "--urdf", str(path), "--ee-frame", "tip"], tmp_path)
    assert run.returncode == 1, (run.returncode, run.stderr[-800:])
    assert run.stderr.count("\n") == 1 and "link 'arm_mount' is the child of two joints" \
        in run.stderr, run.stderr
    assert not (tmp_path / "reports").exists()


def test_the_checks_pass_a_tree_a_continuous_joint_without_limit_included(tmp_path):
    """What urdfdom accepts still loads: a continuous joint needs no <limit>, a <limit>
    needs no lower / upper (urdfdom reads 0), several fixed rotor links on the body."""
    text = arm(first="continuous").replace('<limit effort="5" velocity="3"/>', "", 1)
    text = text.replace(LIMIT, '<limit upper="2.0" effort="3" velocity="3"/>', 1)
    rotors = "".join(link_xml(f"rotor_{i}_{'ccw' if i % 2 else 'cw'}", 0.02)
                     + joint_xml(f"rotor_{i}", "fixed", "body",
                                 f"rotor_{i}_{'ccw' if i % 2 else 'cw'}", "0.2 0 0", "0 0 0")
                     for i in range(4))
    text = text.replace("</robot>", rotors + "</robot>")
    check_tree(ET.fromstring(text), Path("ok.urdf"))
    path = tmp_path / "ok.urdf"
    path.write_text(text)
    code, out, err = helpers.invoke_main(["-q", "dh", "--urdf", str(path), "--ee-frame", "tip"])
    assert code == 0, err


def test_the_two_parents_are_named_in_the_order_of_the_file():
    with pytest.raises(UrdfError, match=r"link 'arm_mount' is the child of two joints, "
                       r"'mount' and 'loop_j'; a URDF is a tree: each link is the child of "
                       r"at most one joint"):
        check_tree(ET.fromstring(arm(LOOP)), Path("bad_loop.urdf"))


def test_two_stray_roots_are_both_named_beside_the_largest_tree():
    text = arm(link_xml("s1", 0.1) + link_xml("s2", 0.1) + link_xml("s3", 0.1)
               + joint_xml("sj", "fixed", "s2", "s3", "0 0 0", "0 0 0"))
    with pytest.raises(UrdfError, match=r"links 's1', 's2' are the child of no joint besides "
                       r"the root link 'body'"):
        check_tree(ET.fromstring(text), Path("x.urdf"))
