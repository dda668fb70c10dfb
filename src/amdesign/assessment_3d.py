"""The 3-D whole-body stages of an :class:`~amdesign.assessment.Assessment`.

The whole-body runs (scenario, touch-downs), the static equilibrium at rest, the friction
study, the touch-down envelope and the gentlest approach, each at the assessment's contact
pose pressing its task; runs are remembered by their arguments (the envelope and the
approach, which take a runner, are not). Views (the report, ``simulate --model 3d``) read
these and never run the 3-D model themselves. SI units throughout.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace

from amdesign.equilibrium import hover_margin_N
from amdesign.formatting import angles, number
from amdesign.fullsystem.cases import CASE_A, InitialState
from amdesign.fullsystem.wholebody.approach import Approach, gentlest_approach
from amdesign.fullsystem.wholebody.contact import simulated_wall
from amdesign.fullsystem.wholebody.envelope import (
    DEFAULT_GRID,
    ENVELOPE_DURATION_S,
    TouchdownEnvelope,
    run_envelope,
)
from amdesign.fullsystem.wholebody.equilibrium import Equilibrium3D
from amdesign.fullsystem.wholebody.explain import FrictionStudy, friction_study
from amdesign.fullsystem.wholebody.scenario import (
    Scenario,
    Scenario3DResult,
    rest_equilibrium,
    run_scenario,
)
from amdesign.fullsystem.wholebody.touchdown import run_touchdown
from amdesign.verdict import Finding, envelope_findings, run_3d_findings, run_3d_words
from amdesign.workspace.summary import empty_reason


class WholeBodyStages:
    """The 3-D stages (a mixin of :class:`~amdesign.assessment.Assessment`: it reads
    ``vehicle``, ``task``, ``contact``, ``contact_config``, ``workspace`` and the ``_runs``
    memo), and whether the runs that start from flight apply at all."""

    @property
    def simulates_3d(self) -> bool:
        """Whether the 3-D model simulates the task's wall (else its runs are refused)."""
        return simulated_wall(self.task.wall_normal)

    @property
    def hover_margin_N(self) -> float:
        """The vehicle's thrust margin hovering at the contact pose (N; < 0: it cannot),
        remembered."""
        if "hover_margin_N" not in self._runs:
            self._runs["hover_margin_N"] = hover_margin_N(self.vehicle, self.contact_config)
        return self._runs["hover_margin_N"]

    @property
    def flies(self) -> bool:
        """Whether the vehicle can hover at the contact pose."""
        return self.hover_margin_N >= 0.0

    @property
    def touches(self) -> bool:
        """Whether the tool can touch the wall ahead of the rotors, facing it: the contact
        pose is in the application space, or the space is not empty (a ``--config`` the
        user gave outside it still runs: its runs say what it breaks). False when no pose
        reaches the wall so: the contact pose is then a fallback (the neutral pose)."""
        return bool(self.contact.in_application_space) or not empty_reason(
            self.workspace.summary.application_space)

    @property
    def runs_in_flight(self) -> bool:
        """Whether the runs that start from flight or from the touch apply (the report's
        in-flight sections, ``simulate --model 3d``): the vehicle hovers at the contact
        pose and the tool can touch the wall there."""
        return self.flies and self.touches

    def not_flown(self) -> str | None:
        """Why the in-flight runs do not apply, in one clause (None: they do): the hover's
        thrust margin (the runs start from flight), or why no pose touches the wall (they
        start from that touch). The report's 'Not run' and ``simulate --model 3d`` say it."""
        if not self.flies:
            limit = self.vehicle.design.platform.thrust_limit_N
            return (f"the vehicle cannot hover with the arm at the contact pose "
                    f"{angles(self.contact.config_rad, units=self.vehicle.joint_units)}: a "
                    f"rotor group would need {number(-self.hover_margin_N)} N beyond its "
                    f"range, 0 to {number(limit)} N (whole vehicle "
                    f"{number(self.vehicle.total_mass_kg())} kg)")
        if not self.touches:
            why = empty_reason(self.workspace.summary.application_space)
            return (f"the tool cannot touch the wall ahead of the rotors facing it at any pose "
                    f"({why}); the contact pose "
                    f"{angles(self.contact.config_rad, units=self.vehicle.joint_units)} "
                    f"({self.contact.description}) is not a contact")
        return None

    def scenario_3d(self, scenario: Scenario | None = None) -> Scenario3DResult:
        """The 3-D scenario (hover → approach → press → hold → retract) at the contact pose
        pressing the task (``scenario`` None: the library's default, the report's and
        ``simulate --model 3d``'s), remembered by its arguments. InvalidValue on a wall the
        3-D model does not simulate."""
        sc = Scenario() if scenario is None else scenario
        key = ("scenario_3d", sc)
        if key not in self._runs:
            t = self.task
            force = t.force_N if sc.desired_force_N is None else sc.desired_force_N
            t0 = time.perf_counter()
            self._runs[key] = run_scenario(
                self.vehicle, replace(sc, desired_force_N=float(force)), self.contact_config,
                friction_coefficient=float(t.friction_coefficient),
                wall_normal=t.wall_normal,
                in_application_space=self.contact.in_application_space, task=t)
            self._runs[("wall_s", *key)] = time.perf_counter() - t0
        return self._runs[key]

    def scenario_3d_wall_s(self, scenario: Scenario | None = None) -> float:
        """The wall time the 3-D scenario took (s; run now when it has not been)."""
        self.scenario_3d(scenario)
        return self._runs[("wall_s", "scenario_3d", Scenario() if scenario is None
                           else scenario)]

    def touchdown_3d(self, initial: InitialState = CASE_A, duration_s: float = 3.0,
                     controller: str = "force") -> Scenario3DResult:
        """A 3-D touch-down from ``initial`` for ``duration_s`` s under ``controller`` at
        the contact pose pressing the task, remembered by its arguments."""
        key = ("touchdown_3d", initial, float(duration_s), controller)
        if key not in self._runs:
            t = self.task
            self._runs[key] = run_touchdown(
                self.vehicle, initial, duration_s, controller, float(t.force_N),
                self.contact_config, friction_coefficient=float(t.friction_coefficient),
                wall_normal=t.wall_normal,
                in_application_space=self.contact.in_application_space, task=t)
        return self._runs[key]

    def findings_3d(self, res: Scenario3DResult, scenario: Scenario | None = None
                    ) -> list[Finding]:
        """The verdict on a 3-D run ``res`` of this assessment (``scenario`` the one it
        ran; None: the default): :func:`amdesign.verdict.run_3d_findings` with the design's
        safety factor and the arm's joints."""
        return run_3d_findings(res, float(self.vehicle.design.arm.safety_factor),
                               run_3d_words(res, scenario), list(self.vehicle.joint_names),
                               self.vehicle.joint_units)

    def rest_3d(self, force_N: float | None = None) -> Equilibrium3D:
        """The whole body's static equilibrium at rest pressing ``force_N`` (N; None: the
        task's) at the contact pose, the arm where its servos hold it, the pad unloaded
        (no friction), remembered by its force."""
        force = float(self.task.force_N if force_N is None else force_N)
        key = ("rest_3d", force)
        if key not in self._runs:
            self._runs[key] = rest_equilibrium(self.vehicle, force, self.contact_config)
        return self._runs[key]

    def friction_study_3d(self, initial: InitialState = CASE_A,
                          duration_s: float = 3.0) -> FrictionStudy:
        """The touch-down from ``initial`` with the task's friction (:meth:`touchdown_3d`)
        and with none, and the tip's speed along the wall at its start
        (:func:`~amdesign.fullsystem.wholebody.explain.friction_study`)."""
        key = ("friction_study_3d", initial, float(duration_s))
        if key not in self._runs:
            self._runs[key] = friction_study(
                self.vehicle, initial, self.contact_config, duration_s,
                with_friction=self.touchdown_3d(initial, duration_s), task=self.task)
        return self._runs[key]

    def envelope_3d(self, grid=DEFAULT_GRID, ranges: dict | None = None,
                    duration_s: float = ENVELOPE_DURATION_S, workers: int | None = None,
                    dask: str | None = None, runner=None,
                    progress: Callable[[int, int], None] | None = None
                    ) -> TouchdownEnvelope:
        """The touch-down envelope over approach speed, pitch and pitch rate at contact
        (:func:`~amdesign.fullsystem.wholebody.envelope.run_envelope`: ``grid`` points per
        axis, ``ranges``, each run ``duration_s`` s) at the contact pose pressing the task,
        on ``runner`` / ``workers`` / ``dask``."""
        t = self.task
        return run_envelope(self.vehicle, grid, ranges, self.contact_config, duration_s,
                            desired_force_N=float(t.force_N),
                            friction_coefficient=float(t.friction_coefficient),
                            workers=workers, dask=dask, runner=runner, progress=progress,
                            task=t)

    def approach_3d(self, envelope: TouchdownEnvelope, max_runs: int = 24,
                    pose_grid: int = 3, duration_s: float = ENVELOPE_DURATION_S,
                    workers: int | None = None, dask: str | None = None,
                    runner=None) -> Approach:
        """The gentlest approach from ``envelope``'s best point
        (:func:`~amdesign.fullsystem.wholebody.approach.gentlest_approach`) for the task."""
        return gentlest_approach(self.vehicle, envelope, max_runs=max_runs,
                                 pose_grid=pose_grid, duration_s=duration_s, runner=runner,
                                 workers=workers, dask=dask, task=self.task)

    def findings_envelope(self, envelope: TouchdownEnvelope,
                          approach: Approach | None) -> list[Finding]:
        """The verdict on an envelope and its approach
        (:func:`amdesign.verdict.envelope_findings`)."""
        return envelope_findings(envelope, approach)
