"""One block of the workspace sweep: draw, kinematics and every per-sample reduction.

A block is ``count`` consecutive samples (drawn on their own, :func:`joint_sample_block`)
pushed through one plan of the batched engine that writes only what the sweep reads —
tool tip, CoM, Jacobian (for the manipulability) and, computed inside the plan, the tool
axis' cosine to the wall normal, the tool tip's extent along it and its squared distance
from the reach origin — into buffers the thread reuses. Then, while those rows are in
cache, the block is reduced to a :class:`BlockResult`: a few numbers, the rows that pass
the cheap application-space tests (the thrust and collision tests run in the caller, on
those few) and the rows that may be among the extremes the refinements start from.

Nothing in a block depends on another block or on the thread running it: the caller
passes the thresholds the extremes must beat (from blocks before it), which changes how
many candidates come back, never the final selection. Lengths in m, angles in rad, body
frame.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field

import numpy as np

from amdesign.kinematics.batch import BatchKinematics, Scalar
from amdesign.sampling import block_within_limits, joint_sample_block
from amdesign.workspace.appspace import ANGLE_SLACK
from amdesign.workspace.cog import manipulability
from amdesign.workspace.occupancy import CellAccumulator

SUM_BLOCK = 1024
"""Samples per partial sum of the manipulability mean: blocks are whole multiples, the
partials are added exactly (math.fsum), so the mean does not depend on the block size."""
LIMIT_SLACK = 1e-12
"""Slack of the joint-limit test, rad or m (as :meth:`Constraints.cheap_mask`)."""


@dataclass(frozen=True)
class Criterion:
    """An extreme the sweep keeps the ``starts`` best rows of: a per-row value, largest
    (``sign`` −1) or smallest (+1) first."""

    name: str
    sign: float


def criteria() -> tuple[Criterion, ...]:
    """Reach max and min (squared distance), CoG shift max (squared), each CoM bound."""
    out = [Criterion("d2", -1.0), Criterion("d2", 1.0), Criterion("s2", -1.0)]
    for axis in "xyz":
        out += [Criterion(f"c{axis}", 1.0), Criterion(f"c{axis}", -1.0)]
    return tuple(out)


CRITERIA = criteria()


@dataclass(frozen=True)
class SweepSpec:
    """What every block needs (read only, shared by the threads)."""

    engine: BatchKinematics
    lower: np.ndarray
    upper: np.ndarray
    seed: int
    sampler: str
    cos_min: float  # orientation test: tool cosine >= this
    tip_min_m: float  # clearance test: extent along the wall normal >= this, m
    c0_xy: np.ndarray  # platform CoM, horizontal, m
    keep: int  # samples kept whole (the first ones)
    starts: int  # best rows kept per criterion
    face_starts: int  # best-facing rows kept for the projection (0: none)

    @property
    def jacobian(self) -> bool:
        """Whether a block's plan writes the Jacobian (else the manipulability is "det")."""
        return not any(sc.kind == "det_J" for sc in self.scalars)
    scalars: tuple[Scalar, ...]  # with "det" (3 joints), the plan writes no Jacobian
    block: int  # samples per block (a multiple of SUM_BLOCK)
    check_limits: bool  # False when every drawn sample is provably within the limits
    kept_Q: np.ndarray | None = None  # (keep, nq), (keep, 3), (keep, 3): blocks write their
    kept_P: np.ndarray | None = None  # rows among the first `keep` samples here (disjoint
    kept_com: np.ndarray | None = None  # slices, so threads never share a row)
    voxels: CellAccumulator | None = None  # the grids (fixed) the threads' copies fill
    pixels: CellAccumulator | None = None
    filled: list = field(default_factory=list)  # every thread's (voxels, pixels) copies
    lock: threading.Lock = field(default_factory=threading.Lock)

    @classmethod
    def of(cls, engine, cons, seed: int, sampler: str, origin, c0, keep: int, starts: int,
           face_starts: int, block: int, voxels: CellAccumulator | None,
           pixels: CellAccumulator | None) -> SweepSpec:
        n = tuple(float(x) for x in cons.wall_normal_body)
        scalars = (Scalar("cos", "dot_R", n, tuple(float(x) for x in cons.tool_axis_ee)),
                   Scalar("along", "dot_p", n),
                   Scalar("d2", "dist2", tuple(float(x) for x in np.asarray(origin))))
        r = cons.robot
        if r.nq == 3:  # |det J| inside the plan: the Jacobian need not be written
            scalars += (Scalar("det", "det_J", (0.0, 0.0, 0.0)),)
        return cls(engine, np.asarray(r.q_lower, dtype=float), np.asarray(r.q_upper,
                   dtype=float), seed, sampler,
                   math.cos(cons.orientation_tolerance_rad) - ANGLE_SLACK,
                   float(cons.tip_min_m), np.asarray(c0, dtype=float)[:2], keep, starts,
                   face_starts, scalars, block,
                   not block_within_limits(r.q_lower, r.q_upper), voxels, pixels)


class _Buffers:
    """One thread's arrays for a block: samples, the plan's outputs and its scratch."""

    def __init__(self, spec: SweepSpec) -> None:
        b, nq, e = spec.block, spec.engine.nq, spec.engine
        n_scratch = e.scratch_rows(spec.jacobian, True, spec.scalars)
        shapes = {"Q": (b, nq), "p": (3, b), "C": (3, b)}
        if spec.jacobian:
            shapes["J"] = (3, nq, b)
        shapes.update({sc.name: (b,) for sc in spec.scalars})
        shapes.update({f"scratch{i}": (b,) for i in range(n_scratch)})
        shapes.update({"tmp0": (b,), "tmp1": (b,)})  # the block's reductions' own rows
        # one allocation carved into every array: numpy asks the kernel for huge pages
        # for it (>= 4 MiB), ~10x fewer page faults and TLB misses than 30 small rows
        sizes = {k: int(np.prod(v)) for k, v in shapes.items()}
        flat = np.empty(sum(sizes.values()))
        arrays, at = {}, 0
        for k, shape in shapes.items():
            arrays[k] = flat[at:at + sizes[k]].reshape(shape)
            at += sizes[k]
        self.Q = arrays["Q"]
        self.out = {k: arrays[k] for k in shapes if k not in ("Q", "tmp0", "tmp1")
                    and not k.startswith("scratch")}
        self.scratch = [arrays[f"scratch{i}"] for i in range(n_scratch)]
        self.tmp = [arrays["tmp0"], arrays["tmp1"]]
        self.voxels = spec.voxels.same_grid() if spec.voxels is not None else None
        self.pixels = spec.pixels.same_grid() if spec.pixels is not None else None
        with spec.lock:
            spec.filled.append((self.voxels, self.pixels))


@dataclass
class BlockResult:
    """A block reduced (see the module docstring); row arrays (k, ...) as named, indices
    global (sample numbers)."""

    start: int
    count: int
    w_min: float
    w_sums: list[float]
    counts: dict
    cand_index: np.ndarray  # rows passing limits, orientation, clearance
    cand_Q: np.ndarray
    cand_P: np.ndarray
    cand_com: np.ndarray
    kept: int = 0  # rows written into the spec's kept arrays
    best: list = field(default_factory=list)  # per criterion: (keys, indices)
    rows: dict = field(default_factory=dict)  # index -> (q, p, com) of `best` rows
    face: tuple | None = None  # (keys = -cos, indices, Q rows)


_local = threading.local()


def kernel_rows(spec: SweepSpec, Q: np.ndarray) -> dict[str, np.ndarray]:
    """The block plan's outputs for ``Q`` (m, nq) in new arrays, with the Jacobian: "p"
    (3, m), "J" (3, nq, m), "C" (3, m) and the scalars (m,) — the same numbers a block
    sees (the same plan when the block writes J: a long chain's plan is costly)."""
    m, nq = Q.shape
    out = {"p": np.empty((3, m)), "J": np.empty((3, nq, m)), "C": np.empty((3, m))}
    for sc in spec.scalars:
        out[sc.name] = np.empty(m)
    spec.engine.compute_into(np.ascontiguousarray(Q), out, True, True, spec.scalars)
    return out


def _buffers(spec: SweepSpec) -> _Buffers:
    buf = getattr(_local, "buffers", None)
    if buf is None or buf[0] is not spec:
        buf = (spec, _Buffers(spec))
        _local.buffers = buf
    return buf[1]


def release_buffers() -> None:
    """Drop this thread's block buffers (and the spec they hold, with its kept rows): the
    serial sweep runs its blocks in the caller's thread, which outlives the sweep."""
    _local.buffers = None


def select(values: np.ndarray, sign: float, k: int, threshold: float) -> np.ndarray:
    """Local indices of the (at most) ``k`` best of ``values`` (smallest of sign·value),
    ties to the lower index, among those strictly better than ``threshold`` (a value of
    the same sign, +inf: none yet)."""
    key_thr = threshold
    if math.isfinite(key_thr):
        if sign > 0:
            if not values.min() < key_thr:
                return np.zeros(0, dtype=np.int64)
            idx = np.flatnonzero(values < key_thr)
        else:
            if not values.max() > -key_thr:
                return np.zeros(0, dtype=np.int64)
            idx = np.flatnonzero(values > -key_thr)
    else:
        idx = np.arange(values.size)
    if idx.size > k:  # everything at or better than the k-th best (ties included)
        kth = np.partition(sign * values[idx], k - 1)[k - 1]
        idx = idx[sign * values[idx] <= kth]
    return idx[np.argsort(sign * values[idx], kind="stable")[:k]]


def _counts(spec: SweepSpec, Q: np.ndarray, cos: np.ndarray, along: np.ndarray
            ) -> tuple[dict, np.ndarray, np.ndarray]:
    """(counts, rows passing limits + orientation + clearance, rows within limits and
    ahead of the rotors) of one block (local indices)."""
    lim = None  # None: all within (when sampling proves it, or the columns' extremes do)
    if spec.check_limits and not all(
            Q[:, k].min() >= spec.lower[k] - LIMIT_SLACK
            and Q[:, k].max() <= spec.upper[k] + LIMIT_SLACK for k in range(Q.shape[1])):
        lim = np.all((Q >= spec.lower - LIMIT_SLACK) & (Q <= spec.upper + LIMIT_SLACK),
                     axis=1)
    ori = cos >= spec.cos_min
    ahead = along >= spec.tip_min_m
    if lim is not None:
        ori &= lim
        ahead &= lim
    n_lim = Q.shape[0] if lim is None else int(np.count_nonzero(lim))
    both = ori & ahead
    n_ori, n_both = int(np.count_nonzero(ori)), int(np.count_nonzero(both))
    rows_ahead = np.flatnonzero(ahead)
    counts = {"orientation_failed": n_lim - n_ori, "clearance_failed": n_ori - n_both,
              "ahead_of_rotors": int(rows_ahead.size),
              "tip_x_max_m": float(along.max()),
              "best_cos_ahead": float(cos[rows_ahead].max()) if rows_ahead.size
              else -math.inf}
    return counts, np.flatnonzero(both), rows_ahead


def run_block(spec: SweepSpec, start: int, count: int, thresholds: tuple[float, ...],
              face_threshold: float) -> BlockResult:
    """Samples ``start .. start + count - 1`` reduced to a :class:`BlockResult`;
    ``thresholds`` per :data:`CRITERIA` (and ``face_threshold``) are the keys (sign ·
    value) rows must beat to be returned as candidates (+inf: no bound). The tool tips go
    into this thread's copies of the voxel and pixel grids (:attr:`SweepSpec.filled`)."""
    buf = _buffers(spec)
    Q = joint_sample_block(spec.lower, spec.upper, spec.seed, spec.sampler, start, count,
                           out=buf.Q[:count])
    out = {k: v[..., :count] for k, v in buf.out.items()}
    spec.engine.compute_into(Q, out, spec.jacobian, True, spec.scalars, buf.scratch)
    P, C, cos, along = out["p"], out["C"], out["cos"], out["along"]
    # no per-block temporaries of block size: a thread's freed large arrays go back to the
    # system and come back as page faults (measured: ~1 s of system time per 10^8 samples)
    w = manipulability(out["J"].transpose(2, 0, 1)) if spec.jacobian \
        else np.abs(out["det"], out=out["det"])
    full = count // SUM_BLOCK * SUM_BLOCK
    sums = list(w[:full].reshape(-1, SUM_BLOCK).sum(axis=1)) if full else []
    if full < count:
        sums.append(float(w[full:].sum()))
    counts, cand, rows = _counts(spec, Q, cos, along)
    res = BlockResult(start, count, float(w.min()), [float(x) for x in sums], counts,
                      cand + start, Q[cand], P[:, cand].T, C[:, cand].T)
    room = min(count, spec.kept_Q.shape[0] - start) if spec.kept_Q is not None else 0
    if room > 0:
        res.kept = room
        spec.kept_Q[start:start + room] = Q[:room]
        spec.kept_P[start:start + room] = P[:, :room].T
        spec.kept_com[start:start + room] = C[:, :room].T
    dx, dy = buf.tmp[0][:count], buf.tmp[1][:count]
    np.subtract(C[0], spec.c0_xy[0], out=dx)
    np.subtract(C[1], spec.c0_xy[1], out=dy)
    np.multiply(dx, dx, out=dx)
    np.multiply(dy, dy, out=dy)
    s2 = np.add(dx, dy, out=dx)
    values = {"d2": out["d2"], "s2": s2, "cx": C[0], "cy": C[1], "cz": C[2]}
    picked = set()
    for crit, thr in zip(CRITERIA, thresholds, strict=True):
        v = values[crit.name]
        idx = select(v, crit.sign, spec.starts, thr)
        res.best.append((crit.sign * v[idx], idx + start))
        picked.update(idx.tolist())
    for i in sorted(picked):
        res.rows[i + start] = (Q[i].copy(), P[:, i].copy(), C[:, i].copy())
    if spec.face_starts:
        idx = rows[select(cos[rows], -1.0, spec.face_starts, face_threshold)] \
            if rows.size else rows
        res.face = (-cos[idx], idx + start, Q[idx].copy())
    if buf.voxels is not None:
        buf.voxels.add(P.T)
    if buf.pixels is not None:
        buf.pixels.add(np.stack([P[0], P[2]], axis=1))
    return res
