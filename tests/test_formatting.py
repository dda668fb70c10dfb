"""The one number formatter of the CLI and the report."""

import math

import numpy as np

from amdesign.formatting import (
    MISSING,
    NO_LOAD,
    NO_LOAD_NM,
    angles,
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


def test_angles_in_rad_name_free_joints_and_missing_values():
    """A pose in rad to three decimals with its unit, a free joint as 'any', never -0."""
    assert angles([-0.2391, 0.0, -1e-9]) == "(-0.239, 0.000, 0.000) rad"
    assert angles([0.5, 0.25], free=[0]) == "(any, 0.250) rad"
    assert angles(None) == MISSING and angles([None, 1.0]) == f"({MISSING}, 1.000) rad"
