"""The optimiser's options and its design space (ranges of the design variables).

The question (:data:`RULE`): among the designs that do the task, the lightest build; the
CoG shift and the smallest servo margin are the other objectives. The requirements the
task implies (application area, the height band the application space covers) default to
the default design's own minus a stated tolerance (:data:`AREA_TOLERANCE`,
:data:`BAND_TOLERANCE_M`), so that the default design is always a candidate.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field, replace

import numpy as np

from amdesign.design import Design
from amdesign.errors import AmdesignError, InvalidValue
from amdesign.optimize.variables import DECIMALS, FLAGS, POSITIVE, VARIABLES, design_values
from amdesign.optimize_ranges import RANGE_LENGTH_LIMIT_M, RANGE_MOUNT_LIMIT_M
from amdesign.results import dataclass_dict
from amdesign.task import Task

OBJECTIVE_KEYS = {"mass": "arm_mass_kg", "cog": "cog_shift_max_m", "margin": "margin",
                  "area": "application_area_m2"}
"""``--objective`` -> the evaluation's figure (kg, m, ratio, m²)."""
SENSES = {"arm_mass_kg": "min", "cog_shift_max_m": "min", "margin": "max",
          "application_area_m2": "max"}
DEFAULT_OBJECTIVE = "mass"
RULE = ("among the designs that do the task (the verdict has no FAIL: the servos' peak and "
        "heat checks over the application space and at the contact pose, the force capacity, "
        "the statics, the application space), whose CoG shift is within the limit, whose "
        "application space covers the height band and reaches the required area (both "
        "default to this design's own minus a stated tolerance), and, unless the "
        "objective is mass, whose arm is no heavier than this design's: the least "
        "{objective}; ties broken by the arm mass, then the CoG shift, then the larger margin")
"""The recommendation rule; ``{objective}`` is filled in with the objective's words."""
OBJECTIVE_WORDS = {"mass": "arm mass (arm + servos chosen for it)", "cog": "CoG shift",
                   "margin": "negative smallest servo margin (the largest margin)",
                   "area": "negative application area (the largest area)"}

DEFAULT_GRID = 11
DEFAULT_SAMPLES = 20_000
VERIFY_SAMPLES = 200_000
"""The report's default samples: the recommendation is re-assessed with these before it is
recommended, so that ``amdesign report --strict`` on the design file passes."""
DEFAULT_RANGE_FACTORS = (0.5, 1.5)
"""Default l2, l3 ranges: these factors times the design's own lengths."""
DEFAULT_COG_LIMIT_M = 0.02
"""The paper's CoG shift: at most 2 cm over the whole configuration space."""
AREA_TOLERANCE = 0.10
"""The required application area by default: the default design's own less 10 %
(sampling moves an area by a few %; a design 0.2 cm² short is not a worse design)."""
BAND_TOLERANCE_M = 0.01
"""The required height band by default: the longest band the default design's application
space covers, shortened by 1 cm at each end."""
HEIGHT_STEP_M = 0.005
"""Heights checked: every 5 mm (multiples of it, body frame)."""
DEFAULT_POPULATION = 24
DEFAULT_GENERATIONS = 10
ROBUST_BAND = 0.10
"""Robustness: the recommendation's margins at ±10 % force, friction and servo torque."""
COG_LIMIT_RANGE_M = (1e-4, 10.0)
HEIGHT_LIMIT_M = 20.0
MOUNT_LIMIT_M = RANGE_MOUNT_LIMIT_M
"""Largest |mount x|, |mount z| of a range, m (the design file's ``[optimize]`` too)."""
LENGTH_LIMIT_M = RANGE_LENGTH_LIMIT_M
"""Largest link or tool length of a range, m (the design file's ``[optimize]`` too)."""
SOURCES = ("cli", "design file", "default")
"""Where a variable's range comes from, in precedence order: the command line, the design
file's ``[optimize]`` table, the optimiser's default."""


@dataclass(frozen=True)
class OptimizeOptions:
    """What one evaluation does and what a design must meet (SI units).

    Attributes:
        task: the task every candidate answers (None: the design's).
        samples, seed: joint samples of each assessment and their seed.
        objective: "mass", "cog", "margin" or "area" (:data:`RULE`).
        cog_limit_m: largest CoG shift, m.
        height_band_m: (z_lo, z_hi) body-frame heights the application space must cover
            (None: the default design's own, :data:`BAND_TOLERANCE_M` in at each end).
        min_application_area_m2: required application area, m² (None: the default
            design's less :data:`AREA_TOLERANCE`; 0: none).
        max_arm_mass_kg: heaviest arm when the objective is not mass (None: the default
            design's, servos chosen).
        population, generations: NSGA-II's (three or more ranged variables).
        verify_samples: samples of the re-assessment of the recommendation (0: none).
    """

    task: Task | None = None
    samples: int = DEFAULT_SAMPLES
    seed: int = 0
    objective: str = DEFAULT_OBJECTIVE
    cog_limit_m: float = DEFAULT_COG_LIMIT_M
    height_band_m: tuple[float, float] | None = None
    min_application_area_m2: float | None = None
    max_arm_mass_kg: float | None = None
    population: int = DEFAULT_POPULATION
    generations: int = DEFAULT_GENERATIONS
    verify_samples: int = VERIFY_SAMPLES

    @property
    def objective_key(self) -> str:
        return OBJECTIVE_KEYS[self.objective]

    @property
    def rule(self) -> str:
        return RULE.format(objective=OBJECTIVE_WORDS[self.objective])

    def for_design(self, design: Design) -> OptimizeOptions:
        """These options with the task resolved: their own, else the design's."""
        return self if self.task is not None else replace(self, task=design.task)

    def check(self) -> None:
        """Raise InvalidValue on an option out of its range."""
        for name in ("samples", "population", "generations"):
            v = getattr(self, name)
            if isinstance(v, bool) or int(v) != v or v < 1:
                raise InvalidValue(name, v, "must be a whole number >= 1")
        if isinstance(self.verify_samples, bool) or self.verify_samples < 0:
            raise InvalidValue("verify_samples", self.verify_samples, "must be >= 0")
        if self.objective not in OBJECTIVE_KEYS:
            raise InvalidValue("objective", self.objective,
                               f"allowed are {', '.join(OBJECTIVE_KEYS)}")
        c_lo, c_hi = COG_LIMIT_RANGE_M
        if not (math.isfinite(self.cog_limit_m) and c_lo <= self.cog_limit_m <= c_hi):
            raise InvalidValue("cog_limit_m", self.cog_limit_m,
                               f"must be a length in [{c_lo:g}, {c_hi:g}] m")
        if self.height_band_m is not None:
            lo, hi = self.height_band_m
            if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi
                    and max(abs(lo), abs(hi)) <= HEIGHT_LIMIT_M):
                raise InvalidValue("height_band_m", f"{lo:g},{hi:g}", "needs two heights "
                                   f"z_lo <= z_hi in [-{HEIGHT_LIMIT_M:g}, {HEIGHT_LIMIT_M:g}] "
                                   "m (body frame)")
        for name in ("min_application_area_m2", "max_arm_mass_kg"):
            a = getattr(self, name)
            if a is not None and not (math.isfinite(a) and a >= 0.0):
                raise InvalidValue(name, a, "must be >= 0")

    @classmethod
    def from_dict(cls, d: dict) -> OptimizeOptions:
        """Options from :meth:`to_dict` (after a worker)."""
        task = None if d.get("task") is None else Task.model_validate(d["task"])
        band = d.get("height_band_m")
        return cls(**{**d, "task": task, "height_band_m": None if band is None
                      else tuple(band)})

    def to_dict(self) -> dict:
        d = dataclass_dict(self, exclude=("task",))
        d["task"] = None if self.task is None else self.task.to_dict()
        return d


def parse_range(text: str, option: str, positive: bool = True) -> tuple[float, float]:
    """``a,b`` (m) from the CLI: two finite numbers a <= b (> 0 when ``positive``)."""
    parts = text.split(",")
    if len(parts) != 2:
        raise AmdesignError(f"{option} '{text}': expected two values a,b in metres, got "
                            f"{len(parts)} value(s)")
    try:
        a, b = (float(p) for p in parts)
    except ValueError:
        raise AmdesignError(f"{option} '{text}': expected two numbers a,b in metres") from None
    limit = LENGTH_LIMIT_M if positive else MOUNT_LIMIT_M
    if not (math.isfinite(a) and math.isfinite(b)) or max(abs(a), abs(b)) > limit:
        raise AmdesignError(f"{option} '{text}': values must be finite and within "
                            f"±{limit:g} m")
    if positive and (a <= 0.0 or b <= 0.0):
        raise AmdesignError(f"{option} '{text}': lengths must be > 0 m")
    if a > b:
        raise AmdesignError(f"{option} '{text}': the lower end {a} is above the upper end {b}")
    return a, b


def default_range(value_m: float) -> tuple[float, float]:
    """The default range of l2 and l3: :data:`DEFAULT_RANGE_FACTORS` × value, rounded to
    0.1 mm (an odd grid then holds the design's own value)."""
    lo, hi = DEFAULT_RANGE_FACTORS
    return round(lo * value_m, DECIMALS), round(hi * value_m, DECIMALS)


@dataclass(frozen=True)
class DesignSpace:
    """The ranged variables (m), the fixed ones (the design's), the grid per ranged
    variable and the search method: a grid for up to two ranged variables, NSGA-II from
    three on. ``step`` of a variable is its range over ``grid - 1`` (the resolution: the
    local-optimum check's step and the distance under which front designs merge).
    ``sources`` says, per variable, where its range (or fixed value) came from: one of
    :data:`SOURCES`."""

    ranges: dict[str, tuple[float, float]]
    fixed: dict[str, float]
    grid: int
    sources: dict[str, str] = field(default_factory=dict)

    @property
    def ranged(self) -> list[str]:
        return [k for k in VARIABLES if k in self.ranges]

    @property
    def method(self) -> str:
        return "grid" if len(self.ranged) <= 2 else "nsga2"

    def step(self, name: str) -> float:
        lo, hi = self.ranges[name]
        return round((hi - lo) / max(1, self.grid - 1), DECIMALS)

    def axis(self, name: str) -> list[float]:
        lo, hi = self.ranges[name]
        vals = np.round(np.linspace(lo, hi, self.grid), DECIMALS)
        return [float(v) for v in dict.fromkeys(vals.tolist())]

    def values(self, ranged: dict[str, float]) -> dict[str, float]:
        """Every variable's value: the fixed ones and ``ranged``."""
        return {k: float(ranged[k]) if k in self.ranges else self.fixed[k] for k in VARIABLES}

    def candidates(self) -> list[dict[str, float]]:
        """The grid's designs, the first ranged variable slowest."""
        names = self.ranged
        return [self.values(dict(zip(names, combo, strict=True)))
                for combo in itertools.product(*(self.axis(k) for k in names))]

    def check_band(self, band: tuple[float, float] | None) -> None:
        """Raise InvalidValue (``height_band_m``) when no candidate's tool tip can reach the
        whole band: every tip stays within l1 + l2 + l3 of the mount (m, body frame)."""
        if band is None:
            return

        def top(k: str) -> float:
            return self.ranges[k][1] if k in self.ranges else self.fixed[k]

        def bottom(k: str) -> float:
            return self.ranges[k][0] if k in self.ranges else self.fixed[k]

        reach = top("l1_m") + top("l2_m") + top("l3_m")
        lo_z, hi_z = bottom("mount_z_m") - reach, top("mount_z_m") + reach
        if band[0] < lo_z or band[1] > hi_z:
            raise InvalidValue("height_band_m", f"{band[0]:g},{band[1]:g}", "no candidate "
                               f"reaches it: the tool tip of the longest arm stays within "
                               f"[{lo_z:.3g}, {hi_z:.3g}] m (body frame)")

    def inside(self, values: dict[str, float]) -> bool:
        return all(lo - 1e-12 <= values[k] <= hi + 1e-12 for k, (lo, hi) in self.ranges.items())

    def to_dict(self) -> dict:
        return {"method": self.method, "grid": self.grid,
                "ranges_m": {k: list(v) for k, v in self.ranges.items()},
                "steps_m": {k: self.step(k) for k in self.ranged}, "fixed_m": self.fixed,
                "sources": dict(self.sources)}

    def source_text(self, name: str) -> str:
        """Where ``name``'s range or value came from, in words."""
        src = self.sources.get(name, "default")
        if src != "default":
            return src
        if name in self.ranges:
            lo, hi = DEFAULT_RANGE_FACTORS
            return f"default: {lo:g} to {hi:g} x the design's"
        return "default: the design's value, fixed"


def design_space(design: Design, grid: int = DEFAULT_GRID,
                 ranges: dict[str, tuple[float, float] | None] | None = None) -> DesignSpace:
    """The space. Each variable's range, in precedence order: ``ranges`` {variable: (lo,
    hi)} (the command line), the design file's ``[optimize]`` table, the default (l2 and
    l3: :func:`default_range` of the design's; every other variable fixed at the design's
    value). A range with lo == hi (command line) fixes the variable at that value. The
    space's ``sources`` name which one each variable took (:data:`SOURCES`)."""
    if isinstance(grid, bool) or not 2 <= grid <= 200:
        raise InvalidValue("grid", grid, "must be a whole number in [2, 200]")
    own = design_values(design)
    given = {k: v for k, v in (ranges or {}).items() if v is not None}
    unknown = set(given) - set(VARIABLES)
    if unknown:
        raise AmdesignError(f"unknown design variable(s) {sorted(unknown)}; known: "
                            f"{', '.join(VARIABLES)}")
    from_file = design.optimize.ranges() if design.optimize is not None else {}
    out: dict[str, tuple[float, float]] = {}
    fixed: dict[str, float] = {}
    sources: dict[str, str] = {}
    for k in VARIABLES:
        if k in given:
            r, sources[k] = given[k], "cli"
        elif k in from_file:
            r, sources[k] = from_file[k], "design file"
        else:
            r = default_range(own[k]) if k in ("l2_m", "l3_m") else None
            sources[k] = "default"
        if r is None:
            fixed[k] = own[k]
        elif r[0] == r[1]:
            fixed[k] = float(r[0])
        else:
            if k in POSITIVE and r[0] <= 0.0:
                raise AmdesignError(f"{FLAGS[k]} {r[0]:g},{r[1]:g}: lengths must be > 0 m")
            out[k] = (float(r[0]), float(r[1]))
    return DesignSpace(ranges=out, fixed=fixed, grid=int(grid), sources=sources)
