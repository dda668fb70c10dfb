"""The application region's area and its error bound (workspace/region_area.py): shapes whose
exact area is known, and the default design against a much finer refinement."""

import math

import numpy as np
import pytest

from amdesign.design import default_design
from amdesign.kinematics.batch import BatchKinematics
from amdesign.robot import robot_from_design
from amdesign.workspace.appspace import Constraints
from amdesign.workspace.region import RegionGrid, region_grid
from amdesign.workspace.region_area import region_area


def _grid(n: int, dims: int, inside) -> RegionGrid:
    """A joint-box grid of ``n`` cells per axis over [0, 1]^dims whose X-Z image is the
    first two coordinates, ``inside(Q)`` the constraint."""
    axes = [np.linspace(0.0, 1.0, n + 1)] * dims
    G = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)

    def test(Q):
        return Q[:, :2].copy(), inside(Q)

    Q = G.reshape(-1, dims)
    p, ok = test(Q)
    sheet = (p.reshape(G.shape[:-1] + (2,)), ok.reshape(G.shape[:-1]))
    return RegionGrid((sheet,), Q[ok], np.c_[p[ok], np.zeros(int(ok.sum()))], "test grid",
                      (G,), test)


@pytest.mark.parametrize("r", [0.37, 0.8])
def test_quarter_disc_is_within_the_bound_and_the_bound_shrinks(r):
    grid = _grid(12, 2, lambda Q: np.hypot(Q[:, 0], Q[:, 1]) <= r)
    exact = math.pi * r * r / 4
    cells = grid.section().area
    bounds = []
    for s in (2, 8, 32):
        a = region_area(grid, s)
        assert abs(a.area_m2 - exact) <= a.error_m2
        assert a.section.area <= exact + 1e-12 and a.section.area >= cells - 1e-12
        bounds.append(a.error_m2)
    assert bounds[0] > bounds[1] > bounds[2]
    assert bounds[2] < 0.01 * exact
    assert exact - cells > 3 * bounds[1]  # the old inner approximation is outside the bound


def test_a_fully_valid_grid_is_exact():
    a = region_area(_grid(5, 2, lambda Q: np.ones(len(Q), dtype=bool)))
    assert a.area_m2 == pytest.approx(1.0) and a.error_m2 == 0.0


def test_projected_grids_bracket_the_projection():
    """A 3-D grid projected on X-Z: the ball of radius r projects to its quarter disc."""
    r = 0.7
    grid = _grid(10, 3, lambda Q: np.linalg.norm(Q, axis=1) <= r)
    a = region_area(grid)
    assert abs(a.area_m2 - math.pi * r * r / 4) <= a.error_m2
    assert "any corner" in a.method


def test_default_design_area_against_a_finer_refinement():
    robot = robot_from_design(default_design())
    cons = Constraints.of(robot, robot.design.task, "contact")
    grid = region_grid(robot, BatchKinematics(robot), cons, True)
    a8, a32 = region_area(grid, 8), region_area(grid, 32)
    assert abs(a8.area_m2 - a32.area_m2) <= a8.error_m2 + a32.error_m2
    assert a8.error_m2 < 0.005 * a8.area_m2
    # the cells whose corners all pass miss about 2 % of it
    assert 0.01 < 1 - grid.section().area / a32.area_m2 < 0.04
    region = grid.region()
    assert region.area_m2 == a8.area_m2 and region.area_error_m2 == a8.error_m2
    assert "split 8 x 8" in region.method


@pytest.mark.parametrize("faces_above", [0, None])
def test_a_folded_3d_grid_unites_as_every_cell_s_hull_does(faces_above, monkeypatch):
    """The 3-D grid union, through the cells' faces (every grid: ``FACES_MIN_CELLS`` 0) or
    their hulls (this small grid at the default), and the outer bound (the inner section
    with only the boundary cells united onto it) are the plain union of every cell's
    convex hull, to rounding: a smooth map of [0, 1]^3 on the plane that folds (the hulls
    overlap as a 3-joint chain's do), with a ball as the constraint."""
    import shapely

    import amdesign.workspace.cells as cells
    from amdesign.workspace.cells import cell_mask, cells_union

    if faces_above is not None:
        monkeypatch.setattr(cells, "FACES_MIN_CELLS", faces_above)

    n = 9
    axes = [np.linspace(0.0, 1.0, n + 1)] * 3
    G = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    x, y, z = G[..., 0], G[..., 1], G[..., 2]
    P2 = np.stack([x + 0.3 * np.sin(3.0 * z), y + 0.3 * np.cos(2.0 * z) * x], axis=-1)
    valid = np.linalg.norm(G - 0.5, axis=-1) <= 0.55

    def hulls(mask):
        corners = [P2[i:i + n, j:j + n, k:k + n] for i in (0, 1) for j in (0, 1)
                   for k in (0, 1)]
        C = np.stack(corners, axis=-2)[mask]
        return shapely.union_all(shapely.convex_hull(shapely.multipoints(C)))

    for any_corner in (False, True):
        plain = hulls(cell_mask(valid, any_corner))
        ours = cells_union(P2, valid, any_corner)
        assert ours.area == pytest.approx(plain.area, rel=1e-12)
        assert shapely.symmetric_difference(ours, plain).area < 1e-12 * plain.area
    inner = cells_union(P2, valid)
    boundary = cell_mask(valid, any_corner=True) & ~cell_mask(valid)
    assert boundary.any() and cell_mask(valid).any()
    outer = shapely.union_all([inner, cells_union(P2, cells=boundary)])
    assert outer.area == pytest.approx(hulls(cell_mask(valid, True)).area, rel=1e-12)
    grid = RegionGrid(((P2, valid),), np.zeros((0, 3)), np.zeros((0, 3)), "test grid")
    a = region_area(grid)
    assert a.area_m2 - a.error_m2 == pytest.approx(inner.area, rel=1e-12)
    assert a.area_m2 + a.error_m2 == pytest.approx(outer.area, rel=1e-12)


def test_a_3d_grid_whose_preimages_are_loops_unites_as_its_hulls():
    """A planar arm of three pitch joints over a joint box of ±2.5 rad (12³ cells): most
    tip points' preimages are closed loops inside the box (the arm turns about the tip),
    so the faces on the box's boundary alone miss most of the region; the faces union
    (every face across the first two axes) is the union of the cells' hulls."""
    import shapely

    from amdesign.workspace.cells import _faces_union

    n = 12
    a = np.linspace(-2.5, 2.5, n + 1)
    angles = np.cumsum(np.stack(np.meshgrid(a, a, a, indexing="ij"), axis=-1), axis=-1)
    P2 = np.stack([0.2 + 0.15 * np.cos(angles).sum(-1), -0.15 * np.sin(angles).sum(-1)], -1)
    corners = [P2[i:i + n, j:j + n, k:k + n] for i in (0, 1) for j in (0, 1) for k in (0, 1)]
    hulls = shapely.union_all(shapely.convex_hull(shapely.multipoints(
        np.stack(corners, axis=-2).reshape(-1, 8, 2))))
    ours = _faces_union(P2, np.ones((n, n, n), dtype=bool))
    assert ours.area == pytest.approx(hulls.area, rel=1e-9) and hulls.area > 0.5
    assert shapely.symmetric_difference(ours, hulls).area < 1e-9 * hulls.area


def test_a_three_pitch_joint_arm_s_band_unites_by_faces_as_by_hulls(tmp_path, monkeypatch):
    """The pitch band grid of an arm of three pitch joints (two free joints and the tool
    pitch, the last joint solved) is where the faces union runs: on a 40 x 40 x 12 block of
    its densest sheet (real folds: the elbow straightens inside the joint range) the
    faces give the union of the cells' hulls, and cells_union takes the faces above
    FACES_MIN_CELLS."""
    import shapely
    from chains import chain_urdf

    import amdesign.workspace.cells as cells
    from amdesign.robot import load_robot
    from amdesign.workspace.application import application_space

    path = tmp_path / "three_pitch.urdf"
    path.write_text(chain_urdf([("revolute", "0 1 0")] * 3, step=0.15))
    robot = load_robot(path, "tip")
    grid = application_space(robot, robot.design.task, 500).grid
    assert "pitch band" in grid.method
    P2, valid = max(grid.sheets, key=lambda s: int(s[1].sum()))
    every = cells.cell_mask(valid)
    assert every.shape == (192, 192, 12) and every.sum() > cells.FACES_MIN_CELLS
    i, j = (int(np.median(ix)) - 20 for ix in np.nonzero(every)[:2])
    P, mask = P2[i:i + 41, j:j + 41], every[i:i + 40, j:j + 40]
    assert 5_000 < mask.sum() < mask.size  # the block holds part of the region's edge
    faces = cells._faces_union(P, mask)
    corners = [P[a:a + 40, b:b + 40, c:c + 12] for a in (0, 1) for b in (0, 1)
               for c in (0, 1)]
    hulls = shapely.union_all(shapely.convex_hull(shapely.multipoints(
        np.stack(corners, axis=-2)[mask])))
    assert faces.area == pytest.approx(hulls.area, rel=1e-7)
    assert shapely.symmetric_difference(faces, hulls).area < 1e-7 * hulls.area
    below = cells.cells_union(P, cells=mask)  # at most FACES_MIN_CELLS: the hulls
    assert shapely.symmetric_difference(below, hulls).area < 1e-12 * hulls.area
    monkeypatch.setattr(cells, "FACES_MIN_CELLS", int(mask.sum()) - 1)
    assert shapely.equals_exact(cells.cells_union(P, cells=mask), faces, 0.0)
