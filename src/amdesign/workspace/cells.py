"""Regions from joint-space cells: the X-Z image of a grid of joint-space cells.

Each cell's image is the polygon of its corner images, and the region is their union
(shapely). When the cells tile without overlap the union is GEOS's coverage union (shared
edges dropped), else the cascaded union; both give the same region.
"""

from __future__ import annotations

import itertools

import numpy as np
import shapely


def cells_union(P2: np.ndarray, valid: np.ndarray | None = None):
    """Union of the images of grid cells: ``P2`` (*g, 2) are the images of the grid corners.

    A 2-D grid gives quadrilaterals (corner order kept, folded ones repaired with
    make_valid); higher grids the convex hull of each cell's 2^k corners. ``valid``
    (*g,) keeps only cells whose corners are all valid. Returns a shapely geometry.
    """
    g = P2.shape[:-1]
    k = len(g)
    cell_shape = tuple(n - 1 for n in g)
    ok = np.ones(cell_shape, dtype=bool)
    corners = []
    offsets = [(0, 0), (1, 0), (1, 1), (0, 1)] if k == 2 else list(
        itertools.product((0, 1), repeat=k))
    for off in offsets:
        sl = tuple(slice(o, o + n) for o, n in zip(off, cell_shape, strict=True))
        corners.append(P2[sl])
        if valid is not None:
            ok &= valid[sl]
    C = np.stack(corners, axis=-2)  # (*cells, corners, 2)
    if not ok.any():
        return shapely.Polygon()
    if k == 2:
        fast = _strip_union(P2, C, ok)
        if fast is not None:
            return fast
    # geometries only for the valid cells (the others are dropped anyway)
    valid_cells = ok.reshape(-1)
    Cv = C.reshape(-1, C.shape[-2], 2)[valid_cells]
    if k == 2:
        polys, bad = _quads(Cv)
        polys[bad] = shapely.make_valid(polys[bad])
    else:
        polys = shapely.convex_hull(shapely.multipoints(Cv))
    areas = shapely.area(polys)
    keep = areas > 0.0
    if k == 2 and not bad.any():
        fast = _coverage_union(Cv, polys, areas, keep)
        if fast is not None:
            return fast
    every = np.full(valid_cells.size, None, dtype=object)
    every[valid_cells] = np.where(keep, polys, None)
    polys = every.reshape(ok.shape[0], -1)
    # rows first, then the rows together: a cascaded union of neighbours is much faster
    rows = [shapely.union_all(row[row != None]) for row in polys]  # noqa: E711
    return shapely.make_valid(shapely.union_all(rows))


def _quads(quads: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Polygons of quadrilaterals (N, 4, 2) (built in bulk from one coordinate array) and
    which are invalid (folded). A quadrilateral whose four corners all turn the same way
    strictly is convex, hence valid; GEOS decides the others."""
    n = quads.shape[0]
    ring = np.concatenate([quads, quads[:, :1]], axis=1).reshape(-1, 2)
    polys = shapely.from_ragged_array(shapely.GeometryType.POLYGON, ring,
                                      (np.arange(0, 5 * n + 1, 5), np.arange(n + 1)))
    e = np.roll(quads, -1, axis=1) - quads  # edges
    f = np.roll(e, -1, axis=1)  # the next edge
    turn = e[:, :, 0] * f[:, :, 1] - e[:, :, 1] * f[:, :, 0]
    convex = np.all(turn > 0.0, axis=1) | np.all(turn < 0.0, axis=1)
    bad = np.zeros(n, dtype=bool)
    unsure = np.flatnonzero(~convex)
    if unsure.size:
        bad[unsure] = ~shapely.is_valid(polys[unsure])
    return polys, bad


def _coverage_union(quads: np.ndarray, polys: np.ndarray, areas: np.ndarray,
                    keep: np.ndarray):
    """The union of grid-cell quadrilaterals by GEOS's coverage union, which only drops
    shared edges (several times faster than a cascaded union), or None.

    A coverage must not overlap: the cells are split by orientation (a fold of the map
    between joint space and X-Z flips it) and each group is accepted only when GEOS takes
    it and the result is a valid region of the group's total area; the groups' results are
    then united. Any doubt returns None, and the caller's general union runs.
    """
    if not keep.any():
        return None
    Q = quads[keep]
    x, y = Q[..., 0], Q[..., 1]
    signed = np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1)
    cells, cell_areas = polys[keep], areas[keep]
    parts = []
    for group in (signed > 0.0, signed < 0.0):
        if not group.any():
            continue
        try:
            out = shapely.coverage_union_all(cells[group])
        except shapely.errors.GEOSException:
            return None
        total = float(np.sum(cell_areas[group]))
        if not shapely.is_valid(out) or abs(out.area - total) > 1e-9 * total:
            return None
        parts.append(out)
    if not parts:
        return None
    return shapely.make_valid(parts[0] if len(parts) == 1 else shapely.union_all(parts))


def _strip_union(P2: np.ndarray, C: np.ndarray, ok: np.ndarray):
    """The union of a 2-D grid's valid cells from *strips*, or None (then the caller unites
    the cells one by one).

    Along the grid's first axis, each run of consecutive valid cells that turn the same
    way (no fold between them) is one polygon: its lower corners one way, its upper
    corners back. The strips of one orientation tile without overlap, so GEOS's coverage
    union joins them (tens of polygons instead of one per cell); each group is accepted
    only when every strip is valid and the union is a valid region of the group's cells'
    total area. Folded (self-intersecting) cells, or any doubt, return None.
    """
    Cv = C[ok]  # (M, 4, 2) the valid cells
    e = Cv[:, [1, 2, 3, 0]] - Cv  # edges
    f = e[:, [1, 2, 3, 0]]  # the next edge
    turn = e[..., 0] * f[..., 1] - e[..., 1] * f[..., 0]
    if not np.all(np.all(turn > 0.0, axis=1) | np.all(turn < 0.0, axis=1)):
        return None  # a non-convex cell may be folded: the cell-by-cell union
    x, y = Cv[..., 0], Cv[..., 1]
    area2 = np.sum(x * y[:, [1, 2, 3, 0]] - x[:, [1, 2, 3, 0]] * y, axis=1)  # 2 x signed
    sign = np.zeros(ok.shape, dtype=np.int8)
    sign[ok] = np.sign(area2)
    n0, n1 = P2.shape[0], P2.shape[1]
    pad = np.zeros((1, sign.shape[1]), dtype=np.int8)
    j_edge, i_edge = np.nonzero(np.diff(np.concatenate([pad, sign, pad]), axis=0).T)
    idx, offsets, groups = [], [0], []
    for k in range(j_edge.size - 1):
        j, a, b = int(j_edge[k]), int(i_edge[k]), int(i_edge[k + 1])
        if j_edge[k + 1] != j or sign[a, j] == 0:
            continue
        idx += [i * n1 + j for i in range(a, b + 1)]  # lower corners, then upper back
        idx += [i * n1 + j + 1 for i in range(b, a - 1, -1)] + [a * n1 + j]
        offsets.append(len(idx))
        groups.append(int(sign[a, j]))
    if not groups:
        return None
    coords = np.ascontiguousarray(P2.reshape(n0 * n1, 2)[idx])
    strips = shapely.from_ragged_array(shapely.GeometryType.POLYGON, coords,
                                       (np.array(offsets), np.arange(len(groups) + 1)))
    if not np.all(shapely.is_valid(strips)):
        return None
    groups = np.array(groups)
    parts = []
    for g in (1, -1):
        if not np.any(groups == g):
            continue
        try:
            out = shapely.coverage_union_all(strips[groups == g])
        except shapely.errors.GEOSException:
            return None
        total = 0.5 * float(np.sum(np.abs(area2[np.sign(area2) == g])))
        if not shapely.is_valid(out) or abs(out.area - total) > 1e-9 * total:
            return None
        parts.append(out)
    return shapely.make_valid(parts[0] if len(parts) == 1 else shapely.union_all(parts))
