"""Strict number options: a typo such as ``--mu 1_0`` is refused, not read as 10.

typer reads a ``float`` or ``int`` option with Python's lenient rules (``1_0`` is 10,
non-ASCII digits are digits). :func:`make_numbers_strict` gives every number parameter
of a command that has no parser of its own the parser of :mod:`amdesign.numbers`
(plain decimal notation for floats, an optional sign and ASCII digits for ints) before
typer builds the command; :func:`amdesign.cli.lazy.load_command` calls it for every
command, so an option added later is strict without anyone remembering to make it so.
"""

from __future__ import annotations

import inspect
import types
import typing
from collections.abc import Callable
from typing import Any

import typer
from typer.models import ParameterInfo

from amdesign.numbers import parse_integer, parse_number


def _number_type(annotation: Any) -> type | None:
    """``float`` or ``int`` when ``annotation`` is one of them or ``X | None``; else None."""
    if annotation in (float, int):
        return annotation
    if typing.get_origin(annotation) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        if len(args) == 1 and args[0] in (float, int):
            return args[0]
    return None


def strict_float(value: Any) -> float:
    """An option's float: a default passes through; typed text must be a plain decimal."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    try:
        return parse_number(str(value))
    except ValueError:
        raise typer.BadParameter(
            f"{value!r} is not a number; use plain decimal notation, e.g. 0.5, 3, -2.5e-3"
        ) from None


def strict_int(value: Any) -> int:
    """An option's int: a default passes through; typed text must be ASCII digits."""
    if isinstance(value, int) and not isinstance(value, bool):
        return value
    try:
        return parse_integer(str(value))
    except ValueError:
        raise typer.BadParameter(
            f"{value!r} is not a whole number; use ASCII digits, e.g. 20000"
        ) from None


def make_numbers_strict(callback: Callable[..., Any]) -> None:
    """Give each ``float``/``int`` parameter of ``callback`` without a parser the strict one.

    The command modules use ``from __future__ import annotations``, so each evaluation of
    an annotation makes a new ``typer.Option``; the evaluated annotations, parsers set,
    replace the strings in the function's ``__annotations__`` so that typer sees these objects.
    """
    target = inspect.unwrap(callback)  # typer reads the signature of the wrapped function
    hints = typing.get_type_hints(target, include_extras=True)
    for name, hint in hints.items():
        if name == "return" or typing.get_origin(hint) is not typing.Annotated:
            continue
        base, *extras = typing.get_args(hint)
        kind = _number_type(base)
        if kind is None:
            continue
        for info in extras:
            if isinstance(info, ParameterInfo) and info.parser is None:
                info.parser = strict_float if kind is float else strict_int
    target.__annotations__ = hints
