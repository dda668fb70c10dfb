"""An arm URDF on a generated multirotor body: the URDF of a ``[robot] arm_urdf`` design.

The body is the one :mod:`amdesign.urdf` generates from ``[platform]`` (box, motors and
rotor disks, root link ``body``); the arm is every link of the arm URDF below its link
``arm_root`` (default: the arm URDF's root link), fixed to the body by the joint
``arm_mount`` at ``mount_xyz_m`` / ``mount_rpy_rad`` (m, rad, body frame). Links above
``arm_root`` (a ``world`` link, say) are left out. Relative mesh paths are made absolute
(``package://`` paths resolve through the package folders as for any URDF).
"""

from __future__ import annotations

from importlib import metadata
from pathlib import Path

import numpy as np
import yourdfpy
from lxml import etree

from amdesign.design import Design
from amdesign.errors import DesignError
from amdesign.layout import ROOT_LINK, _body_link
from amdesign.robot_source import example_robot_data_dir
from amdesign.urdf import _link, urdf_string
from amdesign.urdf_read import check_urdf_file


def _subtree(urdf: yourdfpy.URDF, root: str) -> set[str]:
    keep, todo = {root}, [root]
    while todo:
        parent = todo.pop()
        for j in urdf.robot.joints:
            if j.parent == parent and j.child not in keep:
                keep.add(j.child)
                todo.append(j.child)
    return keep


def _absolute_meshes(link: yourdfpy.Link, folder: Path, package_dirs: list[Path]) -> None:
    """Mesh paths made absolute: relative ones against ``folder``, ``package://PKG/...``
    ones against the first package folder that holds them (else left as they are)."""
    for item in [*link.visuals, *link.collisions]:
        mesh = item.geometry.mesh if item.geometry is not None else None
        name = mesh.filename if mesh is not None else ""
        if mesh is None:
            continue
        if name.startswith("package://"):
            hits = [d / name[len("package://"):] for d in package_dirs
                    if (d / name[len("package://"):]).is_file()]
            if hits:
                mesh.filename = str(hits[0].resolve())
        elif "://" not in name and not Path(name).is_absolute():
            mesh.filename = str((folder / mesh.filename).resolve())


def composed_urdf_string(design: Design) -> str:
    """URDF text of the design's body with the ``arm_urdf`` arm mounted on it."""
    src = design.robot
    if src is None or src.arm_urdf is None:
        raise DesignError(f"design '{design.name}' has no [robot] arm_urdf to compose")
    path = Path(src.arm_urdf)
    check_urdf_file(path)  # before yourdfpy sees it
    arm = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
    children = {j.child for j in arm.robot.joints}
    roots = [link.name for link in arm.robot.links if link.name not in children]
    root = src.arm_root or (roots[0] if len(roots) == 1 else None)
    names = [link.name for link in arm.robot.links]
    if root is None or root not in names:
        raise DesignError(f"design '{design.name}': robot.arm_root = {src.arm_root!r} is not a "
                          f"link of {path.name}; links are: {', '.join(names[:12])}")
    keep = _subtree(arm, root)
    if ROOT_LINK in keep:
        raise DesignError(f"design '{design.name}': {path.name} has a link named "
                          f"'{ROOT_LINK}', the name of the generated body")
    links = [link for link in arm.robot.links if link.name in keep]
    dirs = [path.parent, path.parent.parent]
    try:
        dirs.append(example_robot_data_dir().parent)
    except metadata.PackageNotFoundError:
        pass
    for link in links:
        _absolute_meshes(link, path.parent, dirs)
    joints = [j for j in arm.robot.joints if j.parent in keep and j.child in keep]
    import pinocchio as pin

    origin = np.eye(4)
    origin[:3, :3] = pin.rpy.rpyToMatrix(*src.mount_rpy_rad)
    origin[:3, 3] = src.mount_xyz_m
    mount = yourdfpy.Joint(name="arm_mount", type="fixed", parent=ROOT_LINK, child=root,
                           origin=origin)
    body = _link(_body_link(design))
    materials = {m.name: m for m in arm.robot.materials}
    for v in body.visuals:
        if v.material is not None:
            materials[v.material.name] = v.material
    robot = yourdfpy.Robot(name=design.name.replace("-", "_"), links=[body, *links],
                           joints=[mount, *joints], materials=list(materials.values()))
    element = yourdfpy.URDF(robot=robot, build_scene_graph=False,
                            load_meshes=False).write_xml()
    etree.indent(element, space="  ")
    return '<?xml version="1.0" encoding="utf-8"?>\n' + etree.tostring(
        element, encoding="unicode") + "\n"





def design_urdf_string(design: Design) -> str:
    """The URDF text a design is analysed with: generated, the ``[robot] urdf`` file as it
    is, or the ``arm_urdf`` arm composed onto the generated body."""
    if design.robot is None:
        return urdf_string(design)
    if design.robot.urdf is not None:
        return Path(design.robot.urdf).read_text(encoding="utf-8")
    return composed_urdf_string(design)
