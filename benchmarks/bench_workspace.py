"""Benchmark: `amdesign workspace --samples N` (whole process) vs the plain per-sample loop.

The plain loop is what the same sweep costs without the batched engine, per sample:
``pin.framesForwardKinematics`` + ``pin.computeFrameJacobian`` (LOCAL_WORLD_ALIGNED),
the reach distance from the first joint's origin, the Yoshikawa manipulability
sqrt(det(J Jᵀ)) of the translational rows, the whole-vehicle CoM
(``pin.centerOfMass`` plus the root body) and its horizontal shift, the tool-axis and
wall-clearance tests, and the arm-vs-vehicle collision check (``pin.computeCollisions``)
on the samples that pass those tests. Running min/max are kept; nothing is stored.
It does not build the X-Z section, the revolved mesh or the application region (the
CLI does all of that on top), so the ratio is conservative.

The issue's reference (issue 16, item 5) is the bare loop: ``framesForwardKinematics`` +
``computeFrameJacobian`` per sample and nothing else; it is timed once on
``--loop-samples`` samples (default: the largest count, at most 1,000,000) and scaled to
each ``--samples`` count (its cost per sample is constant), and the ratio bare loop /
whole CLI process is printed in wall and CPU time with the CLI's peak RSS, which must
stay below 1 GB at any sample count (the sweep is streamed in blocks).

Run: ``PYTHONPATH=src python benchmarks/bench_workspace.py [--samples 1000000 10000000]
[--repeat 3] [--full-loop]``. Each CLI process is timed ``--repeat`` times (a busy machine
shows in single runs): best and median wall time, the CPU time (user + system, all
threads) and peak RSS of that process (os.wait4). The load average is printed before and
after. ``--full-loop`` also runs the loop above (all the sweep's tests per sample).
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from amdesign.design import default_design  # noqa: E402
from amdesign.robot import robot_from_design  # noqa: E402
from amdesign.sampling import joint_samples  # noqa: E402
from amdesign.workspace.appspace import Constraints  # noqa: E402


def plain_loop(samples: int, seed: int) -> dict:
    """The per-sample Pinocchio version of the workspace sweep (see the module doc)."""
    robot = robot_from_design(default_design())
    cons = Constraints.of(robot, math.radians(5.0), robot.design.task.clearance_m)
    model, data, fid = robot.model, robot.data, robot.ee_frame_id
    Q = joint_samples(robot.q_lower, robot.q_upper, samples, seed, "uniform")
    origin = np.array(robot.joint_placement(robot.neutral(), robot.joint_names[0]).translation)
    m_root = float(model.inertias[0].mass)
    c_root = np.array(model.inertias[0].lever)
    m_total = robot.total_mass_kg()
    c0 = robot.platform_com_m
    cos_tol = math.cos(cons.orientation_tolerance_rad)
    r_max, r_min, w_min, s_max, w_sum, n_app = 0.0, math.inf, math.inf, 0.0, 0.0, 0
    for q in Q:
        pin.framesForwardKinematics(model, data, q)
        J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
        M = data.oMf[fid]
        p = M.translation
        r = float(np.linalg.norm(p - origin))
        r_max, r_min = max(r_max, r), min(r_min, r)
        w = math.sqrt(max(np.linalg.det(J @ J.T), 0.0))
        w_min = min(w_min, w)
        w_sum += w
        c_arm = pin.centerOfMass(model, data, q, False)
        c = (data.mass[0] * c_arm + m_root * c_root) / m_total
        s_max = max(s_max, math.hypot(c[0] - c0[0], c[1] - c0[1]))
        if M.rotation[0, 0] >= cos_tol and p[0] >= cons.tip_x_min_m \
                and not cons.checker.collides(q):
            n_app += 1
    return {"reach_max": r_max, "reach_min": r_min, "w_min": w_min, "w_mean": w_sum / samples,
            "cog_shift_max": s_max, "app": n_app}


def bare_loop(samples: int, seed: int) -> tuple[float, float]:
    """(wall s, CPU s) of the bare Pinocchio FK + Jacobian loop over ``samples`` samples."""
    robot = robot_from_design(default_design())
    model, data, fid = robot.model, robot.data, robot.ee_frame_id
    Q = joint_samples(robot.q_lower, robot.q_upper, samples, seed, "uniform")
    t, c = time.perf_counter(), time.process_time()
    for q in Q:
        pin.framesForwardKinematics(model, data, q)
        pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
    return time.perf_counter() - t, time.process_time() - c


def run_cli(samples: int, seed: int) -> tuple[float, float, float, str]:
    """Wall time (s), CPU time (s, user + system, all threads) and peak RSS (MB) of one
    `amdesign workspace --samples N --json` process, and its output (os.wait4: this
    child's own usage, not the maximum over earlier children)."""
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    cmd = [sys.executable, "-c", "from amdesign.cli.app import app; app()", "workspace",
           "--samples", str(samples), "--seed", str(seed), "--json"]
    t = time.perf_counter()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                            text=True)
    out = proc.stdout.read()
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode:
        raise SystemExit(f"amdesign workspace --samples {samples} failed ({proc.returncode})")
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024.0, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, nargs="+", default=[1_000_000, 10_000_000])
    ap.add_argument("--loop-samples", type=int, default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--full-loop", action="store_true")
    args = ap.parse_args()
    print(f"load average before         : {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    n_loop = args.loop_samples or min(max(args.samples), 1_000_000)
    loop_wall, loop_cpu = bare_loop(n_loop, args.seed)
    print(f"bare FK + Jacobian loop      : {loop_wall / n_loop * 1e6:.3f} us/sample wall, "
          f"{loop_cpu / n_loop * 1e6:.3f} us CPU ({n_loop} samples timed, scaled below)")
    for n in args.samples:
        runs = [run_cli(n, args.seed)[:3] for _ in range(max(1, args.repeat))]
        best = min(runs)  # by wall time
        med = sorted(runs)[len(runs) // 2]
        bare_w, bare_c = loop_wall * n / n_loop, loop_cpu * n / n_loop
        rss = max(r[2] for r in runs)
        print(f"--- samples {n}")
        print(f"amdesign workspace (process): wall best {best[0]:.2f} s, median {med[0]:.2f} s "
              f"of {[round(r[0], 2) for r in runs]}; CPU {best[1]:.2f} s (best run)")
        print(f"peak RSS of the CLI          : {rss:.0f} MB (limit 1024 MB)")
        print(f"bare loop, scaled            : {bare_w:.2f} s wall, {bare_c:.2f} s CPU")
        print(f"ratio bare loop / CLI        : {bare_w / best[0]:.1f} x wall (best), "
              f"{bare_w / med[0]:.1f} x (median), {bare_c / best[1]:.1f} x CPU; "
              "target >= 8 x")
    if args.full_loop:
        t = time.perf_counter()
        loop = plain_loop(n_loop, args.seed)
        full = (time.perf_counter() - t) / n_loop
        print(f"full per-sample loop         : {full * 1e6:.3f} us/sample ({loop})")
    print(f"load average after          : {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
