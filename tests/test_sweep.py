"""The blocked, threaded workspace sweep: the same answer whatever the blocks and threads,
the same answer as the whole sample array, and memory that does not grow with the count."""

import math
import os
import tracemalloc

import numpy as np
import pytest
from chains import SIX_DOF, chain_urdf

from amdesign.errors import AmdesignError
from amdesign.kinematics.batch import BatchKinematics
from amdesign.robot import load_robot
from amdesign.sampling import joint_samples
from amdesign.workspace.appspace import Constraints
from amdesign.workspace.cog import manipulability
from amdesign.workspace.geometry import detect_structure
from amdesign.workspace.occupancy import CellAccumulator
from amdesign.workspace.sweep import run_sweep
from amdesign.workspace.sweep_block import select
from amdesign.workspace.sweep_fork import MIN_BLOCKS_PER_WORKER, fork_available


@pytest.fixture(scope="module")
def six(tmp_path_factory):
    path = tmp_path_factory.mktemp("six") / "six.urdf"
    path.write_text(chain_urdf(SIX_DOF))
    return load_robot(path, "tip")


def _sweep(robot, n, threads, chunk, keep=1_000_000, general=False, attitude="contact",
           rows=True):
    cons = Constraints.of(robot, robot.design.task, attitude)
    origin = detect_structure(robot).base_origin_m
    return run_sweep(robot, BatchKinematics(robot, threads=threads), cons, n, 5, "uniform",
                     origin, voxels=general, pixels=general, project=general, keep=keep,
                     chunk=chunk, rows=rows)


def _same(a, b) -> None:
    """Every field of two sweeps equal, bit for bit."""
    assert a.samples == b.samples and a.rank == b.rank and a.counts == b.counts
    assert a.w_min == b.w_min and a.w_sum == b.w_sum
    for name in ("Q", "P", "com", "app_mask", "app_configs"):
        x, y = getattr(a, name), getattr(b, name)
        assert len(x) == len(y) == 0 or np.array_equal(np.concatenate(x),
                                                       np.concatenate(y)), name
    for name in ("ext_index", "ext_Q", "ext_P", "ext_com", "face_Q", "face_cos"):
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None and y is None) or np.array_equal(x, y), name
    for name in ("voxels", "pixels"):
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None and y is None) or np.array_equal(x.keys, y.keys), name


def test_blocks_and_threads_do_not_change_the_sweep(default_robot):
    one = _sweep(default_robot, 5000, threads=1, chunk=1 << 20)  # a single block
    many = _sweep(default_robot, 5000, threads=2, chunk=1024)  # five blocks, two threads
    _same(one, many)
    assert one.counts["accepted"] > 0


def test_blocks_and_threads_do_not_change_a_general_sweep(six):
    """Six joints: voxels, pixels and the projection's starting rows too."""
    one = _sweep(six, 3000, threads=1, chunk=1 << 20, general=True, attitude="level")
    many = _sweep(six, 3000, threads=2, chunk=1024, general=True, attitude="level")
    _same(one, many)
    assert one.face_Q.shape[0] > 0 and not one.voxels.empty


@pytest.mark.skipif(not fork_available(), reason="the sweep forks on Linux only")
@pytest.mark.parametrize("workers", [2, 3])
def test_forked_workers_do_not_change_the_sweep(default_robot, six, workers, monkeypatch):
    """A sweep that keeps no rows forks (enough blocks per worker): the same answer as one
    block in this process, for the default arm and a general chain (voxels, pixels, the
    projection's rows); the children are reaped."""
    forks = []
    real_fork = os.fork

    def fork():
        pid = real_fork()
        if pid:
            forks.append(pid)
        return pid

    monkeypatch.setattr(os, "fork", fork)
    n = MIN_BLOCKS_PER_WORKER * workers * 1024 + 700  # a last, shorter block
    one = _sweep(default_robot, n, threads=1, chunk=1 << 20, rows=False)
    many = _sweep(default_robot, n, threads=workers, chunk=1024, rows=False)
    assert len(forks) == workers - 1
    _same(one, many)
    assert one.counts["accepted"] > 0
    one = _sweep(six, n, threads=1, chunk=1 << 20, general=True, attitude="level", rows=False)
    many = _sweep(six, n, threads=workers, chunk=1024, general=True, attitude="level",
                  rows=False)
    assert len(forks) == 2 * (workers - 1)
    _same(one, many)
    assert one.face_Q.shape[0] > 0 and not one.voxels.empty
    for pid in forks:  # every child reaped: none left behind
        with pytest.raises(ChildProcessError):
            os.waitpid(pid, os.WNOHANG)


def _die():
    os._exit(3)


def _raise(exc):
    def fail():
        raise exc
    return fail


@pytest.mark.parametrize("fail, kind, expected", [
    (_die, AmdesignError, "worker process ended"),  # killed: a clear error, not a hang
    (_raise(ValueError("boom")), "WorkerError", "ValueError: boom"),  # a bug: 'internal'
    (_raise(MemoryError("no room")), MemoryError, "no room"),  # 'out of memory'
], ids=["dies", "raises", "out-of-memory"])
def test_a_failing_worker_reaches_the_parent(default_robot, monkeypatch, fail, kind,
                                             expected):
    """A child that dies without its last block is an AmdesignError naming the worker; a
    child's exception comes back with its type and message."""
    if not fork_available():
        pytest.skip("the sweep forks on Linux only")
    import amdesign.workspace.sweep_fork as sf

    real = sf.run_block
    parent = os.getpid()

    def failing(spec, start, *a):
        if os.getpid() != parent:
            fail()
        return real(spec, start, *a)

    monkeypatch.setattr(sf, "run_block", failing)
    with pytest.raises(getattr(sf, kind) if isinstance(kind, str) else kind,
                       match=expected):
        _sweep(default_robot, MIN_BLOCKS_PER_WORKER * 2 * 1024, threads=2, chunk=1024,
               rows=False)


def test_sweep_equals_the_whole_array(default_robot):
    """Against the arrays of all samples at once (engine.compute + Constraints.mask):
    counts, manipulability, the extremes each criterion keeps, the kept rows."""
    n, seed, starts = 6000, 5, 3
    sw = _sweep(default_robot, n, threads=2, chunk=2048)
    r = default_robot
    cons = Constraints.of(r, r.design.task)
    Q = joint_samples(r.q_lower, r.q_upper, n, seed)
    res = BatchKinematics(r, threads=1).compute(Q, jacobian=True, com=True)
    P, R, C = res.p_ee_body, res.R_ee_body, res.com_body
    ok = cons.mask(Q, P, R)
    diag = cons.diagnose(Q, P, R, ok)
    for k in ("orientation_failed", "clearance_failed", "thrust_failed", "collision_failed",
              "accepted", "ahead_of_rotors"):
        assert sw.counts[k] == diag[k], k
    assert sw.counts["tip_x_max_m"] == pytest.approx(diag["tip_x_max_m"], abs=1e-15)
    assert sw.counts["best_cos_ahead"] == pytest.approx(diag["best_cos_ahead"], abs=1e-15)
    w = manipulability(res.J_ee_world)  # |det J| inside the plan: the same to rounding
    assert sw.w_min == pytest.approx(w.min(), rel=1e-12)
    assert sw.w_sum == pytest.approx(math.fsum(w), rel=1e-13)
    np.testing.assert_array_equal(np.concatenate(sw.Q), Q)
    np.testing.assert_array_equal(np.concatenate(sw.app_mask), ok)
    np.testing.assert_array_equal(np.concatenate(sw.app_configs), Q[ok])
    origin = detect_structure(r).base_origin_m
    d = np.sum((P - origin) ** 2, axis=1)
    s = np.sum((C[:, :2] - r.platform_com_m[:2]) ** 2, axis=1)
    picks = [-d, d, -s] + [sign * C[:, a] for a in range(3) for sign in (1.0, -1.0)]
    # the `starts` best of every criterion, ties to the earlier sample (a stable sort)
    want = np.unique(np.concatenate([np.argsort(v, kind="stable")[:starts] for v in picks]))
    np.testing.assert_array_equal(sw.ext_index, want)
    np.testing.assert_allclose(sw.ext_P, P[want], atol=1e-15)
    np.testing.assert_array_equal(sw.ext_Q, Q[want])


def test_select_is_the_stable_sort_below_a_threshold():
    rng = np.random.default_rng(2)
    v = np.round(rng.random(5000), 2)  # many ties
    for sign in (1.0, -1.0):
        order = np.argsort(sign * v, kind="stable")
        np.testing.assert_array_equal(select(v, sign, 5, math.inf), order[:5])
        thr = float(sign * v[order[40]])
        got = select(v, sign, 5, thr)
        better = order[sign * v[order] < thr]
        np.testing.assert_array_equal(got, better[:5])
    assert select(v, 1.0, 3, -1.0).size == 0  # nothing beats it


def test_cells_merge_to_the_cells_of_all_points():
    rng = np.random.default_rng(4)
    pts = rng.normal(size=(20000, 3)) * [0.2, 0.1, 0.3]
    whole = CellAccumulator(3, 24)
    whole.fix_grid(pts[:5000])
    a, b = whole.same_grid(), whole.same_grid()
    whole.add(pts)
    a.add(pts[::2])
    b.add(pts[1::2])
    a.merge(b)
    want = np.unique(np.floor((pts - whole.origin) / whole.pitch).astype(np.int64), axis=0)
    np.testing.assert_array_equal(whole.keys, want)
    np.testing.assert_array_equal(a.keys, want)


def test_pixel_region_is_the_pixels_valid_and_in_one_piece_per_component():
    """Scattered points give pixels that touch at corners and edges: the region is valid,
    polygons only, of area the pixel count times pitch², the same point set as the
    pixels' cascaded union in metres, and one polygon per edge-connected group of pixels
    (repairing the union of squares placed in metres left it in slivers)."""
    import shapely
    from scipy import ndimage

    from amdesign.workspace.occupancy import pixel_region

    rng = np.random.default_rng(7)
    acc = CellAccumulator(2, 64)
    acc.add(rng.uniform(-1.0, 1.0, size=(600, 2)) * [0.3, 0.2])
    region, pitch = pixel_region(acc)
    occ, base = acc.grid()
    assert shapely.is_valid(region) and region.geom_type in ("Polygon", "MultiPolygon")
    assert region.area == pytest.approx(occ.sum() * pitch**2, rel=1e-12)
    lo = base + np.argwhere(occ) * pitch
    boxes = shapely.unary_union(shapely.box(lo[:, 0], lo[:, 1], lo[:, 0] + pitch,
                                            lo[:, 1] + pitch))
    assert abs(shapely.symmetric_difference(region, boxes).area) <= 1e-12 * region.area
    groups = ndimage.label(occ)[1]  # edge-connected (scipy's default structure)
    assert groups > 10, "too few groups of pixels: the case is not tried"
    assert len(getattr(region, "geoms", [region])) == groups


def test_memory_does_not_grow_with_the_sample_count(default_robot):
    """tracemalloc peak at 20,000 and 200,000 samples with few kept rows: the blocks'
    buffers and the reductions, not the samples."""
    def peak(n: int) -> int:
        tracemalloc.start()
        _sweep(default_robot, n, threads=2, chunk=4096, keep=1000)
        _, top = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        return top

    peak(4096)  # plans built, buffers sized: what is left is per-sweep
    small, large = peak(20_000), peak(200_000)
    assert large < 1.25 * small + 200_000, (small, large)
    assert large < 200_000 * 8 * 3  # less than the samples alone would take


def test_the_figures_samples_are_the_sweeps_samples(default_robot):
    """WorkspaceResult's Q, P, com and app_mask (swept again on first use) are the first
    samples, their kinematics and their application flags."""
    from amdesign.workspace.analysis import analyse_workspace

    r = default_robot
    res = analyse_workspace(r, r.design.task, samples=3000, seed=8, keep=2000)
    assert res.summary.samples_kept == 2000
    Q = joint_samples(r.q_lower, r.q_upper, 3000, 8)[:2000]
    full = BatchKinematics(r, threads=1).compute(Q, jacobian=False, com=True)
    np.testing.assert_array_equal(res.Q, Q)
    np.testing.assert_array_equal(res.P, full.p_ee_body)
    np.testing.assert_array_equal(res.com, full.com_body)
    np.testing.assert_array_equal(res.app_mask,
                                  Constraints.of(r, r.design.task).mask(Q, full.p_ee_body,
                                                                        full.R_ee_body))
    assert res.Q is res.Q  # swept once
