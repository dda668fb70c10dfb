"""`amdesign optimize` on the command line: exit codes, one JSON document, files, errors."""

from __future__ import annotations

import json

import pytest
from helpers import OPTIMIZE_SMALL, runner

from amdesign.cli.app import app

SMALL = OPTIMIZE_SMALL


pytestmark = pytest.mark.usefixtures("optimiser_in_process")
"""The evaluations run in this process (shared_fixtures.py): no worker start-up per run."""


@pytest.fixture(scope="module")
def doc_and_files(optimized_report):
    """The shared run of :data:`SMALL` with ``--json -o`` (shared_fixtures.py's
    ``optimized_report``, whose report of the recommended design file is that of
    test_recommended_design_file_passes_report_strict): (result, folder)."""
    return optimized_report.optimize, optimized_report.optimize_folder


def test_json_is_one_document_with_the_keys(doc_and_files):
    res, out = doc_and_files
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)  # the whole stdout is one document
    for k in ("pareto", "best", "evaluated", "feasible_count", "front_count", "rule",
              "requirements", "options", "space", "reference", "given", "local_check",
              "bounds", "robustness", "verified", "comparison", "files", "task"):
        assert k in doc
    assert doc["space"]["method"] == "grid"
    assert doc["reference"]["values"]["l2_m"] == 0.32
    assert doc["front_count"] == len(doc["pareto"])
    assert doc["best"] is not None and doc["best"]["feasible"]
    assert {p.split("/")[-1] for p in doc["files"]} == {"pareto.png", "map.png",
                                                        "evaluations.csv", "best_design.toml"}
    for f in doc["files"]:
        assert (out / f.split("/")[-1]).exists()


def test_recommended_design_file_passes_report_strict(optimized_report):
    """The design file optimize writes: `report --strict` at the re-assessment's samples.
    The report is the shared one (shared_fixtures.py's ``optimized_report``: ``--samples 3000 --grid
    5 --strict``), which also has an optimisation section for test_report; that section's
    findings are OK or WARN, never FAIL, so ``--strict`` decides on the design's own."""
    res = optimized_report.report
    assert res.exit_code == 0, res.output
    assert not any(f["level"] == "FAIL" for f in json.loads(res.stdout)["findings"]), \
        "a FAIL finding, yet --strict exited 0"


def test_human_output_states_the_rule_and_the_checks():
    res = runner.invoke(app, [*SMALL, "--l2", "0.32,0.32"])
    assert res.exit_code == 0, res.output
    text = " ".join(res.stdout.split())
    for needle in ("rule: among the designs that do the task", "requirements:",
                   "this design as given", "local optimum:", "robustness", "Pareto front"):
        assert needle in text
    assert max(len(ln) for ln in res.stdout.splitlines()) <= 80


def test_objective_names_the_others_as_constraints():
    res = runner.invoke(app, [*SMALL, "--objective", "cog", "--l2", "0.32,0.32", "--json"])
    doc = json.loads(res.stdout)
    assert doc["objective"] == "cog" and "least CoG shift" in doc["rule"]
    assert doc["requirements"]["max_arm_mass_kg"] == doc["reference"]["arm_mass_kg"]


@pytest.mark.parametrize(("args", "needle"), [
    (["--l2", "0.4,0.2"], "--l2"),
    (["--l3", "-0.1,0.2"], "--l3"),
    (["--l1", "0.05"], "--l1"),
    (["--mount-x", "0.1,0.1,0.2"], "--mount-x"),
    (["--tool", "0,0.1"], "--tool"),
    (["--grid", "1"], "--grid"),
    (["--samples", "0"], "--samples"),
    (["--workers", "0"], "--workers"),
    (["--height-band", "0.3,0.1"], "--height-band"),
    (["--height-band", "x"], "--height-band"),
    (["--cog-limit", "-1"], "--cog-limit"),
    (["--orientation-tolerance", "0"], "--orientation-tolerance"),
    (["--dask", " "], "--dask"),
    (["--population", "0"], "--population"),
])
def test_bad_input_is_one_line_exit_1(args, needle):
    _one_line(args, needle, 1)


def test_an_objective_not_among_the_choices_is_exit_2():
    """Not one of the choices: a usage error (README), one line and one JSON document."""
    _one_line(["--objective", "speed"], "--objective", 2)


def _one_line(args, needle: str, code: int) -> None:
    res = runner.invoke(app, ["optimize", "--grid", "2", "--samples", "100", *args, "--json"])
    assert res.exit_code == code
    assert json.loads(res.stdout) == {"error": res.stderr.strip().removeprefix("error: ")}
    err = res.stderr.strip()
    assert needle in err and len(err.splitlines()) == 1 and "Traceback" not in err


def test_dask_local_gives_the_same_result():
    args = ["optimize", "--grid", "2", "--samples", "1000", "--verify-samples", "0",
            "--l2", "0.3,0.3", "--l3", "0.2,0.21", "--json"]
    here = json.loads(runner.invoke(app, args).stdout)
    res = runner.invoke(app, [*args, "--dask", "local", "--workers", "1"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["executor"] == "dask LocalCluster" and doc["workers"] == 1
    for k in ("pareto", "reference", "best", "robustness", "local_check", "bounds"):
        assert doc[k] == here[k]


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
    res = runner.invoke(app, [*SMALL, "--l2", "0.32,0.32", "--min-area", "0", "--json"])
    doc = json.loads(res.stdout)
    assert doc["requirements"]["min_application_area_m2"] == 0.0
