"""The one number formatter of the CLI and the report."""

import math

import numpy as np

from amdesign.formatting import (
    MISSING,
    NO_LOAD,
    NO_LOAD_NM,
    degrees,
    fixed,
    label,
    margin,
    number,
    numbers,
    torque,
)
from amdesign.report.document import cell


def test_number_significant_digits_and_no_negative_zero():
    assert number(0.58512) == "0.585"
    assert number(-0.0) == "0" and number(-1e-30, 3) == "-1e-30"
    assert number(2.194e-06) == "2.19e-06"
    assert number(None) == MISSING and number(math.nan) == MISSING
    assert number(True) == "yes" and number(np.bool_(False)) == "no"
    assert number(np.int64(12)) == "12" and number(7) == "7"
    assert number(math.inf) == "∞"


def test_fixed_never_prints_minus_zero():
    assert fixed(-0.0001) == "0.00" and fixed(-0.004, 2) == "0.00"
    assert fixed(-0.006, 2) == "-0.01" and fixed(3.14159, 3) == "3.142"
    assert fixed(None) == MISSING


def test_degrees_rounds_noise_and_names_free_joints():
    q = [-0.23946, 5.215e-08 * math.pi / 180, -6.057e-08]
    assert degrees(q) == "(-13.7, 0.0, 0.0)°"
    assert degrees(q, free=[0]) == "(any, 0.0, 0.0)°"
    assert degrees([math.pi / 2, -math.pi / 4], 0) == "(90, -45)°"
    assert degrees(None) == MISSING


def test_lists_and_labels():
    assert numbers([0.44612, 0.5251]) == "[0.446, 0.525]"
    assert numbers([0.001, -0.002], scale=1000) == "[1, -2]"
    assert numbers(None) == MISSING
    assert label("reach", "m") == "reach [m]" and label("pose", None) == "pose"


def test_the_report_cell_is_the_same_formatter():
    for x in (0.123456, -0.0, None, True, 3, 1e-9):
        assert cell(x) == number(x)


def test_label_writes_powers_as_superscripts():
    assert label("manipulability", "m^3/rad^3") == "manipulability [m³/rad³]"
    assert label("area", "m²") == "area [m²]"


def test_a_margin_without_load_is_no_load():
    assert margin(3.0781) == "3.08" and margin(None) == MISSING
    assert margin(387583847894619904.0, 7.7e-19) == NO_LOAD
    assert margin(387583847894619904.0) == NO_LOAD and margin(math.inf) == NO_LOAD
    assert margin(2841.88, 0.0106) == "2841.88"
    assert margin(5.0, 0.0) == NO_LOAD


def test_a_torque_below_no_load_prints_as_zero():
    """9.4e-15 N·m is the rounding of a zero (a yaw joint pressing square): 0, not 9.42e-15;
    a real torque keeps its digits, a missing one its dash."""
    assert torque(9.42e-15) == "0" and torque(-3.9e-15, 4) == "0"
    assert torque(0.5 * NO_LOAD_NM) == "0" and torque(2 * NO_LOAD_NM) == "2e-06"
    assert torque(1.4712) == "1.47" and torque(None) == "—"
