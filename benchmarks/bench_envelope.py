"""Benchmark: the 3-D touch-down envelope in one process against a process pool (and Dask on
request), and the 3-D scenario and touch-down against real time.

Run: PYTHONPATH=src python benchmarks/bench_envelope.py [--grid 3,3,2] [--workers 2] [--dask]

Targets (issue 25): the pool gives the same points as one process (checked, not only
timed) and runs a grid of N points at about N / workers of one point's time plus the
pool's start; the 3-D scenario (12 s simulated) and a 6 s touch-down at least 5x faster
than real time on an idle core (the figures print the load average: the machine may be
shared, and wall time suffers then; CPU time is printed beside it).
"""

from __future__ import annotations

import argparse
import os
import time

from amdesign.assessment import AssessOptions, assess
from amdesign.design import default_design
from amdesign.fullsystem.cases import CASE_A
from amdesign.fullsystem.wholebody.envelope import ENVELOPE_DURATION_S, run_envelope
from amdesign.fullsystem.wholebody.scenario import run_scenario
from amdesign.fullsystem.wholebody.touchdown import run_touchdown
from amdesign.optimize.execution import runner
from amdesign.robot import robot_from_design


def _timed(fn):
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - t0, time.process_time() - c0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--grid", default="3,3,2", help="points per axis: xdot0,theta0,thetadot0")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--dask", action="store_true", help="also on a Dask LocalCluster")
    args = ap.parse_args()
    grid = tuple(int(v) for v in args.grid.split(","))
    robot = robot_from_design(default_design())
    a = assess(robot, options=AssessOptions(samples=20_000, seed=1))
    task, q_c = a.task, a.contact_config  # the contact pose every 3-D run presses at
    mu = float(task.friction_coefficient)
    run_touchdown(robot, CASE_A, 0.1, q_contact=q_c, task=task)  # warm-up: model, caches

    res, wall, cpu = _timed(lambda: run_scenario(robot, q_contact=q_c, task=task,
                                                 friction_coefficient=mu))
    print(f"3-D scenario, {res.duration_s:.2f} s simulated: {wall:.2f} s wall "
          f"({res.duration_s / wall:.1f}x real time), {cpu:.2f} s CPU "
          f"({res.duration_s / cpu:.1f}x); step {res.step_s * 1e3:g} ms; target >= 5x")
    td, wall, cpu = _timed(lambda: run_touchdown(robot, CASE_A, ENVELOPE_DURATION_S,
                                                 q_contact=q_c, task=task))
    print(f"3-D touch-down (case A), {td.duration_s:.2f} s: {wall:.2f} s wall "
          f"({td.duration_s / wall:.1f}x real time), {cpu:.2f} s CPU")

    serial, wall_s, cpu_s = _timed(lambda: run_envelope(robot, grid=grid, q_contact=q_c,
                                                        workers=1, task=task))
    n = serial.feasible.size
    print(f"envelope {grid} ({n} touch-downs of {serial.duration_s:g} s, stopped at the first "
          f"cause), one process: {wall_s:.1f} s wall, {cpu_s:.1f} s CPU "
          f"({wall_s / n:.2f} s per point); {100 * serial.feasible_fraction:.0f} % survived")
    pooled, wall_p, _ = _timed(lambda: run_envelope(robot, grid=grid, q_contact=q_c,
                                                    workers=args.workers, runner=runner,
                                                    task=task))
    same = [p.to_dict() for p in pooled.points] == [p.to_dict() for p in serial.points]
    print(f"envelope on {pooled.executor} ({pooled.workers} workers): {wall_p:.1f} s wall "
          f"({wall_s / wall_p:.2f}x one process; the pool's start included); identical "
          f"points: {same}")
    if args.dask:
        dasked, wall_d, _ = _timed(lambda: run_envelope(
            robot, grid=grid, q_contact=q_c, workers=args.workers, dask="local",
            runner=runner, task=task))
        same_d = [p.to_dict() for p in dasked.points] == [p.to_dict() for p in serial.points]
        print(f"envelope on {dasked.executor} ({dasked.workers} workers): {wall_d:.1f} s "
              f"wall; identical points: {same_d}")
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
