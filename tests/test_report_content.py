"""What the report says and links: its data files, captions with joint names, units in
brackets, the CoG pose in rad with its free joints, the 3-D volume, the side view."""

from __future__ import annotations

import re
from html.parser import HTMLParser

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.hrefs: list[str] = []
        self.captions: list[str] = []
        self._in_caption = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "a" and not a.get("href", "#").startswith("#"):
            self.hrefs.append(a["href"])
        self._in_caption = tag == "figcaption"

    def handle_data(self, data):
        if self._in_caption:
            self.captions.append(data)
            self._in_caption = False


@pytest.fixture(scope="module")
def report(quick_report):
    """The shared quick report (shared_fixtures.py), its page and the page's links."""
    folder, doc = quick_report.folder, quick_report.doc
    html = (folder / "index.html").read_text()
    parser = _Links()
    parser.feed(html)
    return folder, doc, html, parser


def test_html_links_every_data_file_and_each_link_exists(report):
    folder, _, _, links = report
    for href in links.hrefs:
        assert (folder / href).is_file(), href
    for required in ("report.json", "report.md", "robot.urdf", "workspace.stl",
                     "data/statics.csv", "data/sim_case_a_paper.csv", "data/transition.csv"):
        assert required in links.hrefs, required
    header = (folder / "data" / "statics.csv").read_text().splitlines()[0]
    assert header == "force_N,pitch_rad,T1_N,T2_N"
    md = (folder / "report.md").read_text()
    assert "[`report.json`](report.json)" in md and "(data/statics.csv)" in md


def test_torque_map_captions_name_the_joints(report):
    _, _, html, links = report
    maps = [c for c in links.captions if "the torque it must deliver" in c]
    assert [c.split(":")[0] for c in maps] == ["joint1", "joint2", "joint3"]
    assert not any("torque_map_" in c for c in links.captions)


def test_units_are_written_in_brackets(report):
    _, _, html, _ = report
    body = html[html.index("<body>"):]
    old = re.findall(r"\((?:m|mm|kg|m²|m³|cm²|cm³|N|N·m|s|rad|deg)\)", body)
    assert old == []
    assert "reach max / min [m]" in body and "mass [kg]" in body


def test_cog_pose_in_rad_with_its_free_joint(report):
    _, doc, html, _ = report
    text = next(p for s in doc.sections if s.id == "cog" for p in s.paragraphs)
    pose = re.search(r"at q = (\([^)]*\) rad)", text).group(1)
    assert pose.startswith("(any, ") and "e-0" not in pose and "-0.0" not in pose
    assert "does not depend on joint1" in text


def test_the_3d_volume_is_a_figure(report):
    folder, doc, _, _ = report
    fig = next(f for s in doc.sections for f in s.figures if f.id == "fig-workspace-3d")
    assert (folder / fig.path).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "m³" in fig.caption


def test_side_view_names_joints_in_a_legend_not_on_the_drawing(borinot):
    import matplotlib.pyplot as plt

    from amdesign.report.render import draw_side_view

    fig, ax = plt.subplots()
    draw_side_view(borinot, np.zeros(borinot.nq), ax)
    labels = [t.get_text() for t in ax.texts]
    assert labels and all(len(t) <= 2 for t in labels)  # numbers only, no long names
    legend = [line.get_label() for line in ax.get_lines()]
    for name in borinot.joint_names:
        assert any(name in entry for entry in legend), name
    assert ax.get_xlabel() == "x [m], towards the wall" and ax.get_ylabel() == "z [m], up"
    plt.close(fig)


def test_side_view_file_is_sized_to_the_drawing(report):
    from matplotlib.image import imread

    folder = report[0]
    img = imread(folder / "figures" / "side_view.png")[:, :, :3]
    inked = np.flatnonzero((img < 0.95).any(axis=(1, 2)))  # rows with anything drawn
    h = img.shape[0]
    assert inked[0] < 0.05 * h and inked[-1] > 0.95 * h  # no empty band above or below


def test_side_view_svg_is_the_same_file_when_drawn_again(quick_report, default_robot, tmp_path):
    """The report's side view drawn again for the same robot and pose gives the same SVG,
    byte for byte (no date in it; its element ids from a fixed salt, not random)."""
    from amdesign.report.sections.design import _side_view

    q = quick_report.assessment.contact.config_rad
    _side_view(default_robot, q, tmp_path / "side_view.png")
    again = (tmp_path / "side_view.svg").read_bytes()
    assert b"<dc:date>" not in again
    assert again == (quick_report.folder / "figures" / "side_view.svg").read_bytes()


def test_the_page_opens_with_the_verdict_then_every_finding(report):
    """Read in a minute: the headline first, then the whole list, then the sections."""
    folder, doc, html, _ = report
    body = html[html.index("<body>"):]
    verdict, listed = body.index('<h2 id="verdict">'), body.index('<h2 id="findings">')
    assert verdict < listed < body.index('<h2 id="design">')
    assert doc.sections[0].id == "verdict"
    md = (folder / "report.md").read_text()
    assert md.index("## Verdict") < md.index("## All findings") < md.index("## The design")
    assert md.count("- **FAIL**") + md.count("- **WARN**") + md.count("- **OK**") == \
        len(doc.findings)
