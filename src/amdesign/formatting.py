"""Numbers for people: the one formatter of the command line and the report.

Every table cell and every number in a sentence goes through these functions, so the
CLI and the report print the same value the same way: significant digits, no ``-0``,
``—`` for a missing value, angles in rad to three decimals. Units are written once,
SI in brackets after the quantity (``x [m]``), by :func:`label`.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

MISSING = "—"
"""What a missing value (None, NaN) prints as."""
NO_LOAD = "no load"
"""What a servo margin prints as when the joint carries (next to) nothing."""
NO_LOAD_NM = 1e-6
"""Below this required torque, N·m, a joint carries no load: a margin rated / required
there is a rounding artefact (4e17 for a joint whose torque is 1e-18 N·m), not a figure."""


def _plain(text: str) -> str:
    """``-0``, ``-0.0``, ``-0.00`` and friends lose their sign."""
    if text.startswith("-") and not any(c in "123456789" for c in text.split("e")[0]):
        return text[1:]
    return text


def number(x, digits: int = 3) -> str:
    """``x`` to ``digits`` significant digits; integers whole, booleans yes/no, None and
    NaN as —, and never ``-0``."""
    if x is None:
        return MISSING
    if isinstance(x, bool | np.bool_):
        return "yes" if x else "no"
    if isinstance(x, int | np.integer):
        return str(int(x))
    v = float(x)
    if not math.isfinite(v):
        return MISSING if math.isnan(v) else ("∞" if v > 0 else "-∞")
    return _plain(f"{v:.{digits}g}")


def number_up(x: float, digits: int = 3) -> str:
    """A positive ``x`` rounded *up* at its ``digits``-th significant digit (a least value
    that passes, printed so that the printed value still passes), else as :func:`number`."""
    v = float(x)
    if not (math.isfinite(v) and v > 0.0):
        return number(v, digits)
    step = 10.0 ** (math.floor(math.log10(v)) - digits + 1)
    k = v / step
    # a value already at the digits (1.12 computes k = 112.00000000000001) stays there
    k = round(k) if abs(k - round(k)) <= 1e-12 * k else math.ceil(k)
    return number(k * step, digits + 1)


def torque(x, digits: int = 3) -> str:
    """A torque, N·m, as :func:`number`, but 0 below :data:`NO_LOAD_NM`: a joint that
    carries nothing (the yaw joint of an arm pressing square) computes 9e-15 N·m, the
    rounding of a zero, not a figure to print."""
    if x is not None and math.isfinite(float(x)) and abs(float(x)) < NO_LOAD_NM:
        return "0"
    return number(x, digits)


def fixed(x, decimals: int = 2) -> str:
    """``x`` with ``decimals`` digits after the point (— for None/NaN, never ``-0.00``)."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return MISSING
    return _plain(f"{float(x):.{decimals}f}")


def margin(value, required_Nm=None, decimals: int = 2) -> str:
    """A servo margin (rated / required) with ``decimals`` after the point; ``no load``
    when the required torque is below :data:`NO_LOAD_NM` (or, without it, the margin is
    infinite or above 1e6, i.e. the joint carries a millionth of its rating), — when
    missing."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return MISSING
    v = float(value)
    if required_Nm is not None and math.isfinite(float(required_Nm)) \
            and abs(float(required_Nm)) < NO_LOAD_NM:
        return NO_LOAD
    if not math.isfinite(v) or v > 1e6:
        return NO_LOAD
    return fixed(v, decimals)


def decimals_apart(a: float, b: float, decimals: int = 2, most: int = 6) -> int:
    """The fewest decimals (from ``decimals`` to ``most``) at which ``a`` and ``b`` print
    differently, so that a comparison of two printed values reads as the values compare
    (a FAIL at 2.9816 > 2.9812 is not '2.98 > 2.98'); ``decimals`` when they are equal."""
    return _apart(a, b, decimals, most, "f")


def digits_apart(a: float, b: float, digits: int = 3, most: int = 8) -> int:
    """:func:`decimals_apart` in significant digits (``:g`` formats)."""
    return _apart(a, b, digits, most, "g")


def _apart(a: float, b: float, start: int, most: int, kind: str) -> int:
    """The fewest digits of format ``kind`` ('f' or 'g') from ``start`` to ``most`` at
    which ``a`` and ``b`` print differently (``start`` when equal or not finite)."""
    if a == b or not (math.isfinite(a) and math.isfinite(b)):
        return start
    d = start
    while d < most and f"{a:.{d}{kind}}" == f"{b:.{d}{kind}}":
        d += 1
    return d


def numbers(values: Iterable | None, digits: int = 3, scale: float = 1.0) -> str:
    """A list of numbers ``[a, b, …]`` (each × ``scale``) to ``digits`` significant digits."""
    if values is None:
        return MISSING
    return "[" + ", ".join(number(None if v is None else v * scale, digits)
                           for v in values) + "]"


ANGLE_DECIMALS = 3
"""Decimals of every angle printed in rad (the report's and the commands' tables): the
README's one unit for angles (radians unless ``--degrees``), to the verdict's digits (its
contact pose and pitch)."""


def angle(x_rad: float | None) -> str:
    """One angle, rad: ``0.262 rad`` (— for None)."""
    return MISSING if x_rad is None else f"{fixed(float(x_rad), ANGLE_DECIMALS)} rad"


def counted(n: int, noun: str) -> str:
    """A count and its noun, the noun's last word plural unless the count is one:
    ``1 warning``, ``2 warnings``, ``0 blocking findings``."""
    return f"{n} {noun}{'' if n == 1 else 's'}"


def load_word(effort_unit: str) -> str:
    """What a joint's load is called for its effort unit: a ``force`` in N (a prismatic
    joint's), else a ``torque``."""
    return "force" if effort_unit == "N" else "torque"


@dataclass(frozen=True)
class JointUnits:
    """The units of each arm joint's value and effort: rad and N·m at a revolute joint,
    m and N at a prismatic one (``prismatic[i]`` for joint ``names[i]``)."""

    names: tuple[str, ...]
    prismatic: tuple[bool, ...]

    @classmethod
    def revolute(cls, names: Sequence[str]) -> JointUnits:
        """Every joint revolute."""
        return cls(tuple(names), (False,) * len(names))

    @property
    def sliding(self) -> tuple[str, ...]:
        """The prismatic joints' names."""
        return tuple(n for n, p in zip(self.names, self.prismatic, strict=True) if p)

    def value(self, i: int) -> str:
        """Joint ``i``'s value unit: ``rad`` or ``m``."""
        return "m" if self.prismatic[i] else "rad"

    def effort(self, i: int) -> str:
        """Joint ``i``'s effort (torque or force) unit: ``N·m`` or ``N``."""
        return "N" if self.prismatic[i] else "N·m"

    @property
    def each_effort(self) -> list[str]:
        """Every joint's effort unit, in order (:meth:`effort`)."""
        return [self.effort(i) for i in range(len(self.names))]

    def effort_of(self, name: str) -> str:
        """The effort unit of the joint called ``name`` (``N·m`` for a name not listed)."""
        return "N" if name in self.sliding else "N·m"

    def mixed(self, revolute: str, prismatic: str) -> str:
        """``revolute`` (a unit of the revolute joints' quantity), ``prismatic`` when every
        joint is prismatic, else ``revolute; prismatic for extend``."""
        if not self.sliding:
            return revolute
        if all(self.prismatic):
            return prismatic
        return f"{revolute}; {prismatic} for {', '.join(self.sliding)}"

    @property
    def values(self) -> str:
        """The unit of a configuration: ``rad``, ``m`` or ``rad; m for extend``."""
        return self.mixed("rad", "m")

    @property
    def values_after(self) -> str:
        """:attr:`values` to follow numbers in a sentence: ``rad``, or ``(rad; m for
        extend)`` in brackets when it names joints."""
        unit = self.values
        return unit if ";" not in unit else f"({unit})"

    @property
    def efforts(self) -> str:
        """The unit of a joint effort vector: ``N·m``, ``N`` or ``N·m; N for extend``."""
        return self.mixed("N·m", "N")


def angles(q_rad: Iterable | None, free: Iterable[int] = (),
           units: JointUnits | None = None) -> str:
    """A configuration: ``(0.000, 0.235, 0.071) rad``; with ``units`` naming prismatic
    joints, their values are in m: ``(0.000, 0.050, 0.071) (rad; m for extend)``. Joints in
    ``free`` (indices) print as ``any`` (the quantity shown does not depend on them); — for
    None."""
    if q_rad is None:
        return MISSING
    skip = set(free)
    parts = ["any" if i in skip else MISSING if v is None else fixed(float(v), ANGLE_DECIMALS)
             for i, v in enumerate(q_rad)]
    return "(" + ", ".join(parts) + ") " + ("rad" if units is None else units.values_after)


_POWERS = str.maketrans({"1": "¹", "2": "²", "3": "³", "4": "⁴", "5": "⁵", "6": "⁶"})


def label(name: str, unit: str | None) -> str:
    """A quantity with its unit, the one way: ``x [m]`` (no brackets without a unit);
    ``m^3/rad^3`` is written ``m³/rad³``."""
    if not unit:
        return name
    unit = re.sub(r"\^([1-6])", lambda m: m.group(1).translate(_POWERS), unit)
    return f"{name} [{unit}]"
