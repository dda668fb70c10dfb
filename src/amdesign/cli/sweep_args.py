"""The planar sweep's variables and ranges as typed on the command line (``--sweep a,b``,
``--ranges lo:hi,lo:hi``; the 3-D envelope's three ranges too), checked: the flags'
parsers, beside the commands."""

from __future__ import annotations

from amdesign.errors import UsageError
from amdesign.fullsystem.planar.sweep import SWEEP_VARIABLES
from amdesign.numbers import parse_number


def parse_variables(text: str) -> tuple[str, str]:
    """Parse ``a,b`` (two distinct names of SWEEP_VARIABLES)."""
    names = tuple(v.strip() for v in text.split(","))
    if len(names) != 2 or names[0] == names[1]:
        raise UsageError(
            f"--sweep '{text}': give two different variables, e.g. theta0,thetadot0"
        )
    for v in names:
        if v not in SWEEP_VARIABLES:
            raise UsageError(
                f"--sweep: unknown variable '{v}'; choose two of {', '.join(SWEEP_VARIABLES)}"
            )
    return names  # type: ignore[return-value]


def parse_ranges(text: str, variables: tuple[str, ...]) -> dict[str, tuple[float, float]]:
    """Parse ``lo:hi,lo:hi,...`` (one range per swept variable, in order; plain decimal
    numbers, as every number option)."""
    parts = text.split(",")
    if len(parts) != len(variables):
        raise UsageError(f"--ranges '{text}': expected {','.join(['lo:hi'] * len(variables))}"
                            f" for {','.join(variables)}")
    out = {}
    for name, part in zip(variables, parts, strict=True):
        try:
            lo, hi = (parse_number(v) for v in part.split(":"))
        except ValueError:
            raise UsageError(f"--ranges: '{part}' for {name} is not lo:hi") from None
        out[name] = (lo, hi)
    return out
