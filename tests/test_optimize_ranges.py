"""The optimiser's ranges from the design file's ``[optimize]`` table (the command line
over the file over the default, each source stated), the written design's name with its
servos, and the re-assessment loop that never re-checks a rejected design."""

from __future__ import annotations

import json
from types import SimpleNamespace

import pytest
from helpers import runner

from amdesign.cli.app import app
from amdesign.design import default_design, design_from_dict, load_design
from amdesign.optimize import execution
from amdesign.optimize.evaluation import Evaluation
from amdesign.optimize.result import as_built, built_name, design_toml
from amdesign.optimize.space import OptimizeOptions, design_space
from amdesign.optimize.variables import design_values, key
from amdesign.verdict import WARN
from amdesign.verdict.summary import optimization_findings

FILE_RANGES = {"l2_m": [0.30, 0.34], "l3_m": [0.19, 0.22], "mount_x_m": [-0.02, 0.02]}


pytestmark = pytest.mark.usefixtures("optimiser_in_process")
"""The evaluations run in this process (shared_fixtures.py): no worker start-up per run."""


@pytest.fixture(scope="module")
def ranged():
    return design_from_dict({**default_design().model_dump(), "optimize": FILE_RANGES})


def _toml(design, tmp_path, name="d.toml"):
    p = tmp_path / name
    p.write_text(design_toml(design))
    return p


def test_the_file_ranges_are_used_and_named(ranged):
    space = design_space(ranged, 5)
    assert space.ranges == {k: tuple(v) for k, v in FILE_RANGES.items()}
    assert space.method == "nsga2"  # three ranged variables
    assert space.sources == {"mount_x_m": "design file", "mount_z_m": "default",
                             "l1_m": "default", "l2_m": "design file", "l3_m": "design file",
                             "tool_m": "default"}
    assert space.to_dict()["sources"] == space.sources
    assert space.source_text("tool_m") == "default: the design's value, fixed"


def test_the_command_line_overrides_the_file(ranged):
    space = design_space(ranged, 5, {"l3_m": (0.2, 0.21), "mount_x_m": (0.0, 0.0),
                                     "l2_m": None})
    assert space.ranges == {"l2_m": (0.30, 0.34), "l3_m": (0.2, 0.21)}
    assert space.fixed["mount_x_m"] == 0.0  # a lo == hi range fixes the variable
    assert space.sources["l3_m"] == space.sources["mount_x_m"] == "cli"
    assert space.sources["l2_m"] == "design file"


def test_equal_ends_in_the_file_fix_the_variable():
    """``l2_m = [0.3, 0.3]`` fixes l2 at 0.3 m, as ``--l2 0.3,0.3`` does: leaving l2 out
    would give it the default range (0.5 to 1.5 x the design's), not the design's value."""
    d = design_from_dict({**default_design().model_dump(), "optimize": {"l2_m": [0.3, 0.3]}})
    space = design_space(d, 5)
    assert "l2_m" not in space.ranges and space.fixed["l2_m"] == 0.3
    assert space.sources["l2_m"] == "design file"
    assert space.ranges["l3_m"] == (0.1025, 0.3075)  # l3 left out: the default range


def test_without_a_table_the_defaults(ranged):
    space = design_space(default_design(), 11)
    assert space.ranges == {"l2_m": (0.16, 0.48), "l3_m": (0.1025, 0.3075)}
    assert set(space.sources.values()) == {"default"}
    assert space.source_text("l2_m") == "default: 0.5 to 1.5 x the design's"


def test_a_written_design_keeps_its_table(ranged, tmp_path):
    e = Evaluation({**design_values(ranged), "l2_m": 0.31}, ["Dynamixel MX-64AT",
                   "Dynamixel MX-106T", "Feetech STS3215"], True)
    built = as_built(ranged, e, rename=True)
    back = load_design(_toml(built, tmp_path))
    assert back == built and back.optimize.ranges() == ranged.optimize.ranges()
    assert back.arm.lengths_m[1] == 0.31


def test_the_written_name_holds_the_servos():
    d = default_design()
    e = Evaluation({**design_values(d), "l2_m": 0.32, "l3_m": 0.205},
                   ["Dynamixel MX-64AT", "Dynamixel MX-106T", "Feetech STS3215"], True)
    built = as_built(d, e, rename=True)
    assert built.name == "m100-rrr-opt-60-320-205-MX-64AT_MX-106T_STS3215"
    assert built.description.endswith("l2 320 mm, l3 205 mm, tool 60 mm, "
                                      "MX-64AT/MX-106T/STS3215 (Dynamixel MX-64AT, "
                                      "Dynamixel MX-106T, Feetech STS3215)")
    long = built_name("x" * 60, e, e.servos)
    assert len(long) == 64 and long.endswith("-opt-60-320-205-MX-64AT_MX-106T_STS3215")
    odd = built_name("d", e, ["My Servo #1", "My Servo #1", "Other"])
    assert odd == "d-opt-60-320-205-_1__1_Other"  # a name holds [A-Za-z0-9_.-] only
    design_from_dict({**d.model_dump(), "name": odd})  # and validates as one
    # a build that moves the mount or the tool says so: it is not the same folder
    moved = Evaluation({**e.values, "mount_x_m": 0.0111, "tool_m": 0.07}, e.servos, True)
    assert as_built(d, moved, rename=True).name == \
        "m100-rrr-opt-60-320-205-x11.1-t70-MX-64AT_MX-106T_STS3215"
    assert as_built(d, moved, rename=True).name != built.name


def test_the_recheck_never_returns_to_a_rejected_design(monkeypatch):
    """Every re-assessment fails: three different designs are re-checked (the cap), two
    rejected, the third stays recommended with its FAILs said, and no rejected design is
    in the front or counted feasible."""
    d = default_design()
    checked = []

    def fails(design, best, opts):
        checked.append(key(best.values))
        return [f"made-up FAIL of {best.values['l2_m']}"]

    monkeypatch.setattr(execution, "verify", fails)
    task = d.task.replace(force_N=3.0, friction_coefficient=0.2, clearance_m=0.0)
    r = execution.run_optimize(d, design_space(d, 3), OptimizeOptions(
        task=task, samples=1500, verify_samples=1000, min_application_area_m2=0.0),
        workers=1)
    assert len(checked) == len(set(checked)) == execution.VERIFY_TRIES
    assert r.verified["checked"] == 3 and r.verified["rejected"] == len(r.rejected) == 2
    assert key(r.recommended.values) == checked[-1] and r.verified["recommended_fails"]
    gone = {key(x["values"]) for x in r.rejected}
    assert gone == set(checked[:2])
    assert not gone & {key(r.evaluations[i].values) for i in r.front + r.feasible}
    assert "3 design(s) re-checked, 2 rejected" in r.verify_text()
    assert "FAILs there" in r.verify_text()
    assert r.to_dict()["rejected_count"] == 2


def test_optimize_reads_the_file_and_the_flag_wins(tmp_path):
    d = design_from_dict({**default_design().model_dump(),
                          "optimize": {"l2_m": [0.30, 0.32], "l3_m": [0.20, 0.21]}})
    p = _toml(d, tmp_path)
    args = ["optimize", "--design", str(p), "--grid", "2", "--samples", "1000",
            "--verify-samples", "0", "--workers", "1"]
    res = runner.invoke(app, [*args, "--l3", "0.2,0.205", "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["space"]["ranges_m"] == {"l2_m": [0.30, 0.32], "l3_m": [0.2, 0.205]}
    assert doc["space"]["sources"]["l2_m"] == "design file"
    assert doc["space"]["sources"]["l3_m"] == "cli"
    assert {v["values"]["l2_m"] for v in doc["pareto"]} <= {0.30, 0.32}
    text = " ".join(runner.invoke(app, [*args, "--l3", "0.2,0.205"]).stdout.split())
    assert "l2 300..320 mm (design file)" in text and "l3 200..205 mm (cli)" in text
    assert "mount x 0 mm fixed (default: the design's value, fixed)" in text
    assert "break point, CoG limit (in use 20.0 mm)" in text


@pytest.mark.parametrize(("table", "needle"), [
    ('l4_m = [0.1, 0.2]', "unknown key 'l4_m'; allowed: mount_x_m"),
    ('l2_m = [0.4, 0.2]', "l2_m = [0.4, 0.2]: the lower end 0.4 must not be above"),
    ('l1_m = [-0.1, 0.2]', "l1_m = [-0.1, 0.2]: a length range must be > 0 m"),
])
def test_a_bad_table_is_exit_1_one_line(tmp_path, table, needle):
    text = _toml(default_design(), tmp_path).read_text() + f"\n[optimize]\n{table}\n"
    p = tmp_path / "bad.toml"
    p.write_text(text)
    res = runner.invoke(app, ["optimize", "--design", str(p), "--grid", "2"])
    assert res.exit_code == 1, res.output  # a design file's value, as every design error
    err = res.stderr.strip()
    assert needle in err and "field 'optimize'" in err and str(p) in err
    assert len(err.splitlines()) == 1 and "Traceback" not in res.output


def test_no_recommendation_says_how_many_were_rejected():
    """With nothing left to recommend, the verdict says whether designs did the task in the
    search and FAILed at the re-assessment (not only that none does it)."""
    none = optimization_findings(SimpleNamespace(best=None, rejected=[]))[0]
    assert none.level == WARN and "rejected" not in none.message
    gone = optimization_findings(SimpleNamespace(best=None, rejected=[{}, {}]))[0]
    assert "(2 that did in the search FAILed at the re-assessment" in gone.message
