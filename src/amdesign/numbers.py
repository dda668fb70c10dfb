"""Strict parsing of numbers typed on the command line.

Python's ``float()`` also takes ``1_0``, non-ASCII digits (``"٣"``) and other
spellings; a typo should not become a number. :func:`parse_number` takes only plain
decimal notation: an optional sign, ASCII digits with an optional point, and an
optional exponent (``-0.5``, ``3``, ``.25``, ``1e-3``), spaces around allowed; and
``inf``/``nan`` spelled out, returned as such so that the caller's finiteness check
names the value (a too large exponent, ``1e400``, is infinite too). :func:`parse_integer`
takes an optional sign and ASCII digits only.
"""

from __future__ import annotations

import re

_INTEGER = re.compile(r"[+-]?[0-9]+", re.ASCII)
_NUMBER = re.compile(
    r"[+-]?(?:(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|inf|infinity|nan)",
    re.ASCII | re.IGNORECASE,
)


def parse_number(text: str) -> float:
    """The float that ``text`` spells in plain decimal notation; ValueError otherwise."""
    stripped = text.strip(" \t")
    if not _NUMBER.fullmatch(stripped):
        raise ValueError(f"not a plain decimal number: {text!r}")
    return float(stripped)


def parse_integer(text: str) -> int:
    """The int that ``text`` spells as an optional sign and ASCII digits; ValueError otherwise."""
    stripped = text.strip(" \t")
    if not _INTEGER.fullmatch(stripped):
        raise ValueError(f"not a plain integer: {text!r}")
    return int(stripped)
