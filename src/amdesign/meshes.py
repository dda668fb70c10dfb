"""The collision meshes of example-robot-data's URDFs, read once per process.

Pinocchio builds a URDF's geometry through coal, which reads each mesh file and builds
its bounding-volume hierarchy every time: 0.33 s for borinot's or z1's collision meshes
(measured 2026-12-21), paid again by every load of the same URDF in one process (a
comparison loads each design, a test worker loads the same example dozens of times).
coal's ``CachedMeshLoader`` keeps each mesh by its path and scale (1-2 ms for a mesh read
before). It is used for the collision geometry of a URDF installed with
example-robot-data only: those files do not change, while coal would miss a change to a
user's mesh made within the same second (it compares modification times in whole
seconds), and the cache cannot be emptied (visual meshes, read once per report, are
larger: z1's keep 100-170 MB). Every other geometry is read as before. Paths are made
absolute first, so that a relative URDF path read from two folders is two keys. A lock
serialises the builds (the loader's table is not safe to fill from two threads); a
forked child starts with a lock and a cache of its own.
"""

from __future__ import annotations

import functools
import os
import threading
from pathlib import Path

import coal
import pinocchio as pin

from amdesign.robot_source import example_robot_data_dir

_LOADER = coal.CachedMeshLoader()
_LOCK = threading.Lock()


def _after_fork() -> None:
    """A forked child's own lock and cache (the parent's lock may be held at the fork)."""
    global _LOADER, _LOCK
    _LOADER, _LOCK = coal.CachedMeshLoader(), threading.Lock()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_after_fork)


@functools.cache
def _installed_root() -> Path | None:
    """example-robot-data's package folder, resolved (None when it is not installed)."""
    try:
        return example_robot_data_dir().resolve()
    except Exception:  # importlib.metadata.PackageNotFoundError, an odd install
        return None


def _installed(path: Path) -> bool:
    """Whether ``path`` lies in example-robot-data's installed package folder."""
    root = _installed_root()
    return root is not None and path.resolve().is_relative_to(root)


def geometry_from_urdf(model: pin.Model, path: Path, kind: pin.GeometryType,
                       package_dirs: list[str], xml: str | None = None) -> pin.GeometryModel:
    """The ``kind`` geometry (``pin.COLLISION`` or ``pin.VISUAL``) of the URDF at ``path``
    (its text ``xml`` when given instead of the file) for ``model``; an installed
    example-robot-data URDF's collision meshes from the shared cache (module docstring).
    Raises what Pinocchio raises (RuntimeError, ValueError)."""
    path = Path(path).absolute()
    kwargs: dict = {"package_dirs": [str(Path(d).absolute()) for d in package_dirs]}
    cached = kind == pin.COLLISION and _installed(path)  # file-system reads: outside the lock
    with _LOCK:
        if cached:
            kwargs["mesh_loader"] = _LOADER
        if xml is None:
            return pin.buildGeomFromUrdf(model, str(path), kind, **kwargs)
        return pin.buildGeomFromUrdfString(model, xml, kind, **kwargs)
