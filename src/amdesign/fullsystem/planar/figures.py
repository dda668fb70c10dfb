"""Paper-style figures of the planar contact analyses (matplotlib, Agg backend): statics,
simulations, the feasibility map and the transition.

Each ``*_plot`` function returns the matplotlib Figure (for tests that read its data
back); the ``*_figure`` function of the same name returns its PNG bytes, which the CLI and
the report write atomically.
"""

from __future__ import annotations

import numpy as np

from amdesign.formatting import number
from amdesign.fullsystem.causes import DESCRIPTIONS, ORDER
from amdesign.fullsystem.plotting import CAUSE_COLOURS
from amdesign.fullsystem.plotting import png as _png
from amdesign.fullsystem.plotting import pyplot as _pyplot
from amdesign.statics import StaticsResult


def statics_figure(result: StaticsResult) -> bytes:
    """PNG bytes of :func:`statics_plot`."""
    return _png(statics_plot(result))


def statics_plot(result: StaticsResult):
    """T1, T2 against the contact force (the paper's Fig. 3), with the pitch on a twin axis
    (in the one legend)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    fig.subplots_adjust(bottom=0.13)  # the x label inside the canvas: a crop of one draw
    ax.plot(result.force_N, result.T1_N, "-o", ms=3, label="T1 (front)")
    ax.plot(result.force_N, result.T2_N, "-s", ms=3, label="T2 (rear)")
    ax.axhline(result.thrust_limit_N, color="k", ls="--", lw=1, label="thrust limit")
    if result.max_static_force_N is not None:
        ax.axvline(result.max_static_force_N, color="r", ls=":", lw=1,
                   label=f"max static force {result.max_static_force_N:.2f} N")
    ax.set_xlabel("contact force F_H [N]")
    ax.set_ylabel("thrust [N]")
    ax.set_title(f"Static equilibrium in contact, μ = {number(result.friction_coefficient)}")
    ax2 = ax.twinx()
    ax2.plot(result.force_N, result.pitch_rad, color="0.5", lw=1,
             label="pitch θ (right axis)")
    ax2.set_ylabel("pitch θ [rad]", color="0.4")
    lines = ax.get_lines() + ax2.get_lines()
    ax.legend(lines, [line.get_label() for line in lines], loc="upper left", fontsize=8)
    ax.grid(alpha=0.3)
    return fig


def simulation_figure(result) -> bytes:
    """PNG bytes of :func:`simulation_plot`."""
    return _png(simulation_plot(result))


def simulation_plot(result):
    """Force, pitch, x, thrusts and energy against time (the paper's Fig. 8 panels)."""
    plt = _pyplot()
    s = result.series
    t = s["t"]
    fig, axes = plt.subplots(5, 1, figsize=(6.5, 10.0), sharex=True)
    ax = axes[0]
    ax.plot(t, s["force"], label="force (Eq. 2)")
    ax.plot(t, s["contact_force"], "--", label="contact force (spring)")
    ax.axhline(result.force_N, color="k", lw=0.8, ls=":", label="F_H,d")
    ax.set_ylabel("F_H [N]")
    ax.legend(fontsize=7)
    axes[1].plot(t, s["theta"])
    axes[1].axhline(result.theta_desired_rad, color="k", lw=0.8, ls=":")
    axes[1].set_ylabel("θ [rad]")
    axes[2].plot(t, s["x"])
    axes[2].axhline(result.x_desired_m, color="k", lw=0.8, ls=":")
    axes[2].set_ylabel("x [m]")
    ax = axes[3]
    ax.plot(t, s["T1_demand"], color="C0", lw=0.8, ls="--", label="T1 demand")
    ax.plot(t, s["T2_demand"], color="C1", lw=0.8, ls="--", label="T2 demand")
    ax.plot(t, s["T1"], color="C0", label="T1 applied")
    ax.plot(t, s["T2"], color="C1", label="T2 applied")
    ax.axhline(result.thrust_limit_N, color="r", lw=0.8, ls=":", label="limit")
    ax.set_ylabel("thrust [N]")
    ax.legend(fontsize=7, ncol=2)
    axes[4].plot(t, s["energy"])
    axes[4].set_ylabel("E(t) [J]")
    axes[4].set_xlabel("t [s]")
    st = result.initial_state
    axes[0].set_title(
        f"{result.controller} controller: x0={st.x0:g} m, ẋ0={st.xdot0:g} m/s, "
        f"θ0={st.theta0:g} rad, θ̇0={st.thetadot0:g} rad/s — "
        + ("feasible" if result.feasible else "infeasible"),
        fontsize=9,
    )
    for a in axes:
        a.grid(alpha=0.3)
    return fig


SWEEP_LABELS = {"x0": "x0 [m]", "xdot0": "ẋ0 [m/s]", "theta0": "θ0 [rad]",
                "thetadot0": "θ̇0 [rad/s]"}
"""Axis labels (with units) of the swept initial-state variables."""


def sweep_figure(result) -> bytes:
    """PNG bytes of :func:`sweep_plot`."""
    return _png(sweep_plot(result))


def sweep_plot(result):
    """The touch-down map coloured by cause (left; green: feasible) and the peak thrust
    demand with the feasibility boundary (right)."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    plt = _pyplot()
    a, b = result.values
    fig, (ax0, ax) = plt.subplots(1, 2, figsize=(11.0, 4.6))
    present = [c for c in ORDER if np.any(result.cause == str(c))]
    codes = [""] + [str(c) for c in present]
    index = np.zeros(result.cause.shape)
    for i, code in enumerate(codes):
        index[result.cause == code] = i
    palette = [CAUSE_COLOURS[c] for c in codes]  # one colour per cause in every map
    cmap = ListedColormap(palette)
    ax0.pcolormesh(b, a, index, shading="auto", cmap=cmap, vmin=-0.5, vmax=len(codes) - 0.5)
    handles = [Patch(color=palette[0], label="feasible")] + [
        Patch(color=palette[i + 1], label=DESCRIPTIONS[c]) for i, c in enumerate(present)]
    ax0.legend(handles=handles, fontsize=7, loc="upper right", framealpha=0.85)
    pct = 100.0 * result.feasible_fraction
    ax0.set_title(f"Cause of infeasibility ({result.model} model, {result.controller}); "
                  f"green = feasible ({pct:.0f} %)", fontsize=9)
    peak = np.clip(result.peak_thrust_demand_N, 0.0, 3.0 * result.thrust_limit_N)
    mesh = ax.pcolormesh(b, a, peak, shading="auto", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="peak thrust demand [N] (clipped at 3 T_max)")
    if result.feasible.any() and not result.feasible.all():
        ax.contour(b, a, result.feasible.astype(float), levels=[0.5], colors="w",
                   linewidths=1.5)
    for axis in (ax0, ax):
        axis.set_xlabel(SWEEP_LABELS.get(result.variables[1], result.variables[1]))
        axis.set_ylabel(SWEEP_LABELS.get(result.variables[0], result.variables[0]))
    title = "Peak thrust demand; white line: feasibility boundary"
    if result.smallest_feasible_theta0_rad is not None:
        theta0 = result.smallest_feasible_theta0_rad
        title += f"\nsmallest feasible θ0 on the grid: {theta0:.3f} rad"
    ax.set_title(title, fontsize=9)
    return fig


def transition_figure(result) -> bytes:
    """PNG bytes of :func:`transition_plot`."""
    return _png(transition_plot(result))


def transition_plot(result):
    """Force signal, trigger and mode, pitch and thrusts of a free-flight -> contact run."""
    plt = _pyplot()
    s = result.series
    t = s["t"]
    fig, axes = plt.subplots(4, 1, figsize=(6.5, 8.0), sharex=True)
    axes[0].plot(t, s["measured_force"], lw=0.6, color="0.6", label="sensor (noisy)")
    axes[0].plot(t, s["contact_force"], label="spring force")
    axes[0].plot(t, s["force"], lw=0.8, label="force (Eq. 2)")
    axes[0].axhline(result.on_N, color="g", ls=":", lw=0.8, label="on")
    axes[0].axhline(result.off_N, color="r", ls=":", lw=0.8, label="off")
    axes[0].set_ylabel("F [N]")
    axes[0].legend(fontsize=7, ncol=3)
    axes[1].step(t, s["trigger"], where="post", label="trigger")
    axes[1].step(t, s["pose_ok"] * 0.9, where="post", label="pose condition (×0.9; entry only)")
    axes[1].step(t, s["mode"] * 0.8, where="post", label="contact mode (×0.8)")
    axes[1].legend(fontsize=7)
    axes[2].plot(t, s["theta"])
    axes[2].set_ylabel("θ [rad]")
    axes[3].plot(t, s["T1"], label="T1")
    axes[3].plot(t, s["T2"], label="T2")
    axes[3].axhline(result.thrust_limit_N, color="r", lw=0.8, ls=":")
    axes[3].set_ylabel("thrust [N]")
    axes[3].set_xlabel("t [s]")
    axes[3].legend(fontsize=7)
    axes[0].set_title(f"Free flight -> contact ({result.controller}): "
                      f"{result.mode_switches} mode switch(es)", fontsize=9)
    for a in axes:
        a.grid(alpha=0.3)
    return fig
