"""The servo catalogue: stall and rated torque, mass and size of real servos.

The catalogue ships with the package (``data/servos.toml``). Torques are stored in
kg·cm as makers quote them and converted once, here, to N·m. The *rated* torque is what
sizing uses: the maker's continuous torque where given (``rated_torque_kgcm``), else the
stall torque times the catalogue's documented ``stall_derating``.
"""

from __future__ import annotations

import tomllib
from dataclasses import asdict, dataclass
from functools import lru_cache

from amdesign.data import read_text as read_data
from amdesign.errors import CatalogueError

KGCM_TO_NM = 9.80665 / 100.0
"""One kg·cm (kilogram-force centimetre) in N·m."""


@dataclass(frozen=True)
class Servo:
    """One catalogue servo. Torques in N·m (kg·cm kept as the maker quotes them).

    ``rated_torque_kgcm`` is the maker's continuous torque, or None when the maker gives
    only the stall torque; then the rated torque is ``stall × derating``.
    """

    name: str
    stall_torque_kgcm: float
    voltage_V: float
    speed_s_per_60deg: float
    mass_kg: float
    dimensions_m: tuple[float, float, float]
    source: str
    estimate: bool
    rated_torque_kgcm: float | None = None
    derating: float = 1.0
    rated_source: str = ""

    @property
    def stall_torque_Nm(self) -> float:
        """Stall torque, N·m (the maker's peak; never used for sizing)."""
        return self.stall_torque_kgcm * KGCM_TO_NM

    @property
    def rated_torque_Nm(self) -> float:
        """Rated (continuous) torque, N·m: the maker's, or the derated stall torque."""
        if self.rated_torque_kgcm is not None:
            return self.rated_torque_kgcm * KGCM_TO_NM
        return self.derating * self.stall_torque_Nm

    def to_dict(self) -> dict:
        """Plain dict for JSON, with the torques in N·m added."""
        d = asdict(self)
        d["dimensions_m"] = list(self.dimensions_m)
        d["stall_torque_Nm"] = self.stall_torque_Nm
        d["rated_torque_Nm"] = self.rated_torque_Nm
        return d


@lru_cache(maxsize=1)
def load_catalogue() -> tuple[Servo, ...]:
    """Every servo in the shipped catalogue, in file order."""
    text = read_data("servos.toml")
    doc = tomllib.loads(text)
    raw = doc.get("servo", [])
    derating = float(doc.get("stall_derating", 1.0))
    if not 0.0 < derating <= 1.0:
        raise CatalogueError(f"servo catalogue: stall_derating = {derating} must be in (0, 1]")
    derating_source = str(doc.get("stall_derating_source", ""))
    servos = []
    for entry in raw:
        try:
            servos.append(
                Servo(
                    name=str(entry["name"]),
                    stall_torque_kgcm=float(entry["stall_torque_kgcm"]),
                    voltage_V=float(entry["voltage_V"]),
                    speed_s_per_60deg=float(entry["speed_s_per_60deg"]),
                    mass_kg=float(entry["mass_kg"]),
                    dimensions_m=tuple(float(x) for x in entry["dimensions_m"]),  # type: ignore[arg-type]
                    source=str(entry["source"]),
                    estimate=bool(entry.get("estimate", False)),
                    rated_torque_kgcm=(None if entry.get("rated_torque_kgcm") is None
                                       else float(entry["rated_torque_kgcm"])),
                    derating=derating,
                    rated_source=("maker's continuous torque"
                                  if entry.get("rated_torque_kgcm") is not None
                                  else f"stall × {derating:g} ({derating_source})"),
                )
            )
        except (KeyError, TypeError, ValueError) as err:
            raise CatalogueError(f"servo catalogue entry {entry.get('name', '?')}: {err}") from None
    return tuple(servos)


def get_servo(name: str) -> Servo:
    """Look a servo up by its exact catalogue name."""
    for servo in load_catalogue():
        if servo.name == name:
            return servo
    names = ", ".join(s.name for s in load_catalogue())
    raise CatalogueError(f"servo '{name}' is not in the catalogue; known servos: {names}")
