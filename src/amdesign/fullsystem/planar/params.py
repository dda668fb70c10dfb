"""Planar contact model parameters, taken from the Robot (never typed in twice).

The paper's planar model (its Eq. 1 and free-body figure) lives in the x–z plane of the
world (x towards the wall, z up); the pitch θ is a rotation about +y, so θ > 0 tilts the
thrust towards the wall. Every number comes from the :class:`~amdesign.robot.Robot` at
the contact configuration ``q`` and from its design:

- ``mass_kg``: whole-vehicle mass, ``robot.total_mass_kg()``;
- ``inertia_yy_kgm2``: pitch inertia about the whole-vehicle CoM,
  ``robot.inertia_about_com(q)[1, 1]``;
- ``contact_height_m`` (l_H) and ``contact_offset_m`` (d_H): the contact point (origin of
  the end-effector frame, ``robot.ee_placement(q)``) above and in front of the CoM
  ``robot.com(q)``, body axes;
- ``front_arm_m``/``rear_arm_m``: lever arms of the front (T1) and rear (T2) thrust about
  the CoM, L/2 ∓ CoM x offset, with L = ``design.platform.rotor_pair_separation_m``;
- limits from ``design.platform``, the compliant mechanism from ``design.end_effector``,
  force reference, trigger and friction from the assessment's task; the contact
  configuration from the assessment's contact pose (one rule for every analysis).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from amdesign.equilibrium import GRAVITY_M_S2
from amdesign.errors import AmdesignError
from amdesign.fullsystem.wholebody.rotors import design_gives_rotors, robot_rotors
from amdesign.results import dataclass_dict
from amdesign.robot import Robot
from amdesign.task import Task

"""Shoulder angle of the default contact pose, rad: the paper's typical θ2 = 35°."""


@dataclass(frozen=True)
class PlanarParams:
    """Parameters of the planar contact model (SI units).

    Attributes:
        mass_kg: whole-vehicle mass M, kg.
        inertia_yy_kgm2: pitch inertia I_yy about the whole-vehicle CoM, kg·m².
        contact_height_m: l_H, height of the contact point above the CoM (body z), m.
        contact_offset_m: d_H, horizontal offset of the contact point ahead of the CoM
            (body x), m.
        rotor_separation_m: L, distance between the front and rear thrust lines, m.
        front_arm_m, rear_arm_m: lever arms of T1 (front, wall side) and T2 (rear) about
            the CoM along body x, m (sum = L).
        thrust_limit_N: largest thrust per side T_max, N.
        thrust_rate_limit_N_per_s: largest thrust change per side, N/s.
        pitch_rate_limit_rad_per_s: largest allowed |θ̇|, rad/s.
        stiffness_N_per_m, preload_N, damping_N_s_per_m, travel_m: compliant end-effector.
        force_N: contact force reference F_H,d, N.
        trigger_force_N: contact detection threshold, N.
        friction_coefficient: μ (statics: friction μ·F_H downward at the contact).
        gravity_m_s2: g, m/s².
        config_rad: the arm configuration the parameters were taken at, rad.
        platform_source: where the platform limits, spring and contact task come from
            (the design, or for a bare URDF the design that supplies them).
        urdf_rotor_separation_m: the same L of the URDF's own rotor links (m) when they
            are not where the design's platform puts them (L is the platform's: the
            statics use it too; the 3-D model uses the links), else None.
        rotor_separation_source: where L comes from, in words (the design's platform, or
            the default design's when the file borrowed its wheelbase).
        altitude_tolerance_m: largest height change allowed in contact (x–z–θ model), m.
        contact_in_application_space: the contact configuration meets the application-space
            constraints (tool along the wall normal, ahead of the propeller tips by the
            clearance, no arm-vehicle collision); when False the rotors would reach the
            wall, or the arm the vehicle, before the tool presses.
    """

    mass_kg: float
    inertia_yy_kgm2: float
    contact_height_m: float
    contact_offset_m: float
    rotor_separation_m: float
    front_arm_m: float
    rear_arm_m: float
    thrust_limit_N: float
    thrust_rate_limit_N_per_s: float
    pitch_rate_limit_rad_per_s: float
    stiffness_N_per_m: float
    preload_N: float
    damping_N_s_per_m: float
    travel_m: float
    force_N: float
    trigger_force_N: float
    friction_coefficient: float
    gravity_m_s2: float = GRAVITY_M_S2
    config_rad: tuple[float, ...] = ()
    platform_source: str = ""
    contact_in_application_space: bool = True
    altitude_tolerance_m: float = 0.10
    urdf_rotor_separation_m: float | None = None
    rotor_separation_source: str = "the design's platform"

    def to_dict(self) -> dict:
        return dataclass_dict(self)

    @property
    def weight_N(self) -> float:
        """M g, N."""
        return self.mass_kg * self.gravity_m_s2

    def pitch_for_force(self, force_N: float) -> float:
        """θ_d from F_H,d = M g tan θ_d (paper), rad."""
        return math.atan(force_N / self.weight_N)

    def lever_arms(self, theta):
        """World-frame lever arm (r_x, r_z) of the contact point about the CoM at pitch θ, m.

        r_x = d_H cos θ + l_H sin θ (ahead of the CoM), r_z = l_H cos θ − d_H sin θ (above).
        Works on scalars and arrays.
        """
        c, s = np.cos(theta), np.sin(theta)
        return (
            self.contact_offset_m * c + self.contact_height_m * s,
            self.contact_height_m * c - self.contact_offset_m * s,
        )

    def with_limits(self, **changes) -> PlanarParams:
        """A copy with some fields replaced (e.g. infinite limits for an ideal plant)."""
        return replace(self, **changes)


def planar_params(robot: Robot, task: Task, q, in_application_space: bool) -> PlanarParams:
    """Planar contact-model parameters of ``robot`` pressing ``task`` at contact
    configuration ``q`` (rad); ``in_application_space``: whether that configuration is in
    the application space (the contact pose says). Raises AmdesignError when the model is
    degenerate (zero mass or inertia, CoM outside the rotor pair)."""
    q = robot.require_within_limits(q, "contact configuration")
    design = robot.design
    mass = robot.total_mass_kg()
    inertia = float(robot.inertia_about_com(q)[1, 1])
    com = robot.com(q)
    p_ee = np.array(robot.ee_placement(q).translation)
    L = float(design.platform.rotor_pair_separation_m)
    front = 0.5 * L - float(com[0])
    rear = 0.5 * L + float(com[0])
    if mass <= 0.0 or inertia <= 0.0:
        raise AmdesignError(f"robot '{robot.name}': mass {mass} kg and I_yy {inertia} kg·m² "
                            "must be positive for the planar model")
    if front <= 0.0 or rear <= 0.0:
        raise AmdesignError(
            f"robot '{robot.name}': the CoM x offset {com[0]:.3f} m lies outside the rotor "
            f"pair (L/2 = {0.5 * L:.3f} m); the planar model needs it between T1 and T2"
        )
    ee, plat = design.end_effector, design.platform
    return PlanarParams(
        mass_kg=mass,
        inertia_yy_kgm2=inertia,
        contact_height_m=float(p_ee[2] - com[2]),
        contact_offset_m=float(p_ee[0] - com[0]),
        rotor_separation_m=L,
        front_arm_m=front,
        rear_arm_m=rear,
        thrust_limit_N=float(plat.thrust_limit_N),
        thrust_rate_limit_N_per_s=float(plat.thrust_rate_limit_N_per_s),
        pitch_rate_limit_rad_per_s=float(plat.pitch_rate_limit_rad_per_s),
        stiffness_N_per_m=float(ee.stiffness_N_per_m),
        preload_N=float(ee.preload_N),
        damping_N_s_per_m=float(ee.damping_N_s_per_m),
        travel_m=float(ee.travel_m),
        force_N=float(task.force_N),
        trigger_force_N=float(task.trigger_force_N),
        friction_coefficient=float(task.friction_coefficient),
        config_rad=tuple(float(v) for v in q),
        platform_source=_platform_source(robot),
        contact_in_application_space=bool(in_application_space),
        altitude_tolerance_m=float(plat.altitude_tolerance_m),
        urdf_rotor_separation_m=_urdf_separation(robot, L),
        rotor_separation_source=_separation_source(robot),
    )


def statics_notes(robot: Robot) -> list[str]:
    """The notes the statics share with the planar model (``model_notes(params,
    runs=False)``: where the platform's figures and the levers' L come from), from the robot
    alone: a robot the planar model refuses (its CoM outside the rotor pair, no inertia)
    keeps them in the statics' verdict."""
    L = float(robot.design.platform.rotor_pair_separation_m)
    return _shared_notes(_platform_source(robot), L, _urdf_separation(robot, L),
                         _separation_source(robot))


def _platform_source(robot: Robot) -> str:
    """Where the platform limits, spring and contact task come from."""
    design = robot.design
    if robot.from_design or design.robot is not None:
        return f"design '{design.name}'"
    return (f"design '{design.name}' ({design.platform.name}): the URDF carries no platform "
            "limits, spring or contact task")


def _separation_source(robot: Robot) -> str:
    """Where the platform's L comes from: the design's own platform; for a bare URDF the
    platform of the design it borrows from (``--design``'s, or the default); for a file with
    ``[robot]`` that does not give ``platform.wheelbase_m``, the default design's."""
    design = robot.design
    if not robot.from_design and design.robot is None:
        return f"design '{design.name}''s platform (the URDF gives no wheelbase)"
    if design.robot is not None and "platform.wheelbase_m" in design.robot.borrowed:
        return "the default design's platform (its wheelbase borrowed)"
    return "the design's platform"


def _urdf_separation(robot: Robot, L: float) -> float | None:
    """L of the 3-D model's rotors (m: a URDF's rotor links, or the upstream layout of a
    known URDF, :func:`~amdesign.fullsystem.wholebody.rotors.robot_rotors`) where they are
    not the platform's and lie more than 1 mm from its L, else None."""
    if robot.from_design or design_gives_rotors(robot.design):
        return None
    own = robot_rotors(robot).pair_separation_m
    return own if own is not None and abs(own - L) > 1e-3 else None


def model_notes(params: PlanarParams, runs: bool = True) -> list[str]:
    """Plain-words caveats about where the model's numbers come from, for the output;
    without ``runs`` only those the statics share (the platform's, the levers' L)."""
    notes = []
    if runs and not params.contact_in_application_space:
        notes.append(
            "the contact configuration is outside the application space (tool not along the "
            "wall normal, not ahead of the propeller tips by the clearance, or the arm hits "
            "the vehicle): the rotors or the arm would meet the wall first"
        )
    return notes + _shared_notes(params.platform_source, params.rotor_separation_m,
                                 params.urdf_rotor_separation_m, params.rotor_separation_source)


def _shared_notes(platform_source: str, L: float, urdf_L: float | None,
                  L_source: str) -> list[str]:
    """The platform's note and the levers' L note (:func:`separation_note`), as the
    statics and the planar models share them."""
    notes = []
    if "URDF" in platform_source:
        notes.append(f"platform limits, spring and contact task from {platform_source}")
    if urdf_L is not None:
        notes.append(_separation_text(L, urdf_L, L_source))
    return notes


def separation_note(params: PlanarParams) -> str:
    """Where the thrust levers' L comes from when the URDF's rotor links differ from it."""
    return _separation_text(params.rotor_separation_m, params.urdf_rotor_separation_m,
                            params.rotor_separation_source)


def _separation_text(L: float, urdf_L: float, L_source: str) -> str:
    return (f"the front and rear thrusts' levers use the rotor pair separation L = "
            f"{L:.3f} m of {L_source}; the 3-D model's rotors are {urdf_L:.3f} m apart "
            "(the statics and the planar models do not use them)")
