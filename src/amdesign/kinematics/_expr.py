"""The symbolic layer of the batched engine: a serial chain as linear combinations.

Entries are :class:`_Lin` — ``const + Σ coef·node`` over the nodes of a :class:`_Graph`
(products, cos/sin of joint angles, sums that had to be materialised). :class:`_Chain`
writes FK, joint axes and lever arms of a chain of :class:`_Joint` this way; the plan
compiler (:mod:`._plan`) turns the graph into array operations. Private to
:mod:`amdesign.kinematics`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from amdesign.kinematics._params import Sym, exact

_ZERO = 1e-15
"""Constants below this (absolute) are exact zeros of the chain's geometry."""
_SAME_AXIS = 1e-12
"""Axis mismatch below which consecutive revolute joints share an axis (angles add)."""



# --- symbolic layer: linear combinations of graph nodes ------------------------------------


class _Lin:
    """``const + Σ coef · node``: an entry of a vector or matrix, lazily evaluated."""

    __slots__ = ("const", "terms")

    def __init__(self, const: float = 0.0, terms: dict[int, float] | None = None) -> None:
        self.const = exact(const)
        # coefficients are floats or run-time constants (Sym): only exact zeros are dropped
        self.terms = {n: k for n, k in terms.items() if k != 0.0} if terms else {}

    def key(self) -> tuple:
        return (self.const, tuple(sorted(self.terms.items())))

    def is_const(self) -> bool:
        return not self.terms

    def single(self) -> tuple[int, float] | None:
        """(node, coef) when the entry is one scaled node without constant."""
        if self.const == 0.0 and len(self.terms) == 1:
            return next(iter(self.terms.items()))
        return None


def _lin(const: float, terms: dict[int, float]) -> _Lin:
    """A :class:`_Lin` of a float and coefficients with no zeros, taken as they are (the
    constructor's copy and check cost most of the symbolic build)."""
    out = object.__new__(_Lin)
    out.const, out.terms = const, terms
    return out


def _lin_add(a: _Lin, b: _Lin, kb: float = 1.0) -> _Lin:
    terms = dict(a.terms)
    for n, k in b.terms.items():
        v = terms.get(n, 0.0) + kb * k
        if v != 0.0:
            terms[n] = v
        else:
            terms.pop(n, None)
    return _lin(exact(a.const + kb * b.const), terms)


def _pieces(a: _Lin) -> int:
    """Rows (and a constant) an entry adds up: what folding it into one row costs."""
    return len(a.terms) + (a.const != 0.0)


def _unit(r) -> bool:
    """Whether a ratio of coefficients is ±1 (never for a run-time constant)."""
    return not isinstance(r, Sym) and abs(abs(r) - 1.0) < 1e-15


def _fold_cost(items: list[tuple[int, float]], const: float, k0: float) -> int:
    """Array operations :meth:`_Graph.materialize` spends on Σ (c/k0)·n + const/k0: the
    first row costs nothing if its ratio is 1, else a scaling; each other row an addition,
    and a scaling too unless its ratio is ±1."""
    ratios = [c / k0 for _, c in items]
    ones = [i for i, r in enumerate(ratios) if not isinstance(r, Sym) and r == 1.0]
    if ones:
        first, cost = ones[0], 0
    else:  # the smallest number (else the first run-time constant) starts with a scaling
        first = min(range(len(ratios)), key=lambda i: (isinstance(ratios[i], Sym),
                                                       0.0 if isinstance(ratios[i], Sym)
                                                       else ratios[i]))
        cost = 1
    cost += sum(1 if _unit(r) else 2 for i, r in enumerate(ratios) if i != first)
    return cost + (const != 0.0)


def _lin_scale(a: _Lin, k: float) -> _Lin:
    if k == 0.0:
        return _Lin()
    terms = {n: c * k for n, c in a.terms.items()}
    if 0.0 in terms.values():  # a product that underflowed
        terms = {n: c for n, c in terms.items() if c != 0.0}
    return _lin(exact(a.const * k), terms)


class _Graph:
    """Nodes are elementwise operations on (chunk,) rows, numbered in evaluation order."""

    def __init__(self, nq: int) -> None:
        self.ops: list[tuple] = []
        self._memo: dict[tuple, int] = {}
        self._mat_memo: dict[tuple, tuple[int, float]] = {}
        self._cs_memo: dict[int, tuple[_Lin, _Lin]] = {}
        self.q = [self.node("q", k) for k in range(nq)]

    def node(self, kind: str, *args) -> int:
        key = (kind, *args)
        if kind in ("mul", "add"):  # commutative
            key = (kind, *sorted(args))
        found = self._memo.get(key)
        if found is not None:
            return found
        self.ops.append(key)
        self._memo[key] = len(self.ops) - 1
        return len(self.ops) - 1

    def materialize(self, a: _Lin, unit: bool = False) -> tuple[int, float]:
        """A node and a factor with ``factor · node == a`` (factor 1 when ``unit``)."""
        if a.is_const():
            raise ValueError("a constant has no node")
        single = a.single()
        if single is not None and (not unit or single[1] == 1.0):
            return single
        key = (a.key(), unit)
        if key in self._mat_memo:
            return self._mat_memo[key]
        if (a.key(), True) in self._mat_memo:  # the value itself is already a row
            return self._mat_memo[(a.key(), True)]
        items = sorted(a.terms.items())
        # factor out a large coefficient that leaves the most ±1 ratios (rows stay of the
        # entry's scale, so no tiny coefficient multiplies a huge row). A run-time
        # constant's size is not known here, and the plan must not depend on which chain
        # of its structure it is compiled from (every chain then gets the same bits,
        # whichever compiled it): numbers are ranked by size, run-time constants only by
        # the structure
        numbers = [c for _, c in items if not isinstance(c, Sym)]
        big = max((abs(c) for c in numbers), default=0.0)

        def rank(k: float) -> tuple[int, float]:
            return (sum(_unit(c / k) for _, c in items), abs(k))

        k0 = max((c for c in numbers if abs(c) >= 1e-3 * big), key=rank, default=None)
        if k0 is None:  # run-time constants only: the one with the most ±1 ratios, the first
            # of those by node (by the structure alone, never by a value)
            k0 = max((c for _, c in items), key=lambda k: sum(_unit(c / k) for _, c in items))
        if unit:
            if k0 != 1.0 and _fold_cost(items, a.const, k0) + 1 < _fold_cost(items, a.const, 1.0):
                node, k = self.materialize(a)  # k·(Σ (c/k) n) costs one scaling less here
                cur = self.node("muls", node, k)
                self._mat_memo[key] = (cur, 1.0)
                return cur, 1.0
            k0 = 1.0
        items.sort(key=lambda item: (item[1] / k0 != 1.0, item[0]))  # start without a scaling
        cur: int | None = None
        for n, c in items:
            r = c / k0
            exact_r = not isinstance(r, Sym)
            if cur is None:
                cur = n if exact_r and r == 1.0 else self.node("muls", n, r)
            elif exact_r and abs(r - 1.0) < 1e-15:
                cur = self.node("add", cur, n)
            elif exact_r and abs(r + 1.0) < 1e-15:
                cur = self.node("sub", cur, n)
            else:
                cur = self.node("add", cur, self.node("muls", n, r))
        if a.const != 0.0:
            cur = self.node("adds", cur, a.const / k0)
        self._mat_memo[key] = (cur, k0)
        return cur, k0

    def mul(self, a: _Lin, b: _Lin) -> _Lin:
        if a.is_const():
            return _lin_scale(b, a.const)
        if b.is_const():
            return _lin_scale(a, b.const)
        na, ka = self.materialize(a)
        nb, kb = self.materialize(b)
        return _Lin(0.0, {self.node("mul", na, nb): ka * kb})

    def cos_sin(self, theta: int) -> tuple[_Lin, _Lin]:
        """cos θ and sin θ of the node θ from t = tan(θ/2) and e = 2/(1 + t²) = 1 + cos θ:
        cos θ = e − 1, sin θ = t·e (one tangent, one division)."""
        if theta not in self._cs_memo:
            t = self.node("tanhalf", theta)
            e = self.node("rdivs", 2.0, self.node("adds", self.node("mul", t, t), 1.0))
            c = self.node("adds", e, -1.0)
            s = self.node("mul", t, e)
            self._cs_memo[theta] = (_Lin(0.0, {c: 1.0}), _Lin(0.0, {s: 1.0}))
        return self._cs_memo[theta]


_Vec = list  # of 3 _Lin
_Mat = list  # 3 rows of 3 _Lin


def _c(x: float) -> _Lin:
    """A geometry constant; below 1e-15 it is an exact zero of the chain (rounding noise).
    A run-time constant (:class:`~amdesign.kinematics._params.Sym`) is taken as it is."""
    if isinstance(x, Sym):
        return _lin(x, {})
    x = float(x)
    return _lin(0.0 if abs(x) < _ZERO else x, {})


def _cvec(v) -> _Vec:
    return [_c(x) for x in v]


def _cmat(M) -> _Mat:
    return [[_c(M[i, j]) for j in range(3)] for i in range(3)]


def _vadd(a: _Vec, b: _Vec, kb: float = 1.0) -> _Vec:
    return [_lin_add(x, y, kb) for x, y in zip(a, b, strict=True)]


def _is_zero(a: _Lin) -> bool:
    return not a.terms and a.const == 0.0


def _matvec(g: _Graph, A: _Mat, v: _Vec) -> _Vec:
    zero = [_is_zero(x) for x in v]
    out = []
    for i in range(3):
        acc = None
        for k in range(3):  # a product with an exact zero adds nothing (and makes no node)
            if zero[k] or _is_zero(A[i][k]):
                continue
            t = g.mul(A[i][k], v[k])
            acc = t if acc is None else _lin_add(acc, t)
        out.append(_Lin() if acc is None else acc)
    return out


def _matmul(g: _Graph, A: _Mat, B: _Mat) -> _Mat:
    cols = [_matvec(g, A, [B[k][j] for k in range(3)]) for j in range(3)]
    return [[cols[j][i] for j in range(3)] for i in range(3)]


def _skew(a: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def _rot(c: _Lin, s: _Lin, axis: np.ndarray) -> _Mat:
    """Rot(axis, θ) = a aᵀ + cos θ (I − a aᵀ) + sin θ [a]× with c, s the cos and sin rows."""
    A1 = np.outer(axis, axis)
    A2, K = (np.eye(3) - A1).tolist(), _skew(axis).tolist()

    def entry(i: int, j: int) -> _Lin:
        e = _c(A1[i, j])
        for row, k in ((c, _c(A2[i][j]).const), (s, _c(K[i][j]).const)):
            if k != 0.0:  # a zero coefficient adds nothing
                e = _lin_add(e, _lin_scale(row, k))
        return e

    return [[entry(i, j) for j in range(3)] for i in range(3)]


@dataclass(frozen=True)
class _Joint:
    parent: int  # index into the engine's joint list, -1 for the base
    R_place: np.ndarray  # (3,3) placement rotation in the parent joint frame
    p_place: np.ndarray | list  # (3,) placement translation, m (or floats and Syms)
    axis: np.ndarray  # (3,) unit axis in the joint frame
    revolute: bool
    col: int  # configuration index
    mass: float | Sym  # body mass carried by this joint, kg
    lever: np.ndarray | list  # body CoM in the joint frame, m (or floats and Syms)


class _Chain:
    """Symbolic kinematics of the chain: per joint, R_k = B_k · Rot(axis_k, θ_k), p_k."""

    def __init__(self, g: _Graph, joints: list[_Joint]) -> None:
        self.g = g
        self.joints = joints
        self.B: list[_Mat] = []
        self.theta: list[int | None] = []
        self.p: list[_Vec] = []
        self.step: list[_Vec] = []  # p_k − p_parent as computed (unfolded), m
        self._R: dict[int, _Mat] = {}
        eye = _cmat(np.eye(3))
        for jt in joints:
            par = jt.parent
            parent_R = eye if par < 0 else self.R(par)
            p_par = _cvec(np.zeros(3)) if par < 0 else self.p[par]
            step = self.apply(par, _cvec(jt.p_place))
            shared = (
                jt.revolute and par >= 0 and joints[par].revolute
                and np.linalg.norm(jt.R_place @ jt.axis - joints[par].axis) < _SAME_AXIS
            )
            if shared:  # B_par Rot(a, θ_par) P Rot(a', q) = (B_par P) Rot(a', θ_par + q)
                B = _matmul(g, self.B[par], _cmat(jt.R_place))
                theta: int | None = g.node("add", self.theta[par], g.q[jt.col])
            else:
                B = _matmul(g, parent_R, _cmat(jt.R_place))
                theta = g.q[jt.col] if jt.revolute else None
            if not jt.revolute:
                axis_w = _matvec(g, B, _cvec(jt.axis))
                q = _Lin(0.0, {g.q[jt.col]: 1.0})
                step = _vadd(step, [g.mul(a, q) for a in axis_w])
            self.B.append(B)
            self.theta.append(theta)
            self.step.append(step)
            self.p.append(self._settle(_vadd(p_par, step)))

    def _settle(self, v: _Vec, unit: bool = True) -> _Vec:
        """Fold multi-term entries into one row so sums do not grow along the chain
        (``unit``: the row holds the value itself, so outputs and products need no scaling)."""
        out = []
        for x in v:
            if len(x.terms) > 1:
                n, k = self.g.materialize(_Lin(0.0, x.terms), unit=unit)
                x = _Lin(x.const, {n: k})
            out.append(x)
        return out

    def rot_local(self, k: int) -> _Mat | None:
        if self.theta[k] is None:
            return None
        c, s = self.g.cos_sin(self.theta[k])  # type: ignore[arg-type]
        return _rot(c, s, self.joints[k].axis)

    def R(self, k: int) -> _Mat:
        """Rotation of joint k's frame in the body frame (entries folded into single rows)."""
        if k not in self._R:
            rot = self.rot_local(k)
            M = self.B[k] if rot is None else _matmul(self.g, self.B[k], rot)
            self._R[k] = [self._settle(row) for row in M]
        return self._R[k]

    def apply(self, k: int, v: _Vec) -> _Vec:
        """R_k · v (k = -1: the identity), as B_k · (Rot_k · v)."""
        if k < 0:
            return v
        rot = self.rot_local(k)
        if rot is not None:
            v = _matvec(self.g, rot, v)
        return _matvec(self.g, self.B[k], v)

    def axis_world(self, k: int) -> _Vec:
        """Joint k's axis in the body frame: R_k a = B_k a (a rotation keeps its own axis)."""
        return _matvec(self.g, self.B[k], _cvec(self.joints[k].axis))
