"""How an assessment samples and what it takes as given (:func:`amdesign.assessment.assess`)."""

from __future__ import annotations

from dataclasses import dataclass

from amdesign.workspace.analysis import DEFAULT_SAMPLES


@dataclass(frozen=True)
class AssessOptions:
    """How an assessment samples and what it takes as given.

    Attributes:
        samples: seeded joint samples of the workspace sweep (reach, volume, CoG) and of
            the application space (plus its region grid): one set, so the application
            space the sizing searches is the one the workspace reports.
        seed: seed of every sampled set.
        config_rad: the contact configuration, rad, when given (else the contact-pose rule).
        sampler: the joint sampler, "uniform" or "sobol".
        attitude: the body attitude of the application space and the sizing: "contact"
            (the vehicle's equilibrium pressing the task) or "level" (the paper's figure
            and torque table).
        select: choose the lightest catalogue servos in the sizing stage.
        statics_max_force_N, statics_points: the statics' force range and resolution.
        sweep_grid: the touch-down feasibility map's grid size (per axis).
        envelope: the report also runs the 3-D touch-down envelope and the gentlest-approach
            search (off by default: they are most of a default report's CPU time, about a
            minute on the default design; ``simulate --model 3d --sweep`` runs them alone).
        cross_check: solve the force capacity again as a convex program (cvxpy), the
            independent check every command shows; the optimiser's candidates skip it
            (a third of an evaluation's time, and the closed form is what is judged).
        workspace_servo_check: the sizing also checks the servos at their worst over the
            whole sampled workspace (WARN findings only, never a FAIL); the servo fix's
            re-assessment, which reports the FAILs left, skips it and the cross-check (none
            of its figures reads them; 0.3-0.5 s of a default report).
    """

    samples: int = DEFAULT_SAMPLES
    seed: int = 0
    config_rad: tuple[float, ...] | None = None
    sampler: str = "uniform"
    attitude: str = "contact"
    select: bool = False
    statics_max_force_N: float = 20.0
    statics_points: int = 41
    sweep_grid: int = 40
    cross_check: bool = True
    envelope: bool = False
    workspace_servo_check: bool = True
