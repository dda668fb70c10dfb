"""Plans shared by the chains of one structure.

Two chains have the same *structure* when they differ only in their numbers that enter
a plan as constants: joint placement translations, body masses, CoM levers, the
end-effector frame's translation (with the same zero entries). Everything else — joint
types, axes and columns, placement rotations, the end-effector frame's rotation, the
gravity — is the same to the bit. The plans of a structure are compiled once, from
symbols (:mod:`._params`; no decision reads their values, so the plan is the same
whichever chain compiled it), and each chain binds them to its own numbers: an
optimiser's candidates, whose lengths and masses differ, compile once per run. A chain
whose numbers a structure's plan cannot take (a run-time constant that is not finite
for it, as a division by zero) compiles its own. Private to :mod:`amdesign.kinematics`.
"""

from __future__ import annotations

import os
import threading
from dataclasses import dataclass, field, replace

import numpy as np

from amdesign.kinematics._expr import _ZERO, _Joint
from amdesign.kinematics._params import Table
from amdesign.kinematics._plan import _Plan, bind

MAX_STRUCTURES = 32
"""Structures kept (a run has one or a few; the cache is emptied beyond this)."""

MAX_PLANS = 64
"""Plans kept per structure (requests with other scalar constants add plans: past this,
the structure starts anew)."""

MAX_SHARED_JOINTS = 12
"""Longest chain whose plans are shared: the symbolic build costs a few times the plain
one (0.55 s against 0.13 s at 50 joints), which only a run of many candidates of one
structure wins back, and those are short arms."""


@dataclass
class Numbers:
    """A chain's numbers as its plans see them: joints (placement translation, mass and
    lever as floats or symbols; exact zeros below 1e-15), the end-effector frame's
    translation, the root body's first mass moment (kg·m) and the total mass (kg)."""

    joints: list[_Joint]
    ee_p: list
    root_mc: list
    total_mass: object


def chain_numbers(engine, make) -> Numbers:
    """``engine``'s :class:`Numbers`, each number that may vary passed through ``make``
    (float -> float or symbol), always in the same order: per joint the placement
    translation's non-zero entries, the mass if any, the lever's non-zero entries; then
    the end-effector translation's, the root mass if any and its first moment's."""

    def vec(v) -> list:  # (NaN is not a zero: it stays, as the plain plan keeps it)
        return [0.0 if abs(x) < _ZERO else make(float(x)) for x in v]

    joints = [replace(jt, p_place=vec(jt.p_place),
                      mass=make(jt.mass) if jt.mass != 0.0 else 0.0, lever=vec(jt.lever))
              for jt in engine._joints]
    ee_p = vec(engine._ee_p)
    root_mass = make(engine._root_mass) if engine._root_mass != 0.0 else 0.0
    root_mc = vec(engine._root_mc)
    return Numbers(joints, ee_p, root_mc, root_mass + sum(jt.mass for jt in joints))


def structure_key(engine) -> tuple:
    """What two chains must share, to the bit, for one plan to serve both."""

    def pattern(v) -> tuple:
        return tuple(not abs(x) < _ZERO for x in v)

    joints = tuple((jt.parent, jt.revolute, jt.col, np.asarray(jt.R_place).tobytes(),
                    np.asarray(jt.axis).tobytes(), pattern(jt.p_place), jt.mass != 0.0,
                    pattern(jt.lever)) for jt in engine._joints)
    return (engine.nq, joints, engine._ee_joint, np.asarray(engine._ee_R).tobytes(),
            pattern(engine._ee_p), engine._root_mass != 0.0, pattern(engine._root_mc),
            np.asarray(engine._gravity).tobytes())


@dataclass
class Structure:
    """One structure's symbols, symbolic numbers, symbolic chain (built on first use) and
    compiled plans with the evaluators of their constants, by request."""

    table: Table
    numbers: Numbers
    base: tuple | None = None
    plans: dict = field(default_factory=dict)


_STRUCTURES: dict[tuple, Structure] = {}
LOCK = threading.RLock()
"""Held while a structure's shared graph grows (plans compile on first use, possibly in
the engine's worker threads). A forked child gets a new one (:func:`_after_fork`), so it
is read here at call time, never imported."""


def _after_fork() -> None:
    """In a forked child: a new lock (another thread of the parent may have held the old
    one at the fork, and that thread does not exist here) and no structures (that thread
    may have left one half built)."""
    global LOCK
    LOCK = threading.RLock()
    _STRUCTURES.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_after_fork)


def structure_of(engine) -> Structure:
    """The :class:`Structure` of ``engine``'s chain (made from it when new or full; call
    with :data:`LOCK` held)."""
    key = structure_key(engine)
    st = _STRUCTURES.get(key)
    if st is None or len(st.plans) >= MAX_PLANS:
        table = Table()
        st = Structure(table, chain_numbers(engine, table.param))
        if len(_STRUCTURES) >= MAX_STRUCTURES:
            _STRUCTURES.clear()
        _STRUCTURES[key] = st
    return st


def parameter_values(engine) -> list[float]:
    """``engine``'s numbers in the order of :func:`chain_numbers` (the parameter vector
    of its structure's plans)."""
    values: list[float] = []

    def collect(v: float) -> float:
        values.append(v)
        return v

    chain_numbers(engine, collect)
    return values


def shared_plan(engine, key: tuple, request: tuple) -> _Plan | None:
    """The plan of ``request`` (``engine._build_plan``'s arguments; ``key`` its cache key)
    compiled once for ``engine``'s structure and bound to ``engine``'s numbers, or None:
    a chain over :data:`MAX_SHARED_JOINTS` joints, or numbers the shared plan cannot take
    (the caller then compiles the chain's own)."""
    if engine.nq > MAX_SHARED_JOINTS:
        return None
    with LOCK:
        st = structure_of(engine)
        if key not in st.plans:
            if st.base is None:
                st.base = engine._chain(st.numbers)
            plan = engine._build_plan(*request, nums=st.numbers, base=st.base)
            st.plans[key] = (plan, st.table.evaluator(list(plan.symbols)))
        shared, evaluate = st.plans[key]
    if engine._values is None:
        engine._values = parameter_values(engine)
    return bind(shared, evaluate(engine._values) if shared.symbols else ())
