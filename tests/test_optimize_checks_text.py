"""The optimiser's words about a bound: why one step beyond the range is infeasible."""

from __future__ import annotations

from amdesign.optimize.checks import bound_flags
from amdesign.optimize.evaluation import Evaluation
from amdesign.optimize.rule import Requirements
from amdesign.optimize.space import OptimizeOptions


class _Space:
    ranged = ("l2_m",)
    ranges = {"l2_m": (0.16, 0.32)}

    def step(self, k: str) -> float:
        return 0.06


def _evaluation(l2: float, cog_m: float) -> Evaluation:
    return Evaluation(values={"l1_m": 0.06, "l2_m": l2, "l3_m": 0.205}, servos=["a", "b", "c"],
                      servos_chosen=True, arm_mass_kg=0.4, cog_shift_max_m=cog_m, margin=1.1,
                      application_area_m2=0.005, covered_runs_m=[[0.2, 0.6]],
                      force_capacity_min_N=9.0, max_static_force_N=9.0, samples=1000)


def test_one_step_beyond_names_the_requirement_it_misses():
    """Before: 'infeasible there (a requirement)' when the design beyond met its verdict
    but not a requirement; now the requirement and by how much."""
    req = Requirements(cog_limit_m=0.02, height_band_m=None, min_application_area_m2=0.004,
                       max_arm_mass_kg=None, payload_limit_kg=1.2, sources={})
    best = _evaluation(0.32, 0.018)
    (flag,) = bound_flags(_Space(), best, lambda rows: [_evaluation(0.38, 0.025)], req,
                          OptimizeOptions())
    assert flag["bound"] == "upper" and not flag["improves_beyond"]
    assert flag["text"].endswith("one step beyond (0.38 m): infeasible there (CoG shift "
                                 "25.0 mm > 20 mm)")
