"""Tolerance break points: the value of each of the optimiser's own tolerances at which the
recommendation changes, from the evaluations already made (no new runs).

The tolerances: the required application area (the default design's less
:data:`~amdesign.optimize.space.AREA_TOLERANCE`), the height band (the default design's
covered heights, :data:`~amdesign.optimize.space.BAND_TOLERANCE_M` in at each end) and the
CoG shift limit (:data:`~amdesign.optimize.space.DEFAULT_COG_LIMIT_M` unless given). Each
loosens its requirement as it grows. The rule (:data:`BREAK_RULE`): a design evaluated in
the ranges, not rejected at the re-assessment, that meets every *other* requirement has a
threshold, the least tolerance at which it meets this one:

- area tolerance: 1 − its area / the default design's area (fraction);
- band tolerance: the least distance, on the 5 mm height grid, from either end of the
  default design's covered heights to the design's covered run (m; at half the run's
  length the band, and the requirement, vanish);
- CoG limit: its CoG shift (m).

The recommendation holds while the tolerance is at least its own threshold; just below
that, the pick would be the best ranked (:func:`~amdesign.optimize.rule.rank_key`) of the
designs with a lower threshold. A design ranked better than the recommendation becomes
allowed at the least threshold among those designs. With nothing recommended, the least
threshold of all is where a first evaluated design becomes allowed. A requirement given
on the command line (``--min-area``, ``--height-band``) is the user's value, not a
tolerance: it gets no break point. Only evaluated designs count: an unevaluated design
could change the answer sooner.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from amdesign.optimize.evaluation import Evaluation
from amdesign.optimize.rule import Requirements, constraints, rank_key
from amdesign.optimize.space import HEIGHT_STEP_M, DesignSpace, OptimizeOptions
from amdesign.optimize.variables import DECIMALS, key
from amdesign.results import dataclass_dict

BREAK_RULE = ("among the designs evaluated in the ranges (none rejected at the "
              "re-assessment) that meet every other requirement, each design's threshold is "
              "the least tolerance at which it meets this one; the recommendation holds down "
              "to its own threshold, and a better-ranked design becomes allowed at the least "
              "threshold among the better-ranked ones (no new runs: an unevaluated design "
              "could change the answer sooner)")


@dataclass(frozen=True)
class BreakPoint:
    """Where one tolerance changes the recommendation.

    Attributes:
        requirement: the constraint ("application area", "height band", "CoG shift").
        parameter: the tolerance ("area_tolerance" (fraction), "band_tolerance_m" (m),
            "cog_limit_m" (m)).
        value: the tolerance in use.
        holds_from: the recommendation's threshold: it stays the pick for tolerances >=
            this and below ``better_from`` (None: nothing is recommended).
        next_below: the design picked just below ``holds_from`` (values, servos, arm
            mass kg, threshold), None when no design with a lower threshold meets the rest.
        better_from: the least tolerance at which a design ranked better than the
            recommendation (with nothing recommended: any design) is allowed; None: none.
        better: that design (as ``next_below``).
        text: the sentence shown.
    """

    requirement: str
    parameter: str
    value: float
    holds_from: float | None
    next_below: dict | None
    better_from: float | None
    better: dict | None
    text: str

    def to_dict(self) -> dict:
        return dataclass_dict(self)


def _band_threshold(e: Evaluation, run: list[float]) -> float:
    """The least band tolerance (m, on the height grid) at which ``e`` covers the default
    design's run ``run`` shortened by it at each end; half the run's length at most (the
    band vanishes there)."""
    half = round((run[1] - run[0]) / 2, DECIMALS)
    d = min((max(r[0] - run[0], run[1] - r[1]) for r in e.covered_runs_m), default=math.inf)
    d = math.ceil(round(d / HEIGHT_STEP_M, 6)) * HEIGHT_STEP_M if math.isfinite(d) else d
    return round(min(max(d, 0.0), half), DECIMALS)


def _thresholds(req: Requirements) -> list[tuple[str, str, float, Callable]]:
    """(constraint, parameter, value in use, threshold of an evaluation) per tolerance."""
    out = []
    if req.area_tolerance is not None and req.reference_area_m2:
        ref = req.reference_area_m2
        out.append(("application area", "area_tolerance", req.area_tolerance,
                    lambda e: 1.0 - e.figure("application_area_m2") / ref))
    if req.band_tolerance_m is not None and req.reference_run_m is not None:
        run = req.reference_run_m
        out.append(("height band", "band_tolerance_m", req.band_tolerance_m,
                    lambda e: _band_threshold(e, run)))
    out.append(("CoG shift", "cog_limit_m", req.cog_limit_m,
                lambda e: e.figure("cog_shift_max_m")))
    return out


def _shown(v: float, parameter: str) -> str:
    return f"{v * 100:.1f} %" if parameter == "area_tolerance" else f"{v * 1000:.1f} mm"


def _design(e: Evaluation, threshold: float, names: list[str]) -> dict:
    return {"values": e.values, "servos": e.servos, "arm_mass_kg": e.arm_mass_kg,
            "threshold": threshold,
            "label": "/".join(f"{e.values[k] * 1000:g}" for k in names) + " mm, arm "
                     + (f"{e.arm_mass_kg * 1000:.0f} g" if e.arm_mass_kg is not None else "?")}


def break_points(evaluations: list[Evaluation], best: int | None, req: Requirements,
                 opts: OptimizeOptions, space: DesignSpace,
                 rejected: list[dict] = ()) -> list[BreakPoint]:
    """The break point of each tolerance (see the module) over ``evaluations``; ``best``
    indexes the recommendation (None: nothing recommended); ``rejected`` the designs
    rejected at the re-assessment (``{"values": ...}``)."""
    gone = {key(x["values"]) for x in rejected}
    names = space.ranged or ["l2_m", "l3_m"]
    order = {i: (rank_key(e, opts), i) for i, e in enumerate(evaluations)}
    out = []
    for name, param, value, threshold in _thresholds(req):
        pool: dict[int, float] = {}
        for i, e in enumerate(evaluations):
            if not space.inside(e.values) or key(e.values) in gone:
                continue
            others = {k: v for k, v in constraints(e, req).items() if k != name}
            t = threshold(e) if all(others.values()) else math.nan
            if math.isfinite(t):
                pool[i] = float(t)
        holds = nxt = better = better_from = None
        if best is not None and best in pool:
            holds = pool[best]
            below = [i for i, t in pool.items() if t < holds]
            if below:
                j = min(below, key=order.__getitem__)
                nxt = _design(evaluations[j], pool[j], names)
            ahead = [i for i in pool if order[i] < order[best]]
        else:
            ahead = list(pool) if best is None else []
        if ahead:
            better_from = min(pool[i] for i in ahead)
            j = min((i for i in ahead if pool[i] <= better_from), key=order.__getitem__)
            better = _design(evaluations[j], pool[j], names)
        out.append(BreakPoint(name, param, float(value), holds, nxt, better_from, better,
                              _text(name, param, value, holds, nxt, better_from, better,
                                    best is None)))
    return out


def _text(name: str, param: str, value: float, holds: float | None, nxt: dict | None,
          better_from: float | None, better: dict | None, none_picked: bool) -> str:
    """One sentence per tolerance."""
    word = {"area_tolerance": "area tolerance", "band_tolerance_m": "height-band tolerance",
            "cog_limit_m": "CoG limit"}[param]
    grid = (f", heights on the {HEIGHT_STEP_M * 1000:g} mm grid"
            if param == "band_tolerance_m" else "")
    head = f"{word} (in use {_shown(value, param)}{grid}): "
    if none_picked:
        return head + (f"a first evaluated design becomes allowed at {word} ≥ "
                       f"{_shown(better_from, param)} ({better['label']})" if better else
                       "no evaluated design meets the other requirements at any value")
    if holds is None:
        return head + "the recommendation does not meet the other requirements (no break point)"
    parts = [f"the recommendation holds for {word} ≥ {_shown(holds, param)}"
             + (f" and < {_shown(better_from, param)}" if better else "")]
    if param == "area_tolerance" and holds < 0:
        parts[0] += " (its area is above this design's)"
    parts.append(f"below that the pick is {nxt['label']}" if nxt else
                 "below that no evaluated design meets every requirement")
    parts.append(f"a better-ranked design becomes allowed at ≥ "
                 f"{_shown(better_from, param)} ({better['label']})" if better else
                 "no evaluated better-ranked design is held back by it")
    return head + "; ".join(parts)
