"""The optimisation's result: every evaluation, the front, the recommendation with its
checks, the default design beside it, and the design file written for it."""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from functools import cached_property

from amdesign.design import Design, design_from_dict
from amdesign.errors import AmdesignError
from amdesign.optimize.breaks import BREAK_RULE, BreakPoint, break_points
from amdesign.optimize.checks import LocalCheck, Robustness
from amdesign.optimize.evaluation import Evaluation
from amdesign.optimize.rule import Requirements, constraints, feasible, shortfall, violations
from amdesign.optimize.space import HEIGHT_STEP_M, SENSES, DesignSpace, OptimizeOptions
from amdesign.optimize.variables import LABELS, design_values, key, with_values
from amdesign.results import jsonable


@dataclass(frozen=True)
class OptimizeResult:
    """The optimisation: every evaluation (in the order made), the deduplicated front and
    the pick (indices into :attr:`evaluations`), the default design (``reference``: its own
    values, servos chosen; ``given``: as the file has it), and the checks of the pick."""

    space: DesignSpace
    options: OptimizeOptions
    requirements: Requirements
    evaluations: list[Evaluation]
    front: list[int]
    best: int | None
    reference: Evaluation
    given: Evaluation
    local: LocalCheck | None
    bounds: list[dict]
    robustness: Robustness | None
    verified: dict | None
    rejected: list[dict]
    generations: int
    searched: int
    wall_time_s: float
    executor: str
    workers: int
    design_name: str

    @property
    def recommended(self) -> Evaluation | None:
        return self.evaluations[self.best] if self.best is not None else None

    @property
    def feasible(self) -> list[int]:
        """Indices of the feasible evaluations inside the ranges (a design rejected at the
        report's samples is not)."""
        gone = {key(x["values"]) for x in self.rejected}
        return [i for i, e in enumerate(self.evaluations)
                if self.space.inside(e.values) and key(e.values) not in gone
                and feasible(e, self.requirements)]

    @property
    def feasible_count(self) -> int:
        return len(self.feasible)

    @property
    def inside_count(self) -> int:
        return sum(self.space.inside(e.values) for e in self.evaluations)

    @property
    def nearest(self) -> Evaluation | None:
        """With nothing feasible, the evaluation of least total shortfall."""
        if self.best is not None or not self.evaluations:
            return None
        cost = [sum(max(0.0, s) for s in shortfall(e, self.requirements))
                for e in self.evaluations]
        return self.evaluations[min(range(len(cost)), key=cost.__getitem__)]

    @cached_property
    def break_points(self) -> list[BreakPoint]:
        """Where each tolerance changes the recommendation, from these evaluations
        (:mod:`amdesign.optimize.breaks`)."""
        return break_points(self.evaluations, self.best, self.requirements, self.options,
                            self.space, self.rejected)

    def verify_text(self) -> str:
        """The re-assessment in words: the samples, designs re-checked and rejected."""
        v = self.verified
        if v is None:
            return ("not re-assessed (--verify-samples 0)" if self.options.verify_samples <= 0
                    else "not re-assessed (nothing to recommend)")
        n, k = v.get("checked", 1), v.get("rejected", len(self.rejected))
        head = (f"re-assessed at {v['samples']} samples: {n} design(s) re-checked, "
                f"{k} rejected (FAILs there; never re-checked or picked again)")
        if self.best is None:
            return head + "; no design is left to recommend"
        if not v["fails"]:
            return head + "; the recommendation: no FAIL"
        return (head + f"; the cap of {v.get('cap', n)} re-checks reached, the recommendation "
                f"FAILs there ({len(v['fails'])}): " + "; ".join(v["fails"][:2]))

    def counts_text(self) -> str:
        """The one count, everywhere (figure, table, text)."""
        return (f"{self.feasible_count} feasible of {self.inside_count} designs evaluated in "
                f"the ranges, {len(self.front)} on the Pareto front (designs closer than the "
                "resolution merged)")

    def evaluation_dict(self, e: Evaluation) -> dict:
        d = e.to_dict()
        d["feasible"] = feasible(e, self.requirements)
        d["constraints"] = constraints(e, self.requirements)
        d["violations"] = violations(e, self.requirements)
        return d

    def comparison(self) -> list[dict]:
        """The recommendation against the default design, per objective: both values and
        the change."""
        b, r = self.recommended, self.reference
        if b is None:
            return []
        out = []
        for k in ("arm_mass_kg", "cog_shift_max_m", "margin", "application_area_m2"):
            vb, vr = b.figure(k), r.figure(k)
            out.append({"objective": k, "sense": SENSES[k], "recommended": vb, "default": vr,
                        "change": vb - vr if math.isfinite(vb) and math.isfinite(vr) else None})
        return out

    def to_dict(self) -> dict:
        """The JSON document of ``amdesign optimize``."""
        ev = self.evaluations
        return jsonable({
            "design": self.design_name,
            "objective": self.options.objective,
            "rule": self.options.rule,
            "requirements": self.requirements.to_dict(),
            "height_step_m": HEIGHT_STEP_M,
            "options": self.options.to_dict(),
            "space": self.space.to_dict(),
            "method": self.space.method,
            "generations": self.generations,
            "evaluated_in_search": self.searched,
            "evaluated": len(ev),
            "evaluated_in_ranges": self.inside_count,
            "feasible_count": self.feasible_count,
            "front_count": len(self.front),
            "pareto": [self.evaluation_dict(ev[i]) for i in self.front],
            "best": None if self.best is None else self.evaluation_dict(ev[self.best]),
            "comparison": self.comparison(),
            "reference": self.evaluation_dict(self.reference),
            "given": self.evaluation_dict(self.given),
            "nearest": None if self.nearest is None else self.evaluation_dict(self.nearest),
            "local_check": None if self.local is None else self.local.to_dict(),
            "bounds": self.bounds,
            "robustness": None if self.robustness is None else self.robustness.to_dict(),
            "verified": self.verified,
            "verify_text": self.verify_text(),
            "rejected": self.rejected,
            "rejected_count": len(self.rejected),
            "break_rule": BREAK_RULE,
            "break_points": [b.to_dict() for b in self.break_points],
            "wall_time_s": self.wall_time_s,
            "executor": self.executor,
            "workers": self.workers,
        })


NAME_LENGTH = 64
"""A design's name is at most 64 characters (a report folder's name)."""


def servo_label(name: str) -> str:
    """A servo's short name: the model, the catalogue name's last word ("Dynamixel
    MX-64AT" -> "MX-64AT")."""
    return name.split()[-1] if name.split() else name


MOVED_TAGS = (("mount_x_m", "x"), ("mount_z_m", "z"), ("tool_m", "t"))
"""The variables a built design's name states when they differ from the original's."""


def built_name(design_name: str, evaluation: Evaluation, servos: list[str],
               original: dict[str, float] | None = None) -> str:
    """``<name>-opt-<l1>-<l2>-<l3 in mm>[-x<mount x>][-z<mount z>][-t<tool>]-<servo>_<servo>_
    <servo>`` (mm; the mount and tool only where they differ from ``original``, the
    original design's values; servo models, see :func:`servo_label`), characters a name
    may not hold made ``_``; the original name is shortened first when the whole is over
    :data:`NAME_LENGTH`. Two builds differ in name when any variable or servo differs."""
    mm = "-".join(f"{v * 1000:g}" for v in evaluation.lengths)
    for k, tag in MOVED_TAGS if original is not None else ():
        v = float(evaluation.values[k])
        if abs(v - float(original[k])) > 1e-12:
            mm += f"-{tag}{v * 1000:g}"
    tail = f"-opt-{mm}-" + "_".join(servo_label(s) for s in servos)
    tail = re.sub(r"[^A-Za-z0-9_.-]", "_", tail)[:NAME_LENGTH - 1]
    return design_name[:NAME_LENGTH - len(tail)] + tail


def as_built(design: Design, evaluation: Evaluation, rename: bool = False) -> Design:
    """The design with the evaluation's values and servos; ``rename`` gives it its own
    name (:func:`built_name`: lengths and servos, so that its report does not overwrite
    the original's and two builds of the same lengths differ) and a description
    (``... l2 320 mm, l3 205 mm, MX-64AT/MX-106T/STS3215``)."""
    d = with_values(design, evaluation.values)
    data = d.model_dump()
    if evaluation.servos is not None:
        data["arm"]["servos"] = list(evaluation.servos)
    if rename:
        servos = list(data["arm"]["servos"])
        data["name"] = built_name(design.name, evaluation, servos, design_values(design))
        data["description"] = (
            f"{design.name} optimised by amdesign optimize: "
            + ", ".join(f"{LABELS[k]} {v * 1000:g} mm" for k, v in evaluation.values.items())
            + ", " + "/".join(servo_label(s) for s in servos)
            + f" ({', '.join(servos)})")
    return design_from_dict(data, source="optimize")


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int | float):
        f = float(v)
        if isinstance(v, int):
            return str(v)
        return repr(f) if math.isfinite(f) else ("inf" if f > 0 else "-inf" if f < 0 else "nan")
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise AmdesignError(f"cannot write {type(v).__name__} to TOML")


def design_toml(design: Design, comment: str = "") -> str:
    """The design as a TOML file that ``--design`` reads back to the same design."""
    data = design.model_dump()
    lines = [f"# {c}" for c in comment.splitlines()] if comment else []
    tables = []
    for k, v in data.items():
        if isinstance(v, dict):
            tables.append((k, v))
        elif v is not None:
            lines.append(f"{k} = {_toml_value(v)}")
    for name, table in tables:
        lines.append("")
        lines.append(f"[{name}]")
        for k, v in table.items():
            if isinstance(v, dict):
                raise AmdesignError(f"design field {name}.{k}: nested tables are not supported")
            if v is not None:
                lines.append(f"{k} = {_toml_value(v)}")
    return "\n".join(lines) + "\n"
