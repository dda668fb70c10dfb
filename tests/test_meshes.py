"""URDF meshes read once per process (amdesign.meshes): a reload reuses them, a changed
file is read again."""

from __future__ import annotations

import os

import numpy as np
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


def test_a_reload_reuses_the_mesh_and_a_changed_mesh_is_read_again(tmp_path):
    """The cache goes by the file's name and modification time: new bytes under the old
    time are not read (so the mesh was not read again), a new time is."""
    stl = tmp_path / "body.stl"
    trimesh.creation.box(extents=(0.3, 0.3, 0.1)).export(stl)
    (tmp_path / "robot.urdf").write_text(_URDF)
    first = load_robot(tmp_path / "robot.urdf", "tip")
    again = load_robot(tmp_path / "robot.urdf", "tip")
    assert _vertices(first) == _vertices(again) == 8
    np.testing.assert_allclose(again.collision_model.geometryObjects[0].geometry.vertices(),
                               first.collision_model.geometryObjects[0].geometry.vertices())
    written = os.stat(stl).st_mtime
    trimesh.creation.icosphere(subdivisions=1, radius=0.2).export(stl)
    os.utime(stl, (written, written))  # new bytes, the old time: the mesh read before
    assert _vertices(load_robot(tmp_path / "robot.urdf", "tip")) == 8
    later = written + 10.0  # the cache compares whole seconds
    os.utime(stl, (later, later))
    assert _vertices(load_robot(tmp_path / "robot.urdf", "tip")) == 42
