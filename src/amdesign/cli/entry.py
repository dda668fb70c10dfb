"""The console entry point, ``amdesign``: the fast path first, then typer.

:func:`main` turns SIGINT, SIGTERM and SIGHUP into one clean stop (temporary output is
removed; the stop is remembered where its interrupt may be lost, :mod:`amdesign.stop`),
runs a plain ``fk``/``dh``/``ik`` call on the fast path (:mod:`amdesign.cli.fast`) and
every other command line through the typer application
(:func:`amdesign.cli.app.main_typer`), and exits with the code. Nothing here imports
typer before it is needed.

Before numpy loads, the BLAS/OpenMP thread counts default to one
(:data:`amdesign.threads.SINGLE_THREAD_ENV`; a variable the user set is kept): a BLAS
thread pool would only add start-up (numpy's import: ~35 ms wall, ~100 ms CPU on two
cores) and threads that compete with amdesign's own parallel work.
"""

from __future__ import annotations

import atexit
import gc
import os
import signal
import sys
from typing import Any

from amdesign import stop
from amdesign.threads import SINGLE_THREAD_ENV


def console() -> None:
    """The ``amdesign`` console script: :func:`main`, and at exit no final garbage
    collection of what the command built.

    When the interpreter ends it collects every object it still tracks (Pinocchio's
    models, pydantic's classes, the imported modules): ~30 ms of ``amdesign fk``, more
    for the commands that import more. Freezing them (``gc.freeze``, registered first, so
    it runs after every other exit handler) leaves them to the process's end; the output
    is flushed and every exit handler runs as before. Code that calls :func:`main` in a
    longer-lived process (the tests) keeps its collector as it is."""
    atexit.register(gc.freeze)
    main()


def main() -> None:
    """Run the command line ``sys.argv`` and exit with its code.

    Usage errors are one line, ``error: <what is wrong> (see '<command> --help')``, exit
    code 2; library errors one line, exit 1; an interrupt exit 130. A plain call of
    ``fk``, ``dh`` or ``ik`` runs on the fast path, which gives the same output.
    """
    for name, value in SINGLE_THREAD_ENV.items():
        os.environ.setdefault(name, value)
    _stop_cleanly_on(signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
    from amdesign.cli.edge import INTERRUPTED, fail, oserror_message  # lazy: start-up (rich)
    from amdesign.cli.fast import run_fast  # lazy: start-up, after the environment is set

    try:
        code = run_fast(sys.argv[1:])
    except KeyboardInterrupt:
        code = fail(INTERRUPTED, 130, json_output="--json" in sys.argv[1:]).code
    except OSError as err:  # stdout itself failed (a full disk, /dev/full, a closed pipe)
        code = fail(oserror_message(err), 1, json_output=False).code
    if code is None:
        from amdesign.cli.app import main_typer  # lazy: start-up (typer), off the fast path

        code = main_typer()
    _exit(code)


def _exit(code: int) -> None:
    """Exit with ``code``. When stdout cannot take its last bytes (a full disk, a closed
    pipe), it is pointed at /dev/null so that the flush at exit prints no 'Exception
    ignored' lines."""
    try:
        sys.stdout.flush()
    except OSError:
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError):
            pass
    sys.exit(code)


def _stop_cleanly_on(*signums: int) -> None:
    """Make these signals stop the command as Ctrl-C does (``finally`` blocks run)."""

    def handler(signum: int, frame: Any) -> None:
        name = signal.Signals(signum).name
        stop.request(name)  # kept: a finaliser may swallow the interrupt (amdesign.stop)
        raise KeyboardInterrupt(name)

    stop.clear()
    stop.quiet_lost_interrupts()
    for signum in signums:
        signal.signal(signum, handler)
