"""One classical Runge–Kutta (RK4) step, shared by every full-system model.

The state is a tuple of components (floats for one run, arrays of shape (N,) for a
batch, or one flat array for the 3-D model); ``f`` maps a state to its time derivative
with the same structure. Fourth order in the step ``h`` (s) for smooth right-hand sides;
the inputs (thrusts) are held over the step (zero-order hold), as the controller does.
"""

from __future__ import annotations

from collections.abc import Callable


def rk4_step(f: Callable, y: tuple, h: float, k1: tuple | None = None) -> tuple:
    """y(t + h) from y(t) by RK4; ``k1`` = f(y) when the caller has it already."""
    if k1 is None:
        k1 = f(y)
    hh = 0.5 * h
    k2 = f(tuple(a + hh * b for a, b in zip(y, k1, strict=True)))
    k3 = f(tuple(a + hh * b for a, b in zip(y, k2, strict=True)))
    k4 = f(tuple(a + h * b for a, b in zip(y, k3, strict=True)))
    h6 = h / 6.0
    return tuple(a + h6 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
                 for a, b1, b2, b3, b4 in zip(y, k1, k2, k3, k4, strict=True))


def rk4_step_array(f: Callable, y, h: float, k1=None):
    """:func:`rk4_step` for a state held in one flat numpy array (the 3-D model): the same
    stages and weights, on the array directly (a test holds the two equal)."""
    if k1 is None:
        k1 = f(y)
    hh = 0.5 * h
    k2 = f(y + hh * k1)
    k3 = f(y + hh * k2)
    k4 = f(y + h * k3)
    return y + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
