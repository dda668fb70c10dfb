"""The design of an aerial manipulator: platform, arm, end-effector and contact task.

A :class:`Design` is read from a TOML file (or the embedded default, the paper's
DJI Matrice 100 with its RRR arm) and validated by pydantic. Every field is in SI
units (m, kg, N, rad, s); the unit is part of the field name. Unknown or missing
fields and bad values raise :class:`~amdesign.errors.DesignError` naming the field.
"""

from __future__ import annotations

import ast
import difflib
import tomllib
from pathlib import Path
from typing import Annotated, get_args

from pydantic import (
    BaseModel,
    Field,
    ValidationError,
    model_validator,
)

from amdesign.data import read_text as read_data
from amdesign.errors import CatalogueError, DesignError, OptimizeTableError
from amdesign.io import note_input
from amdesign.optimize_ranges import OptimizeRanges
from amdesign.platform import Platform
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


def _field_names(loc: tuple) -> list[str]:
    """The field names of the design section at ``loc`` (() the top level; [] when the
    path does not lead to a section, a list's entries say)."""
    model: type[BaseModel] | None = Design
    for part in loc:
        field = model.model_fields.get(str(part)) if model is not None else None
        if field is None:
            return []
        candidates = [field.annotation, *get_args(field.annotation)]
        model = next((c for c in candidates if isinstance(c, type)
                      and issubclass(c, BaseModel)), None)
    return list(model.model_fields) if model is not None else []


def _format_validation_error(err: ValidationError, source: str) -> str:
    errors = err.errors()
    # an unknown key usually is a misspelt one: name it (with the missing key it replaces)
    extra = [e for e in errors if e["type"] == "extra_forbidden"]
    missing = [e for e in errors if e["type"] == "missing"]
    if extra:
        loc = ".".join(str(p) for p in extra[0]["loc"])
        parent, key = extra[0]["loc"][:-1], str(extra[0]["loc"][-1])
        known = _field_names(parent)
        # the section's missing keys first (a misspelt key leaves its own one missing)
        gone = [str(m["loc"][-1]) for m in missing if m["loc"][:-1] == parent]
        near = (difflib.get_close_matches(key, gone, n=1, cutoff=0.6)
                or difflib.get_close_matches(key, known, n=1, cutoff=0.6))
        prefix = ".".join(str(p) for p in parent)
        if near:
            hint = f" (did you mean '{prefix + '.' if prefix else ''}{near[0]}'?)"
        elif known:
            hint = f"; remove it or check its spelling (allowed: {', '.join(known)})"
        else:
            hint = "; remove it or check its spelling"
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


def load_design(path: str | Path | None = None, servo_entries: list[dict] = (),
                servo_source: str = "the added servo tables") -> Design:
    """Read and validate a design TOML file; ``None`` gives the embedded default.
    ``servo_entries``: more ``[[servo]]`` tables (``--servos FILE``, from
    :func:`read_servo_entries`), added before the design is checked, so that its
    ``arm.servos`` may name them (``servo_source`` names them in errors)."""
    if path is None:
        d = default_design()
        return d.with_servo_entries(list(servo_entries), servo_source) if servo_entries else d
    p = Path(path)
    if p.is_dir():  # '' on the command line arrives as '.'
        raise DesignError(f"design file '{p}' is a folder; give a design TOML file")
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
    if servo_entries and isinstance(data.get("servo", []), list):  # else: refused below
        data["servo"] = [*data.get("servo", []), *servo_entries]
        source = f"{source} with {servo_source}"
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
