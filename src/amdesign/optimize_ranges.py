"""The design file's ``[optimize]`` table: the optimiser's range of each design variable.

A range is ``[lower, upper]`` in metres (``l2_m = [0.16, 0.48]``); a variable left out takes
the optimiser's default (:mod:`amdesign.optimize.space`). Checked here, when the design file
is read, so that a bad table is one line naming the key and what is allowed.
"""

from __future__ import annotations

import math

from pydantic import model_validator

from amdesign.task import Strict as _Strict

OPTIMIZE_VARIABLES = ("mount_x_m", "mount_z_m", "l1_m", "l2_m", "l3_m", "tool_m")
"""The optimiser's design variables, m (``[optimize]`` keys, :mod:`amdesign.optimize`)."""
OPTIMIZE_LENGTHS = ("l1_m", "l2_m", "l3_m", "tool_m")
"""The variables that are lengths (> 0); the mount coordinates may have any sign."""
RANGE_LENGTH_LIMIT_M = 5.0
"""Largest link or tool length of a range, m."""
RANGE_MOUNT_LIMIT_M = 2.0
"""Largest |mount x|, |mount z| of a range, m."""


def range_problem(name: str, value: object) -> str | None:
    """Why ``value`` is not a range of the design variable ``name`` (m), or None: two
    finite numbers, lower <= upper (equal ends fix the variable at that value, as on the
    command line), within the limits, both > 0 for a length."""
    ok = (isinstance(value, list) and len(value) == 2
          and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value))
    if not ok:
        return f"{name} = {value!r}: expected [lower, upper], two numbers in metres"
    lo, hi = (float(v) for v in value)
    limit = RANGE_LENGTH_LIMIT_M if name in OPTIMIZE_LENGTHS else RANGE_MOUNT_LIMIT_M
    if not (math.isfinite(lo) and math.isfinite(hi)) or max(abs(lo), abs(hi)) > limit:
        return f"{name} = {value!r}: values must be finite and within ±{limit:g} m"
    if name in OPTIMIZE_LENGTHS and lo <= 0.0:
        return f"{name} = {value!r}: a length range must be > 0 m at both ends"
    if lo > hi:
        return (f"{name} = {value!r}: the lower end {lo:g} must not be above the upper end "
                f"{hi:g} (equal ends fix the variable at that value)")
    return None


class OptimizeRanges(_Strict):
    """``[optimize]``: the optimiser's range [lower, upper] of each design variable, m
    (``l2_m = [0.16, 0.48]``). A variable given here is searched over its range unless the
    command line gives another; one left out takes the optimiser's default (l2, l3: 0.5 to
    1.5 × the design's; the others fixed at the design's value)."""

    mount_x_m: list[float] | None = None
    mount_z_m: list[float] | None = None
    l1_m: list[float] | None = None
    l2_m: list[float] | None = None
    l3_m: list[float] | None = None
    tool_m: list[float] | None = None

    @model_validator(mode="before")
    @classmethod
    def _check(cls, data: object) -> object:
        if isinstance(data, dict):
            for k, v in data.items():
                if v is None and k in OPTIMIZE_VARIABLES:  # a dump's unset variable
                    continue
                if k not in OPTIMIZE_VARIABLES:
                    raise ValueError(f"unknown key '{k}'; allowed: "
                                     + ", ".join(OPTIMIZE_VARIABLES))
                problem = range_problem(k, v)
                if problem is not None:
                    raise ValueError(problem)
        return data

    def ranges(self) -> dict[str, tuple[float, float]]:
        """The ranges given, {variable: (lower, upper)}, m."""
        return {k: (float(v[0]), float(v[1])) for k in OPTIMIZE_VARIABLES
                if (v := getattr(self, k)) is not None}
