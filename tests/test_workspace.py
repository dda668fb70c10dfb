"""Workspace geometry against analytic areas, volumes and reach."""

import math

import numpy as np
import pytest
import shapely

from amdesign.design import default_design, design_from_dict
from amdesign.errors import AmdesignError
from amdesign.kinematics.batch import BatchKinematics
from amdesign.robot import example_robot_urdf, load_robot, robot_from_design
from amdesign.sampling import joint_samples
from amdesign.workspace.geometry import (
    GENERAL,
    YAW_PLANAR,
    detect_structure,
    pappus_volume,
    reach,
    revolve_section,
    revolved_volume,
    voxel_mesh,
    xz_section,
)

L1, L2, L3 = 0.02, 0.30, 0.20


def rr_robot(lower, upper):
    """The default design as a planar RR arm: short l1, chosen joint limits."""
    data = default_design().model_dump()
    data["arm"]["lengths_m"] = [L1, L2, L3]
    data["arm"]["joint_lower_rad"] = list(lower)
    data["arm"]["joint_upper_rad"] = list(upper)
    return robot_from_design(design_from_dict(data))


def r_sq(q3: float) -> float:
    """Squared distance shoulder-to-tip of the planar RR pair at elbow angle q3."""
    return L2**2 + L3**2 + 2 * L2 * L3 * math.cos(q3)


@pytest.fixture(scope="module")
def annulus_robot():
    return rr_robot([-math.pi / 2, -math.pi, 0.3], [math.pi / 2, math.pi, 2.5])


def test_structure_of_default_and_borinot():
    assert detect_structure(robot_from_design(default_design())).kind == YAW_PLANAR
    b = load_robot(example_robot_urdf("borinot_description/urdf/borinot_flying_arm_2.urdf"),
                   "flying_arm_2__ee")
    s = detect_structure(b)
    assert s.kind == GENERAL and "2 joints" in s.reason


def test_xz_area_full_rotation_annulus(annulus_robot):
    r = annulus_robot
    sec = xz_section(r, BatchKinematics(r), detect_structure(r))
    exact = math.pi * (r_sq(0.3) - r_sq(2.5))
    assert sec.area == pytest.approx(exact, rel=0.01)
    assert sec.area == pytest.approx(exact, rel=2e-3)  # the method is much better than 1 %


def test_xz_area_sector_with_limits():
    a, b, c, d = -0.5, 1.2, 0.4, 2.2
    r = rr_robot([-1.0, a, c], [1.0, b, d])
    sec = xz_section(r, BatchKinematics(r), detect_structure(r))
    exact = 0.5 * (b - a) * (r_sq(c) - r_sq(d))
    assert sec.area == pytest.approx(exact, rel=0.01)


@pytest.mark.parametrize("half_range", [math.pi / 2, math.pi / 4, math.pi])
def test_revolved_volume_is_the_spherical_shell(annulus_robot, half_range):
    """The annulus about the shoulder, on the base axis, revolved over yaw +-half_range:
    front and back halves each sweep 2*half_range, so V = min(1, 2w/2pi) * shell."""
    r = annulus_robot
    s = detect_structure(r)
    sec = xz_section(r, BatchKinematics(r), s)
    R, rr = math.sqrt(r_sq(0.3)), math.sqrt(r_sq(2.5))
    shell = 4.0 / 3.0 * math.pi * (R**3 - rr**3)
    w = 2 * half_range
    exact = shell * min(1.0, w / math.pi)
    mesh = revolve_section(sec, s.base_origin_m[:2], -half_range, half_range)
    assert mesh.volume == pytest.approx(exact, rel=0.01)
    assert pappus_volume(sec, s.base_origin_m[0], -half_range, half_range) == pytest.approx(
        exact, rel=0.01)


def test_revolved_mesh_matches_pappus_on_default():
    r = robot_from_design(default_design())
    s = detect_structure(r)
    sec = xz_section(r, BatchKinematics(r), s)
    for lo, hi in [(-1.5708, 1.5708), (-0.3, 1.0), (-3.0, 3.0)]:
        mesh = revolve_section(sec, s.base_origin_m[:2], lo, hi)
        assert mesh.volume == pytest.approx(pappus_volume(sec, 0.0, lo, hi), rel=2e-3)


@pytest.mark.parametrize("lo,hi", [(-1.5708, 1.5708), (-0.3, 0.4), (0.0, 2.5), (-1.0, 3.5),
                                   (-math.pi, math.pi), (-4.0, 4.0)])
def test_revolved_volume_is_the_mesh_volume(lo, hi):
    """The closed form (faceted Pappus, k sin(angle/k)) against trimesh's volume of the
    mesh itself, on the default section and on an off-axis annulus with a hole."""
    r = robot_from_design(default_design())
    s = detect_structure(r)
    sec = xz_section(r, BatchKinematics(r), s)
    ring = shapely.Point(0.3, 0.1).buffer(0.2).difference(shapely.Point(0.3, 0.1).buffer(0.05))
    for geom, axis in ((sec, s.base_origin_m[:2]), (ring, (0.1, 0.0))):
        mesh = revolve_section(geom, axis, lo, hi)
        assert revolved_volume(geom, axis, lo, hi) == pytest.approx(mesh.volume, rel=1e-9)
    assert revolved_volume(shapely.Polygon(), (0.0, 0.0), lo, hi) == 0.0


def test_reach_max_is_full_extension_even_from_few_samples():
    r = robot_from_design(default_design())
    s = detect_structure(r)
    l1, l2, l3 = r.design.arm.lengths_m
    Q = joint_samples(r.q_lower, r.q_upper, 50, seed=3)
    P = BatchKinematics(r).positions(Q)
    sampled = np.linalg.norm(P - s.base_origin_m, axis=1)
    rc = reach(r, Q, P, s.base_origin_m)
    assert sampled.max() < l1 + l2 + l3 - 1e-3  # the samples alone under-report
    assert rc.max_m == pytest.approx(l1 + l2 + l3, abs=1e-9)
    assert rc.min_m <= sampled.min() + 1e-15
    p = np.asarray(r.ee_placement(rc.max_config_rad).translation)
    assert np.linalg.norm(p - s.base_origin_m) == pytest.approx(rc.max_m, abs=1e-12)


def test_reach_max_planar_rr_is_l2_plus_l3_from_shoulder():
    r = rr_robot([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0])
    shoulder = np.array([0.0, 0.0, r.design.arm.mount_xyz_m[2] + L1])
    Q = joint_samples(r.q_lower, r.q_upper, 200, seed=1)
    rc = reach(r, Q, BatchKinematics(r).positions(Q), shoulder)
    assert rc.max_m == pytest.approx(L2 + L3, abs=1e-9)


def test_voxel_volume_of_a_ball():
    rng = np.random.default_rng(0)
    v = rng.normal(size=(200000, 3))
    pts = 0.3 * v / np.linalg.norm(v, axis=1, keepdims=True) * rng.random((200000, 1)) ** (1 / 3)
    mesh, vol, pitch = voxel_mesh(pts)
    exact = 4 / 3 * math.pi * 0.3**3
    assert vol == pytest.approx(exact, rel=0.08)
    assert abs(mesh.volume) == pytest.approx(vol, rel=1e-9)
    assert pitch == pytest.approx(0.6 / 48, rel=0.01)


def test_sampling_is_seeded_and_within_limits():
    lo, hi = np.array([-1.0, 0.0, 2.0]), np.array([1.0, 0.5, 3.0])
    for method in ("uniform", "sobol"):
        a = joint_samples(lo, hi, 1000, seed=5, method=method)
        b = joint_samples(lo, hi, 1000, seed=5, method=method)
        c = joint_samples(lo, hi, 1000, seed=6, method=method)
        assert np.array_equal(a, b) and not np.array_equal(a, c)
        assert np.all(a >= lo) and np.all(a <= hi)
    with pytest.raises(AmdesignError, match="samples"):
        joint_samples(lo, hi, 0)
    with pytest.raises(AmdesignError, match="sampler"):
        joint_samples(lo, hi, 10, method="halton")


def test_empty_geometry_is_handled():
    assert revolve_section(shapely.Polygon(), (0.0, 0.0), -1.0, 1.0).is_empty


def test_bulk_quadrilaterals_equal_geos_s():
    """cells._quads: the same polygons as shapely.polygons, and the same invalid (folded)
    ones as GEOS's is_valid, on seeded random quadrilaterals (about half of them folded)."""
    import shapely

    from amdesign.workspace.cells import _quads

    Q = np.random.default_rng(1).uniform(0.0, 1.0, (5000, 4, 2))
    polys, bad = _quads(Q)
    ref = shapely.polygons(Q)
    assert np.all(shapely.equals_exact(polys, ref, 0.0))
    assert np.array_equal(bad, ~shapely.is_valid(ref)) and 1000 < bad.sum() < 4000


@pytest.mark.parametrize("lengths", [[0.06, 0.30, 0.21], [0.06, 0.41, 0.12]])
def test_strip_union_equals_the_cell_by_cell_union(lengths, monkeypatch):
    """cells_union's strips (runs of same-orientation cells) give the region the cells
    give one by one, on the application-region grids of two designs (cells of both
    orientations: the map folds where the elbow is straight)."""
    import shapely

    import amdesign.workspace.cells as cells
    from amdesign.design import default_design
    from amdesign.kinematics.batch import BatchKinematics
    from amdesign.robot import robot_from_design
    from amdesign.workspace.appspace import Constraints
    from amdesign.workspace.region import region_grid

    design = default_design().with_task(force_N=3.0, friction_coefficient=0.2, clearance_m=0.0)
    robot = robot_from_design(design.with_lengths(lengths))
    grid = region_grid(robot, BatchKinematics(robot), Constraints.of(robot, robot.design.task),
                       True)
    taken = []
    strips = cells._strip_union
    monkeypatch.setattr(cells, "_strip_union", lambda *a: taken.append(strips(*a)) or taken[-1])
    fast = grid.section()
    monkeypatch.setattr(cells, "_strip_union", lambda *a: None)
    slow = grid.section()
    assert taken and all(t is not None for t in taken)
    assert fast.area == pytest.approx(slow.area, rel=1e-12) and slow.area > 1e-3
    assert shapely.symmetric_difference(fast, slow).area < 1e-12 * slow.area
    P2, ok = grid.sheets[0]
    x, y = P2[..., 0], P2[..., 1]
    signed = (x[1:, :-1] - x[:-1, :-1]) * (y[:-1, 1:] - y[:-1, :-1]) \
        - (y[1:, :-1] - y[:-1, :-1]) * (x[:-1, 1:] - x[:-1, :-1])
    cell_ok = ok[:-1, :-1] & ok[1:, :-1] & ok[:-1, 1:] & ok[1:, 1:]
    assert np.any(signed[cell_ok] > 0) and np.any(signed[cell_ok] < 0)  # both orientations


@pytest.mark.parametrize("case", ["fold", "dent", "geos"])
def test_strip_union_unites_non_convex_cells_one_by_one(case, monkeypatch):
    """A 2-D grid whose map folds inside it (cells across the fold cross themselves), a
    plain grid with a dent (one concave cell, the only one over its patch), and a folded
    grid with scattered holes where one GEOS union of the strips and the folded cells
    together lost 2e-6 of the area (found by a review's 400 random grids): the strips
    take the strictly convex cells, the others are made valid and united, and the region
    is the one the cells give one by one."""
    import shapely

    import amdesign.workspace.cells as cells

    if case == "geos":
        u, v = np.meshgrid(np.linspace(0, 1, 23), np.linspace(0, 1, 19), indexing="ij")
        P2 = np.stack([u + 0.2 * v, (v - 0.1917496752962684) ** 2 + 0.3 * u * v], -1)
        ok = np.ones((22, 18), bool)
        holes = [[1, 4], [1, 17], [2, 8], [6, 16], [7, 8], [7, 17], [8, 7], [10, 0],
                 [11, 3], [12, 0], [13, 6], [13, 12], [14, 1], [14, 11], [15, 10],
                 [15, 13], [15, 14]]
        ok[tuple(np.array(holes).T)] = False
    else:
        u, v = np.meshgrid(np.linspace(0.0, 1.0, 31), np.linspace(0.0, 1.0, 24),
                           indexing="ij")
        if case == "fold":
            P2 = np.stack([u + 0.2 * v, (v - 0.52) ** 2 + 0.3 * u * v], axis=-1)
        else:
            P2 = np.stack([u + 0.2 * v, 0.5 * v + 0.1 * u * u], axis=-1)
            P2[10, 5] += 0.8 * (P2[11, 6] - P2[10, 5])  # cell (10, 5) a dart
        ok = cells.cell_mask(np.hypot(u - 0.5, v - 0.5) <= 0.45)
    C = np.stack([P2[:-1, :-1], P2[1:, :-1], P2[1:, 1:], P2[:-1, 1:]], axis=-2)
    e = np.roll(C, -1, axis=-2) - C
    f = np.roll(e, -1, axis=-2)
    turn = e[..., 0] * f[..., 1] - e[..., 1] * f[..., 0]
    convex = np.all(turn > 0, axis=-1) | np.all(turn < 0, axis=-1)
    assert np.any(ok & ~convex) and np.any(ok & convex)  # non-convex cells among the valid
    fast = cells._strip_union(P2, C, ok)
    monkeypatch.setattr(cells, "_strip_union", lambda *a: None)
    slow = cells.cells_union(P2, cells=ok)
    assert fast is not None and slow.area > 0.05
    assert fast.area == pytest.approx(slow.area, rel=1e-12)
    assert shapely.symmetric_difference(fast, slow).area < 1e-12 * slow.area


def test_a_folded_cell_s_repair_leaves_no_line_in_the_region():
    """A cell whose corners double back (its repair is a triangle and a line where it
    collapses) gives a region of polygons only, alone (the cell-by-cell union) and beside
    a convex cell (the strips): a line kept beside a region was drawn and meshed."""
    import shapely

    from amdesign.workspace.cells import cells_union

    # cell (0, 0), ring order (0, 0) (2, 0) (1, 0) (1, 1): a triangle with a spike to (2, 0);
    # cell (0, 1) a convex quadrilateral over the triangle, clear of the spike
    P2 = np.array([[[0.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
                   [[2.0, 0.0], [1.0, 0.0], [0.0, -1.0]]])
    assert shapely.make_valid(shapely.Polygon([(0, 0), (2, 0), (1, 0), (1, 1)])).geom_type \
        == "GeometryCollection"  # what a plain repair gives: the triangle and the spike
    alone = cells_union(P2[:, :2])
    beside = cells_union(P2)
    for region, area in ((alone, 0.5), (beside, 1.5)):
        assert region.geom_type in ("Polygon", "MultiPolygon"), region.geom_type
        assert region.area == pytest.approx(area, rel=1e-12)
