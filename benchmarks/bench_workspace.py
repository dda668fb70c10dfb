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
``computeFrameJacobian`` per sample and nothing else; it is timed on ``--loop-samples``
samples (default: the largest count, at most 300,000) before each round of CLI runs (so a
load that comes and goes weighs on both alike) and scaled to each ``--samples`` count
(its cost per sample is constant). The ratios bare loop / whole CLI process are printed
best against best and median against median, in wall and in CPU time, with the CLI's
peak RSS, which must stay below 1 GB at any sample count (the sweep is streamed in
blocks).

Run: ``PYTHONPATH=src python benchmarks/bench_workspace.py [--samples 1000000 10000000]
[--repeat 3] [--full-loop] [--no-bytecode] [--src OTHER/src]``. Each CLI process is
timed ``--repeat`` times (a busy machine shows in single runs): best and median wall time,
the best and median CPU time (user + system, all threads and child processes) and peak
RSS of that process (os.wait4). The children run with Python's bytecode cache
(``__pycache__``, as an installed package has it: a warm-up run writes it), also when this
shell sets ``PYTHONDONTWRITEBYTECODE``; ``--no-bytecode`` keeps that variable. The load
average is printed before and after. ``--full-loop`` also runs the loop above (all the
sweep's tests per sample).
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


ENV = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
"""The children's environment (see the module docstring for the bytecode cache)."""


def run_cli(samples: int, seed: int) -> tuple[float, float, float, str]:
    """Wall time (s), CPU time (s, user + system, all threads) and peak RSS (MB) of one
    `amdesign workspace --samples N --json` process, and its output (os.wait4: this
    child's own usage, not the maximum over earlier children)."""
    # the console script's entry point (pyproject: amdesign = "amdesign.cli:console")
    cmd = [sys.executable, "-c", "from amdesign.cli import console; console()", "workspace",
           "--samples", str(samples), "--seed", str(seed), "--json"]
    t = time.perf_counter()
    proc = subprocess.Popen(cmd, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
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
    ap.add_argument("--no-bytecode", action="store_true",
                    help="run the children with PYTHONDONTWRITEBYTECODE=1")
    ap.add_argument("--src", type=Path, default=ROOT / "src",
                    help="the source tree whose CLI is timed (another checkout's src, for a "
                    "before/after comparison; set PYTHONPYCACHEPREFIX to keep its tree clean)")
    args = ap.parse_args()
    ENV["PYTHONPATH"] = str(args.src.resolve())
    if args.no_bytecode:
        ENV["PYTHONDONTWRITEBYTECODE"] = "1"
    else:
        ENV.pop("PYTHONDONTWRITEBYTECODE", None)
    run_cli(1000, args.seed)  # warm-up: writes the bytecode cache
    print(f"load average before         : {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    n_loop = args.loop_samples or min(max(args.samples), 300_000)
    bare: list[tuple[float, float]] = []  # per sample (wall, CPU), one before each round
    runs: dict[int, list] = {n: [] for n in args.samples}
    for _ in range(max(1, args.repeat)):  # rounds interleave the reference and the CLI
        w, c = bare_loop(n_loop, args.seed)
        bare.append((w / n_loop, c / n_loop))
        for n in args.samples:
            runs[n].append(run_cli(n, args.seed)[:3])
    bw, bc = sorted(b[0] for b in bare), sorted(b[1] for b in bare)
    bw_best, bw_med, bc_best, bc_med = bw[0], bw[len(bw) // 2], bc[0], bc[len(bc) // 2]
    print(f"bare FK + Jacobian loop      : {bw_best * 1e6:.3f} us/sample wall best, "
          f"{bw_med * 1e6:.3f} median; {bc_best * 1e6:.3f} us CPU best, {bc_med * 1e6:.3f} "
          f"median ({n_loop} samples timed before each round, scaled below)")
    for n in args.samples:
        wall = sorted(r[0] for r in runs[n])
        cpu = sorted(r[1] for r in runs[n])
        w_best, w_med, c_best, c_med = wall[0], wall[len(wall) // 2], cpu[0], cpu[len(cpu) // 2]
        rss = max(r[2] for r in runs[n])
        print(f"--- samples {n}")
        print(f"amdesign workspace (process): wall best {w_best:.2f} s, median {w_med:.2f} s "
              f"of {[round(r[0], 2) for r in runs[n]]}; CPU best {c_best:.2f} s, median "
              f"{c_med:.2f} s of {[round(r[1], 2) for r in runs[n]]}")
        print(f"peak RSS of the CLI          : {rss:.0f} MB (limit 1024 MB)")
        print(f"bare loop, scaled            : {bw_best * n:.2f} s wall best, {bw_med * n:.2f} "
              f"median; {bc_best * n:.2f} s CPU best, {bc_med * n:.2f} median")
        print(f"ratio bare loop / CLI        : {bw_best * n / w_best:.1f} x wall (best/best), "
              f"{bw_med * n / w_med:.1f} x (median/median); {bc_best * n / c_best:.1f} x CPU "
              f"(best/best), {bc_med * n / c_med:.1f} x (median/median); target >= 8 x")
    if args.full_loop:
        t = time.perf_counter()
        loop = plain_loop(n_loop, args.seed)
        full = (time.perf_counter() - t) / n_loop
        print(f"full per-sample loop         : {full * 1e6:.3f} us/sample ({loop})")
    print(f"load average after          : {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
