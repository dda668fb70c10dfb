"""The fast path of `amdesign fk`, `dh` and `ik`: the same command, without typer.

These are the commands a user runs in a loop or from a script, where start-up is what
they feel. typer 0.29 coerces every option through a pydantic ``TypeAdapter``, which
costs its import, pydantic's plugin discovery (``importlib.metadata``) and one adapter
per option: ~60 ms of the ~0.3 s that ``amdesign fk`` takes, beside Pinocchio's import.

A *plain call* — the command name first, then only that command's options (:data:`SPEC`),
each as ``--name value``, ``--name=value`` or a flag, the required one given, a number
option spelt as typer's strict parser reads it — is recognised here and runs the same
body (:mod:`amdesign.cli.kinematics_out`) inside the same error edge
(:func:`amdesign.cli.edge.guard`), so its output, errors and exit code are typer's. This
is a recogniser, not a second argument parser: it never reports a usage error. Anything
else (``--help``, a root option such as ``-q``, an unknown, misspelt or value-less option,
an empty path, a number typer would refuse) returns None, and typer takes the whole
command line. Tests hold :data:`SPEC` equal to the typer commands' options and the two
paths' output equal over successes, library errors and usage errors.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from amdesign.numbers import parse_integer

_COMMON = {"--design": ("design", "path"), "--lengths": ("lengths", "str"),
           "--urdf": ("urdf", "path"), "--ee-frame": ("ee_frame", "str"),
           "--json": ("json_output", "flag")}

SPEC: dict[str, dict[str, tuple[str, str]]] = {
    "dh": dict(_COMMON),
    "fk": {"--config": ("config", "str"), "--degrees": ("degrees", "flag"), **_COMMON},
    "ik": {"--target": ("target", "str"), "--method": ("method", "str"),
           "--seed": ("seed", "int"), **_COMMON},
}
"""Command -> option -> (parameter of the body, kind: str, path, int or flag)."""

_REQUIRED = {"dh": (), "fk": ("config",), "ik": ("target",)}
_DEFAULTS = {"dh": {}, "fk": {"degrees": False}, "ik": {"method": "auto", "seed": 0}}


def _value(kind: str, text: str) -> Any:
    """The parameter typer would pass for ``text``; ValueError when typer must decide."""
    if kind == "path":
        if not text:
            raise ValueError("an empty path")
        return Path(text)
    if kind == "int":
        return parse_integer(text)
    return text


def recognise(argv: list[str]) -> tuple[str, dict[str, Any]] | None:
    """``(command, keyword arguments of its body)`` when ``argv`` is a plain call of
    ``fk``, ``dh`` or ``ik``; None otherwise."""
    if not argv or argv[0] not in SPEC:
        return None
    command, spec = argv[0], SPEC[argv[0]]
    kwargs: dict[str, Any] = {name: None for name, _ in spec.values()}
    kwargs.update(json_output=False, **_DEFAULTS[command])
    tokens = iter(argv[1:])
    for token in tokens:
        flag, eq, inline = token.partition("=")
        if flag not in spec:
            return None
        name, kind = spec[flag]
        if kind == "flag":
            if eq:
                return None
            kwargs[name] = True
            continue
        text = inline if eq else next(tokens, None)
        if text is None:
            return None
        try:
            kwargs[name] = _value(kind, text)
        except ValueError:
            return None
    if any(kwargs[name] is None for name in _REQUIRED[command]):
        return None
    return command, kwargs


def run_fast(argv: list[str]) -> int | None:
    """Run ``argv`` on the fast path and return the exit code; None when it is not a
    plain call (:func:`recognise`) and typer must take it."""
    found = recognise(argv)
    if found is None:
        return None
    command, kwargs = found
    from amdesign.cli import kinematics_out  # lazy: start-up (Pinocchio), on the fast path only
    from amdesign.cli.edge import Stop, guard  # lazy: start-up (rich), on the fast path only
    from amdesign.cli.progress import set_quiet  # lazy: start-up (rich), on the fast path only

    body = {"dh": kinematics_out.dh_output, "fk": kinematics_out.fk_output,
            "ik": kinematics_out.ik_output}[command]
    set_quiet(False)
    try:
        guard(body)(**kwargs)
    except Stop as stop:
        return stop.code
    sys.stdout.flush()
    return 0
