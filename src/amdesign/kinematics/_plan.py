"""The plan compiler behind :class:`~amdesign.kinematics.batch.BatchKinematics`.

The nodes of a :class:`~amdesign.kinematics._expr._Graph` that the outputs need become a
flat :class:`_Plan` of in-place elementwise numpy calls with preassigned buffer slots,
run chunk by chunk (:func:`_run`). How the plan stays short is described in
:mod:`amdesign.kinematics.batch`. Private: the engine is the public face.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from amdesign.kinematics._expr import _Graph, _Lin
from amdesign.kinematics._params import Sym

# --- plan: nodes -> a flat list of ufunc calls with buffer slots ----------------------------


@dataclass(frozen=True)
class _Plan:
    """Straight-line program: ``steps`` of (opcode, out slot, in slots / scalars)."""

    steps: tuple
    n_scratch: int
    outputs: tuple  # (output name, index tuple, slot) for bound rows
    fills: tuple  # (output name, index tuple, value) for constant entries
    copies: tuple  # (output name, index tuple, slot) rows that are copied out
    symbols: tuple = ()  # the run-time constants among the steps' scalars and the fills


def _compile(g: _Graph, outputs: list[tuple[str, tuple, _Lin]], nq: int) -> _Plan:
    """Bind outputs, drop dead nodes, assign scratch buffers by liveness."""
    bound: dict[int, tuple[str, tuple]] = {}
    fills, copies = [], []
    for name, idx, lin in outputs:
        if lin.is_const():
            fills.append((name, idx, lin.const))
            continue
        n, _ = g.materialize(lin, unit=True)
        if g.ops[n][0] != "q" and n not in bound:
            bound[n] = (name, idx)
        else:
            copies.append((name, idx, n))
    needed = set(bound) | {n for _, _, n in copies}
    for n in range(len(g.ops) - 1, -1, -1):
        if n in needed:
            needed.update(_node_args(g.ops[n]))
    order = [n for n in range(len(g.ops)) if n in needed]
    last_use: dict[int, int] = {}
    for pos, n in enumerate(order):
        for a in _node_args(g.ops[n]):
            last_use[a] = pos
    for _, _, n in copies:
        last_use[n] = len(order)
    # slots: 0..nq-1 inputs, then outputs (one per bound node), then scratch
    out_slot = {n: nq + i for i, n in enumerate(bound)}
    base = nq + len(bound)
    free: list[int] = []
    n_scratch = 0
    slot: dict[int, int] = {}
    steps = []
    for pos, n in enumerate(order):
        op = g.ops[n]
        if op[0] == "q":
            slot[n] = op[1]
            continue
        args = _node_args(op)
        for a in set(args):  # operands that die here may hold the result (elementwise)
            if last_use.get(a) == pos and a in slot and slot[a] >= base:
                free.append(slot[a])
        if n in out_slot:
            s = out_slot[n]
        elif free:
            s = free.pop()
        else:
            s = base + n_scratch
            n_scratch += 1
        slot[n] = s
        steps.append(_step(op, s, slot))
    found: dict[int, Sym] = {}
    for x in [v for st in steps for v in st[2:]] + [v for _, _, v in fills]:
        if isinstance(x, Sym):
            found.setdefault(x.index, x)
    return _Plan(
        steps=tuple(steps),
        n_scratch=n_scratch,
        outputs=tuple((name, idx, out_slot[n]) for n, (name, idx) in bound.items()),
        fills=tuple(fills),
        copies=tuple((name, idx, slot[n]) for name, idx, n in copies),
        symbols=tuple(found.values()),
    )


def bind(plan: _Plan, values: tuple[float, ...] | None) -> _Plan | None:
    """``plan`` with its run-time constants (:attr:`_Plan.symbols`) replaced by
    ``values`` (in that order), or None when a value is missing or not finite (a chain
    whose numbers the plan's structure does not carry: compile it anew)."""
    if not plan.symbols:
        return plan
    if values is None or not all(math.isfinite(v) for v in values):
        return None
    by = {s.index: v for s, v in zip(plan.symbols, values, strict=True)}

    def sub(x):
        return by[x.index] if isinstance(x, Sym) else x

    steps = tuple(st[:2] + tuple(sub(x) for x in st[2:]) for st in plan.steps)
    fills = tuple((name, idx, sub(v)) for name, idx, v in plan.fills)
    return _Plan(steps, plan.n_scratch, plan.outputs, fills, plan.copies)


def _node_args(op: tuple) -> list[int]:
    kind = op[0]
    if kind == "q":
        return []
    if kind in ("mul", "add", "sub", "div"):
        return [op[1], op[2]]
    if kind in ("muls", "adds", "tanhalf"):
        return [op[1]]
    if kind in ("rsubs", "rdivs"):
        return [op[2]]
    raise ValueError(kind)


def _step(op: tuple, s: int, slot: dict[int, int]) -> tuple:
    kind = op[0]
    if kind in ("mul", "add", "sub", "div"):
        return (kind, s, slot[op[1]], slot[op[2]])
    if kind in ("muls", "adds"):
        return (kind, s, slot[op[1]], op[2])
    if kind in ("rsubs", "rdivs"):
        return (kind, s, op[1], slot[op[2]])
    return (kind, s, slot[op[1]])


def _run(plan: _Plan, rows: list[np.ndarray], views: dict[str, np.ndarray],
         scratch: list[np.ndarray] | None = None) -> None:
    """Execute ``plan`` on the joint-value rows (nq of shape (m,)) writing into ``views``;
    ``scratch`` (at least ``plan.n_scratch`` arrays of at least m floats) is reused."""
    m = rows[0].shape[0]
    regs: list[np.ndarray] = list(rows)
    regs += [views[name][idx] for name, idx, _ in plan.outputs]
    if scratch is None:
        regs += [np.empty(m) for _ in range(plan.n_scratch)]
    else:
        regs += [s[:m] for s in scratch[:plan.n_scratch]]
    mul, add, sub, div, tan = np.multiply, np.add, np.subtract, np.divide, np.tan
    for step in plan.steps:
        kind, s = step[0], step[1]
        o = regs[s]
        if kind == "mul":
            mul(regs[step[2]], regs[step[3]], out=o)
        elif kind == "add":
            add(regs[step[2]], regs[step[3]], out=o)
        elif kind == "muls":
            mul(regs[step[2]], step[3], out=o)
        elif kind == "sub":
            sub(regs[step[2]], regs[step[3]], out=o)
        elif kind == "adds":
            add(regs[step[2]], step[3], out=o)
        elif kind == "div":
            div(regs[step[2]], regs[step[3]], out=o)
        elif kind == "rsubs":
            sub(step[2], regs[step[3]], out=o)
        elif kind == "rdivs":
            div(step[2], regs[step[3]], out=o)
        else:  # tanhalf
            mul(regs[step[2]], 0.5, out=o)
            tan(o, out=o)
    for name, idx, value in plan.fills:
        views[name][idx].fill(value)
    for name, idx, s in plan.copies:
        np.copyto(views[name][idx], regs[s])
