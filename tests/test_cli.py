"""The command line: happy paths, one JSON document under --json, one-line errors on bad input."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from helpers import invoke as run
from helpers import invoke_main
from helpers import one_line_error as _one_line_error

COMMITTED = Path(__file__).resolve().parents[1] / "urdf" / "m100_rrr.urdf"


def _json(result):
    """stdout must be exactly one JSON document (json.loads rejects trailing data)."""
    return json.loads(result.stdout)


# --- happy paths -----------------------------------------------------------------------------


def test_urdf_to_stdout_and_file(tmp_path):
    res = run("urdf")
    assert res.exit_code == 0 and res.stdout == COMMITTED.read_text()
    out = tmp_path / "m.urdf"
    res = run("urdf", "-o", out, "--json")
    assert res.exit_code == 0 and _json(res)["path"] == str(out)
    assert out.read_text() == COMMITTED.read_text()


def test_dh_json():
    res = run("dh", "--json")
    assert res.exit_code == 0, res.output
    doc = _json(res)
    assert doc["convention"] == "standard"
    assert [r["joint"] for r in doc["rows"]] == ["joint1", "joint2", "joint3"]
    rows = doc["rows"]
    assert rows[0]["d"] == pytest.approx(0.06) and rows[0]["alpha"] == pytest.approx(math.pi / 2)
    assert rows[1]["r"] == pytest.approx(0.32) and rows[2]["r"] == pytest.approx(0.205)
    assert np.array(doc["base"]).shape == (4, 4) and np.array(doc["tool"]).shape == (4, 4)


def test_dh_table_human_and_lengths():
    res = run("dh", "--lengths", "0.05,0.3,0.2")
    assert res.exit_code == 0 and "joint1" in res.stdout and "0.3" in res.stdout


def test_dh_on_a_urdf(borinot_path):
    res = run("dh", "--urdf", borinot_path, "--ee-frame", "flying_arm_2__ee", "--json")
    assert res.exit_code == 0, res.output
    assert len(_json(res)["rows"]) == 2


def test_fk_degrees_json():
    res = run("fk", "--config", "0,35,-15", "--degrees", "--json")
    assert res.exit_code == 0, res.output
    doc = _json(res)
    l2, l3, z0 = 0.32, 0.205, 0.12
    a2, a23 = math.radians(35), math.radians(20)
    expected = [l2 * math.cos(a2) + l3 * math.cos(a23), 0.0, z0 + l2 * math.sin(a2)
                + l3 * math.sin(a23)]
    assert doc["position"] == pytest.approx(expected, abs=1e-12)
    assert doc["q"] == pytest.approx([0.0, a2, -math.radians(15)])
    assert np.array(doc["rotation"]).shape == (3, 3)
    assert np.array(doc["jacobian"]).shape == (6, 3)


def test_fk_human():
    res = run("fk", "--config", "0.1,0.2,0.3")
    assert res.exit_code == 0 and "Jacobian" in res.stdout and "position" in res.stdout


def test_ik_json_round_trip():
    fk = _json(run("fk", "--config", "0.2,0.6,-0.8", "--json"))
    target = ",".join(repr(v) for v in fk["position"])
    res = run("ik", "--target", target, "--json")
    assert res.exit_code == 0, res.output
    doc = _json(res)
    qs = [s["q"] for s in doc["solutions"]]
    assert len(qs) == 2
    assert any(np.allclose(q, [0.2, 0.6, -0.8], atol=1e-9) for q in qs)


def test_ik_human():
    res = run("ik", "--target", "0.4,0.1,0.2")
    assert res.exit_code == 0 and "elbow up" in res.stdout and "elbow down" in res.stdout


def test_ik_numeric_on_borinot(borinot_path):
    res = run("ik", "--target", "0.25,-0.06,-0.14", "--urdf", borinot_path,
              "--ee-frame", "flying_arm_2__ee", "--json")
    # a target that may or may not be reachable: the exit code must match the result
    doc = _json(res)
    assert (res.exit_code == 0) == bool(doc["solutions"])
    fk = _json(run("fk", "--config", "0.4,1.5", "--urdf", borinot_path,
                   "--ee-frame", "flying_arm_2__ee", "--json"))
    target = ",".join(repr(v) for v in fk["position"])
    res = run("ik", "--target", target, "--urdf", borinot_path,
              "--ee-frame", "flying_arm_2__ee", "--json")
    assert res.exit_code == 0, res.output
    assert _json(res)["method"] == "numeric"


def test_ik_unreachable_exits_nonzero_with_distance():
    res = run("ik", "--target", "1.0,0,0.12")
    line = _one_line_error(res, "unreachable", "too far", "m out of reach")
    assert "0.475" in line  # 1.0 - (0.32 + 0.205)
    res = run("ik", "--target", "1.0,0,0.12", "--json")
    assert res.exit_code != 0
    doc = _json(res)
    assert doc["solutions"] == [] and "too far" in doc["reason"]
    assert doc["distance_out_of_reach_m"] == pytest.approx(0.475, abs=1e-12)


# --- bad input -------------------------------------------------------------------------------


def test_missing_urdf(tmp_path):
    _one_line_error(run("dh", "--urdf", tmp_path / "x.urdf", "--ee-frame", "ee"),
                    "x.urdf", "does not exist")


def test_malformed_urdf(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='r'><link name='a'>")
    _one_line_error(run("fk", "--config", "0", "--urdf", bad, "--ee-frame", "a"), "bad.urdf")


def test_unknown_frame():
    _one_line_error(run("dh", "--urdf", COMMITTED, "--ee-frame", "tip"), "'tip'", "frames are")


def test_urdf_needs_ee_frame():
    _one_line_error(run("dh", "--urdf", COMMITTED), "--ee-frame")


@pytest.mark.parametrize(
    "lengths, needles",
    [("0.06,-0.32,0.205", ("l2", "positive")), ("0.06,0.32", ("expected 3", "l1,l2,l3")),
     ("a,b,c", ("three numbers",))],
)
def test_bad_lengths(lengths, needles):
    _one_line_error(run("dh", "--lengths", lengths), "--lengths", *needles)


def test_design_file_unknown_field(tmp_path, default_toml):
    path = tmp_path / "d.toml"
    path.write_text(default_toml.replace("[platform]\n", "[platform]\ncolour = 'red'\n"))
    _one_line_error(run("dh", "--design", path), "unknown field", "platform.colour")


def test_design_file_missing_field(tmp_path, default_toml):
    text = "\n".join(ln for ln in default_toml.splitlines() if not ln.startswith("servos"))
    path = tmp_path / "d.toml"
    path.write_text(text)
    _one_line_error(run("fk", "--config", "0,0,0", "--design", path), "missing field",
                    "arm.servos")


@pytest.mark.parametrize("config", ["0,nan,0", "0,inf,0"])
def test_nan_angles(config):
    _one_line_error(run("fk", "--config", config), "--config", "joint2", "finite")


@pytest.mark.parametrize("config, got", [("0,1", "got 2"), ("0,1,2,3", "got 4")])
def test_wrong_count_config(config, got):
    _one_line_error(run("fk", "--config", config), "expected 3 joint values", got)


def test_non_numeric_config():
    _one_line_error(run("fk", "--config", "a,b,c", "--degrees"), "--config", "degrees")


@pytest.mark.parametrize("target", ["0.1,0.2", "0.1,nan,0.2", "x,y,z"])
def test_bad_target(target):
    _one_line_error(run("ik", "--target", target), "--target")


def test_bad_ik_method():
    _one_line_error(run("ik", "--target", "0.4,0,0.2", "--method", "magic"), "allowed")


def test_fk_on_a_one_joint_urdf(tmp_path):
    path = tmp_path / "one.urdf"
    path.write_text(
        '<robot name="one"><link name="body"><inertial><mass value="1"/><inertia ixx="1" '
        'iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link><link name="tip"/>'
        '<joint name="slide" type="prismatic"><parent link="body"/><child link="tip"/>'
        '<axis xyz="1 0 0"/><limit lower="0" upper="0.2" effort="1" velocity="1"/></joint>'
        "</robot>"
    )
    res = run("fk", "--config", "0.05", "--urdf", path, "--ee-frame", "tip", "--json")
    assert res.exit_code == 0, res.output
    doc = _json(res)
    assert np.array(doc["jacobian"]).shape == (6, 1)
    assert doc["position"] == pytest.approx([0.05, 0.0, 0.0])
    rows = _json(run("dh", "--urdf", path, "--ee-frame", "tip", "--json"))["rows"]
    assert [(r["joint"], r["variable"]) for r in rows] == [("slide", "d")]


def test_analytic_ik_refused_on_borinot(borinot_path):
    res = run("ik", "--target", "0.2,0,0", "--method", "analytic", "--urdf", borinot_path,
              "--ee-frame", "flying_arm_2__ee")
    _one_line_error(res, "yaw-pitch-pitch", "numeric")


@pytest.mark.parametrize(
    "args, needle",
    [
        (["workspace", "--samples", "abc"], "--samples"),
        (["size", "--bogus"], "--bogus"),
        (["nosuchcommand"], "nosuchcommand"),
    ],
)
def test_entry_point_usage_errors_are_one_line(args, needle):
    """The console entry point (cli.main, in this process: no interpreter start-up; the
    process's own exit code is test_cli_fast's console-script test) turns click's usage
    errors into one line."""
    code, stdout, stderr = invoke_main(args)
    assert code == 2
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and needle in lines[0], stderr
    assert "Traceback" not in stderr and stdout == ""


def test_bad_seed_is_a_one_line_error():
    for cmd in (["workspace", "--samples", "100"], ["size", "--samples", "100"]):
        _one_line_error(run(*cmd, "--seed", "-1"), "--seed = -1", ">= 0")


def test_error_text_is_not_read_as_markup(tmp_path):
    """A path with brackets is shown as it is (rich would eat or choke on '[/x]')."""
    path = tmp_path / "a[/x]b.urdf"
    _one_line_error(run("fk", "--urdf", path, "--ee-frame", "ee", "--config", "0"), str(path))
    _one_line_error(run("size", "--wall-normal", "0,0,0"), "'0,0,0'")


def test_design_file_errors(tmp_path, default_toml):
    typo = tmp_path / "typo.toml"
    typo.write_text(default_toml.replace("stiffness_N_per_m =", "stifness_N_per_m ="))
    _one_line_error(run("size", "--design", typo), "unknown field",
                    "end_effector.stifness_N_per_m", "did you mean",
                    "end_effector.stiffness_N_per_m")
    # the hint is the closest field name, not the section's first missing one: a minimal
    # file misses many fields, a full file none (before: 'mas_kg' -> 'platform.name', and
    # 'safty_factor' no hint at all)
    minimal = tmp_path / "minimal.toml"
    minimal.write_text('name = "x"\n[platform]\nmas_kg = 2.4\n')
    _one_line_error(run("dh", "--design", minimal), "'platform.mas_kg'",
                    "did you mean 'platform.mass_kg'?")
    full = tmp_path / "full.toml"
    full.write_text(default_toml.replace("safety_factor", "safty_factor", 1))
    _one_line_error(run("dh", "--design", full), "did you mean 'arm.safety_factor'?")
    far = tmp_path / "far.toml"
    far.write_text(default_toml.replace("[task]\n", "[task]\nzzz = 1\n", 1))
    _one_line_error(run("dh", "--design", far), "'task.zzz'", "allowed: ", "force_N")
    binary = tmp_path / "bin.toml"
    binary.write_bytes(bytes(range(128, 256)))
    _one_line_error(run("size", "--design", binary), "not a UTF-8 text file")
    stop = tmp_path / "stop.toml"
    stop.write_text(default_toml.replace("trigger_force_N = 2.5", "trigger_force_N = 10.0"))
    _one_line_error(run("simulate", "--design", stop), "task.trigger_force_N", "9.5 N")


def test_library_errors_name_the_quantity_and_the_cli_its_flag(params):
    """The library never names a flag; the CLI shows the flag that sets the quantity."""
    from amdesign.cli.app import FLAGS, message
    from amdesign.errors import InvalidValue
    from amdesign.fullsystem.planar.simulate import CASE_A, simulate

    with pytest.raises(InvalidValue) as info:
        simulate(params, CASE_A, duration_s=-1.0)
    assert "--" not in str(info.value) and info.value.quantity == "duration_s"
    assert message(info.value) == "--duration = -1.0: must be a positive time in s"
    from amdesign.cli.lazy import COMMANDS, load_command

    flags = {opt for name in COMMANDS for p in load_command(name).params
             for opt in getattr(p, "opts", [])}
    assert set(FLAGS.values()) <= flags
