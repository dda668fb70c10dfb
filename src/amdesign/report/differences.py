"""What differs between designs before any number is compared: the task and the
assumptions each design's verdict rests on (:mod:`amdesign.assumptions`), and the estimated
figures of each design's own servos. ``amdesign compare`` prints them first and the
comparison page opens with them.
"""

from __future__ import annotations

from pathlib import Path

from amdesign.assumptions import assumptions
from amdesign.formatting import counted, digits_apart

SAME = "same task and assumptions for every design"
"""What the comparison says when nothing differs."""


def differences_title(n: int) -> str:
    """The title of the table of :func:`differences` (``n`` rows)."""
    return (f"The designs answer different tasks or rest on different assumptions ({n}): "
            "read the numbers below with these in mind")


def estimates_title(n: int) -> str:
    """The title of the table of :func:`servo_estimates` (``n`` rows)."""
    return (f"Servo figures that are estimates ({n}: the catalogue's estimates or the "
            "continuous-torque rule), of the servos each design uses: each design's "
            "numbers rest on its own")


NOT_USED = "(servo not used)"
"""A servo figure's cell for a design without that servo."""


def _stated(assessments) -> tuple[dict[str, list[str]], set[str]]:
    """Every task field and assumption per design, in the order the first design states
    them: {what: one value per design, '(not stated)' or :data:`NOT_USED` where the design
    has none}, and which of them are a servo's estimated figures."""
    rows: dict[str, list[str]] = {}
    servo_rows: set[str] = set()
    for k, a in enumerate(assessments):
        stated = {f"task.{f}": (repr(v), None) for f, v in a.task.to_dict().items()}
        stated |= {f"assumption: {x.name}": (x.value, x.servo)
                   for x in assumptions(a.vehicle, a.task, a.overrides)}
        for what, (value, servo) in stated.items():
            if servo is not None:
                servo_rows.add(what)
            rows.setdefault(what, [None] * len(assessments))[k] = value
    for what, values in rows.items():
        blank = NOT_USED if what in servo_rows else "(not stated)"
        rows[what] = [blank if v is None else v for v in values]
    return rows, servo_rows


def differences(assessments) -> list[dict]:
    """Every task field and every assumption whose value differs between the designs, in
    the order the first design states them: {what, values (one per design, as stated)}.
    Read before any number: designs asked different things are not comparable as-is. A
    servo's estimated figure differs only where two designs use that servo with different
    figures: a servo one design uses and another does not is a design choice, listed by
    :func:`servo_estimates`."""
    rows, servo_rows = _stated(assessments)
    out = []
    for what, values in rows.items():
        used = [v for v in values if v != NOT_USED] if what in servo_rows else values
        if len(set(used)) > 1:
            out.append({"what": what, "values": values})
    return out


def servo_estimates(assessments) -> list[dict]:
    """The estimated figures of each design's own servos that differences() leaves out
    (used by one design and not another, or by all with one value): {what, values}, one
    value per design (:data:`NOT_USED` where the design has no such servo). Each design's
    numbers rest on its own."""
    rows, servo_rows = _stated(assessments)
    listed = {d["what"] for d in differences(assessments)}
    return [{"what": w, "values": v} for w, v in rows.items()
            if w in servo_rows and w not in listed]


DESIGN_SECTIONS = ("platform", "arm", "end_effector", "robot")
"""The design file's sections whose fields :func:`design_changes` compares (the task is
:func:`differences`'; the name, description, servo tables and optimiser ranges are not
the build)."""


def design_changes(assessments) -> list[dict]:
    """The design fields whose values differ between the designs (the build each one
    is: link lengths, servos and their own figures, platform figures, ...), in the first
    design's order: {what: 'section.field', values: one per design, as written}. What the
    comparison compares, stated before its numbers. A design around a URDF has the URDF's
    arm (its ``[arm]`` is a placeholder: "(the URDF's)") and its URDF by file name;
    the bookkeeping of what it borrowed is left out."""
    rows: dict[str, list] = {}
    n = len(assessments)
    for k, a in enumerate(assessments):
        design = a.vehicle.design
        for what, value in _build(design).items():
            rows.setdefault(what, [_ABSENT] * n)[k] = value
    out = []
    for what, values in rows.items():
        present = [v for v in values if v is not _ABSENT]
        if what.startswith("servo ") and len(present) < 2:
            continue  # a servo one design uses: arm.servos says so, not its figures
        if any(v != values[0] for v in values[1:]):  # the values, not their rounding
            out.append({"what": what, "values": _apart(values)})
    return out


_ABSENT = object()
"""A field a design does not have (another design's section or servo)."""

_BOOKKEEPING = ("borrowed", "from_urdf")
"""Fields of ``[robot]`` that record where figures came from, not the build."""


def _build(design) -> dict:
    """The fields of the build a design describes, by 'section.field'."""
    d = design.model_dump()
    out: dict = {}
    for section in DESIGN_SECTIONS:
        fields = d.get(section)
        if section == "arm" and design.robot is not None:
            out["arm"] = "(the URDF's)"
            continue
        if not isinstance(fields, dict):
            continue
        for field, value in fields.items():
            if value is None or (section == "robot" and field in _BOOKKEEPING):
                continue  # a field left unset is no part of the build
            if section == "robot" and field in ("urdf", "arm_urdf") and value:
                value = Path(str(value)).name  # by file name: a path is where it lies
            out[f"{section}.{field}"] = value
    # the figures of the servos each design uses (its own [[servo]] tables included)
    if design.robot is None:
        for name in dict.fromkeys(design.arm.servos):
            servo = design.servo_named(name)
            for field in SERVO_FIGURES:
                out[f"servo {name}: {field}"] = getattr(servo, field, None)
    return out


SERVO_FIGURES = ("peak_torque_Nm", "continuous_torque_Nm", "mass_kg")
"""The servo figures :func:`design_changes` compares, N·m and kg: two designs may each
define a servo of one name in their own [[servo]] tables with other figures."""


def _apart(values: list) -> list[str]:
    """The values as a reader compares them, with the digits that tell them apart (a
    number, or a list of numbers position by position)."""
    flat = [_numbers(v) for v in values if v is not _ABSENT]
    digits = 4
    for xs in flat:
        for ys in flat:
            if len(xs) == len(ys):
                for x, y in zip(xs, ys, strict=True):
                    digits = max(digits, digits_apart(x, y, 4))
    return ["(none)" if v is _ABSENT else _shown(v, digits) for v in values]


def _numbers(value) -> list[float]:
    """The floats of a field's value, in order (a number, or a list of them)."""
    if isinstance(value, float):
        return [value]
    if isinstance(value, list | tuple):
        return [x for v in value for x in _numbers(v)]
    return []


def changes_title(n: int) -> str:
    """The title of the table of :func:`design_changes` (``n`` rows)."""
    return f"What the designs change ({counted(n, 'design field')})"


def _shown(value, digits: int = 4) -> str:
    """A design field's value as a reader compares it: numbers to ``digits`` significant
    digits, lists joined, text as written."""
    if isinstance(value, bool) or value is None:
        return str(value)
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    if isinstance(value, list | tuple):
        return ", ".join(_shown(v, digits) for v in value)
    if isinstance(value, dict):
        return "; ".join(f"{k} {_shown(v, digits)}" for k, v in value.items())
    return str(value)
