"""Figures and files of a workspace analysis: X-Z figure, CoG-shift figure, a 3-D view of
the workspace volume, mesh, samples.

Figures are drawn with matplotlib's Agg canvas (no global pyplot state), saved cropped to
what they draw, and, like every file here, written atomically (temporary file, then
rename); each ``*_plot`` returns the Figure before it is saved (tests read its data back).
Lengths in the figures are in m (X-Z figure, to scale) and mm (CoG figure).
"""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np
import pinocchio as pin

from amdesign.figfiles import tight_png
from amdesign.formatting import number
from amdesign.io import atomic_write_bytes
from amdesign.robot import Robot
from amdesign.workspace.analysis import WorkspaceResult
from amdesign.workspace.appspace import root_collision_corners
from amdesign.workspace.geometry import YAW_PLANAR, polygons_of, revolve_section

PAPER_COG_SHIFT_M = 0.02
"""The paper's stated maximum CoG shift, m (drawn for comparison)."""


FLAT_WORKSPACE = "the tool tip moves on a surface"
"""What a workspace of zero volume is, in words (the 3-D figure's title, its caption)."""


def _new_figure(size):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=120)
    FigureCanvasAgg(fig)
    return fig


def _save(fig, path: Path) -> Path:
    return atomic_write_bytes(Path(path), tight_png(fig))


def _fill(ax, geom, **kw) -> None:
    first = True
    for poly in polygons_of(geom):
        x, z = poly.exterior.xy
        ax.fill(x, z, label=kw.pop("label", None) if first else None, **kw)
        for hole in poly.interiors:
            hx, hz = hole.xy
            ax.fill(hx, hz, color="white", lw=0)
        first = False


def vehicle_boxes_xz(robot: Robot) -> list[tuple[str, np.ndarray]]:
    """X-Z rectangles [xmin, xmax, zmin, zmax] (m) of the root link's collision geometry:
    the body box, and each rotor disk as a thin bar (its axis-aligned bounding box)."""
    out = []
    for name, pts in root_collision_corners(robot):
        out.append((name, np.array([pts[:, 0].min(), pts[:, 0].max(),
                                    pts[:, 2].min(), pts[:, 2].max()])))
    return out


def arm_polyline(robot: Robot, q) -> np.ndarray:
    """Joint origins and the ee origin at ``q``, (nq+1, 3) m, body frame."""
    pin.framesForwardKinematics(robot.model, robot.data, np.asarray(q, dtype=float))
    pts = [np.asarray(robot.data.oMi[j].translation) for j in range(1, robot.model.njoints)]
    pts.append(np.asarray(robot.data.oMf[robot.ee_frame_id].translation))
    return np.array(pts)


def _wall_line(ax, offset: float, n_b: np.ndarray, **style) -> None:
    """The line p·n_b = offset in the body X-Z plane (n_b the wall normal, body axes)."""
    nx, nz = float(n_b[0]), float(n_b[2])
    norm2 = nx * nx + nz * nz
    if norm2 < 1e-12:
        return
    p0 = offset * np.array([nx, nz]) / norm2
    d = np.array([-nz, nx]) / math.sqrt(norm2)
    seg = np.array([p0 - 5.0 * d, p0 + 5.0 * d])
    ax.plot(seg[:, 0], seg[:, 1], **style)


POSE_LABEL = "contact pose"
"""The key's name for the pose the figures draw (``result.typical_config_rad``): the views
(the report, ``workspace -o``) draw the one contact pose
(:meth:`~amdesign.workspace.result.WorkspaceResult.at_pose`)."""


def xz_figure(result: WorkspaceResult, robot: Robot, path: Path,
              pose_label: str = POSE_LABEL) -> Path:
    """Write :func:`xz_plot` as PNG to ``path``."""
    return _save(xz_plot(result, robot, pose_label), path)


def xz_plot(result: WorkspaceResult, robot: Robot, pose_label: str = POSE_LABEL):
    """The paper's workspace figure: workspace, application space, vehicle, contact pose
    (named ``pose_label`` in the key), and the reach circle about the first joint, all
    inside the axes; the key below them. The body pitch in the title is in rad."""
    from matplotlib.patches import Rectangle

    s = result.summary
    fig = _new_figure((7.5, 7.9))
    # room at the bottom for the key, inside the canvas (a crop of one draw saves it)
    fig.subplots_adjust(bottom=0.17)
    ax = fig.add_subplot(1, 1, 1)
    label = "workspace (X-Z section, yaw 0)" if s.structure == "yaw+planar" \
        else "workspace (X-Z projection)"
    _fill(ax, result.section, color="#9ecae1", alpha=0.6, lw=0, label=label)
    _fill(ax, result.app_section, color="#fd8d3c", alpha=0.9, lw=0, label="application space")
    for k, (_name, (x0, x1, z0, z1)) in enumerate(vehicle_boxes_xz(robot)):
        thin = (z1 - z0) < 0.02
        ax.add_patch(Rectangle((x0, z0), x1 - x0, z1 - z0, fc="#636363" if not thin else
                               "#3182bd", ec="k", lw=0.6, alpha=0.8 if not thin else 0.9,
                               label="vehicle (collision geometry, bounding boxes)"
                               if k == 0 else None))
    app = s.application_space
    # the wall in body axes at the attitude the application space was computed at: the
    # points p with p·n_b = const (a vertical line when level, tilted by the contact pitch)
    n_b = np.asarray(app.wall_normal_body, dtype=float)
    r, (cx, _, cz) = s.reach_max_m, np.asarray(s.reach_origin_m, dtype=float)
    if math.isfinite(r):
        t = np.linspace(0.0, 2.0 * math.pi, 361)
        ax.plot(cx + r * np.cos(t), cz + r * np.sin(t), color="0.45", lw=0.8,
                ls=(0, (1, 2)), label=f"reach {r:.3f} m from the first joint")
    if result.typical_config_rad is not None:
        pts = arm_polyline(robot, result.typical_config_rad)
        ax.plot(pts[:, 0], pts[:, 2], "-o", color="k", lw=2.5, ms=4,
                label=pose_label)
    ax.autoscale_view()
    ax.margins(0.03)
    lims = ax.get_xlim(), ax.get_ylim()
    if result.typical_config_rad is not None:
        _wall_line(ax, float(pts[-1] @ n_b), n_b, color="#756bb1", ls="--", lw=1,
                   label="wall")
    _wall_line(ax, app.tool_tip_x_min_m, n_b, color="#e6550d", ls=":", lw=1,
               label=f"propeller tips + {app.clearance_m * 1000:.0f} mm clearance")
    ax.set_xlim(*lims[0])
    ax.set_ylim(*lims[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m], body frame, towards the wall")
    ax.set_ylabel("z [m], body frame, up")
    pitch = app.body_pitch_rad or 0.0
    ax.set_title(f"{s.robot}: X-Z area {s.xz_area_m2:.3f} m², application "
                 f"{app.area_m2 * 1e4:.1f} cm² at body pitch {pitch:.3f} rad, reach "
                 f"{s.reach_max_m:.3f} m", fontsize=9)
    ax.grid(True, lw=0.3)
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, 0.005), bbox_transform=fig.transFigure,
              ncol=2, fontsize=7, frameon=False)
    return fig


def cog_figure(result: WorkspaceResult, robot: Robot, path: Path,
               max_points: int = 20000) -> Path:
    """Write :func:`cog_plot` as PNG to ``path``."""
    return _save(cog_plot(result, robot, max_points), path)


def cog_plot(result: WorkspaceResult, robot: Robot, max_points: int = 20000):
    """CoM of the whole vehicle over the sweep (top view, mm; every k-th of the kept
    samples, at most ``max_points``) and the shift distribution (every kept sample; the
    title's count is the histogram's)."""
    s = result.summary
    c0 = np.asarray(robot.platform_com_m)
    every = (result.com[:, :2] - c0[:2]) * 1000.0
    n = every.shape[0]
    step = max(1, -(-n // max_points))
    d = every[::step]
    shift = np.hypot(every[:, 0], every[:, 1])
    fig = _new_figure((10.0, 4.5))
    ax = fig.add_subplot(1, 2, 1)
    shown = f"{d.shape[0]} samples, 1 in {step}" if step > 1 else f"{d.shape[0]} samples"
    ax.scatter(d[:, 0], d[:, 1], s=1, c="#3182bd", alpha=0.3,
               label=f"configuration space ({shown})")
    app = result.com[result.app_mask][:, :2]
    if app.size:
        da = (app - c0[:2]) * 1000.0
        ax.scatter(da[:, 0], da[:, 1], s=3, c="#e6550d",
                   label=f"application space ({da.shape[0]})")
    t = np.linspace(0, 2 * math.pi, 200)
    r_max = s.cog_shift_max_m * 1000.0
    ax.plot(r_max * np.cos(t), r_max * np.sin(t), "k-", lw=1, label=f"max {r_max:.1f} mm")
    r_p = PAPER_COG_SHIFT_M * 1000.0
    ax.plot(r_p * np.cos(t), r_p * np.sin(t), "k--", lw=0.8, label="paper: 20 mm")
    ax.set_aspect("equal")
    ax.set_xlabel("CoM x − body CoM x [mm]")
    ax.set_ylabel("CoM y − body CoM y [mm]")
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(True, lw=0.3)
    ax2 = fig.add_subplot(1, 2, 2)
    ax2.hist(shift, bins=60, color="#3182bd", alpha=0.8)
    ax2.axvline(r_max, color="k", lw=1, label=f"max {r_max:.1f} mm (refined)")
    ax2.axvline(r_p, color="k", ls="--", lw=0.8, label="paper: 20 mm")
    ax2.set_xlabel("horizontal CoG shift [mm]")
    ax2.set_ylabel("samples")
    ax2.legend(fontsize=7)
    kept = f"the first {n} of {s.samples} samples" if n < s.samples else f"{n} samples"
    fig.suptitle(f"{s.robot}: whole-vehicle CoG shift over the configuration space "
                 f"({kept})", fontsize=9)
    return fig


def volume_figure(result: WorkspaceResult, robot: Robot, path: Path,
                  max_faces: int = 60_000,
                  point_label: str = "tool tip at the contact pose") -> Path:
    """Write :func:`volume_plot` as PNG to ``path`` (the tool tip named ``point_label``)."""
    return _save(volume_plot(result, robot, max_faces, point_label), path)


def figure_mesh(result: WorkspaceResult, robot: Robot, pixels: int = 300):
    """The workspace surface as a figure of about ``pixels`` across can show it: for a
    yaw + planar arm the section's outline simplified to 1/``pixels`` of its extent (the
    mesh file keeps every vertex), revolved as the mesh is; else the mesh itself."""
    s = result.summary
    section = result.section
    if s.structure != YAW_PLANAR or section.is_empty:
        return result.mesh
    minx, minz, maxx, maxz = section.bounds
    tolerance = max(maxx - minx, maxz - minz) / pixels
    return revolve_section(section.simplify(tolerance), np.asarray(s.reach_origin_m)[:2],
                           float(robot.q_lower[0]), float(robot.q_upper[0]))


def volume_plot(result: WorkspaceResult, robot: Robot, max_faces: int = 60_000,
                point_label: str = "tool tip at the contact pose"):
    """The 3-D workspace (its mesh, m, body frame, as the figure can show it:
    :func:`figure_mesh`) seen from above the wall side, shaded by a fixed light, with the
    typical contact point and the platform's CoM."""
    from matplotlib.ticker import MaxNLocator
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    s = result.summary
    mesh = figure_mesh(result, robot)
    fig = _new_figure((6.6, 5.6))
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    ax.computed_zorder = False  # the markers stay on top of the surface
    if mesh.is_empty or len(mesh.faces) == 0:
        ax.text2D(0.5, 0.5, "no workspace mesh", transform=ax.transAxes, ha="center")
        return fig
    faces = np.asarray(mesh.faces)[:: max(1, len(mesh.faces) // max_faces)]
    tri = np.asarray(mesh.vertices)[faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-12)
    light = np.array([0.4, -0.6, 0.7]) / np.linalg.norm([0.4, -0.6, 0.7])
    shade = 0.35 + 0.65 * np.abs(normal @ light)
    colors = np.c_[np.outer(shade, [0.62, 0.79, 0.88]), np.full(len(tri), 0.85)]
    ax.add_collection3d(Poly3DCollection(tri, facecolors=colors, edgecolors="none",
                                         linewidths=0))
    c0 = np.asarray(robot.platform_com_m)
    ax.scatter(*c0, color="k", s=25, depthshade=False, label="platform CoM")
    point = s.application_space.typical_contact_point_m
    if point is not None:
        ax.scatter(*np.asarray(point), color="#e6550d", s=40, marker="*", depthshade=False,
                   label=point_label)
    lo, hi = np.asarray(mesh.bounds)
    centre, span = (lo + hi) / 2, np.maximum(hi - lo, 0.15 * float(np.max(hi - lo)))
    lo, hi = centre - span / 2, centre + span / 2
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(span)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(3))
    ax.set_xlabel("x [m], towards the wall")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m], up")
    ax.view_init(elev=22, azim=-60)
    ax.legend(loc="upper left", fontsize=7)
    flat = "" if s.volume_m3 else f" ({FLAT_WORKSPACE})"
    ax.set_title(f"{s.robot}: workspace volume {number(s.volume_m3)} m³{flat}",
                 fontsize=10)
    return fig


def write_mesh(result: WorkspaceResult, path: Path) -> Path:
    """The 3-D workspace mesh as STL or GLB (by the suffix), m."""
    path = Path(path)
    kind = path.suffix.lower().lstrip(".")
    data = result.mesh.export(file_type=kind)
    return atomic_write_bytes(path, data if isinstance(data, bytes) else data.encode())


def write_samples(result: WorkspaceResult, path: Path) -> Path:
    """The sample cloud (compressed npz): q (N,nq) rad, p_ee_body (N,3) m, com_body (N,3) m,
    application (N,) bool."""
    buf = io.BytesIO()
    np.savez_compressed(buf, q=result.Q, p_ee_body=result.P, com_body=result.com,
                        application=result.app_mask)
    return atomic_write_bytes(Path(path), buf.getvalue())


def write_all(result: WorkspaceResult, robot: Robot, folder: Path) -> list[Path]:
    """Every file of ``amdesign workspace -o DIR``; returns the paths written."""
    folder = Path(folder)
    return [
        xz_figure(result, robot, folder / "workspace_xz.png"),
        cog_figure(result, robot, folder / "cog_shift.png"),
        volume_figure(result, robot, folder / "workspace_3d.png"),
        write_mesh(result, folder / "workspace.stl"),
        write_mesh(result, folder / "workspace.glb"),
        write_samples(result, folder / "samples.npz"),
    ]
