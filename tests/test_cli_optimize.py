"""`amdesign optimize` on the command line: exit codes, one JSON document, files, errors."""

from __future__ import annotations

import json

import pytest
from helpers import runner

from amdesign.cli.app import app

SMALL = ["optimize", "--grid", "2", "--samples", "1500", "--workers", "1",
         "--l2", "0.28,0.34", "--l3", "0.18,0.22", "--no-refine"]


@pytest.fixture(scope="module", autouse=True)
def in_process():
    """CLI tests run the evaluations in this process (the executors are tested in
    test_optimize.py): no worker start-up per invocation."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr("amdesign.optimize.execution.single_threaded_here", lambda: True)
        yield


@pytest.fixture(scope="module")
def doc_and_files(tmp_path_factory):
    out = tmp_path_factory.mktemp("opt")
    res = runner.invoke(app, [*SMALL, "--json", "-o", str(out)])
    return res, out


def test_json_is_one_document_with_the_keys(doc_and_files):
    res, out = doc_and_files
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)  # the whole stdout is one document
    for k in ("pareto", "best", "evaluated", "feasible_count", "wall_time_s", "rule",
              "constraints", "options", "space", "reference", "files"):
        assert k in doc
    assert doc["evaluated"] == 4
    assert doc["space"]["values_m"][1] == [0.28, 0.34]
    assert doc["reference"]["lengths"] == [0.06, 0.32, 0.205]
    assert doc["constraints"]["cog_limit_m"] == 0.02
    assert doc["constraints"]["height_band_m"] == [0.15, 0.25]
    if doc["best"] is not None:
        b = doc["best"]
        assert len(b["lengths"]) == 3 and b["feasible"] is True
        for k in ("max_torque_Nm", "arm_mass_kg", "cog_shift_max_m", "application_area_m2",
                  "servos"):
            assert b[k] is not None
    assert {p.split("/")[-1] for p in doc["files"]} >= {"pareto.png", "heatmaps.png",
                                                        "evaluations.csv"}
    for f in doc["files"]:
        assert (out / f.split("/")[-1]).exists()


def test_best_lengths_are_a_valid_lengths_option():
    """On a light task (feasible designs exist) the recommended lengths, printed as the
    JSON has them, are a valid --lengths: they make a URDF."""
    res = runner.invoke(app, ["optimize", "--grid", "2", "--samples", "3000", "--workers",
                              "1", "--l2", "0.24,0.30", "--l3", "0.28,0.31", "--no-refine",
                              "--force", "3", "--mu", "0.2", "--clearance", "0", "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["best"] is not None and doc["feasible_count"] >= 1
    text = ",".join(repr(v) for v in doc["best"]["lengths"])
    res = runner.invoke(app, ["urdf", "--lengths", text, "--json"])
    assert res.exit_code == 0


def test_human_output():
    res = runner.invoke(app, [*SMALL, "--l2", "0.32,0.32"])
    assert res.exit_code == 0, res.output
    assert "Pareto front" in res.stdout and "rule: relative cost" in res.stdout


@pytest.mark.parametrize(("args", "needle"), [
    (["--l2", "0.4,0.2"], "--l2"),
    (["--l3", "-0.1,0.2"], "--l3"),
    (["--l1", "0.05"], "--l1"),
    (["--l2", "0.1,0.2,0.3"], "--l2"),
    (["--l3", "0.03,0.2"], "end-effector"),
    (["--grid", "1"], "--grid"),
    (["--samples", "0"], "--samples"),
    (["--workers", "0"], "--workers"),
    (["--height-band", "0.3,0.1"], "--height-band"),
    (["--height-band", "x"], "--height-band"),
    (["--cog-limit", "-1"], "--cog-limit"),
    (["--orientation-tolerance", "0"], "--orientation-tolerance"),
    (["--dask", " "], "--dask"),
])
def test_bad_input_is_one_line_exit_1(args, needle):
    res = runner.invoke(app, ["optimize", "--grid", "2", "--samples", "100", *args, "--json"])
    assert res.exit_code == 1
    assert json.loads(res.stdout) == {"error": res.stderr.strip().removeprefix("error: ")}
    err = res.stderr.strip()
    assert needle in err and len(err.splitlines()) == 1 and "Traceback" not in err


def test_dask_local_starts_and_closes_a_cluster():
    args = ["optimize", "--grid", "2", "--samples", "1000", "--l2", "0.3,0.3", "--l3",
            "0.2,0.2", "--json"]
    here = json.loads(runner.invoke(app, args).stdout)
    res = runner.invoke(app, [*args, "--dask", "local", "--workers", "1"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["executor"] == "dask LocalCluster" and doc["workers"] == 1
    assert doc["pareto"] == here["pareto"] and doc["reference"] == here["reference"]


def test_unreachable_dask_scheduler_is_one_line(monkeypatch):
    monkeypatch.setattr("amdesign.optimize.execution.CONNECT_TIMEOUT_S", 1.0)
    res = runner.invoke(app, ["optimize", "--grid", "2", "--samples", "100", "--l2",
                              "0.3,0.3", "--l3", "0.2,0.2", "--dask", "tcp://127.0.0.1:9",
                              "--json"])
    assert res.exit_code == 1
    assert "--dask" in res.stderr and len(res.stderr.strip().splitlines()) == 1


def test_min_area_must_be_an_area():
    res = runner.invoke(app, [*SMALL, "--min-area", "-1"])
    assert res.exit_code == 1 and "--min-area = -1" in res.output and "cm²" in res.output


def test_min_area_zero_drops_the_requirement():
    res = runner.invoke(app, [*SMALL, "--min-area", "0", "--json"])
    doc = json.loads(res.stdout)
    assert doc["constraints"]["min_application_area_m2"] == 0.0
    assert all("application area" not in e["constraints"] for e in doc["pareto"])
