"""A prismatic joint end to end: `dh`, `fk`, `ik`, `size` and `report` on a pitch–extend–
pitch arm under a quadrotor body (README: "revolute, continuous … and prismatic joints").

The DH row of the slide has d as its variable, the DH table's product is Pinocchio's FK
at seeded configurations (a kinematic identity), and no printed line gives the slide's
value in rad or its load or rating in N·m.
"""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pinocchio as pin
import pytest
from helpers import invoke, joint_xml, link_xml, ok_json, q_contact, random_configs

from amdesign.cli.edge import console
from amdesign.formatting import JointUnits, angles
from amdesign.fullsystem.cases import CASE_A
from amdesign.fullsystem.wholebody.plant import (
    SERVO_FULL_FORCE_ERROR_M,
    SERVO_FULL_TORQUE_ERROR_RAD,
    SERVO_MAX_BANDWIDTH_RAD_S,
)
from amdesign.fullsystem.wholebody.touchdown import touchdown_start
from amdesign.kinematics.dh import dh_table, dh_transform
from amdesign.kinematics.fk import fk
from amdesign.robot import load_robot
from amdesign.workspace.cog import manipulability_unit

SLIDE = "extend"
BODY = ('<link name="base_link"><inertial><origin xyz="0 0 0"/><mass value="1.5"/>'
        '<inertia ixx="0.02" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial>'
        '<collision><geometry><box size="0.3 0.3 0.08"/></geometry></collision></link>')
ROTORS = [("rotor_0_ccw", "0.2 0.2 0.05"), ("rotor_1_ccw", "-0.2 -0.2 0.05"),
          ("rotor_2_cw", "0.2 -0.2 0.05"), ("rotor_3_cw", "-0.2 0.2 0.05")]


def arm_urdf() -> str:
    """Shoulder pitch 0.1 m ahead of and 0.06 m below the body centre, a 0.2 m link, the
    slide along the arm (0 to 0.1 m, effort 20 N), 0.1 m on to the wrist pitch and 0.1 m
    on to ``tool_tip``; four fixed rotor frames on the body."""
    links = [BODY] + [f'<link name="{n}"/>' for n, _ in ROTORS] + [
        link_xml("l1", 0.1, "0.1 0 0", inertia=(1e-4, 1e-4, 1e-4, 0, 0, 0)),
        link_xml("l2", 0.08, "0.05 0 0", inertia=(1e-4, 1e-4, 1e-4, 0, 0, 0)),
        link_xml("l3", 0.05, "0.05 0 0", inertia=(1e-4, 1e-4, 1e-4, 0, 0, 0)),
        link_xml("tool_tip", None)]
    joints = [joint_xml(f"r{i}", "fixed", "base_link", n, xyz, "0 0 0")
              for i, (n, xyz) in enumerate(ROTORS)] + [
        joint_xml("shoulder", "revolute", "base_link", "l1", "0.1 0 -0.06", "0 0 0",
                  "0 1 0", -1.5, 1.5),
        joint_xml(SLIDE, "prismatic", "l1", "l2", "0.2 0 0", "0 0 0", "1 0 0", 0.0,
                  0.1).replace('effort="5"', 'effort="20"'),
        joint_xml("wrist", "revolute", "l2", "l3", "0.1 0 0", "0 0 0", "0 1 0", -1.5, 1.5),
        joint_xml("tip", "fixed", "l3", "tool_tip", "0.1 0 0", "0 0 0")]
    return f'<robot name="armp">{"".join(links)}{"".join(joints)}</robot>'


@pytest.fixture(scope="module")
def urdf(tmp_path_factory):
    path = tmp_path_factory.mktemp("prismatic") / "armp.urdf"
    path.write_text(arm_urdf())
    return path


@pytest.fixture
def wide():
    """The CLI's console 250 columns wide, so no table title or cell folds mid-unit."""
    old = console.width
    console.width = 250
    yield
    console.width = old


UNIT_STATED = re.compile(r"[\[(][^\[\]()]*;[^\[\]()]*for " + SLIDE + r"[\])]")
"""A unit that names the slide's own ('[N·m; N for extend]', '(rad; m for extend)')."""


def wrong_units(text: str) -> list[str]:
    """Lines with a part (a table cell, a clause) that names the slide and gives a value in
    rad or degrees, or a load in N·m or kg·cm, once every unit that states the slide's own
    is taken out (a line that names it only there is another joint's)."""
    bad = []
    for line in text.splitlines():
        rest = UNIT_STATED.sub("", line)
        parts = re.split(r"\||; |\. ", rest)
        if any(SLIDE in p and re.search(r"N·m|kg·cm|\brad\b|°", p) for p in parts):
            bad.append(line)
    return bad


def slide_rows_under_wrong_units(md: str) -> list[str]:
    """The headers of Markdown tables with a row for the slide whose columns give a load in
    N·m or a joint value q in rad without the slide's own (a DH table's α and θ offset are
    angles at every row)."""
    bad, header = [], None
    for line in md.splitlines():
        if not line.startswith("|"):
            header = None
            continue
        cells = [c.strip() for c in line.strip("|").split("|")]
        if header is None:
            header = line
        elif cells[0] == SLIDE and re.search(r"\[N·m\]|\bq \[rad\]",
                                                   UNIT_STATED.sub("", header)):
            bad.append(header)
    return bad


def test_wrong_units_finds_what_it_should():
    """The check itself: it flags the lines the new-user pass found and passes the fixed."""
    assert wrong_units("extend     0.050000 [rad] 2.865 [deg]")
    assert wrong_units("extend: effort limit: peak 10.61 N·m × safety factor 1.5")
    assert wrong_units(f"{SLIDE}  effort limit 20.00 N·m (203.9 kg·cm)")
    assert not wrong_units("contact pose (-0.320, 0.000, 0.000) (rad; m for extend)")
    assert not wrong_units("extend: peak 10.61 N × safety factor 1.5 = 15.9 N")
    assert not wrong_units("loads [N·m; N for extend]; rows [m/rad; m/m for extend]")
    assert not wrong_units(" at (0.6, 0.1, 0.2) (rad; m for extend)   5.00 N·m")  # wrist's
    table = "| joint | total [N·m] | margin |\n|---|---|---|\n| extend | 9.7 | 2 |\n"
    assert slide_rows_under_wrong_units(table) == ["| joint | total [N·m] | margin |"]
    assert not slide_rows_under_wrong_units(table.replace("[N·m]", "[N·m; N for extend]"))


def test_units_of_a_mixed_arm():
    units = JointUnits(("shoulder", SLIDE, "wrist"), (False, True, False))
    assert units.values == "rad; m for extend" and units.efforts == "N·m; N for extend"
    assert [units.value(i) for i in range(3)] == ["rad", "m", "rad"]
    assert units.effort_of(SLIDE) == "N" and units.effort_of("wrist") == "N·m"
    assert angles([0.1, 0.05, -0.2], units=units) == "(0.100, 0.050, -0.200) (rad; m for extend)"
    assert angles([0.1, 0.05]) == "(0.100, 0.050) rad"  # no units: revolute, as before
    assert JointUnits(("a",), (True,)).values == "m"
    # |det J| of 3 joints: one m/m column leaves m²/rad²; sums of mixed terms above 3
    assert manipulability_unit((False, True, False)) == "m^2/rad^2"
    assert manipulability_unit((False,) * 3) == "m^3/rad^3"
    assert manipulability_unit((True,) * 3) == ""
    assert manipulability_unit((False, True, False, False)) == "mixed (rad and m joints)"


def test_robot_knows_the_slide(urdf):
    robot = load_robot(urdf, "tool_tip")
    assert robot.joint_names == ["shoulder", SLIDE, "wrist"]
    assert robot.joint_units.prismatic == (False, True, False)
    assert robot.effort_limit_Nm[1] == pytest.approx(20.0)


def test_dh_row_of_the_slide_has_d_as_its_variable(urdf):
    """Hand-computed rows: shoulder ⟂ slide meet at the shoulder (α = π/2); the slide meets
    the wrist axis 0.3 m along it (d = 0.3 m at q = 0, α = π/2, θ = π fixed: x turns from
    -z to +z); the wrist reaches 0.1 m to the tip (r = 0.1 m, θ offset π/2)."""
    doc = ok_json(invoke("dh", "--urdf", urdf, "--ee-frame", "tool_tip", "--json"))
    rows = doc["rows"]
    assert [r["variable"] for r in rows] == ["theta", "d", "theta"]
    expected = [(0.0, 0.0, math.pi / 2), (0.0, 0.3, math.pi / 2), (0.1, 0.0, 0.0)]
    for row, (r, d, alpha) in zip(rows, expected, strict=True):
        assert (row["r"], row["d"], row["alpha"]) == pytest.approx((r, d, alpha), abs=1e-12)
    assert abs(rows[1]["theta_offset"]) == pytest.approx(math.pi, abs=1e-12)
    assert rows[2]["theta_offset"] == pytest.approx(math.pi / 2, abs=1e-12)
    res = invoke("dh", "--urdf", urdf, "--ee-frame", "tool_tip")
    assert res.exit_code == 0, res.output
    line = next(ln for ln in res.stdout.splitlines() if f" {SLIDE} " in ln)
    assert line.split()[2] == "d"  # the variable column


def _dh_product(doc: dict, q) -> np.ndarray:
    """base · Π A_i(q_i) · tool from the `dh --json` document alone."""
    T = np.array(doc["base"])
    for row, qi in zip(doc["rows"], q, strict=True):
        slides = row["variable"] == "d"
        theta = row["theta_offset"] + (0.0 if slides else qi)
        T = T @ dh_transform(theta, row["d"] + (qi if slides else 0.0), row["r"], row["alpha"])
    return T @ np.array(doc["tool"])


def test_dh_product_equals_pinocchio_fk(urdf):
    """The identity through the library (50 configurations, inside and beyond the limits)
    and through the CLI: the `dh --json` table's product against `fk --json`."""
    robot = load_robot(urdf, "tool_tip")
    table = dh_table(robot)
    beyond = np.random.default_rng(4).uniform([-3, -0.5, -3], [3, 0.5, 3], size=(20, 3))
    for q in np.vstack([random_configs(robot, 30, seed=3), beyond]):
        np.testing.assert_allclose(table.fk(q), fk(robot, q).homogeneous, atol=1e-12)
    doc = ok_json(invoke("dh", "--urdf", urdf, "--ee-frame", "tool_tip", "--json"))
    for q in random_configs(robot, 5, seed=5):
        config = ",".join(repr(float(v)) for v in q)
        out = ok_json(invoke("fk", "--config", config, "--urdf", urdf, "--ee-frame",
                             "tool_tip", "--json"))
        T = _dh_product(doc, q)
        np.testing.assert_allclose(T[:3, 3], out["position"], atol=1e-12)
        np.testing.assert_allclose(T[:3, :3], out["rotation"], atol=1e-12)


def test_fk_prints_the_slide_in_metres(urdf, wide):
    res = invoke("fk", "--config", "0,0.05,0", "--urdf", urdf, "--ee-frame", "tool_tip")
    assert res.exit_code == 0, res.output
    assert wrong_units(res.stdout) == [], res.stdout
    row = next(ln for ln in res.stdout.splitlines() if ln.strip().startswith(SLIDE))
    assert row.split()[1:] == ["0.050000", "—"]  # m, and no degrees of a length
    assert "[rad; m for extend]" in res.stdout
    # shoulder 0 and wrist 0: the tip 0.1 + 0.2 + 0.05 + 0.1 + 0.1 m ahead
    assert "x = 0.550000" in res.stdout


def test_degrees_convert_the_revolute_joints_only(urdf):
    doc = ok_json(invoke("fk", "--config", "10,0.05,-20", "--degrees", "--urdf", urdf,
                         "--ee-frame", "tool_tip", "--json"))
    assert doc["q"] == pytest.approx([math.radians(10), 0.05, math.radians(-20)], abs=1e-15)


def test_ik_prints_joint_values_with_their_units(urdf, wide):
    res = invoke("ik", "--target", "0.45,0,-0.06", "--urdf", urdf, "--ee-frame", "tool_tip")
    assert res.exit_code == 0, res.output
    assert "joint values [rad; m for extend]" in res.stdout
    assert wrong_units(res.stdout) == [], res.stdout


def test_size_gives_the_slide_a_force(urdf, wide):
    args = ("size", "--urdf", urdf, "--ee-frame", "tool_tip", "--samples", 1000)
    doc = ok_json(invoke(*args, "--json"))
    # the JSON says which keys hold m and N (its rows keep their _rad and _Nm names)
    assert doc["joint_units"] == {"shoulder": {"value": "rad", "effort": "N·m"},
                                  SLIDE: {"value": "m", "effort": "N"},
                                  "wrist": {"value": "rad", "effort": "N·m"}}
    slide = [f for f in doc["findings"] if f["subject"] == SLIDE]
    assert slide and all(" N·m" not in f["message"] and " N " in f["message"] + " "
                         for f in slide), slide
    res = invoke(*args)
    assert res.exit_code == 0, res.output
    assert wrong_units(res.stdout) == [], "\n".join(wrong_units(res.stdout))
    assert "loads [N·m; N for extend]" in res.stdout
    # the slide's rating under its name: 20 N, not 20 N·m (203.9 kg·cm)
    lines = res.stdout.splitlines()
    rows = [i for i, ln in enumerate(lines) if ln.split()[:3] == [SLIDE, "effort", "limit"]]
    assert rows and all(lines[i + 1].endswith(" 20.00 N") for i in rows), res.stdout
    # a rotary catalogue servo is no answer for a slide
    sel = ok_json(invoke(*args, "--select", "--json"))["selection"]
    assert not sel["feasible"] and "prismatic" in sel["message"]


def test_report_runs_with_a_prismatic_joint(urdf, tmp_path, wide):
    out = tmp_path / "rep"
    res = invoke("report", "--urdf", urdf, "--ee-frame", "tool_tip", "--samples", 1000,
                 "--grid", 5, "-o", out)
    assert res.exit_code == 0, res.output
    assert wrong_units(res.stdout) == [], "\n".join(wrong_units(res.stdout))
    md = (out / "report.md").read_text(encoding="utf-8")
    assert wrong_units(md) == [], "\n".join(wrong_units(md))
    assert slide_rows_under_wrong_units(md) == []
    doc = json.loads((out / "report.json").read_text(encoding="utf-8"))
    assert [r["variable"] for r in doc["design"]["dh"]["rows"]] == ["theta", "d", "theta"]
    assert "| extend | d |" in md  # the DH table's variable column
    assert f"{SLIDE} [N]" in md  # the models' table: the slide's load column in N


def test_the_3d_servo_of_a_slide_has_a_linear_band(urdf):
    """The 3-D plant's servo reaches its peak at 2 mm of error on a prismatic joint
    (SERVO_FULL_FORCE_ERROR_M), 2° on a revolute one, both capped by the servo bandwidth
    (review: the 2° band read as 35 mm let the 20 N slide give 15 mm under 8.5 N)."""
    robot = load_robot(urdf, "tool_tip")
    plant = touchdown_start(robot, CASE_A, 0.4, q_contact=q_contact(robot),
                            task=robot.design.task).plant
    i = list(robot.joint_names).index(SLIDE)
    M = pin.crba(plant.wb.model, plant.wb.data, plant.wb.configuration(
        np.zeros(3), [0.0, 0.0, 0.0, 1.0], plant.q_ref))
    M = np.triu(M) + np.triu(M, 1).T
    m_eff = 1.0 / np.diag(np.linalg.inv(M))[6:]
    cap = m_eff * SERVO_MAX_BANDWIDTH_RAD_S ** 2
    band = [SERVO_FULL_FORCE_ERROR_M if j == i else SERVO_FULL_TORQUE_ERROR_RAD
            for j in range(robot.nq)]
    expected = np.minimum(plant.servo_limit / np.array(band), cap)
    np.testing.assert_allclose(plant.kp, expected, rtol=1e-12)
    assert plant.kp[i] > 5 * plant.servo_limit[i] / SERVO_FULL_TORQUE_ERROR_RAD  # not 571 N/m
