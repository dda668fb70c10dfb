"""tight_png: the bytes of savefig(bbox_inches="tight"), measured without its first pass."""

import io

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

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


@pytest.mark.parametrize("kind", ["panels", "colourbar", "3d", "constrained"])
@pytest.mark.parametrize("dpi", [None, 120])
def test_tight_png_is_the_tight_savefig(kind, dpi):
    assert tight_png(_figure(kind), dpi) == _tight(_figure(kind), dpi)


def test_tight_png_keeps_the_figure_dpi():
    fig = _figure("panels", dpi=100.0)
    tight_png(fig, 120)
    assert fig.dpi == 100.0
