"""Benchmark: the test suite's wall and CPU time, against the plain Pinocchio loop timed in
the same run (issue 24, item 5: the suite under 150 s of wall time on the 2-core machine).

The machine changes speed by up to 1.4x within minutes (on 2026-12-21 the same work, a
fresh clone's ``.ci/run``, took 306 s and then 418 s of CPU), so a suite time alone cannot
be compared between runs. This script brackets the suite with three fixed workloads and
the host's steal, and states the suite's time in units of each workload:

- the loop: the plain Pinocchio FK + Jacobian loop of ``bench_optimize.py``
  (``framesForwardKinematics`` + ``computeFrameJacobian``) over 200,000 configurations of the
  default design, CPU time of this process, best of 3, before and after the suite; its
  after/before ratio is how far the machine's speed moved during the run (a run that moved
  by more than :data:`UNSTEADY` is marked unsteady: its figures mix two speeds);
- the loop on every core at once: as many copies of the loop as the machine has cores,
  run together in forked processes, wall time, best of 3, before and after (the suite runs
  on every core; a host that gives fewer shows here, not in one process's CPU time);
- the host's steal during the suite (``/proc/stat``): the share of the cores' time the
  host gave to other guests, the direct measure of a shared machine;
- the report: the default design's ``amdesign report`` as a child process (its whole CPU,
  as ``bench_report.py`` times it), once before and once after the suite: the suite's
  kind of work (reports are about a third of its CPU), and the unit the target is stated
  in. None of the three tracks the suite on a busy host: on 2026-12-21 from 20:12 to
  21:20 the suite slowed 2.3x (142.4 -> 331.9 s), the loop 1.9x and the report 1.3x,
  while the host took about a fifth of the cores' time; the steal line says when that is
  so;
- the suite: the README's test command (``python -m pytest``) in this environment, or with
  ``--fresh`` the whole of ``.ci/run`` in a fresh clone of HEAD (a new venv, the lock
  installed: what CI runs), as a child process: its wall time, its CPU (user + system of it
  and everything it waited for: the pytest-xdist workers, the commands the tests start,
  the browser; ``RUSAGE_CHILDREN``), the cores' use (CPU / (wall x cores)) and the time
  pytest reports for itself (its last line, "N passed in T s": collection included, the
  interpreter's start and with ``--fresh`` the install excluded). ``--fresh`` gives the
  child this environment less ``PYTHONPATH``, ``PYTEST_ADDOPTS`` and ``VIRTUAL_ENV``, so
  it tests the clone with the clone's venv;
- the suite in units: pytest's own time (and the CPU, the install included with
  ``--fresh``) divided by each workload's mean (the figures to compare between runs), and
  the report CPU time at which pytest's time would be ``--target`` seconds if it scaled
  with the report (a machine whose report is faster meets the target). A suite that did
  not pass is not judged against the target.

Run: ``PYTHONPATH=src python benchmarks/bench_suite.py [--fresh] [--target 150]
[-- PYTEST ARGS]`` (arguments after ``--`` go to pytest; not with ``--fresh``, which runs
``.ci/run`` as CI does).
"""

from __future__ import annotations

import argparse
import contextlib
import multiprocessing
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_optimize import bare_loop, children_cpu_s
from bench_report import AMDESIGN, child_env, cpu_of

from amdesign.design import default_design
from amdesign.robot import robot_from_design
from amdesign.sizing.loads import workspace_configs

ROOT = Path(__file__).resolve().parents[1]

LOOP_SAMPLES = 200_000
"""Configurations of the calibration loop (about 0.2 s on the 2-core machine)."""

UNSTEADY = 1.15
"""A run whose loop after the suite differs from the loop before by more than this factor
(either way) is marked unsteady."""


def loop_s(Q, robot, repeat: int = 3) -> float:
    """The plain Pinocchio loop over ``Q``: best CPU time of ``repeat`` runs, s."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.process_time()
        bare_loop(robot, Q)
        best = min(best, time.process_time() - t0)
    return best


def cpu_ticks() -> tuple[int, int] | None:
    """(steal, total) jiffies of every core from ``/proc/stat`` (None where there is none):
    steal is the time the host ran something else while this machine had work."""
    try:
        with open("/proc/stat") as f:
            fields = [int(v) for v in f.readline().split()[1:]]
    except (OSError, ValueError):
        return None
    return (fields[7] if len(fields) > 7 else 0), sum(fields[:8])


def parallel_loop_s(Q, robot, cores: int, repeat: int = 3) -> float:
    """Wall time (s) of ``cores`` copies of the loop over ``Q`` run at once in forked
    processes, best of ``repeat``: what every core gives at once (the suite runs on all of
    them; a host that schedules fewer shows here, not in one process's CPU time)."""
    ctx = multiprocessing.get_context("fork")
    best = float("inf")
    for _ in range(repeat):
        procs = [ctx.Process(target=bare_loop, args=(robot, Q)) for _ in range(cores)]
        t0 = time.perf_counter()
        for p in procs:
            p.start()
        for p in procs:
            p.join()
        best = min(best, time.perf_counter() - t0)
    return best


def report_cpu_s() -> float:
    """CPU time (s) of the default report as a child process (``bench_report.py``'s way:
    the checkout's ``src``, the bytecode cache used), its folder removed after."""
    env = child_env(ROOT / "src")
    work = Path(tempfile.mkdtemp(prefix="bench-suite-report-"))
    try:
        return cpu_of([sys.executable, "-c", AMDESIGN, "-q", "report", "-o",
                       str(work / "report")], env)[0]
    finally:
        shutil.rmtree(work, ignore_errors=True)


def run_suite(fresh: bool, pytest_args: list[str]) -> tuple[float, float, int, str]:
    """(wall s, CPU s, exit code, output) of the suite as a child process: pytest here, or
    ``.ci/run`` in a fresh clone of HEAD (``fresh``; the clone removed after, also when
    this script is stopped: the child's whole process group is stopped first)."""
    where = Path(tempfile.mkdtemp(prefix="bench-suite-")) if fresh else None
    env = dict(os.environ)
    if where is not None:  # the clone's own code and venv, as CI runs them
        for name in ("PYTHONPATH", "PYTEST_ADDOPTS", "VIRTUAL_ENV"):
            env.pop(name, None)
    proc = None
    try:
        if where is not None:
            subprocess.run(["git", "clone", "-q", str(ROOT), str(where / "repo")], check=True)
            argv, cwd = [str(where / "repo" / ".ci" / "run")], where / "repo"
        else:
            argv, cwd = [sys.executable, "-m", "pytest", *pytest_args], ROOT
        before = children_cpu_s()
        t0 = time.perf_counter()
        proc = subprocess.Popen(argv, cwd=cwd, env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True, start_new_session=True)
        output, _ = proc.communicate()
        wall = time.perf_counter() - t0
        return wall, children_cpu_s() - before, proc.returncode, output
    finally:
        if proc is not None and proc.returncode is None:  # stopped: stop the whole run
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        if where is not None:
            shutil.rmtree(where, ignore_errors=True)
            if where.exists():
                print(f"could not remove the clone at {where}", file=sys.stderr)


SUMMARY = re.compile(r"^=*\s*((?:no tests ran|\d+ \w+(?:, \d+ \w+)*) in ([\d.]+)s\b.*?)"
                     r"\s*=*$")
"""pytest's summary line: "1377 passed in 176.57s (0:02:56)", "== 3 failed, 10 passed in
2.01s ==", "no tests ran in 0.01s"."""

ANSI = re.compile(r"\x1b\[[0-9;]*m")


def pytest_summary(output: str) -> tuple[str, float | None]:
    """pytest's summary line (the last one of ``output`` that is one) and its seconds;
    ("(no pytest summary line)", None) when there is none."""
    for line in reversed(ANSI.sub("", output).splitlines()):
        m = SUMMARY.match(line.strip())
        if m:
            return m.group(1), float(m.group(2))
    return "(no pytest summary line)", None


def _positive(text: str) -> float:
    """A positive finite number of seconds (argparse type)."""
    value = float(text)
    if not (value > 0.0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"{text!r} is not a positive number of seconds")
    return value


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fresh", action="store_true",
                    help="run .ci/run in a fresh clone of HEAD (venv and lock install)")
    ap.add_argument("--target", type=_positive, default=150.0,
                    help="the suite's target wall time, s (default 150: issue 24)")
    ap.add_argument("pytest_args", nargs="*", help="after --: arguments for pytest")
    args = ap.parse_args()
    if args.fresh and args.pytest_args:
        ap.error("--fresh runs .ci/run as CI does: no pytest arguments with it")
    robot = robot_from_design(default_design())
    Q = workspace_configs(robot, LOOP_SAMPLES, seed=0)
    bare_loop(robot, Q[:200])  # warm-up
    cores = os.cpu_count() or 1
    print(f"load average before: {os.getloadavg()}; {cores} cores")
    before, report_before = loop_s(Q, robot), report_cpu_s()
    par_before = parallel_loop_s(Q, robot, cores)
    ticks = cpu_ticks()
    wall, cpu, code, output = run_suite(args.fresh, args.pytest_args)
    ticks_after = cpu_ticks()
    after, report_after = loop_s(Q, robot), report_cpu_s()
    par_after = parallel_loop_s(Q, robot, cores)
    print(f"load average after: {os.getloadavg()}")
    summary, pytest_s = pytest_summary(output)
    moved = max(after / before, before / after)
    loop = 0.5 * (before + after)
    report = 0.5 * (report_before + report_after)
    parallel = 0.5 * (par_before + par_after)
    steady = "steady" if moved <= UNSTEADY else f"UNSTEADY (moved by more than {UNSTEADY}x)"
    what = ".ci/run in a fresh clone (install included)" if args.fresh else "python -m pytest"
    print(f"suite: {what}: exit {code}; {summary}")
    print(f"  wall {wall:.1f} s, CPU {cpu:.1f} s, the cores' use {cpu / (wall * cores):.0%}"
          + (f"; pytest's own time {pytest_s:.1f} s" if pytest_s else ""))
    if ticks is not None and ticks_after is not None and ticks_after[1] > ticks[1]:
        stolen = (ticks_after[0] - ticks[0]) / (ticks_after[1] - ticks[1])
        print(f"  the cores' time stolen by the host during the suite: {stolen:.0%}")
    print(f"loop ({LOOP_SAMPLES} configurations, best of 3): {before:.3f} s before, "
          f"{after:.3f} s after ({steady}: x{after / before:.2f})")
    print(f"the loop on {cores} cores at once (wall, best of 3): {par_before:.3f} s before, "
          f"{par_after:.3f} s after (x{par_after / par_before:.2f})")
    print(f"default report (whole process, CPU): {report_before:.2f} s before, "
          f"{report_after:.2f} s after (x{report_after / report_before:.2f})")
    install = " (the install included)" if args.fresh else ""
    for unit, size, digits in (("loops", loop, 0), (f"{cores}-core loops", parallel, 0),
                               ("reports", report, 1)):
        took = f"{pytest_s / size:.{digits}f}" if pytest_s else "unknown"
        print(f"suite in {unit}: pytest's time {took} {unit}, CPU {cpu / size:.{digits}f} "
              f"{unit}{install}")
    if code == 0 and pytest_s:
        print(f"pytest's time would be {args.target:g} s on a machine whose default report "
              f"takes {report * args.target / pytest_s:.2f} s of CPU (here {report:.2f} s: "
              f"{'met' if pytest_s <= args.target else 'missed'} at this speed, "
              f"{pytest_s:.1f} s)")
    else:
        print(f"not judged against {args.target:g} s: the suite did not pass "
              f"(exit {code}) or printed no time")
    if code != 0:
        print(output[-3000:], file=sys.stderr)
        sys.exit(code if code > 0 else 128 - code)  # a signal -N exits 128 + N


def _stop(signum, frame) -> None:
    """SIGTERM ends the script as Ctrl-C does: through run_suite's cleanup."""
    raise SystemExit(128 + signum)


if __name__ == "__main__":
    signal.signal(signal.SIGTERM, _stop)
    main()
