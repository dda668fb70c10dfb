"""The optimiser: its space, one evaluation (= the single-design assessment), the rule, the
checks of the recommendation, the searches (seeded), the result's one count."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from amdesign.assessment import AssessOptions, assess
from amdesign.design import default_design
from amdesign.errors import AmdesignError
from amdesign.optimize.checks import neighbours
from amdesign.optimize.evaluation import covered_runs, covers, evaluate_design
from amdesign.optimize.execution import run_optimize
from amdesign.optimize.result import as_built, design_toml
from amdesign.optimize.rule import feasible, rank_key, requirements
from amdesign.optimize.space import OptimizeOptions, design_space, parse_range
from amdesign.optimize.variables import design_values, with_values
from amdesign.robot import robot_from_design

SMALL = OptimizeOptions(samples=1500, verify_samples=3000)


@pytest.fixture(scope="module")
def design():
    return default_design()


pytestmark = pytest.mark.usefixtures("optimiser_in_process")
"""The evaluations run in this process (shared_fixtures.py): no worker start-up per run."""


@pytest.fixture(scope="module")
def small_run(design):
    """The default task on a 3 x 3 grid over (l2, l3): the default design on the grid."""
    return run_optimize(design, design_space(design, 3), SMALL, workers=1)


@pytest.mark.parametrize("text", ["0.1", "0.2,0.1", "a,b", "-0.1,0.2", "0.1,inf"])
def test_parse_range_rejects(text):
    with pytest.raises(AmdesignError, match="--l2"):
        parse_range(text, "--l2")


def test_mount_ranges_may_be_negative():
    assert parse_range("-0.05,0.05", "--mount-x", positive=False) == (-0.05, 0.05)


def test_default_space_holds_the_design_on_an_odd_grid(design):
    space = design_space(design, 11)
    assert space.ranged == ["l2_m", "l3_m"] and space.method == "grid"
    own = design_values(design)
    assert any(c == own for c in space.candidates())
    assert space.step("l2_m") == pytest.approx(0.032)


def test_three_ranged_variables_use_nsga2(design):
    space = design_space(design, 5, {"mount_x_m": (-0.05, 0.05)})
    assert space.method == "nsga2" and space.ranged == ["mount_x_m", "l2_m", "l3_m"]


def test_with_values_moves_the_mount_and_the_tool(design):
    d = with_values(design, {"mount_x_m": 0.03, "mount_z_m": 0.07, "tool_m": 0.05})
    assert d.arm.mount_xyz_m == [0.03, 0.0, 0.07] and d.end_effector.length_m == 0.05
    with pytest.raises(AmdesignError, match="end_effector.length_m"):
        with_values(design, {"tool_m": 0.3})


def test_covered_runs_by_hand():
    box = shapely.box(0.1, 0.2, 0.3, 0.3) | shapely.box(0.1, 0.32, 0.3, 0.4)
    runs = covered_runs(box)
    assert runs == [[0.2, 0.3], [0.32, 0.4]]
    assert covers(runs, (0.21, 0.29)) and not covers(runs, (0.25, 0.35))


def test_evaluation_equals_the_assessment_of_the_as_built_design(design):
    """The figures are the single-design commands': assess() of the design written with
    the chosen servos."""
    v = {**design_values(design), "l3_m": 0.22}
    e = evaluate_design(design, v, SMALL)
    assert e.servos_chosen and e.error is None
    built = as_built(design, e)
    assert built.arm.servos == e.servos and built.arm.lengths_m[2] == 0.22
    a = assess(robot_from_design(built), options=AssessOptions(samples=SMALL.samples))
    ws = a.workspace.summary
    assert e.arm_mass_kg == a.mass_budget.arm_kg
    assert e.cog_shift_max_m == ws.cog_shift_max_m
    assert e.application_area_m2 == ws.application_space.area_m2
    peak = min(j.margin for j in (*a.sizing.joints, *a.sizing.contact_joints))
    assert e.peak_margin == pytest.approx(peak / a.sizing.safety_factor, rel=1e-12)
    assert e.fails == [f.message for f in a.findings(("workspace", "contact", "sizing",
                                                      "statics")) if f.level == "FAIL"]


def test_an_impossible_design_is_reported_not_raised(design):
    e = evaluate_design(design, {**design_values(design), "l3_m": 0.05}, SMALL)
    assert e.error is not None and not e.does_task


def test_default_design_is_a_candidate_and_is_beaten_or_matched(small_run):
    r = small_run
    req = r.requirements
    assert feasible(r.reference, req)  # the requirements come from it, less a tolerance
    assert req.min_application_area_m2 == pytest.approx(0.9 * r.reference.application_area_m2)
    assert r.recommended is not None
    assert rank_key(r.recommended, r.options) <= rank_key(r.reference, r.options)
    assert r.given.fails  # the paper's servos do not pass: shown beside it
    assert r.verified == {"samples": 3000, "fails": [], "checked": 1, "rejected": 0, "cap": 3,
                          "recommended_fails": False}


def test_the_recommendation_is_a_local_optimum(small_run, design):
    """Each ranged variable one step either way, re-evaluated on its own: none better."""
    r = small_run
    best = r.recommended
    assert r.local.local_optimum
    nb = neighbours(r.space, best.values)
    assert len(nb) == len(r.local.neighbours) >= 2
    for _, _, v in nb:
        e = evaluate_design(design, v, r.options)
        assert not (feasible(e, r.requirements)
                    and rank_key(e, r.options) < rank_key(best, r.options))


def test_robustness_band(small_run):
    rb = small_run.robustness
    m = small_run.recommended.margin
    by = {c["case"]: c for c in rb.cases}
    assert by["servo torque -10 %"]["margin"] == pytest.approx(0.9 * m)
    assert set(by) >= {"force +10 %", "force -10 %", "friction +10 %", "friction -10 %"}
    assert rb.worst_margin == min(c["margin"] for c in rb.cases)
    assert rb.fragile == any(c["fails"] or c["margin"] < 1 for c in rb.cases)


def test_front_is_deduplicated_non_dominated_and_counted_once(small_run):
    r = small_run
    doc = r.to_dict()
    assert doc["front_count"] == len(doc["pareto"]) == len(r.front)
    assert doc["feasible_count"] == r.feasible_count
    assert f"{len(r.front)} on the Pareto front" in r.counts_text()
    values = [r.evaluations[i].values for i in r.front]
    assert len({tuple(v.values()) for v in values}) == len(values)
    assert all(feasible(r.evaluations[i], r.requirements) for i in r.front)


def test_nothing_feasible_recommends_nothing_and_names_the_nearest(design):
    space = design_space(design, 2, {"l2_m": (0.3, 0.3), "l3_m": (0.2, 0.2)})
    r = run_optimize(design, space, OptimizeOptions(samples=1500, cog_limit_m=1e-3),
                     workers=1)
    assert r.best is None and r.nearest is not None and r.local is None
    assert "CoG shift" in " ".join(r.to_dict()["nearest"]["violations"])


def test_bound_flag_names_the_bound_and_looks_beyond(design):
    space = design_space(design, 2, {"l2_m": (0.3, 0.3), "l3_m": (0.19, 0.205)})
    r = run_optimize(design, space, OptimizeOptions(samples=1500, verify_samples=0),
                     workers=1)
    if r.best is not None:
        (flag,) = r.bounds
        assert flag["variable"] == "l3_m" and flag["bound"] in ("lower", "upper")
        step = space.step("l3_m")
        assert flag["beyond_m"] == pytest.approx(flag["value_m"] + (step if flag["bound"] ==
                                                                    "upper" else -step))
        assert (flag["direction"] is None) == (not flag["improves_beyond"])


def test_nsga2_is_seeded(design):
    """Three ranged variables: NSGA-II asks for the same designs in the same order for a
    seed (so any executor gives the same result), and another seed differs."""
    from amdesign.optimize.execution import _InProcess
    from amdesign.optimize.rule import requirements
    from amdesign.optimize.search import Evaluator, nsga2_search

    space = design_space(design, 5, {"mount_x_m": (-0.02, 0.02), "l2_m": (0.3, 0.34),
                                     "l3_m": (0.19, 0.22)})
    assert space.method == "nsga2"

    def asked(seed: int) -> list[dict]:
        opts = OptimizeOptions(samples=500, seed=seed, population=4, generations=2,
                               task=design.task)
        ev = Evaluator(design, opts, _InProcess())
        req = requirements(opts, None, 1.2)
        assert nsga2_search(space, ev, req, opts, seeds=[design_values(design)]) == 2
        return [e.values for e in ev.evaluations]

    first = asked(0)
    assert first == asked(0) and first != asked(1)
    assert first[0] == design_values(design)  # the default design seeds the population
    assert all(space.inside(v) for v in first)


def test_requirements_from_options_override_the_design(small_run):
    o = OptimizeOptions(height_band_m=(0.3, 0.35), min_application_area_m2=0.0,
                        objective="cog")
    req = requirements(o, small_run.reference, 1.2)
    assert req.height_band_m == (0.3, 0.35) and req.min_application_area_m2 == 0.0
    assert req.max_arm_mass_kg == small_run.reference.arm_mass_kg  # others as constraints


def test_design_toml_round_trip(small_run, design, tmp_path):
    from amdesign.design import load_design

    built = as_built(design, small_run.recommended, rename=True)
    p = tmp_path / "d.toml"
    p.write_text(design_toml(built))
    back = load_design(p)
    assert back.arm.servos == small_run.recommended.servos
    assert back.model_dump() == built.model_dump()
    assert math.isfinite(np.float64(back.arm.lengths_m[1]))
