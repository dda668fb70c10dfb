"""The design variables of the co-design search and how a design takes their values.

Six continuous variables (m): where the arm sits on the body (``mount_x_m``, ``mount_z_m``,
body frame, the arm's first joint origin), the link lengths ``l1_m``, ``l2_m``, ``l3_m`` and
the tool length ``tool_m`` (the compliant end-effector, part of l3). The servo of each
joint is not a variable of the search: every evaluation chooses it (the lightest catalogue
servos that pass the peak and heat checks, :mod:`amdesign.optimize.evaluation`).
"""

from __future__ import annotations

from amdesign.design import Design, design_from_dict
from amdesign.errors import DesignError
from amdesign.optimize_ranges import OPTIMIZE_LENGTHS, OPTIMIZE_VARIABLES

VARIABLES = OPTIMIZE_VARIABLES
"""Every continuous design variable, m, in this order everywhere (tables, JSON, CSV, the
design file's ``[optimize]`` keys)."""

LABELS = {"mount_x_m": "mount x", "mount_z_m": "mount z", "l1_m": "l1", "l2_m": "l2",
          "l3_m": "l3", "tool_m": "tool"}
"""Short names for tables and figures."""

FLAGS = {"mount_x_m": "--mount-x", "mount_z_m": "--mount-z", "l1_m": "--l1", "l2_m": "--l2",
         "l3_m": "--l3", "tool_m": "--tool"}
"""The command-line option that sets each variable's range."""

POSITIVE = OPTIMIZE_LENGTHS
"""Variables that are lengths (> 0); the mount coordinates may be any sign."""

DECIMALS = 4
"""Values are rounded to 0.1 mm, so that a recommended design can be typed back."""


def design_values(design: Design) -> dict[str, float]:
    """The variables' values of ``design`` (m)."""
    if design.robot is not None:
        raise DesignError(f"design '{design.name}' takes its arm from a URDF: the optimiser "
                          "varies a generated arm's mount, lengths and tool")
    x, _, z = design.arm.mount_xyz_m
    l1, l2, l3 = design.arm.lengths_m
    return {"mount_x_m": float(x), "mount_z_m": float(z), "l1_m": float(l1),
            "l2_m": float(l2), "l3_m": float(l3), "tool_m": float(design.end_effector.length_m)}


def rounded(values: dict[str, float]) -> dict[str, float]:
    """``values`` rounded to :data:`DECIMALS` (the key of an evaluation)."""
    return {k: round(float(values[k]), DECIMALS) + 0.0 for k in VARIABLES}


def key(values: dict[str, float]) -> tuple[float, ...]:
    """A hashable key of rounded values, in :data:`VARIABLES` order."""
    r = rounded(values)
    return tuple(r[k] for k in VARIABLES)


def with_values(design: Design, values: dict[str, float]) -> Design:
    """``design`` with the variables' values (validated; DesignError when the values make
    no design, e.g. a tool as long as l3)."""
    v = {**design_values(design), **values}
    data = design.model_dump()
    mount = list(data["arm"]["mount_xyz_m"])
    mount[0], mount[2] = v["mount_x_m"], v["mount_z_m"]
    data["arm"]["mount_xyz_m"] = mount
    data["arm"]["lengths_m"] = [v["l1_m"], v["l2_m"], v["l3_m"]]
    data["end_effector"]["length_m"] = v["tool_m"]
    return design_from_dict(data, source="optimize")
