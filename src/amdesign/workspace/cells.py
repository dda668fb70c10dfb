"""Regions from joint-space cells: the X-Z image of a grid of joint-space cells.

Each cell's image is the polygon of its corner images, and the region is their union
(shapely). When the cells tile without overlap the union is GEOS's coverage union (shared
edges dropped), else the cascaded union; both give the same region.

A large 3-D grid's cells (the pitch band over two free joints) are united through their
faces (:func:`_faces_union`): each face is a cell of a 2-D grid, so the 2-D grids' fast
unions apply.
"""

from __future__ import annotations

import itertools

import numpy as np
import shapely

FACES_MIN_CELLS = 20_000
"""Above this many cells a 3-D grid's union is taken through the cells' faces
(:func:`_faces_union`), at or below it from each cell's convex hull. The two agree where the
cells are small (a pitch band sheet of a three-pitch-joint arm, 116 121 cells of 0.02 rad:
to 1e-8 relative, the faces in 1.2 s of CPU against 3.3 s); where cells are large the
hull follows a fold of the map better (a planar arm of three pitch joints over a 16³ joint
box, cells of 0.25 rad, stretched at the reach: the faces leave a saw-tooth edge,
0.5882 m² against 0.5890 m², and take 0.3 s against 0.1 s). The joint-box grids have at
most 9 216 cells, a pitch band grid up to 500 000 corners a sheet."""


def _offsets(k: int) -> list[tuple[int, ...]]:
    """A k-D grid cell's corner offsets (a 2-D cell's in ring order)."""
    return [(0, 0), (1, 0), (1, 1), (0, 1)] if k == 2 else list(
        itertools.product((0, 1), repeat=k))


def cell_mask(valid: np.ndarray, any_corner: bool = False) -> np.ndarray:
    """Which cells of the grid whose corners ``valid`` (*g,) marks have all their corners
    valid (``any_corner``: at least one), (*g - 1,)."""
    cell_shape = tuple(n - 1 for n in valid.shape)
    ok = np.full(cell_shape, not any_corner, dtype=bool)
    for off in _offsets(valid.ndim):
        sl = tuple(slice(o, o + n) for o, n in zip(off, cell_shape, strict=True))
        ok = (ok | valid[sl]) if any_corner else (ok & valid[sl])
    return ok


def cells_union(P2: np.ndarray, valid: np.ndarray | None = None, any_corner: bool = False,
                cells: np.ndarray | None = None):
    """Union of the images of grid cells: ``P2`` (*g, 2) are the images of the grid corners.

    A 2-D grid gives quadrilaterals (corner order kept, folded ones repaired with
    make_valid); a 3-D grid of more than :data:`FACES_MIN_CELLS` cells the union of the
    cells' faces (:func:`_faces_union`: the cells' hulls when the map is affine on each
    cell); other grids the convex hull of each cell's 2^k corners. ``valid`` (*g,) keeps
    only cells whose corners are all valid (``any_corner``: cells with at least one valid
    corner, an outer approximation); ``cells`` (*g - 1,), instead, the cells it marks.
    Returns a shapely geometry.
    """
    g = P2.shape[:-1]
    k = len(g)
    cell_shape = tuple(n - 1 for n in g)
    if cells is not None:
        ok = np.asarray(cells, dtype=bool)
    elif valid is not None:
        ok = cell_mask(valid, any_corner)
    else:
        ok = np.ones(cell_shape, dtype=bool)
    if not ok.any():
        return shapely.Polygon()
    if k == 3 and int(np.count_nonzero(ok)) > FACES_MIN_CELLS:
        return _faces_union(P2, ok)
    corners = []
    for off in _offsets(k):
        sl = tuple(slice(o, o + n) for o, n in zip(off, cell_shape, strict=True))
        corners.append(P2[sl])
    C = np.stack(corners, axis=-2)  # (*cells, corners, 2)
    if k == 2:
        fast = _strip_union(P2, C, ok)
        if fast is not None:
            return fast
    # geometries only for the valid cells (the others are dropped anyway)
    valid_cells = ok.reshape(-1)
    Cv = C.reshape(-1, C.shape[-2], 2)[valid_cells]
    if k == 2:
        polys, bad = _quads(Cv)
        polys[bad] = _repaired(polys[bad])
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


def _faces_union(P2: np.ndarray, cells: np.ndarray):
    """The union of a 3-D grid's cells ``cells`` (n0, n1, n2) whose corner images are
    ``P2`` (n0+1, n1+1, n2+1, 2), from their faces: every face of a cell of the set
    across the first two axes, and across the last axis only the faces between a cell of
    the set and one outside it (or the grid's edge). Each plane of faces is a 2-D grid,
    united by :func:`cells_union` (its strips), then all the planes together.

    Why it is the union of the cells, taking the map from joint space to the plane as
    affine on each cell (a cell's image is then its corners' convex hull, and the union of
    its faces): a point's preimage in a cell is a line segment (or a plane section) whose
    ends lie on the cell's faces. An end on a face across the first two axes is drawn (a
    segment within a face across the last axis ends on such faces too). Otherwise the
    segment runs between the cell's two faces across the last axis; the lower one is
    drawn if no cell of the set lies below it, else the point is in the image of the cell
    below, whose segment from that face ends lower again or on a face drawn; each column
    of cells along the last axis ends at a face drawn. Where the map is curved the faces
    lie inside the hulls and fall short of them by the curvature's order (a folded face
    is a bow-tie): about 1e-3 relative on 16³ cells of 0.25 rad, hence
    :data:`FACES_MIN_CELLS`. Measured on a pitch band sheet over two free joints of a
    three-pitch-joint arm (193 x 193 x 12 cells of 0.02 rad, 116 121 in the set, the
    last axis the pitch: 335 planes): the hulls' union to 1e-8 relative in 1.2 s of CPU,
    where the hulls took 3.3 s (tests/test_region_area.py holds it to the hulls on a
    folded grid and on a joint box whose preimages are loops)."""
    parts = []
    for axis in range(3):
        pad = [(0, 0)] * 3
        pad[axis] = (1, 1)
        c = np.pad(cells, pad)
        below = tuple(slice(0, -1) if d == axis else slice(None) for d in range(3))
        above = tuple(slice(1, None) if d == axis else slice(None) for d in range(3))
        faces = (c[below] != c[above]) if axis == 2 else (c[below] | c[above])
        planes = np.moveaxis(faces, axis, 0).reshape(faces.shape[axis], -1).any(axis=1)
        for t in np.flatnonzero(planes):
            at = (slice(None),) * axis + (int(t),)
            parts.append(cells_union(P2[at], cells=faces[at]))
    return shapely.make_valid(shapely.union_all(parts))


def _quads(quads: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Polygons of quadrilaterals (N, 4, 2) (built in bulk from one coordinate array) and
    which are invalid (folded). A quadrilateral whose four corners all turn the same way
    strictly is convex, hence valid; GEOS decides the others."""
    n = quads.shape[0]
    ring = np.ascontiguousarray(np.concatenate([quads, quads[:, :1]], axis=1).reshape(-1, 2))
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


def _repaired(polys: np.ndarray) -> np.ndarray:
    """Folded quadrilaterals made valid, only their polygonal parts kept: a fold's repair
    can leave a line where the quadrilateral collapses, which a union keeps beside the
    region (a 3 mm line on a three-pitch-joint arm's band); a region is 2-D."""
    fixed = shapely.make_valid(polys)
    for k in np.flatnonzero(shapely.get_type_id(fixed) == shapely.GeometryType.GEOMETRYCOLLECTION):
        parts = [p for p in shapely.get_parts(fixed[k])
                 if p.geom_type in ("Polygon", "MultiPolygon")]
        fixed[k] = shapely.union_all(parts) if parts else shapely.Polygon()
    return fixed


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
    total area. A cell that is not strictly convex (where the map folds: it may cross
    itself) joins no strip: such cells, made valid, are united together, then with the
    strips' union. Any doubt returns None.
    """
    x, y = C[..., 0], C[..., 1]  # (n0, n1, 4): the cells' corners, in ring order
    cross = [x[..., k] * y[..., (k + 1) % 4] - x[..., (k + 1) % 4] * y[..., k]
             for k in range(4)]
    area2 = cross[0] + cross[1] + cross[2] + cross[3]  # twice the signed area
    ex = [x[..., (k + 1) % 4] - x[..., k] for k in range(4)]  # edges
    ey = [y[..., (k + 1) % 4] - y[..., k] for k in range(4)]
    turn = [ex[k] * ey[(k + 1) % 4] - ey[k] * ex[(k + 1) % 4] for k in range(4)]
    convex = ((turn[0] > 0) & (turn[1] > 0) & (turn[2] > 0) & (turn[3] > 0)) \
        | ((turn[0] < 0) & (turn[1] < 0) & (turn[2] < 0) & (turn[3] < 0))
    odd = ok & ~convex  # may be folded: united one by one at the end
    sign = np.where(ok & convex, np.sign(area2), 0.0).astype(np.int8)
    n0, n1 = P2.shape[0], P2.shape[1]
    pad = np.zeros((1, sign.shape[1]), dtype=np.int8)
    j_edge, i_edge = np.nonzero(np.diff(np.concatenate([pad, sign, pad]), axis=0).T)
    j, a, b = j_edge[:-1], i_edge[:-1], i_edge[1:]
    inside = np.minimum(a, sign.shape[0] - 1)  # an edge past the last cell starts no run
    run = (j_edge[1:] == j) & (a < sign.shape[0]) & (sign[inside, j] != 0)
    j, a, b = j[run], a[run], b[run]
    if j.size == 0:
        return None
    groups = sign[a, j]
    # ring of a run of cells a..b-1 in column j: corners (a..b, j), (b..a, j+1), (a, j)
    n = b - a + 1
    size = 2 * n + 1
    offsets = np.concatenate([[0], np.cumsum(size)])
    sid = np.repeat(np.arange(j.size), size)
    pos = np.arange(offsets[-1]) - offsets[sid]
    ns, as_, js = n[sid], a[sid], j[sid]
    upper = (pos >= ns) & (pos < 2 * ns)
    i = np.where(upper, b[sid] - (pos - ns), np.where(pos < ns, as_ + pos, as_))
    coords = np.ascontiguousarray(P2.reshape(n0 * n1, 2)[i * n1 + js + upper])
    strips = shapely.from_ragged_array(shapely.GeometryType.POLYGON, coords,
                                       (offsets, np.arange(j.size + 1)))
    if not np.all(shapely.is_valid(strips)):
        return None
    parts = []
    for g in (1, -1):
        if not np.any(groups == g):
            continue
        try:
            out = shapely.coverage_union_all(strips[groups == g])
        except shapely.errors.GEOSException:
            return None
        total = 0.5 * float(np.sum(np.abs(area2[sign == g])))
        if not shapely.is_valid(out) or abs(out.area - total) > 1e-9 * total:
            return None
        parts.append(out)
    region = parts[0] if len(parts) == 1 else shapely.union_all(parts)
    if odd.any():
        # the odd cells united first, then onto the strips' union: one union_all of the
        # groups and the odd cells together lost 2e-6 of a folded cell's area in GEOS
        # 3.14 (a 22 x 18 grid, test_workspace's strip tests)
        polys, bad = _quads(C[odd])
        polys[bad] = _repaired(polys[bad])
        region = shapely.union(region, shapely.union_all(polys[shapely.area(polys) > 0.0]))
    return shapely.make_valid(region)
