"""The gentlest feasible approach: the touch-down with the most margin, searched on the 3-D
model itself.

Searched over the state at contact — approach speed ẋ0 (m/s), body pitch θ0 (rad), pitch
rate θ̇0 (rad/s) —, the arm pose at contact (the joint before the last; the last solved so
that the tool keeps the contact pose's elevation in the body, the one at which it faces
the wall at the contact attitude; poses outside the application space are refused) and the
trigger
force at which the contact law takes over (N, between the spring's preload and the
desired force). The objective is the touch-down's margin (:func:`.envelope.margins`: the
smallest normalised distance to any limit — thrust, servo peak rating, slip, the bodies'
clearance, the spring's end stop, height, pitch rate, the final force).

Method: the envelope's grid (:mod:`.envelope`) gives the start — its point of largest
margin —, a grid over the arm pose and the trigger at that state (run on the same runner)
moves it, and a bounded Nelder–Mead (scipy) on the five variables, scaled to [0, 1], ends
it within a stated number of runs. Why not an optimal-control solver (Crocoddyl, on
Pinocchio, has a floating-base thruster model): what decides a touch-down here is
non-smooth — the margin is a minimum of limits, the pad sticks and slips, servos and rotors
saturate, bodies hit the wall — and it is decided by the closed loop (the cascade and the
force law of :mod:`.control`), not by an open-loop trajectory; an optimum of a smooth
trajectory model would not be the optimum of this system. A derivative-free search on the
simulation's own margin evaluates exactly what the envelope judges, at a known cost: one
run per evaluation. Deterministic (no random starts): the same inputs give the same
approach.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from amdesign.fullsystem.cases import CASE_A, InitialState
from amdesign.fullsystem.tool import tool_elevation_rad
from amdesign.fullsystem.wholebody.envelope import (
    DEFAULT_RANGES,
    ENVELOPE_DURATION_S,
    TouchdownEnvelope,
    envelope_task,
    outcome_of,
    robot_spec,
)
from amdesign.fullsystem.wholebody.scenario_result import Scenario3DResult
from amdesign.fullsystem.wholebody.touchdown import run_touchdown
from amdesign.results import dataclass_dict
from amdesign.robot import Robot
from amdesign.task import Task
from amdesign.workspace.appspace import Constraints

APPROACH_VARIABLES = ("xdot0", "theta0", "thetadot0", "shoulder_rad", "trigger_force_N")
"""The searched variables (m/s, rad, rad/s, rad, N)."""
SHOULDER_WINDOW_RAD = 0.4
"""The arm-pose variable moves within ± this of the contact pose's joint (rad), inside the
joint limits."""
UNREACHABLE_MARGIN = -10.0
"""The margin of an arm pose whose tool cannot face the wall within the joint limits, or
that leaves the application space (the tool ahead of the propeller tips by the task's
clearance, no arm-vehicle collision): the search never recommends one."""


@dataclass(frozen=True)
class Approach:
    """The recommended approach (SI): the state at contact, the arm pose and the trigger,
    its margin and margins (:func:`.envelope.margins`), its run's causes, how many runs the
    search took (``evaluations``, the final full run included; the envelope's not) and from
    where it started; ``run`` the touch-down with its time series
    (left out of :meth:`to_dict`, which carries its summary)."""

    xdot0: float
    theta0: float
    thetadot0: float
    contact_config_rad: list
    trigger_force_N: float
    margin: float
    margins: dict
    feasible: bool
    causes: list
    evaluations: int
    start: dict
    start_margin: float
    method: str
    bounds: dict
    run: Scenario3DResult

    def to_dict(self) -> dict:
        d = dataclass_dict(self, exclude=("run",))
        d["run"] = self.run.to_dict()
        return d


def facing_config(robot: Robot, q_base, shoulder_rad: float, elevation_rad: float,
                  tool_axis):
    """The arm configuration with joint n−2 at ``shoulder_rad`` and the last joint solved
    so that the body elevation of the task's ``tool_axis`` (end-effector frame) is
    ``elevation_rad`` (the tool horizontal, facing the wall, when the body is pitched by
    that much), rad; the root nearest ``q_base``'s last joint, None when no such angle lies
    within the last joint's limits."""
    q = np.asarray(q_base, dtype=float).copy()
    if q.size < 2:
        return q if abs(tool_elevation_rad(robot, q, tool_axis) - elevation_rad) < 1e-6 \
            else None
    q[-2] = float(shoulder_rad)
    lo, hi = float(robot.q_lower[-1]), float(robot.q_upper[-1])

    def err(v: float) -> float:
        qq = q.copy()
        qq[-1] = v
        return tool_elevation_rad(robot, qq, tool_axis) - elevation_rad

    from scipy.optimize import brentq  # lazy: scipy.optimize (~0.4 s), on a search only

    grid = np.linspace(lo, hi, 49)
    vals = np.array([err(v) for v in grid])
    roots = [brentq(err, grid[i], grid[i + 1], xtol=1e-12) for i in range(grid.size - 1)
             if vals[i] * vals[i + 1] < 0.0]
    roots += [float(grid[i]) for i in range(grid.size) if vals[i] == 0.0]
    if not roots:
        return None
    q[-1] = min(roots, key=lambda r: abs(r - float(np.asarray(q_base)[-1])))
    return q


class _Search:
    """The objective of the search, its bounds and a memo of the runs made."""

    def __init__(self, robot: Robot, q_contact, duration_s: float, friction: float | None,
                 force_N: float | None, task: Task) -> None:
        ee = robot.design.end_effector
        self.robot, self.q0, self.task = robot, np.asarray(q_contact, dtype=float), task
        self.duration_s, self.friction, self.force = duration_s, friction, force_N
        F = float(task.force_N if force_N is None else force_N)
        # the tool keeps the contact pose's body elevation (facing the wall at the
        # contact attitude): the contact pose itself is the search's start
        self.pitch = tool_elevation_rad(robot, self.q0, task.tool_axis)
        j = robot.nq - 2 if robot.nq >= 2 else 0
        s0 = float(self.q0[j])
        lo_s = max(float(robot.q_lower[j]), s0 - SHOULDER_WINDOW_RAD)
        hi_s = min(float(robot.q_upper[j]), s0 + SHOULDER_WINDOW_RAD)
        lo_t = float(ee.preload_N) + 0.1 * (F - float(ee.preload_N))
        hi_t = float(ee.preload_N) + 0.9 * (F - float(ee.preload_N))
        self.bounds = {**{k: DEFAULT_RANGES[k] for k in ("xdot0", "theta0", "thetadot0")},
                       "shoulder_rad": (lo_s, hi_s), "trigger_force_N": (lo_t, hi_t)}
        self.memo: dict = {}

    def physical(self, u) -> np.ndarray:
        lo = np.array([b[0] for b in self.bounds.values()])
        hi = np.array([b[1] for b in self.bounds.values()])
        return lo + np.clip(np.asarray(u, float), 0.0, 1.0) * (hi - lo)

    def unit(self, x) -> np.ndarray:
        lo = np.array([b[0] for b in self.bounds.values()])
        hi = np.array([b[1] for b in self.bounds.values()])
        return np.clip((np.asarray(x, float) - lo) / np.where(hi > lo, hi - lo, 1.0), 0, 1)

    def config(self, shoulder: float):
        j = self.robot.nq - 2 if self.robot.nq >= 2 else 0
        if abs(shoulder - float(self.q0[j])) < 1e-12:
            return self.q0.copy()  # the contact pose, as the envelope ran it
        return facing_config(self.robot, self.q0, shoulder, self.pitch, self.task.tool_axis)

    def run(self, x, stop: bool = True):
        """(margin, outcome or None, result or None) of the approach ``x`` (physical)."""
        key = tuple(round(float(v), 9) for v in x) + (stop,)
        if key in self.memo:
            return self.memo[key]
        xdot0, theta0, thetadot0, shoulder, trigger = (float(v) for v in x)
        q = self.config(shoulder)
        if q is None or not self.robot.within_limits(q) or not _inside(
                self.robot, q, self.task):
            out = (UNREACHABLE_MARGIN, None, None)
        else:
            state = InitialState(CASE_A.x0, xdot0, theta0, thetadot0)
            res = run_touchdown(self.robot, state, self.duration_s, "force", self.force, q,
                                friction_coefficient=self.friction, trigger_force_N=trigger,
                                stop_at_first_cause=stop, task=self.task)
            o = outcome_of(self.robot, state, res, self.task)
            out = (o.margin, o, res)
        self.memo[key] = out
        return out


def _inside(robot: Robot, q: np.ndarray, task: Task) -> bool:
    """Does ``q`` meet the application-space constraints of ``task`` at its contact
    equilibrium?"""
    cons = Constraints.of(robot, task)
    M = robot.ee_placement(q)
    return bool(cons.mask(np.asarray(q, float).reshape(1, -1),
                          np.asarray(M.translation).reshape(1, 3),
                          np.asarray(M.rotation).reshape(1, 3, 3))[0])


def _pose_grid(search: _Search, start: np.ndarray, n: int, runner, workers, dask) -> list:
    """Margins of an n × n grid over the arm pose and the trigger at the start state, on the
    runner when one is given (else here); (margin, x) pairs."""
    (lo_s, hi_s), (lo_t, hi_t) = search.bounds["shoulder_rad"], search.bounds["trigger_force_N"]
    xs = [np.array([*start[:3], s, t]) for s in np.linspace(lo_s, hi_s, n)
          for t in np.linspace(lo_t, hi_t, n)]
    spec = robot_spec(search.robot)
    if runner is None or spec is None:
        return [(search.run(x)[0], x) for x in xs]
    tasks, keep = [], []
    for x in xs:
        q = search.config(float(x[3]))
        if q is None or not search.robot.within_limits(q) or not _inside(
                search.robot, q, search.task):
            continue
        options = {"duration_s": search.duration_s, "friction_coefficient": search.friction,
                   "desired_force_N": search.force, "trigger_force_N": float(x[4]),
                   "task": search.task.model_dump(mode="json")}
        tasks.append((envelope_task, (spec, [float(v) for v in q],
                                      [(CASE_A.x0, *map(float, x[:3]))], options)))
        keep.append(x)
    with runner(min(workers or 2, max(1, len(tasks))), dask) as run:
        rows = run.map(tasks)
    return [(float(r[0]["margin"]), x) for r, x in zip(rows, keep, strict=True)]


def gentlest_approach(robot: Robot, envelope: TouchdownEnvelope, max_runs: int = 24,
                      pose_grid: int = 3, duration_s: float = ENVELOPE_DURATION_S,
                      runner=None, workers: int | None = None, dask: str | None = None,
                      *, task: Task) -> Approach:
    """The approach of largest margin (module docstring), starting from ``envelope``'s best
    point at its contact pose and the task's trigger: a ``pose_grid`` × ``pose_grid`` grid
    over arm pose and trigger (0 or 1: none), then Nelder–Mead for at most ``max_runs``
    runs (0: none), for ``task`` (the caller's: its trigger, tool axis and application-space
    constraints). The recommended approach is run once more to its end, with its series."""
    q_c = np.asarray(envelope.contact_config_rad, dtype=float)
    search = _Search(robot, q_c, duration_s, envelope.friction_coefficient,
                     envelope.desired_force_N, task)
    best = envelope.best
    j = robot.nq - 2 if robot.nq >= 2 else 0
    x0 = np.array([best.xdot0, best.theta0, best.thetadot0, float(q_c[j]),
                   float(task.trigger_force_N)])
    start = {k: float(v) for k, v in zip(APPROACH_VARIABLES, x0, strict=True)}
    candidates = [(best.margin, x0)]
    if pose_grid >= 2:
        candidates += _pose_grid(search, x0, pose_grid, runner, workers, dask)
    m_best, x_best = max(candidates, key=lambda c: c[0])
    runs = len(candidates) - 1
    method = f"envelope grid, {pose_grid}×{pose_grid} arm pose × trigger grid"
    if max_runs > 0:
        def cost(u):
            return -search.run(search.physical(u))[0]

        u0 = search.unit(x_best)
        simplex = np.vstack([u0] + [np.clip(u0 + 0.15 * e * (1 if u0[i] < 0.85 else -1), 0, 1)
                                    for i, e in enumerate(np.eye(u0.size))])
        from scipy.optimize import minimize  # lazy: scipy.optimize (~0.4 s), as above

        opt = minimize(cost, u0, method="Nelder-Mead", bounds=[(0.0, 1.0)] * u0.size,
                       options={"maxfev": int(max_runs), "initial_simplex": simplex,
                                "xatol": 1e-3, "fatol": 1e-4})
        if -float(opt.fun) > m_best:
            m_best, x_best = -float(opt.fun), search.physical(opt.x)
        method += f", bounded Nelder–Mead ({int(opt.nfev)} runs)"
        runs += int(opt.nfev)
    margin, outcome, res = search.run(x_best, stop=False)
    if outcome is None:  # the start's pose: always reachable (the contact pose)
        margin, outcome, res = search.run(x0, stop=False)
        x_best = x0
    return Approach(
        xdot0=float(x_best[0]), theta0=float(x_best[1]), thetadot0=float(x_best[2]),
        contact_config_rad=[float(v) for v in res.contact_config_rad],
        trigger_force_N=float(x_best[4]), margin=float(margin),
        margins=dict(outcome.margins), feasible=outcome.feasible,
        causes=list(outcome.causes), evaluations=runs + 1, start=start,
        start_margin=float(best.margin), method=method,
        bounds={k: [float(a), float(b)] for k, (a, b) in search.bounds.items()}, run=res)

