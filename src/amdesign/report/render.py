"""A side view of the vehicle and arm drawn from the URDF's geometry, with joint frames.

Every visual geometry object (boxes, cylinders, spheres, meshes) is placed by
Pinocchio at the configuration, projected onto the body's X-Z plane and drawn as
the convex hull of its silhouette, far objects first. Joint origins are marked
with their axes, like the paper's side view of the arm.
"""

from __future__ import annotations

import coal
import matplotlib

matplotlib.use("Agg")
import numpy as np
import pinocchio as pin
from matplotlib.axes import Axes
from matplotlib.patches import Polygon
from scipy.spatial import ConvexHull, QhullError

from amdesign.meshes import geometry_from_urdf
from amdesign.robot import Robot, _package_dirs


def _local_points(geometry) -> np.ndarray | None:
    """Points on a coal geometry's surface in its own frame (m), enough for its silhouette."""
    if isinstance(geometry, coal.Box):
        h = np.asarray(geometry.halfSide)
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        return signs * h
    if isinstance(geometry, coal.Cylinder):
        a = np.linspace(0.0, 2 * np.pi, 32, endpoint=False)
        ring = np.c_[geometry.radius * np.cos(a), geometry.radius * np.sin(a)]
        hl = geometry.halfLength
        return np.r_[np.c_[ring, np.full(32, -hl)], np.c_[ring, np.full(32, hl)]]
    if isinstance(geometry, coal.Sphere):
        a = np.linspace(0.0, 2 * np.pi, 32, endpoint=False)
        r = geometry.radius
        return np.r_[
            np.c_[r * np.cos(a), r * np.sin(a), np.zeros(32)],
            np.c_[r * np.cos(a), np.zeros(32), r * np.sin(a)],
        ]
    if hasattr(geometry, "vertices"):
        v = np.asarray(geometry.vertices())
        if v.ndim == 2 and v.shape[0] > 0:
            step = max(1, v.shape[0] // 4000)
            return v[::step]
    return None


def _visual_model(robot: Robot) -> pin.GeometryModel:
    try:
        path = robot.urdf_file()
        return geometry_from_urdf(robot.model, path, pin.VISUAL, _package_dirs(path))
    except (RuntimeError, ValueError):
        return robot.collision_model


def draw_side_view(robot: Robot, q, ax: Axes, frames: bool = True) -> None:
    """Draw the vehicle and arm at ``q`` (rad) on ``ax`` in the body X-Z plane (m, equal axes)."""
    q = robot.check_q(q)
    gmodel = _visual_model(robot)
    gdata = pin.GeometryData(gmodel)
    pin.forwardKinematics(robot.model, robot.data, q)
    pin.updateFramePlacements(robot.model, robot.data)
    pin.updateGeometryPlacements(robot.model, robot.data, gmodel, gdata)
    shapes = []
    for k, obj in enumerate(gmodel.geometryObjects):
        pts = _local_points(obj.geometry)
        if pts is None:
            continue
        M = gdata.oMg[k]
        # a mesh's vertices come scaled (the URDF's scale="…": coal applies it as it
        # loads; obj.meshScale only records it), so the placement alone puts them
        world = pts @ np.asarray(M.rotation).T + np.asarray(M.translation)
        xz = world[:, [0, 2]]
        try:
            hull = xz[ConvexHull(xz).vertices]
        except (QhullError, ValueError):
            continue
        color = np.clip(np.asarray(obj.meshColor, dtype=float), 0.0, 1.0)
        if color[3] <= 0.0 or np.allclose(color, [0.9, 0.9, 0.9, 1.0]):
            color = np.array([0.55, 0.55, 0.6, 1.0])
        shapes.append((float(world[:, 1].mean()), hull, color))
    for _, hull, color in sorted(shapes, key=lambda s: -s[0]):
        ax.add_patch(
            Polygon(
                hull,
                closed=True,
                facecolor=color,
                edgecolor="k",
                lw=0.4,
                alpha=float(max(color[3], 0.3)),
            )
        )
    if frames:
        _draw_frames(robot, ax)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x [m], towards the wall")
    ax.set_ylabel("z [m], up")
    ax.grid(True, lw=0.3)


def _draw_frames(robot: Robot, ax: Axes, scale: float = 0.04) -> None:
    """Joint origins with their x (red) and z (blue) axes, numbered; the numbers and the
    tool frame are named in the legend, so long joint names never overlap the drawing."""
    for j in range(1, robot.model.njoints):
        M = robot.data.oMi[j]
        o = np.asarray(M.translation)
        R = np.asarray(M.rotation)
        for col, color in ((0, "tab:red"), (2, "tab:blue")):
            ax.annotate("", xy=(o[0] + scale * R[0, col], o[2] + scale * R[2, col]),
                        xytext=(o[0], o[2]),
                        arrowprops=dict(arrowstyle="->", color=color, lw=1.2))
        ax.plot(o[0], o[2], "ko", ms=3)
        ax.annotate(str(j), (o[0], o[2]), textcoords="offset points", xytext=(-4, 5),
                    fontsize=8, ha="right", fontweight="bold",
                    bbox=dict(boxstyle="circle,pad=0.15", fc="white", ec="k", lw=0.5))
        ax.plot([], [], " ", label=f"{j}: {robot.model.names[j]}")
    ee = robot.data.oMf[robot.ee_frame_id].translation
    ax.plot(ee[0], ee[2], marker="*", color="tab:orange", ms=10, ls="none",
            label=f"tool frame {robot.ee_frame}")
    ax.plot([], [], color="tab:red", lw=1.2, label="joint x axis")
    ax.plot([], [], color="tab:blue", lw=1.2, label="joint z axis")
