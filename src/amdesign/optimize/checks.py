"""How far a recommendation can be trusted: range bounds, the local-optimum check, the
robustness band and the re-assessment at the report's samples.

- :func:`local_check`: each ranged variable one step (the space's resolution) either way,
  within the ranges, re-evaluated; a better feasible neighbour replaces the design and the
  check repeats (at most :data:`POLISH_ROUNDS`), so the design returned is a local optimum
  on that lattice, or the result says it is not. A design rejected at the re-assessment
  (``exclude``) is never moved to: the optimum is among the designs not rejected.
- :func:`bound_flags`: a ranged variable at its range's end, and one step beyond it
  evaluated: whether the objective still improves that way.
- :func:`robustness`: the as-built design's margins at ±10 % force and friction
  (re-assessed) and ±10 % servo torque (margins scale with the ratings), the worst shown;
  fragile when any of them fails a check.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from amdesign.assessment import AssessOptions, assess
from amdesign.design import Design
from amdesign.optimize.evaluation import Evaluation, assessment_figures
from amdesign.optimize.rule import Requirements, feasible, rank_key, violations
from amdesign.optimize.search import Evaluator
from amdesign.optimize.space import ROBUST_BAND, DesignSpace, OptimizeOptions
from amdesign.optimize.variables import key, with_values
from amdesign.results import dataclass_dict
from amdesign.robot import robot_from_design
from amdesign.sizing.selection import with_servos
from amdesign.verdict import FAIL

POLISH_ROUNDS = 6
"""Moves to a better neighbour at most before the check reports "not a local optimum"."""


@dataclass(frozen=True)
class LocalCheck:
    """The perturbation check: steps per ranged variable (m), the neighbours evaluated in
    the last round (variable, direction, values, feasible, better, rejected: failed the
    re-assessment, so never better), the moves made and whether no neighbour was better."""

    steps_m: dict[str, float]
    neighbours: list[dict]
    moves: int
    local_optimum: bool

    def to_dict(self) -> dict:
        return dataclass_dict(self)


def _better(e: Evaluation, best: Evaluation, req: Requirements, opts: OptimizeOptions) -> bool:
    return feasible(e, req) and rank_key(e, opts) < rank_key(best, opts)


def neighbours(space: DesignSpace, values: dict[str, float]) -> list[tuple[str, int, dict]]:
    """(variable, ±1, values) one step either way of each ranged variable, inside the
    ranges."""
    out = []
    for k in space.ranged:
        lo, hi = space.ranges[k]
        for sign in (-1, 1):
            v = round(values[k] + sign * space.step(k), 4)
            if lo - 1e-9 <= v <= hi + 1e-9:
                out.append((k, sign, {**values, k: v}))
    return out


def local_check(space: DesignSpace, best: Evaluation, evaluate: Evaluator,
                req: Requirements, opts: OptimizeOptions,
                exclude: set[tuple] | frozenset = frozenset()) -> tuple[Evaluation, LocalCheck]:
    """The local-optimum check (see the module); returns the design it ends at. ``exclude``:
    keys (:func:`~amdesign.optimize.variables.key`) of designs rejected at the
    re-assessment, never moved to."""
    moves = 0
    while True:
        nb = neighbours(space, best.values)
        evals = evaluate([v for _, _, v in nb])
        rows = [{"variable": k, "direction": s, "values": e.values,
                 "feasible": feasible(e, req), "rejected": key(e.values) in exclude,
                 "better": key(e.values) not in exclude and _better(e, best, req, opts)}
                for (k, s, _), e in zip(nb, evals, strict=True)]
        better = [e for e in evals
                  if key(e.values) not in exclude and _better(e, best, req, opts)]
        if not better or moves >= POLISH_ROUNDS:
            steps = {k: space.step(k) for k in space.ranged}
            return best, LocalCheck(steps, rows, moves, not better)
        best = min(better, key=lambda e: rank_key(e, opts))
        moves += 1


def bound_flags(space: DesignSpace, best: Evaluation, evaluate: Evaluator,
                req: Requirements, opts: OptimizeOptions) -> list[dict]:
    """Per ranged variable at an end of its range: the bound, the value one step beyond
    and whether the objective improves there (a feasible, better design: the range holds
    the answer back) — words for the user."""
    out = []
    for k in space.ranged:
        lo, hi = space.ranges[k]
        v = best.values[k]
        for end, bound, sign in (("lower", lo, -1), ("upper", hi, 1)):
            if abs(v - bound) > 1e-9:
                continue
            beyond = round(v + sign * space.step(k), 4)
            e = evaluate([{**best.values, k: beyond}])[0]
            improves = _better(e, best, req, opts)
            why = ("better and feasible there: widen the range" if improves else
                   "not better there" if feasible(e, req) else
                   f"infeasible there ({'; '.join(violations(e, req))[:120]})")
            out.append({"variable": k, "bound": end, "value_m": bound, "beyond_m": beyond,
                        "improves_beyond": improves,
                        "direction": ("decreasing" if sign < 0 else "increasing")
                        if improves else None,
                        "text": f"{k} = {bound:g} m is the {end} end of its range; one step "
                                f"beyond ({beyond:g} m): {why}"})
    return out


@dataclass(frozen=True)
class Robustness:
    """Margins (>= 1 passes) of the as-built design at each perturbation, the worst, and
    whether a check fails inside the band (fragile)."""

    band: float
    cases: list[dict]
    worst_margin: float
    worst_case: str
    fragile: bool

    def to_dict(self) -> dict:
        return dataclass_dict(self)


def robustness(design: Design, best: Evaluation, opts: OptimizeOptions,
               band: float = ROBUST_BAND) -> Robustness:
    """The robustness band of ``best`` (see the module). Force and friction changes are
    re-assessed on the as-built design (its attitude, application space and contact pose
    move with them); a servo torque change scales both margins by the same factor."""
    opts = opts.for_design(design)
    robot = robot_from_design(with_values(design, best.values))
    if best.servos:
        robot = with_servos(robot, best.servos)
    ao = AssessOptions(samples=best.samples or opts.samples, seed=opts.seed)
    cases = []
    t = opts.task
    for name, field, base in (("force", "force_N", t.force_N),
                              ("friction", "friction_coefficient", t.friction_coefficient)):
        for sign in (-1, 1):
            value = base * (1 + sign * band)
            try:
                task = t.replace(**{field: value})
                f = assessment_figures(assess(robot, task, ao))
                m, fails = f["margin"], len(f["fails"])
            except Exception as err:  # noqa: BLE001 - a task the end-effector cannot hold
                m, fails = math.nan, 1
                value = f"{value:g} ({err})"
            cases.append({"case": f"{name} {'+' if sign > 0 else '-'}{band * 100:g} %",
                          "value": value, "margin": m, "fails": fails})
    for sign in (-1, 1):
        m = best.figure("margin") * (1 + sign * band)
        cases.append({"case": f"servo torque {'+' if sign > 0 else '-'}{band * 100:g} %",
                      "value": 1 + sign * band, "margin": m, "fails": int(m < 1.0)})
    finite = [c for c in cases if math.isfinite(c["margin"])]
    worst = min(finite, key=lambda c: c["margin"]) if finite else cases[0]
    fragile = any(c["fails"] or not math.isfinite(c["margin"]) or c["margin"] < 1.0
                  for c in cases)
    return Robustness(band, cases, float(worst["margin"]), worst["case"], fragile)


def verify(design: Design, best: Evaluation, opts: OptimizeOptions) -> list[str]:
    """The as-built design's FAILs at the report's samples (``opts.verify_samples``), the
    full verdict scope a report states (touch-down runs included); [] passes."""
    opts = opts.for_design(design)
    robot = robot_from_design(with_values(design, best.values))
    if best.servos:
        robot = with_servos(robot, best.servos)
    a = assess(robot, opts.task, AssessOptions(samples=opts.verify_samples, seed=opts.seed,
                                               select=True))
    sims = {"a": a.simulation()}
    return [f.message for f in a.findings(simulations=sims) if f.level == FAIL]
