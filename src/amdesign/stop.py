"""A stop asked for by a signal, remembered where its interrupt may be lost.

The entry point turns SIGINT, SIGTERM and SIGHUP into a ``KeyboardInterrupt`` raised
wherever the program happens to be. When that is inside a finaliser or a weak-reference
callback (matplotlib's transforms have them), Python reports the exception as
"ignored" — a traceback on stderr — and the command runs on: a report asked to stop
would be written after all. So the request is also kept here: :func:`check` raises it
again at the points that commit output (:func:`amdesign.io.held_signals`) and between a
command's stages, and the "ignored" report of the lost interrupt is not printed.
"""

from __future__ import annotations

import sys

_REQUESTED: list[str] = []
"""The name of the signal that asked for the stop (empty: none)."""


def clear() -> None:
    """Forget an earlier stop (a new command line in the same process)."""
    _REQUESTED.clear()


def request(name: str) -> None:
    """Remember that the signal ``name`` asked the command to stop."""
    if not _REQUESTED:
        _REQUESTED.append(name)


def check() -> None:
    """Raise ``KeyboardInterrupt`` if a stop was asked for (its interrupt may have been
    lost in a finaliser)."""
    if _REQUESTED:
        raise KeyboardInterrupt(_REQUESTED[0])


def quiet_lost_interrupts() -> None:
    """Install a ``sys.unraisablehook`` that drops the report of an interrupt a finaliser
    swallowed after a stop was asked for (the stop itself is kept: :func:`check`); any
    other unraisable exception goes to the hook that was there."""
    previous = sys.unraisablehook
    if getattr(previous, "_amdesign_stop", False):
        return  # installed already (main() called again in this process)

    def hook(unraisable) -> None:
        if _REQUESTED and isinstance(unraisable.exc_value, KeyboardInterrupt):
            return
        previous(unraisable)

    hook._amdesign_stop = True  # type: ignore[attr-defined]
    sys.unraisablehook = hook
