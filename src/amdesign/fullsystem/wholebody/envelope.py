"""The 3-D touch-down envelope: which touch-downs the whole vehicle survives.

A grid over the state at the instant of contact — approach speed ẋ0 (m/s, towards the
wall), body pitch θ0 (rad) and pitch rate θ̇0 (rad/s) — each point one 3-D touch-down run
(:func:`.touchdown.run_touchdown`, its wall placed where the tool reads the trigger force).
A touch-down is survived when the run itself shows no cause (:mod:`.causes`): every rotor
demand within [0, T_max], every servo within its peak rating, no body but the tool on the
wall, no slip beyond :data:`.causes.SLIP_TOLERANCE_M`, the spring short of its end stop,
the height within its tolerance, the contact kept, and the desired force reached — the
run ends within :data:`.causes.FORCE_TOLERANCE` of it, which is why a point runs
:data:`ENVELOPE_DURATION_S` (the 3-D force loop settles in about 5 s after a touch-down:
its slow integral pole). What the statics at rest rule out (``static_causes``, the same for
every point) is stated beside the map, not in it: the map is about the touch-down.

A point stops at the first cause (what broke first colours it, with its time); its
``margin`` is the smallest of its normalised margins (:func:`margins`): positive inside
every limit, the distance to the nearest one as a fraction of that limit.

Points run in this process, or on whatever ``runner`` the caller passes — the CLI and the
report pass the optimiser's (:func:`amdesign.optimize.execution.runner`: a local process
pool of one-BLAS-thread workers, or Dask), so the pool is reused, not copied, and this
package does not import the optimiser above it. Results come back in grid order whatever
ran them.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from amdesign.design import design_from_dict
from amdesign.errors import InvalidValue
from amdesign.fullsystem.cases import CASE_A, InitialState
from amdesign.fullsystem.causes import FORCE_TOLERANCE, ORDER, SLIP_TOLERANCE_M, Cause
from amdesign.fullsystem.wholebody.scenario import contact_configuration
from amdesign.fullsystem.wholebody.scenario_result import Scenario3DResult
from amdesign.fullsystem.wholebody.touchdown import run_touchdown
from amdesign.results import dataclass_dict
from amdesign.robot import Robot, load_robot, robot_from_design
from amdesign.task import Task

ENVELOPE_VARIABLES = ("xdot0", "theta0", "thetadot0")
"""The envelope's axes: approach speed (m/s), body pitch (rad), pitch rate (rad/s)."""
DEFAULT_RANGES = {"xdot0": (0.0, 0.3), "theta0": (0.0, 0.3), "thetadot0": (-0.5, 1.5)}
"""Default ranges: an approach at up to 0.3 m/s (twice the free-flight approach's 0.15),
pitches from level to the contact pitch (~0.3 rad), pitch rates around case A's 1 rad/s."""
DEFAULT_GRID = (5, 5, 4)
"""Default points per axis (100 touch-downs)."""
ENVELOPE_DURATION_S = 6.0
"""Length of a point's run, s: long enough for the force loop to settle after the touch
(the end force is judged)."""
MAX_POINTS = 20_000
"""Most points one envelope runs."""


@dataclass(frozen=True)
class TouchdownOutcome:
    """One point of the envelope (SI): its state, its run's own causes (JSON codes; the
    first in time colours it), whether it was survived, its margins and the numbers they
    come from."""

    xdot0: float
    theta0: float
    thetadot0: float
    feasible: bool
    causes: list
    first_cause: str | None
    first_cause_time_s: float | None
    margin: float
    margins: dict
    rotor_thrust_demand_max_N: float
    rotor_thrust_demand_min_N: float
    servo_torque_demand_peak_Nm: list
    slip_distance_m: float
    min_body_clearance_m: float
    final_normal_force_N: float
    collisions: list
    run_s: float

    def to_dict(self) -> dict:
        return dataclass_dict(self)


UNRESOLVED_MARGIN = -1.0e6
"""The margin of a run the integration did not resolve (cause ``not_resolved``): far below
any resolved run's (each margin is a fraction of its limit: −12 for a 0.6 s touch-down short
of its force; a map prints "—" below −10), so that neither the envelope's best point nor the
approach search picks it; finite, for the JSON."""


def margin_text(margin: float, digits: int = 3) -> str:
    """A touch-down's margin in words: the number, or '— (not resolved)' for a run the
    integration did not resolve (:data:`UNRESOLVED_MARGIN`, no physics to rank)."""
    return "— (not resolved)" if margin <= UNRESOLVED_MARGIN else f"{margin:.{digits}f}"


def margins(res: Scenario3DResult, clearance_m: float, spring_bottom_N: float) -> dict:
    """Normalised margins of a run (1 is far, 0 at the limit, negative past it): rotor
    thrust below its limit and above zero (fractions of T_max), each servo under its peak
    rating (the tightest), slip against its tolerance, the bodies' clearance against the
    task's ``clearance_m`` (m), the spring's largest elastic force against its end stop
    ``spring_bottom_N`` (N, preload + k · travel), the height and pitch rate against their
    limits, and the final force's error against :data:`.causes.FORCE_TOLERANCE`
    (1 − |F − F_d| / (tol F_d))."""
    T = res.rotor_thrust_limit_N
    peak = np.asarray(res.servo_peak_rating_Nm, dtype=float)
    demand = np.asarray(res.servo_torque_demand_peak_Nm, dtype=float)
    servo = float(np.min((peak - demand) / peak)) if peak.size and np.all(
        np.isfinite(peak)) else 1.0
    F_d = res.desired_force_N
    return {
        "thrust_upper": (T - res.rotor_thrust_demand_max_N) / T,
        "thrust_lower": res.rotor_thrust_demand_min_N / T,
        "servo": servo,
        "slip": (SLIP_TOLERANCE_M - res.slip_distance_m) / SLIP_TOLERANCE_M,
        "clearance": (res.min_body_clearance_m / clearance_m
                      if math.isfinite(res.min_body_clearance_m) else 1.0),
        "spring_travel": (spring_bottom_N - res.max_elastic_force_N) / spring_bottom_N,
        "height": 1.0 - res.max_altitude_error_m / res.altitude_tolerance_m,
        "pitch_rate": 1.0 - res.max_pitch_rate_rad_per_s / res.pitch_rate_limit_rad_per_s,
        "force": 1.0 - abs(res.final_normal_force_N - F_d) / (FORCE_TOLERANCE * F_d),
    }


def touchdown_outcome(robot: Robot, state: InitialState, q_contact=None,
                      duration_s: float = ENVELOPE_DURATION_S,
                      friction_coefficient: float | None = None,
                      desired_force_N: float | None = None,
                      trigger_force_N: float | None = None, controller: str = "force",
                      stop_at_first_cause: bool = True, *, task: Task) -> TouchdownOutcome:
    """The envelope's judgement of one touch-down from ``state`` at the contact
    configuration ``q_contact`` (rad; None: the contact pose), ``task``'s force, friction
    and trigger unless given (N, –, N)."""
    res = run_touchdown(robot, state, duration_s, controller, desired_force_N, q_contact,
                        friction_coefficient=friction_coefficient,
                        trigger_force_N=trigger_force_N,
                        stop_at_first_cause=stop_at_first_cause, task=task)
    return outcome_of(robot, state, res, task)


def outcome_of(robot: Robot, state: InitialState, res: Scenario3DResult, task: Task
               ) -> TouchdownOutcome:
    """:class:`TouchdownOutcome` of a finished touch-down run ``res`` from ``state`` for
    ``task`` (its clearance is the body-clearance margin's scale)."""
    ee = robot.design.end_effector
    m = margins(res, float(task.clearance_m),
                float(ee.preload_N + ee.stiffness_N_per_m * ee.travel_m))
    causes = list(res.run_causes)
    timed = [(res.cause_details.get(c, {}).get("time_s", math.inf), ORDER.index(Cause(c)), c)
             for c in causes]  # first in time; at one instant, first in ORDER
    first = min(timed)[2] if timed else None
    unresolved = Cause.NOT_RESOLVED in causes
    if unresolved:  # no physics to rank: the point is unresolved
        first = str(Cause.NOT_RESOLVED)
    t_first = res.cause_details.get(first, {}).get("time_s") if first else None
    return TouchdownOutcome(
        xdot0=float(state.xdot0), theta0=float(state.theta0),
        thetadot0=float(state.thetadot0), feasible=not causes, causes=causes,
        first_cause=first, first_cause_time_s=t_first,
        margin=UNRESOLVED_MARGIN if unresolved else float(min(m.values())),
        margins={k: float(v) for k, v in m.items()},
        rotor_thrust_demand_max_N=res.rotor_thrust_demand_max_N,
        rotor_thrust_demand_min_N=res.rotor_thrust_demand_min_N,
        servo_torque_demand_peak_Nm=list(res.servo_torque_demand_peak_Nm),
        slip_distance_m=res.slip_distance_m, min_body_clearance_m=res.min_body_clearance_m,
        final_normal_force_N=res.final_normal_force_N,
        collisions=[c["body"] for c in res.collisions], run_s=res.duration_s)


def robot_spec(robot: Robot) -> dict | None:
    """What a worker process needs to rebuild ``robot`` (plain data), or None when it
    cannot be rebuilt from a file and a design (the points then run in this process)."""
    dump = robot.design.model_dump(mode="json")
    if robot.from_design or robot.design.robot is not None:
        return {"design": dump}
    if robot.source_urdf is not None:
        return {"design": dump, "urdf": str(robot.source_urdf), "ee_frame": robot.ee_frame}
    return None


def robot_from_spec(spec: dict) -> Robot:
    """The Robot of :func:`robot_spec`."""
    design = design_from_dict(spec["design"], source="envelope")
    if "urdf" in spec:
        return load_robot(spec["urdf"], spec["ee_frame"], design)
    return robot_from_design(design)


def envelope_task(spec: dict, q_contact, states: list, options: dict) -> list[dict]:
    """Worker entry point (picklable, pure): touch-downs from ``states`` (x0, ẋ0, θ0, θ̇0)
    of the robot of ``spec`` for the task of ``options["task"]`` (its JSON dict);
    :meth:`TouchdownOutcome.to_dict` of each, in order."""
    robot = robot_from_spec(spec)
    opts = dict(options)
    task = Task.model_validate(opts.pop("task"))
    return [touchdown_outcome(robot, InitialState(*s), q_contact, **opts, task=task).to_dict()
            for s in states]


@dataclass(frozen=True)
class TouchdownEnvelope:
    """The envelope over ``values`` (one 1-D array per :data:`ENVELOPE_VARIABLES`, SI).

    ``feasible``, ``first_cause`` ('' where survived) and ``margin`` have the grid's shape
    (ẋ0, θ0, θ̇0); ``points`` every :class:`TouchdownOutcome` in grid order (C order);
    ``cause_counts`` how many points show each cause (every cause that holds, first or
    not); ``static_causes`` what the statics at rest rule out for every point;
    ``wall_time_s``, ``executor``, ``workers``: how it ran."""

    variables: tuple
    values: tuple
    feasible: np.ndarray
    first_cause: np.ndarray
    margin: np.ndarray
    points: list
    feasible_fraction: float
    cause_counts: dict
    static_causes: list
    duration_s: float
    contact_config_rad: list
    friction_coefficient: float
    desired_force_N: float
    wall_time_s: float
    executor: str
    workers: int

    def to_dict(self) -> dict:
        return dataclass_dict(self)

    @property
    def best(self) -> TouchdownOutcome:
        """The point with the largest margin."""
        return self.points[int(np.argmax(self.margin.ravel()))]


def _axes(grid, ranges) -> list[np.ndarray]:
    counts = (grid,) * 3 if isinstance(grid, int) else tuple(grid)
    if len(counts) != 3 or any(isinstance(c, bool) or not isinstance(c, int | np.integer)
                               or c < 1 for c in counts):
        raise InvalidValue("grid", grid, "must be a whole number >= 1, or three of them "
                           "(xdot0, theta0, thetadot0)")
    if math.prod(counts) > MAX_POINTS:
        raise InvalidValue("grid", grid, f"at most {MAX_POINTS} touch-downs in all")
    rng = dict(DEFAULT_RANGES)
    for k, v in (ranges or {}).items():
        if k not in ENVELOPE_VARIABLES:
            raise InvalidValue("ranges", k, "choose from xdot0, theta0, thetadot0")
        rng[k] = (float(v[0]), float(v[1]))
    axes = []
    for name, n in zip(ENVELOPE_VARIABLES, counts, strict=True):
        lo, hi = rng[name]
        if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi or (n > 1 and lo == hi):
            raise InvalidValue(f"range of {name}", f"{lo}:{hi}", "need finite lo < hi")
        if name == "theta0" and not max(abs(lo), abs(hi)) < 0.5 * math.pi:
            raise InvalidValue("range of theta0", f"{lo}:{hi}", "must lie within "
                               "(-pi/2, pi/2) rad")
        axes.append(np.linspace(lo, hi, n) if n > 1 else np.array([0.5 * (lo + hi)]))
    return axes


def run_envelope(robot: Robot, grid=DEFAULT_GRID, ranges: dict | None = None,
                 q_contact=None, duration_s: float = ENVELOPE_DURATION_S,
                 friction_coefficient: float | None = None,
                 desired_force_N: float | None = None, workers: int | None = None,
                 dask: str | None = None, runner=None,
                 progress: Callable[[int, int], None] | None = None, *, task: Task
                 ) -> TouchdownEnvelope:
    """Run the envelope (module docstring): ``grid`` points per axis (one number or three),
    ``ranges`` {variable: (lo, hi)} over :data:`DEFAULT_RANGES`, the contact configuration
    ``q_contact`` (rad; None: the contact pose), ``task``'s (the caller's) force and
    friction unless given, its trigger and clearance. ``runner(workers, dask)``: a context
    manager giving an object whose
    ``map(tasks, progress)`` runs (function, arguments) tasks and whose ``name`` and
    ``workers`` say where (:func:`amdesign.optimize.execution.runner`); None runs every
    point here. ``workers`` processes (None: every core), ``dask`` ('local' or a scheduler
    address) go to it; ``progress(done, total)`` is called in this process."""
    axes = _axes(grid, ranges)
    if workers is not None and (isinstance(workers, bool) or workers < 1):
        raise InvalidValue("workers", workers, "must be a whole number >= 1")
    q_c = [float(v) for v in contact_configuration(robot, q_contact)]
    grid_pts = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    states = [(CASE_A.x0, float(a), float(b), float(c)) for a, b, c in grid_pts]
    options = {"duration_s": float(duration_s), "friction_coefficient": friction_coefficient,
               "desired_force_N": desired_force_N}
    t0 = time.perf_counter()
    probe = run_touchdown(robot, InitialState(*states[0]), 0.004, "force", desired_force_N,
                          q_c, friction_coefficient=friction_coefficient,
                          task=task)  # checks inputs
    spec = robot_spec(robot)
    n = min(workers or (os.cpu_count() or 1), len(states))
    if spec is None or runner is None or (n <= 1 and dask is None):
        rows = []
        for k, s in enumerate(states):
            rows.append(touchdown_outcome(robot, InitialState(*s), q_c, **options,
                                          task=task).to_dict())
            if progress:
                progress(k + 1, len(states))
        executor, used = "in-process", 1
    else:
        size = max(1, min(8, len(states) // max(1, 4 * n)))
        chunks = [states[i:i + size] for i in range(0, len(states), size)]
        with runner(n, dask) as run:
            job = {**options, "task": task.model_dump(mode="json")}
            parts = run.map([(envelope_task, (spec, q_c, c, job)) for c in chunks],
                            (lambda k, _: progress(min(k * size, len(states)), len(states)))
                            if progress else None)
            executor, used = run.name, run.workers
        rows = [r for part in parts for r in part]
    points = [TouchdownOutcome(**r) for r in rows]
    shape = tuple(a.size for a in axes)
    counts: dict = {}
    for p in points:
        for c in p.causes:
            counts[c] = counts.get(c, 0) + 1
    feasible = np.array([p.feasible for p in points]).reshape(shape)
    return TouchdownEnvelope(
        variables=ENVELOPE_VARIABLES, values=tuple(axes), feasible=feasible,
        first_cause=np.array([p.first_cause or "" for p in points], dtype=object).reshape(shape),
        margin=np.array([p.margin for p in points]).reshape(shape), points=points,
        feasible_fraction=float(feasible.mean()),
        cause_counts={str(c): counts[str(c)] for c in Cause if str(c) in counts},
        static_causes=list(probe.static_causes), duration_s=float(duration_s),
        contact_config_rad=q_c, friction_coefficient=float(probe.friction_coefficient),
        desired_force_N=float(probe.desired_force_N),
        wall_time_s=time.perf_counter() - t0, executor=executor, workers=int(used))
