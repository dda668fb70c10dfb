"""One progress display for long commands: a bar on a terminal, a stage log otherwise.

On a terminal (stderr is a TTY) a transient rich bar is drawn on stderr; for a command whose
stages have weights (their measured seconds, :func:`progress`'s ``weights``) the bar
advances by weight and shows the time left, counted down within a stage and scaled by how
fast the finished stages went (:class:`TimeLeft`), instead of rich's estimate, which jumps
from stage to stage and reads "-:--:--" until it has seen several. Off a terminal
(a pipe, a CI log) each stage is one line on stderr as it completes (``amdesign: report
[2/6] workspace 1.2 s``) and a counted or fractional task logs every tenth, so a piped
run shows what it is doing. A long task (projected over :data:`ESTIMATE_AFTER_S`) states
its expected time once its rate is known (after a second of work), and every later line
says how long is left; the bar shows the time left. Under ``--json`` or ``--quiet``
nothing is printed at all (the JSON document is the only output). Commands get a
:class:`Progress` whose methods are safe to call either way, so no command branches on
what is shown.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager

from rich.console import Console
from rich.markup import escape

from amdesign import stop
from amdesign.cli.edge import PlainConsole

_STATE = {"quiet": False}


def set_quiet(quiet: bool) -> None:
    """``amdesign --quiet``: no progress, stage log, notes or hints on stderr."""
    _STATE["quiet"] = bool(quiet)


def quiet() -> bool:
    """Whether ``--quiet`` was given (the root callback sets it on every invocation)."""
    return _STATE["quiet"]


ESTIMATE_AFTER_S = 10.0
"""A task projected to take longer than this (s) states its expected time."""


def duration(seconds: float) -> str:
    """``seconds`` in words: ``45 s``, ``12 min``, ``9.1 h``, ``3.2 days``."""
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    if seconds < 2 * 86400:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.1f} days"


class _Estimate:
    """The expected total time of a task from its first second of work: stated once.

    The rate is measured from the first report of progress on, not from the start: what
    comes before it (a worker pool starting, the first point's set-up) is paid once, and
    extrapolating it over the task said 38 s for a 3-D sweep that took 6 s."""

    def __init__(self) -> None:
        self.started = time.perf_counter()
        self.stated = False
        self._first: tuple[float, float] | None = None  # (time, fraction) of that report

    def left(self, fraction: float) -> float | None:
        """Seconds left at ``fraction`` done (None before a second of work past the first
        report)."""
        now = time.perf_counter()
        if fraction <= 0.0:
            return None
        if self._first is None:
            self._first = (now, fraction)
            return None
        t0, f0 = self._first
        if fraction <= f0 or now - t0 < 1.0:
            return None
        return (now - t0) * (1.0 - fraction) / (fraction - f0)

    def statement(self, fraction: float) -> str | None:
        """``expected about …`` once, when the projected total is long; else None."""
        left = self.left(fraction)
        if self.stated or left is None:
            return None
        self.stated = True
        total = time.perf_counter() - self.started + left
        if total < ESTIMATE_AFTER_S:
            return None
        return f"expected to take about {duration(total)} ({duration(left)} left)"


class Progress:
    """What a command reports while it works; the calls do nothing when nothing is shown.
    ``weights``: each stage's expected seconds (a stage not named weighs 1)."""

    def __init__(self, bar=None, task=None, weights: dict[str, float] | None = None) -> None:
        self._bar, self._task = bar, task
        self._stages = 0
        self._estimate = _Estimate()
        self._stage_name = ""
        self._weights = weights
        self._done = 0.0
        self._current: str | None = None

    def part(self, fraction: float) -> None:
        """The current stage is ``fraction`` (0 to 1) done: the bar moves within it, and a
        long stage states its expected time once (a line above the bar)."""
        if self._bar is None:
            return
        if self._weights is not None and self._current is not None:
            at = self._done + fraction * self._weights.get(self._current, 1.0)
        else:
            at = max(0, self._stages - 1) + fraction
        self._bar.update(self._task, completed=at)
        text = self._estimate.statement(fraction)
        if text is not None:
            self._bar.console.print(escape(f"{self._stage_name}: {text}"), highlight=False)

    def stage(self, name: str) -> None:
        """A new stage begins: the previous one is complete (stage counting). A stop asked
        for whose interrupt was lost stops the command here (:mod:`amdesign.stop`)."""
        stop.check()
        if self._bar is None:
            return
        self._stage_name, self._estimate = name, _Estimate()
        if self._weights is not None:
            if self._current is not None:
                self._done += self._weights.get(self._current, 1.0)
            self._current = name
            self._bar.update(self._task, completed=self._done, description=escape(name),
                             stage_started=self._bar.get_time())
            return
        self._bar.update(self._task, completed=self._stages)
        self._stages += 1
        self._bar.update(self._task, description=escape(name))

    def done(self, completed: float, total: float | None = None) -> None:
        """``completed`` of ``total`` units are done (count or fraction progress); a long
        task states its expected time once (a line above the bar)."""
        if self._bar is not None:
            self._bar.update(self._task, completed=completed,
                             **({} if total is None else {"total": total}))
            whole = next((t.total for t in self._bar.tasks if t.id == self._task), None)
            text = self._estimate.statement(completed / whole) if whole else None
            if text is not None:
                self._bar.console.print(escape(text), highlight=False)


class StageLog(Progress):
    """The off-terminal display: one line per stage as it completes (with its time), and
    every tenth of a count. A stage that fails logs nothing: the error is the line."""

    def __init__(self, description: str, total: float, counts: bool) -> None:
        super().__init__()
        self._description, self._total, self._counts = description, total, counts
        self._tenth = 0
        self._started = self._stage_started = time.perf_counter()
        self._current: str | None = None

    def _line(self, text: str) -> None:
        try:
            sys.stderr.write(f"amdesign: {self._description} {text}\n")
            sys.stderr.flush()
        except (OSError, ValueError):  # a closed stderr must not stop the work
            pass

    def _end_stage(self) -> None:
        if self._current is not None:
            now = time.perf_counter()
            self._line(f"[{self._stages}/{int(self._total)}] {self._current} "
                       f"{now - self._stage_started:.1f} s")
            self._stage_started = now

    def stage(self, name: str) -> None:
        stop.check()  # as Progress.stage
        self._end_stage()
        self._stages += 1
        self._current = name
        self._estimate, self._part_tenth = _Estimate(), 0

    def part(self, fraction: float) -> None:
        """The current stage's expected time once, then every tenth with the time left."""
        text = self._estimate.statement(fraction)
        if text is not None:
            self._line(f"[{self._stages}/{int(self._total)}] {self._current}: {text}")
        tenth = int(10 * fraction)
        if tenth > self._part_tenth and fraction < 1.0:
            self._part_tenth = tenth
            left = self._estimate.left(fraction)
            self._line(f"[{self._stages}/{int(self._total)}] {self._current} "
                       f"{100 * fraction:.0f} %" + ("" if left is None else
                                                    f", about {duration(left)} left"))

    def done(self, completed: float, total: float | None = None) -> None:
        total = self._total if total is None else total
        if not total:
            return
        text = self._estimate.statement(completed / total)
        if text is not None:
            self._line(text)
        tenth = int(10 * completed / total)
        if tenth <= self._tenth or completed >= total:
            return
        self._tenth = tenth
        left = self._estimate.left(completed / total)
        tail = "" if left is None else f", about {duration(left)} left"
        if self._counts:
            self._line(f"{int(completed)}/{int(total)}{tail}")
        else:
            self._line(f"{100 * completed / total:.0f} %{tail}")

    def finish(self) -> None:
        """The work is done: the last stage's line and the total time."""
        self._end_stage()
        self._line(f"done in {time.perf_counter() - self._started:.1f} s")


def _clock(seconds: float) -> str:
    s = int(round(max(0.0, seconds)))
    return f"{s // 60}:{s % 60:02d}"


def time_left(total: float, done: float, elapsed: float, in_stage: float) -> float:
    """Seconds left of work weighing ``total`` (expected seconds), ``done`` of it in
    finished stages, ``elapsed`` seconds so far of which ``in_stage`` in the current one:
    the weights left, scaled by how long the finished stages took against their weights
    (1 before any finished), less the time already spent in the current stage."""
    scale = (elapsed - in_stage) / done if done > 0 and elapsed > in_stage else 1.0
    return max(0.0, (total - done) * scale - in_stage)


def _time_left_column():
    from rich.progress import ProgressColumn
    from rich.text import Text

    class TimeLeft(ProgressColumn):
        """The time left of a weighted stage task (:func:`time_left`)."""

        def render(self, task) -> Text:
            if task.finished or task.elapsed is None:
                return Text("0:00 left", style="progress.remaining")
            started = task.fields.get("stage_started", task.start_time)
            now = task.get_time()
            left = time_left(task.total or 0.0, task.completed, task.elapsed, now - started)
            return Text(f"{_clock(left)} left", style="progress.remaining")

    return TimeLeft()


def shown(json_output: bool) -> bool:
    """Progress bars only on a terminal and never under --json or --quiet."""
    return (not json_output) and (not quiet()) and sys.stderr.isatty()


@contextmanager
def progress(json_output: bool, description: str, total: float,
             console: Console | None = None, counts: bool = False,
             weights: dict[str, float] | None = None) -> Iterator[Progress]:
    """A progress display for one command: ``total`` stages, items (``counts``: shows
    n/N) or 1.0 for a fraction; ``weights``: the stages' expected seconds (the bar then
    advances by them and shows the time left). The bar is transient: it disappears when
    the work is done; the stage log ends with a ``done in … s`` line."""
    if json_output or quiet():
        yield Progress()
        return
    if not sys.stderr.isatty():
        log = StageLog(description, total, counts)
        yield log
        log.finish()
        return
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )
    from rich.progress import Progress as Bar

    columns = (["[progress.description]{task.description}", BarColumn(),
                MofNCompleteColumn(), TimeElapsedColumn(), TimeRemainingColumn()]
               if counts else [])  # rich's default columns end in the time remaining
    if weights is not None:
        columns = ["[progress.description]{task.description}", BarColumn(),
                   TimeElapsedColumn(), _time_left_column()]
        total = float(sum(weights.values()))
    with Bar(*columns, console=console or PlainConsole(stderr=True), transient=True) as bar:
        yield Progress(bar, bar.add_task(escape(description), total=total), weights)
