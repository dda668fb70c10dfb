"""The live 3-D viewer (``amdesign view``): a viser server with joint sliders, the tool
frame, the CoM and the contact equilibrium pitch, updated as the joints move.

:func:`readout` is the numbers shown for one configuration (pure, no viser);
:class:`LiveViewer` puts the URDF (viser's ``ViserUrdf``, yourdfpy), the workspace point
cloud, the application space and the rotor disks on a viser server bound to loopback.
viser is imported only here, and only when a viewer starts. Body frame, SI units;
the sliders are in degrees (revolute) or millimetres (prismatic).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from amdesign.equilibrium import contact_equilibrium
from amdesign.errors import AmdesignError
from amdesign.report.scene import _load_urdf, painted, point_cloud, rotor_disks, section_slab
from amdesign.robot import Robot
from amdesign.task import Task

LOOPBACK = "127.0.0.1"
"""The only address the live viewer listens on."""


@dataclass(frozen=True)
class Readout:
    """What the viewer shows for one arm configuration (body frame, SI).

    Attributes:
        config_rad: the arm configuration, rad.
        ee_position_m: tool-tip (end-effector frame origin) position, m.
        ee_rotation: its rotation matrix (3, 3).
        com_m: whole-vehicle centre of mass, m.
        pitch_rad, T1_N, T2_N: contact equilibrium at the design's desired force and
            friction (:func:`amdesign.fullsystem.planar.statics.equilibrium`), None when the
            planar model does not apply at this configuration (``note`` says why).
        force_N: the contact force the equilibrium holds, N.
    """

    config_rad: np.ndarray
    ee_position_m: np.ndarray
    ee_rotation: np.ndarray
    com_m: np.ndarray
    pitch_rad: float | None
    T1_N: float | None
    T2_N: float | None
    force_N: float
    note: str = ""

    def markdown(self) -> str:
        """The readout as a short Markdown block for the viewer's panel."""
        p, c = self.ee_position_m * 1000, self.com_m * 1000
        lines = [f"**tool tip** ({p[0]:.0f}, {p[1]:.0f}, {p[2]:.0f}) mm",
                 f"**CoM** ({c[0]:.1f}, {c[1]:.1f}, {c[2]:.1f}) mm"]
        if self.pitch_rad is None:
            lines.append(f"**equilibrium pitch** — ({self.note})")
        else:
            lines.append(f"**equilibrium pitch** {math.degrees(self.pitch_rad):.2f}° at "
                         f"F = {self.force_N:g} N; T1 {self.T1_N:.2f} N, T2 {self.T2_N:.2f} N")
        return "  \n".join(lines)


def readout(robot: Robot, task: Task, q) -> Readout:
    """Tool frame, CoM and the contact equilibrium (:mod:`amdesign.equilibrium`) of
    ``robot`` pressing ``task`` at configuration ``q`` (rad)."""
    q = robot.require_within_limits(q)
    M = robot.ee_placement(q)
    force = float(task.force_N)
    pitch = T1 = T2 = None
    note = ""
    try:
        eq = contact_equilibrium(robot, task, q)
    except AmdesignError as err:
        note = str(err)
    else:
        pitch, T1, T2 = eq.pitch_rad, eq.T1_N, eq.T2_N
    return Readout(q, np.asarray(M.translation).copy(), np.asarray(M.rotation).copy(),
                   robot.com(q), pitch, T1, T2, force, note)


def pitch_wxyz(pitch_rad: float) -> tuple[float, float, float, float]:
    """Quaternion (w, x, y, z) of a rotation by ``pitch_rad`` about +y (tilts body z
    towards the wall, +x)."""
    return (math.cos(pitch_rad / 2), 0.0, math.sin(pitch_rad / 2), 0.0)


def rotation_wxyz(R: np.ndarray) -> tuple[float, float, float, float]:
    """Quaternion (w, x, y, z) of a rotation matrix."""
    import pinocchio as pin

    q = pin.Quaternion(np.asarray(R, dtype=float))
    return (q.w, q.x, q.y, q.z)


def _slider_units(robot: Robot, j: int) -> tuple[str, float]:
    """Label suffix and factor from SI to slider units for joint ``j``."""
    if robot.joint_units.prismatic[j]:
        return "mm", 1000.0
    return "°", 180.0 / math.pi


class LiveViewer:
    """A viser server showing ``robot``; :meth:`set_config` moves the arm and updates
    the readouts (the sliders call it); ``task`` is the task whose contact equilibrium the
    readout shows. ``workspace`` is the
    :class:`~amdesign.workspace.analysis.WorkspaceResult` whose points and application
    space are drawn."""

    def __init__(self, robot: Robot, task: Task, workspace, q0, port: int = 8080,
                 max_points: int = 20_000, seed: int = 0) -> None:
        import viser
        from viser.extras import ViserUrdf

        self.robot, self.task = robot, task
        self.server = viser.ViserServer(host=LOOPBACK, port=port, verbose=False)
        self.server.scene.set_up_direction("+z")
        # plain lights, no environment map or shadows: cheap to draw on software WebGL
        self.server.scene.configure_environment_map(None)
        self.server.scene.configure_default_lights(True, cast_shadow=False)
        self.server.scene.add_light_ambient("/lights/ambient", intensity=1.0)
        for name, where in (("key", (-1.0, -2.0, 2.0)), ("fill", (2.0, 1.0, -0.5))):
            self.server.scene.add_light_directional(f"/lights/{name}", intensity=1.5,
                                                    position=where, cast_shadow=False)
        reach = float(np.linalg.norm(workspace.P, axis=1).max()) if len(workspace.P) else 1.0
        self.server.initial_camera.look_at = (0.5 * reach, 0.0, 0.0)
        self.server.initial_camera.position = (0.7 * reach, -1.8 * reach, 0.9 * reach)
        self.server.initial_camera.up = (0.0, 0.0, 1.0)
        scene, gui = self.server.scene, self.server.gui
        self.vehicle = scene.add_frame("/vehicle", show_axes=False)
        urdf = _load_urdf(robot)
        self.urdf = ViserUrdf(self.server, urdf, root_node_name="/vehicle")
        self.urdf_joints = list(self.urdf.get_actuated_joint_names())
        self.tool = scene.add_frame("/vehicle/tool", axes_length=0.06, axes_radius=0.003)
        self.com = scene.add_icosphere("/vehicle/com", radius=0.012, color=(240, 140, 10))
        pts = workspace.P
        ws_cloud = point_cloud(pts, (60, 110, 220, 255), max_points, seed)
        self.workspace = scene.add_point_cloud(
            "/vehicle/workspace", np.asarray(ws_cloud.vertices), (60, 110, 220),
            point_size=0.004, visible=False)
        app_parts = []
        app_pts = pts[workspace.app_mask]
        if len(app_pts):
            app_parts.append(scene.add_point_cloud(
                "/vehicle/application_space/points", app_pts.astype(np.float32), (20, 150, 60),
                point_size=0.006))
        slab = section_slab(workspace.app_section)
        if slab is not None:
            app_parts.append(scene.add_mesh_trimesh(
                "/vehicle/application_space/section", painted(slab, (0.1, 0.65, 0.3, 0.55)),
                cast_shadow=False))
        self.application = app_parts
        # thicker than the URDF's own disks, which viser draws opaque, so these show
        self.disks = [scene.add_mesh_trimesh(f"/vehicle/rotor_disks/{i + 1}",
                                             painted(disk, (0.85, 0.2, 0.2, 0.4), True),
                                             cast_shadow=False)
                      for i, disk in enumerate(rotor_disks(robot, thickness_m=0.016))]

        with gui.add_folder("Joints"):
            self.sliders = []
            for j, name in enumerate(robot.joint_names):
                unit, k = _slider_units(robot, j)
                # limits rounded inwards to 0.1 unit, so a slider never leaves them
                lo = math.ceil(float(robot.q_lower[j]) * k * 10 - 1e-6) / 10
                hi = math.floor(float(robot.q_upper[j]) * k * 10 + 1e-6) / 10
                s = gui.add_slider(f"{name} ({unit})", min=lo, max=hi, step=0.1,
                                   initial_value=round(float(np.clip(q0[j] * k, lo, hi)), 1))
                s.on_update(lambda _event: self._from_sliders())
                self.sliders.append((s, k))
        with gui.add_folder("Show"):
            self.show_workspace = gui.add_checkbox("workspace points", False)
            self.show_application = gui.add_checkbox("application space", True)
            self.show_disks = gui.add_checkbox("rotor disks", True)
            self.tilt = gui.add_checkbox("tilt by the equilibrium pitch", True)
        self.show_workspace.on_update(
            lambda _e: setattr(self.workspace, "visible", self.show_workspace.value))
        self.show_application.on_update(lambda _e: self._show(self.application,
                                                              self.show_application.value))
        self.show_disks.on_update(lambda _e: self._show(self.disks, self.show_disks.value))
        self.tilt.on_update(lambda _e: self._from_sliders())
        self.panel = gui.add_markdown("")
        self.last: Readout | None = None
        self.set_config(np.asarray(q0, dtype=float))

    @property
    def port(self) -> int:
        """The port the server listens on (viser moves on when the asked one is taken)."""
        return int(self.server.get_port())

    @property
    def url(self) -> str:
        return f"http://{LOOPBACK}:{self.port}"

    @staticmethod
    def _show(handles: list, visible: bool) -> None:
        for h in handles:
            h.visible = visible

    def _from_sliders(self) -> None:
        q = np.array([s.value / k for s, k in self.sliders])
        self.set_config(np.clip(q, self.robot.q_lower, self.robot.q_upper))

    def set_config(self, q: np.ndarray) -> Readout:
        """Move the arm to ``q`` (rad) and refresh the tool frame, CoM, pitch and panel."""
        r = readout(self.robot, self.task, q)
        cfg = dict(zip(self.robot.joint_names, r.config_rad, strict=True))
        self.urdf.update_cfg(np.array([cfg.get(n, 0.0) for n in self.urdf_joints]))
        self.tool.position = r.ee_position_m
        self.tool.wxyz = rotation_wxyz(r.ee_rotation)
        self.com.position = r.com_m
        tilt = r.pitch_rad if (self.tilt.value and r.pitch_rad is not None) else 0.0
        self.vehicle.wxyz = pitch_wxyz(tilt)
        self.panel.content = r.markdown()
        self.last = r
        return r

    def stop(self) -> None:
        """Stop the server."""
        self.server.stop()
