"""Projected Newton minimisation of a smooth function within box bounds.

The workspace refines its sampled extrema (reach, CoG shift and CoM bounds, the tool
tip's extent along the wall normal) from the best samples: a few joints, a start that is
already close to the optimum, an analytic gradient (Pinocchio's Jacobians). For that,
Bertsekas' projected Newton method (SIAM J. Control Optim. 20(2), 1982) converges in a
handful of steps: the bounds a start sits on with the gradient pushing outward are held
fixed, the free joints take a Newton step (Hessian by forward differences of the
analytic gradient; eigenvalues replaced by their magnitude, so the step always descends),
and the step is projected back into the box and shortened until the value decreases
(Armijo). It converges to the optimum to the last bits of the gradient — as SLSQP does
(``ftol`` 1e-16) with the same starts — and does not import ``scipy.optimize``, which
costs ~0.3 s of a workspace run (the whole sweep of 10⁶ samples costs less). Long
chains keep scipy's L-BFGS-B (:func:`lbfgsb_in_box`, imported on use).

Units are those of the objective and its variables (here m, m² and rad).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable

import numpy as np

FunGrad = Callable[[np.ndarray], tuple[float, np.ndarray]]
"""An objective: x -> (value, gradient (n,))."""

MAX_ITER = 100
"""Newton steps at most (from a sampled start: 3-8)."""
FD_STEP = 1e-7
"""Relative step of the finite-difference Hessian (of the analytic gradient)."""
EIG_FLOOR = 1e-6
"""Smallest eigenvalue magnitude kept, relative to the largest: along a flat direction
(a base yaw the objective does not depend on) the rounding noise of the gradient must not
become a step, so the variable stays where the start put it (as SLSQP leaves it)."""
HESSIAN_NOISE = 1e-7
"""Hessian entries below this, relative to the largest, are taken as zero (noise)."""
ARMIJO = 1e-4
"""Sufficient-decrease constant of the line search."""
HALVINGS = 40
"""Most step halvings in one line search."""
G_TOL = 1e-14
"""Free gradient (largest entry) below which the start is optimal, relative to
1 + |value| (the objective's units per variable unit): the rounding noise of an
analytic gradient is ~1e-17, so a flat direction's noise is never taken for a slope."""
X_TOL = 1e-13
"""A step below this (absolute, in the variables' units, rad or m) ends the search."""


def _eval(fun_grad: FunGrad, x: np.ndarray) -> tuple[float, np.ndarray]:
    """(value, gradient shaped as x): a one-joint chain's Jacobian may come as a 0-d row."""
    f, g = fun_grad(x)
    return float(f), np.asarray(g, dtype=float).reshape(x.shape)


def _binding(x: np.ndarray, g: np.ndarray, lower: np.ndarray, upper: np.ndarray
             ) -> np.ndarray:
    """The variables held at a bound: on it, with the gradient pointing out of the box."""
    return ((x <= lower) & (g > 0.0)) | ((x >= upper) & (g < 0.0))


def _hessian(fun_grad: FunGrad, x: np.ndarray, g: np.ndarray, free: np.ndarray,
             lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """The free variables' Hessian block by forward differences of the gradient, each
    step taken into the box, symmetrised."""
    idx = np.flatnonzero(free)
    H = np.empty((idx.size, idx.size))
    for c, j in enumerate(idx):
        h = FD_STEP * max(1.0, abs(float(x[j])))
        if x[j] + h > upper[j] and x[j] - h >= lower[j]:
            h = -h
        xh = x.copy()
        xh[j] += h
        H[:, c] = (_eval(fun_grad, xh)[1][idx] - g[idx]) / h
    H = 0.5 * (H + H.T)
    # entries at the differences' noise level (~1e-10 of the gradient's scale) are zeros:
    # left in, they tilt a flat direction's eigenvector towards a sloped one, and the
    # floored eigenvalue would turn that slope into a step along the flat direction
    H[np.abs(H) <= HESSIAN_NOISE * float(np.max(np.abs(H), initial=0.0))] = 0.0
    return H


def _direction(H: np.ndarray, g_free: np.ndarray) -> np.ndarray:
    """The modified Newton step −|H|⁻¹ g (|H|: eigenvalues by magnitude, floored)."""
    lam, V = np.linalg.eigh(H)
    top = float(np.max(np.abs(lam))) if lam.size else 0.0
    if not (top > 0.0 and math.isfinite(top)):
        return -g_free  # no curvature: steepest descent (the line search scales it)
    lam = np.maximum(np.abs(lam), EIG_FLOOR * top)
    return -(V @ ((V.T @ g_free) / lam))


def _line_search(fun_grad: FunGrad, x: np.ndarray, f: float, g: np.ndarray, d: np.ndarray,
                 lower: np.ndarray, upper: np.ndarray) -> tuple | None:
    """(x, value, gradient, step size) of the first projected step ``x + alpha d``,
    alpha = 1, 1/2, ..., that decreases the value enough (Armijo); None if none does."""
    alpha = 1.0
    for _ in range(HALVINGS):
        xn = np.clip(x + alpha * d, lower, upper)
        dx = xn - x
        size = float(np.max(np.abs(dx)))
        if size == 0.0:
            return None
        fn, gn = _eval(fun_grad, xn)
        if math.isfinite(fn) and fn <= f + ARMIJO * min(0.0, float(g @ dx)):
            return xn, fn, gn, size
        if size <= X_TOL:
            return None  # converged to rounding: a shorter step cannot do better
        alpha *= 0.5
    return None


def minimize_in_box(fun_grad: FunGrad, x0, lower, upper, max_iter: int = MAX_ITER
                    ) -> tuple[float, np.ndarray]:
    """Minimise ``fun_grad`` (value, gradient) within ``lower <= x <= upper`` from
    ``x0`` (clipped into the box): (value, x) at the local minimum reached. Never returns
    a point worse than the (clipped) start."""
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    x = np.clip(np.asarray(x0, dtype=float), lower, upper)
    f, g = _eval(fun_grad, x)
    for _ in range(max_iter):
        if not (math.isfinite(f) and np.all(np.isfinite(g))):
            break  # no slope to follow (e.g. a CoM of massless links): the start stands
        free = ~_binding(x, g, lower, upper)
        if not free.any() or float(np.max(np.abs(g[free]))) <= G_TOL * (1.0 + abs(f)):
            break
        H = _hessian(fun_grad, x, g, free, lower, upper)
        if not np.all(np.isfinite(H)):
            break
        newton = _direction(H, g[free])
        step = None
        for d_free in (newton, -g[free]):  # steepest descent if the projected step fails
            d = np.zeros_like(x)
            d[free] = d_free
            step = _line_search(fun_grad, x, f, g, d, lower, upper)
            if step is not None:
                break
        if step is None:
            break
        x, f, g, size = step
        if size <= X_TOL:
            break
    return f, x


@functools.cache
def _threadpools():
    """The native thread pools, found once (scanning the loaded libraries costs ~4 ms;
    the refinements ask thirty times per analysis). threadpoolctl is imported here: only
    long chains need it."""
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()


def lbfgsb_in_box(fun_grad: FunGrad, q0: np.ndarray, bounds: list) -> np.ndarray:
    """scipy's L-BFGS-B from ``q0`` within ``bounds`` [(lo, hi), ...]: the minimiser (long
    chains, where a dense Hessian costs n gradients)."""
    from scipy.optimize import minimize  # ~0.3 s to import: only long chains need it

    # one BLAS thread: the optimiser's small dense algebra only waits on a second thread
    # (3x slower on a 50-joint chain on two shared cores), and the result is the same
    with _threadpools().limit(limits=1, user_api="blas"):
        return minimize(fun_grad, q0, jac=True, method="L-BFGS-B", bounds=bounds,
                        options={"maxiter": 200, "ftol": 1e-15, "gtol": 1e-12}).x
