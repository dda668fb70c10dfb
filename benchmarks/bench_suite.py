"""Benchmark: the test suite's wall and CPU time, against the plain Pinocchio loop timed in
the same run (issue 24, item 5: the suite under 150 s of wall time on the 2-core machine).

The machine changes speed by up to 1.4x within minutes (README, Development: the same
work took 306 s and 418 s of CPU four minutes apart), so a suite time alone cannot be
compared between runs. This script brackets the suite with a fixed single-threaded
workload and states the suite's times in units of it:

- the loop: the plain Pinocchio FK + Jacobian loop of ``bench_optimize.py``
  (``framesForwardKinematics`` + ``computeFrameJacobian``) over 200,000 configurations of the
  default design, CPU time of this process, best of 3, before and after the suite; its
  after/before ratio is how far the machine's speed moved during the run (a run that moved
  by more than :data:`UNSTEADY` is marked unsteady: its figures mix two speeds);
- the suite: the README's test command (``python -m pytest``) in this environment, or with
  ``--fresh`` the whole of ``.ci/run`` in a fresh clone of HEAD (a new venv, the lock
  installed: what CI runs), as a child process: its wall time, its CPU (user + system of it
  and everything it waited for: the pytest-xdist workers, the commands the tests start,
  the browser; ``RUSAGE_CHILDREN``) and the cores' use (CPU / (wall x cores)); with
  ``--fresh`` also the wall time pytest reports for itself (the install excluded);
- the suite in loops: its wall time (pytest's own with ``--fresh``) and CPU divided by the
  loop's mean (the figures to compare between runs; the CPU includes the install with
  ``--fresh``), and the loop time at which the suite's wall time would be ``--target``
  seconds if it scaled with the loop (a machine whose loop is faster meets the target).

Run: ``PYTHONPATH=src python benchmarks/bench_suite.py [--fresh] [--target 150]
[-- PYTEST ARGS]`` (arguments after ``--`` go to pytest; not with ``--fresh``, which runs
``.ci/run`` as CI does).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_optimize import bare_loop, children_cpu_s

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


def run_suite(fresh: bool, pytest_args: list[str]) -> tuple[float, float, int, str]:
    """(wall s, CPU s, exit code, output) of the suite as a child process: pytest here, or
    ``.ci/run`` in a fresh clone of HEAD (``fresh``; the clone removed after)."""
    where = Path(tempfile.mkdtemp(prefix="bench-suite-")) if fresh else None
    try:
        if where is not None:
            subprocess.run(["git", "clone", "-q", str(ROOT), str(where / "repo")], check=True)
            argv, cwd = [str(where / "repo" / ".ci" / "run")], where / "repo"
        else:
            argv, cwd = [sys.executable, "-m", "pytest", *pytest_args], ROOT
        before = children_cpu_s()
        t0 = time.perf_counter()
        r = subprocess.run(argv, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True, check=False)
        wall = time.perf_counter() - t0
        return wall, children_cpu_s() - before, r.returncode, r.stdout
    finally:
        if where is not None:
            shutil.rmtree(where, ignore_errors=True)


def pytest_summary(output: str) -> tuple[str, float | None]:
    """pytest's last summary line ("1377 passed in 176.57s ...") and its seconds (None:
    no such line)."""
    lines = [ln for ln in output.splitlines() if re.search(r"\b(passed|failed|error)", ln)
             and re.search(r" in [\d.]+s", ln)]
    if not lines:
        return "(no pytest summary line)", None
    return lines[-1].strip("= "), float(re.search(r" in ([\d.]+)s", lines[-1]).group(1))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fresh", action="store_true",
                    help="run .ci/run in a fresh clone of HEAD (venv and lock install)")
    ap.add_argument("--target", type=float, default=150.0,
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
    before = loop_s(Q, robot)
    wall, cpu, code, output = run_suite(args.fresh, args.pytest_args)
    after = loop_s(Q, robot)
    print(f"load average after: {os.getloadavg()}")
    summary, pytest_s = pytest_summary(output)
    moved = max(after / before, before / after)
    loop = 0.5 * (before + after)
    steady = "steady" if moved <= UNSTEADY else f"UNSTEADY (moved by more than {UNSTEADY}x)"
    what = ".ci/run in a fresh clone (install included)" if args.fresh else "python -m pytest"
    print(f"suite: {what}: exit {code}; {summary}")
    print(f"  wall {wall:.1f} s, CPU {cpu:.1f} s, the cores' use {cpu / (wall * cores):.0%}"
          + (f"; pytest's own time {pytest_s:.1f} s" if args.fresh and pytest_s else ""))
    print(f"loop ({LOOP_SAMPLES} configurations, best of 3): {before:.3f} s before, "
          f"{after:.3f} s after ({steady}: x{after / before:.2f})")
    timed = pytest_s if args.fresh and pytest_s else wall
    print(f"suite in loops: wall {timed / loop:.0f} loops, CPU {cpu / loop:.0f} loops"
          + (" (the install included)" if args.fresh else ""))
    print(f"the suite's wall time would be {args.target:g} s on a machine whose loop takes "
          f"{loop * args.target / timed:.3f} s (here {loop:.3f} s: "
          f"{'met' if timed <= args.target else 'missed'} at this speed, "
          f"{timed:.1f} s)")
    if code != 0:
        print(output[-3000:], file=sys.stderr)
        sys.exit(code)


if __name__ == "__main__":
    main()
