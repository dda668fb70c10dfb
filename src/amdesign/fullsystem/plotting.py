"""What the full-system figures share: figures on matplotlib's Agg canvas, PNG bytes of a
figure, a title that fits its axes, and the CSV text of a time series (the data behind a
figure)."""

from __future__ import annotations

import io
import re

import numpy as np

from amdesign.figfiles import PNG_OPTIONS, tight_png

CAUSE_COLOURS = {
    "": "#7fc97f", "thrust_above_limit": "#e41a1c", "thrust_below_zero": "#377eb8",
    "contact_lost": "#984ea3", "spring_bottomed": "#ff7f00", "rate_limit": "#a65628",
    "servo_torque": "#f781bf", "collision": "#000000", "altitude_loss": "#999999",
    "altitude_error": "#bdbdbd", "slip": "#ffff33", "wall_unreachable": "#4d4d4d",
    "force_below_preload": "#66c2a5", "no_touch": "#8dd3c7", "force_not_reached": "#80b1d3",
    "diverged": "#6a3d9a", "not_resolved": "#fb9a99",
}
"""One colour per cause code ('' feasible, green), the same in every map."""


class _Figures:
    """What the figures use of pyplot (``subplots``, ``close``, ``cm``), without pyplot's
    figure manager: each figure on its own Agg canvas, dropped with its last reference.
    pyplot's ``close`` runs a garbage collection per figure, and its import costs start-up
    time."""

    @staticmethod
    def subplots(nrows: int = 1, ncols: int = 1, *, figsize=None, layout=None, dpi=None,
                 **kwargs):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        fig = Figure(figsize=figsize, layout=layout, dpi=dpi)
        FigureCanvasAgg(fig)
        return fig, fig.subplots(nrows, ncols, **kwargs)

    @staticmethod
    def close(fig) -> None:
        """Nothing to release: the figure belongs to no manager."""

    @property
    def cm(self):
        import matplotlib.cm

        return matplotlib.cm


def pyplot() -> _Figures:
    """The figure factory of the full-system figures (see :class:`_Figures`; matplotlib
    imported on first use: start-up time)."""
    return _Figures()


def png(fig) -> bytes:
    """The figure as PNG bytes (120 dpi), cropped to what it draws
    (:func:`amdesign.figfiles.tight_png`; measured on the report's figures 7-15 % less CPU
    than the constrained layout, which lays the axes out twice per render). A figure with a
    layout engine keeps it."""
    if fig.get_layout_engine() is not None:
        buf = io.BytesIO()
        fig.savefig(buf, dpi=120, **PNG_OPTIONS)
        return buf.getvalue()
    return tight_png(fig, 120)


def fit_title(ax, text: str, fontsize: float = 9) -> None:
    """Set ``text`` as the title of ``ax``, broken after ", " and " —" into as many lines
    as it takes for each to be no wider than the axes (measured with the figure's renderer
    at the axes' size before layout, which the constrained layout only widens)."""
    renderer = ax.figure.canvas.get_renderer()
    width = ax.get_window_extent(renderer).width
    tokens = re.split(r"(?<=,) |(?<= —) ", text)
    title = ax.set_title(text, fontsize=fontsize)
    lines = [tokens[0]]
    for token in tokens[1:]:
        title.set_text(f"{lines[-1]} {token}")
        if title.get_window_extent(renderer).width > width:
            lines.append(token)
        else:
            lines[-1] = f"{lines[-1]} {token}"
    title.set_text("\n".join(lines))


def series_csv(series: dict, keys: list[str] | None = None) -> str:
    """Time series (dict of equal-length 1-D arrays) as CSV text, ``t`` first."""
    keys = keys or (["t"] + [k for k in series if k != "t"])
    data = np.column_stack([np.asarray(series[k], dtype=float) for k in keys])
    lines = [",".join(keys)]
    lines += [",".join(f"{v:.9g}" for v in row) for row in data]
    return "\n".join(lines) + "\n"
