"""Where the report's vehicle comes from, in words: the platform's name, the design file (or
that there is none) and every figure borrowed from another design, listed in one place and
marked where it is used (issue 27: honest labels for any robot).

Three kinds of vehicle: a generated design (its design file says everything), a design
file around a URDF (``[robot]``: the fields it leaves out are borrowed from the default
design, :attr:`~amdesign.robot_source.RobotSource.borrowed`), and a bare URDF (no design
file: every platform, end-effector and task figure is borrowed, but the body's mass, which
the URDF's root link gives).
"""

from __future__ import annotations

from dataclasses import dataclass

from amdesign.robot import Robot
from amdesign.robot_source import ARM_BORROWED, unread_with_urdf

SECTIONS = ("platform", "end_effector", "task")
"""The design sections a vehicle may borrow from."""
OWN = {"platform.name", "platform.mass_kg"}
"""What a bare URDF does not borrow: its name and its body's mass come from the URDF."""


@dataclass(frozen=True)
class Provenance:
    """The vehicle's labels. ``platform``: the platform's name; ``design_file``: the
    design file in words ("no design file" for a bare URDF); ``borrowed``: the borrowed
    fields ("platform.thrust_limit_N", ...) with their values; ``lender``: where from."""

    platform: str
    design_file: str
    borrowed: tuple[tuple[str, object], ...]
    lender: str

    def mark(self, field: str, value=None) -> str:
        """" (borrowed)" after a figure that is (and, when ``value`` is given, still has the
        borrowed value: the command line may have set it), else ""."""
        for f, v in self.borrowed:
            if f == field and (value is None or v == value):
                return " (borrowed)"
        return ""

    @property
    def fields(self) -> set[str]:
        return {f for f, _ in self.borrowed}


def _value(robot: Robot, field: str):
    section, _, key = field.partition(".")
    return getattr(getattr(robot.design, section), key)


def provenance(robot: Robot, design_file: str | None = None) -> Provenance:
    """The labels of ``robot``; ``design_file``: the path the user gave with ``--design``
    (None: the default design, or no design at all for a bare URDF)."""
    design = robot.design
    urdf = robot.source_urdf.name if robot.source_urdf is not None else "its URDF"
    where = f"design file {design_file}" if design_file else f"design '{design.name}'"
    if robot.from_design:
        return Provenance(design.platform.name, where, (), "")
    if design.robot is not None:  # a design file around a URDF
        fields = tuple(design.robot.borrowed)
        name = (design.platform.name if "platform.name" not in fields
                else f"{robot.root_link} (the root link of {urdf}; no platform name given)")
        return Provenance(name, where, tuple((f, _value(robot, f)) for f in fields),
                          "the default design")
    unread = unread_with_urdf(whole=True)
    fields = tuple(f"{s}.{k}" for s in SECTIONS for k in type(getattr(design, s)).model_fields
                   if f"{s}.{k}" not in OWN and f"{s}.{k}" not in unread) + (ARM_BORROWED,)
    lender = (f"design file {design_file}" if design_file
              else f"the default design '{design.name}'")
    return Provenance(f"{robot.root_link} (the root link of {urdf})", "no design file",
                      tuple((f, _value(robot, f)) for f in fields), lender)
