"""CLI: `amdesign statics` and `amdesign simulate` (exit codes, JSON, files, bad input)."""

from __future__ import annotations

import json
import math
import re
from importlib import resources
from pathlib import Path

import pytest
from helpers import ok_json as _json
from helpers import runner

from amdesign.cli.app import app


@pytest.fixture(scope="module")
def soft_design(tmp_path_factory):
    """The default design with the compliant mechanism proposed for the paper's case A."""
    text = resources.files("amdesign.data").joinpath("default_design.toml").read_text()
    text = re.sub(r"(?m)^stiffness_N_per_m = .*$", "stiffness_N_per_m = 50.0", text)
    text = re.sub(r"(?m)^damping_N_s_per_m = .*$", "damping_N_s_per_m = 1.0", text)
    text = re.sub(r"(?m)^travel_m = .*$", "travel_m = 0.15", text)
    path = tmp_path_factory.mktemp("design") / "soft.toml"
    path.write_text(text)
    return str(path)


def test_statics_json_and_files(tmp_path):
    out = tmp_path / "st"
    doc = _json(runner.invoke(app, ["statics", "--json", "--max-force", "15", "-o", str(out)]))
    for key in ("force_N", "pitch_rad", "T1_N", "T2_N", "max_static_force_N"):
        assert key in doc
    assert len(doc["force_N"]) >= 10
    assert (out / "statics.png").stat().st_size > 1000
    assert (out / "statics.csv").read_text().startswith("force_N,pitch_rad,T1_N,T2_N")


def test_statics_human_output():
    r = runner.invoke(app, ["statics", "--mu", "0.3", "--config", "0,35,-35", "--degrees"])
    assert r.exit_code == 0, r.output
    assert "max static force" in r.stdout
    # the table shows a tenth of the points, and says so and where the rest are
    text = " ".join(r.stdout.split())
    assert "μ = 0.3; one in 4 of the 41 points (all: --json, or statics.csv with -o)" in text
    table = r.stdout.split("──")[-1].split("max static force")[0]
    assert len([line for line in table.splitlines() if line.strip()]) == 11


PAPER_POSE = ["--config", "0,35,-35", "--degrees"]
"""The paper's contact pose (tool horizontal in the body): its statements hold there."""


def test_simulate_case_a_json(soft_design, tmp_path):
    out = tmp_path / "sim"
    doc = _json(runner.invoke(app, ["simulate", "--design", soft_design, *PAPER_POSE, "--json",
                                    "-o", str(out)]))
    for key in ("max_thrust_demand_N", "min_thrust_demand_N", "thrust_limit_N", "saturated",
                "feasible", "settling_time_s", "initial_force_N", "final_force_N", "energy_J"):
        assert key in doc
    # within the thrust limits; after 3 s the paper's law is short of the 8.5 N (7.98 N)
    assert doc["max_thrust_demand_N"] < 21.0 and doc["min_thrust_demand_N"] > 0.0
    assert doc["causes"] == ["force_not_reached"] and doc["feasible"] is False
    assert doc["final_contact_force_N"] < 0.98 * doc["force_N"]
    assert set(doc["energy_J"]) >= {"initial", "final"}
    assert (out / "simulation.png").exists()
    header = (out / "simulation.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "t" and {"force", "contact_force", "theta", "x", "energy"} <= set(header)


def test_simulate_case_b_infeasible(soft_design):
    doc = _json(runner.invoke(app, ["simulate", "--design", soft_design, *PAPER_POSE,
                                    "--model", "paper",
                                    "--theta0", "0.04", "--json"]))
    assert doc["feasible"] is False and doc["max_thrust_demand_N"] > 21.0
    assert "thrust_above_limit" in doc["causes"] and doc["model"] == "paper"


def test_simulate_default_is_the_vertical_balance_model(soft_design):
    """Issue 11: the default model has z; its JSON names the altitude tolerance and the
    largest height error, and case A holds 8.5 N at the end of a 10 s run."""
    doc = _json(runner.invoke(app, ["simulate", "--design", soft_design, "--duration", "10",
                                    "--json"]))
    assert doc["model"] == "xz"
    assert "altitude_error_max_m" not in doc  # a limit is not named like a value
    assert doc["altitude_tolerance_m"] == pytest.approx(0.1)
    assert 0.0 <= doc["max_altitude_error_m"] < doc["altitude_tolerance_m"]
    assert doc["height_error_min_m"] <= 0.0 <= doc["height_error_max_m"]
    assert doc["feasible"] and doc["causes"] == []
    assert doc["final_contact_force_N"] == pytest.approx(doc["force_N"], rel=0.01)


@pytest.mark.parametrize(("example", "reason", "extra"), [
    ("hextilt", "no application space", []),
    ("z1_m600", "cannot hover", []),
    ("z1_m600", "cannot hover", ["--sweep", "xdot0,theta0,thetadot0"]),
])
def test_simulate_3d_does_not_fly_what_the_report_does_not(example, reason, extra, tmp_path):
    """Where the report's in-flight sections say 'Not run' (no pose touches the wall ahead
    of the rotors: hextilt; the vehicle cannot hover with the arm at the contact pose: z1),
    ``simulate --model 3d`` says so too, as a WARN and ``run`` false, and writes nothing
    (helper-31: it ran them, from inside the wall or a fall, and printed OK servo peaks of
    0.00 N·m and an applied thrust above the limit); ``--strict`` does not fail on it."""
    design = str(Path(__file__).parents[1] / "examples" / f"{example}.toml")
    out = tmp_path / "s3"
    r = runner.invoke(app, ["simulate", "--model", "3d", "--design", design, *extra,
                            "--json", "-o", str(out), "--strict"])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert doc["run"] is False and doc["reason"] == reason
    (f,) = doc["findings"]
    assert (f["level"], f["code"]) == ("WARN", "fullsystem_not_run")
    assert ("cannot hover" if reason == "cannot hover" else "cannot touch the wall") in \
        f["message"]
    assert not out.exists()

def test_simulate_3d_json_and_files(tmp_path):
    out = tmp_path / "s3"
    r = runner.invoke(app, ["simulate", "--model", "3d", "--hover", "0.2", "--press", "0.3",
                            "--hold", "0.2", "--retract", "0.1", "--json", "-o", str(out)])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    for key in ("rotor_thrust_demand_max_N", "rotor_thrust_demand_min_N",
                "rotor_thrust_applied_max_N", "final_normal_force_N", "servo_torque_peak_Nm",
                "servo_torque_rms_Nm", "servo_peak_rating_Nm", "slip", "collisions",
                "energy_balance", "feasible", "causes", "cause_details"):
        assert key in doc
    assert (out / "scenario3d.csv").is_file() and (out / "scenario3d.png").is_file()
    from amdesign.fullsystem.wholebody.scenario import Scenario

    assert doc["scenario"]["controller"] == doc["controller"] == Scenario().controller


def test_simulate_human_and_force_controller(soft_design):
    r = runner.invoke(app, ["simulate", "--design", soft_design, *PAPER_POSE, "--controller",
                            "force"])
    assert r.exit_code == 0, r.output
    assert "max thrust demand [N]" in r.stdout


def test_simulate_from_free_flight(soft_design, tmp_path):
    doc = _json(runner.invoke(app, ["simulate", "--design", soft_design, *PAPER_POSE,
                                    "--from-free-flight", "--seed", "2", "--json", "-o",
                                    str(tmp_path)]))
    assert doc["mode"] == "transition" and doc["mode_switches"] == 1
    assert len(doc["switch_times_s"]) == 1
    assert (tmp_path / "transition.png").exists()


def test_simulate_sweep(soft_design, tmp_path):
    doc = _json(runner.invoke(app, ["simulate", "--design", soft_design, *PAPER_POSE, "--sweep",
                                    "theta0,thetadot0", "--grid", "6", "--json",
                                    "-o", str(tmp_path)]))
    assert doc["mode"] == "sweep"
    assert len(doc["peak_thrust_demand_N"]) == 6 and len(doc["feasible"][0]) == 6
    assert doc["smallest_feasible_theta0_rad"] is not None
    assert (tmp_path / "sweep.png").exists()


@pytest.mark.parametrize("args, message", [
    (["simulate", "--duration", "-1"], "--duration"),
    (["simulate", "--controller", "pid"], "--controller"),
    (["simulate", "--sweep", "yaw,theta0"], "unknown variable"),
    (["simulate", "--sweep", "theta0"], "two different"),
    (["simulate", "--model", "paper", "--sweep", "theta0,x0", "--ranges", "1:0,0:1"],
     "lo < hi"),
    (["simulate", "--ranges", "0:1,0:1"], "--ranges goes with --sweep"),
    # the planar and the 3-D ranges: one parser, plain decimal numbers as every option
    (["simulate", "--sweep", "theta0,thetadot0", "--ranges", "1_0:2,0:1"],
     "'1_0:2' for theta0 is not lo:hi"),
    (["simulate", "--model", "3d", "--sweep", "xdot0,theta0,thetadot0", "--ranges",
      "0:1,1_0:2,0:1"], "'1_0:2' for theta0 is not lo:hi"),
    (["simulate", "--from-free-flight", "--sweep", "theta0,x0"], "cannot be combined"),
    (["simulate", "--config", "0,3,0"], "outside the joint limits"),
    (["statics", "--max-force", "-5"], "--max-force"),
    (["statics", "--config", "a,b,c"], "--config"),
])
def test_bad_input_exits_nonzero_with_one_line(args, message):
    r = runner.invoke(app, args)
    assert r.exit_code != 0
    assert "Traceback" not in r.output
    err = r.stderr.strip()
    assert message in err and len(err.splitlines()) == 1


@pytest.mark.parametrize("args,names", [
    (["--model", "3d", "--theta0", "0.04"], "--theta0"),  # touch-down option, scenario start
    (["--model", "3d", "--start", "touchdown", "--hold", "1"], "--hold"),
    (["--model", "3d", "--sweep", "xdot0,theta0,thetadot0", "--noise", "0.1"], "--noise"),
    (["--model", "3d", "--sweep", "xdot0,theta0,thetadot0", "--start", "scenario"],
     "--start"),
    (["--model", "3d", "--sweep", "xdot0,theta0,thetadot0", "--theta0", "0.1"],
     "--theta0"),
    (["--model", "3d", "--workers", "2"], "--workers"),
    (["--model", "3d", "--grid", "3"], "--grid"),
    (["--approach"], "--approach"),
    (["--model", "3d", "--sweep", "theta0,thetadot0"], "--sweep 'theta0,thetadot0'"),
    (["--model", "3d", "--sweep", "xdot0,theta0,thetadot0", "--ranges", "0:1,0:1"],
     "--ranges '0:1,0:1'"),
    (["--hover", "1"], "--hover"),  # a 3-D option on the planar default model
    (["--model", "paper", "--start", "touchdown"], "--start"),
    (["--x0", "0.3"], "--x0"),  # the xz model is translation-invariant: only paper uses x0
    (["--model", "3d", "--start", "touchdown", "--x0", "0.3"], "--x0"),
    (["--sweep", "x0,theta0"], "--sweep x0"),
])
def test_simulate_refuses_options_that_do_not_apply(args, names):
    """An option the chosen model and start would ignore is refused in one line."""
    r = runner.invoke(app, ["simulate", *args])
    assert r.exit_code != 0
    line = r.output.strip()
    assert "\n" not in line and line.startswith(f"error: {names}:")
    assert "Traceback" not in r.output


@pytest.fixture(scope="module")
def strong_design_file(tmp_path_factory):
    """The default design with servos whose rated torques hold the task's 8.5 N."""
    text = resources.files("amdesign.data").joinpath("default_design.toml").read_text()
    text = re.sub(r"(?m)^servos = .*$", 'servos = ["Dynamixel XM540-W270", '
                  '"Dynamixel XM540-W270", "Dynamixel MX-64AT"]', text)
    path = tmp_path_factory.mktemp("design") / "strong.toml"
    path.write_text(text)
    return str(path)


def test_simulate_3d_touchdown_json(strong_design_file):
    """--start touchdown runs the 3-D model from the given state: the summary keys of the
    scenario, the state, and the planar models' per-case verdict."""
    r = runner.invoke(app, ["simulate", "--design", strong_design_file, "--model", "3d",
                            "--start", "touchdown", "--theta0", "2.3", "--degrees",
                            "--duration", "0.3", "--json"])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert doc["mode"] == "touchdown-3d" and doc["start"] == "touchdown"
    assert doc["initial_state"]["theta0"] == pytest.approx(math.radians(2.3), rel=1e-12)
    for key in ("rotor_thrust_demand_max_N", "rotor_thrust_demand_min_N",
                "final_normal_force_N", "servo_torque_peak_Nm", "servo_torque_rms_Nm", "slip",
                "feasible", "causes", "height_error_min_m", "height_error_max_m",
                "altitude_tolerance_m"):
        assert key in doc
    assert doc["feasible"] == (not doc["causes"])


def test_simulate_3d_envelope_json_and_files(tmp_path):
    """`--model 3d --sweep xdot0,theta0,thetadot0`: the envelope's JSON (its grid, every
    point with its first cause and margin, what the statics rule out, how it ran) and its
    map and CSV; one point in this process."""
    out = tmp_path / "env"
    r = runner.invoke(app, ["simulate", "--model", "3d", "--sweep", "theta0,xdot0,thetadot0",
                            "--grid", "1", "--duration", "0.3", "--workers", "1", "--json",
                            "-o", str(out)])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert doc["mode"] == "envelope-3d" and len(doc["points"]) == 1
    point = doc["points"][0]
    assert point["feasible"] == (not point["causes"]) and "margins" in point
    assert doc["executor"] == "in-process" and doc["duration_s"] == pytest.approx(0.3)
    assert set(doc["static_causes"]) == {"thrust_above_limit", "servo_torque"}
    assert [f["code"] for f in doc["findings"]] == ["envelope_3d"]
    assert (out / "envelope3d.png").stat().st_size > 1000
    assert (out / "envelope3d.csv").read_text().startswith("xdot0,theta0,thetadot0,feasible")


def test_simulate_3d_findings_are_sentences():
    """A 3-D run's finding says in sentences what broke, with the numbers (the codes stay
    in the JSON's causes)."""
    r = runner.invoke(app, ["simulate", "--model", "3d", "--start", "touchdown",
                            "--duration", "0.3"])
    assert r.exit_code == 0, r.output
    text = " ".join(r.stdout.split())
    assert "A rotor was asked for more thrust than it can give" in text
    assert "thrust_above_limit" not in text and "servo_torque" not in text
    assert "energy balance residual [J]" in text and "servo torque applied RMS" in text


def test_a_3d_verdict_says_where_each_cause_was_found():
    """The 3-D table's verdict keeps the run's causes apart from the statics' (before: one
    list, so a run whose thrusts stayed inside the limit read 'thrust demand above the
    limit'); the report's cell is the same text."""
    from amdesign.cli.simulate3d_out import rows_3d
    from amdesign.fullsystem.causes import DESCRIPTIONS, Cause, run_verdict_text

    thrust, spring = str(Cause.THRUST_ABOVE_LIMIT), str(Cause.SPRING_BOTTOMED)
    text = run_verdict_text(False, [spring, thrust], [spring], [thrust])
    assert text == (f"infeasible: in the run: {DESCRIPTIONS[Cause.SPRING_BOTTOMED]}; in the "
                    f"statics at rest: {DESCRIPTIONS[Cause.THRUST_ABOVE_LIMIT]}")
    assert run_verdict_text(True, [], [], []) == "feasible"
    assert run_verdict_text(False, [thrust], [thrust], [thrust]) == \
        f"infeasible: in the run: {DESCRIPTIONS[Cause.THRUST_ABOVE_LIMIT]}"

    class Run:  # the fields rows_3d reads
        feasible, causes, run_causes, static_causes = False, [spring, thrust], [spring], [thrust]

    res = Run()
    for name, value in {"static_equilibrium": None, "static_holdable_force_N": None,
                        "energy_balance": {"supplied_by_rotors_J": 1.0,
                                           "supplied_by_servos_J": 1.0, "residual_J": 0.0,
                                           "scale_J": 1.0}}.items():
        setattr(res, name, value)
    for name in ("rotor_thrust_demand_max_N", "rotor_thrust_demand_min_N",
                 "rotor_thrust_applied_max_N", "rotor_thrust_applied_min_N",
                 "rotor_thrust_limit_N", "final_normal_force_N", "desired_force_N",
                 "slip_distance_m", "slip_tolerance_m", "touch_slip_distance_m",
                 "height_error_min_m", "height_error_max_m", "altitude_tolerance_m",
                 "rotor_induced_energy_J"):
        setattr(res, name, 0.0)
    for name in ("servo_torque_peak_Nm", "servo_torque_rms_Nm", "servo_torque_demand_peak_Nm",
                 "servo_peak_rating_Nm", "collisions"):
        setattr(res, name, [])
    assert rows_3d(res)["verdict"] == text
