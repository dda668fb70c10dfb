"""One design evaluation: the single-design assessment, servos chosen inside.

:func:`evaluate_design` is a pure function of (design, variable values, options): every
sample is seeded, nothing is printed or read. It runs the one pipeline,
:func:`amdesign.assessment.assess`, twice:

1. the design with the values and its own servos: :attr:`Assessment.selection` chooses the
   lightest catalogue servos that pass both servo checks (peak × safety factor within the
   peak rating, RMS over the duty cycle within the continuous rating) over the
   application space;
2. the *as-built* design (those servos; their mass moves the contact attitude and the
   application space): its verdict over the workspace, contact, sizing and statics, and
   its figures. These are what ``amdesign size|workspace|statics|report --design F`` give
   for ``F`` = the as-built design written as TOML with the same ``--samples``/``--seed``
   (``optimize -o`` writes the recommended one).

Figures (SI units): ``arm_mass_kg`` (arm + chosen servos), ``cog_shift_max_m``,
``margin`` (the smallest over the joints of peak margin / safety factor and heat margin;
>= 1 passes both checks), ``application_area_m2``, ``covered_runs_m`` (the runs of
heights, every :data:`~amdesign.optimize.space.HEIGHT_STEP_M`, that the application
region meets), force capacity and the statics' largest force. ``fails`` are the verdict's
FAIL messages (a constraint).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from amdesign.assessment import AssessOptions, assess
from amdesign.design import Design, design_from_dict
from amdesign.errors import AmdesignError
from amdesign.optimize.space import HEIGHT_STEP_M, OptimizeOptions
from amdesign.optimize.variables import DECIMALS, VARIABLES, rounded, with_values
from amdesign.results import dataclass_dict
from amdesign.robot import robot_from_design
from amdesign.sizing.selection import with_servos
from amdesign.verdict import FAIL

SCOPE = ("workspace", "contact", "sizing", "statics")
"""The verdict's scope every candidate must pass (the touch-down runs only ever WARN)."""


@dataclass(frozen=True)
class Evaluation:
    """One design's figures (SI units), ``None`` where a step did not run (``error``)."""

    values: dict[str, float]
    servos: list[str] | None
    servos_chosen: bool
    arm_mass_kg: float | None = None
    cog_shift_max_m: float | None = None
    margin: float | None = None
    peak_margin: float | None = None
    heat_margin: float | None = None
    application_area_m2: float | None = None
    application_z_range_m: list[float] | None = None
    covered_runs_m: list[list[float]] = field(default_factory=list)
    force_capacity_min_N: float | None = None
    max_static_force_N: float | None = None
    fails: list[str] = field(default_factory=list)
    error: str | None = None
    samples: int = 0

    @property
    def lengths(self) -> list[float]:
        """[l1, l2, l3], m."""
        return [self.values["l1_m"], self.values["l2_m"], self.values["l3_m"]]

    @property
    def does_task(self) -> bool:
        """The verdict has no FAIL and every figure was computed."""
        return self.error is None and not self.fails and self.arm_mass_kg is not None

    def figure(self, key: str) -> float:
        v = getattr(self, key)
        return math.nan if v is None else float(v)

    def to_dict(self) -> dict:
        return dataclass_dict(self)


def covered_runs(section, step: float = HEIGHT_STEP_M) -> list[list[float]]:
    """The runs [z_lo, z_hi] of consecutive heights k × ``step`` (m, body frame) whose
    horizontal line meets the X-Z region ``section``."""
    import shapely

    if section.is_empty:
        return []
    minx, miny, maxx, maxy = section.bounds
    ks = np.arange(math.ceil(miny / step - 1e-9), math.floor(maxy / step + 1e-9) + 1)
    if ks.size == 0:
        return []
    heights = np.round(ks * step, 9)
    lines = shapely.linestrings([[[minx - 1.0, h], [maxx + 1.0, h]] for h in heights])
    hit = shapely.intersects(section, lines)
    runs: list[list[float]] = []
    for h, ok in zip(heights.tolist(), hit.tolist(), strict=True):
        if ok and runs and abs(h - runs[-1][1] - step) < 1e-9:
            runs[-1][1] = h
        elif ok:
            runs.append([h, h])
    return runs


def covers(runs: list[list[float]], band: tuple[float, float],
           step: float = HEIGHT_STEP_M) -> bool:
    """Whether one run holds every height k × ``step`` in ``band`` (m)."""
    lo = math.ceil(band[0] / step - 1e-9) * step
    hi = math.floor(band[1] / step + 1e-9) * step
    if hi < lo:  # a band narrower than a step: the height nearest to it
        lo = hi = round(band[0] / step) * step
    return any(r[0] <= lo + 1e-9 and r[1] >= hi - 1e-9 for r in runs)


MARGIN_WORDS = ("margin: the smallest over the joints of peak rating / (safety factor × "
                "required) and continuous rating / RMS, 1 passes (the findings' and compare's "
                "servo margin is peak rating / required, passing at the safety factor)")
"""What the optimiser's ``margin`` is, in words (its tables print it under them)."""


def margins(a) -> tuple[float, float]:
    """(peak, heat) margin of an assessment's sizing: the smallest peak rating / (safety
    factor × required torque) over the joints' worst application-space and contact-pose
    cases, and the smallest continuous rating / RMS torque (>= 1 passes)."""
    sz = a.sizing
    peak = [j.margin for j in (*sz.joints, *sz.contact_joints) if j.margin is not None]
    heat = [h.heat_margin for h in sz.heat if h.heat_margin is not None]
    p = min(peak) / sz.safety_factor if peak else math.inf
    return float(p), float(min(heat) if heat else math.inf)


def assessment_figures(a) -> dict:
    """An assessment's figures for an :class:`Evaluation` (see the module)."""
    fails = [f.message for f in a.findings(SCOPE) if f.level == FAIL]
    ws = a.workspace.summary
    section = a.application.region.section
    peak, heat = margins(a)
    cap = a.sizing.capacity
    return dict(
        arm_mass_kg=float(a.mass_budget.arm_kg), cog_shift_max_m=float(ws.cog_shift_max_m),
        margin=min(peak, heat), peak_margin=peak, heat_margin=heat,
        application_area_m2=float(ws.application_space.area_m2),
        application_z_range_m=ws.application_space.z_range_m,
        covered_runs_m=covered_runs(section),
        force_capacity_min_N=getattr(cap, "min_over_set_N", None),
        max_static_force_N=float(a.statics.max_static_force_N), fails=fails)


def evaluate_design(design: Design, values: dict[str, float], opts: OptimizeOptions,
                    choose: bool = True, samples: int | None = None) -> Evaluation:
    """Evaluate ``design`` with the variables' ``values`` (m): servos chosen (``choose``;
    else its own), the as-built assessment's figures and FAILs. Analysis failures (no
    design, no application space) give an evaluation with ``error`` set."""
    vals = rounded(values)
    opts = opts.for_design(design)
    n = opts.samples if samples is None else int(samples)
    ao = AssessOptions(samples=n, seed=opts.seed, cross_check=False)
    servos = None
    try:
        robot = robot_from_design(with_values(design, vals))
        servos = list(robot.design.arm.servos)
        a = assess(robot, opts.task, ao)
        chosen = False
        if choose:
            sel = a.selection
            if not sel.feasible:
                return Evaluation(vals, servos, False, fails=[
                    f"no catalogue servos pass both servo checks: {sel.message}"], samples=n,
                    **_partial(a))
            a = assess(with_servos(robot, sel.servos), opts.task, ao)
            servos, chosen = list(sel.servos), True
        return Evaluation(vals, servos, chosen, samples=n, **assessment_figures(a))
    except AmdesignError as err:
        return Evaluation(vals, servos, False, error=str(err), samples=n)


def _partial(a) -> dict:
    """The figures of a design no servo selection passes (for the nearest-to-feasible):
    its mass, CoG shift, area and margins with its own servos."""
    try:
        f = assessment_figures(a)
    except AmdesignError:
        return {}
    f.pop("fails")
    return f


def evaluate_task(design_dict: dict, values: dict, options: dict) -> dict:
    """Worker entry point (picklable, pure): plain dicts in, ``Evaluation.to_dict`` out."""
    design = design_from_dict(design_dict, source="optimize")
    return evaluate_design(design, values, OptimizeOptions.from_dict(options)).to_dict()


def evaluate_tasks(design_dict: dict, rows: list[dict], options: dict) -> list[dict]:
    """Worker entry point for several designs (less scheduling per design), in order."""
    design = design_from_dict(design_dict, source="optimize")
    opts = OptimizeOptions.from_dict(options)
    return [evaluate_design(design, v, opts).to_dict() for v in rows]


def evaluation_from_dict(d: dict) -> Evaluation:
    """Rebuild an :class:`Evaluation` from its ``to_dict`` (after a worker)."""
    return Evaluation(**d)


__all__ = ["DECIMALS", "VARIABLES", "Evaluation", "evaluate_design"]
