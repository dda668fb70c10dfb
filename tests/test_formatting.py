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


def test_two_values_compared_print_apart():
    """A comparison printed reads as it compares: 2.9816 > 2.9812 is '2.982 > 2.981', not
    '2.98 > 2.98',
    a margin of 1.49984 against a safety factor of 1.5 is not '1.50' (a FAIL that read
    like a pass); equal values and values apart at 2 decimals keep 2."""
    from amdesign.formatting import decimals_apart, digits_apart

    assert decimals_apart(2.9816, 2.9812) == 3 and decimals_apart(2.98162, 2.98158) == 5
    assert decimals_apart(1.49984, 1.5) == 4 and f"{1.49984:.4f}" == "1.4998"
    assert decimals_apart(3.88, 2.98) == 2 and decimals_apart(1.5, 1.5) == 2
    assert decimals_apart(1.0, 1.0 + 1e-12) == 6  # at most 6
    assert digits_apart(6.6995, 6.7) == 4 and digits_apart(0.437, 0.583) == 3
    assert decimals_apart(math.inf, 1.0) == 2


def test_a_servo_finding_that_fails_by_a_hair_prints_as_a_fail():
    from amdesign.verdict.stages import servo_findings

    joint = {"name": "joint1", "margin": 2.9812 / 1.98773, "peak_rating_Nm": 2.9812,
             "torque_total_Nm": 1.98773, "servo": "S"}
    (f,) = servo_findings([joint], "servo_margin_contact", "at the contact pose", 1.5, "FAIL")
    assert f.level == "FAIL"
    assert "= 2.982 N·m > its peak rating 2.981 N·m (margin 1.4998)" in f.message


def test_counted_makes_the_noun_plural_unless_one():
    from amdesign.formatting import counted

    assert counted(1, "warning") == "1 warning"
    assert [counted(n, "blocking finding") for n in (0, 2)] == \
        ["0 blocking findings", "2 blocking findings"]


def test_number_up_never_prints_below_the_value():
    """A least value that passes is printed rounded up at its third digit, so the printed
    value passes too; zero, negatives and NaN print as number() prints them."""
    from amdesign.formatting import number_up

    assert [number_up(x) for x in (3.5501, 3.55, 999.5, 0.090123, 1.0, 4.1165)] == \
        ["3.56", "3.55", "1000", "0.0902", "1", "4.12"]
    # already at three digits, though the division computes 112.00000000000001 (review)
    assert [number_up(x) for x in (1.12, 2.49, 0.333)] == ["1.12", "2.49", "0.333"]
    for x in (3.5501, 0.090123, 4.1165, 123.456, 7.0e-5):
        assert float(number_up(x)) >= x and float(number_up(x)) <= x * 1.01
    assert (number_up(0.0), number_up(-2.5), number_up(float("nan"))) == ("0", "-2.5", MISSING)
