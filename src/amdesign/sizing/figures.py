"""Figures for servo sizing: a torque map per joint over a configuration set (PNG).

Each map places every configuration at its tool-tip position in the arm's vertical plane
(horizontal distance from the first joint's axis, m; height above the body frame, m) and
colours it by the total torque (|g + F_n Jᵀn| + F_f‖(I − nnᵀ)J‖, N·m) of one joint, the
servo's limit the boundary between cool and warm colours; the worst configuration is
marked. Rendered with matplotlib's Agg canvas (no display, no pyplot state) and written
atomically;
:func:`torque_map_figure` returns the Figure before it is saved.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from amdesign.figfiles import tight_png
from amdesign.formatting import load_word
from amdesign.io import atomic_write_bytes

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def torque_map_png(radial_m: np.ndarray, height_m: np.ndarray, torque_Nm: np.ndarray,
                   joint_name: str, rated_Nm: float | None = None,
                   safety_factor: float | None = None, unit: str = "N·m") -> bytes:
    """PNG bytes of :func:`torque_map_figure`."""
    fig = torque_map_figure(radial_m, height_m, torque_Nm, joint_name, rated_Nm, safety_factor,
                            unit)
    return tight_png(fig)


def torque_colours(torque_Nm: np.ndarray, limit: float | None):
    """(colour map, norm) of a torque map: with a servo limit, the colour scale runs from
    0 (or the smallest torque) to the largest torque and at least 10 % past the limit,
    blues and greens below the limit and yellows to dark red above, so the limit is a
    colour boundary inside the scale and a map above it still shows how far above;
    without one, viridis over the torques."""
    from matplotlib.colors import ListedColormap, Normalize, TwoSlopeNorm

    lo, hi = float(np.min(torque_Nm)), float(np.max(torque_Nm))
    if limit is None:
        return "viridis", Normalize(lo, hi if hi > lo else lo + 1e-9)
    vmin = min(0.0, lo)
    vmin = min(vmin, limit - 0.1 * max(abs(limit), 1e-6))
    vmax = max(hi, limit + 0.1 * max(abs(limit), 1e-6))
    import matplotlib

    below = matplotlib.colormaps["GnBu"](np.linspace(0.95, 0.35, 64))
    above = matplotlib.colormaps["YlOrRd"](np.linspace(0.2, 1.0, 64))
    cmap = ListedColormap(np.vstack([below, above]), name="torque_limit")
    return cmap, TwoSlopeNorm(vcenter=limit, vmin=vmin, vmax=vmax)


def torque_map_figure(radial_m: np.ndarray, height_m: np.ndarray, torque_Nm: np.ndarray,
                      joint_name: str, rated_Nm: float | None = None,
                      safety_factor: float | None = None, unit: str = "N·m") -> Figure:
    """One joint's torque map: the configurations coloured by torque (a colour scale that
    holds the servo's limit, rated / safety factor, as the boundary between cool and warm
    colours, and the limit line on the colour bar), the worst one marked. ``unit``: N·m,
    or N at a prismatic joint (its load is a force)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # lazy: matplotlib (heavy)
    from matplotlib.figure import Figure  # lazy: as above, only when a map is drawn

    fig = Figure(figsize=(6.4, 5.6), dpi=120)
    FigureCanvasAgg(fig)
    # room at the bottom for the key, inside the canvas (a crop of one draw saves it)
    fig.subplots_adjust(bottom=0.215)
    ax = fig.add_subplot(1, 1, 1)
    limit = None
    if rated_Nm is not None and np.isfinite(rated_Nm) and safety_factor:
        limit = rated_Nm / safety_factor
    cmap, norm = torque_colours(torque_Nm, limit)
    order = np.argsort(torque_Nm)  # draw the largest torques last, on top
    sc = ax.scatter(radial_m[order], height_m[order], c=torque_Nm[order], s=6, cmap=cmap,
                    norm=norm, linewidths=0)
    k = int(np.argmax(torque_Nm))
    ax.plot(radial_m[k], height_m[k], marker="x", color="k", markersize=10, ls="none",
            label=f"worst: {torque_Nm[k]:.2f} {unit}")
    cb = fig.colorbar(sc, ax=ax)
    load = load_word(unit)
    cb.set_label(f"total {load} |g + F_n Jᵀn| + F_f‖(I − nnᵀ)J‖ [{unit}]")
    if limit is not None:
        over = float(np.mean(torque_Nm > limit)) * 100
        cb.ax.axhline(limit, color="k", linewidth=1.5)
        ax.plot([], [], color="k", lw=1.5,
                label=f"limit {limit:.2f} {unit} = rated {rated_Nm:.2f} / safety factor "
                      f"{safety_factor:g} (the line on the colour bar)")
        ax.plot([], [], marker="s", color="#f03b20", ls="none",
                label=f"above the limit (warm colours): {over:.0f} % of configurations")
    ax.set_xlabel("tool tip: horizontal distance from joint-1 axis [m]")
    ax.set_ylabel("tool tip: height in body frame [m]")
    ax.set_title(f"{joint_name}: required {load} over {torque_Nm.size} configurations",
                 fontsize=11)
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, 0.005), bbox_transform=fig.transFigure,
              fontsize=8, frameon=False)
    return fig


def write_torque_maps(out_dir: Path, tip_positions_m: np.ndarray, base_position_m: np.ndarray,
                      total_torque_Nm: np.ndarray, joint_names: list[str],
                      rated_Nm=None, safety_factor: float | None = None,
                      units: list[str] | None = None) -> list[Path]:
    """Write ``torque_map_<joint>.png`` per joint into ``out_dir``; returns the paths.

    ``tip_positions_m`` (N, 3) body frame; ``base_position_m`` (3,) first joint origin;
    ``total_torque_Nm`` (N, nq); ``rated_Nm`` (nq,) or None; ``units`` each joint's load
    unit (N·m, N at a prismatic joint; None: N·m).
    """
    out_dir = Path(out_dir)
    d = tip_positions_m - np.asarray(base_position_m)[None, :]
    radial = np.hypot(d[:, 0], d[:, 1])
    height = tip_positions_m[:, 2]
    paths = []
    for i, name in enumerate(joint_names):
        rated = None if rated_Nm is None else float(rated_Nm[i])
        unit = "N·m" if units is None else units[i]
        png = torque_map_png(radial, height, total_torque_Nm[:, i], name, rated, safety_factor,
                             unit)
        paths.append(atomic_write_bytes(out_dir / f"torque_map_{name}.png", png))
    return paths
