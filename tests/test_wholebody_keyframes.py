"""Key frames and the animation to scale with the wall (issue 25, item 7)."""

from __future__ import annotations

import io

import helpers
import numpy as np
import pytest

from amdesign.fullsystem.cases import CASE_B
from amdesign.fullsystem.wholebody.keyframes import (
    SideView,
    _clip_x,
    animation_gif,
    key_indices,
    keyframes_figure,
)
from amdesign.fullsystem.wholebody.touchdown import run_touchdown


def test_outlines_are_the_bodies_to_scale(robot):
    """Level body at the origin: the frame box's outline is its 0.24 × 0.10 m side, 3 cm
    below the rotor plane; a rotor disc seen edge-on spans its 0.33 m diameter by its 1 cm
    thickness; the tool is the tool."""
    view = SideView(robot)
    q = view.wb.configuration(np.zeros(3), [0.0, 0.0, 0.0, 1.0], [0.0, 0.2345, 0.0711])
    out = {name: (poly, tool) for poly, tool, name in view.outlines(q)}
    box, _ = out["body_0"]
    assert box[:, 0].min() == pytest.approx(-0.12) and box[:, 0].max() == pytest.approx(0.12)
    assert box[:, 1].min() == pytest.approx(-0.08) and box[:, 1].max() == pytest.approx(0.02)
    disc, _ = out["rotor 1 disc (body_1)"]
    assert np.ptp(disc[:, 0]) == pytest.approx(2 * 0.1651, rel=1e-3)
    assert np.ptp(disc[:, 1]) == pytest.approx(0.01, rel=1e-6)
    assert out["link3_1"][1] and not out["body_0"][1]


def test_the_tool_is_cut_at_the_wall_and_the_figures_are_drawn():
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    cut = _clip_x(square, 0.4)
    assert cut[:, 0].max() == pytest.approx(0.4) and len(cut) == 4


def test_touchdown_key_frames_and_animation(robot):
    from PIL import Image

    res = run_touchdown(robot, CASE_B, duration_s=0.3, q_contact=helpers.q_contact(robot),
                        task=robot.design.task)
    frames = key_indices(res)
    assert frames[0][0] == 0 and frames[-1][0] == len(res.series["t"]) - 1
    assert any("largest thrust demand" in label for _, label in frames)
    png = keyframes_figure(robot, res)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    gif = animation_gif(robot, res, frames=5)
    img = Image.open(io.BytesIO(gif))
    assert img.format == "GIF" and img.n_frames == 5


def _fresh_figure_frames(robot, res, n: int) -> list[bytes]:
    """The animation's frames as the code before one shared figure drew them: a new figure
    per frame, saved as a PNG (RGBA), read back."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from PIL import Image

    from amdesign.fullsystem.wholebody.keyframes import PHASE_NAMES, _configs, _limits, _wall

    view = SideView(robot)
    s = res.series
    Q = _configs(res, view.wb.nq)
    idx = np.unique(np.linspace(0, len(Q) - 1, n).round().astype(int))
    (x0, x1), (z0, z1) = _limits(view, Q[idx], res.wall_x_m)
    out = []
    for i in idx:
        fig = Figure(figsize=(5.0, 3.6), dpi=80)
        FigureCanvasAgg(fig)
        ax = fig.subplots()
        view.draw(ax, Q[i], "tab:blue", alpha=0.5, wall_x=res.wall_x_m)
        _wall(ax, res.wall_x_m, x0, x1)
        ax.set_xlim(x0, x1)
        ax.set_ylim(z0, z1)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]", fontsize=7)
        ax.set_ylabel("z [m]", fontsize=7)
        ax.tick_params(labelsize=6)
        phase = PHASE_NAMES[int(s["phase"][i])] if res.start != "touchdown" else "contact"
        ax.set_title(f"t = {s['t'][i]:.2f} s  F = {s['normal_force'][i]:.2f} N  ({phase})",
                     fontsize=8)
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=80)
        out.append(Image.open(io.BytesIO(buf.getvalue())).convert("RGBA").tobytes())
    return out


@pytest.mark.parametrize("lift_m", [0.0, 1e4])
def test_animation_frames_are_those_of_a_new_figure_per_frame(robot, lift_m):
    # lifted 10 km, the z axis gets an offset text above the axes: the title is then
    # placed by matplotlib's search, as in a new figure
    from PIL import Image

    res = run_touchdown(robot, CASE_B, duration_s=0.3, q_contact=helpers.q_contact(robot),
                        task=robot.design.task)
    res.series["q2"] = np.asarray(res.series["q2"]) + lift_m
    gif = Image.open(io.BytesIO(animation_gif(robot, res, frames=4)))
    expected = [Image.frombytes("RGBA", gif.size, f).convert(
        "P", palette=Image.Palette.ADAPTIVE) for f in _fresh_figure_frames(robot, res, 4)]
    for k, want in enumerate(expected):
        gif.seek(k)
        assert gif.convert("RGB").tobytes() == want.convert("RGB").tobytes(), k
