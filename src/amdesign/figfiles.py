"""How every figure file is written: the options of matplotlib's ``savefig`` for a PNG, and
a PNG cropped to what the figure draws.

zlib level 3 instead of PIL's default 6: over the default report's 16 PNGs, 7-10 % less
CPU for the figures (0.5-0.8 s) for files 7 % larger (measured, Agg at 120 dpi).

:func:`tight_png` draws the figure once, at the saving dpi on its own canvas, and crops the
pixels to what is drawn (every pixel that is not the figure's face colour) with
matplotlib's padding (``savefig.pad_inches``) of face colour around it. That is what
``savefig(bbox_inches="tight")`` shows, without its extra passes: for "tight" matplotlib
draws the whole figure once with drawing disabled (every tick, text layout and legend
placement of a real draw, no pixels), then measures the figure's tight box (which lays the
same artists out again), then draws it; measured on four kinds of figure (panels with
legends, a colour bar, 3-D axes, a constrained layout), the crop takes 17-31 % less CPU.
The crop is of what is drawn, not of the artists' boxes, so it can be a few pixels off
the tight box (a text's box is wider than its ink; a stroke reaches past its box).

When something drawn reaches the canvas' edge (a legend or a title placed past the
figure, which a crop cannot bring back), or the face is not opaque (nothing tells the
background from a drawing), the figure is saved with ``bbox_inches="tight"`` instead, its
box measured directly when the figure has no layout engine and no 3-D axes (what the
first pass would give it: the same box, so the same bytes, one draw fewer); a legend
anchored outside its axes that reaches past the canvas, measured before the draw, sends
the figure that way at once.
"""

from __future__ import annotations

import io

import numpy as np

PNG_OPTIONS: dict = {"format": "png", "pil_kwargs": {"compress_level": 3}}
"""Keyword arguments of ``Figure.savefig`` for a PNG (with a ``dpi`` and a target)."""


def tight_png(fig, dpi: float | None = None) -> bytes:
    """PNG bytes of ``fig`` at ``dpi`` (None: the figure's own), cropped to what it draws
    with matplotlib's padding (``savefig.pad_inches``) around it (module docstring)."""
    import matplotlib  # lazy: only figures need it (start-up time)
    import matplotlib.image

    saving_dpi = fig.dpi if dpi is None else float(dpi)
    cropped = _ink_crop(fig, saving_dpi)
    buf = io.BytesIO()
    if cropped is not None:
        matplotlib.image.imsave(buf, cropped, format="png", dpi=saving_dpi,
                                pil_kwargs=dict(PNG_OPTIONS["pil_kwargs"]))
        return buf.getvalue()
    if fig.get_layout_engine() is not None or any(ax.name == "3d" for ax in fig.axes):
        fig.savefig(buf, dpi=saving_dpi, bbox_inches="tight", **PNG_OPTIONS)
        return buf.getvalue()
    # no layout engine, no 3-D axes: nothing of the tight box's first pass is needed to
    # measure it, so it is measured directly at the saving dpi (as savefig sets it): the
    # bytes of savefig(bbox_inches="tight") for one pass fewer
    own_dpi = fig.dpi
    fig.dpi = saving_dpi
    try:
        box = fig.get_tightbbox(fig.canvas.get_renderer())
    finally:
        fig.dpi = own_dpi
    pad = matplotlib.rcParams["savefig.pad_inches"]
    fig.savefig(buf, dpi=saving_dpi, bbox_inches=box.padded(pad, pad), **PNG_OPTIONS)
    return buf.getvalue()


def _anchored_outside(fig) -> bool:
    """Whether a legend anchored outside its axes (``bbox_to_anchor`` past the axes' box,
    into the margin) reaches past the canvas at the figure's dpi: its box measured before
    any draw (the axes' aspect applied first), so that the crop's draw is not spent on a
    figure that would be saved with the tight box anyway."""
    width, height = fig.bbox.width, fig.bbox.height
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is None or not legend.get_visible():
            continue
        ax.apply_aspect()
        anchor, box = legend.get_bbox_to_anchor(), ax.bbox
        if (anchor.x0 >= box.x0 - 0.5 and anchor.y0 >= box.y0 - 0.5
                and anchor.x1 <= box.x1 + 0.5 and anchor.y1 <= box.y1 + 0.5):
            continue  # placed within its axes
        if _past(legend.get_window_extent(renderer), width, height):
            return True
    return False


def _past(box, width: float, height: float) -> bool:
    """Whether display box ``box`` reaches past a ``width`` × ``height`` px canvas."""
    return box.x0 < 0.0 or box.y0 < 0.0 or box.x1 > width or box.y1 > height


def _ink_crop(fig, dpi: float) -> np.ndarray | None:
    """The figure drawn at ``dpi`` (RGBA, rows × columns × 4) cropped to its drawn pixels
    and padded with its face colour; None when a drawn pixel touches the canvas' edge, the
    face is not opaque, the canvas cannot give its pixels, or ``savefig`` would not use the
    figure's own face and edge colours, or something placed freely (a legend, a text, a
    title, an axis label, an inset) lies past the canvas (:func:`_placed_inside`)."""
    import matplotlib  # lazy: only figures need it (start-up time)
    import matplotlib.colors

    face = matplotlib.colors.to_rgba(fig.get_facecolor())
    if (face[3] < 1.0 or matplotlib.rcParams["savefig.transparent"]
            or matplotlib.rcParams["savefig.facecolor"] != "auto"
            or matplotlib.rcParams["savefig.edgecolor"] != "auto"
            or not hasattr(fig.canvas, "buffer_rgba")):
        return None
    own_dpi = fig.dpi
    fig.dpi = dpi  # what savefig sets while it saves
    try:
        if _anchored_outside(fig):
            return None
        fig.canvas.draw()
        rgba = np.array(fig.canvas.buffer_rgba())
        if not _placed_inside(fig, rgba.shape[1], rgba.shape[0]):
            return None
    finally:
        fig.dpi = own_dpi
    background = np.round(np.asarray(face) * 255.0).astype(np.uint8)
    if not np.array_equal(rgba[0, 0], background):
        return None
    # a pixel's four bytes read as one 32-bit word: one comparison per pixel, not four and
    # a reduction (~0.1 ms against ~11 ms for a 840 × 600 canvas)
    ink = rgba.view(np.uint32)[..., 0] != background.view(np.uint32)[0]
    rows, cols = np.flatnonzero(ink.any(axis=1)), np.flatnonzero(ink.any(axis=0))
    h, w = ink.shape
    if not rows.size or rows[0] == 0 or cols[0] == 0 or rows[-1] == h - 1 \
            or cols[-1] == w - 1:
        return None
    pad = int(round(matplotlib.rcParams["savefig.pad_inches"] * dpi))
    crop = rgba[rows[0]:rows[-1] + 1, cols[0]:cols[-1] + 1]
    out = np.empty((crop.shape[0] + 2 * pad, crop.shape[1] + 2 * pad, 4), dtype=np.uint8)
    out[:] = background
    out[pad:pad + crop.shape[0], pad:pad + crop.shape[1]] = crop
    return out


def _placed_inside(fig, width: float, height: float) -> bool:
    """Whether every artist the user places freely lies within the canvas (``width`` ×
    ``height`` px, after a draw): the figure's legends and texts (its title), and of each
    axes its box, legend, texts, titles, axis labels and insets. Such an artist can lie
    wholly past the canvas, which no drawn pixel at the edge would show; what is drawn
    next to the axes (ticks, tick labels) reaches past the canvas only across its edge."""
    renderer = fig.canvas.get_renderer()
    from matplotlib.axes import Axes  # lazy: with the figure (start-up time)
    from matplotlib.legend import Legend
    from matplotlib.offsetbox import AnnotationBbox, OffsetBox
    from matplotlib.text import Text

    free = (Axes, Legend, Text, OffsetBox, AnnotationBbox)
    placed = [*fig.legends, *fig.texts]
    for ax in fig.axes:
        placed += [ax, *(c for c in ax.get_children() if isinstance(c, free)),
                   *(getattr(ax, f"{k}axis").label for k in "xyz" if hasattr(ax, f"{k}axis"))]
    for artist in placed:
        if artist is None or not artist.get_visible():
            continue
        if hasattr(artist, "get_text") and not artist.get_text():
            continue
        if _past(artist.get_window_extent(renderer), width, height):
            return False
    return True
