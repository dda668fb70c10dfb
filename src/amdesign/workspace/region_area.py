"""The application region's X-Z area with a stated error bound (issue 27, item 2).

The region grid (:mod:`amdesign.workspace.region`) keeps a cell when its four corners pass
every constraint; the union of those cells is an *inner* approximation: a cell the
region's boundary crosses (its corners disagree: a *boundary cell*) is dropped whole, about
2 % of the default design's area. Here each boundary cell of a 2-D grid is split into
``subdivisions`` x ``subdivisions`` sub-cells whose corners are tested again (the corner
configurations are affine in the grid indices, for the joint-box grid and for the pitch
band with the last joint solved, so the sub-corners are their bilinear interpolation,
exactly). Then

- the region is the union of the passing cells and the passing sub-cells (the figure's
  and the extents' polygon);
- the exact area lies between that union's area (``inner``) and ``inner`` plus the area
  of the sub-cells whose corners disagree (``outer``: the boundary runs through them);
- the area reported is the midpoint, and its error bound the half-width, (outer −
  inner) / 2.

For grids of more than two dimensions (a joint box of three joints projected on X-Z, or a
pitch band over more free joints) the cells' images overlap (each its corners' convex
hull, or the union of its faces for a large 3-D grid: :mod:`amdesign.workspace.cells`):
there
``inner`` is the union of the cells whose corners all pass and ``outer`` the union of the
cells with any corner passing, at grid resolution. The bound assumes no feature of the
constraint set is smaller than a (sub-)cell: a constraint that holds at all four corners
holds inside. Areas in m², body X-Z plane.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from amdesign.workspace.cells import cell_mask, cells_union

SUBDIVISIONS = 8
"""Sub-cells per side of a boundary cell. Measured on the default design at the contact
attitude (cm²): the cells alone 43.41; refined 44.44 ± 0.20 (4), 44.43 ± 0.10 (8, about
25 ms), 44.42 ± 0.05 (16), 44.414 ± 0.025 (32), 44.414 ± 0.0125 (64): at 8 the area is
0.02 cm² from the finest, inside its bound, where the cells alone were 2.3 % short."""


@dataclass(frozen=True)
class RegionArea:
    """The region (shapely, m) at sub-cell resolution and its area: ``area_m2`` (the
    midpoint of the bracket), ``error_m2`` (its half-width: the exact area is within
    ``area_m2 ± error_m2``) and the method in words."""

    section: object
    area_m2: float
    error_m2: float
    method: str


def _shoelace(quads: np.ndarray) -> np.ndarray:
    """Unsigned areas (N,) m² of quadrilaterals (N, 4, 2)."""
    x, y = quads[..., 0], quads[..., 1]
    return 0.5 * np.abs(np.sum(x * np.roll(y, -1, axis=-1) - np.roll(x, -1, axis=-1) * y,
                               axis=-1))


def _cell_masks(ok: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(all corners pass, some corner passes) per cell of a 2-D corner mask."""
    c = (ok[:-1, :-1], ok[1:, :-1], ok[1:, 1:], ok[:-1, 1:])
    return c[0] & c[1] & c[2] & c[3], c[0] | c[1] | c[2] | c[3]


def _quads_of(P: np.ndarray) -> np.ndarray:
    """Sub-cell quadrilaterals (..., n0, n1, 4, 2) of corner images (..., n0+1, n1+1, 2),
    in the ring order of :func:`amdesign.workspace.cells.cells_union`."""
    return np.stack([P[..., :-1, :-1, :], P[..., 1:, :-1, :], P[..., 1:, 1:, :],
                     P[..., :-1, 1:, :]], axis=-2)


def _refine_sheet(corners: np.ndarray, ok: np.ndarray, test, s: int
                  ) -> tuple[list, float]:
    """The union of the passing sub-cells of each of a 2-D sheet's boundary cells
    (shapely) and the summed area of its sub-cells whose corners disagree, m²."""
    every, some = _cell_masks(ok)
    idx = np.argwhere(some & ~every)
    if not idx.size:
        return [], 0.0
    i, j = idx[:, 0], idx[:, 1]
    a, b = corners[i, j], corners[i + 1, j]
    c, d = corners[i, j + 1], corners[i + 1, j + 1]
    u = np.linspace(0.0, 1.0, s + 1)[None, :, None, None]
    v = np.linspace(0.0, 1.0, s + 1)[None, None, :, None]
    Q = ((1 - u) * (1 - v) * a[:, None, None] + u * (1 - v) * b[:, None, None]
         + (1 - u) * v * c[:, None, None] + u * v * d[:, None, None])
    p_xz, passed = test(Q.reshape(-1, corners.shape[-1]))
    P = p_xz.reshape(len(idx), s + 1, s + 1, 2)
    m = passed.reshape(len(idx), s + 1, s + 1)
    quads = _quads_of(P)
    c = (m[:, :-1, :-1], m[:, 1:, :-1], m[:, 1:, 1:], m[:, :-1, 1:])
    full = c[0] & c[1] & c[2] & c[3]
    mixed = (c[0] | c[1] | c[2] | c[3]) & ~full
    mixed_area = float(np.sum(_shoelace(quads[mixed])))
    if not full.any():
        return [], mixed_area
    # the sub-grids stacked along the first axis, each followed by a copy of its last row
    # that fails (so no cell joins two sub-grids): one cells_union, its strip union fast
    P = np.concatenate([P, P[:, -1:]], axis=1).reshape(-1, s + 1, 2)
    m = np.concatenate([m, np.zeros_like(m[:, -1:])], axis=1).reshape(-1, s + 1)
    return [cells_union(P, m)], mixed_area


def region_area(grid, subdivisions: int = SUBDIVISIONS) -> RegionArea:
    """The :class:`RegionArea` of a :class:`~amdesign.workspace.region.RegionGrid`."""
    import shapely  # imported on first use, as in cells (start-up time)

    inner = grid.section()
    if not grid.sheets:
        return RegionArea(inner, float(inner.area), 0.0, "no region grid")
    if grid.sheets[0][1].ndim != 2:
        # the cells with any corner passing are the inner cells and the boundary cells
        # (some corners passing): only the boundary's are united again, onto the inner
        # section (the same union; the two pitch band sheets of a three-pitch-joint arm
        # over two free joints: 116 121 and 328 612 inner cells, 6 994 and 6 334 on the
        # boundary)
        outer = shapely.union_all([inner] + [
            cells_union(P2, cells=cell_mask(ok, any_corner=True) & ~cell_mask(ok))
            for P2, ok in grid.sheets])
        lo, hi = float(inner.area), max(float(outer.area), float(inner.area))
        return RegionArea(inner, (lo + hi) / 2, (hi - lo) / 2,
                          "area between the cells whose corners all pass and those with any "
                          "corner passing (grid resolution), midpoint ± half the difference")
    s = int(subdivisions)
    found, boundary = [inner], 0.0
    for (_, ok), corners in zip(grid.sheets, grid.corners, strict=True):
        parts, mixed = _refine_sheet(corners, ok, grid.test, s)
        found += parts
        boundary += mixed
    section = shapely.make_valid(shapely.union_all(found)) if len(found) > 1 else inner
    lo = float(section.area)
    return RegionArea(section, lo + boundary / 2, boundary / 2,
                      f"boundary cells split {s} x {s} and tested again; area the midpoint "
                      "between the passing (sub-)cells and those plus the sub-cells the "
                      "boundary crosses, ± half their difference")
