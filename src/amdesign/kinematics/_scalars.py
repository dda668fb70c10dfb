"""Scalar outputs of the batched engine's plans: numbers per configuration computed inside
the plan (so no rotation or Jacobian array is written for them), as linear combinations
and products of the chain's symbolic entries (:mod:`._expr`). Private: the engine's
:class:`Scalar` is the public face.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from amdesign.kinematics._expr import _c, _Graph, _Lin, _lin_add, _Vec

SCALAR_KINDS = ("dot_R", "dot_p", "dist2", "det_J")


@dataclass(frozen=True)
class Scalar:
    """A number per configuration computed inside the plan, so that no (N,3,3) rotation or
    (N,3) difference is written for it (``u``, ``v`` body-frame or ee-frame vectors):

    - ``"dot_R"``: uᵀ R_ee v, e.g. the cosine between the tool axis v (ee frame) and the
      wall normal u (body frame);
    - ``"dot_p"``: u · p_ee, m: the tool tip's extent along u;
    - ``"dist2"``: |p_ee − u|², m²: the squared distance from the point u;
    - ``"det_J"``: det J of the 3×3 translational Jacobian (3 joints; ``u``, ``v``
      unused), m³/rad³: its absolute value is the Yoshikawa manipulability.
    """

    name: str
    kind: str
    u: tuple[float, float, float]
    v: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if self.kind not in SCALAR_KINDS:
            raise ValueError(f"scalar kind '{self.kind}': allowed are {SCALAR_KINDS}")


def _det3(g: _Graph, cols: list[_Vec]) -> _Lin:
    """det of the 3×3 matrix with columns ``cols``, by cofactors of the first column (zero
    and constant entries fold: a term with a zero factor costs nothing)."""
    a, b, c = cols
    minor = [_lin_add(g.mul(b[1], c[2]), g.mul(b[2], c[1]), -1.0),
             _lin_add(g.mul(b[0], c[2]), g.mul(b[2], c[0]), -1.0),
             _lin_add(g.mul(b[0], c[1]), g.mul(b[1], c[0]), -1.0)]
    det = _lin_add(g.mul(a[0], minor[0]), g.mul(a[1], minor[1]), -1.0)
    return _lin_add(det, g.mul(a[2], minor[2]))


def scalar_outputs(g: _Graph, p_ee: _Vec, R_ee: list, J_cols: list[_Vec],
                   scalars: tuple[Scalar, ...]) -> list[tuple[str, tuple, _Lin]]:
    """The :class:`Scalar` outputs (name, (), entry) of a plan: ``p_ee``, ``R_ee`` and the
    translational Jacobian's columns ``J_cols`` as symbolic entries."""
    outputs = []
    for sc in scalars:
        u, v = np.asarray(sc.u, dtype=float), np.asarray(sc.v, dtype=float)
        if sc.kind == "det_J":
            if len(J_cols) != 3:
                raise ValueError(f"scalar 'det_J' needs 3 joints, the chain has {len(J_cols)}")
            outputs.append((sc.name, (), _det3(g, J_cols)))
            continue
        acc = _c(0.0)
        for i in range(3):
            if sc.kind == "dot_R":
                for j in range(3):
                    if u[i] * v[j] != 0.0:
                        acc = _lin_add(acc, R_ee[i][j], float(u[i] * v[j]))
            elif sc.kind == "dot_p":
                if u[i] != 0.0:
                    acc = _lin_add(acc, p_ee[i], float(u[i]))
            else:
                d = _lin_add(p_ee[i], _c(float(u[i])), -1.0)
                acc = _lin_add(acc, g.mul(d, d))
        outputs.append((sc.name, (), acc))
    return outputs
