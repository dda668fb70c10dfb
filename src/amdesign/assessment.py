"""One assessment: a vehicle, a task and the analyses that answer it, each computed once.

``assess(vehicle, task, options)`` returns an :class:`Assessment` whose stages are typed
results computed on first use, each from the stages before it, in one order:

    application space -> contact pose -> load case -> sizing | statics | simulations
                                                                            -> verdict

Every command and every report section is a view of one Assessment: it reads stages and
prints or writes them; it never calls the analyses in its own order, never computes and
never judges (findings come from :meth:`Assessment.findings`, i.e. :mod:`amdesign.verdict`).
Every stage answers the same :class:`~amdesign.task.Task`: no stage keeps its own contact
pose, friction, force, wall or gravity. SI units throughout.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from amdesign.assess_options import AssessOptions
from amdesign.assessment_3d import WholeBodyStages
from amdesign.assumptions import assumptions
from amdesign.contact import ContactPose, contact_pose
from amdesign.equilibrium import Equilibrium, contact_attitude, contact_equilibrium
from amdesign.errors import AmdesignError, DesignError
from amdesign.fullsystem.cases import CASE_A, CASE_B, InitialState
from amdesign.fullsystem.planar.params import PlanarParams, planar_params, statics_notes
from amdesign.fullsystem.planar.simulate import simulate
from amdesign.fullsystem.planar.summary import SimulationResult
from amdesign.fullsystem.planar.sweep import SweepResult, run_sweep
from amdesign.fullsystem.planar.transition import TransitionResult, free_flight_to_contact
from amdesign.robot import Robot
from amdesign.sizing.analysis import (
    MassBudget,
    SizingReport,
    duty_of,
    mass_budget,
    pose_scorer,
    size_robot,
)
from amdesign.sizing.fixes import Fixes, ServoFix, fixes
from amdesign.sizing.loads import BatchStatics, LoadCase, TorqueSet, make_load_case, torques
from amdesign.sizing.loads import workspace_configs as uniform_configs
from amdesign.sizing.rating import JointSizing, size_at_config
from amdesign.sizing.selection import Selection, select_servos, with_servos
from amdesign.statics import StaticsResult, solve_statics
from amdesign.task import Task, spring_limit_N, task_fit_problem
from amdesign.verdict import (
    FAIL,
    WARN,
    Finding,
    Verdict,
    findings,
    verdict,
)
from amdesign.workspace.analysis import WorkspaceResult, analyse_workspace
from amdesign.workspace.application import ApplicationSpace, application_space

CASES: dict[str, InitialState] = {"a": CASE_A, "b": CASE_B}
"""The paper's touch-down states, by name."""

FIXABLE = ("servo_margin", "servo_margin_contact", "servo_heat", "force_capacity")
"""The finding codes whose FAIL gets computed fixes."""

NOT_FIX = frozenset({"contact_model"})
"""WARN codes a servo fix's re-check leaves out of its warnings: caveats of the inputs (where
the planar model's numbers come from), there with or without the fix."""

SCOPES = ("workspace", "contact", "servos", "sizing", "statics", "simulations")
"""What a view can ask the verdict about (a command its own analyses, the report all);
"servos" is the servo check at the contact pose alone, for the views that do not size."""

SCOPE_WORDS = {"workspace": "the workspace",
               "sizing": "the servos over the application space (nor their heat)",
               "statics": "the statics", "simulations": "the simulations"}
"""The scopes a verdict without them names as not checked (the contact pose and the
servos there are parts of the others)."""


@dataclass(frozen=True)
class Assessment(WholeBodyStages):
    """A vehicle and a task, and every stage that answers the task (on first use, once).

    Build it with :func:`assess`. Stages are read as attributes (``a.sizing``); each is a
    frozen result with ``to_dict()``. :meth:`findings` gives the verdict over the stages a
    view asks about.
    """

    vehicle: Robot
    task: Task
    options: AssessOptions = field(default_factory=AssessOptions)
    progress: Callable[[str], None] | None = field(default=None, compare=False, repr=False)
    """Called with the name of each step of a long stage as it starts (a progress bar)."""
    sweep_progress: Callable[[float], None] | None = field(default=None, compare=False,
                                                           repr=False)
    """Called with the workspace sweep's done fraction as it merges blocks."""
    overrides: tuple[str, ...] = ()
    """What the command line changed from the design file, in the user's words (for the
    assumptions; no stage reads it)."""

    # --- the application space and the workspace -------------------------------------

    @cached_property
    def attitude(self) -> tuple[np.ndarray, float]:
        """The body attitude pressing the task: (R_body_world (3, 3), pitch rad)."""
        return contact_attitude(self.vehicle, self.task)

    @cached_property
    def application(self) -> ApplicationSpace:
        """The application space at the assessment's attitude (computed once)."""
        o = self.options
        return application_space(self.vehicle, self.task, o.samples, o.seed,
                                 o.attitude, sampler=o.sampler)

    @cached_property
    def workspace(self) -> WorkspaceResult:
        """Reach, section, volume, CoG shift; the application statistics of
        :attr:`application`."""
        o = self.options
        return analyse_workspace(self.vehicle, self.task, samples=o.samples,
                                 seed=o.seed, sampler=o.sampler, progress=self.progress,
                                 sweep_progress=self.sweep_progress,
                                 attitude=o.attitude, application=self.application)

    # --- the contact pose and the load case ------------------------------------------

    @cached_property
    def load(self) -> LoadCase:
        """The task's load case at the sizing attitude."""
        return make_load_case(self.vehicle, self.task, self.options.attitude)

    @cached_property
    def statics_engine(self) -> BatchStatics:
        """The batched kinematics and statics every torque stage shares."""
        return BatchStatics(self.vehicle)

    @cached_property
    def application_torques(self) -> TorqueSet:
        """The torques of every application-space configuration at the load case."""
        return torques(self.vehicle, self.application.configs, self.load, self.statics_engine)

    def torques_at(self, configs: np.ndarray) -> np.ndarray:
        """Worst-case total torques (N, nq) N·m of ``configs`` (N, nq) rad at the load case."""
        return torques(self.vehicle, configs, self.load, self.statics_engine).total

    @cached_property
    def contact(self) -> ContactPose:
        """The one contact pose (:mod:`amdesign.contact`)."""
        return contact_pose(self.application, self.application_torques.total, self.torques_at,
                            pose_scorer(self.vehicle, self.task, self.statics_engine),
                            self.options.config_rad)

    @property
    def contact_config(self) -> np.ndarray:
        """The contact pose's configuration, rad."""
        return np.asarray(self.contact.config_rad, dtype=float)

    @cached_property
    def equilibrium(self) -> Equilibrium:
        """The vehicle's static equilibrium at the contact pose."""
        return contact_equilibrium(self.vehicle, self.task, self.contact_config)

    # --- sizing --------------------------------------------------------------------

    @cached_property
    def sizing(self) -> SizingReport:
        """Servo torques, margins, force capacity, mass budget (and selection)."""
        o = self.options
        ws = uniform_configs(self.vehicle, o.samples, o.seed) if o.workspace_servo_check \
            and self.application.size else None
        return size_robot(self.vehicle, self.task, self.load, self.application, self.contact,
                          self.application_torques, ws, o.select, self.statics_engine,
                          cross_check=o.cross_check)

    @cached_property
    def contact_servos(self) -> list[JointSizing]:
        """The servo check at the contact pose alone (no worst case over a set)."""
        return size_at_config(self.vehicle, self.contact_config, self.load)

    @cached_property
    def mass_budget(self) -> MassBudget:
        """Arm mass against the platform's payload limit."""
        return mass_budget(self.vehicle)

    # --- statics and the planar contact models ----------------------------------------

    @cached_property
    def statics(self) -> StaticsResult:
        """Pitch and thrusts against the contact force at the contact pose; the largest
        force held (the one contact equilibrium over a force range)."""
        o = self.options
        return solve_statics(self.vehicle, self.task, self.contact_config,
                             o.statics_max_force_N, o.statics_points)

    @cached_property
    def planar(self) -> PlanarParams:
        """The planar contact model's parameters at the contact pose."""
        return planar_params(self.vehicle, self.task, self.contact_config,
                             self.contact.in_application_space)

    def simulation(self, initial: InitialState = CASE_A, controller: str = "paper",
                   model: str = "xz", duration_s: float = 3.0) -> SimulationResult:
        """A planar touch-down run from ``initial`` (the paper's :data:`CASES` or any
        state) under ``controller`` on ``model`` ("xz" or "paper"), remembered by its
        arguments."""
        key = ("simulation", initial, controller, model, float(duration_s))
        if key not in self._runs:
            self._runs[key] = simulate(self.planar, initial, controller,
                                       duration_s=duration_s, model=model)
        return self._runs[key]

    def free_flight(self, controller: str = "paper", model: str = "xz",
                    duration_s: float = 6.0, noise_N: float = 0.3, seed: int = 0
                    ) -> TransitionResult:
        """Free flight to contact: the approach, the force trigger (on a seeded noisy
        signal) and the hand-over, with the tool's pitch and the joint limits of the
        contact pose; remembered by its arguments. The report and ``simulate
        --from-free-flight`` both read this."""
        key = ("free_flight", controller, model, float(duration_s), float(noise_N), int(seed))
        if key not in self._runs:
            self._runs[key] = free_flight_to_contact(
                self.vehicle, self.planar, controller, duration_s=duration_s,
                noise_N=noise_N, seed=seed, model=model, tool_axis=self.task.tool_axis)
        return self._runs[key]

    def feasibility(self, variables: tuple[str, str] = ("theta0", "thetadot0"),
                    grid: int | None = None, ranges: dict | None = None,
                    base: InitialState = CASE_A, controller: str = "paper",
                    duration_s: float = 3.0, model: str = "xz",
                    progress: Callable[[float], None] | None = None) -> SweepResult:
        """The touch-down feasibility map over two initial-state ``variables`` (``grid``
        per axis, default the options'), remembered by its arguments."""
        grid = self.options.sweep_grid if grid is None else int(grid)
        key = ("feasibility", tuple(variables), grid, tuple(sorted((ranges or {}).items())),
               base, controller, float(duration_s), model)
        if key not in self._runs:
            self._runs[key] = run_sweep(self.planar, tuple(variables), grid, ranges, base,
                                        controller, duration_s=duration_s, progress=progress,
                                        model=model)
        return self._runs[key]

    @cached_property
    def _runs(self) -> dict:
        return {}

    # --- what would make a failing check pass ----------------------------------------

    @cached_property
    def fixes(self) -> Fixes:
        """Break-even values of the deciding assumptions for each failing servo check, the
        largest force this build holds, the longest press per cycle."""
        sz = self.sizing
        Q = self.application.configs if sz.mode == "worst_case" else self.contact_config[None]
        return fixes(self.vehicle, self.task, sz, Q, self.statics_engine)

    @cached_property
    def selection(self) -> Selection:
        """The lightest catalogue servos that pass both servo checks over the sizing's
        configurations (the sizing's own selection when it ran one)."""
        if self.sizing.selection is not None:
            return self.sizing.selection
        sz = self.sizing
        Q = self.application.configs if sz.mode == "worst_case" else self.contact_config[None]
        _, duty = duty_of(self.task, self.contact_config)
        return select_servos(self.vehicle, Q, self.load, engine=self.statics_engine,
                             duty=duty)

    @cached_property
    def servo_fix(self) -> ServoFix:
        """The lightest passing servos and the design they make, assessed anew (its arm
        mass, CoG shift, application space, the FAILs left and its WARNs, the
        whole-workspace servo check's among them; without the cvxpy cross-check, which
        gives no finding of its own)."""
        sel = self.selection
        if not sel.feasible:
            return ServoFix([], None, None, None, [], sel.message)
        built = with_servos(self.vehicle, sel.servos)
        b = Assessment(built, self.task, replace(self.options, select=False, cross_check=False))
        again = b.findings(("workspace", "contact", "sizing", "statics"))
        ws = b.workspace.summary
        return ServoFix(list(sel.servos), float(built.arm_mass_kg), ws.cog_shift_max_m,
                        ws.application_space.area_m2,
                        [f.message for f in again if f.level == FAIL], sel.message,
                        [f.message for f in again if f.level == WARN and f.code not in NOT_FIX],
                        [f.subject for f in again if f.level == WARN and f.code not in NOT_FIX])

    # --- the verdict ----------------------------------------------------------------

    def findings(self, scope: tuple[str, ...] = SCOPES,
                 simulations: dict[str, SimulationResult] | None = None,
                 captions: dict[str, str] | None = None, scenario_3d: bool = False
                 ) -> list[Finding]:
        """The verdict (:func:`amdesign.verdict.findings`) over the stages in ``scope``
        (any of :data:`SCOPES`), over ``simulations`` {key: run} with their ``captions``
        and, with ``scenario_3d`` and "simulations" in ``scope``, over the default 3-D
        scenario (:meth:`scenario_3d`; its feasibility and each servo's dynamic peak
        against its peak rating; nothing when the 3-D model does not simulate the task's
        wall)."""
        unknown = set(scope) - set(SCOPES)
        if unknown:
            raise AmdesignError(f"scope {sorted(unknown)}: allowed are {', '.join(SCOPES)}")
        ee = self.vehicle.design.end_effector
        runs = "simulations" in scope and simulations is not None
        return findings(
            task=self.task,
            workspace=self.workspace.summary if "workspace" in scope else None,
            contact=self.contact if "contact" in scope else None,
            sizing=self.sizing if "sizing" in scope else None,
            contact_servos=(self.contact_servos, self.vehicle.design.arm.safety_factor)
            if "servos" in scope and "sizing" not in scope else None,
            statics=self.statics if "statics" in scope else None,
            simulations=simulations if "simulations" in scope else None,
            # the planar model's notes: where its numbers (the statics' too: L, T_max) come
            # from, read from the model only for the runs given; the statics' share from
            # the robot alone (a robot the planar model refuses keeps them, and a verdict
            # without runs, such as a report that does not fly, is not refused with it)
            planar=self.planar if runs else None,
            statics_notes=statics_notes(self.vehicle)
            if "statics" in scope and not runs else None,
            captions=captions,
            runs_3d=self.findings_3d(self.scenario_3d())
            if scenario_3d and "simulations" in scope and self.simulates_3d else None,
            tool_limit_N=spring_limit_N(ee.preload_N, ee.stiffness_N_per_m, ee.travel_m),
            units=self.vehicle.joint_units)

    def verdict(self, scope: tuple[str, ...] = SCOPES,
                simulations: dict[str, SimulationResult] | None = None,
                captions: dict[str, str] | None = None, with_fixes: bool = True,
                scenario_3d: bool = False) -> Verdict:
        """The verdict over ``scope`` (and the default 3-D scenario with ``scenario_3d``,
        :meth:`findings`): the headline, the FAILs grouped per subject, the assumptions it
        rests on and, for failing servo checks (``with_fixes``), what would make them pass
        (break-even values; the lightest passing servos, re-assessed)."""
        items = self.findings(scope, simulations, captions, scenario_3d)
        sized = "sizing" in scope or "servos" in scope
        failing = any(f.level == FAIL and f.code in FIXABLE for f in items)
        fx = self.fixes if (with_fixes and sized and failing) else None
        sf = self.servo_fix if (with_fixes and sized and failing) else None
        unchecked = tuple(w for k, w in SCOPE_WORDS.items() if k not in scope)
        rests_on = assumptions(self.vehicle, self.task, self.overrides, fx, servos=sized,
                               heat="sizing" in scope,
                               sizing=self.sizing if "sizing" in scope else None)
        return verdict(items, rests_on, fx, sf, unchecked)


def assess(vehicle: Robot, task: Task | None = None, options: AssessOptions | None = None,
           progress: Callable[[str], None] | None = None,
           sweep_progress: Callable[[float], None] | None = None,
           overrides: tuple[str, ...] = ()) -> Assessment:
    """The assessment of ``vehicle`` pressing ``task`` (default: its design's task).

    Raises DesignError when the task does not fit the vehicle's compliant end-effector (a
    force at or beyond its end stop, a trigger above the force)."""
    task = vehicle.design.task if task is None else task
    ee = vehicle.design.end_effector
    problem = task_fit_problem(task, ee.preload_N, ee.stiffness_N_per_m, ee.travel_m)
    if problem is not None:
        raise DesignError(f"task: {problem}")
    return Assessment(vehicle, task, options or AssessOptions(), progress, sweep_progress,
                      tuple(overrides))
