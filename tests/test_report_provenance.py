"""Honest labels for any robot (report/provenance.py, the design section): the platform's own
name, "no design file" for a bare URDF, every borrowed figure marked and listed; and a
vehicle that cannot hover gets a sentence instead of the in-flight sections."""

import pytest
from helpers import BORINOT_EE, assessment

from amdesign.cli.robot_args import build_robot
from amdesign.design import default_design, load_design
from amdesign.equilibrium import GRAVITY_M_S2, hover_margin_N
from amdesign.report import build
from amdesign.report.context import ReportContext
from amdesign.report.provenance import provenance
from amdesign.report.sections.design import design_section
from amdesign.robot import robot_from_design


@pytest.fixture(scope="module")
def bare(borinot_path):
    """borinot's URDF given bare (``--urdf FILE --ee-frame NAME``): no design file."""
    return build_robot(urdf=borinot_path, ee_frame=BORINOT_EE)


def test_a_generated_design_borrows_nothing(robot):
    p = provenance(robot)
    assert p.platform == "DJI Matrice 100" and p.borrowed == ()
    assert provenance(robot, "mine.toml").design_file == "design file mine.toml"


def test_a_bare_urdf_has_no_design_file_and_borrows_all_but_its_body(bare):
    p = provenance(bare)
    assert p.design_file == "no design file" and "Matrice" not in p.platform
    assert bare.root_link in p.platform
    assert "platform.max_takeoff_mass_kg" in p.fields and "task.force_N" in p.fields
    assert "platform.mass_kg" not in p.fields and "platform.name" not in p.fields
    assert p.lender == "the default design 'm100-rrr'"
    # its payload limit is the borrowed take-off mass less its own body, not the lender's
    assert bare.design.platform.mass_kg == bare.platform_mass_kg
    assert bare.design.platform.payload_limit_kg == pytest.approx(
        default_design().platform.max_takeoff_mass_kg - bare.platform_mass_kg)


def test_a_design_around_a_urdf_lists_what_it_left_out():
    d = load_design("examples/borinot.toml")
    r = robot_from_design(d)
    p = provenance(r, "examples/borinot.toml")
    assert p.platform == "Borinot" and p.design_file == "design file examples/borinot.toml"
    assert [f for f, _ in p.borrowed] == d.robot.borrowed


def test_the_design_section_labels_a_bare_urdf(bare, tmp_path):
    a = assessment(bare, samples=3000)
    part = design_section(ReportContext(a, tmp_path))
    section = part.sections[0]
    text = " ".join(section.paragraphs)
    assert "platform: DJI Matrice 100" not in text and f"platform: {bare.root_link}" in text
    assert "No design file" in text and "the design file as written" not in text
    assert "(borrowed)" in text  # the task's figures, where the task is stated
    mass = {row[0]: row[1] for row in section.tables[0].rows}
    assert "max take-off (borrowed)" in mass and "payload limit (borrowed)" in mass
    borrowed = section.tables[1]
    assert borrowed.caption == "Borrowed from the default design 'm100-rrr'"
    assert ["task.force_N", "8.5"] in borrowed.rows


def test_an_overridden_task_figure_is_not_marked_borrowed(bare, tmp_path):
    task = bare.design.task.replace(force_N=4.0)
    a = assessment(bare, task, samples=3000)
    text = " ".join(design_section(ReportContext(a, tmp_path, ("--force 4",))).sections[0]
                    .paragraphs)
    assert "press 4 N along" in text and "friction μ = 0.583 (borrowed)" in text


def test_hover_margin(robot):
    plat = robot.design.platform
    assert hover_margin_N(robot) == pytest.approx(
        2 * plat.thrust_limit_N - robot.total_mass_kg() * GRAVITY_M_S2)
    q = robot.neutral()
    margin = hover_margin_N(robot, q)
    assert 0.0 < margin < hover_margin_N(robot)
    heavy = robot_from_design(default_design().model_copy(update={"platform": plat.model_copy(
        update={"thrust_limit_N": 10.0})}))
    assert hover_margin_N(heavy) < 0.0 and hover_margin_N(heavy, q) < 0.0


def test_a_vehicle_that_cannot_hover_skips_the_in_flight_sections(robot, tmp_path,
                                                                 monkeypatch):
    from amdesign import assessment_3d

    monkeypatch.setattr(assessment_3d, "hover_margin_N", lambda vehicle, q=None: -6.0)
    ran = []
    monkeypatch.setattr(build, "SECTIONS", tuple(
        (step, (lambda ctx, f=f: ran.append(f) or f(ctx)) if step in build.IN_FLIGHT else f)
        for step, f in build.SECTIONS))
    a = assessment(robot, samples=3000, sweep_grid=5)
    doc = build.build_report(a, tmp_path)
    assert ran == []
    ids = [s.id for s in doc.sections]
    assert "dynamics" in ids and not {"simulation", "transition", "feasibility",
                                      "fullsystem"} & set(ids)
    text = next(s for s in doc.sections if s.id == "dynamics").paragraphs[0]
    assert text.startswith("Not run: the vehicle cannot hover") and "6 N beyond" in text
    assert doc.data["dynamics"] == {"run": False, "reason": "cannot hover",
                                    "hover_margin_N": -6.0}
    assert not any(f.code.startswith("simulation") for f in doc.findings)
