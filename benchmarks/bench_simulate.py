"""Benchmark: contact simulations (paper x-θ, x-z-θ, the 3-D 10 s scenario) and a 50 x 50
feasibility map vectorised vs a loop.

Run: PYTHONPATH=src python benchmarks/bench_simulate.py [--naive-sample N]

Target (issue 11): the 10 s 3-D scenario on the default design at least 5x faster than
real time; the plain-Pinocchio reference in the same run is the bare aba loop (four aba
calls per RK4 step of the run's step, nothing else) — the floor any Python RK4 on pin.aba has.

Targets (issue 5): one 3 s simulation < 0.2 s; a 50 x 50 map < 10 s on 2 cores. The naive
baseline integrates the same grid state by state (the scalar fast path of the same
kernel, one call per state); it is timed on a sample of the grid and scaled to 2500
states (printed as such), so that the script itself stays quick.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
import pinocchio as pin

from amdesign.assessment import AssessOptions, assess
from amdesign.design import default_design, design_from_dict
from amdesign.fullsystem.planar.control import Gains
from amdesign.fullsystem.planar.params import planar_params
from amdesign.fullsystem.planar.simulate import CASE_A, run_batch, simulate
from amdesign.fullsystem.planar.sweep import DEFAULT_RANGES, run_sweep
from amdesign.fullsystem.wholebody.freeflyer import whole_body
from amdesign.fullsystem.wholebody.scenario import run_scenario
from amdesign.robot import robot_from_design


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--naive-sample", type=int, default=250,
                    help="grid states timed one by one (scaled to 2500)")
    args = ap.parse_args()
    d = default_design().model_dump()
    d["end_effector"].update(stiffness_N_per_m=50.0, damping_N_s_per_m=1.0, travel_m=0.15)
    soft = robot_from_design(design_from_dict(d))
    a_soft = assess(soft, options=AssessOptions(samples=20_000, seed=1))
    params = planar_params(soft, a_soft.task, a_soft.contact_config,
                           a_soft.contact.in_application_space)

    for model in ("paper", "xz"):
        simulate(params, CASE_A, model=model)
        t0 = time.perf_counter()
        for _ in range(5):
            simulate(params, CASE_A, duration_s=10.0, model=model)
        el = (time.perf_counter() - t0) / 5
        print(f"planar {model} model, 10 s case A: {el * 1e3:.1f} ms ({10.0 / el:.0f}x real time)")
    robot = robot_from_design(default_design())
    a = assess(robot, options=AssessOptions(samples=20_000, seed=1))
    q_c, task = a.contact_config, a.task  # the contact pose the 3-D runs press at
    wb = whole_body(robot)  # the model built once (the URDF written, yourdfpy imported)
    t0, c0 = time.perf_counter(), time.process_time()
    res3 = run_scenario(robot, q_contact=q_c, task=task,
                        friction_coefficient=float(task.friction_coefficient),
                        in_application_space=a.contact.in_application_space)
    el3, cpu3 = time.perf_counter() - t0, time.process_time() - c0
    print(f"3-D scenario, {res3.duration_s:.2f} s simulated: {el3:.2f} s wall "
          f"({res3.duration_s / el3:.1f}x real time; target >= 5x; RK4 step "
          f"{res3.step_s * 1e3:g} ms), {cpu3:.2f} s CPU "
          f"({res3.duration_s / cpu3:.1f}x; the wall figure suffers when other processes "
          f"share the cores); causes {res3.causes}")
    q = pin.neutral(wb.model)
    v = np.zeros(wb.nv)
    tau = np.zeros(wb.nv)
    steps = int(round(res3.duration_s / res3.step_s))
    t0 = time.perf_counter()
    for _ in range(4 * steps):
        pin.aba(wb.model, wb.data, q, v, tau)
    el_aba = time.perf_counter() - t0
    print(f"plain Pinocchio aba loop, same step count: {el_aba:.2f} s "
          f"({res3.duration_s / el_aba:.0f}x real time); the scenario costs "
          f"{el3 / el_aba:.0f}x the bare loop (Python per RK4 stage: kinematics, contact, "
          f"servos, controller); load average {os.getloadavg()[0]:.2f}")

    simulate(params, CASE_A)  # warm-up
    reps = 20
    t0 = time.perf_counter()
    for _ in range(reps):
        res = simulate(params, CASE_A)
    one = (time.perf_counter() - t0) / reps
    print(f"one 3 s simulation (case A, recorded): {one * 1e3:.1f} ms "
          f"(target < 200 ms; {len(res.series['t'])} samples)")

    t0 = time.perf_counter()
    sweep = run_sweep(params, ("theta0", "thetadot0"), grid=50, model="paper")
    vec = time.perf_counter() - t0
    smallest = sweep.smallest_feasible_theta0_rad
    print(f"50 x 50 map, vectorised: {vec:.2f} s (target < 10 s); smallest feasible theta0 "
          + ("none (no grid point is feasible)" if smallest is None else f"{smallest:.4f} rad"))

    th = np.linspace(*DEFAULT_RANGES["theta0"], 50)
    thd = np.linspace(*DEFAULT_RANGES["thetadot0"], 50)
    A, B = np.meshgrid(th, thd, indexing="ij")
    rng = np.random.default_rng(0)
    idx = rng.choice(A.size, size=min(args.naive_sample, A.size), replace=False)
    g = Gains()
    t0 = time.perf_counter()
    peaks = []
    for i in idx:
        r = run_batch(params, g, "paper", CASE_A.x0, CASE_A.xdot0, A.flat[i], B.flat[i],
                      record=False)
        peaks.append(r.max_T_demand[0])
    naive = (time.perf_counter() - t0) / idx.size * A.size
    agree = np.allclose(peaks, sweep.peak_thrust_demand_N.ravel()[idx], rtol=1e-9)
    print(f"50 x 50 map, per-state loop: {naive:.2f} s (timed {idx.size} states, scaled); "
          f"results agree: {agree}")
    print(f"speed-up vectorised / loop: {naive / vec:.1f}x")


if __name__ == "__main__":
    main()
