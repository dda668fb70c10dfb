"""Benchmark: the default report's whole-process CPU time against its analyses run as
separate commands (issue 27, item 6).

The reference is what a user who wanted the same analyses without the report would run,
one process each: ``workspace``, ``size``, ``statics``, ``simulate --model paper`` for the
paper's cases A (θ0 = 0.1 rad, the default) and B (``--theta0 0.04``), and ``simulate
--model 3d``, all on the default design. By default they print their tables only (the
analyses alone, the strict reference); ``--with-figures`` adds a second reference, the same
commands with ``-o DIR`` (their figures and data written, as the report writes its own).

CPU time is user + system of each child process and everything it waited for (the
workspace sweep's forked workers included): the difference of
``resource.getrusage(RUSAGE_CHILDREN)`` around each child. Every round runs the report,
then the commands; the printed figures are the medians over ``--repeat`` rounds (default
3), with the ratio report / sum of the commands (target: <= 1), and each round's own ratio
(the report against the commands of its round: the machine's speed can change by half
between rounds minutes apart). The load average is printed before and after, the machine
may be shared.

``--with-envelope`` adds a wider reference: those commands plus what else the report runs
(the feasibility map, ``simulate --sweep theta0,thetadot0``, and the 3-D envelope with the
gentlest approach, ``simulate --model 3d --sweep xdot0,theta0,thetadot0 --approach``).

Run: ``PYTHONPATH=src python benchmarks/bench_report.py [--repeat 3] [--with-figures]
[--with-envelope]``.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

AMDESIGN = ("import sys; from amdesign.cli import console; sys.argv[0] = 'amdesign'; "
            "console()")  # the console script (pyproject: amdesign = "amdesign.cli:console")

COMMANDS: dict[str, list[str]] = {
    "workspace": ["workspace"],
    "size": ["size"],
    "statics": ["statics"],
    "simulate case A": ["simulate", "--model", "paper"],
    "simulate case B": ["simulate", "--model", "paper", "--theta0", "0.04"],
    "simulate --model 3d": ["simulate", "--model", "3d"],
}
"""The report's analyses as separate commands (amdesign arguments after ``-q``)."""

MORE_COMMANDS: dict[str, list[str]] = {
    "simulate --sweep (feasibility map)": ["simulate", "--model", "paper", "--sweep",
                                           "theta0,thetadot0"],
    "simulate --model 3d --sweep --approach": ["simulate", "--model", "3d", "--sweep",
                                               "xdot0,theta0,thetadot0", "--approach"],
}
"""What else the default report runs (``--with-envelope``): the feasibility map and the 3-D
touch-down envelope with the gentlest approach, which the issue's reference leaves out."""


def cpu_of(argv: list[str], env: dict) -> tuple[float, float]:
    """(CPU s, wall s) of one child process and the processes it waited for."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    r = subprocess.run(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                       text=True, check=False)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode not in (0, 1):  # 1: a FAIL finding under --strict is not asked for
        raise SystemExit(f"{' '.join(argv[3:])}: exit {r.returncode}: "
                         f"{r.stderr.strip().splitlines()[-1:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, wall


def child_env(src: Path) -> dict:
    """The commands' environment: this one with ``src`` (a checkout's source folder) on
    ``PYTHONPATH`` and the bytecode cache on (the children write and read it, as an
    installed package has it)."""
    env = dict(os.environ, PYTHONPATH=str(src.resolve()))
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--with-figures", action="store_true",
                    help="also time the commands with -o DIR (figures and data written)")
    ap.add_argument("--with-envelope", action="store_true",
                    help="also time the report's other analyses as commands (the feasibility "
                         "map, the 3-D envelope and approach): a second, wider reference")
    ap.add_argument("--src", type=Path, default=ROOT / "src", help="the checkout to time")
    args = ap.parse_args()
    env = child_env(args.src)
    py = [sys.executable, "-c", AMDESIGN, "-q"]
    work = Path(tempfile.mkdtemp(prefix="bench_report_"))
    print(f"load average before: {os.getloadavg()}")
    try:
        cpu_of(py + ["dh"], env)  # warm-up: bytecode cache written
        rows: dict[str, list[float]] = {}
        walls: dict[str, list[float]] = {}

        def timed(key: str, argv: list[str]) -> None:
            cpu, wall = cpu_of(argv, env)
            rows.setdefault(key, []).append(cpu)
            walls.setdefault(key, []).append(wall)

        for i in range(args.repeat):
            out = work / f"report{i}"
            timed("report", py + ["report", "-o", str(out)])
            shutil.rmtree(out, ignore_errors=True)
            for name, cmd in COMMANDS.items():
                timed(name, py + cmd)
                if args.with_figures:
                    o = work / f"cmd{i}"
                    timed(name + " -o", py + cmd + ["-o", str(o)])
                    shutil.rmtree(o, ignore_errors=True)
            sums = [sum(rows[n][i] for n in COMMANDS)]
            rows.setdefault("sum of the commands", []).extend(sums)
            if args.with_envelope:
                for name, cmd in MORE_COMMANDS.items():
                    timed(name, py + cmd)
                rows.setdefault("sum of every analysis", []).append(
                    sums[0] + sum(rows[n][i] for n in MORE_COMMANDS))
            if args.with_figures:
                rows.setdefault("sum of the commands -o", []).append(
                    sum(rows[n + " -o"][i] for n in COMMANDS))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"load average after: {os.getloadavg()}")
    print(f"{'process':32s} {'CPU s (median)':>15s} {'all rounds':>24s} {'wall s':>8s}")
    for key, values in rows.items():
        wall = f"{statistics.median(walls[key]):8.2f}" if key in walls else " " * 8
        spread = ", ".join(f"{v:.2f}" for v in values)
        print(f"{key:32s} {statistics.median(values):15.2f} {spread:>24s} {wall}")
    report = statistics.median(rows["report"])
    for ref in ("sum of the commands", "sum of the commands -o", "sum of every analysis"):
        if ref in rows:
            ratio = report / statistics.median(rows[ref])
            # each round's report against the same round's commands, run within a minute
            # of it: the machine's speed drifts less inside a round than across rounds
            rounds = [r / c for r, c in zip(rows["report"], rows[ref], strict=True)]
            print(f"report / {ref}: {ratio:.2f}x (target <= 1); per round "
                  f"{', '.join(f'{x:.2f}' for x in rounds)} (median "
                  f"{statistics.median(rounds):.2f}x)")


if __name__ == "__main__":
    main()
