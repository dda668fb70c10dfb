"""Rotors as individual actuators: layout, limits, motor lag and the allocation matrix.

Where the rotor positions come from (first that applies):

0. a design file that gives the rotor layout itself (any of ``platform.rotor_count``,
   ``platform.wheelbase_m``, ``platform.rotor_layout`` written in the file, not borrowed
   from the default design): the design's ``[platform]`` (rule 3) — the file wins;
1. the URDF, when it has rotor links — the naming rule: a link whose name contains
   ``rotor`` or ``prop`` (case-insensitive) followed by a number (``rotor_0``,
   ``borinot__rotor3``, ``prop2``) is a rotor; its position is the link origin in the
   root-body frame at the neutral configuration, its axis the link's z axis, and its spin
   ``ccw`` or ``cw`` when the name says so, otherwise alternating by number (even: ccw).
   Limits, drag and lag come from the design;
2. a URDF whose upstream model has rotor links that example-robot-data dropped: the
   upstream layout (:data:`UPSTREAM_ROTORS`). Example-robot-data's borinot comes from
   hidro-iri/hidro_robots, whose borinot xacro has six rotor links ``borinot__rotor0..5``
   with its motor constants; hextilt's upstream URDF has no rotors either, so hextilt gets
   rule 3;
3. otherwise the design's ``[platform]``: ``rotor_count`` rotors at ``wheelbase_m / 2``
   from the body centre in the rotor plane (body z = 0), ``rotor_layout`` 'x' (first rotor
   at +45° for four) or '+', spins alternating (first ccw), axes along body z.

Per rotor: thrust T_i ∈ [0, T_max] along its axis a_i, drag torque s_i k_m T_i a_i
(k_m = c_Q / c_T, m; s_i = −1 for a counter-clockwise rotor seen from above, whose drag
turns the body clockwise, +1 for a clockwise one), first-order lag
Ṫ_i = (T_cmd,i − T_i) / τ_m. The wrench about a point
c (body frame): w = A(c) T with A's columns [a_i ; (r_i − c) × a_i + s_i k_m a_i] (6 × n).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from amdesign.errors import AmdesignError
from amdesign.platform import Platform
from amdesign.results import dataclass_dict

ROTOR_NAME = re.compile(r"(rotor|prop)[^0-9]*([0-9]+)", re.IGNORECASE)
"""The URDF rotor-link naming rule (see the module docstring)."""


@dataclass(frozen=True)
class RotorSet:
    """Rotors of a multirotor (body frame, SI).

    Attributes:
        positions_m: rotor centres (n, 3), m.
        axes: unit thrust directions (n, 3).
        spins: s_i, +1 or −1 (the sign of the drag torque along a_i), 0 if unpaired (n,).
        thrust_limit_N: largest thrust per rotor, N.
        drag_torque_per_thrust_m: k_m = c_Q / c_T, m.
        thrust_coefficient_N_s2: c_T, N·s²/rad² (T = c_T ω²).
        time_constant_s: motor lag τ_m, s.
        source: where the layout comes from ('design' or 'URDF links …').
    """

    positions_m: np.ndarray
    axes: np.ndarray
    spins: np.ndarray
    thrust_limit_N: float
    drag_torque_per_thrust_m: float
    thrust_coefficient_N_s2: float
    time_constant_s: float
    source: str

    @property
    def count(self) -> int:
        return int(self.positions_m.shape[0])

    @property
    def pair_separation_m(self) -> float | None:
        """The planar pitch model's L: the x distance between the mean positions of the
        rotors in front of and behind the body's y axis, m (as
        :attr:`~amdesign.platform.Platform.rotor_pair_separation_m` for a platform's
        layout); None without rotors on both sides."""
        xs = self.positions_m[:, 0]
        front, rear = xs[xs > 1e-9], xs[xs < -1e-9]
        if not front.size or not rear.size:
            return None
        return float(front.mean() - rear.mean())

    def to_dict(self) -> dict:
        return dataclass_dict(self)

    def allocation(self, about_m=(0.0, 0.0, 0.0)) -> np.ndarray:
        """A(c): body wrench [force; torque about ``about_m``] per unit rotor thrust (6, n)."""
        r = self.positions_m - np.asarray(about_m, dtype=float)[None, :]
        drag = (self.spins * self.drag_torque_per_thrust_m)[:, None] * self.axes
        torque = np.cross(r, self.axes) + drag
        return np.vstack([self.axes.T, torque.T])


def rotors_from_platform(platform: Platform) -> RotorSet:
    """The design's rotors (rule 3 of the module docstring)."""
    n = platform.rotor_count
    ang = np.array(platform.rotor_angles_rad)
    r = platform.rotor_arm_m
    pos = np.stack([r * np.cos(ang), r * np.sin(ang), np.zeros(n)], axis=1)
    spins = np.array([-1.0 if i % 2 == 0 else 1.0 for i in range(n)])  # first ccw
    if n % 2:
        spins[-1] = 0.0  # odd count: the last rotor's drag is not balanced by a partner
    return _make(platform, pos, np.tile([0.0, 0.0, 1.0], (n, 1)), spins,
                 f"platform '{platform.name}' ([platform]): {n} rotors, "
                 f"{platform.rotor_layout} layout, wheelbase {platform.wheelbase_m:g} m")


def _make(platform: Platform, pos, axes, spins, source: str) -> RotorSet:
    return RotorSet(
        positions_m=np.asarray(pos, dtype=float), axes=np.asarray(axes, dtype=float),
        spins=np.asarray(spins, dtype=float),
        thrust_limit_N=float(platform.rotor_thrust_limit_N),
        drag_torque_per_thrust_m=float(platform.rotor_drag_torque_per_thrust_m),
        thrust_coefficient_N_s2=float(platform.rotor_thrust_coefficient_N_s2),
        time_constant_s=float(platform.motor_time_constant_s), source=source)


def rotors_from_urdf(urdf_path: str | Path, platform: Platform) -> RotorSet | None:
    """Rotor links of a URDF by the naming rule, or None when it has none. Limits, drag and
    lag come from ``platform``."""
    full = pin.buildModelFromUrdf(str(urdf_path))
    # every joint locked at neutral: the frames are placed without a Data of the whole tree
    # (Pinocchio's grows with the cube of the joint count: 0.5 GB at 200 joints)
    model = pin.buildReducedModel(full, list(range(1, full.njoints)), pin.neutral(full)) \
        if full.njoints > 1 else full
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    found = []
    for fid, frame in enumerate(model.frames):
        if frame.type != pin.FrameType.BODY:
            continue
        m = ROTOR_NAME.search(frame.name)
        if m is None:
            continue
        number = int(m.group(2))
        low = frame.name.lower()
        if "ccw" in low:
            spin = -1.0
        elif "cw" in low:
            spin = 1.0
        else:
            spin = -1.0 if number % 2 == 0 else 1.0
        M = data.oMf[fid]
        found.append((number, np.array(M.translation), np.array(M.rotation[:, 2]), spin))
    if not found:
        return None
    found.sort(key=lambda item: item[0])
    names = ", ".join(str(f[0]) for f in found)
    return _make(platform, [f[1] for f in found], [f[2] for f in found],
                 [f[3] for f in found], f"URDF rotor links {names} ({Path(urdf_path).name})")


_BORINOT_XY = ((0.0, -0.185, 1.0), (0.0, 0.185, -1.0), (0.1602146997, 0.0925, 1.0),
               (-0.1602146997, -0.0925, -1.0), (0.1602146997, -0.0925, -1.0),
               (-0.1602146997, 0.0925, 1.0))
"""Borinot rotors 0–5 (x, y in m; s: +1 cw, −1 ccw) at z = 0.05 m, from hidro_robots'
robots/borinot/xacro/definition.urdf.xacro."""

UPSTREAM_ROTORS = {
    "borinot__base_link": {
        "positions_m": [(x, y, 0.05) for x, y, _ in _BORINOT_XY],
        "spins": [s for _, _, s in _BORINOT_XY],
        # hidro_robots common/xacro/multicopter.xacro (its Gazebo motor model):
        # motorConstant c_T = 3.847e-6 N s^2, momentConstant 0.016894 m, maxRotVelocity
        # 2236 rad/s -> T_max = c_T w^2 = 19.2 N, time constant 5 ms.
        "thrust_coefficient_N_s2": 3.847e-6,
        "drag_torque_per_thrust_m": 0.016894178436859097,
        "thrust_limit_N": 3.847e-6 * 2236.0 ** 2,
        "time_constant_s": 0.005,
        "source": "hidro_robots borinot xacro (upstream of example-robot-data's borinot): "
                  "6 rotors at 0.185 m",
    },
}
"""Rotor layouts of URDFs whose rotor links example-robot-data dropped, keyed by root link."""


ROTOR_FIELDS = ("rotor_count", "wheelbase_m", "rotor_layout")
"""The ``[platform]`` fields that give a rotor layout (rule 0)."""


def design_gives_rotors(design) -> bool:
    """Does a design file around a URDF write its rotor layout itself (rule 0)?"""
    src = getattr(design, "robot", None)
    if src is None:
        return False
    return any(f"platform.{k}" not in src.borrowed for k in ROTOR_FIELDS)


def robot_rotors(robot) -> RotorSet:
    """The rotors of a Robot: the design file's layout when it gives one, its URDF's rotor
    links, the upstream layout of a known URDF, else its design's platform (module
    docstring)."""
    if not robot.from_design and not design_gives_rotors(robot.design):
        found = rotors_from_urdf(robot.urdf_file(), robot.design.platform)
        if found is not None:
            return found
        known = UPSTREAM_ROTORS.get(robot.root_link)
        if known is not None:
            n = len(known["positions_m"])
            return RotorSet(
                positions_m=np.array(known["positions_m"], dtype=float),
                axes=np.tile([0.0, 0.0, 1.0], (n, 1)), spins=np.array(known["spins"], float),
                thrust_limit_N=float(known["thrust_limit_N"]),
                drag_torque_per_thrust_m=float(known["drag_torque_per_thrust_m"]),
                thrust_coefficient_N_s2=float(known["thrust_coefficient_N_s2"]),
                time_constant_s=float(known["time_constant_s"]), source=known["source"])
    return rotors_from_platform(robot.design.platform)


class Allocator:
    """Thrusts for a wrench [F_z, τ_x, τ_y, τ_z] about a point: T = A_r⁺ w (least squares,
    exact for full rank), A_r the force-z and torque rows of :meth:`RotorSet.allocation`."""

    ROWS = (2, 3, 4, 5)

    def __init__(self, rotors: RotorSet, about_m) -> None:
        A = rotors.allocation(about_m)
        self.matrix = A[list(self.ROWS), :]
        if np.linalg.matrix_rank(self.matrix) < 4:
            raise AmdesignError(
                f"rotor layout ({rotors.source}) cannot produce an independent thrust and "
                "three torques (allocation rank < 4)")
        self.inverse = np.linalg.pinv(self.matrix)
        self.full = A

    def thrusts(self, wrench) -> np.ndarray:
        """Rotor thrust demand for [F_z, τ_x, τ_y, τ_z] (N, N·m), before saturation, N."""
        return self.inverse @ np.asarray(wrench, dtype=float)


INDUCED_AIR_DENSITY = 1.225
"""Air density for the momentum-theory power estimate, kg/m³."""


def induced_power_W(thrust_N, propeller_radius_m: float) -> np.ndarray:
    """Ideal induced power of hovering rotors, P = T^{3/2} / sqrt(2 ρ A), W (per rotor)."""
    area = math.pi * propeller_radius_m ** 2
    T = np.maximum(np.asarray(thrust_N, dtype=float), 0.0)
    return T ** 1.5 / math.sqrt(2.0 * INDUCED_AIR_DENSITY * area)
