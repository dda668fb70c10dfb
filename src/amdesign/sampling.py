"""Seeded joint-space samples within the joint limits: uniform or scrambled Sobol.

Same (limits, n, seed, method) -> the same array, bit for bit; any block of its rows can
be drawn on its own (:func:`joint_sample_block`), so a sweep draws them in any thread.
"""

from __future__ import annotations

import os
import warnings

import numpy as np

from amdesign.errors import AmdesignError, InvalidValue

SAMPLERS = ("uniform", "sobol")
SOBOL_MAX = 2**30
"""Most points scipy's Sobol sequence gives (its 30-bit direction numbers)."""


def check_seed(seed: int, name: str = "seed") -> int:
    """A seed is a whole number >= 0 (numpy's generators take no negative seed)."""
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise InvalidValue(name, seed, "must be a whole number >= 0")
    return int(seed)


def joint_sample_block(
    lower, upper, seed: int, method: str, start: int, count: int,
    out: np.ndarray | None = None,
) -> np.ndarray:
    """Rows ``start .. start + count - 1`` of :func:`joint_samples` (same seed and method,
    any ``n`` beyond them), bit for bit, drawn without the rows before: the uniform
    generator (PCG64, one 64-bit draw per value) is advanced past them, the Sobol sequence
    fast-forwarded. So blocks can be drawn in any order, in any thread. ``out`` (count,
    nq) receives them when given. Radians or metres per joint."""
    lower = np.asarray(lower, dtype=float).reshape(-1)
    upper = np.asarray(upper, dtype=float).reshape(-1)
    check_sample_count(max(1, start + count), method)
    nq = lower.size
    if out is None:
        out = np.empty((count, nq))
    if method == "uniform":
        bits = np.random.PCG64(check_seed(seed))
        bits.advance(int(start) * nq)
        np.random.Generator(bits).random(out=out)
    else:
        from scipy.stats import qmc

        sobol = qmc.Sobol(d=nq, scramble=True, seed=check_seed(seed))
        if start:
            sobol.fast_forward(int(start))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "balance properties" warning
            out[...] = sobol.random(count)
    width = upper - lower
    for k in range(nq):  # lower + u (upper - lower) in place, a column at a time: the same
        col = out[:, k]  # two roundings, without broadcasting over rows of nq values
        col *= width[k]
        col += lower[k]
    return out


def block_within_limits(lower, upper) -> bool:
    """Whether every sample :func:`joint_sample_block` can draw lies in ``[lower, upper]``
    to 1e-12 (rad or m). A draw is ``lower + u (upper - lower)`` with u in [0, 1), and
    rounding is monotone, so the largest sample is the one at the largest u below 1 (the
    smallest is ``lower`` itself); one evaluation decides for every block."""
    lower = np.asarray(lower, dtype=float).reshape(-1)
    upper = np.asarray(upper, dtype=float).reshape(-1)
    width = upper - lower
    if not (np.all(np.isfinite(width)) and np.all(width >= 0.0)):
        return False
    top = lower + np.nextafter(1.0, 0.0) * width
    return bool(np.all(top <= upper + 1e-12))


def check_sample_count(n, method: str) -> None:
    """``n`` samples of ``method`` can be drawn: a positive whole number, a known sampler,
    at most :data:`SOBOL_MAX` for Sobol (InvalidValue / AmdesignError otherwise)."""
    if isinstance(n, bool) or int(n) != n or n < 1:
        raise AmdesignError(f"samples = {n}: must be a positive whole number")
    if method not in SAMPLERS:
        raise AmdesignError(f"sampler = '{method}': allowed are {', '.join(SAMPLERS)}")
    if method == "sobol" and n > SOBOL_MAX:
        raise InvalidValue("samples", n, f"the Sobol sequence has at most 2^30 = {SOBOL_MAX} "
                           "points; use fewer samples or the uniform sampler")


def memory_limit_bytes() -> tuple[int, str]:
    """Most memory one array computation may plan for, bytes: half of this machine's
    physical memory (``AMDESIGN_MEMORY_LIMIT_GB`` sets another limit, in GiB), and
    where the limit comes from."""
    env = os.environ.get("AMDESIGN_MEMORY_LIMIT_GB")
    if env:
        try:
            gib = float(env)
        except ValueError:
            raise AmdesignError(f"AMDESIGN_MEMORY_LIMIT_GB = '{env}': expected a number of "
                                "GiB, e.g. 4") from None
        if gib > 0:
            return int(gib * 2**30), "AMDESIGN_MEMORY_LIMIT_GB"
    try:
        physical = int(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        physical = 16 * 2**30  # not reported by this system: assume a 16 GiB machine
    return physical // 2, "half of this machine's memory"


def _gib(n: float) -> str:
    return f"{n / 2**30:.3g} GiB" if n >= 2**28 else f"{n / 2**20:.3g} MiB"


def check_memory(count: int, bytes_each: float, quantity: str) -> None:
    """Refuse, before anything is allocated, a computation of ``count`` items of about
    ``bytes_each`` bytes each when it needs more than :func:`memory_limit_bytes`.

    Raises :class:`InvalidValue` naming the quantity (``samples``, which the CLI shows as
    its flag), the estimate and the limit.
    """
    need = float(count) * float(bytes_each)
    limit, source = memory_limit_bytes()
    if need > limit:
        largest = int(limit // max(bytes_each, 1.0))
        raise InvalidValue(quantity, count, f"needs about {_gib(need)} of memory, more than "
                           f"the limit {_gib(limit)} ({source}); use at most {largest}")


def batch_bytes_per_sample(nq: int) -> int:
    """Memory a swept configuration takes in the batched kinematics, bytes: q (nq), the
    Jacobian (6 nq), tool position, rotation and CoM (15), 8-byte floats. (Measured with
    tracemalloc on the default RRR design: ~240 B per sample for 288 estimated.)"""
    return 8 * (7 * int(nq) + 15)


def joint_samples(
    lower, upper, n: int, seed: int = 0, method: str = "uniform",
    bytes_per_sample: int | None = None,
) -> np.ndarray:
    """``n`` configurations (n, nq) in the box ``[lower, upper]`` (rad or m per joint).

    ``method`` is ``"uniform"`` (numpy PCG64 seeded by ``seed``) or ``"sobol"``
    (scipy's scrambled Sobol sequence, scrambling seeded by ``seed``).
    ``bytes_per_sample`` is what the caller keeps per sample (default: the batched
    kinematics, :func:`batch_bytes_per_sample`); too many samples are refused first
    (:func:`check_memory`). A caller that streams chunks asks for one chunk at a time.
    """
    lower = np.asarray(lower, dtype=float).reshape(-1)
    upper = np.asarray(upper, dtype=float).reshape(-1)
    check_sample_count(n, method)
    n = int(n)
    per = batch_bytes_per_sample(lower.size) if bytes_per_sample is None else bytes_per_sample
    check_memory(n, per, "samples")
    if method == "uniform":
        u = np.random.default_rng(check_seed(seed)).random((n, lower.size))
    else:
        from scipy.stats import qmc

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "balance properties" warning for n != 2^m
            u = qmc.Sobol(d=lower.size, scramble=True, seed=check_seed(seed)).random(n)
    return lower + u * (upper - lower)
