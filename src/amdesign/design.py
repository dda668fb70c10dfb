"""The design of an aerial manipulator: platform, arm, end-effector and contact task.

A :class:`Design` is read from a TOML file (or the embedded default, the paper's
DJI Matrice 100 with its RRR arm) and validated by pydantic. Every field is in SI
units (m, kg, N, rad, s); the unit is part of the field name. Unknown or missing
fields and bad values raise :class:`~amdesign.errors.DesignError` naming the field.
"""

from __future__ import annotations

import ast
import math
import tomllib
from pathlib import Path
from typing import Annotated, Literal, get_args

from pydantic import (
    BaseModel,
    Field,
    ValidationError,
    model_validator,
)

from amdesign.data import read_text as read_data
from amdesign.errors import CatalogueError, DesignError, OptimizeTableError
from amdesign.io import note_input
from amdesign.robot_source import RobotSource, fill_from_default
from amdesign.servos import (
    Servo,
    continuous_rule,
    find_servo,
    load_catalogue,
    read_catalogue_file,
    servos_from_entries,
    with_rule,
)
from amdesign.task import (  # noqa: F401 (Task: the design file's [task])
    MAGNITUDE_LIMIT,
    Finite,
    NonNegative,
    Positive,
    Task,
    Vec3,
    task_fit_problem,
)
from amdesign.task import Strict as _Strict

LinkLength = Annotated[
    float,
    Field(
        ge=0.01, le=5.0, allow_inf_nan=False,
        description="Arm link length, m; plausible 0.01 m (a servo's own size) to 5 m.",
    ),
]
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


class Arm(_Strict):
    """The serial arm: mount pose, link lengths, joint limits, servos and tubes."""

    mount_xyz_m: Vec3
    mount_rpy_rad: Vec3
    lengths_m: Annotated[list[LinkLength], Field(min_length=3, max_length=3)]
    joint_lower_rad: Annotated[list[Finite], Field(min_length=3, max_length=3)]
    joint_upper_rad: Annotated[list[Finite], Field(min_length=3, max_length=3)]
    servos: Annotated[list[str], Field(min_length=3, max_length=3)]
    tube_outer_diameter_m: Positive
    tube_wall_thickness_m: Positive
    tube_density_kg_m3: Positive
    bracket_mass_kg: NonNegative
    base_mass_kg: NonNegative
    safety_factor: Annotated[float, Field(ge=1.0, le=100.0, allow_inf_nan=False)] = 1.5
    """The peak check: safety factor × the peak required torque <= the servo's peak rating."""
    continuous_rule: Annotated[float, Field(gt=0.0, le=1.0, allow_inf_nan=False)] | None = None
    """Continuous torque = rule × stall torque for servos whose maker gives no continuous
    torque (None: the catalogue's rule, 0.20, ROBOTIS's)."""

    @model_validator(mode="after")
    def _check(self) -> Arm:
        for i, (lo, hi) in enumerate(zip(self.joint_lower_rad, self.joint_upper_rad, strict=True)):
            if lo >= hi:
                raise ValueError(
                    f"joint {i + 1}: joint_lower_rad ({lo}) must be below joint_upper_rad ({hi})"
                )
        if 2.0 * self.tube_wall_thickness_m >= self.tube_outer_diameter_m:
            raise ValueError("tube_wall_thickness_m must be less than half tube_outer_diameter_m")
        return self


class EndEffector(_Strict):
    """The compliant end-effector: a preloaded spring (with damping) at the tool tip."""

    length_m: Positive
    mass_kg: NonNegative
    stiffness_N_per_m: Positive
    preload_N: NonNegative
    damping_N_s_per_m: NonNegative
    travel_m: Positive


OPTIMIZE_VARIABLES = ("mount_x_m", "mount_z_m", "l1_m", "l2_m", "l3_m", "tool_m")
"""The optimiser's design variables, m (``[optimize]`` keys, :mod:`amdesign.optimize`)."""
OPTIMIZE_LENGTHS = ("l1_m", "l2_m", "l3_m", "tool_m")
"""The variables that are lengths (> 0); the mount coordinates may have any sign."""
RANGE_LENGTH_LIMIT_M = 5.0
"""Largest link or tool length of a range, m."""
RANGE_MOUNT_LIMIT_M = 2.0
"""Largest |mount x|, |mount z| of a range, m."""


def range_problem(name: str, value: object) -> str | None:
    """Why ``value`` is not a range of the design variable ``name`` (m), or None: two
    finite numbers, lower < upper, within the limits, both > 0 for a length."""
    ok = (isinstance(value, list) and len(value) == 2
          and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value))
    if not ok:
        return f"{name} = {value!r}: expected [lower, upper], two numbers in metres"
    lo, hi = (float(v) for v in value)
    limit = RANGE_LENGTH_LIMIT_M if name in OPTIMIZE_LENGTHS else RANGE_MOUNT_LIMIT_M
    if not (math.isfinite(lo) and math.isfinite(hi)) or max(abs(lo), abs(hi)) > limit:
        return f"{name} = {value!r}: values must be finite and within ±{limit:g} m"
    if name in OPTIMIZE_LENGTHS and lo <= 0.0:
        return f"{name} = {value!r}: a length range must be > 0 m at both ends"
    if lo >= hi:
        return (f"{name} = {value!r}: the lower end {lo:g} must be below the upper end "
                f"{hi:g} (a fixed variable is the design's own value: leave it out)")
    return None


class OptimizeRanges(_Strict):
    """``[optimize]``: the optimiser's range [lower, upper] of each design variable, m
    (``l2_m = [0.16, 0.48]``). A variable given here is searched over its range unless the
    command line gives another; one left out takes the optimiser's default (l2, l3: 0.5 to
    1.5 × the design's; the others fixed at the design's value)."""

    mount_x_m: list[float] | None = None
    mount_z_m: list[float] | None = None
    l1_m: list[float] | None = None
    l2_m: list[float] | None = None
    l3_m: list[float] | None = None
    tool_m: list[float] | None = None

    @model_validator(mode="before")
    @classmethod
    def _check(cls, data: object) -> object:
        if isinstance(data, dict):
            for k, v in data.items():
                if v is None and k in OPTIMIZE_VARIABLES:  # a dump's unset variable
                    continue
                if k not in OPTIMIZE_VARIABLES:
                    raise ValueError(f"unknown key '{k}'; allowed: "
                                     + ", ".join(OPTIMIZE_VARIABLES))
                problem = range_problem(k, v)
                if problem is not None:
                    raise ValueError(problem)
        return data

    def ranges(self) -> dict[str, tuple[float, float]]:
        """The ranges given, {variable: (lower, upper)}, m."""
        return {k: (float(v[0]), float(v[1])) for k in OPTIMIZE_VARIABLES
                if (v := getattr(self, k)) is not None}


class Design(_Strict):
    """A whole aerial-manipulator design."""

    # a folder name under reports/: no leading dot ("." and ".." are folders already),
    # at most 64 characters (file systems allow 255 bytes, with room for temporary names)
    name: Annotated[
        str, Field(min_length=1, max_length=64, pattern=r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$")
    ]
    description: str = ""
    platform: Platform
    arm: Arm
    end_effector: EndEffector
    task: Task
    robot: RobotSource | None = None
    """Set when the design is built around a URDF (``[robot]``); the arm is then the URDF's."""
    servo: list[dict] = []
    """The design's own servos (``[[servo]]`` tables, the catalogue's schema), added to the
    shipped catalogue for this design."""
    optimize: OptimizeRanges | None = None
    """The optimiser's ranges of the design variables (``[optimize]``; None: its defaults)."""

    @model_validator(mode="after")
    def _check(self) -> Design:
        try:
            known = {s.name for s in self.catalogue}
        except CatalogueError as err:
            raise ValueError(str(err)) from None
        if self.robot is None:
            for i, name in enumerate(self.arm.servos):
                if name not in known:
                    raise ValueError(
                        f"arm.servos[{i}] = '{name}' is not in the servo catalogue; known: "
                        + ", ".join(sorted(known)) + " (or add a [[servo]] table)")
        ee = self.end_effector
        problem = task_fit_problem(self.task, ee.preload_N, ee.stiffness_N_per_m, ee.travel_m)
        if problem is not None:
            raise ValueError(problem)
        l3 = self.arm.lengths_m[2]
        if self.end_effector.length_m >= l3:
            raise ValueError(
                f"end_effector.length_m ({self.end_effector.length_m}) must be shorter than "
                f"arm.lengths_m[2] = l3 ({l3}), which it is part of"
            )
        return self

    @property
    def continuous_rule(self) -> tuple[float, str]:
        """The continuous-torque rule this design uses and where it comes from."""
        if self.arm.continuous_rule is not None:
            return float(self.arm.continuous_rule), "the design's arm.continuous_rule"
        return continuous_rule()

    @property
    def catalogue(self) -> tuple[Servo, ...]:
        """The servos this design may name: the shipped catalogue (at the design's
        continuous rule) and its own ``[[servo]]`` tables."""
        return _catalogue(self.arm.continuous_rule, repr(self.servo))

    def servo_named(self, name: str) -> Servo:
        """A servo of :attr:`catalogue` by name."""
        return find_servo(name, self.catalogue)

    def with_servo_entries(self, entries: list[dict], source: str) -> Design:
        """A copy with more ``[[servo]]`` tables (validated: names unique, each entry sound)."""
        data = self.model_dump()
        data["servo"] = list(data.get("servo", [])) + list(entries)
        return design_from_dict(data, source=source)

    def with_task(self, **changes) -> Design:
        """Return a copy with some task fields replaced (validated; ``None`` values ignored).

        A new ``force_N`` below the design's trigger force (with no trigger given) keeps the
        design's trigger-to-force ratio: contact is detected on the way to the force, so a
        smaller force asked on the command line brings a proportionally smaller trigger.
        """
        data = self.model_dump()
        changes = {k: v for k, v in changes.items() if v is not None}
        task = data["task"]
        force = changes.get("force_N")
        if (force is not None and "trigger_force_N" not in changes
                and task["trigger_force_N"] > force):
            changes["trigger_force_N"] = force * task["trigger_force_N"] / task["force_N"]
        task.update(changes)
        return design_from_dict(data, source="task override")

    def with_lengths(self, lengths_m: list[float]) -> Design:
        """Return a copy with the arm's link lengths [l1, l2, l3] (m) replaced."""
        if self.robot is not None:
            raise DesignError(f"design '{self.name}' takes its arm from the URDF "
                              f"{Path(self.robot.urdf or self.robot.arm_urdf).name}: link lengths "
                              "cannot be set")
        data = self.model_dump()
        data["arm"]["lengths_m"] = list(lengths_m)
        return design_from_dict(data, source="link lengths")


def _format_validation_error(err: ValidationError, source: str) -> str:
    errors = err.errors()
    # an unknown key usually is a misspelt one: name it (with the missing key it replaces)
    extra = [e for e in errors if e["type"] == "extra_forbidden"]
    missing = [e for e in errors if e["type"] == "missing"]
    if extra:
        loc = ".".join(str(p) for p in extra[0]["loc"])
        parent = extra[0]["loc"][:-1]
        near = [".".join(str(p) for p in m["loc"]) for m in missing if m["loc"][:-1] == parent]
        hint = f" (did you mean '{near[0]}'?)" if near else "; remove it or check its spelling"
        return f"{source}: unknown field '{loc}'{hint}"
    first = errors[0]
    loc = ".".join(str(p) for p in first["loc"])
    if first["type"] == "missing":
        return f"{source}: missing field '{loc}'"
    msg = first["msg"].removeprefix("Value error, ")
    if not loc:  # a check across sections names its fields itself
        return f"{source}: {msg}"
    value = first.get("input")
    shown = "" if isinstance(value, dict) else f" = {value!r}"
    return f"{source}: field '{loc}'{shown}: {msg}"


def design_from_dict(data: dict, source: str = "design") -> Design:
    """Validate a nested dict as a :class:`Design`; errors name the field."""
    if isinstance(data, dict) and "contact" in data and "task" not in data:
        raise DesignError(
            f"{source}: the [contact] section is now [task] (wall_normal, force_N, "
            "friction_coefficient, tool_axis, orientation_tolerance_rad, clearance_m, "
            "trigger_force_N); see the default design (amdesign's data/default_design.toml)")
    try:
        return Design.model_validate(data)
    except ValidationError as err:
        errors = err.errors()
        in_table = all(e["loc"][:1] == ("optimize",) for e in errors)
        cls = OptimizeTableError if errors and in_table else DesignError
        raise cls(_format_validation_error(err, source)) from None


MAX_DESIGN_BYTES = 1 << 20
"""Largest design file read, bytes (1 MiB; the default design is 3 kB)."""
MAX_DESIGN_DEPTH = 8
"""Deepest nesting of tables and arrays in a design file (the default design: 3)."""


def _depth(value: object) -> int:
    """Nesting depth of dicts and lists in ``value`` (a scalar: 0), breadth first."""
    depth, level = 0, [value]
    while depth <= MAX_DESIGN_DEPTH:
        containers = [v for v in level if isinstance(v, dict | list)]
        if not containers:
            return depth
        depth += 1
        level = [c for v in containers for c in (v.values() if isinstance(v, dict) else v)]
    return depth


def load_design(path: str | Path | None = None) -> Design:
    """Read and validate a design TOML file; ``None`` gives the embedded default."""
    if path is None:
        return default_design()
    p = Path(path)
    if not p.is_file():
        raise DesignError(f"design file '{p}' does not exist")
    source = str(p)
    note_input(p)
    try:
        size = p.stat().st_size
        if size > MAX_DESIGN_BYTES:
            raise DesignError(f"{source}: {size} bytes; a design file is read up to "
                              f"{MAX_DESIGN_BYTES >> 10} KiB")
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise DesignError(f"{source}: not a UTF-8 text file (a design is TOML)") from None
    except OSError as err:
        raise DesignError(f"{source}: cannot be read: {err.strerror}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise DesignError(f"{source}: not valid TOML: {err}") from None
    except RecursionError:  # tomllib recurses once per nested array or inline table
        raise DesignError(f"{source}: arrays or tables nested too deeply to read; a design "
                          f"nests at most {MAX_DESIGN_DEPTH} levels") from None
    depth = _depth(data)
    if depth > MAX_DESIGN_DEPTH:
        raise DesignError(f"{source}: arrays or tables nested {depth} levels deep; a design "
                          f"nests at most {MAX_DESIGN_DEPTH}")
    if "robot" in data:
        default = tomllib.loads(read_data("default_design.toml"))
        data = fill_from_default(data, default, Path(path).parent, source)
    return design_from_dict(data, source=source)


def read_servo_entries(path: str | Path) -> list[dict]:
    """The ``[[servo]]`` tables of a TOML file (``--servos FILE.toml``), checked as a
    catalogue (CatalogueError names the entry and the field)."""
    read_catalogue_file(path)  # every entry sound, or one line naming what is not
    return list(tomllib.loads(Path(path).read_text(encoding="utf-8"))["servo"])


def _construct(cls: type[BaseModel], data: dict) -> BaseModel:
    """``cls`` from trusted ``data`` without validation: each nested table becomes the
    model its field names (pydantic's ``model_construct`` does not descend)."""
    values = {}
    for name, value in data.items():
        if isinstance(value, dict):
            annotation = cls.model_fields[name].annotation
            model = next(a for a in (annotation, *get_args(annotation))
                         if isinstance(a, type) and issubclass(a, BaseModel))
            value = _construct(model, value)
        values[name] = value
    return cls.model_construct(**values)


def default_design() -> Design:
    """The paper's reference design (DJI Matrice 100 with the 327 g RRR arm).

    Read from the embedded TOML without pydantic's validation: building the validators is
    most of the start-up of ``amdesign fk`` beyond Pinocchio's import. The embedded file
    is trusted, and a test holds this design equal, value and type, to the validated
    ``design_from_dict`` of the same file. Each call reads it anew (~2 ms): the models
    are frozen but hold lists, which no caller must be able to change for the others.
    """
    return _construct(Design, tomllib.loads(read_data("default_design.toml")))


_CATALOGUES: dict[tuple, tuple[Servo, ...]] = {}


def _catalogue(rule: float | None, entries_key: str) -> tuple[Servo, ...]:
    """A design's catalogue, remembered by its rule and its own entries (the entries'
    ``repr``, evaluated back): the shipped servos at the rule, then the design's."""
    key = (rule, entries_key)
    if key not in _CATALOGUES:
        ship_rule, ship_source = continuous_rule()
        r = ship_rule if rule is None else float(rule)
        src = ship_source if rule is None else "the design's arm.continuous_rule"
        own = servos_from_entries(ast.literal_eval(entries_key), r, src, "the design's "
                                  "[[servo]] tables")
        base = load_catalogue() if rule is None else with_rule(load_catalogue(), r)
        names = {s.name for s in base}
        for s in own:
            if s.name in names:
                raise CatalogueError(f"{s.catalogue}: servo '{s.name}' is already in the "
                                     "shipped catalogue (a name means one servo); give yours "
                                     "another name")
        if len(_CATALOGUES) > 64:
            _CATALOGUES.clear()
        _CATALOGUES[key] = tuple(base) + own
    return _CATALOGUES[key]
