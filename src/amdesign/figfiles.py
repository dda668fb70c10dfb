"""How every figure file is written: the options of matplotlib's ``savefig`` for a PNG, and
a PNG cropped to what the figure draws.

zlib level 3 instead of PIL's default 6: over the default report's 16 PNGs, 7-10 % less
CPU for the figures (0.5-0.8 s) for files 7 % larger (measured, Agg at 120 dpi).

:func:`tight_png` is ``savefig(bbox_inches="tight")`` without its first pass: for "tight",
matplotlib draws the whole figure once with drawing disabled (every tick, text layout and
legend placement of a real draw, no pixels), then measures the figure's tight box (which
lays the same artists out again), then draws it. A figure with no layout engine and no
3-D axes needs nothing from that first pass to be measured, so its box is measured
directly, at the saving dpi, and given to ``savefig`` as an explicit box: the same box, so
the same PNG bytes (checked on the 13 PNGs of the default report that take this
path), for one draw fewer.
A figure with a layout engine (laid out during that pass) or 3-D axes (projected during
it) is saved the usual way.
"""

from __future__ import annotations

import io

PNG_OPTIONS: dict = {"format": "png", "pil_kwargs": {"compress_level": 3}}
"""Keyword arguments of ``Figure.savefig`` for a PNG (with a ``dpi`` and a target)."""


def tight_png(fig, dpi: float | None = None) -> bytes:
    """PNG bytes of ``fig`` at ``dpi`` (None: the figure's own), cropped to what it draws
    with matplotlib's padding (``savefig.pad_inches``): the bytes of
    ``fig.savefig(..., bbox_inches="tight")`` (module docstring)."""
    import matplotlib  # lazy: only figures need it (start-up time)

    buf = io.BytesIO()
    if fig.get_layout_engine() is not None or any(ax.name == "3d" for ax in fig.axes):
        fig.savefig(buf, dpi=dpi, bbox_inches="tight", **PNG_OPTIONS)
        return buf.getvalue()
    saving_dpi = fig.dpi if dpi is None else float(dpi)
    own_dpi = fig.dpi
    fig.dpi = saving_dpi  # what savefig sets while it saves: the box measured as it draws
    try:
        box = fig.get_tightbbox(fig.canvas.get_renderer())
    finally:
        fig.dpi = own_dpi
    pad = matplotlib.rcParams["savefig.pad_inches"]
    fig.savefig(buf, dpi=saving_dpi, bbox_inches=box.padded(pad, pad), **PNG_OPTIONS)
    return buf.getvalue()
