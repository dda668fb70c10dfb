"""Design -> URDF text: the layout (:mod:`amdesign.layout`) written with yourdfpy.

The URDF is the design's output form (``amdesign urdf``, the report's ``robot.urdf``, any
other tool); the analyses build their Pinocchio model from the same layout directly
(:mod:`amdesign.model`). Each link's inertial is the closed-form sum of its primitives.
yourdfpy and lxml are imported here only, when a URDF is written.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import yourdfpy
from lxml import etree

from amdesign.design import Design
from amdesign.errors import DesignError
from amdesign.io import atomic_write_text
from amdesign.layout import (  # noqa: F401  (names re-exported for callers of urdf)
    ARM_JOINTS,
    EE_FRAME,
    ROOT_LINK,
    ROTOR_DISK_THICKNESS_M,
    LinkSpec,
    Shape,
    design_layout,
)


def _geometry(shape: Shape) -> yourdfpy.Geometry:
    if shape.kind == "box":
        return yourdfpy.Geometry(box=yourdfpy.Box(size=np.asarray(shape.size, dtype=float)))
    radius, length = shape.size
    return yourdfpy.Geometry(cylinder=yourdfpy.Cylinder(radius=radius, length=length))


def _material(material) -> yourdfpy.Material | None:
    if material is None:
        return None
    name, rgba = material
    return yourdfpy.Material(name=name, color=yourdfpy.Color(rgba=np.asarray(rgba, dtype=float)))


def _link(spec: LinkSpec) -> yourdfpy.Link:
    inertial = None
    if spec.parts:
        mass, com, inertia = spec.inertial()
        origin = np.eye(4)
        origin[:3, 3] = com
        inertial = yourdfpy.Inertial(origin=origin, mass=mass, inertia=inertia)
    return yourdfpy.Link(
        name=spec.name, inertial=inertial,
        visuals=[yourdfpy.Visual(name=v.name, origin=v.origin, geometry=_geometry(v),
                                 material=_material(v.material)) for v in spec.visuals],
        collisions=[yourdfpy.Collision(name=c.name, origin=c.origin, geometry=_geometry(c))
                    for c in spec.collisions],
    )


def _joint(j) -> yourdfpy.Joint:
    if j.type == "fixed":
        return yourdfpy.Joint(name=j.name, type="fixed", parent=j.parent, child=j.child,
                              origin=j.origin)
    return yourdfpy.Joint(
        name=j.name, type=j.type, parent=j.parent, child=j.child, origin=j.origin,
        axis=np.asarray(j.axis, dtype=float),
        limit=yourdfpy.Limit(effort=j.effort, velocity=j.velocity, lower=j.lower,
                             upper=j.upper),
    )


def build_urdf(design: Design) -> yourdfpy.URDF:
    """Build the yourdfpy URDF of a design (root ``body``, tool frame ``ee``)."""
    layout = design_layout(design)
    links = [_link(spec) for spec in layout.links]
    materials = {}
    for link in links:
        for v in link.visuals:
            if v.material is not None:
                materials[v.material.name] = v.material
    robot = yourdfpy.Robot(name=layout.name, links=links,
                           joints=[_joint(j) for j in layout.joints],
                           materials=list(materials.values()))
    return yourdfpy.URDF(robot=robot, build_scene_graph=False, load_meshes=False)


def _round_floats(text: str) -> str:
    """Round every float to 12 significant digits (noise below 1e-15 to 0): a stable file."""

    def fmt(m: re.Match) -> str:
        v = float(m.group(0))
        return "0" if abs(v) < 1e-15 else f"{v:.12g}"

    return re.sub(r"-?\d+\.\d+(?:[eE][-+]?\d+)?|-?\d+[eE][-+]?\d+", fmt, text)


def _check_finite(design: Design, xml: str) -> None:
    """A design whose numbers give a NaN or infinite mass, inertia or pose is an error."""
    bad = re.search(r'<(\w+)[^<>]*"[^"]*\b(?:nan|inf)\b', xml, re.IGNORECASE)
    if bad:
        raise DesignError(
            f"design '{design.name}': its dimensions give a non-finite value in the URDF "
            f"(<{bad.group(1)}>); check the lengths, masses and tube sizes"
        )


def urdf_string(design: Design) -> str:
    """The design's URDF as indented XML text, numbers rounded to 12 significant digits."""
    element = build_urdf(design).write_xml()
    etree.indent(element, space="  ")
    body = etree.tostring(element, encoding="unicode")
    _check_finite(design, body)
    return '<?xml version="1.0" encoding="utf-8"?>\n' + _round_floats(body) + "\n"


def write_urdf(design: Design, path: str | Path) -> Path:
    """Write the design's URDF atomically (temporary file, then rename); returns the path."""
    return atomic_write_text(Path(path), urdf_string(design))
