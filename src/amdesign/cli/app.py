"""The typer application, its entry point and its error edge.

Every command runs inside :func:`handle_errors`, the error edge of
:mod:`amdesign.cli.edge` (library errors -> one line, exit 1) as typer's exit.
The console entry point (:func:`amdesign.cli.entry.main`) calls :func:`main_typer` for
every command line that the kinematics fast path does not take.
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
from typing import Annotated, Any

import typer
from typer.exceptions import TyperException

from amdesign.cli.edge import (  # noqa: F401 (the names every command module imports)
    FLAGS,
    INTERNAL,
    INTERRUPTED,
    Stop,
    console,
    err_console,
    fail,
    guard,
    message,
    note_on_success,
    oserror_message,
    print_json,
)
from amdesign.cli.lazy import LazyGroup, LazyTyper, serve
from amdesign.cli.progress import set_quiet

app = LazyTyper(
    name="amdesign",
    help="Design aerial manipulators: workspace, CoG shift, servo sizing, contact control.",
    add_completion=True,  # typer's --install-completion / --show-completion
    rich_markup_mode=None,  # click's plain help: flags show no "<bool>" metavar, 80 columns
    pretty_exceptions_enable=False,
    cls=LazyGroup,  # commands imported on first use (amdesign.cli.lazy)
)
serve(app)


def handle_errors(func: Callable[..., Any]) -> Callable[..., Any]:
    """:func:`~amdesign.cli.edge.guard` for a typer command: an error is one line and
    typer's exit with its code (1, 130 for an interrupt); typer's own exit and usage
    errors pass."""
    guarded = guard(func, passthrough=(typer.Exit, typer.Abort, TyperException))

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return guarded(*args, **kwargs)
        except Stop as stop:
            raise typer.Exit(stop.code) from None

    return wrapper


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


def main_typer() -> int:
    """Run :data:`app` on ``sys.argv`` (the whole command line, through typer) and
    return the exit code."""
    try:
        code = app(standalone_mode=False)
        sys.stdout.flush()
    except (typer.Abort, KeyboardInterrupt):
        return fail(INTERRUPTED, 130, json_output="--json" in sys.argv[1:]).code
    except TyperException as err:
        ctx = getattr(err, "ctx", None)
        if type(err).__name__ == "NoArgsIsHelpError" and ctx is not None:
            typer.echo(ctx.get_help())
            return 0
        hint = f" (see '{ctx.command_path} --help')" if ctx is not None else ""
        return fail(err.format_message() + hint, int(getattr(err, "exit_code", 2)),
                    json_output="--json" in sys.argv[1:]).code
    except OSError as err:  # stdout itself failed (a full disk, /dev/full, a closed pipe)
        return fail(oserror_message(err), 1, json_output=False).code
    return code if isinstance(code, int) else 0
