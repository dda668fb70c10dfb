"""tight_png: the figure drawn once and cropped to what it draws, with matplotlib's padding;
savefig(bbox_inches="tight") when something reaches the canvas' edge."""

import io

import matplotlib
import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image

from amdesign.figfiles import PNG_OPTIONS, tight_png


def _tight(fig, dpi=None) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, dpi=dpi, bbox_inches="tight", **PNG_OPTIONS)
    return buf.getvalue()


def _figure(kind: str, dpi: float = 100.0) -> Figure:
    """A figure of the report's kinds: panels sharing x with legends placed 'best', a twin
    axis, a colour bar with an equal aspect, a 3-D view, a constrained layout."""
    fig = Figure(figsize=(6.0, 4.0), dpi=dpi,
                 layout="constrained" if kind == "constrained" else None)
    FigureCanvasAgg(fig)
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 3.0, 600)
    if kind == "3d":
        ax = fig.add_subplot(projection="3d")
        ax.scatter(*rng.normal(size=(3, 200)), s=2)
        ax.set_title("a 3-D view")
        return fig
    if kind == "colourbar":
        ax = fig.add_subplot()
        sc = ax.scatter(rng.uniform(size=300), rng.uniform(size=300), c=rng.uniform(size=300))
        fig.colorbar(sc, ax=ax, label="torque [N·m]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend([sc], ["points"], loc="upper center", bbox_to_anchor=(0.5, -0.13))
        return fig
    axes = fig.subplots(3, 1, sharex=True)
    for k, ax in enumerate(axes):
        ax.plot(t, np.sin((k + 1) * t), label=f"sin {k + 1}t")
        ax.plot(t, np.cos(t) * 1e3 ** k, "--", label="cos t")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    twin = axes[0].twinx()
    twin.plot(t, t ** 2, color="0.5")
    twin.set_ylabel("t² [s²]")
    axes[0].set_title("panels — a title wide enough to reach the figure's edge, and past it")
    axes[-1].set_xlabel("t [s]")
    return fig


def _pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGBA"))


def _plain(fig, dpi=None) -> np.ndarray:
    """The whole canvas as savefig writes it without a box (the pixels a crop cuts from)."""
    buf = io.BytesIO()
    fig.savefig(buf, dpi=dpi, **PNG_OPTIONS)
    return _pixels(buf.getvalue())


def _cropped_kind(kind: str) -> Figure:
    """The figures the crop saves; "margin key": a key anchored below its axes, in the
    bottom margin the figure keeps for it (the torque maps' layout)."""
    if kind != "margin key":
        return _figure(kind)
    fig = _figure("panels")
    fig.subplots_adjust(bottom=0.25)
    fig.axes[-1].legend(["key"], loc="lower center", bbox_to_anchor=(0.5, 0.01),
                        bbox_transform=fig.transFigure)
    return fig


@pytest.mark.parametrize("kind, dpi", [("panels", None), ("panels", 120), ("3d", 120),
                                       ("constrained", 120), ("margin key", 120)])
def test_tight_png_is_the_figure_cut_to_its_drawing_with_the_padding(kind, dpi):
    png = tight_png(_cropped_kind(kind), dpi)
    got, whole = _pixels(png), _plain(_cropped_kind(kind), dpi)
    pad = round(matplotlib.rcParams["savefig.pad_inches"] * (dpi or 100.0))
    white = np.array([255, 255, 255, 255], dtype=np.uint8)
    ink = np.any(whole != white, axis=2)
    rows, cols = np.flatnonzero(ink.any(axis=1)), np.flatnonzero(ink.any(axis=0))
    drawing = whole[rows[0]:rows[-1] + 1, cols[0]:cols[-1] + 1]
    # exactly the drawn pixels of the plain savefig, with `pad` pixels of face around them
    assert got.shape == (drawing.shape[0] + 2 * pad, drawing.shape[1] + 2 * pad, 4)
    assert np.array_equal(got[pad:-pad, pad:-pad], drawing)
    border = np.ones(got.shape[:2], bool)
    border[pad:-pad, pad:-pad] = False
    assert np.all(got[border] == white)
    # about matplotlib's tight box, which counts the artists' boxes, not their ink: a
    # stroke reaches half its width past its box (at most 2 px a side at these widths)
    tight = _pixels(_tight(_cropped_kind(kind), dpi))
    assert got.shape[0] <= tight.shape[0] + 4 and got.shape[1] <= tight.shape[1] + 4


def _far_legend(kind: str):
    fig = _figure("panels")
    if kind == "panels":  # wholly past the right edge: no drawn pixel reaches the edge
        fig.axes[-1].legend(["far"], loc="center left", bbox_to_anchor=(1.15, 0.5))
    elif kind == "text":
        fig.text(1.02, 0.5, "past the edge")
    return fig


@pytest.mark.parametrize("kind, dpi", [("panels", 120), ("colourbar", None), ("text", 120)])
def test_a_drawing_past_the_canvas_is_saved_with_the_tight_box(kind, dpi):
    # "colourbar" has its legend below the axes, past the canvas; a crop would cut it
    figure = (lambda: _figure(kind)) if kind == "colourbar" else (lambda: _far_legend(kind))
    assert tight_png(figure(), dpi) == _tight(figure(), dpi)


def test_tight_png_keeps_the_figure_dpi():
    fig = _figure("panels", dpi=100.0)
    tight_png(fig, 120)
    assert fig.dpi == 100.0
