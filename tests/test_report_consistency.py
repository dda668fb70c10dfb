"""One story in the report: one contact pose, one pitch, angles in rad, and the
reconciliation table's numbers equal to the stages' (issue 27, item 1).

The shared quick report (shared_fixtures.py) is read; every occurrence of the contact pose
and of the pitch in report.md and report.json is found by pattern and compared with the
assessment's value, to the printed digits.
"""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from amdesign.fullsystem.cases import CASE_A
from amdesign.fullsystem.wholebody.scenario import rest_equilibrium
from amdesign.gravity import GRAVITY_M_S2
from amdesign.report.document import ANGLE_DECIMALS, angles, cell

POSE = re.compile(r"contact (?:pose|configuration) (?:q = )?\(([^)]*)\) rad")
"""A contact pose as the report prints it: ``contact pose (0.000, 0.235, 0.071) rad``."""
PITCH = re.compile(r"pitch(?:es)? (-?\d+\.\d+) rad")
"""A pitch in a sentence: ``body pitch 0.262 rad``, ``pitches 0.262 rad``."""


@pytest.fixture(scope="module")
def built(quick_report):
    """The shared quick report (shared_fixtures.py) with its assessment, markdown and JSON."""
    a, folder, doc = quick_report.assessment, quick_report.folder, quick_report.doc
    md = (folder / "report.md").read_text(encoding="utf-8")
    data = json.loads((folder / "report.json").read_text(encoding="utf-8"))
    return a, doc, md, data


def _rounded(values) -> list[float]:
    return [round(float(v), ANGLE_DECIMALS) + 0.0 for v in values]


def _walk(node, path=""):
    """(path, key, value) of every dict entry in a JSON document."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield f"{path}.{k}", k, v
            yield from _walk(v, f"{path}.{k}")
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _walk(v, f"{path}[{i}]")


def _body(md: str) -> str:
    """report.md without the reconciliation section (whose rows are other models' numbers
    on purpose), the findings list and the verdict (whose assumptions quote servo data
    sheets, 's/60°')."""
    for title in ("One contact pose, several models", "Findings", "Verdict"):
        md = re.sub(rf"## {title}.*?(?=\n## )", "", md, flags=re.S)
    return md


def test_every_contact_pose_in_the_markdown_is_the_one(built):
    a, _, md, _ = built
    found = POSE.findall(md)
    # verdict finding, reconciliation, side view, workspace (text, caption), 3-D view,
    # sizing, statics
    assert len(found) >= 7, found
    want = _rounded(a.contact.config_rad)
    for text in found:
        assert _rounded(text.split(",")) == want, text
    assert "typical contact pose" not in md


def test_every_contact_pose_in_the_json_is_the_one(built):
    a, _, _, data = built
    want = [float(v) for v in a.contact.config_rad]
    hits = [(p, v) for p, k, v in _walk(data) if "contact_config" in k
            or p.endswith(("contact_pose.config_rad", "statics.config_rad",
                           "capacity.config_rad", "params.config_rad", "duty.rest_config_rad"))
            or re.search(r"contact_joints\[\d\]\.config_rad$", p)]
    assert len(hits) >= 12, hits
    for path, value in hits:
        np.testing.assert_allclose(value, want, atol=1e-12, err_msg=path)
    assert not [p for p, k, _ in _walk(data) if k.startswith("typical_contact")]


def test_one_pitch_in_rad(built):
    a, _, md, data = built
    pitch = a.equilibrium.pitch_rad
    body = _body(md)
    found = PITCH.findall(body)
    assert len(found) >= 3, found  # workspace, sizing, statics
    assert {float(x) for x in found} == {round(pitch, ANGLE_DECIMALS)}
    assert not re.findall(r"\d°", body), "an angle in degrees"
    ws, sz = data["workspace"]["application_space"], data["sizing"]
    for value in (ws["body_pitch_rad"], sz["load"]["body_pitch_rad"],
                  sz["application_space"]["body_pitch_rad"]):
        assert value == pytest.approx(pitch, abs=1e-12)
    st = data["statics"]
    k = int(np.argmin(np.abs(np.asarray(st["force_N"]) - a.task.force_N)))
    assert st["force_N"][k] == pytest.approx(a.task.force_N)
    assert st["pitch_rad"][k] == pytest.approx(pitch, abs=1e-12)
    # the planar equilibrium's statement: tan θ = F / (M g + μ F)
    weight = a.vehicle.total_mass_kg() * GRAVITY_M_S2
    assert math.tan(pitch) == pytest.approx(
        a.task.force_N / (weight + a.task.friction_force_N), rel=1e-6)


def _table(doc):
    sec = next(s for s in doc.sections if s.id == "reconcile")
    return sec.tables[0]


def test_reconciliation_follows_the_verdict(built):
    _, doc, _, _ = built
    assert [s.id for s in doc.sections][:2] == ["verdict", "reconcile"]


def test_reconciliation_numbers_are_the_stages(built, default_robot):
    a, doc, md, data = built
    rows = {r["key"]: r for r in data["reconciliation"]["rows"]}
    tau = [j.torque_total_Nm for j in a.sizing.contact_joints]
    assert rows["sizing"]["torques_Nm"] == pytest.approx(tau, abs=1e-12)
    assert rows["sizing"]["pitch_rad"] == pytest.approx(a.load.pitch_rad, abs=1e-12)
    sf = a.sizing.safety_factor
    assert rows["sizing_sf"]["torques_Nm"] == pytest.approx([t * sf for t in tau])
    assert rows["planar_statics"]["pitch_rad"] == pytest.approx(a.equilibrium.pitch_rad)
    theta_d = a.simulation(CASE_A, "paper", "paper").theta_desired_rad
    assert rows["planar_reference"]["pitch_rad"] == pytest.approx(theta_d)
    weight = a.vehicle.total_mass_kg() * GRAVITY_M_S2
    assert theta_d == pytest.approx(math.atan(a.task.force_N / weight), rel=1e-6)
    fs = data["fullsystem"]
    static = fs["scenario3d"]["static_equilibrium"]
    assert rows["3d_statics_friction"]["torques_Nm"] == static["servo_torques_Nm"]
    assert rows["3d_statics_friction"]["pitch_rad"] == static["pitch_rad"]
    rest = rest_equilibrium(default_robot, a.task.force_N, a.contact_config)
    assert rows["3d_statics_rest"]["torques_Nm"] == pytest.approx(rest.servo_torques_Nm,
                                                                 abs=1e-9)
    assert rows["3d_statics_rest"]["pitch_rad"] == pytest.approx(rest.pitch_rad, abs=1e-9)
    hold = fs["steady_contact"]
    assert rows["3d_hold"]["pitch_rad"] == hold["steady_pitch_rad"]
    assert rows["3d_hold"]["torques_Nm"] == hold["steady_servo_torques_Nm"]
    # the printed table says the same, to its digits
    table = _table(doc)
    assert len(table.rows) == len(rows)
    n = len(a.vehicle.joint_names)
    for cells, row in zip(table.rows, rows.values(), strict=True):
        if row["torques_Nm"] is not None:
            printed = [float(c) for c in cells[2:2 + n]]
            want = [0.0 if abs(t) < 1e-9 else float(cell(t)) for t in row["torques_Nm"]]
            assert printed == want, row["key"]
        if row["pitch_rad"] is not None:
            assert cells[1] == f"{row['pitch_rad']:.{ANGLE_DECIMALS}f} rad"
        if row["config_rad"] is not None:
            assert cells[2 + n] == angles(row["config_rad"])
    # the thrust and held-force columns: the planar statics' T1 and largest force, the 3-D
    # statics' largest rotor thrust and holdable force (one side's rotors against one rotor)
    eq, st, run = a.equilibrium, a.statics, fs["scenario3d"]
    side = (f"T1 (front) {eq.T1_N:.2f} N of " if eq.T1_N >= eq.T2_N
            else f"T2 (rear) {eq.T2_N:.2f} N of ")
    assert rows["planar_statics"]["thrust"].startswith(side)
    assert rows["planar_statics"]["holds"].startswith(f"{cell(st.max_static_force_N)} N (")
    assert rows["3d_statics_friction"]["thrust"] == (
        f"{max(static['rotor_thrusts_N']):.2f} N of {cell(run['rotor_thrust_limit_N'])} N "
        "per rotor")
    if run["static_holdable_force_N"] is not None:
        assert rows["3d_statics_friction"]["holds"].startswith(
            f"{cell(run['static_holdable_force_N'])} N (")
    for cells, row in zip(table.rows, rows.values(), strict=True):
        assert cells[3 + n] == (row["thrust"] or "—") and cells[4 + n] == (row["holds"] or "—")
    # the sizing row's torques are the heat check's press torques the sizing table prints
    heat = {h["name"]: h for h in data["sizing"]["heat"]}
    for name, t in zip(a.vehicle.joint_names, tau, strict=True):
        assert heat[name]["press_torque_Nm"] == pytest.approx(t, abs=1e-12)
    assert "One contact pose, several models" in md


def test_the_workspace_figures_draw_the_contact_pose(built):
    a, _, _, _ = built
    import matplotlib.pyplot as plt

    from amdesign.workspace.figures import xz_plot

    drawn = a.workspace.at_pose(a.vehicle, a.contact_config)
    assert drawn.mesh is a.workspace.mesh  # shared, not rebuilt
    fig = xz_plot(drawn, a.vehicle, pose_label="contact pose")
    ax = fig.axes[0]
    line = next(ln for ln in ax.get_lines() if ln.get_label() == "contact pose")
    tip = a.vehicle.ee_placement(a.contact_config).translation
    assert line.get_xdata()[-1] == pytest.approx(tip[0], abs=1e-9)
    assert line.get_ydata()[-1] == pytest.approx(tip[2], abs=1e-9)
    assert f"body pitch {a.equilibrium.pitch_rad:.3f} rad" in ax.get_title()
    assert "°" not in ax.get_title()
    plt.close(fig)


def test_every_link_in_the_markdown_has_its_anchor(built):
    """report.md's '(see [fig-…](#fig-…))' links land in report.md itself: each figure has
    an anchor, each section one before its heading (before: the figure anchors were
    index.html's; then Pandoc's '{#id}' heading attributes, which GitHub shows as text)."""
    _, _, md, _ = built
    targets = set(re.findall(r"\]\(#([^)\s]+)\)", md))
    assert any(t.startswith("fig-") for t in targets), "the findings link their figures"
    anchors = set(re.findall(r'<a id="([^"]+)"></a>', md))
    assert targets <= anchors, sorted(targets - anchors)
    assert "{#" not in md


def test_the_verdict_says_what_already_passes(built):
    """Beside what blocks the task, the verdict lists the OK findings (short ones), each
    as the findings list words it (a reader sees what the design does well)."""
    from amdesign.report.sections.verdict import LONG_OK_CODES
    from amdesign.verdict import OK

    _, doc, _, _ = built
    sec = next(s for s in doc.sections if s.id == "verdict")
    table = next(t for t in sec.tables if t.caption.startswith("What already passes"))
    want = [[f.subject, f.message] for f in doc.findings  # the report's findings list
            if f.level == OK and f.code not in LONG_OK_CODES]
    assert want and table.rows == want
    assert any("CoG shift" in m for _, m in table.rows)


def test_the_held_force_says_what_limits_it():
    """The 3-D statics' 'holds at rest' names the causes that limit a held force (thrust,
    servos), adds the servos' giving way only when they are among them, and does not call
    a force held when the precheck found it held only to under 1 %."""
    from amdesign.report.sections.reconcile import _holds_3d

    both = _holds_3d(4.71, ["thrust_above_limit", "servo_torque"])
    assert both.startswith("4.71 N (at the task's force: ") and "servos give way" in both
    thrust = _holds_3d(3.0, ["thrust_above_limit", "wall_unreachable"])
    assert "servos" not in thrust and "wall" not in thrust.split("(", 1)[1].split(":")[0]
    assert _holds_3d(None, []) == _holds_3d(None, ["wall_unreachable"]) \
        == "at least the task's force (no limit at rest)"
    assert _holds_3d(None, ["servo_torque"]).startswith("under 1 % of the task's force")
