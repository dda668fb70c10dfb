"""The mesh files of URDF geometry, read once per process.

Pinocchio builds a URDF's geometry through coal, which reads each mesh file and builds
its bounding-volume hierarchy every time: 0.33 s for borinot's or z1's collision meshes
(measured 2026-12-21), paid again by every load of the same URDF in one process (the
report's side view reads the visual meshes, a comparison loads each design, a test
worker loads the same example many times). coal's ``CachedMeshLoader`` keeps each mesh
by file name and scale and reads the file again when its modification time changes;
one is shared by every geometry build here (1-2 ms for a mesh already read). A lock
serialises the builds: the loader's table is not safe to fill from two threads.
"""

from __future__ import annotations

import threading
from pathlib import Path

import coal
import pinocchio as pin

_LOADER = coal.CachedMeshLoader()
_LOCK = threading.Lock()


def geometry_from_urdf(model: pin.Model, path: Path, kind: pin.GeometryType,
                       package_dirs: list[str], xml: str | None = None) -> pin.GeometryModel:
    """The ``kind`` geometry (``pin.COLLISION`` or ``pin.VISUAL``) of the URDF at ``path``
    (its text ``xml`` when given instead of the file) for ``model``, meshes from the
    shared cache. Raises what Pinocchio raises (RuntimeError, ValueError)."""
    with _LOCK:
        if xml is None:
            return pin.buildGeomFromUrdf(model, str(path), kind, package_dirs=package_dirs,
                                         mesh_loader=_LOADER)
        return pin.buildGeomFromUrdfString(model, xml, kind, package_dirs=package_dirs,
                                           mesh_loader=_LOADER)
