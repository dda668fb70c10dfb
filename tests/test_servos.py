"""The servo catalogue: every shipped figure has a source, the ratings are sound, and a bad
catalogue entry, a user's own catalogue and a design's [[servo]] tables behave."""

from __future__ import annotations

import json
import tomllib
from importlib import resources

import helpers
import pytest

from amdesign.design import default_design, design_from_dict
from amdesign.errors import CatalogueError, DesignError
from amdesign.servos import FIGURES, load_catalogue, read_catalogue_file

GOOD = """
[[servo]]
name = "My servo"
maker = "Me"
stall_torque_Nm = {stall}
voltage_V = 12.0
speed_s_per_60deg = 0.2
mass_kg = {mass}
dimensions_m = [0.04, 0.02, 0.03]
{extra}
[servo.sources]
stall_torque = "my bench"
"""


def _file(tmp_path, stall=9.0, mass=0.05, extra=""):
    p = tmp_path / "servos.toml"
    p.write_text(GOOD.format(stall=stall, mass=mass, extra=extra))
    return p


def test_every_shipped_servo_is_rated_and_sourced():
    doc = tomllib.loads(resources.files("amdesign.data").joinpath("servos.toml").read_text())
    assert 0.0 < doc["continuous_rule"] <= 1.0 and "ROBOTIS" in doc["continuous_rule_source"]
    cat = load_catalogue()
    assert len(cat) == len(doc["servo"]) == 35
    for s in cat:
        assert 0.0 < s.continuous_torque_Nm <= s.peak_torque_Nm
        assert set(s.estimates) <= set(FIGURES)
        for fig in ("stall_torque", "voltage", "speed", "mass", "dimensions",
                    "continuous_torque"):
            assert s.source(fig), (s.name, fig)
    # the paper's servos stay estimates (no maker page found); most others are checked
    assert {s.name for s in cat if s.estimated("stall_torque")} >= {"MKS DS1220", "MKS HV777"}
    assert sum(not s.estimates for s in cat) >= 20


@pytest.mark.parametrize("extra, stall, needle", [
    ("", 0.0, "stall_torque_Nm = 0.0"),
    ("", -1.0, "must be a positive"),
    ("continuous_torque_Nm = 12.0", 9.0, "above its peak"),
    ("colour = 'red'", 9.0, "unknown field 'colour'; allowed: continuous_torque_Nm, "),
    # a misspelt field: the closest name, as a design file's errors give it
    ("stall_torqe_Nm = 3.0", 9.0, r"unknown field 'stall_torqe_Nm' \(did you mean "
                                  r"'stall_torque_Nm'\?\)"),
])
def test_a_bad_catalogue_entry_is_one_line(tmp_path, extra, stall, needle):
    with pytest.raises(CatalogueError, match=needle):
        read_catalogue_file(_file(tmp_path, stall=stall, extra=extra))
    helpers.one_line_error(helpers.invoke("size", "--samples", "1000", "--servos",
                                          str(_file(tmp_path, stall=stall, extra=extra))),
                           "My servo")


def test_a_missing_torque_and_a_clash_with_a_shipped_name(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(GOOD.format(stall=1.0, mass=0.05, extra="").replace("stall_torque_Nm = 1.0",
                                                                      ""))
    with pytest.raises(CatalogueError, match="missing stall_torque_Nm"):
        read_catalogue_file(p)
    clash = _file(tmp_path).read_text().replace("My servo", "MKS HV777")
    p.write_text(clash)
    helpers.one_line_error(helpers.invoke("size", "--samples", "1000", "--servos", str(p)),
                           "MKS HV777", "already")


def test_a_design_names_its_own_servo_and_the_selection_takes_a_user_file(tmp_path):
    data = default_design().model_dump()
    data["servo"] = [{"name": "Bench servo", "maker": "Me", "stall_torque_Nm": 9.0,
                      "voltage_V": 12.0, "speed_s_per_60deg": 0.2, "mass_kg": 0.05,
                      "dimensions_m": [0.04, 0.02, 0.03], "sources": {"stall_torque": "b"}}]
    data["arm"]["servos"] = ["Bench servo", "MKS HV777", "Hitec HS-77BB"]
    d = design_from_dict(data)
    s = d.servo_named("Bench servo")
    assert s.peak_torque_Nm == 9.0 and s.continuous_torque_Nm == pytest.approx(0.2 * 9.0)
    data["arm"]["servos"][0] = "Unknown servo"
    with pytest.raises(DesignError, match="Unknown servo.*not in the servo catalogue"):
        design_from_dict(data)
    # a strong light user servo: the selection picks it
    doc = helpers.ok_json(helpers.invoke(
        "size", "--samples", "2000", "--select", "--json", "--servos",
        str(_file(tmp_path, stall=20.0, mass=0.01))))
    assert "My servo" in [j["servo"] for j in doc["selection"]["joints"]]


def test_the_design_sets_its_continuous_rule():
    data = default_design().model_dump()
    data["arm"]["continuous_rule"] = 0.5
    d = design_from_dict(data)
    s = d.servo_named("MKS HV777")
    assert s.continuous_torque_Nm == pytest.approx(0.5 * s.peak_torque_Nm)
    assert d.continuous_rule[1] == "the design's arm.continuous_rule"
    data["arm"]["continuous_rule"] = 1.5
    with pytest.raises(DesignError, match="continuous_rule"):
        design_from_dict(data)


@pytest.mark.parametrize("args, needle", [
    (["--press-time", "40"], "press_s"),
    (["--press-time", "0"], "--press-time"),
    (["--cycle-time", "-1"], "--cycle-time"),
])
def test_a_duty_cycle_that_cannot_be_is_one_line(args, needle):
    line = helpers.one_line_error(helpers.invoke("size", "--samples", "1000", *args), needle)
    assert "{" not in line  # the fields named, not the whole task dumped


def test_the_duty_cycle_moves_the_heat_check():
    short = helpers.ok_json(helpers.invoke("size", "--samples", "2000", "--json",
                                           "--press-time", "0.5"))
    long = helpers.ok_json(helpers.invoke("size", "--samples", "2000", "--json",
                                          "--press-time", "20"))
    for a, b in zip(short["heat"], long["heat"], strict=True):
        assert a["rms_torque_Nm"] < b["rms_torque_Nm"]
        assert a["longest_press_s"] == pytest.approx(b["longest_press_s"])  # the servo's own


def test_a_design_names_a_servo_of_the_servos_file(tmp_path):
    """The README: a design's servos come from the catalogue, its own [[servo]] tables or a
    file given with --servos. Before: naming a --servos servo in arm.servos was refused
    ('not in the servo catalogue'), although the selection proposed it."""
    text = resources.files("amdesign.data").joinpath("default_design.toml").read_text()
    old = 'servos = ["MKS DS1220", "MKS HV777", "Hitec HS-77BB"]'
    design = tmp_path / "mine.toml"
    design.write_text(text.replace(old, 'servos = ["MKS DS1220", "MKS HV777", "My servo"]'))
    servos = _file(tmp_path, stall=2.4, mass=0.04)
    code, out, err = helpers.invoke_main(["size", "--design", str(design), "--servos",
                                          str(servos), "--samples", "1000", "--json"])
    assert code == 0, err
    doc = json.loads(out)
    assert [j["servo"] for j in doc["joints"]] == ["MKS DS1220", "MKS HV777", "My servo"]
    assert doc["joints"][2]["peak_rating_Nm"] == pytest.approx(2.4)
    # without the file the name is unknown: one line naming it
    helpers.one_line_error(helpers.invoke("size", "--design", str(design), "--samples",
                                          "1000"), "'My servo' is not in the servo catalogue")


def test_the_catalogue_header_counts_what_it_holds():
    """The header's schema note names how many servos follow and which publish a
    continuous torque (it said 'none of the 15 below' over 35 servos, one with it)."""
    import re

    text = resources.files("amdesign.data").joinpath("servos.toml").read_text()
    doc = tomllib.loads(text)
    n, named = re.search(r"of the (\d+) below: the (.+?) only\)", text).groups()
    assert int(n) == len(doc["servo"])
    published = [s["name"] for s in doc["servo"]
                 if "continuous_torque_Nm" in s or "continuous_torque_kgcm" in s]
    assert published == [named]
