"""The recommendation rule: the requirements, feasibility, the ranking and the front.

Feasibility is one function, :func:`constraints`, of an evaluation and the
:class:`Requirements`; the ranking :func:`rank_key` orders feasible designs by the
objective, ties by the arm mass, the CoG shift and the margin (:data:`RULE`). The Pareto
front is over the arm mass, the CoG shift and the margin (and the area when it is the
objective), with designs closer than the space's resolution merged (:func:`front`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from amdesign.optimize.evaluation import Evaluation, covers
from amdesign.optimize.pareto import non_dominated
from amdesign.optimize.space import (
    AREA_TOLERANCE,
    BAND_TOLERANCE_M,
    HEIGHT_STEP_M,
    SENSES,
    DesignSpace,
    OptimizeOptions,
)
from amdesign.results import dataclass_dict

FRONT_KEYS = ("arm_mass_kg", "cog_shift_max_m", "margin")
"""The front's objectives (the area joins them when it is the objective)."""


@dataclass(frozen=True)
class Requirements:
    """What every design must meet (SI units) and where each figure comes from. When the
    area and the band come from the default design, ``area_tolerance`` (fraction) with
    ``reference_area_m2`` and ``band_tolerance_m`` with ``reference_run_m`` (its covered
    heights, m) say how (the tolerance break points start from them); None otherwise."""

    cog_limit_m: float
    height_band_m: tuple[float, float] | None
    min_application_area_m2: float
    max_arm_mass_kg: float | None
    payload_limit_kg: float
    sources: dict[str, str]
    area_tolerance: float | None = None
    reference_area_m2: float | None = None
    band_tolerance_m: float | None = None
    reference_run_m: list[float] | None = None

    def to_dict(self) -> dict:
        return dataclass_dict(self)


def longest_run(runs: list[list[float]]) -> list[float] | None:
    """The longest run of covered heights (the first of equal ones), m."""
    return max(runs, key=lambda r: r[1] - r[0] - 1e-12 * r[0], default=None)


def requirements(opts: OptimizeOptions, reference: Evaluation | None,
                 payload_limit_kg: float) -> Requirements:
    """The requirements: the options' where given, else the default design's own figures
    (``reference``, servos chosen) less :data:`AREA_TOLERANCE` and
    :data:`BAND_TOLERANCE_M`; its arm mass caps the others when the objective is not mass."""
    src = {"cog_limit_m": "the paper's 2 cm" if opts.cog_limit_m == 0.02 else "--cog-limit"}
    band = opts.height_band_m
    basis: dict = {}
    if band is None:
        run = longest_run(reference.covered_runs_m) if reference is not None else None
        if run is not None and run[1] - run[0] > 2 * BAND_TOLERANCE_M:
            band = (round(run[0] + BAND_TOLERANCE_M, 4), round(run[1] - BAND_TOLERANCE_M, 4))
            basis.update(band_tolerance_m=BAND_TOLERANCE_M, reference_run_m=list(run))
            src["height_band_m"] = (f"this design's covered heights {run[0]:g}..{run[1]:g}"
                                    f" m with its servos chosen, {BAND_TOLERANCE_M * 100:g} cm "
                                    "in at each end")
        else:
            src["height_band_m"] = "none (this design covers no band)"
    else:
        src["height_band_m"] = "--height-band"
    area = opts.min_application_area_m2
    if area is None:
        own = reference.application_area_m2 if reference is not None else None
        area = (1.0 - AREA_TOLERANCE) * own if own else 0.0
        src["min_application_area_m2"] = (f"this design's {own * 1e4:.1f} cm² with "
                                          f"its servos chosen, less {AREA_TOLERANCE * 100:g} %"
                                          if own else "none")
        if own:
            basis.update(area_tolerance=AREA_TOLERANCE, reference_area_m2=float(own))
    else:
        src["min_application_area_m2"] = "--min-area"
    mass = opts.max_arm_mass_kg
    if mass is None and opts.objective != "mass" and reference is not None:
        mass = reference.arm_mass_kg
        src["max_arm_mass_kg"] = "this design's arm (servos chosen)"
    return Requirements(float(opts.cog_limit_m), band, float(area), mass,
                        float(payload_limit_kg), src, **basis)


def constraints(e: Evaluation, req: Requirements) -> dict[str, bool]:
    """Each constraint -> whether ``e`` meets it (a missing figure fails)."""
    def ok(v, test) -> bool:
        return v is not None and math.isfinite(v) and test(v)

    c = {"analysis": e.error is None, "verdict (no FAIL)": e.does_task,
         "CoG shift": ok(e.cog_shift_max_m, lambda v: v <= req.cog_limit_m),
         "application area": ok(e.application_area_m2,
                                lambda v: v >= req.min_application_area_m2 - 1e-12)}
    if req.height_band_m is not None:
        c["height band"] = covers(e.covered_runs_m, req.height_band_m)
    if req.max_arm_mass_kg is not None:
        c["arm mass"] = ok(e.arm_mass_kg, lambda v: v <= req.max_arm_mass_kg + 1e-12)
    return c


def feasible(e: Evaluation, req: Requirements) -> bool:
    return all(constraints(e, req).values())


def violations(e: Evaluation, req: Requirements) -> list[str]:
    """Why ``e`` is infeasible, in words (empty when feasible)."""
    c = constraints(e, req)
    out = []
    if not c["analysis"]:
        return [e.error or "analysis failed"]
    out += e.fails
    if not c["CoG shift"]:
        out.append(f"CoG shift {e.figure('cog_shift_max_m') * 1000:.1f} mm > "
                   f"{req.cog_limit_m * 1000:g} mm")
    if not c["application area"]:
        out.append(f"application area {e.figure('application_area_m2') * 1e4:.1f} cm² < "
                   f"{req.min_application_area_m2 * 1e4:.1f} cm²")
    if not c.get("height band", True):
        lo, hi = req.height_band_m
        out.append(f"application space does not cover the heights {lo:g}..{hi:g} m")
    if not c.get("arm mass", True):
        out.append(f"arm {e.figure('arm_mass_kg') * 1000:.0f} g > "
                   f"{req.max_arm_mass_kg * 1000:.0f} g")
    return out


def shortfall(e: Evaluation, req: Requirements) -> list[float]:
    """Relative shortfall per constraint (<= 0 holds): NSGA-II's constraint values and the
    nearest-to-feasible measure. A failed analysis is 10 everywhere; each verdict FAIL 1,
    a margin below 1 its relative shortfall."""
    if e.error is not None or e.arm_mass_kg is None:
        return [10.0] * 5
    m = e.figure("margin")
    verdict = max(1.0 - m, 0.0) + (0.0 if not e.fails else 0.1 * len(e.fails)) \
        if math.isfinite(m) else float(len(e.fails))
    cog = e.figure("cog_shift_max_m") / req.cog_limit_m - 1.0
    area = (1.0 - e.figure("application_area_m2") / req.min_application_area_m2
            if req.min_application_area_m2 > 0 else -1.0)
    band = -1.0
    if req.height_band_m is not None and not covers(e.covered_runs_m, req.height_band_m):
        lo, hi = req.height_band_m
        run = longest_run(e.covered_runs_m) or [0.0, -HEIGHT_STEP_M]
        missing = max(0.0, run[0] - lo) + max(0.0, hi - run[1])
        band = min(1.0, missing / max(hi - lo, HEIGHT_STEP_M)) + 1e-3
    mass = (e.figure("arm_mass_kg") / req.max_arm_mass_kg - 1.0
            if req.max_arm_mass_kg else -1.0)
    return [verdict if verdict > 0 or e.fails else -1.0, cog, area, band, mass]


def rank_key(e: Evaluation, opts: OptimizeOptions) -> tuple[float, ...]:
    """Lower is better: the objective (a "max" one negated), then arm mass, CoG shift,
    -margin."""
    k = opts.objective_key
    sign = 1.0 if SENSES[k] == "min" else -1.0
    return (sign * e.figure(k), e.figure("arm_mass_kg"), e.figure("cog_shift_max_m"),
            -e.figure("margin"))


def pick(evals: list[Evaluation], req: Requirements, opts: OptimizeOptions,
         exclude: set[int] = frozenset()) -> int | None:
    """Index of the best feasible evaluation under the rule (ties: the first), or None."""
    feas = [i for i, e in enumerate(evals) if i not in exclude and feasible(e, req)]
    if not feas:
        return None
    return min(feas, key=lambda i: (rank_key(evals[i], opts), i))


def front_keys(opts: OptimizeOptions) -> tuple[str, ...]:
    return FRONT_KEYS + (("application_area_m2",) if opts.objective == "area" else ())


def front(evals: list[Evaluation], req: Requirements, opts: OptimizeOptions,
          space: DesignSpace) -> list[int]:
    """The non-dominated feasible evaluations, best ranked first, with designs closer than
    the space's resolution (every ranged variable within less than one step) merged into
    the better ranked; identical designs count once."""
    feas = [i for i, e in enumerate(evals) if feasible(e, req)]
    if not feas:
        return []
    keys = front_keys(opts)
    vals = np.array([[evals[i].figure(k) for k in keys] for i in feas])
    nd = [feas[k] for k in non_dominated(vals, [SENSES[k] for k in keys])]
    nd.sort(key=lambda i: (rank_key(evals[i], opts), i))
    steps = {k: space.step(k) for k in space.ranged}
    kept: list[int] = []
    for i in nd:
        v = evals[i].values
        close = any(all(abs(v[k] - evals[j].values[k]) < steps[k] - 1e-9 or
                        abs(v[k] - evals[j].values[k]) < 1e-9 for k in steps)
                    for j in kept)
        if not close:
            kept.append(i)
    return kept
