"""The design file's ``[platform]``: the multirotor the arm is mounted on.

Its mass, size and rotor layout (SI units, the unit in each field's name), the thrust and
rate limits the in-flight checks hold the vehicle to, and the rotor geometry derived from
them (:attr:`Platform.rotor_angles_rad`, the propeller tips).
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Field, model_validator

from amdesign.task import NonNegative, Positive, Vec3
from amdesign.task import Strict as _Strict

PositiveVec3 = Annotated[list[Positive], Field(min_length=3, max_length=3)]


class Platform(_Strict):
    """The multirotor: mass, geometry, rotors and actuation limits.

    The body frame sits at the geometric centre in the rotor plane, z up, x towards
    the wall. ``mass_kg`` includes the battery and the motors.
    """

    name: str
    mass_kg: Positive
    max_takeoff_mass_kg: Positive
    body_size_m: PositiveVec3
    body_com_m: Vec3
    wheelbase_m: Positive
    rotor_count: Annotated[int, Field(ge=3, le=12)]
    rotor_layout: Literal["x", "+"] = "x"
    propeller_radius_m: Positive
    motor_mass_kg: NonNegative
    thrust_limit_N: Positive
    thrust_rate_limit_N_per_s: Positive
    pitch_rate_limit_rad_per_s: Positive
    altitude_tolerance_m: Positive = 0.10
    """Largest height loss (or gain) in contact before a simulation is infeasible, m."""
    rotor_drag_torque_per_thrust_m: Positive = 0.016
    """Rotor drag torque over thrust, c_Q / c_T, m (13-inch propellers: about 0.016 m)."""
    rotor_thrust_coefficient_N_s2: Positive = 2.2e-5
    """Rotor thrust over speed squared, c_T, N·s²/rad² (for the reported rotor speeds)."""
    motor_time_constant_s: Positive = 0.03
    """First-order lag from a thrust command to the rotor's thrust, s."""

    @model_validator(mode="after")
    def _check(self) -> Platform:
        if self.max_takeoff_mass_kg < self.mass_kg:
            raise ValueError(
                f"max_takeoff_mass_kg ({self.max_takeoff_mass_kg}) must be at least "
                f"mass_kg ({self.mass_kg})"
            )
        if self.rotor_count * self.motor_mass_kg >= self.mass_kg:
            raise ValueError("rotor_count * motor_mass_kg must be less than mass_kg")
        return self

    @property
    def rotor_arm_m(self) -> float:
        """Distance from the body centre to each rotor axis, m (half the wheelbase)."""
        return 0.5 * self.wheelbase_m

    @property
    def rotor_angles_rad(self) -> list[float]:
        """Azimuth of each rotor about the body z axis, rad (x layout: rotors at ±45°)."""
        n = self.rotor_count
        start = math.pi / n if self.rotor_layout == "x" else 0.0
        return [start + 2.0 * math.pi * i / n for i in range(n)]

    @property
    def rotor_pair_separation_m(self) -> float:
        """Lever arm L between the front and rear thrust of the planar pitch model, m.

        The planar model lumps the rotors in front of and behind the body's y axis
        into T1 and T2; L is the x distance between the two groups' mean positions.
        """
        xs = [self.rotor_arm_m * math.cos(a) for a in self.rotor_angles_rad]
        front = [x for x in xs if x > 1e-9]
        rear = [x for x in xs if x < -1e-9]
        if not front or not rear:
            return 2.0 * self.rotor_arm_m
        return sum(front) / len(front) - sum(rear) / len(rear)

    @property
    def rotor_thrust_limit_N(self) -> float:
        """Largest thrust of one rotor, N: the planar model's per-side limit shared by the
        rotors of one side (``thrust_limit_N`` / (rotor_count / 2)); 21 N / 2 = 10.5 N for the
        M100's X layout, where each side of the pitch model holds two rotors."""
        return self.thrust_limit_N / (0.5 * self.rotor_count)

    @property
    def payload_limit_kg(self) -> float:
        """Largest payload the platform may carry, kg (max take-off − platform mass)."""
        return self.max_takeoff_mass_kg - self.mass_kg
