"""The servo catalogue: each servo's peak and continuous torque, voltage, speed, mass and
size, every figure with where it comes from.

A servo has two torque ratings, as motors are sized (ROBOTIS "Torque Ratings"; maxon,
Kollmorgen):

- the **peak** rating, the stall torque the maker quotes (the most it gives, briefly);
- the **continuous** rating, what it holds for long without overheating: the maker's
  continuous (rated) torque where one is published, else the catalogue's rule,
  ``continuous_rule`` × stall (0.20, ROBOTIS's published rule for servos rated in stall
  torque), with that rule's source.

The shipped catalogue is ``data/servos.toml``; a user adds servos with ``[[servo]]`` tables
in a design file or in a file given with ``--servos`` (the same schema). Torques are read in
the maker's unit (``_Nm`` or ``_kgcm``, exactly one) and converted once, here, to N·m.
``estimates`` names the figures that could not be checked against the maker.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

from amdesign.data import read_text as read_data
from amdesign.errors import CatalogueError

KGCM_TO_NM = 9.80665 / 100.0
"""One kg·cm (kilogram-force centimetre) in N·m."""

FIGURES = ("stall_torque", "continuous_torque", "voltage", "speed", "mass", "dimensions")
"""The figures of a servo a source or an estimate can name."""

RULE_DEFAULT = 0.20
RULE_SOURCE_DEFAULT = ("ROBOTIS, 'Torque Ratings' (2020): continuous torque = stall torque "
                       "× 0.20")
SHIPPED = "amdesign's catalogue (data/servos.toml)"
"""Where a shipped servo comes from (``Servo.catalogue``)."""

_KEYS = {"name", "maker", "stall_torque_Nm", "stall_torque_kgcm", "continuous_torque_Nm",
         "continuous_torque_kgcm", "voltage_V", "speed_s_per_60deg", "mass_kg",
         "dimensions_m", "estimates", "sources"}


@dataclass(frozen=True)
class Servo:
    """One servo. Torques N·m, voltage V, speed s per 60°, mass kg, size m (L, W, H).

    Attributes:
        peak_torque_Nm: the peak rating, the maker's stall torque at ``voltage_V``.
        continuous_torque_Nm: the continuous rating (the maker's, or the rule's).
        continuous_source: "maker" or "rule".
        continuous_rule: the rule's factor when ``continuous_source`` is "rule".
        estimates: the figures (of :data:`FIGURES`) not checked against the maker.
        sources: (figure, where it comes from) pairs.
        catalogue: where the entry comes from (the shipped catalogue, a file, a design).
    """

    name: str
    maker: str
    peak_torque_Nm: float
    continuous_torque_Nm: float
    continuous_source: str
    continuous_rule: float | None
    voltage_V: float
    speed_s_per_60deg: float
    mass_kg: float
    dimensions_m: tuple[float, float, float]
    estimates: tuple[str, ...]
    sources: tuple[tuple[str, str], ...]
    catalogue: str = SHIPPED

    @property
    def stall_torque_Nm(self) -> float:
        """The stall torque, N·m: the peak rating."""
        return self.peak_torque_Nm

    def source(self, figure: str) -> str:
        """Where ``figure`` comes from."""
        return dict(self.sources).get(figure, "")

    def estimated(self, figure: str) -> bool:
        """Whether ``figure`` is an estimate (not checked against the maker)."""
        return figure in self.estimates

    def to_dict(self) -> dict:
        """Plain dict for JSON (N·m, V, s, kg, m)."""
        return {"name": self.name, "maker": self.maker, "peak_torque_Nm": self.peak_torque_Nm,
                "continuous_torque_Nm": self.continuous_torque_Nm,
                "continuous_source": self.continuous_source,
                "continuous_rule": self.continuous_rule, "voltage_V": self.voltage_V,
                "speed_s_per_60deg": self.speed_s_per_60deg, "mass_kg": self.mass_kg,
                "dimensions_m": list(self.dimensions_m), "estimates": list(self.estimates),
                "sources": dict(self.sources), "catalogue": self.catalogue}


def _positive(where: str, field: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise CatalogueError(f"{where}: {field} = {value!r}: must be a number")
    v = float(value)
    if not (math.isfinite(v) and 0.0 < v <= 1e6):
        raise CatalogueError(f"{where}: {field} = {value!r}: must be a positive finite number")
    return v


def _torque(where: str, entry: Mapping, figure: str, required: bool) -> float | None:
    """The torque ``figure`` of an entry in N·m, from ``_Nm`` or ``_kgcm`` (exactly one)."""
    nm, kgcm = entry.get(f"{figure}_Nm"), entry.get(f"{figure}_kgcm")
    if nm is not None and kgcm is not None:
        raise CatalogueError(f"{where}: give {figure}_Nm or {figure}_kgcm, not both")
    if nm is None and kgcm is None:
        if required:
            raise CatalogueError(f"{where}: missing {figure}_Nm (or {figure}_kgcm), the "
                                 "maker's stall torque")
        return None
    if nm is not None:
        return _positive(where, f"{figure}_Nm", nm)
    return _positive(where, f"{figure}_kgcm", kgcm) * KGCM_TO_NM


def servo_from_entry(entry: Mapping, rule: float, rule_source: str, catalogue: str) -> Servo:
    """A :class:`Servo` from one ``[[servo]]`` table; CatalogueError names what is wrong."""
    if not isinstance(entry, Mapping):
        raise CatalogueError(f"{catalogue}: a [[servo]] entry must be a table, got "
                             f"{type(entry).__name__}")
    name = entry.get("name")
    if not isinstance(name, str) or not name.strip():
        raise CatalogueError(f"{catalogue}: a [[servo]] entry needs a name (text)")
    where = f"{catalogue}: servo '{name}'"
    unknown = sorted(set(entry) - _KEYS)
    if unknown:
        # a misspelt field: the closest name (as the design file's errors give it)
        near = difflib.get_close_matches(unknown[0], sorted(_KEYS), n=1, cutoff=0.6)
        hint = (f" (did you mean '{near[0]}'?)" if near else "; allowed: "
                + ", ".join(sorted(_KEYS)))
        raise CatalogueError(f"{where}: unknown field '{unknown[0]}'{hint}")
    peak = _torque(where, entry, "stall_torque", True)
    cont = _torque(where, entry, "continuous_torque", False)
    if cont is not None and cont > peak * (1 + 1e-12):
        raise CatalogueError(f"{where}: continuous torque {cont:.4g} N·m is above its peak "
                             f"(stall) torque {peak:.4g} N·m; a servo holds less than its "
                             "stall torque for long")
    dims = entry.get("dimensions_m")
    if not (isinstance(dims, list) and len(dims) == 3):
        raise CatalogueError(f"{where}: dimensions_m must be three lengths [L, W, H] in m")
    estimates = entry.get("estimates", [])
    if not (isinstance(estimates, list) and all(e in FIGURES for e in estimates)):
        raise CatalogueError(f"{where}: estimates = {estimates!r}: a list of any of "
                             + ", ".join(FIGURES))
    sources = entry.get("sources", {})
    if not isinstance(sources, Mapping) or not all(isinstance(v, str) for v in sources.values()):
        raise CatalogueError(f"{where}: sources must be a table of text, figure = \"where\"")
    srcs = {k: v for k, v in sources.items()}
    if cont is None:
        srcs["continuous_torque"] = (f"{rule:g} × stall torque, the rule for servos rated in "
                                     f"stall torque: {rule_source}")
    maker = entry.get("maker", "")
    return Servo(
        name=name.strip(), maker=str(maker), peak_torque_Nm=peak,
        continuous_torque_Nm=rule * peak if cont is None else cont,
        continuous_source="rule" if cont is None else "maker",
        continuous_rule=rule if cont is None else None,
        voltage_V=_positive(where, "voltage_V", entry.get("voltage_V")),
        speed_s_per_60deg=_positive(where, "speed_s_per_60deg", entry.get("speed_s_per_60deg")),
        mass_kg=_positive(where, "mass_kg", entry.get("mass_kg")),
        dimensions_m=tuple(_positive(where, "dimensions_m", v) for v in dims),  # type: ignore
        estimates=tuple(estimates),
        sources=tuple(sorted(srcs.items())), catalogue=catalogue,
    )


def check_rule(rule: Any, where: str) -> float:
    """A continuous-torque rule: a factor in (0, 1]."""
    if isinstance(rule, bool) or not isinstance(rule, int | float) or not (
            math.isfinite(rule) and 0.0 < rule <= 1.0):
        raise CatalogueError(f"{where}: continuous_rule = {rule!r}: must be a factor in (0, 1] "
                             "(continuous torque = rule × stall torque)")
    return float(rule)


def servos_from_entries(entries: Iterable[Mapping], rule: float, rule_source: str,
                        catalogue: str) -> tuple[Servo, ...]:
    """The servos of several ``[[servo]]`` tables, names unique among them."""
    out: list[Servo] = []
    for entry in entries:
        s = servo_from_entry(entry, rule, rule_source, catalogue)
        if any(o.name == s.name for o in out):
            raise CatalogueError(f"{catalogue}: servo '{s.name}' is listed twice")
        out.append(s)
    return tuple(out)


@lru_cache(maxsize=1)
def shipped() -> tuple[tuple[Servo, ...], float, str]:
    """The shipped catalogue: (servos, continuous rule, the rule's source)."""
    doc = tomllib.loads(read_data("servos.toml"))
    rule = check_rule(doc.get("continuous_rule", RULE_DEFAULT), SHIPPED)
    source = str(doc.get("continuous_rule_source", RULE_SOURCE_DEFAULT))
    return servos_from_entries(doc.get("servo", []), rule, source, SHIPPED), rule, source


def load_catalogue() -> tuple[Servo, ...]:
    """Every servo of the shipped catalogue, in file order."""
    return shipped()[0]


def continuous_rule() -> tuple[float, str]:
    """The shipped catalogue's continuous-torque rule and its source."""
    _, rule, source = shipped()
    return rule, source


def with_rule(servos: Iterable[Servo], rule: float) -> tuple[Servo, ...]:
    """``servos`` with the continuous torque of every rule-rated servo at ``rule`` × stall
    (a design's own rule); servos with the maker's continuous torque keep it."""
    out = []
    for s in servos:
        if s.continuous_source == "rule" and s.continuous_rule != rule:
            src = dict(s.sources)
            src["continuous_torque"] = f"{rule:g} × stall torque, the design's continuous_rule"
            s = dataclasses.replace(s, continuous_torque_Nm=rule * s.peak_torque_Nm,
                                    continuous_rule=rule, sources=tuple(sorted(src.items())))
        out.append(s)
    return tuple(out)


def merged(extra: Iterable[Servo]) -> tuple[Servo, ...]:
    """The shipped catalogue and ``extra`` servos; an extra name that is already shipped is
    an error (a servo name means one servo)."""
    base = load_catalogue()
    names = {s.name for s in base}
    out = list(base)
    for s in extra:
        if s.name in names:
            raise CatalogueError(f"{s.catalogue}: servo '{s.name}' is already in the catalogue "
                                 "(a name means one servo); give yours another name")
        names.add(s.name)
        out.append(s)
    return tuple(out)


def find_servo(name: str, catalogue: Iterable[Servo] | None = None) -> Servo:
    """The servo ``name`` of ``catalogue`` (default: the shipped one); CatalogueError names
    the known servos otherwise."""
    cat = tuple(load_catalogue() if catalogue is None else catalogue)
    for servo in cat:
        if servo.name == name:
            return servo
    raise CatalogueError(f"servo '{name}' is not in the catalogue; known servos: "
                         + ", ".join(s.name for s in cat))


def get_servo(name: str) -> Servo:
    """A shipped servo by its exact name."""
    return find_servo(name)


def read_catalogue_file(path, rule: float | None = None) -> tuple[Servo, ...]:
    """The ``[[servo]]`` tables of a TOML file (``--servos FILE.toml``); ``rule``: the
    continuous-torque rule for servos without a continuous torque (default: the file's
    ``continuous_rule``, else the shipped catalogue's)."""
    p = Path(path)
    if not p.is_file():
        raise CatalogueError(f"servo catalogue '{p}' does not exist")
    try:
        doc = tomllib.loads(p.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as err:
        raise CatalogueError(f"servo catalogue '{p}': not valid TOML: {err}") from None
    if not isinstance(doc.get("servo"), list) or not doc["servo"]:
        raise CatalogueError(f"servo catalogue '{p}': no [[servo]] tables")
    ship_rule, ship_source = continuous_rule()
    r = check_rule(doc["continuous_rule"], str(p)) if "continuous_rule" in doc else ship_rule
    r = r if rule is None else rule
    source = str(doc.get("continuous_rule_source", ship_source))
    return servos_from_entries(doc["servo"], r, source, str(p))
