"""The collision meshes of example-robot-data's URDFs read once per process
(amdesign.meshes); a user's meshes read at every load, as before."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
import trimesh

from amdesign.robot import load_robot

_URDF = """<robot name="meshy">
  <link name="body">
    <inertial><mass value="2.0"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><mesh filename="body.stl"/></geometry></collision>
  </link>
  <link name="arm">
    <inertial><origin xyz="0.1 0 0"/><mass value="0.1"/>
      <inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="body"/><child link="arm"/><origin xyz="0.2 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="5" velocity="3"/>
  </joint>
  <link name="tip"/>
  <joint name="tool" type="fixed">
    <parent link="arm"/><child link="tip"/><origin xyz="0.2 0 0"/>
  </joint>
</robot>
"""


def _vertices(robot) -> int:
    (obj,) = [g for g in robot.collision_model.geometryObjects if g.name.startswith("body")]
    return int(obj.geometry.num_vertices)


def test_a_user_s_changed_mesh_is_read_again_even_under_the_old_time(tmp_path):
    """A user's meshes are not cached (coal's cache compares whole seconds): new bytes
    under the old modification time are read."""
    stl = tmp_path / "body.stl"
    trimesh.creation.box(extents=(0.3, 0.3, 0.1)).export(stl)
    (tmp_path / "robot.urdf").write_text(_URDF)
    assert _vertices(load_robot(tmp_path / "robot.urdf", "tip")) == 8
    written = os.stat(stl).st_mtime
    trimesh.creation.icosphere(subdivisions=1, radius=0.2).export(stl)
    os.utime(stl, (written, written))
    assert _vertices(load_robot(tmp_path / "robot.urdf", "tip")) == 42


def test_only_example_robot_data_s_collision_meshes_go_through_the_cache(tmp_path,
                                                                         monkeypatch):
    """The shared loader is given to the collision build of an installed
    example-robot-data URDF, and to nothing else (a user's URDF, any visual build); the
    geometry it gives equals a build without it."""
    import pinocchio as pin

    from amdesign import meshes
    from amdesign.robot import _package_dirs, example_robot_urdf

    borinot = example_robot_urdf("borinot_description/urdf/borinot_flying_arm_2.urdf")
    plain = load_robot(borinot, "flying_arm_2__ee")
    calls = []
    build = pin.buildGeomFromUrdf

    def recorded(model, path, kind, **kwargs):
        calls.append((Path(path).name, kind, kwargs.get("mesh_loader")))
        return build(model, path, kind, **kwargs)

    monkeypatch.setattr(meshes.pin, "buildGeomFromUrdf", recorded)
    cached = load_robot(borinot, "flying_arm_2__ee")
    (tmp_path / "robot.urdf").write_text(_URDF)
    trimesh.creation.box(extents=(0.3, 0.3, 0.1)).export(tmp_path / "body.stl")
    load_robot(tmp_path / "robot.urdf", "tip")
    meshes.geometry_from_urdf(plain.model, borinot, pin.VISUAL, _package_dirs(borinot))
    assert [(name, loader is meshes._LOADER) for name, _, loader in calls] == [
        (borinot.name, True), ("robot.urdf", False), (borinot.name, False)]
    shapes = [(a.geometry, b.geometry) for a, b in zip(
        plain.collision_model.geometryObjects, cached.collision_model.geometryObjects,
        strict=True) if hasattr(a.geometry, "vertices")]
    assert shapes, "borinot has no collision mesh: the cache is not tried"
    for a, b in shapes:
        np.testing.assert_array_equal(np.asarray(a.vertices()), np.asarray(b.vertices()))


_C, _S = np.cos(0.5), np.sin(0.5)


@pytest.mark.parametrize(("scale", "rpy", "extent"), [
    ("0.5 0.5 0.5", "0 0 0", (0.2, 0.1)),
    # scaled in the mesh's own axes (0.2 x 0.4 x 0.05 m, mirrored in y), then turned 0.5 rad
    # about y: the silhouette of that box, not of the turned box scaled in world axes
    ("0.5 -1 0.25", "0 0.5 0", (0.2 * _C + 0.05 * _S, 0.2 * _S + 0.05 * _C)),
])
def test_the_side_view_draws_a_scaled_mesh_at_its_scaled_size(tmp_path, scale, rpy, extent):
    """A mesh given ``scale="…"`` is drawn at its scaled size: coal scales the vertices as
    it loads them, in the mesh's own axes, so the side view must not scale them again (it
    did, in world axes after the rotation: half its size at 0.5, a quarter of the file's)."""
    import matplotlib.pyplot as plt

    from amdesign.report.render import draw_side_view

    trimesh.creation.box(extents=(0.4, 0.4, 0.2)).export(tmp_path / "body.stl")
    scaled = _URDF.replace('<collision><geometry><mesh filename="body.stl"/>',
                           f'<visual><origin rpy="{rpy}"/><geometry><mesh filename="body.stl" '
                           f'scale="{scale}"/></geometry></visual>\n    <collision><geometry>'
                           '<mesh filename="body.stl"/>')
    assert scaled != _URDF
    (tmp_path / "robot.urdf").write_text(scaled)
    robot = load_robot(tmp_path / "robot.urdf", "tip")
    fig, ax = plt.subplots()
    try:
        draw_side_view(robot, np.zeros(robot.nq), ax, frames=False)
        (body,) = [p.get_xy() for p in ax.patches]  # the arm link has no visual
    finally:
        plt.close(fig)
    drawn = body.max(axis=0) - body.min(axis=0)  # x and z, m
    np.testing.assert_allclose(drawn, extent, rtol=0, atol=1e-6)  # STL: float32
