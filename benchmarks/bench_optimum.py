"""Benchmark the optimum's stability: the recommendation for ``--grid 6``, ``8`` and ``12``.

Issue 16, target 4: with a fixed seed, the recommended design must not depend on the
starting grid (lengths within 5 mm of each other), and it must meet the task's
requirements (application area at least the design's own, force capacity at least the
normal force). Prints, per grid, the grid's own pick, the refined recommendation, its
relative cost and the largest distance between the recommendations.
On the default task nothing is feasible (servos rated 0.2 x stall cannot hold 8.5 N):
each grid then prints the design nearest to feasible and its binding constraint;
``--force 3 --mu 0.2 --clearance 0`` is a task the catalogue holds. ``--l2``/``--l3``
widen the ranges (a, b in m) to see whether the optimum sits on a range's end.
Run by hand: ``PYTHONPATH=src python benchmarks/bench_optimum.py [--samples 20000]
[--grids 6,8,12] [--workers 2] [--force N --mu MU --clearance M] [--l2 a,b] [--l3 a,b]``
"""

from __future__ import annotations

import argparse
import itertools
import os
import time

import numpy as np

from amdesign.design import default_design
from amdesign.optimize.execution import run_optimize
from amdesign.optimize.result import grid_pick, nearest_summary
from amdesign.optimize.space import OptimizeOptions, design_space


def mm(lengths) -> str:
    return "/".join(f"{v * 1000:.1f}" for v in lengths)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=20_000)
    ap.add_argument("--grids", default="6,8,12")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--force", type=float, default=None)
    ap.add_argument("--mu", type=float, default=None)
    ap.add_argument("--clearance", type=float, default=None)
    ap.add_argument("--l2", default=None)
    ap.add_argument("--l3", default=None)
    args = ap.parse_args()
    design = default_design().with_task(force_N=args.force, friction_coefficient=args.mu,
                                        clearance_m=args.clearance)
    ranges = {k: tuple(float(v) for v in getattr(args, k).split(","))
              for k in ("l2", "l3") if getattr(args, k)}
    opts = OptimizeOptions(samples=args.samples, seed=args.seed)
    picks = {}
    t = design.task
    print(f"stability of the recommendation ({args.samples} samples, seed {args.seed}, "
          f"{args.workers} workers, load average {os.getloadavg()[0]:.1f}; task {t.force_N:g} N,"
          f" mu {t.friction_coefficient:.3g}, clearance {t.clearance_m:g} m)")
    for g in (int(v) for v in args.grids.split(",")):
        t = time.perf_counter()
        space = design_space(design, g, **ranges)
        r = run_optimize(design, space, opts, workers=args.workers)
        dt = time.perf_counter() - t
        best, gp = r.recommended, grid_pick(r.evaluations, r.scale)
        if best is None:
            near = nearest_summary(r.nearest)
            b = near["binding"] if near else None
            print(f"  --grid {g}: nothing feasible ({dt:.1f} s); nearest "
                  + (f"{mm(near['lengths'])} mm, binding {b['constraint']} {b['value']:.3g} vs "
                     f"{b['limit']:.3g} {b['unit']} ({b['shortfall'] * 100:.0f} % short)"
                     if near else "none"))
            continue
        picks[g] = np.array(best.lengths)
        doc = r.to_dict()
        need = r.limits
        area, need_area = best.application_area_m2 * 1e4, need.min_application_area_m2 * 1e4
        print(f"  --grid {g:2d}: grid pick {mm(gp.lengths)} mm -> recommended "
              f"{mm(best.lengths)} mm, servos {'/'.join(best.servos)}, cost "
              f"{doc['best_relative_cost']:.4f}, area {area:.1f} cm² (>= {need_area:.1f}),"
              f" capacity {best.force_capacity_min_N:.2f} N (>= {need.normal_force_N:g}), "
              f"{len(r.evaluations)} + {len(r.refinement)} evaluations, {dt:.1f} s; ranges "
              f"l2 {mm(space.ranges[1])}, l3 {mm(space.ranges[2])} mm")
    if len(picks) < 2:
        print("fewer than two grids recommend a design: no spread to measure")
        return
    spread = max(float(np.max(np.abs(picks[a] - picks[b]))) for a, b in
                 itertools.combinations(picks, 2))
    print(f"largest difference between the recommendations: {spread * 1000:.2f} mm "
          f"(target <= 5 mm)")


if __name__ == "__main__":
    main()
