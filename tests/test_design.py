"""Design validation: the default loads; every kind of bad input names its field."""

import copy
import math

import pytest

from amdesign.cli.robot_args import parse_lengths
from amdesign.design import default_design, design_from_dict, load_design
from amdesign.errors import DesignError


@pytest.fixture(scope="module")
def data():
    return default_design().model_dump()


def _bad(data, edit):
    d = copy.deepcopy(data)
    edit(d)
    with pytest.raises(DesignError) as err:
        design_from_dict(d, source="test")
    return str(err.value)


def test_default_is_the_paper_system():
    d = default_design()
    assert d.platform.mass_kg == pytest.approx(2.4)
    assert d.platform.max_takeoff_mass_kg == pytest.approx(3.6)
    assert d.platform.wheelbase_m == pytest.approx(0.65)
    assert d.platform.propeller_radius_m == pytest.approx(13 * 0.0254 / 2, rel=1e-3)
    assert d.platform.thrust_limit_N == pytest.approx(21.0)
    assert d.platform.pitch_rate_limit_rad_per_s == pytest.approx(2.0)
    assert d.arm.servos == ["MKS DS1220", "MKS HV777", "Hitec HS-77BB"]
    assert d.platform.payload_limit_kg == pytest.approx(1.2)
    # x layout: four rotors at ±45°, so the planar lever arm is 2 · (w/2) cos 45°
    assert d.platform.rotor_pair_separation_m == pytest.approx(0.65 * math.cos(math.pi / 4))


def test_default_read_without_validation_equals_the_validated_file():
    """default_design() builds the models from the embedded TOML without pydantic's
    validation (start-up); it must be the validated design, value and type (an int where
    the model reads a float would show in the JSON as 1, not 1.0)."""
    import json
    import tomllib

    from amdesign.data import read_text

    validated = design_from_dict(tomllib.loads(read_text("default_design.toml")))
    fast = default_design()
    assert fast == validated
    assert json.dumps(fast.model_dump()) == json.dumps(validated.model_dump())
    assert type(fast.platform) is type(validated.platform) and fast.robot is None
    assert load_design(None) == fast and load_design(None) is not fast  # a new one each


def test_load_design_from_file_equals_default(tmp_path, default_toml):
    path = tmp_path / "d.toml"
    path.write_text(default_toml)
    assert load_design(path) == default_design()


def test_with_lengths_replaces_only_lengths():
    d = default_design().with_lengths([0.05, 0.3, 0.2])
    assert d.arm.lengths_m == [0.05, 0.3, 0.2]
    assert d.platform == default_design().platform


def test_unknown_field(data):
    msg = _bad(data, lambda d: d["platform"].update(colour="red"))
    assert "unknown field" in msg and "platform.colour" in msg


def test_missing_field(data):
    msg = _bad(data, lambda d: d["arm"].pop("servos"))
    assert "missing field" in msg and "arm.servos" in msg


def test_wrong_type(data):
    msg = _bad(data, lambda d: d["platform"].update(mass_kg="heavy"))
    assert "platform.mass_kg" in msg and "number" in msg


def test_nan_rejected(data):
    msg = _bad(data, lambda d: d["task"].update(friction_coefficient=float("nan")))
    assert "task.friction_coefficient" in msg


def test_negative_length(data):
    msg = _bad(data, lambda d: d["arm"].update(lengths_m=[0.06, -0.3, 0.2]))
    assert "arm.lengths_m.1" in msg and "greater than or equal to 0.01" in msg


def test_wrong_count_lengths(data):
    msg = _bad(data, lambda d: d["arm"].update(lengths_m=[0.06, 0.3]))
    assert "arm.lengths_m" in msg and "3" in msg


def test_max_takeoff_below_mass(data):
    msg = _bad(data, lambda d: d["platform"].update(max_takeoff_mass_kg=2.0))
    assert "max_takeoff_mass_kg" in msg and "mass_kg" in msg


def test_unknown_servo(data):
    msg = _bad(data, lambda d: d["arm"]["servos"].__setitem__(1, "Acme 9000"))
    assert "servos[1]" in msg and "Acme 9000" in msg and "MKS HV777" in msg


def test_joint_limits_ordered(data):
    msg = _bad(data, lambda d: d["arm"].update(joint_lower_rad=[2.0, -0.7, -2.3]))
    assert "joint_lower_rad" in msg


def test_end_effector_longer_than_l3(data):
    msg = _bad(data, lambda d: d["end_effector"].update(length_m=0.5))
    assert "end_effector.length_m" in msg


def test_missing_and_invalid_files(tmp_path):
    with pytest.raises(DesignError, match="does not exist"):
        load_design(tmp_path / "nope.toml")
    with pytest.raises(DesignError, match="is a folder; give a design TOML file"):
        load_design(tmp_path)  # also what '--design ""' arrives as ('.')
    bad = tmp_path / "bad.toml"
    bad.write_text("name = [unclosed\n")
    with pytest.raises(DesignError, match="not valid TOML"):
        load_design(bad)


@pytest.mark.parametrize(
    "text, match",
    [("0.1,0.2", "expected 3"), ("0.1,-0.2,0.3", "l2"), ("a,b,c", "three numbers"),
     ("0.1,inf,0.2", "l2"), ("0.1,0.2,0.3,0.4", "expected 3")],
)
def test_parse_lengths_rejects(text, match):
    with pytest.raises(DesignError, match=match):
        parse_lengths(text)


def test_parse_lengths_accepts():
    assert parse_lengths("0.06,0.32,0.205") == [0.06, 0.32, 0.205]


def test_a_force_override_below_the_trigger_keeps_the_trigger_ratio():
    d = default_design()
    low = d.with_task(force_N=1.5)
    ratio = d.task.trigger_force_N / d.task.force_N
    assert low.task.force_N == 1.5
    assert low.task.trigger_force_N == pytest.approx(1.5 * ratio, rel=1e-12)
    high = d.with_task(force_N=9.0)  # a larger force keeps the design's trigger
    assert high.task.trigger_force_N == d.task.trigger_force_N
    with pytest.raises(DesignError, match="must not exceed"):
        d.with_task(force_N=1.5, trigger_force_N=2.0)


def test_optimize_table_gives_the_ranges(data):
    d = design_from_dict({**data, "optimize": {"l2_m": [0.16, 0.48],
                                               "mount_x_m": [-0.05, 0.05]}})
    assert d.optimize.ranges() == {"mount_x_m": (-0.05, 0.05), "l2_m": (0.16, 0.48)}
    assert design_from_dict(d.model_dump()) == d  # a dump (unset variables None) reads back
    assert default_design().optimize is None


@pytest.mark.parametrize(("table", "needles"), [
    ({"l4_m": [0.1, 0.2]}, ("unknown key 'l4_m'", "allowed: mount_x_m, mount_z_m, l1_m, "
                                                  "l2_m, l3_m, tool_m")),
    ({"l2_m": [0.4, 0.2]}, ("l2_m = [0.4, 0.2]", "lower end 0.4 must not be above",
                             "equal ends fix")),
    ({"l3_m": [0.0, 0.2]}, ("l3_m = [0.0, 0.2]", "> 0 m at both ends")),
    ({"tool_m": [-0.01, 0.05]}, ("tool_m", "> 0 m")),
    ({"mount_x_m": [-3.0, 0.1]}, ("mount_x_m", "within ±2 m")),
    ({"l2_m": [0.3]}, ("l2_m = [0.3]", "[lower, upper]")),
    ({"l2_m": "0.3,0.4"}, ("l2_m = '0.3,0.4'", "[lower, upper]")),
    ({"l2_m": [0.3, math.inf]}, ("l2_m", "finite")),
])
def test_bad_optimize_table_is_one_line_naming_the_key(data, table, needles):
    from amdesign.errors import OptimizeTableError, UsageError

    d = copy.deepcopy(data)
    d["optimize"] = table
    with pytest.raises(OptimizeTableError) as err:
        design_from_dict(d, source="test")
    msg = str(err.value)
    # a design-file error (exit 1), not a malformed command line (exit 2)
    assert isinstance(err.value, DesignError) and not isinstance(err.value, UsageError)
    assert msg.startswith("test: field 'optimize'") and "\n" not in msg
    for n in needles:
        assert n in msg


def test_an_error_elsewhere_stays_a_design_error(data):
    from amdesign.errors import UsageError

    msg = _bad(data, lambda d: d["platform"].update(mass_kg=-1))
    assert "platform.mass_kg" in msg
    with pytest.raises(DesignError) as err:
        design_from_dict({**data, "platform": {**data["platform"], "mass_kg": -1}})
    assert not isinstance(err.value, UsageError)
