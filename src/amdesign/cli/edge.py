"""The error edge of every command, without typer: library errors -> one line, exit 1.

A command body runs inside :func:`guard`: an :class:`AmdesignError` or an ``OSError`` (a
full disk, a closed pipe, a folder that cannot be made) becomes ``error: <message>`` on
one line of stderr and a :class:`Stop` with exit code 1 (under ``--json`` also an
``{"error": <message>}`` document on stdout); warnings of numpy and the URDF parsers are
not shown (results are checked for finiteness instead). The typer application
(:mod:`amdesign.cli.app`) turns a :class:`Stop` into typer's exit; the kinematics fast
path (:mod:`amdesign.cli.fast`) into the process's exit code. Nothing here imports typer,
so that the fast path does not.
"""

from __future__ import annotations

import functools
import json
import logging
import os
import re
import sys
import warnings
from collections.abc import Callable
from typing import Any

from rich.console import Console
from rich.markup import escape

from amdesign.errors import AmdesignError, InvalidValue, UsageError
from amdesign.io import clear_inputs

_TRAILING = re.compile(r"[ \t]+(?=\n|$)")


class PlainConsole(Console):
    """rich's Console without the spaces it pads lines with (a table pads every cell to
    its column's width, a wrapped line to the console's): off a terminal (a pipe, a file,
    a CI log) each line ends where its text does."""

    def _render_buffer(self, buffer) -> str:
        text = super()._render_buffer(buffer)
        return text if self.is_terminal else _TRAILING.sub("", text)


console = PlainConsole(emoji=False)  # a name such as "a:rocket:" is printed as written
err_console = PlainConsole(stderr=True, emoji=False)

_JSON_ERRORS = {"on": False}
INTERRUPTED = "interrupted; nothing was written"
INTERNAL = "internal error"


class Stop(Exception):
    """The command stops with exit code ``code``; its one line is printed already."""

    def __init__(self, code: int) -> None:
        super().__init__(code)
        self.code = code


def _one_line(message: str) -> str:
    return " ".join(str(message).split()) or "unknown error"


def fail(message: str, code: int = 1, json_output: bool | None = None) -> Stop:
    """Print ``error: message`` on stderr (and, under ``--json``, ``{"error": message}``
    on stdout) and return the :class:`Stop` to raise."""
    message = _one_line(message)
    if _JSON_ERRORS["on"] if json_output is None else json_output:
        try:
            print_json({"error": message})
        except OSError:
            pass
    err_console.print(f"[bold red]error:[/] {escape(message)}", highlight=False, soft_wrap=True)
    return Stop(code)


_NOTES: list[str] = []


def note_on_success(text: str) -> None:
    """Queue ``note: text`` for stderr once the command has succeeded (an error stays
    the only line on stderr)."""
    _NOTES.append(text)


def oserror_message(err: OSError) -> str:
    """The one line for an ``OSError`` of reading an input or writing an output."""
    if err.filename:
        return f"cannot read or write '{err.filename}': {err.strerror or err}"
    return f"cannot write the output: {err.strerror or err}"


FLAGS = {
    "seed": "--seed",
    "duration_s": "--duration",
    "desired_force_N": "--force",
    "max_force_N": "--max-force",
    "friction_coefficient": "--mu",
    "noise_N": "--noise",
    "grid": "--grid",
    "points": "--points",
    "samples": "--samples",
    "clearance_m": "--clearance",
    "cog_limit_m": "--cog-limit",
    "height_band_m": "--height-band",
    "normal_force_N": "--force",
    "force_N": "--force",
    "controller": "--controller",
    "ik_method": "--method",
    "workers": "--workers",
    "model": "--model",
    "hover_s": "--hover",
    "press_s": "--press",
    "hold_s": "--hold",
    "retract_s": "--retract",
    "x0": "--x0",
    "xdot0": "--xdot0",
    "theta0": "--theta0",
    "thetadot0": "--thetadot0",
    "wall_normal": "--wall-normal",
}
"""The flag that sets each library quantity (:class:`~amdesign.errors.InvalidValue`)."""


def message(err: AmdesignError) -> str:
    """The one line a user sees: an out-of-range quantity is named by its flag."""
    if isinstance(err, InvalidValue) and err.quantity in FLAGS:
        return err.named(FLAGS[err.quantity])
    return str(err)


def usage_check(check: Callable[[Any], Any], value: Any) -> None:
    """``check(value)`` (a library check of a choice, e.g. a model's name), its
    InvalidValue a usage error: a value that is not one of an option's choices is a
    malformed command line (exit 2), named by its flag."""
    try:
        check(value)
    except InvalidValue as err:
        raise UsageError(message(err)) from None


def guard(func: Callable[..., Any],
          passthrough: tuple[type[BaseException], ...] = ()) -> Callable[..., Any]:
    """``func`` with the error edge: AmdesignError, OSError and MemoryError become a
    one-line :class:`Stop` with code 1 (a UsageError, a malformed option value, code 2),
    an interrupt code 130, and any other exception (a
    bug) one ``internal error`` line (the traceback with ``AMDESIGN_DEBUG=1``); library
    warnings are silenced; the queued notes go to stderr after a success. A
    :class:`Stop` raised by ``func`` and the ``passthrough`` exceptions (typer's own exit
    and usage errors) pass unchanged."""

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        clear_inputs()
        _NOTES.clear()
        _JSON_ERRORS["on"] = bool(kwargs.get("json_output", False))
        _quiet_library_logs()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                out = func(*args, **kwargs)
        except UsageError as err:  # a malformed command line: exit 2, as typer's usage errors
            _NOTES.clear()
            raise fail(message(err), 2) from None
        except AmdesignError as err:
            _NOTES.clear()
            raise fail(message(err)) from None
        except OSError as err:
            raise fail(oserror_message(err)) from None
        except MemoryError:
            raise fail("out of memory; use fewer samples or points") from None
        except KeyboardInterrupt:  # Ctrl-C, SIGTERM, SIGHUP: temporary output is removed
            raise fail(INTERRUPTED, 130) from None
        except (Stop, *passthrough):
            raise
        except Exception as err:  # a bug: one line for the user, the traceback on request
            if os.environ.get("AMDESIGN_DEBUG"):
                raise
            raise fail(f"{INTERNAL} ({type(err).__name__}: {err}); run again with "
                       "AMDESIGN_DEBUG=1 for the traceback and please report it") from None
        for text in _NOTES:
            err_console.print(f"note: {escape(text)}", highlight=False, soft_wrap=True)
        _NOTES.clear()
        return out

    return wrapper


def _quiet_library_logs() -> None:
    """yourdfpy and trimesh log warnings through ``logging``; a user sees our one line."""
    root = logging.getLogger()
    if not any(isinstance(h, logging.NullHandler) for h in root.handlers):
        root.addHandler(logging.NullHandler())  # no "last resort" printing to stderr


def print_json(doc: Any) -> None:
    """Write exactly one JSON document to stdout (NaN/inf are not allowed)."""
    sys.stdout.write(json.dumps(doc, allow_nan=False, indent=2) + "\n")
    sys.stdout.flush()
