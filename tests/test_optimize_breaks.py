"""Tolerance break points (:mod:`amdesign.optimize.breaks`) on hand-made evaluations: the
values where the recommendation changes, and the pick at and just below each of them."""

from __future__ import annotations

import pytest

from amdesign.design import default_design
from amdesign.optimize.breaks import break_points
from amdesign.optimize.evaluation import Evaluation
from amdesign.optimize.rule import Requirements, pick
from amdesign.optimize.space import OptimizeOptions, design_space
from amdesign.optimize.variables import design_values

REF_AREA = 0.004
REF_RUN = [0.30, 0.40]


@pytest.fixture(scope="module")
def space():
    return design_space(default_design(), 11)  # l2 0.16..0.48, l3 0.1025..0.3075 m


def _req(area_tol: float = 0.10, band_tol: float = 0.01, cog: float = 0.02) -> Requirements:
    """The requirements as :func:`~amdesign.optimize.rule.requirements` builds them from a
    default design of area REF_AREA and covered heights REF_RUN."""
    band = None
    if REF_RUN[1] - REF_RUN[0] > 2 * band_tol:
        band = (round(REF_RUN[0] + band_tol, 4), round(REF_RUN[1] - band_tol, 4))
    return Requirements(cog, band, (1 - area_tol) * REF_AREA, None, 1.2, {},
                        area_tolerance=area_tol, reference_area_m2=REF_AREA,
                        band_tolerance_m=band_tol, reference_run_m=list(REF_RUN))


def _e(l2: float, arm: float, area: float, run: list[float], cog: float) -> Evaluation:
    v = {**design_values(default_design()), "l2_m": l2}
    return Evaluation(v, ["A", "B", "C"], True, arm_mass_kg=arm, cog_shift_max_m=cog,
                      margin=1.2, application_area_m2=area, covered_runs_m=[run])


# A is the pick; B lighter but short of area; C lighter but short of band; D heavier,
# better on area, band and CoG; E lightest but over the CoG limit
EVALS = [
    _e(0.30, 0.30, 0.0038, [0.30, 0.40], 0.015),   # A: area threshold 1 - 0.95 = 5 %
    _e(0.26, 0.25, 0.0030, [0.30, 0.40], 0.015),   # B: 25 %
    _e(0.28, 0.28, 0.0039, [0.32, 0.38], 0.015),   # C: band threshold 20 mm
    _e(0.40, 0.35, 0.0041, [0.29, 0.41], 0.012),   # D: area -2.5 %, band 0, CoG 12 mm
    _e(0.20, 0.20, 0.0040, [0.30, 0.40], 0.025),   # E: CoG 25 mm
]
OPTS = OptimizeOptions()


def test_the_break_values_by_hand(space):
    req = _req()
    best = pick(EVALS, req, OPTS)
    assert best == 0
    by = {b.parameter: b for b in break_points(EVALS, best, req, OPTS, space)}
    area, band, cog = by["area_tolerance"], by["band_tolerance_m"], by["cog_limit_m"]
    assert area.value == 0.10 and area.holds_from == pytest.approx(0.05)
    assert area.next_below["values"]["l2_m"] == 0.40  # D, allowed down to -2.5 %
    assert area.next_below["threshold"] == pytest.approx(-0.025)
    assert area.better_from == pytest.approx(0.25) and area.better["values"]["l2_m"] == 0.26
    assert band.holds_from == 0.0 and band.next_below is None
    assert band.better_from == pytest.approx(0.02) and band.better["values"]["l2_m"] == 0.28
    assert cog.holds_from == 0.015 and cog.next_below["values"]["l2_m"] == 0.40
    assert cog.better_from == 0.025 and cog.better["values"]["l2_m"] == 0.20
    assert "holds for area tolerance ≥ 5.0 % and < 25.0 %" in area.text
    assert "becomes allowed at ≥ 25.0 %" in area.text


@pytest.mark.parametrize(("param", "at", "below", "better", "before", "pick_at",
                          "pick_below", "pick_better"), [
    ("area", 0.05, 0.0499, 0.25, 0.2499, 0, 3, 1),
    ("band", 0.0, None, 0.02, 0.015, 0, None, 2),  # heights on the 5 mm grid
    ("cog", 0.015, 0.0149, 0.025, 0.0249, 0, 3, 4),
])
def test_the_pick_changes_where_stated(param, at, below, better, before, pick_at,
                                       pick_below, pick_better):
    """The identity: re-picking with the tolerance at the break values gives the designs
    the break points name (the area tolerance as a fraction, the others in m); ``before``
    is just below the better design's threshold (one height step for the band)."""
    def req(v):
        return _req(**{{"area": "area_tol", "band": "band_tol", "cog": "cog"}[param]: v})

    assert pick(EVALS, req(at), OPTS) == pick_at
    if below is not None:
        assert pick(EVALS, req(below), OPTS) == pick_below
    assert pick(EVALS, req(better), OPTS) == pick_better
    assert pick(EVALS, req(before), OPTS) == pick_at


def test_nothing_recommended_names_the_first_design_allowed(space):
    req = _req(cog=0.005)  # every design over the CoG limit
    assert pick(EVALS, req, OPTS) is None
    cog = next(b for b in break_points(EVALS, None, req, OPTS, space)
               if b.parameter == "cog_limit_m")
    assert cog.holds_from is None and cog.better_from == 0.012
    assert cog.better["values"]["l2_m"] == 0.40  # D, the least CoG shift of those left
    assert "a first evaluated design becomes allowed at CoG limit ≥ 12.0 mm" in cog.text


def test_rejected_designs_and_outside_ones_do_not_count(space):
    req = _req()
    rejected = [{"values": EVALS[1].values}]
    area = break_points(EVALS, 0, req, OPTS, space, rejected)[0]
    assert area.parameter == "area_tolerance" and area.better_from is None


def test_given_requirements_get_no_tolerance_break_point(space):
    req = Requirements(0.02, (0.31, 0.39), 0.0036, None, 1.2, {})  # --min-area, --height-band
    assert [b.parameter for b in break_points(EVALS, 0, req, OPTS, space)] == ["cog_limit_m"]
