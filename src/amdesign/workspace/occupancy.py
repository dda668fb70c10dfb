"""Occupancy of sampled tool-tip positions: 3-D voxels and 2-D X-Z pixels, streamed.

A sample cloud of any size is reduced chunk by chunk to the set of occupied cells of a
fixed grid (pitch chosen from the extent of the first points, or of the points given to
:meth:`CellAccumulator.fix_grid`), so memory depends on the number of occupied cells, not
on the number of samples; accumulators on one grid filled in several threads merge. At
the end one step of binary closing bridges sampling gaps and enclosed voids are filled
(scipy.ndimage); the volume (m³) or area (m²) is the occupied cell count times pitch³
(pitch²). The stated resolution is the pitch: a boundary is uncertain by about one cell.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import shapely

if TYPE_CHECKING:
    import trimesh  # imported where a mesh is made (not by the optimiser's path)

VOXEL_DIVISIONS = 48
"""Voxels along the longest side of the sample cloud's bounding box."""
PIXEL_DIVISIONS = 128
"""Pixels along the longest side of the X-Z projection's bounding box."""


class CellAccumulator:
    """Occupied cells of a ``dim``-D grid of ``pitch`` (m) anchored at ``origin`` (m).

    The cells are marked in a boolean array that grows to hold every point added (cell
    ``k`` of a point p is ``floor((p - origin) / pitch)``), so adding a chunk is one
    scatter, and the set does not depend on the order points come in: accumulators of
    the same grid filled in several threads :meth:`merge` into the same set."""

    def __init__(self, dim: int, divisions: int) -> None:
        self.dim = dim
        self.divisions = divisions
        self.pitch: float | None = None
        self.origin: np.ndarray | None = None
        self._lo = np.zeros(dim, dtype=np.int64)  # cell index of _occ[0, ...]
        self._occ = np.zeros((0,) * dim, dtype=bool)

    def fix_grid(self, points: np.ndarray) -> None:
        """Fix the grid from the extent of ``points`` (N, dim), m: pitch the longest side
        over ``divisions``, origin the lower corner."""
        lo = points.min(axis=0)
        ext = float(np.max(points.max(axis=0) - lo))
        self.pitch = ext / self.divisions if ext > 0 else 1e-3
        self.origin = lo

    def same_grid(self) -> CellAccumulator:
        """An empty accumulator on this one's grid (for another thread)."""
        acc = CellAccumulator(self.dim, self.divisions)
        acc.pitch, acc.origin = self.pitch, self.origin
        return acc

    def _cover(self, lo: np.ndarray, hi: np.ndarray) -> None:
        """Grow the array to hold cells ``lo .. hi`` (inclusive), with some room."""
        old_hi = self._lo + np.asarray(self._occ.shape) - 1
        if self._occ.size and np.all(lo >= self._lo) and np.all(hi <= old_hi):
            return
        if self._occ.size:
            lo, hi = np.minimum(lo, self._lo), np.maximum(hi, old_hi)
        room = np.maximum((hi - lo) // 8, 2)
        new_lo = lo - room
        occ = np.zeros(tuple(hi + room - new_lo + 1), dtype=bool)
        if self._occ.size:
            at = tuple(slice(a, a + n) for a, n in zip(self._lo - new_lo, self._occ.shape,
                                                       strict=True))
            occ[at] = self._occ
        self._lo, self._occ = new_lo, occ

    def add(self, points: np.ndarray) -> None:
        """Add points (N, dim), m; the first call fixes the grid from their extent unless
        :meth:`fix_grid` did."""
        if points.shape[0] == 0:
            return
        if self.pitch is None:
            self.fix_grid(points)
        idx = np.floor((points - self.origin) / self.pitch).astype(np.int64)
        self._cover(idx.min(axis=0), idx.max(axis=0))
        idx -= self._lo
        self._occ[tuple(idx.T)] = True

    def merge(self, other: CellAccumulator) -> None:
        """Add the cells of ``other`` (same grid)."""
        if not other._occ.any():
            return
        keys = np.argwhere(other._occ) + other._lo
        self._cover(keys.min(axis=0), keys.max(axis=0))
        self._occ[tuple((keys - self._lo).T)] = True

    @property
    def keys(self) -> np.ndarray:
        """Occupied cell indices (K, dim), lexicographic order."""
        return np.argwhere(self._occ) + self._lo

    def grid(self) -> tuple[np.ndarray, np.ndarray]:
        """(occupancy array after closing and hole filling, position of its cell 0, m)."""
        from scipy import ndimage

        keys = self.keys
        kmin = keys.min(axis=0)
        idx = keys - kmin + 2
        occ = np.zeros(idx.max(axis=0) + 3, dtype=bool)
        occ[tuple(idx.T)] = True
        occ = ndimage.binary_closing(occ, iterations=1)
        occ = ndimage.binary_fill_holes(occ)
        return occ, self.origin + (kmin - 2) * self.pitch

    @property
    def empty(self) -> bool:
        return not self._occ.any()


_QUADS = {  # face corners (unit cube) for the +/- side of each axis, outward ccw
    (0, 1): [(1, 0, 0), (1, 1, 0), (1, 1, 1), (1, 0, 1)],
    (0, -1): [(0, 0, 0), (0, 0, 1), (0, 1, 1), (0, 1, 0)],
    (1, 1): [(0, 1, 0), (0, 1, 1), (1, 1, 1), (1, 1, 0)],
    (1, -1): [(0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1)],
    (2, 1): [(0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)],
    (2, -1): [(0, 0, 0), (0, 1, 0), (1, 1, 0), (1, 0, 0)],
}


def voxel_volume(acc: CellAccumulator) -> tuple[float, float]:
    """(volume m³ of the occupied voxels after closing and filling, pitch m) — the volume
    :func:`voxel_result` reports, without its mesh."""
    pitch = acc.pitch if acc.pitch is not None else 1e-3
    if acc.empty:
        return 0.0, pitch
    occ, _ = acc.grid()
    return float(occ.sum()) * pitch**3, pitch


def voxel_result(acc: CellAccumulator) -> tuple[trimesh.Trimesh, float, float]:
    """(watertight mesh of the occupied voxels' boundary faces, volume m³, pitch m)."""
    import trimesh  # lazy, see the module imports

    pitch = acc.pitch if acc.pitch is not None else 1e-3
    if acc.empty:
        return trimesh.Trimesh(), 0.0, pitch
    occ, base = acc.grid()
    verts, faces = [], []
    nv = 0
    for (ax, side), corners in _QUADS.items():
        nb = np.roll(occ, -side, axis=ax)
        cells = np.argwhere(occ & ~nb)
        if cells.size == 0:
            continue
        c = np.asarray(corners, dtype=float)
        v = (cells[:, None, :] + c[None]).reshape(-1, 3)
        k = np.arange(cells.shape[0])[:, None] * 4 + nv
        faces.append(np.hstack([k, k + 1, k + 2, k, k + 2, k + 3]).reshape(-1, 3))
        verts.append(v)
        nv += v.shape[0]
    mesh = trimesh.Trimesh(np.vstack(verts) * pitch + base, np.vstack(faces), process=True)
    return mesh, float(occ.sum()) * pitch**3, pitch


def voxel_mesh(points: np.ndarray, divisions: int = VOXEL_DIVISIONS
               ) -> tuple[trimesh.Trimesh, float, float]:
    """Voxel workspace of a point cloud (N, 3) m: (mesh, volume m³, pitch m)."""
    acc = CellAccumulator(3, divisions)
    acc.add(points)
    return voxel_result(acc)


def pixel_region(acc: CellAccumulator):
    """The occupied X-Z pixels as one shapely geometry (m) and the pitch (m).

    The pixels are united as unit squares on their integer cell indices, where their
    edges meet exactly, and the union is then scaled by the pitch and moved to the grid's
    origin. Squares placed in metres (``origin + i * pitch``) do not quite meet in
    floating point, which made GEOS's coverage union invalid: repairing it with
    ``make_valid`` took 2.3 s on a 4-joint planar chain's 11 699 pixels (83 % of that
    workspace analysis) and left the region in hundreds of slivers. On integer squares the
    union is valid (a review checked every 4 x 4 pattern of pixels; test_sweep counts one
    polygon per edge-connected group) and takes 0.044 s there; a union that is not valid
    is still repaired."""
    pitch = acc.pitch if acc.pitch is not None else 1e-3
    if acc.empty:
        return shapely.Polygon(), pitch
    occ, base = acc.grid()
    cells = np.argwhere(occ).astype(float)
    unit = shapely.coverage_union_all(shapely.box(cells[:, 0], cells[:, 1],
                                                  cells[:, 0] + 1.0, cells[:, 1] + 1.0))
    region = shapely.transform(unit, lambda c: base + c * pitch)
    if not shapely.is_valid(region):
        region = shapely.make_valid(region)
    return region, pitch
