"""Figures and files of an optimisation: Pareto front, a map over two variables, CSV, TOML.

Drawn on matplotlib's Agg canvas (no pyplot state) and written atomically. Lengths in mm,
mass g, CoG shift mm, area cm², margins as ratios (>= 1 passes).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from amdesign.design import Design
from amdesign.figfiles import tight_png
from amdesign.io import atomic_write_bytes, atomic_write_text
from amdesign.optimize.evaluation import Evaluation
from amdesign.optimize.result import OptimizeResult, as_built, design_toml
from amdesign.optimize.rule import feasible, violations
from amdesign.optimize.variables import LABELS, VARIABLES

_LABELS = {
    "arm_mass_kg": ("arm mass [g]", 1000.0),
    "cog_shift_max_m": ("CoG shift max [mm]", 1000.0),
    "margin": ("smallest servo margin [-]", 1.0),
    "application_area_m2": ("application area [cm²]", 1e4),
}


def _figure(size):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=110)
    FigureCanvasAgg(fig)
    return fig


def _png(fig) -> bytes:
    return tight_png(fig)


def _value(e: Evaluation, key: str) -> float:
    return e.figure(key) * _LABELS[key][1]


def pareto_figure(result: OptimizeResult) -> bytes:
    """Pairs of the objectives: infeasible (grey x), feasible (blue), the deduplicated
    front (orange), recommended (red star), the default design (black diamond)."""
    fig = _figure((12, 7.5))
    keys = list(_LABELS)
    pairs = [(a, b) for i, a in enumerate(keys) for b in keys[i + 1:]]
    req = result.requirements
    ev = [e for e in result.evaluations if result.space.inside(e.values)]
    feas = [e for e in ev if feasible(e, req)]
    infeas = [e for e in ev if not feasible(e, req) and e.arm_mass_kg is not None]
    front = [result.evaluations[i] for i in result.front]
    best = result.recommended
    for k, (a, b) in enumerate(pairs):
        ax = fig.add_subplot(2, 3, k + 1)
        for group, kw in ((infeas, dict(c="0.75", marker="x", s=12, label="infeasible")),
                          (feas, dict(c="tab:blue", s=12, alpha=0.5, label="feasible")),
                          (front, dict(c="tab:orange", s=28, edgecolors="k", linewidths=0.4,
                                       label="Pareto front"))):
            if group:
                ax.scatter([_value(e, a) for e in group], [_value(e, b) for e in group], **kw)
        if best is not None:
            ax.scatter([_value(best, a)], [_value(best, b)], marker="*", s=220, c="red",
                       edgecolors="k", label="recommended", zorder=5)
        ref = result.reference
        ax.scatter([_value(ref, a)], [_value(ref, b)], marker="D", s=50, c="k",
                   label="this design", zorder=4)
        ax.set_xlabel(_LABELS[a][0])
        ax.set_ylabel(_LABELS[b][0])
        ax.grid(alpha=0.3)
        if k == 0:
            ax.legend(fontsize=7, loc="best")
    fig.suptitle(f"{result.design_name}: {result.counts_text()}", fontsize=10)
    fig.tight_layout()
    return _png(fig)


def map_figure(result: OptimizeResult) -> bytes:
    """The objective and the feasibility over the first two ranged variables (every
    evaluation inside the ranges, at the others' values of any), star: recommended."""
    space, req = result.space, result.requirements
    names = space.ranged[:2] if len(space.ranged) >= 2 else (space.ranged + ["l3_m"])[:2]
    a, b = names
    ev = [e for e in result.evaluations if space.inside(e.values)]
    fig = _figure((11, 4.5))
    key = result.options.objective_key
    for k, what in enumerate((key, "feasible")):
        ax = fig.add_subplot(1, 2, k + 1)
        x = np.array([e.values[a] for e in ev]) * 1000
        y = np.array([e.values[b] for e in ev]) * 1000
        ok = np.array([feasible(e, req) for e in ev], dtype=bool)
        if what == "feasible":
            ax.scatter(x[ok], y[ok], c="tab:green", s=30, label="feasible")
            ax.scatter(x[~ok], y[~ok], c="tab:red", marker="x", s=24, label="infeasible")
            ax.set_title("feasibility")
            ax.legend(fontsize=7)
        else:
            z = np.array([_value(e, key) for e in ev])
            m = ax.scatter(x, y, c=np.ma.masked_invalid(z), cmap="viridis", s=36)
            ax.scatter(x[~ok], y[~ok], marker="x", c="w", s=14, linewidths=0.8)
            fig.colorbar(m, ax=ax)
            ax.set_title(_LABELS[key][0] + " (x: infeasible)")
        if result.recommended is not None:
            r = result.recommended.values
            ax.plot(r[a] * 1000, r[b] * 1000, "r*", ms=16, mec="k")
        ref = result.reference.values
        ax.plot(ref[a] * 1000, ref[b] * 1000, "kD", ms=7)
        ax.set_xlabel(f"{LABELS[a]} [mm]")
        ax.set_ylabel(f"{LABELS[b]} [mm]")
    fig.suptitle(f"{result.design_name}: {result.counts_text()} (star: recommended, "
                 "diamond: this design)", fontsize=9)
    fig.tight_layout()
    return _png(fig)


CSV_COLUMNS = [*VARIABLES, "feasible", "arm_mass_kg", "cog_shift_max_m", "margin",
               "peak_margin", "heat_margin", "application_area_m2", "force_capacity_min_N",
               "max_static_force_N", "servos", "violations"]


def evaluations_csv(result: OptimizeResult) -> str:
    """Every evaluation, one row each, in the order made (SI units; empty = not computed)."""
    def cell(v) -> str:
        if v is None:
            return ""
        if isinstance(v, bool):
            return "1" if v else "0"
        if isinstance(v, float):
            return repr(v) if math.isfinite(v) else ""
        text = str(v)
        return '"' + text.replace('"', '""') + '"' if ("," in text or '"' in text) else text

    req = result.requirements
    lines = [",".join(CSV_COLUMNS)]
    for e in result.evaluations:
        row = [*(e.values[k] for k in VARIABLES), feasible(e, req), e.arm_mass_kg,
               e.cog_shift_max_m, e.margin, e.peak_margin, e.heat_margin,
               e.application_area_m2, e.force_capacity_min_N, e.max_static_force_N,
               "; ".join(e.servos or []), "; ".join(violations(e, req))]
        lines.append(",".join(cell(v) for v in row))
    return "\n".join(lines) + "\n"


def write_all(result: OptimizeResult, design: Design, folder) -> list[Path]:
    """pareto.png, map.png, evaluations.csv and (when one is recommended)
    best_design.toml — the recommended design, servos included, for ``--design``."""
    folder = Path(folder)
    out = [atomic_write_bytes(folder / "pareto.png", pareto_figure(result)),
           atomic_write_bytes(folder / "map.png", map_figure(result)),
           atomic_write_text(folder / "evaluations.csv", evaluations_csv(result))]
    if result.best is not None:
        best = result.recommended
        text = design_toml(as_built(design, best, rename=True), comment=(
            f"Recommended by amdesign optimize ({result.options.samples} samples, seed "
            f"{result.options.seed}; re-assessed with {result.options.verify_samples}): "
            + ", ".join(f"{LABELS[k]} {v:g} m" for k, v in best.values.items())
            + f", servos {' / '.join(best.servos or []) or 'as given'}.\nIts report: "
            "amdesign report --design this_file"))
        out.append(atomic_write_text(folder / "best_design.toml", text))
    return out
