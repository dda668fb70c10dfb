"""Benchmark start-up: ``amdesign --help`` and ``amdesign fk|dh|ik`` against bare references.

Issue 16, target 1, measured in one run (the runs interleaved, so that the machine's load
falls on both sides alike), median of ``--repeat`` runs each:

- ``amdesign --help`` against the ``--help`` of a minimal two-command typer app
  (target: ratio <= 2);
- ``amdesign fk --config 0,0,0``, ``amdesign dh``, ``amdesign ik --target 0.4,0,0`` on the
  default design against ``python -c "import pinocchio"`` (target: ratio <= 2).

Also lists which heavy libraries each command imported (typer, which the fast path of
fk/dh/ik does without; trimesh, yourdfpy, shapely, matplotlib, cvxpy, dask, jinja2,
scipy). The children run with Python's bytecode cache
(``__pycache__``, as an installed package has it: the warm-up run writes it), also when
this shell sets ``PYTHONDONTWRITEBYTECODE``; ``--no-bytecode`` measures with that variable
set (every module compiled from source on every run, as in a sandbox that forbids the
cache). Run by hand:
``PYTHONPATH=src python benchmarks/bench_startup.py [--repeat 7] [--no-bytecode]``
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TWO_COMMAND_APP = '''
import typer

app = typer.Typer(add_completion=False)


@app.command()
def hello(name: str = "world") -> None:
    """Say hello."""
    print(f"hello {name}")


@app.command()
def bye(name: str = "world") -> None:
    """Say goodbye."""
    print(f"bye {name}")


app()
'''
AMDESIGN = ("import sys; from amdesign.cli import console; sys.argv[0] = 'amdesign'; "
            "console()")  # the console script (pyproject: amdesign = "amdesign.cli:console")
HEAVY = ("typer", "trimesh", "yourdfpy", "shapely", "matplotlib", "cvxpy", "dask", "jinja2",
         "scipy")
PROBE = ("import sys, runpy, atexit; sys.argv = ['amdesign'] + sys.argv[1:]; "
         "atexit.register(lambda: print(' '.join(m for m in {heavy!r} if m in sys.modules), "
         "file=sys.stderr)); from amdesign.cli import console; console()")


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


ENV = dict(os.environ)
"""The children's environment (see the module docstring for the bytecode cache)."""


def wall(cmd: list[str]) -> tuple[float, float]:
    """Wall and CPU (user + system) time of one process run, s (output discarded; it must
    exit 0). On a shared machine the CPU time is the fair measure: the wall time of the
    longer run takes more of the other sessions' load."""
    t, c = time.perf_counter(), _children_cpu()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   env=ENV)
    return time.perf_counter() - t, _children_cpu() - c


def heavy_imports(args: list[str]) -> str:
    """The heavy libraries an amdesign command imports."""
    r = subprocess.run([sys.executable, "-c", PROBE.format(heavy=HEAVY), *args],
                       capture_output=True, text=True, check=True, env=ENV)
    return r.stderr.strip().splitlines()[-1] if r.stderr.strip() else "(none)"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--no-bytecode", action="store_true",
                    help="run the children with PYTHONDONTWRITEBYTECODE=1")
    args = ap.parse_args()
    if args.no_bytecode:
        ENV["PYTHONDONTWRITEBYTECODE"] = "1"
    else:
        ENV.pop("PYTHONDONTWRITEBYTECODE", None)
    py = sys.executable
    with tempfile.TemporaryDirectory() as tmp:
        typer_app = Path(tmp) / "two_commands.py"
        typer_app.write_text(TWO_COMMAND_APP)
        cases = {
            "typer two-command --help": [py, str(typer_app), "--help"],
            "import pinocchio": [py, "-c", "import pinocchio"],
            "amdesign --help": [py, "-c", AMDESIGN, "--help"],
            "amdesign fk": [py, "-c", AMDESIGN, "fk", "--config", "0,0,0"],
            "amdesign dh": [py, "-c", AMDESIGN, "dh"],
            "amdesign ik": [py, "-c", AMDESIGN, "ik", "--target", "0.4,0,0"],
        }
        for cmd in cases.values():  # warm the file cache
            wall(cmd)
        times: dict[str, list[tuple[float, float]]] = {k: [] for k in cases}
        for _ in range(args.repeat):
            for name, cmd in cases.items():
                times[name].append(wall(cmd))
    med = {k: statistics.median(w for w, _ in v) for k, v in times.items()}
    cpu = {k: statistics.median(c for _, c in v) for k, v in times.items()}
    load = os.getloadavg()[0]
    cache = "off (PYTHONDONTWRITEBYTECODE=1)" if args.no_bytecode else "on"
    print(f"start-up, median of {args.repeat} interleaved runs (load average {load:.1f}, "
          f"{os.cpu_count()} cores, bytecode cache {cache}): wall s, CPU s")
    for name in cases:
        print(f"  {name:28s} {med[name]:6.3f} {cpu[name]:6.3f}")
    print("ratios, wall and CPU (target <= 2):")
    pairs = [("amdesign --help", "typer two-command --help")] + [
        (f"amdesign {c}", "import pinocchio") for c in ("fk", "dh", "ik")]
    for a, b in pairs:
        print(f"  {a} / {b:26s} {med[a] / med[b]:5.2f} {cpu[a] / cpu[b]:5.2f}")
    print("heavy libraries imported:")
    for name, argv in (("--help", ["--help"]), ("fk", ["fk", "--config", "0,0,0"]),
                       ("dh", ["dh"]), ("ik", ["ik", "--target", "0.4,0,0"])):
        print(f"  amdesign {name:7s} {heavy_imports(argv)}")


if __name__ == "__main__":
    main()
