"""Run-time constants of the batched engine's plans.

A chain's joint placements, body masses and CoM levers enter a plan only as constants:
the coefficients of its scalings and the values of its constant outputs. Written as
:class:`Sym` — a parameter, or an arithmetic expression of parameters, kept with its
value for the chain it was built from — they let one compiled plan serve every chain of
the same *structure* (joint axes and placement rotations, and which lengths, masses and
levers are zero), so an optimiser's candidates, which differ only in their lengths and
masses, compile once per run instead of once per candidate.

A symbol is never taken for 0 or ±1 (only exact floats are), and its value decides
nothing in a plan (no factor is chosen by its size), so a plan built on symbols is right
for any values and the same whichever chain of the structure it was built from: every
chain gets the same bits wherever it runs. :meth:`Table.evaluator` evaluates the symbols
a plan uses from a chain's parameters. Private to
:mod:`amdesign.kinematics`.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable, Sequence

_OPS = {"add": operator.add, "sub": operator.sub, "mul": operator.mul,
        "div": operator.truediv}


class Sym:
    """A run-time constant: a parameter (``op`` ``"p"``) or ``op`` of two operands (Sym
    or float); ``v`` its value for the chain the table was built from (for tests and
    messages: no decision reads it). Arithmetic with floats and other symbols of the same
    table gives symbols, interned (the same operation on the same operands is the same
    object; sums and products in either order); numpy defers to these operators.
    Equality and hashing are by identity, so a symbol never equals a number
    (``s != 0.0``, ``s != 1.0``)."""

    __slots__ = ("table", "index", "op", "args", "v")
    __array_ufunc__ = None  # numpy scalars defer to the reflected operators below

    def __init__(self, table: Table, index: int, op: str, args: tuple, v: float) -> None:
        self.table, self.index, self.op, self.args, self.v = table, index, op, args, v

    def __add__(self, o):
        return self.table.apply("add", self, o)

    def __radd__(self, o):
        return self.table.apply("add", o, self)

    def __sub__(self, o):
        return self.table.apply("sub", self, o)

    def __rsub__(self, o):
        return self.table.apply("sub", o, self)

    def __mul__(self, o):
        return self.table.apply("mul", self, o)

    def __rmul__(self, o):
        return self.table.apply("mul", o, self)

    def __truediv__(self, o):
        return self.table.apply("div", self, o)

    def __rtruediv__(self, o):
        return self.table.apply("div", o, self)

    def __neg__(self):
        return self.table.apply("mul", -1.0, self)

    def __float__(self) -> float:
        raise TypeError("a run-time constant has no value at compile time")

    def __repr__(self) -> str:
        return f"Sym#{self.index}({self.op}, v={self.v!r})"


def value(x) -> float:
    """The compile-time value of a float or a :class:`Sym`."""
    return x.v if isinstance(x, Sym) else float(x)


def exact(x) -> float | Sym:
    """``x`` as a Python float, or the symbol itself."""
    return x if isinstance(x, Sym) else float(x)


def _scaled(s: Sym) -> tuple[float, Sym]:
    """``s`` as k·S with k a float (1 unless ``s`` is a float times a symbol)."""
    if s.op == "mul" and not isinstance(s.args[0], Sym):
        return s.args[0], s.args[1]
    if s.op == "mul" and not isinstance(s.args[1], Sym):
        return s.args[1], s.args[0]
    return 1.0, s


def _value_of(op: str, a: float, b: float) -> float:
    """``a op b`` of two values; a division by a zero value is inf or NaN (a symbol that
    is zero here need not be elsewhere; the binding refuses non-finite constants)."""
    if op == "div" and b == 0.0:
        return math.nan if a == 0.0 or math.isnan(a) else math.copysign(math.inf, a)
    return _OPS[op](a, b)


class Table:
    """The symbols of one structure's plans, in creation order (operands first)."""

    def __init__(self) -> None:
        self.syms: list[Sym] = []
        self._interned: dict[tuple, Sym] = {}
        self.n_params = 0

    def param(self, v: float) -> Sym:
        """A new parameter, number ``n_params`` of the parameter vector, valued ``v``."""
        s = Sym(self, len(self.syms), "p", (self.n_params,), float(v))
        self.n_params += 1
        self.syms.append(s)
        return s

    def apply(self, op: str, a: float | Sym, b: float | Sym) -> float | Sym:
        """``a op b`` with the simplifications that hold for every finite value (x + 0,
        x · 1, x · 0, x / 1, and x / x and k·S ± k'·S, (k·S)/(k'·S) with a float k, k',
        the ones that divide for a non-zero S, which a divisor here is); a float when
        both operands are floats."""
        a_sym, b_sym = isinstance(a, Sym), isinstance(b, Sym)
        if not (a_sym or b_sym):
            return _OPS[op](float(a), float(b))
        if op == "add" and (not a_sym and a == 0.0 or not b_sym and b == 0.0):
            return b if not a_sym else a
        if op == "sub" and not b_sym and b == 0.0:
            return a
        if op in ("add", "sub") and a_sym and b_sym:
            (ka, A), (kb, B) = _scaled(a), _scaled(b)
            if A is B:  # k·A ± k'·A = (k ± k')·A: what cancels is an exact zero, as in floats
                k = ka + kb if op == "add" else ka - kb
                return self.apply("mul", k, A)
        if op == "mul":
            for x, y in ((a, b), (b, a)):
                if not isinstance(x, Sym) and x == 1.0:
                    return y
                if not isinstance(x, Sym) and x == 0.0:
                    return 0.0
                if not isinstance(x, Sym):  # k · (k'·S) = (k k')·S: one float per symbol
                    k, base = _scaled(y)
                    if base is not y:
                        return self.apply("mul", float(x) * k, base)
        if op == "div" and (not b_sym and b == 1.0 or a is b):
            return 1.0 if a is b else a
        if op == "div" and a_sym and b_sym:
            (ka, A), (kb, B) = _scaled(a), _scaled(b)
            if A is B:  # (k·S) / (k'·S) = k / k': a ratio of ±1 stays visible
                return ka / kb
        if op in ("add", "mul") and (not a_sym or b_sym and b.index < a.index):
            a, b, a_sym, b_sym = b, a, b_sym, a_sym  # one order (IEEE + and · commute)
        key = (op, a.index, b.index if b_sym else ("f", float(b))) if a_sym else \
            (op, ("f", float(a)), b.index)
        found = self._interned.get(key)
        if found is None:
            args = (a if a_sym else float(a), b if b_sym else float(b))
            found = Sym(self, len(self.syms), op, args, _value_of(op, value(a), value(b)))
            self.syms.append(found)
            self._interned[key] = found
        return found

    def evaluator(self, wanted: list[Sym]) -> Callable[[Sequence[float]], tuple | None]:
        """A function of the parameter vector (sequence of floats) that returns the values
        of ``wanted``, in order, or None when one divides by zero: the expressions they
        need, evaluated in creation order (the build's float operations, in its order; a
        plan needs a few dozen, a few microseconds)."""
        need: set[int] = set()
        stack = [s.index for s in wanted]
        while stack:
            k = stack.pop()
            if k in need:
                continue
            need.add(k)
            s = self.syms[k]
            if s.op != "p":
                stack += [x.index for x in s.args if isinstance(x, Sym)]
        # each step: (index, parameter number) or (index, op, a, a is a symbol, b, b is one)
        steps = []
        for k in sorted(need):
            s = self.syms[k]
            if s.op == "p":
                steps.append((k, s.args[0]))
            else:
                a, b = s.args
                steps.append((k, _OPS[s.op], a.index if isinstance(a, Sym) else a,
                              isinstance(a, Sym), b.index if isinstance(b, Sym) else b,
                              isinstance(b, Sym)))
        out = [s.index for s in wanted]

        def evaluate(params: Sequence[float]) -> tuple[float, ...] | None:
            v: dict[int, float] = {}
            try:
                for st in steps:
                    if len(st) == 2:
                        v[st[0]] = float(params[st[1]])
                    else:
                        k, f, a, a_sym, b, b_sym = st
                        v[k] = f(v[a] if a_sym else a, v[b] if b_sym else b)
            except ZeroDivisionError:
                return None
            return tuple(v[k] for k in out)

        return evaluate
