"""The rotor naming rule for URDFs with rotor links, and the design file's precedence."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from amdesign.design import default_design, load_design
from amdesign.errors import AmdesignError
from amdesign.fullsystem.planar.params import model_notes, planar_params, statics_notes
from amdesign.fullsystem.wholebody.rotors import (
    robot_rotors,
    rotors_from_platform,
    rotors_from_urdf,
)
from amdesign.robot import load_robot, robot_from_design

S = 0.2  # rotor arm, m
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _link(name: str, mass: float = 0.01) -> str:
    i = 1e-5
    return (f'<link name="{name}"><inertial><mass value="{mass}"/><inertia ixx="{i}" '
            f'ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{i}"/></inertial></link>')


def _fixed(parent: str, child: str, xyz, rpy=(0, 0, 0)) -> str:
    return (f'<joint name="{child}_joint" type="fixed"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{" ".join(map(str, xyz))}" '
            f'rpy="{" ".join(map(str, rpy))}"/></joint>')


def synthetic_urdf() -> str:
    """A body with four rotor links (names in the rule's three spellings, two with a spin
    suffix, one tilted 0.3 rad about x), a one-joint arm and a tool frame."""
    rotors = [("rotor_0_ccw", (S, 0, 0.02), (0, 0, 0)), ("prop1_cw", (0, S, 0.02), (0, 0, 0)),
              ("propeller_2", (-S, 0, 0.02), (0.3, 0, 0)), ("rotor_3", (0, -S, 0.02), (0, 0, 0))]
    parts = ['<robot name="quad">', _link("base_link", 1.5)]
    for name, xyz, rpy in rotors:
        parts += [_link(name), _fixed("base_link", name, xyz, rpy)]
    parts += [_link("arm_link", 0.05),
              '<joint name="arm_joint" type="revolute"><parent link="base_link"/>'
              '<child link="arm_link"/><origin xyz="0.05 0 0.05"/><axis xyz="0 1 0"/>'
              '<limit lower="-1.5" upper="1.5" effort="2.0" velocity="3.0"/></joint>',
              _link("tool", 0.01), _fixed("arm_link", "tool", (0.3, 0, 0)), "</robot>"]
    return "\n".join(parts)


@pytest.fixture(scope="module")
def urdf(tmp_path_factory):
    path = tmp_path_factory.mktemp("rotors") / "quad.urdf"
    path.write_text(synthetic_urdf())
    return path


def test_rotor_links_by_the_naming_rule(urdf):
    rot = rotors_from_urdf(urdf, default_design().platform)
    assert rot is not None and rot.count == 4
    np.testing.assert_allclose(rot.positions_m, [[S, 0, 0.02], [0, S, 0.02], [-S, 0, 0.02],
                                                 [0, -S, 0.02]], atol=1e-12)
    # spins: the suffix where given (ccw -1, cw +1), else alternating by number (3: odd, cw)
    np.testing.assert_array_equal(rot.spins, [-1.0, 1.0, -1.0, 1.0])
    # thrust axis: the link's z axis (propeller_2 tilted 0.3 rad about x)
    np.testing.assert_allclose(rot.axes[2], [0.0, -np.sin(0.3), np.cos(0.3)], atol=1e-12)
    np.testing.assert_allclose(rot.axes[[0, 1, 3]], np.tile([0, 0, 1.0], (3, 1)), atol=1e-12)
    assert rot.thrust_limit_N == pytest.approx(default_design().platform.rotor_thrust_limit_N)
    # the allocation uses them: unit thrust on rotor 0 pitches the body about -y
    A = rot.allocation()
    np.testing.assert_allclose(A[:3, 0], [0, 0, 1.0], atol=1e-12)
    assert A[4, 0] == pytest.approx(-S)


def test_bare_urdf_takes_its_rotor_links(urdf):
    robot = load_robot(urdf, "tool")
    assert robot_rotors(robot).source.startswith("URDF rotor links 0, 1, 2, 3")


def test_design_file_rotors_take_precedence(urdf, tmp_path):
    """A design file around the URDF that writes its rotor layout wins over the links; one
    that writes none borrows nothing rotor-wise and gets the links."""
    for extra, count, source in (("rotor_count = 6\nwheelbase_m = 0.5\n", 6, "platform"),
                                 ("", 4, "URDF rotor links")):
        toml = tmp_path / f"quad{count}.toml"
        toml.write_text(f'name = "quad"\n[robot]\nurdf = "{urdf}"\nee_frame = "tool"\n'
                        f'[platform]\nname = "Quad"\n{extra}')
        rot = robot_rotors(robot_from_design(load_design(toml)))
        assert rot.count == count and rot.source.startswith(source)


def test_the_planar_levers_say_when_the_urdf_rotors_are_elsewhere(urdf):
    """The statics and the planar models take the front and rear thrusts' separation L
    from the design's platform (the M100's 0.460 m for a bare URDF); where the URDF's own
    rotor links (the 3-D model's) lie elsewhere, the parameters keep their L and a
    contact-model note in the statics' and the runs' findings says so (before: borrowed
    silently). The same L of a platform's own layout is the platform's."""

    plat = default_design().platform
    assert rotors_from_platform(plat).pair_separation_m == pytest.approx(
        plat.rotor_pair_separation_m, abs=1e-12)
    assert rotors_from_urdf(urdf, plat).pair_separation_m == pytest.approx(2 * S)
    robot = load_robot(urdf, "tool")
    params = planar_params(robot, robot.design.task, np.zeros(1), True)
    assert params.rotor_separation_m == pytest.approx(plat.rotor_pair_separation_m)
    assert params.urdf_rotor_separation_m == pytest.approx(2 * S)
    notes = model_notes(params, runs=False)
    assert any("L = 0.460 m of design 'm100-rrr''s platform (the URDF gives no wheelbase); "
               "the 3-D model's rotors are 0.400 m apart" in n for n in notes)
    # a [robot] design that leaves the wheelbase out borrows the default design's; its
    # 3-D rotors (borinot's upstream layout) lie elsewhere
    bor = robot_from_design(load_design(EXAMPLES / "borinot.toml"))
    p = planar_params(bor, bor.design.task, np.zeros(bor.nq), True)
    assert p.rotor_separation_source == "the default design's platform (its wheelbase borrowed)"
    assert p.urdf_rotor_separation_m == pytest.approx(0.3204, abs=1e-3)
    assert planar_params(robot_from_design(default_design()), default_design().task,
                         np.radians([0, 35, -15]), True).rotor_separation_source == \
        "the design's platform"
    default = robot_from_design(default_design())
    assert planar_params(default, default.design.task, np.radians([0, 35, -15]),
                         True).urdf_rotor_separation_m is None


def test_the_statics_keep_their_notes_where_the_planar_model_refuses_the_robot(
        urdf, monkeypatch):
    """The notes the statics share (the platform's, the levers' L) come from the robot
    alone, the same as the planar parameters' (``model_notes(params, runs=False)``); where
    the planar model refuses the robot (its CoM outside the rotor pair), the statics'
    verdict keeps them (review: they were dropped with the model) and the simulations
    still report the model's error; a verdict without runs is not refused with it."""
    import helpers

    robot = load_robot(urdf, "tool")
    bor = robot_from_design(load_design(EXAMPLES / "borinot.toml"))
    default = robot_from_design(default_design())
    for r, q in ((robot, np.zeros(1)), (bor, np.zeros(bor.nq)),
                 (default, np.radians([0, 35, -15]))):
        assert statics_notes(r) == model_notes(planar_params(r, r.design.task, q, True),
                                               runs=False)
    assert len(statics_notes(robot)) == 2  # the platform's source and the levers' L
    assert len(statics_notes(bor)) == 1  # the levers' L (borinot's rotors lie elsewhere)

    def refuse(*args, **kwargs):
        raise AmdesignError("robot 'x': the CoM x offset lies outside the rotor pair")

    monkeypatch.setattr("amdesign.assessment.planar_params", refuse)
    a = helpers.assessment(bor, samples=2000)
    want = [f"Contact model: {n}." for n in statics_notes(bor)]
    notes = [f.message for f in a.findings(("statics",)) if f.code == "contact_model"]
    assert notes == want
    # every stage but no runs (a report that does not fly): not refused, the notes kept
    # (review: the whole verdict was refused with the planar model)
    assert [f.message for f in a.findings() if f.code == "contact_model"] == want
    with pytest.raises(AmdesignError, match="outside the rotor pair"):
        a.findings(("simulations",), simulations={})
