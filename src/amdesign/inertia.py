"""Closed-form mass properties of the primitives a design is built from.

Boxes, solid cylinders and annular tubes (cylinder axis along the primitive's local z,
centred at its origin, as URDF cylinders), each placed by a 4x4 pose in its link frame
and weighing its stated mass (uniform density). :func:`combine_inertia` adds rigid parts
by the parallel-axis rule. Exact, no meshes: the URDF writer and the in-memory Pinocchio
model both take their link inertials from here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

BOX, CYLINDER, TUBE = "box", "cylinder", "tube"


def pose(xyz, rpy=(0.0, 0.0, 0.0)) -> np.ndarray:
    """4x4 homogeneous transform from a translation (m) and URDF roll-pitch-yaw (rad):
    ``R = Rz(yaw) Ry(pitch) Rx(roll)``."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p),
                              math.cos(y), math.sin(y))
    x, y, z = (float(v) for v in xyz)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr, x],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr, y],
                     [-sp, cp * sr, cp * cr, z],
                     [0.0, 0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class Solid:
    """A rigid primitive of uniform density in a link frame.

    ``dims``: box (x, y, z) side lengths; cylinder (radius, length); tube (inner radius,
    outer radius, length), m. ``origin``: 4x4 pose of its centre in the link frame.
    """

    name: str
    kind: str
    dims: tuple[float, ...]
    origin: np.ndarray
    mass_kg: float


def local_inertia(kind: str, dims, mass_kg: float) -> np.ndarray:
    """Inertia (3, 3) kg·m² of a primitive about its centre, in its own axes."""
    m = float(mass_kg)
    if kind == BOX:
        a, b, c = dims
        return np.diag([b * b + c * c, a * a + c * c, a * a + b * b]) * (m / 12.0)
    if kind == CYLINDER:
        r, h = dims
        radial = m * (3.0 * r * r + h * h) / 12.0
        return np.diag([radial, radial, 0.5 * m * r * r])
    if kind == TUBE:
        r_in, r_out, h = dims
        s = r_in * r_in + r_out * r_out
        radial = m * (3.0 * s + h * h) / 12.0
        return np.diag([radial, radial, 0.5 * m * s])
    raise ValueError(f"unknown primitive '{kind}' (box, cylinder, tube)")


_COMBINED: dict[tuple, tuple[float, np.ndarray, np.ndarray]] = {}
""":func:`combine_inertia` by its parts' numbers: an optimisation rebuilds the same body,
arm base and riser for every candidate (only the links whose length changes differ)."""


def combine_inertia(parts: list[Solid]) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass (kg), CoM (m, link frame) and inertia about the CoM (kg·m², link axes) of
    rigid parts; parts without mass are left out, no mass gives zeros."""
    parts = [p for p in parts if p.mass_kg > 0.0]
    key = tuple((p.kind, tuple(p.dims), float(p.mass_kg), np.asarray(p.origin, dtype=float)
                 .tobytes()) for p in parts)
    found = _COMBINED.get(key)
    if found is None:
        found = _combine(parts)
        for a in found[1:]:
            a.flags.writeable = False
        if len(_COMBINED) >= 256:
            _COMBINED.clear()
        _COMBINED[key] = found
    mass, com, inertia = found
    return mass, com.copy(), inertia.copy()


def _combine(parts: list[Solid]) -> tuple[float, np.ndarray, np.ndarray]:
    """:func:`combine_inertia` of the parts with mass, computed."""
    mass = float(sum(p.mass_kg for p in parts))
    if mass <= 0.0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    m = np.array([p.mass_kg for p in parts])
    T = np.array([p.origin for p in parts], dtype=float)  # (K, 4, 4)
    R, c = T[:, :3, :3], T[:, :3, 3]
    com = m @ c / mass
    local = np.array([local_inertia(p.kind, p.dims, p.mass_kg) for p in parts])
    d = c - com
    rotated = np.einsum("kij,kjl,kml->im", R, local, R)  # Σ R I Rᵀ
    shift = np.sum(m * np.einsum("ki,ki->k", d, d)) * np.eye(3) - np.einsum("k,ki,kj->ij",
                                                                           m, d, d)
    inertia = rotated + shift
    return mass, com, 0.5 * (inertia + inertia.T)
