"""`amdesign compare`: one page for several designs, written whole."""

from __future__ import annotations

import json
from html.parser import HTMLParser
from importlib import resources

import pytest
from helpers import runner

from amdesign.cli.app import app
from amdesign.report.compare import KEY_NUMBERS, _generic, _key_cell, _peak_torque, _slugs


class _Page(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.images: list[str] = []
        self.links: list[str] = []
        self.sections: dict[str, int] = {}
        self._section: str | None = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "h2":
            self._section = a.get("id")
            self.sections[self._section] = 0
        if tag == "img":
            self.images.append(a["src"])
            self.sections[self._section] += 1
        if tag == "a" and not a.get("href", "#").startswith("#"):
            self.links.append(a["href"])


@pytest.fixture(scope="module")
def designs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("designs")
    text = resources.files("amdesign.data").joinpath("default_design.toml").read_text()
    a = folder / "a.toml"
    a.write_text(text)
    b = folder / "b.toml"
    b.write_text(text.replace('name = "m100-rrr"', 'name = "m100-long"', 1)
                 .replace("lengths_m = [0.06, 0.32, 0.205]", "lengths_m = [0.06, 0.36, 0.24]"))
    return a, b


@pytest.fixture(scope="module")
def comparison(designs, tmp_path_factory):
    out = tmp_path_factory.mktemp("cmp") / "ab"
    res = runner.invoke(app, ["compare", str(designs[0]), str(designs[1]), "--samples", "4000",
                              "--grid", "6", "-o", str(out)])
    assert res.exit_code == 0, res.output
    return out, json.loads((out / "report.json").read_text()), res.stdout


def test_compare_writes_one_page_and_each_report(comparison):
    out, doc, _ = comparison
    for name in ("index.html", "report.md", "report.json", ".amdesign-report"):
        assert (out / name).is_file(), name
    assert [d["name"] for d in doc["designs"]] == ["m100-rrr", "m100-long"]
    for d in doc["designs"]:
        assert (out / d["folder"] / "index.html").is_file()
        assert d["report"]["title"].endswith(d["name"])
    assert doc["title"] == "amdesign comparison: m100-rrr vs m100-long"
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".")]  # no temp left


def test_compare_figures_side_by_side_and_every_file_exists(comparison):
    out, _, _ = comparison
    page = _Page()
    page.feed((out / "index.html").read_text())
    for src in page.images + page.links:
        assert (out / src).is_file(), src
    figure_sections = {k: v for k, v in page.sections.items() if k.startswith("cmp-fig")}
    assert figure_sections and set(figure_sections.values()) == {2}
    assert "cmp-fig-torque_map_joint2" in figure_sections and "cmp-fig-side-view" in \
        figure_sections


def test_compare_tables_every_finding_and_the_key_numbers(comparison):
    out, doc, _ = comparison
    n_findings = sum(len(d["report"]["findings"]) for d in doc["designs"])
    md = (out / "report.md").read_text()
    section = md[md.index("Every finding of every design"):].split("\n## ")[0]
    rows = [ln for ln in section.splitlines() if ln.startswith("| m100")]
    assert len(rows) == n_findings > 0
    keys = doc["key_numbers"]
    assert list(keys) == [label for label, _ in KEY_NUMBERS]
    reach = keys["reach max [m]"]
    assert reach["m100-long"] > reach["m100-rrr"]  # longer links reach further
    assert reach["m100-rrr"] == doc["designs"][0]["report"]["workspace"]["reach_max_m"]


def test_the_page_opens_with_what_differs_in_task_and_assumptions(comparison):
    """The comparison page, not only the terminal, says what differs before any number
    (here: the lengths only, so one task and one set of assumptions) and lists the
    estimated figures of the servos both designs use, once each, as the terminal does."""
    from amdesign.report.differences import SAME

    out, doc, stdout = comparison
    assert doc["differences"] == []
    estimates = {e["what"]: e["values"] for e in doc["servo_estimates"]}
    assert estimates["assumption: MKS HV777: mass"] == ["72 g", "72 g"]
    md = (out / "report.md").read_text()
    overview = md[md.index("The designs side by side"):].split("\n## ")[0]
    assert f"{SAME[0].upper()}{SAME[1:]}." in overview
    assert overview.index("Servo figures that are estimates") < overview.index("Key numbers")
    assert SAME in stdout and "Servo figures that are estimates" in stdout


def test_the_page_says_what_the_designs_change_and_headings_are_every_design_s(comparison):
    """The first table names the design fields that differ (here the link lengths), and
    a side-by-side heading carries no one design's numbers (it read the first design's
    contact pose and workspace volume over both designs' figures)."""
    out, doc, stdout = comparison
    assert [c["what"] for c in doc["design_changes"]] == ["arm.lengths_m"]
    assert doc["design_changes"][0]["values"] == ["0.06, 0.32, 0.205", "0.06, 0.36, 0.24"]
    md = (out / "report.md").read_text()
    assert md.index("What the designs change (1 design field)") < md.index("Key numbers")
    assert "What the designs change" in stdout
    pose = doc["designs"][0]["report"]["contact_config_rad"]
    first_pose = "(" + ", ".join(f"{v:.3f}" for v in pose) + ") rad"
    headings = [ln for ln in md.splitlines() if ln.startswith("## ")]
    assert not [h for h in headings if first_pose in h or "m³" in h]
    assert any("the contact pose, to scale" in h for h in headings)


def test_compare_human_output_fits_80_columns(comparison):
    stdout = comparison[2]
    lines = [ln for ln in stdout.splitlines() if not ln.startswith("wrote ")]  # paths whole
    assert "…" not in stdout and max(map(len, lines)) <= 80
    assert "reach max" in stdout and "m100-long" in stdout


def test_compare_bad_input_is_one_line_and_writes_nothing(designs, tmp_path):
    out = tmp_path / "none"
    for args in (["compare", str(designs[0])],
                 ["compare", str(designs[0]), str(tmp_path / "missing.toml")],
                 ["compare", str(designs[0]), str(designs[1]), "--samples", "10"]):
        res = runner.invoke(app, [*args, "-o", str(out)])
        assert res.exit_code != 0
        lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
        assert len(lines) == 1 and lines[0].startswith("error: "), res.stderr
        assert not out.exists()


def test_slugs_are_file_safe_and_unique():
    assert _slugs(["a b", "a b", "x/../y", ""]) == ["a-b", "a-b-2", "x-..-y", "design"]


def _assessed(tmp_path, edits: dict[str, tuple[str, str]]):
    """The default design and variants of it (name: (text replaced, replacement)),
    assessed (nothing is computed until asked: the differences read the task and the
    assumptions only)."""
    from amdesign.assessment import assess
    from amdesign.cli.options import resolve_design
    from amdesign.robot import robot_from_design

    text = resources.files("amdesign.data").joinpath("default_design.toml").read_text()
    out = []
    for name, (old, new) in {"m100-rrr": ("", ""), **edits}.items():
        path = tmp_path / f"{name}.toml"
        assert old in text
        path.write_text(text.replace('name = "m100-rrr"', f'name = "{name}"', 1)
                        .replace(old, new, 1))
        out.append(assess(robot_from_design(resolve_design(path, None))))
    return out


SERVOS = 'servos = ["MKS DS1220", "MKS HV777", "Hitec HS-77BB"]'


def test_other_servos_are_a_design_choice_not_a_different_assumption(tmp_path):
    """Designs that differ only in their servos answer one task on one set of
    assumptions: no difference (before: every estimated figure of a servo only one design
    uses was 'a different assumption', 11 on this pair); those figures are listed as each
    design's own, '(servo not used)' for the other."""
    from amdesign.report.differences import NOT_USED, differences, servo_estimates

    a = _assessed(tmp_path, {"m100-xm": (SERVOS, 'servos = ["Dynamixel XM540-W270", '
                                         '"Dynamixel XM540-W270", "Dynamixel XM430-W350"]')})
    assert differences(a) == []
    from amdesign.report.differences import design_changes

    assert [c["what"] for c in design_changes(a)] == ["arm.servos"]  # what they change
    rows = {r["what"]: r["values"] for r in servo_estimates(a)}
    assert rows["assumption: MKS DS1220: stall torque"] == ["2.98 N·m at 8.4 V", NOT_USED]
    assert rows["assumption: Dynamixel XM540-W270: continuous torque"][0] == NOT_USED
    assert all(NOT_USED in v for v in rows.values())  # no servo is shared by this pair


def test_a_shared_servo_and_a_different_task_are_listed_where_they_belong(tmp_path):
    """The servos kept (their estimates are the same on both: listed as the designs' own,
    not a difference) and another force: the task differs, and what it sets (the force
    and the friction load μ F), nothing else."""
    from amdesign.report.differences import differences, servo_estimates

    a = _assessed(tmp_path, {"m100-9n": ("force_N = 8.5", "force_N = 9.0")})
    diffs = differences(a)
    assert [d["what"] for d in diffs] == ["task.force_N", "assumption: force",
                                          "assumption: friction"]
    assert diffs[0]["values"] == ["8.5", "9.0"]
    rows = {r["what"]: r["values"] for r in servo_estimates(a)}
    assert rows["assumption: MKS HV777: mass"] == ["72 g", "72 g"]


def test_designs_that_share_a_name_keep_their_own_columns():
    """A copied design file keeps its name: two designs called the same had one column
    heading and one key in key_numbers (the other's numbers were lost); each is now told
    apart by its folder."""
    from amdesign.report.compare import design_labels

    assert design_labels(["a", "b"]) == ["a", "b"]
    assert design_labels(["m100-rrr", "m100-rrr", "x"]) == [
        "m100-rrr (m100-rrr/)", "m100-rrr (m100-rrr-2/)", "x"]
    assert len(set(design_labels(["d", "d", "d"]))) == 3


def test_the_force_held_is_the_verdict_s_and_the_pose_s(comparison):
    """The key numbers' force held: the peak check's over the application space (what the
    verdict's capacity finding judges) and at the contact pose, each named (before: one
    'force capacity', the contact pose's, beside a verdict that judged the other)."""
    _, doc, _ = comparison
    keys = doc["key_numbers"]
    for d in doc["designs"]:
        cap = d["report"]["sizing"]["capacity"]
        assert keys["force held, peak check over the application space (the verdict's) [N]"][
            d["name"]] == cap["min_over_set_N"]
        assert keys["force held, peak check at the contact pose [N]"][d["name"]] == \
            cap["max_normal_force_N"]


def test_design_changes_compare_values_not_their_rounding_and_own_servo_figures(tmp_path):
    """Lengths apart in the fifth digit are a change, shown with the digits that tell them
    apart; two designs defining one servo name with other figures differ in it; a URDF
    design's [arm] placeholder and its bookkeeping are not its build (review)."""
    from amdesign.report.differences import design_changes

    a = _assessed(tmp_path, {"m100-b": ("lengths_m = [0.06, 0.32, 0.205]",
                                        "lengths_m = [0.06, 0.32, 0.20512]"),
                             "m100-c": ("lengths_m = [0.06, 0.32, 0.205]",
                                        "lengths_m = [0.06, 0.32, 0.20514]")})
    (row,) = design_changes(a[1:])  # 0.2051 and 0.2051 at 4 digits
    assert row["what"] == "arm.lengths_m"
    assert row["values"] == ["0.06, 0.32, 0.20512", "0.06, 0.32, 0.20514"]
    from amdesign.assessment import assess
    from amdesign.cli.options import resolve_design
    from amdesign.robot import robot_from_design

    text = resources.files("amdesign.data").joinpath("default_design.toml").read_text()
    mine = text.replace(SERVOS, 'servos = ["MKS DS1220", "MKS HV777", "Mine"]')
    b = []
    for name, torque in (("m100-x", 1.0), ("m100-y", 5.0)):
        path = tmp_path / f"{name}.toml"
        path.write_text(mine.replace('name = "m100-rrr"', f'name = "{name}"', 1) + f"""
[[servo]]
name = "Mine"
maker = "Me"
stall_torque_Nm = {torque}
voltage_V = 12.0
speed_s_per_60deg = 0.2
mass_kg = 0.04
dimensions_m = [0.04, 0.02, 0.03]
[servo.sources]
stall_torque = "bench"
""")
        b.append(assess(robot_from_design(resolve_design(path, None))))
    rows = {r["what"]: r["values"] for r in design_changes(b)}
    assert rows["servo Mine: peak_torque_Nm"] == ["1", "5"]
    assert "arm.servos" not in rows


def test_a_number_over_an_empty_application_space_says_so():
    """A design without an application space has no force held over it: the table says
    why ('— (no application space)'), not a bare '—' that reads as not computed; a
    missing number of a design that has one stays '—', and a number is a number."""
    label, read = next((lab, r) for lab, r in KEY_NUMBERS if "over the application" in lab)
    empty = {"workspace": {"application_space": {"area_m2": 0.0}},
             "sizing": {"capacity": {"min_over_set_N": None}}}
    some = {"workspace": {"application_space": {"area_m2": 0.004}},
            "sizing": {"capacity": {"min_over_set_N": None}}}
    held = {"workspace": {"application_space": {"area_m2": 0.004}},
            "sizing": {"capacity": {"min_over_set_N": 2.125}}}
    assert _key_cell(label, read, empty) == "— (no application space)"
    assert _key_cell(label, read, some) == "—"
    assert _key_cell(label, read, held) == "2.12"
    arm, read_arm = KEY_NUMBERS[0]
    assert _key_cell(arm, read_arm, empty) == "—"  # not a number over the application space


def test_a_slide_is_no_torque_and_its_pose_no_heading():
    """A prismatic joint's load is a force: the key numbers' peak joint torque is over the
    revolute joints (review: 7.19 N of a slide read as 7.19 N·m); a pose printed with mixed
    units is the design's own number, left out of the side-by-side heading (review: the
    heading kept the first design's pose, cut at its ';')."""
    data = {"design": {"dh": {"rows": [{"joint": "shoulder", "variable": "theta"},
                                       {"joint": "extend", "variable": "d"}]}},
            "sizing": {"joints": [{"name": "shoulder", "torque_total_Nm": 2.22},
                                  {"name": "extend", "torque_total_Nm": 7.19}]}}
    assert _peak_torque(data) == 2.22
    assert _peak_torque({"sizing": data["sizing"]}) == 7.19  # no DH rows: every joint
    caption = "X-Z workspace at the contact pose (-0.320, 0.000, 0.157) (rad; m for extend), 0.3 m³"
    assert _generic(caption) == "X-Z workspace at the contact pose"
    assert _generic("at the pose (0.000, 0.611, -0.262) rad.") == "at the pose."
