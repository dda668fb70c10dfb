"""The typer application and the error edge: library errors -> one line, exit 1.

Every command runs inside :func:`handle_errors`: an :class:`AmdesignError` or an
``OSError`` (a full disk, a closed pipe, a folder that cannot be made) becomes
``error: <message>`` on one line of stderr and exit code 1 (under ``--json`` also an
``{"error": <message>}`` document on stdout); warnings of numpy and the URDF parsers
are not shown (results are checked for finiteness instead). :func:`main` turns
SIGTERM and SIGHUP into the same clean stop as Ctrl-C: temporary output is removed.
"""

from __future__ import annotations

import functools
import json
import logging
import os
import signal
import sys
import warnings
from collections.abc import Callable
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.markup import escape
from typer.exceptions import TyperException

from amdesign.cli.lazy import LazyGroup
from amdesign.cli.progress import set_quiet
from amdesign.errors import AmdesignError, InvalidValue

app = typer.Typer(
    name="amdesign",
    help="Design aerial manipulators: workspace, CoG shift, servo sizing, contact control.",
    add_completion=True,  # typer's --install-completion / --show-completion
    rich_markup_mode=None,  # click's plain help: flags show no "<bool>" metavar, 80 columns
    pretty_exceptions_enable=False,
    cls=LazyGroup,  # commands imported on first use (amdesign.cli.lazy)
)

console = Console()
err_console = Console(stderr=True)


_JSON_ERRORS = {"on": False}
INTERRUPTED = "interrupted; nothing was written"
INTERNAL = "internal error"


def _one_line(message: str) -> str:
    return " ".join(str(message).split()) or "unknown error"


def fail(message: str, code: int = 1, json_output: bool | None = None) -> typer.Exit:
    """Print ``error: message`` on stderr (and, under ``--json``, ``{"error": message}``
    on stdout) and return the Exit to raise."""
    message = _one_line(message)
    if _JSON_ERRORS["on"] if json_output is None else json_output:
        try:
            print_json({"error": message})
        except OSError:
            pass
    err_console.print(f"[bold red]error:[/] {escape(message)}", highlight=False, soft_wrap=True)
    return typer.Exit(code)


_NOTES: list[str] = []


def note_on_success(text: str) -> None:
    """Queue ``note: text`` for stderr once the command has succeeded (an error stays
    the only line on stderr)."""
    _NOTES.append(text)


def _oserror_message(err: OSError) -> str:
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


def handle_errors(func: Callable[..., Any]) -> Callable[..., Any]:
    """Turn AmdesignError, OSError and MemoryError into a one-line exit 1, an interrupt into
    exit 130 and any other exception (a bug) into one ``internal error`` line (the
    traceback with ``AMDESIGN_DEBUG=1``); silence library warnings; print the queued notes
    on stderr after a success."""

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        from amdesign.io import clear_inputs

        clear_inputs()
        _NOTES.clear()
        _JSON_ERRORS["on"] = bool(kwargs.get("json_output", False))
        _quiet_library_logs()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                out = func(*args, **kwargs)
        except AmdesignError as err:
            _NOTES.clear()
            raise fail(message(err)) from None
        except OSError as err:
            raise fail(_oserror_message(err)) from None
        except MemoryError:
            raise fail("out of memory; use fewer samples or points") from None
        except KeyboardInterrupt:  # Ctrl-C, SIGTERM, SIGHUP: temporary output is removed
            raise fail(INTERRUPTED, 130) from None
        except (typer.Exit, typer.Abort, TyperException):  # typer's own: exit, usage errors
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


def _version(value: bool) -> None:
    if value:
        from importlib import metadata

        try:
            version = metadata.version("amdesign")
        except metadata.PackageNotFoundError:
            version = "dev"
        typer.echo(f"amdesign {version}")
        raise typer.Exit(0)


@app.callback(invoke_without_command=True)
def _root(
    ctx: typer.Context,
    quiet: Annotated[bool, typer.Option(
        "--quiet", "-q", help="Nothing on stderr but errors: no progress bar, stage log or "
        "hints.")] = False,
    version: Annotated[bool, typer.Option(
        "--version", help="Print the version and exit.", is_eager=True,
        callback=_version)] = False,
) -> None:
    """amdesign: from one URDF or design file to the answers that decide a build."""
    set_quiet(quiet)
    if ctx.invoked_subcommand is None:  # bare `amdesign`: the help once, as click does
        typer.echo(ctx.get_help(), err=True)
        raise typer.Exit(2)


def main() -> None:
    """The console entry point: :data:`app`, with usage errors on one line.

    Click would print a usage block and a boxed message for a bad option; a user gets
    ``error: <what is wrong> (see '<command> --help')`` on one line, exit code 2.
    """
    _stop_cleanly_on(signal.SIGTERM, signal.SIGHUP)
    try:
        code = app(standalone_mode=False)
        sys.stdout.flush()
    except (typer.Abort, KeyboardInterrupt):
        _exit(fail(INTERRUPTED, 130, json_output="--json" in sys.argv[1:]))
    except TyperException as err:
        ctx = getattr(err, "ctx", None)
        if type(err).__name__ == "NoArgsIsHelpError" and ctx is not None:
            typer.echo(ctx.get_help())
            sys.exit(0)
        hint = f" (see '{ctx.command_path} --help')" if ctx is not None else ""
        _exit(fail(err.format_message() + hint, int(getattr(err, "exit_code", 2)),
                   json_output="--json" in sys.argv[1:]))
    except OSError as err:  # stdout itself failed (a full disk, /dev/full, a closed pipe)
        _exit(fail(_oserror_message(err), 1, json_output=False))
    _exit(typer.Exit(code if isinstance(code, int) else 0))


def _exit(exit_: typer.Exit) -> None:
    """Exit with ``exit_``'s code. When stdout cannot take its last bytes (a full disk, a
    closed pipe), it is pointed at /dev/null so that the flush at exit prints no
    'Exception ignored' lines."""
    try:
        sys.stdout.flush()
    except OSError:
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError):
            pass
    sys.exit(exit_.exit_code)


def _stop_cleanly_on(*signums: int) -> None:
    """Make these signals stop the command as Ctrl-C does (``finally`` blocks run)."""

    def handler(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt(signal.Signals(signum).name)

    for signum in signums:
        signal.signal(signum, handler)
