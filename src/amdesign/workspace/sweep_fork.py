"""The sweep's blocks in forked worker processes (Linux), merged in sample order.

A thread pool (:func:`~amdesign.workspace.sweep.run_sweep`) shares one interpreter lock:
every numpy call of a block releases and retakes it, and on two cores the handovers
cost ~15 % more CPU than one thread does alone (measured at 10⁷ samples: 0.80 s of CPU
against 0.66 s; two single-threaded processes each keep the single thread's cost). So a
long sweep forks ``workers - 1`` children: block ``j`` is computed by worker
``j mod workers`` (worker 0 is this process), each child sends its
:class:`~amdesign.workspace.sweep_block.BlockResult` objects down a pipe as it goes
(pickled; a few kB each), and this process merges every block in sample order, as the
threads' results are merged. A child's own blocks set its thresholds (the rows a block
returns as possible extremes), which changes how many rows come back, never what is
kept: the result is the same as the serial sweep's, bit for bit (a test holds it).

A child only computes blocks (numpy: no Pinocchio, no file, no output) and leaves by
``os._exit``; its voxel and pixel cells come back at its end. Fork is used only where
it is the platform's safe default (Linux) and when the sweep is long enough to pay for
it (:data:`MIN_BLOCKS_PER_WORKER`).
"""

from __future__ import annotations

import gc
import os
import pickle
import signal
import sys

from amdesign.errors import AmdesignError
from amdesign.workspace.sweep_block import SweepSpec, release_buffers, run_block

_STOP_SIGNALS = {signal.SIGINT, signal.SIGTERM, signal.SIGHUP}
"""Held while a child is forked and while the children are reaped (an interrupt then
arrives after, and every child is still killed and waited for)."""

MIN_BLOCKS_PER_WORKER = 8
"""Blocks each worker must get for the sweep to fork (a fork and its pipe cost ~10-20 ms,
about four blocks of a 3-joint arm)."""


def fork_available() -> bool:
    """Whether this platform forks safely by default (Linux; macOS and Windows do not)."""
    return sys.platform.startswith("linux") and hasattr(os, "fork")


def _child(spec: SweepSpec, samples: int, block: int, starts: range, fd: int,
           tracker) -> None:
    """Compute ``starts``' blocks and send them down ``fd``; never returns. An exception
    is sent as an ``error`` message (its type and text) before the child leaves."""
    code = 0
    out = os.fdopen(fd, "wb")
    try:
        if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            signal.signal(signal.SIGINT, signal.SIG_DFL)  # the parent reports an interrupt
        gc.disable()  # a collection would write to (and so copy) every shared object page
        release_buffers()  # this process's own buffers and cells, not the parent's copy
        n_filled = len(spec.filled)
        for s in starts:
            b = run_block(spec, s, min(block, samples - s), *tracker.thresholds())
            tracker.track(b)
            pickle.dump(("block", b), out, protocol=pickle.HIGHEST_PROTOCOL)
        pickle.dump(("filled", spec.filled[n_filled:]), out,
                    protocol=pickle.HIGHEST_PROTOCOL)
        out.flush()
    except BaseException as exc:  # noqa: BLE001 - reported to the parent, which raises
        code = 1
        try:
            pickle.dump(("error", (type(exc).__name__, str(exc))), out)
            out.flush()
        except BaseException:  # noqa: BLE001 - the pipe is gone: the parent sees EOF
            pass
    finally:
        os._exit(code)


class WorkerError(RuntimeError):
    """An exception in a sweep worker process (a bug, or MemoryError): raised in the
    parent with the worker's type and message, so that the command's error edge reports
    it as it reports its own (an internal error, or out of memory)."""


def _receive(reader, kind: str):
    """The next message of a child (``kind`` expected)."""
    try:
        tag, value = pickle.load(reader)
    except EOFError:
        raise AmdesignError("a workspace sweep worker process ended before its last block "
                            "(killed, or out of memory?)") from None
    if tag == "error":
        name, text = value
        if name in ("MemoryError", "KeyboardInterrupt"):  # out of memory, interrupted
            raise {"MemoryError": MemoryError, "KeyboardInterrupt": KeyboardInterrupt}[name](text)
        raise WorkerError(f"a workspace sweep worker process failed: {name}: {text}")
    if tag != kind:
        raise AmdesignError(f"a workspace sweep worker sent '{tag}', expected '{kind}'")
    return value


def run_forked(spec: SweepSpec, samples: int, block: int, workers: int, merger,
               make_tracker) -> None:
    """Run every block of ``samples`` on ``workers`` processes (this one and forked
    children) and ``merger.add`` them in sample order; the children's filled cells are
    appended to ``spec.filled``. ``make_tracker()`` gives a child its own threshold
    tracker (a fresh merger: ``thresholds()`` and ``track(block)``)."""
    starts = range(0, samples, block)
    # the first block before the fork: its extremes give every child finite thresholds
    # (a block with none returns and sorts whole rows: ~11 ms of CPU each)
    first = run_block(spec, 0, min(block, samples), *merger.thresholds())
    merger.add(first)
    children: list[tuple[int, object]] = []
    try:
        for w in range(1, workers):
            r, fd = os.pipe()
            tracker = make_tracker()
            tracker.track(first)
            # no interrupt between the fork and the bookkeeping: every child is reaped
            held = signal.pthread_sigmask(signal.SIG_BLOCK, _STOP_SIGNALS)
            try:
                pid = os.fork()
                if pid == 0:  # the child
                    signal.pthread_sigmask(signal.SIG_SETMASK, held)
                    os.close(r)
                    for _, reader in children:
                        reader.close()
                    _child(spec, samples, block, starts[w::workers], fd, tracker)
                os.close(fd)
                children.append((pid, os.fdopen(r, "rb")))
            finally:
                signal.pthread_sigmask(signal.SIG_SETMASK, held)
        for j, s in enumerate(starts):
            w = j % workers
            if j == 0:
                continue  # merged above
            if w == 0:
                merger.add(run_block(spec, s, min(block, samples - s),
                                     *merger.thresholds()))
            else:
                merger.add(_receive(children[w - 1][1], "block"))
        release_buffers()
        for _, reader in children:
            spec.filled.extend(_receive(reader, "filled"))
    finally:
        for pid, reader in children:  # every child killed before any wait
            reader.close()
            try:
                os.kill(pid, signal.SIGKILL)  # a no-op for a child that has finished
            except ProcessLookupError:
                pass
        held = signal.pthread_sigmask(signal.SIG_BLOCK, _STOP_SIGNALS)
        try:
            for pid, _ in children:
                os.waitpid(pid, 0)
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, held)
