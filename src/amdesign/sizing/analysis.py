"""The sizing stage end to end: torques, servo check, capacity, mass budget, selection.

One call, :func:`size_robot`, returns a frozen :class:`SizingReport` (``to_dict`` for
JSON) from what the assessment's earlier stages computed: the load case, the application
space (:mod:`amdesign.workspace.application`, at the contact equilibrium) with its
torques, the contact pose (:mod:`amdesign.contact`) and the whole workspace's samples
(seeded, uniform in the joint limits) for the workspace-wide check.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from amdesign.contact import ContactPose, Scorer, margins
from amdesign.errors import AmdesignError
from amdesign.results import dataclass_dict
from amdesign.robot import Robot
from amdesign.sizing.capacity import Capacity, force_capacity
from amdesign.sizing.loads import BatchStatics, LoadCase, TorqueSet, gravity_vector, torques
from amdesign.sizing.rating import (
    HeatSizing,
    JointSizing,
    Rating,
    check_joints,
    heat_check,
    ratings,
    worst_case,
    worst_of,
)
from amdesign.sizing.selection import Selection, select_servos
from amdesign.sizing.selection_model import Duty
from amdesign.task import Task
from amdesign.workspace.application import ApplicationSpace


@dataclass(frozen=True)
class AppSpaceSummary:
    """The application space a sizing run searched (issue 15: typed, not a dict).

    size: configurations, ``sampled`` of them from the samples (the rest the region
    grid's points); samples, seed: how they were drawn; tool_tol_rad: orientation
    tolerance, rad; body_pitch_rad: the attitude's pitch, rad; attitude: "contact" or
    "level"; source: the constraints in words.
    """

    size: int
    sampled: int
    samples: int
    seed: int
    tool_tol_rad: float
    body_pitch_rad: float
    attitude: str
    source: str

    def to_dict(self) -> dict:
        return dataclass_dict(self)

    @classmethod
    def of(cls, application: ApplicationSpace) -> AppSpaceSummary:
        """The summary of an application space."""
        cons = application.constraints
        tol = cons.orientation_tolerance_rad
        where = (f"at the contact equilibrium (body pitch {cons.pitch_rad:.3f} rad)"
                 if cons.attitude == "contact" else "with the body level")
        return cls(
            size=application.size, sampled=application.sampled,
            samples=application.samples, seed=application.seed,
            tool_tol_rad=float(tol), body_pitch_rad=float(cons.pitch_rad),
            attitude=cons.attitude,
            source=(f"application space {where}: tool axis within {tol:.3f} rad of "
                    "the wall normal in the world, thrusts within limits, no collision with "
                    "the vehicle or rotor disks, tool tip ahead of the propeller tips by the "
                    "clearance; sampled plus region-grid configurations"))


@dataclass(frozen=True)
class MassBudget:
    """Arm mass against the platform's payload limit (kg)."""

    arm_kg: float
    payload_limit_kg: float
    margin_kg: float
    ok: bool

    def to_dict(self) -> dict:
        return dataclass_dict(self)


def mass_budget(robot: Robot) -> MassBudget:
    """Arm mass (robot.arm_mass_kg) vs design.platform.payload_limit_kg."""
    arm = float(robot.arm_mass_kg)
    limit = float(robot.design.platform.payload_limit_kg)
    return MassBudget(arm_kg=arm, payload_limit_kg=limit, margin_kg=limit - arm,
                      ok=bool(arm <= limit))


@dataclass(frozen=True)
class DutySummary:
    """The duty cycle the heat check takes: ``press_s`` of every ``cycle_s`` pressing at the
    contact pose, the rest holding ``rest_config_rad`` with the body level (rad; ``rest``
    says which pose that is)."""

    press_s: float
    cycle_s: float
    duty: float
    rest: str
    rest_config_rad: list[float]

    def to_dict(self) -> dict:
        return dataclass_dict(self)


def duty_of(task: Task, contact_q: np.ndarray) -> tuple[DutySummary, Duty]:
    """The task's duty cycle at the contact pose ``contact_q`` (rad): its summary and the
    selection's :class:`~amdesign.sizing.selection_model.Duty`."""
    rest = contact_q if task.rest_config_rad is None else np.asarray(task.rest_config_rad,
                                                                     dtype=float)
    if rest.size != contact_q.size:
        raise AmdesignError(f"task.rest_config_rad has {rest.size} joint values; the arm has "
                            f"{contact_q.size}")
    summary = DutySummary(press_s=float(task.press_s), cycle_s=float(task.cycle_s),
                          duty=float(task.duty),
                          rest="the contact pose" if task.rest_config_rad is None
                          else "task.rest_config_rad",
                          rest_config_rad=[float(v) for v in rest])
    return summary, Duty(contact_q, rest, float(task.duty))


def rest_torques(robot: Robot, q_rest: np.ndarray, engine: BatchStatics) -> np.ndarray:
    """|Gravity torque| (nq,) N·m holding ``q_rest`` (rad) with the body level."""
    b = engine.compute(np.asarray(q_rest, dtype=float)[None, :],
                       gravity=np.asarray(engine.g_vec, dtype=float))
    return np.abs(b.gravity[0])


def pose_scorer(robot: Robot, task: Task, engine: BatchStatics) -> Scorer:
    """The contact-pose rule's margins for ``robot`` pressing ``task``
    (:func:`amdesign.contact.margins`): its peak and continuous ratings, the safety factor
    and the duty cycle, the rest torque held at each candidate (the rest pose is the
    contact pose) or at ``task.rest_config_rad``, body level."""
    r = ratings(robot)
    fixed = None if task.rest_config_rad is None else rest_torques(
        robot, np.asarray(task.rest_config_rad, dtype=float), engine)

    def score(Q: np.ndarray, total: np.ndarray) -> tuple[np.ndarray, bool]:
        if fixed is not None:
            rest = fixed
        else:
            b = engine.compute(Q, gravity=np.asarray(engine.g_vec, dtype=float))
            rest = np.abs(b.gravity)
        return margins(total, r.peak_Nm, r.safety_factor, r.continuous_Nm, rest, task.duty)

    return score


@dataclass(frozen=True)
class SizingReport:
    """Everything `amdesign size` reports. Torques N·m, forces N, masses kg, angles rad.

    ``joints`` is the check at ``config_rad`` (mode "config") or, in mode "worst_case", per
    joint at its worst application-space configuration (each entry carries its own
    ``config_rad``). ``contact_joints`` is the check at the contact pose
    (``contact_config_rad``, :mod:`amdesign.contact`), where the capacity is evaluated too.
    ``workspace_joints`` is the same over the whole sampled workspace.
    ``application_joints`` (mode "config": a given contact pose) is the worst case over the
    application space that the default pose's sizing checks, shown beside the given pose's
    check (None otherwise: in mode "worst_case" it is ``joints``). Margins are peak
    rating / required (no safety factor); a joint passes the peak check when its margin >=
    ``safety_factor``. ``heat`` is each joint's heat check over ``duty`` (RMS torque within
    the continuous rating). ``joint_units``: each joint's value and effort units
    ({name: {"value": "rad" or "m", "effort": "N·m" or "N"}}): the ``_rad`` and ``_Nm``
    keys of a prismatic joint's rows hold m and N.
    """

    robot: str
    mode: str
    load: LoadCase
    config_rad: list[float]
    contact_config_rad: list[float]
    contact_rule: str
    wall_normal_at_config: list[float]
    joints: list[JointSizing]
    contact_joints: list[JointSizing]
    workspace_joints: list[JointSizing] | None
    rating_source: str
    safety_factor: float
    application_space: AppSpaceSummary
    capacity: Capacity
    mass_budget: MassBudget
    selection: Selection | None
    heat: list[HeatSizing]
    duty: DutySummary
    application_joints: list[JointSizing] | None = None
    joint_units: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        d = dataclass_dict(self)
        if self.selection is None:
            d.pop("selection")
        return d


def _worst_joints(robot: Robot, configs: np.ndarray, load: LoadCase, rating: Rating,
                  engine: BatchStatics) -> tuple[list[JointSizing], np.ndarray]:
    w = worst_case(robot, configs, load, rating.torque_Nm, engine)
    joints = check_joints(robot, rating, w.q, w.contact, w.gravity, w.total)
    return joints, configs[w.binding_index]


def _at(robot: Robot, q: np.ndarray, load: LoadCase, rating: Rating, engine: BatchStatics
        ) -> list[JointSizing]:
    ts = torques(robot, q[None, :], load, engine)
    rows = np.repeat(q[None, :], robot.nq, axis=0)
    return check_joints(robot, rating, rows, ts.contact[0], ts.gravity[0], ts.total[0])


def size_robot(robot: Robot, task: Task, load: LoadCase, application: ApplicationSpace,
               contact: ContactPose, app_torques: TorqueSet | None,
               workspace_Q: np.ndarray | None, select: bool = False,
               engine: BatchStatics | None = None, cross_check: bool = True) -> SizingReport:
    """Size the servos for ``load`` (the load case of ``task``) and ``task``'s duty cycle.

    A given contact pose (``contact.rule == "given"``): at that configuration (mode
    "config"). An empty application space: at the contact pose's fallback (mode "contact";
    the verdict FAILs the empty space and that pose). Otherwise per joint at its worst
    configuration of ``application`` (``app_torques`` their torques at ``load``; mode
    "worst_case") and of ``workspace_Q`` (the whole workspace, (N, nq) rad), with the check
    at the contact pose beside them. ``select`` adds the MILP servo selection over the same
    configurations as the joint table.
    """
    engine = engine or BatchStatics(robot)
    rating = ratings(robot)
    sf = rating.safety_factor
    app = application.configs
    contact_q = np.asarray(contact.config_rad, dtype=float)
    ws_joints = app_joints = None
    if contact.rule == "given" or app.shape[0] == 0:
        joints = _at(robot, contact_q, load, rating, engine)
        cfg, sel_set = contact_q, contact_q[None, :]
        mode = "config" if contact.rule == "given" else "contact"
        if mode == "config" and app.shape[0] and app_torques is not None:
            # what the default pose's sizing would check, beside the given pose's check
            w = worst_of(app_torques, rating.torque_Nm)
            app_joints = check_joints(robot, rating, w.q, w.contact, w.gravity, w.total)
        if mode == "config" and workspace_Q is not None and workspace_Q.shape[0]:
            ws_joints, _ = _worst_joints(robot, workspace_Q, load, rating, engine)
    else:
        w = worst_of(app_torques, rating.torque_Nm)
        joints = check_joints(robot, rating, w.q, w.contact, w.gravity, w.total)
        cfg = app[w.binding_index]
        if workspace_Q is not None and workspace_Q.shape[0]:
            ws_joints, _ = _worst_joints(robot, workspace_Q, load, rating, engine)
        sel_set = app
        mode = "worst_case"
    contact_joints = _at(robot, contact_q, load, rating, engine)
    duty_summary, duty = duty_of(task, contact_q)
    press = np.array([j.torque_total_Nm for j in contact_joints])
    heat = heat_check(robot, rating, press, rest_torques(robot, duty.rest_config_rad, engine),
                      task.press_s, task.cycle_s)
    capacity = force_capacity(robot, contact_q, load, configs=app if app.shape[0] else None,
                              engine=engine, cross_check=cross_check)
    budget = mass_budget(robot)
    units = robot.joint_units
    selection = select_servos(robot, sel_set, load, engine=engine, duty=duty) if select \
        else None
    return SizingReport(
        robot=robot.name, mode=mode, load=load, config_rad=[float(x) for x in cfg],
        contact_config_rad=[float(x) for x in contact_q], contact_rule=contact.description,
        wall_normal_at_config=[float(x) for x in load.wall_normal_body], joints=joints,
        contact_joints=contact_joints,
        workspace_joints=ws_joints, rating_source=rating.source, safety_factor=sf,
        application_space=AppSpaceSummary.of(application),
        capacity=capacity, mass_budget=budget, selection=selection, heat=heat,
        duty=duty_summary, application_joints=app_joints,
        joint_units={n: {"value": units.value(i), "effort": units.effort(i)}
                     for i, n in enumerate(robot.joint_names)},
    )


@dataclass(frozen=True)
class TorqueMapData:
    """Inputs of the torque maps: tip positions (N, 3) m, base (3,) m, totals (N, nq) N·m,
    the peak ratings (nq,) N·m and the safety factor (the limit is peak / SF)."""

    tip_m: np.ndarray
    base_m: np.ndarray
    total_Nm: np.ndarray
    peak_Nm: np.ndarray
    safety_factor: float


def torque_map_data(robot: Robot, configs, load: LoadCase,
                    engine: BatchStatics | None = None) -> TorqueMapData:
    """Tool-tip positions and total torques over a configuration set, for the figures."""
    engine = engine or BatchStatics(robot)
    b = engine.compute(configs, gravity=gravity_vector(engine, load))
    ts = torques(robot, configs, load, engine)
    rating = ratings(robot)
    return TorqueMapData(tip_m=b.ee_pos, base_m=b.joint_pos[0, 1], total_Nm=ts.total,
                         peak_Nm=rating.peak_Nm, safety_factor=rating.safety_factor)
