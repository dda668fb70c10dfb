"""A design file around a URDF: the ``[robot]`` section and how its URDF is found.

```toml
name = "borinot"
[robot]
urdf = "example-robot-data:borinot_description/urdf/borinot_flying_arm_2.urdf"
ee_frame = "flying_arm_2__ee"      # a link or joint name, or link:NAME / joint:NAME
[platform]                          # any Platform field; the rest is borrowed (and said so)
name = "Borinot"
[task]                              # the task; tool_axis is the tool's axis in the ee frame
tool_axis = [1.0, 0.0, 0.0]
```

``urdf`` is a path relative to the design file, an absolute path, or
``example-robot-data:RELATIVE`` — a file under example-robot-data's ``robots/`` folder,
found through the installed ``example-robot-data`` distribution (its
``cmeel.prefix/share/example-robot-data`` folder), so no path depends on the machine.

A design with ``[robot]`` takes its arm from the URDF (no ``[arm]`` section: the peak
check's ``arm.safety_factor`` is borrowed). Every ``[platform]``, ``[end_effector]`` and
``[task]`` field it does not give is borrowed from the default design and listed in
:attr:`RobotSource.borrowed`, ``arm.safety_factor`` with them; ``platform.mass_kg``
comes from the URDF's root link when not given. Lengths in m, masses in kg.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

from amdesign.errors import DesignError
from amdesign.urdf_read import check_urdf_file

ERD_PREFIX = "example-robot-data:"
FILLED_SECTIONS = ("platform", "end_effector", "task")


def example_robot_data_dir() -> Path:
    """The folder that holds example-robot-data's ``robots/`` (its package root)."""
    from importlib import metadata  # lazy: ~50 ms that only third-party URDFs need

    dist = metadata.distribution("example-robot-data")
    return Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data")))


def example_robot_urdf(relative: str) -> Path:
    """Path of a URDF shipped by example-robot-data, e.g.
    ``borinot_description/urdf/borinot_flying_arm_2.urdf``."""
    return example_robot_data_dir() / "robots" / relative


class RobotSource(BaseModel):
    """The ``[robot]`` section: the URDF (resolved to a path at load) — either ``urdf``, a
    whole multirotor-with-arm, or ``arm_urdf``, an arm whose link ``arm_root`` (default: its
    root link) is fixed to the body generated from ``[platform]`` at ``mount_xyz_m`` /
    ``mount_rpy_rad`` (m, rad, body frame) — its end-effector frame, the tool axis in that
    frame (unit vector), and what the file borrowed."""

    model_config = ConfigDict(extra="forbid", frozen=True, defer_build=True)  # see design._Strict

    urdf: Annotated[str, Field(min_length=1)] | None = None
    arm_urdf: Annotated[str, Field(min_length=1)] | None = None
    arm_root: str | None = None
    mount_xyz_m: Annotated[list[Annotated[float, Field(allow_inf_nan=False)]],
                           Field(min_length=3, max_length=3)] = [0.0, 0.0, 0.0]
    mount_rpy_rad: Annotated[list[Annotated[float, Field(allow_inf_nan=False)]],
                             Field(min_length=3, max_length=3)] = [0.0, 0.0, 0.0]
    ee_frame: Annotated[str, Field(min_length=1)]
    borrowed: list[str] = []
    from_urdf: list[str] = []


def resolve_urdf(text: str, base_dir: Path, source: str) -> Path:
    """The URDF path that ``[robot] urdf = text`` names (see the module docstring)."""
    if text.startswith(ERD_PREFIX):
        from importlib import metadata

        try:
            path = example_robot_urdf(text[len(ERD_PREFIX):])
        except metadata.PackageNotFoundError:
            raise DesignError(f"{source}: robot.urdf '{text}' needs the example-robot-data "
                              "package (pip install example-robot-data)") from None
    else:
        path = Path(text).expanduser()
        if not path.is_absolute():
            path = base_dir / path
    if not path.is_file():
        raise DesignError(f"{source}: robot.urdf '{text}': no such file ({path})")
    return path.resolve()


def urdf_root_mass_kg(path: Path, source: str) -> float:
    """Mass (kg) of the URDF's root link (the link no joint has as child)."""
    import xml.etree.ElementTree as ET  # here: only a design around a URDF reads one
    check_urdf_file(path)  # no entities, bounded size, before ElementTree sees it
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as err:
        raise DesignError(f"{source}: robot.urdf '{path}' cannot be read: {err}") from None
    children = {c.get("link") for j in root.iter("joint") for c in j.iter("child")}
    roots = [link for link in root.iter("link") if link.get("name") not in children]
    mass = roots[0].find("inertial/mass") if len(roots) == 1 else None
    try:
        value = float(mass.get("value")) if mass is not None else 0.0
    except (TypeError, ValueError):
        value = 0.0
    if not (math.isfinite(value) and value > 0.0):
        raise DesignError(f"{source}: the root link of '{path}' has no mass; give "
                          "platform.mass_kg in the design file")
    return value


ARM_BORROWED = "arm.safety_factor"
"""What a URDF's arm borrows of ``[arm]`` (its joints, limits and ratings are the URDF's):
the peak check's safety factor."""

BODY_ONLY = ("platform.body_size_m", "platform.body_com_m")
"""Platform fields only the generated body reads (its box, its CoM): a whole-vehicle URDF
has its own body, so they are not borrowed (nothing reads them). The motors' mass is: the
platform's check (``rotor_count × motor_mass_kg < mass_kg``) reads it."""

TOOL_ONLY = ("end_effector.length_m", "end_effector.mass_kg")
"""End-effector fields only the design-built arm reads (its tool's cylinder): a URDF arm
has its own tool; its spring (stiffness, preload, damping, travel) is still the design's."""


def unread_with_urdf(whole: bool) -> frozenset[str]:
    """The default design's fields no analysis reads for a URDF arm (``whole``: a URDF of
    the whole vehicle, else an arm URDF on the generated body): not listed as borrowed."""
    return frozenset(TOOL_ONLY + (BODY_ONLY if whole else ()))


def fill_from_default(data: dict, default: dict, base_dir: Path, source: str) -> dict:
    """The design dict of a file with ``[robot]``: its URDF resolved, every missing
    platform/end-effector/task field from ``default`` (named in ``robot.borrowed``),
    the platform mass from the URDF when not given (named in ``robot.from_urdf``)."""
    if "arm" in data:
        raise DesignError(f"{source}: a design with [robot] takes its arm from the URDF; "
                          "remove the [arm] section")
    robot = dict(data["robot"]) if isinstance(data["robot"], dict) else None
    kinds = [k for k in ("urdf", "arm_urdf") if robot is not None and k in robot]
    if robot is None or len(kinds) != 1 or not isinstance(robot[kinds[0]], str):
        raise DesignError(f"{source}: [robot] needs one of urdf = \"path\" (the whole "
                          "vehicle) or arm_urdf = \"path\" (an arm for the [platform] body), "
                          "relative to the design file or example-robot-data:RELATIVE, and "
                          "ee_frame = \"NAME\"")
    for key in ("borrowed", "from_urdf"):
        if key in robot:
            raise DesignError(f"{source}: robot.{key} is written by amdesign, not read")
    path = resolve_urdf(robot[kinds[0]], base_dir, source)
    robot[kinds[0]] = str(path)
    whole = kinds[0] == "urdf"
    out = dict(data)
    borrowed, from_urdf = [], []
    for section in FILLED_SECTIONS:
        given = data.get(section, {})
        if not isinstance(given, dict):
            raise DesignError(f"{source}: [{section}] must be a table")
        merged = dict(default[section])
        merged.update(given)
        if section == "platform" and "mass_kg" not in given and whole:
            merged["mass_kg"] = urdf_root_mass_kg(path, source)
            from_urdf.append("platform.mass_kg")
        borrowed += [f"{section}.{k}" for k in default[section]
                     if k not in given and f"{section}.{k}" not in from_urdf
                     and f"{section}.{k}" not in unread_with_urdf(whole)]
        out[section] = merged
    out["arm"] = default["arm"]  # the URDF is the arm; of [arm] only the safety factor counts
    borrowed.append(ARM_BORROWED)
    robot["borrowed"], robot["from_urdf"] = borrowed, from_urdf
    out["robot"] = robot
    return out
