"""Key frames and the animation of a 3-D run: the vehicle, its rotor discs and the arm drawn to
scale from the URDF's collision geometry, beside the wall.

At each frame the free-flyer model is placed at the recorded configuration; every
collision body of the URDF (the vehicle's frame, the arm links, the tool) and every rotor
disc (:func:`.collision.collision_bodies`: the URDF's, or the rotor layout's when the URDF
has none) is projected on the side view (world x–z) as the convex outline of its points —
the outline a body casts on the x–z plane, on axes of equal scale. The wall is the shaded
half-plane beyond its plane, so a body drawn past it *was* past it (the run names it a
collision). The tool is the exception by design: its compliant mechanism compresses by
the tip's penetration, so its outline is cut at the wall plane (the part beyond is the
compression, not a body in the wall). Frames: the end of each phase of a scenario; for a
touch-down, its start, the first cause, the largest thrust demand and its end.
"""

from __future__ import annotations

import io
import math

import numpy as np
import pinocchio as pin

from amdesign.fullsystem.plotting import png as _png
from amdesign.fullsystem.plotting import pyplot as _pyplot
from amdesign.fullsystem.wholebody.collision import CollisionBody, collision_bodies
from amdesign.fullsystem.wholebody.freeflyer import whole_body
from amdesign.fullsystem.wholebody.rotors import robot_rotors

PHASE_NAMES = ("hover", "approach", "press", "hold", "retract")
ANIMATION_FRAMES = 20
"""Frames of the animation (evenly spaced over the run; 10 per second of the GIF)."""


def key_indices(result) -> list[tuple[int, str]]:
    """Sample index and label of the key frames (module docstring)."""
    s = result.series
    t = np.asarray(s["t"])
    if result.start == "touchdown":
        out = [(0, f"touch-down ({t[0]:.2f} s)")]
        first = min((d.get("time_s", math.inf), c) for c, d in result.cause_details.items()) \
            if result.cause_details else (math.inf, None)
        if first[1] is not None and math.isfinite(first[0]):
            i = int(np.searchsorted(t, first[0]))
            out.append((min(i, t.size - 1), f"first cause: {first[1]} ({first[0]:.2f} s)"))
        dem = np.max(np.column_stack([s[f"T{i + 1}_demand"]
                                      for i in range(result.rotor_count)]), axis=1)
        k = int(np.argmax(dem))
        out.append((k, f"largest thrust demand ({t[k]:.2f} s)"))
        out.append((t.size - 1, f"end ({t[-1]:.2f} s)"))
        seen, unique = set(), []
        for i, label in sorted(out):
            if i not in seen:
                seen.add(i)
                unique.append((i, label))
        return unique
    phase = np.asarray(s["phase"]).astype(int)
    out = []
    for k, name in enumerate(PHASE_NAMES):
        idx = np.nonzero(phase == k)[0]
        if idx.size:
            out.append((int(idx[-1]), f"end of {name} ({t[idx[-1]]:.2f} s)"))
    return out


def _points(body: CollisionBody) -> np.ndarray:
    """Points of a body in its own frame whose hull is the body (m)."""
    if body.kind == "box":
        h = np.asarray(body.size)
        return np.array([[sx * h[0], sy * h[1], sz * h[2]] for sx in (-1, 1)
                         for sy in (-1, 1) for sz in (-1, 1)])
    a = np.linspace(0.0, 2.0 * math.pi, 24, endpoint=False)
    ring = np.column_stack([np.cos(a), np.sin(a), np.zeros_like(a)])
    if body.kind in ("cylinder", "capsule"):
        r, h = body.size
        pts = np.vstack([r * ring + [0.0, 0.0, -h], r * ring + [0.0, 0.0, h]])
        if body.kind == "capsule":
            pts = np.vstack([pts, _sphere(r) + [0.0, 0.0, h], _sphere(r) - [0.0, 0.0, h]])
        return pts
    if body.kind == "sphere":
        return _sphere(body.size[0])
    return np.asarray(body.points)


def _sphere(r: float) -> np.ndarray:
    a = np.linspace(0.0, 2.0 * math.pi, 24, endpoint=False)
    c, s, z = np.cos(a), np.sin(a), np.zeros_like(a)
    return r * np.vstack([np.column_stack([c, s, z]), np.column_stack([c, z, s]),
                          np.column_stack([z, c, s])])


def _hull_xz(points: np.ndarray) -> np.ndarray:
    """The convex outline of world points on the x–z plane, (k, 2)."""
    from scipy.spatial import ConvexHull, QhullError  # lazy: figures only

    xz = points[:, [0, 2]]
    try:
        return xz[ConvexHull(xz).vertices]
    except QhullError:  # a flat body seen edge-on: its extent as a segment
        i, j = int(np.argmin(xz[:, 0] + xz[:, 1])), int(np.argmax(xz[:, 0] + xz[:, 1]))
        return xz[[i, j]]


class SideView:
    """The bodies of a robot's 3-D model and how to draw them at a configuration."""

    def __init__(self, robot) -> None:
        self.robot = robot
        self.wb = whole_body(robot)
        rotors = robot_rotors(robot)
        self.bodies = collision_bodies(robot, self.wb, rotors,
                                       robot.design.platform.propeller_radius_m,
                                       include_tool=True)
        self.local = [_points(b) for b in self.bodies]
        tool_joint = robot.model.frames[robot.ee_frame_id].parentJoint
        tool_name = robot.model.names[tool_joint] if tool_joint else None
        self.tool = [tool_name is not None and b.joint == self.wb.model.getJointId(tool_name)
                     for b in self.bodies]

    def outlines(self, q) -> list[tuple[np.ndarray, bool, str]]:
        """(x–z outline, is the tool, name) of every body at configuration ``q``."""
        wb = self.wb
        q = np.asarray(q, dtype=float).copy()
        q[3:7] /= np.linalg.norm(q[3:7])
        pin.forwardKinematics(wb.model, wb.data, q)
        out = []
        for b, pts, tool in zip(self.bodies, self.local, self.tool, strict=True):
            M = wb.data.oMi[b.joint] * b.placement
            world = pts @ np.asarray(M.rotation).T + np.asarray(M.translation)
            out.append((_hull_xz(world), tool, b.name))
        return out

    def _fills(self, q, wall_x: float | None):
        """(x–z outline, is the tool) of each body drawn at ``q``: the tool's clipped at
        the wall ``wall_x`` (m; None: not clipped), left out when nothing of it is left."""
        for poly, tool, _ in self.outlines(q):
            if tool and wall_x is not None:
                poly = _clip_x(poly, wall_x)
                if poly.shape[0] < 2:
                    continue
            yield poly, tool

    def draw(self, ax, q, colour, label=None, alpha=0.35, wall_x: float | None = None
             ) -> None:
        first = True
        for poly, tool in self._fills(q, wall_x):
            face = "tab:orange" if tool else colour
            ax.fill(poly[:, 0], poly[:, 1], facecolor=face, edgecolor=colour, lw=0.8,
                    alpha=alpha, label=label if first else None)
            first = False

    def patches(self, ax, q, colour, alpha=0.35, wall_x: float | None = None) -> list:
        """The polygons :meth:`draw` adds, with the same properties, placed in ``ax``'s
        data coordinates and clipped to it but not added to it: an animation frame draws
        them over a background (:func:`_blitted_frames`), with no data limits to widen
        (its limits are set) and nothing to remove after (``ax.fill`` and its
        ``add_patch`` were a third of a frame's time)."""
        from matplotlib.patches import Polygon  # lazy: with the figure (start-up time)

        out = []
        for poly, tool in self._fills(q, wall_x):
            patch = Polygon(poly, closed=True)
            patch.set(facecolor="tab:orange" if tool else colour, edgecolor=colour, lw=0.8,
                      alpha=alpha)
            patch.axes = ax
            patch.set_figure(ax.get_figure(root=False))
            patch.set_transform(ax.transData)
            patch.set_clip_path(ax.patch)
            out.append(patch)
        return out


def _clip_x(poly: np.ndarray, x_max: float) -> np.ndarray:
    """The part of a convex polygon (k, 2) with x ≤ ``x_max`` (Sutherland–Hodgman, one
    edge)."""
    out = []
    for a, b in zip(poly, np.roll(poly, -1, axis=0), strict=True):
        ina, inb = a[0] <= x_max, b[0] <= x_max
        if ina:
            out.append(a)
        if ina != inb:
            f = (x_max - a[0]) / (b[0] - a[0])
            out.append(a + f * (b - a))
    return np.array(out).reshape(-1, 2)


def _configs(result, n: int) -> np.ndarray:
    s = result.series
    return np.column_stack([s[f"q{k}"] for k in range(n)])


def _wall(ax, wall_x: float, lo: float, hi: float) -> tuple:
    """Draw the wall (hatched band and its face line) on ``ax``; returns the two artists."""
    band = ax.axvspan(wall_x, wall_x + max(0.05, 0.15 * (hi - lo)), color="0.55",
                      alpha=0.35, hatch="//", lw=0, label="wall")
    return band, ax.axvline(wall_x, color="k", lw=1.2)


def _limits(view: SideView, Q: np.ndarray, wall_x: float):
    pts = np.vstack([p for q in Q[:: max(1, len(Q) // 12)] for p, _, _ in view.outlines(q)])
    x0, x1 = float(pts[:, 0].min()), max(float(pts[:, 0].max()), wall_x)
    z0, z1 = float(pts[:, 1].min()), float(pts[:, 1].max())
    pad = 0.08 * max(x1 - x0, z1 - z0)
    return (x0 - pad, x1 + 2 * pad), (z0 - pad, z1 + pad)


def keyframes_figure(robot, result) -> bytes:
    """Side view, to scale, of the vehicle and arm at the key frames beside the wall (PNG)."""
    plt = _pyplot()
    view = SideView(robot)
    frames = key_indices(result)
    Q = _configs(result, view.wb.nq)
    fig, ax = plt.subplots(figsize=(7.0, 4.8))
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, max(1, len(frames))))
    for (i, label), colour in zip(frames, colours, strict=True):
        view.draw(ax, Q[i], colour, label, wall_x=result.wall_x_m)
    (x0, x1), (z0, z1) = _limits(view, Q[[i for i, _ in frames]], result.wall_x_m)
    _wall(ax, result.wall_x_m, x0, x1)
    ax.set_xlim(x0, x1)
    ax.set_ylim(z0, z1)
    ax.set_xlabel("x [m] (towards the wall)")
    ax.set_ylabel("z [m]")
    ax.set_aspect("equal")
    ax.legend(fontsize=7, loc="lower left")
    hit = "; ".join(f"{c['body']} at {c['time_s']:.2f} s" for c in result.collisions)
    ax.set_title(f"Key frames to scale — {result.robot}" + (f" — hit the wall: {hit}"
                                                             if hit else ""), fontsize=8)
    ax.grid(alpha=0.3)
    return _png(fig)


def animation_gif(robot, result, frames: int = ANIMATION_FRAMES) -> bytes:
    """The run as an animated GIF: the side view to scale at ``frames`` evenly spaced
    instants, with the time, the normal force and the phase (GIF bytes, 10 frames/s).

    One figure draws every frame: the axes, their ticks and labels are made once and each
    frame's bodies, wall and title are drawn on them, then removed; the frame is read
    from the canvas (RGBA, what a PNG of it holds, without encoding and decoding one).
    The frames are pixel for pixel those of a new figure per frame, at about half the
    CPU (its ticks and axes were most of a frame's time: ~2.9 s of 24 frames before).
    The title is drawn at the top of the axes (y = 1) without matplotlib's search for
    what it might overlap (the y axis's tight box, redone each frame) when nothing can be
    above the axes: no offset text on the y axis, no tick labels or label on top, and the
    title's lowest point above the axes; otherwise (any frame) the search runs.
    In the first case the axes are drawn once and each frame only draws what changes over
    them (:func:`_blitted_frames`): the same pixels (a test compares them with a new
    figure per frame) for about half the CPU again (0.73-0.99 -> 0.28-0.55 s, 20 frames)."""
    from PIL import Image  # lazy: matplotlib's own dependency, for the animation only

    view = SideView(robot)
    Q = _configs(result, view.wb.nq)
    idx = np.unique(np.linspace(0, len(Q) - 1, max(2, frames)).round().astype(int))
    limits = _limits(view, Q[idx], result.wall_x_m)
    images = _blitted_frames(view, result, Q, idx, limits) or \
        _frames(view, result, Q, idx, limits)
    gif = [Image.frombuffer("RGBA", (w, h), rgba, "raw", "RGBA", 0, 1)
           .convert("P", palette=Image.Palette.ADAPTIVE) for rgba, (w, h) in images]
    out = io.BytesIO()
    gif[0].save(out, format="GIF", save_all=True, append_images=gif[1:], duration=100,
                loop=0)
    return out.getvalue()


def _frame_title(result, i: int) -> str:
    s = result.series
    phase = PHASE_NAMES[int(s["phase"][i])] if result.start != "touchdown" else "contact"
    return f"t = {s['t'][i]:.2f} s  F = {s['normal_force'][i]:.2f} N  ({phase})"


def _animation_axes():
    """The animation's figure and axes: size, dpi, labels and ticks."""
    fig, ax = _pyplot().subplots(figsize=(5.0, 3.6), dpi=80)
    ax.set_xlabel("x [m]", fontsize=7)
    ax.set_ylabel("z [m]", fontsize=7)
    ax.tick_params(labelsize=6)
    return fig, ax


def _blitted_frames(view: SideView, result, Q: np.ndarray, idx: np.ndarray, limits
                    ) -> list | None:
    """The frames' RGBA bytes and (width, height) px with the title pinned at the top of
    the axes, drawn by blitting: the figure drawn once without the wall, the spines and
    the title (its background kept: figure, axes face, ticks and labels), then per frame
    that background restored and the frame's bodies, the wall, the spines and the title
    drawn over it in the order a full draw takes (z-order: bodies and wall band 1, face
    line 2, spines 2.5, title 3; the ticks and labels lie outside the axes, where nothing
    of a frame reaches). None when the title could overlap something above the axes
    (then :func:`_frames` draws every frame whole, the title placed by matplotlib)."""
    (x0, x1), (z0, z1) = limits
    fig, ax = _animation_axes()
    wall = _wall(ax, result.wall_x_m, x0, x1)
    ax.set_xlim(x0, x1)
    ax.set_ylim(z0, z1)
    ax.set_aspect("equal")
    text = ax.set_title("", fontsize=8, y=1.0)
    over = [*wall, *ax.spines.values(), text]  # drawn per frame, in this order
    for artist in over:
        artist.set_visible(False)
    canvas = fig.canvas
    canvas.draw()
    if (ax.yaxis.offsetText.get_text() or ax.xaxis.get_label_position() == "top"
            or any(t.label2.get_visible() for t in ax.xaxis.get_major_ticks())):
        return None
    background = canvas.copy_from_bbox(fig.bbox)
    for artist in over:
        artist.set_visible(True)
    out = []
    for i in idx:
        canvas.restore_region(background)
        bodies = view.patches(ax, Q[i], "tab:blue", alpha=0.5, wall_x=result.wall_x_m)
        text.set_text(_frame_title(result, i))
        for artist in sorted(bodies, key=lambda a: a.get_zorder()) + over:
            ax.draw_artist(artist)
        if text.get_window_extent().ymin < ax.bbox.ymax:
            return None
        rgba = canvas.buffer_rgba()
        out.append((bytes(rgba), (rgba.shape[1], rgba.shape[0])))
    return out


def _frames(view: SideView, result, Q: np.ndarray, idx: np.ndarray, limits) -> list:
    """The frames' RGBA bytes and (width, height) px (:func:`animation_gif`), each a full
    draw with matplotlib's placement of the title (something may be above the axes)."""
    (x0, x1), (z0, z1) = limits
    fig, ax = _animation_axes()
    out = []
    for i in idx:
        view.draw(ax, Q[i], "tab:blue", alpha=0.5, wall_x=result.wall_x_m)
        _wall(ax, result.wall_x_m, x0, x1)
        ax.set_xlim(x0, x1)
        ax.set_ylim(z0, z1)
        ax.set_aspect("equal")
        ax.set_title(_frame_title(result, i), fontsize=8)
        fig.canvas.draw()
        rgba = fig.canvas.buffer_rgba()
        out.append((bytes(rgba), (rgba.shape[1], rgba.shape[0])))
        for artist in [*ax.patches, *ax.lines]:
            artist.remove()
    return out
