"""Reading a URDF for Pinocchio: frame names, the checks a third-party URDF must pass,
the root body's inertial.

Used by :mod:`amdesign.robot`; nothing here builds a Robot. :func:`check_urdf_file` is
the gate every URDF from a user passes before any parser that expands declarations or runs
unbounded native code (yourdfpy, urdfdom, Pinocchio, coal) sees it: no entity declarations
or external DTD, at most :data:`MAX_URDF_BYTES`, :data:`MAX_URDF_ELEMENTS` elements,
:data:`MAX_URDF_LINKS` links and as many joints, names of at most :data:`MAX_NAME_CHARS`,
links and joints that form one tree (:mod:`amdesign.urdf_tree`).
"""

from __future__ import annotations

import difflib
import math
from pathlib import Path

import numpy as np
import pinocchio as pin

from amdesign.errors import FrameNotFound, UrdfError
from amdesign.urdf_tree import check_tree

MAX_URDF_BYTES = 4 << 20
"""Largest URDF file read, bytes (4 MiB; example-robot-data's largest, tiago_dual, is
0.2 MiB). A 48 MB URDF kept Pinocchio's parser busy for 37 minutes, deaf to SIGTERM."""
MAX_URDF_ELEMENTS = 50_000
"""Most XML elements of a URDF (tiago_dual has 4,083)."""
MAX_URDF_LINKS = 1_000
"""Most links of a URDF, and most joints (tiago_dual has 130 links): the model, its
geometry and the reduced model are built in native code that no signal interrupts, in a
time that grows with the link count."""
MAX_NAME_CHARS = 200
"""Longest robot, link, joint or referenced name, characters (example-robot-data's longest
is 56)."""

PRISMATIC_JOINTS = frozenset({"JointModelPX", "JointModelPY", "JointModelPZ",
                              "JointModelPrismaticUnaligned"})
"""Pinocchio's sliding joint models (their ``shortname()``)."""


def slides(joint) -> bool:
    """Whether a Pinocchio joint model is prismatic (:data:`PRISMATIC_JOINTS`): its value
    in m and its effort in N."""
    return joint.shortname() in PRISMATIC_JOINTS


def _too_big(path: Path, what: str, count: int, limit: int) -> UrdfError:
    return UrdfError(f"URDF '{path}' has {count} {what}; at most {limit} are read")


def check_urdf_file(path: Path) -> None:
    """Refuse a URDF that no analysis should parse: entity declarations or an external DTD
    (billion laughs, XXE), more than :data:`MAX_URDF_BYTES`, :data:`MAX_URDF_ELEMENTS`
    elements or :data:`MAX_URDF_LINKS` links or joints, a name over
    :data:`MAX_NAME_CHARS` characters, or XML that is not well-formed. Read with a parser
    that resolves nothing and loads nothing from the network. One-line UrdfError naming
    the file, what was found and the limit."""
    from lxml import etree

    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_URDF_BYTES:
            raise UrdfError(f"URDF '{path}' is {size / 2**20:.1f} MiB; at most "
                            f"{MAX_URDF_BYTES >> 20} MiB is read")
        data = path.read_bytes()
    except OSError as err:
        raise UrdfError(f"URDF '{path}' cannot be read: {err.strerror}") from None
    text = data.decode("utf-16") if data[:2] in (b"\xff\xfe", b"\xfe\xff") else \
        data.decode("utf-8", "replace")
    if "<!ENTITY" in text:
        raise UrdfError(f"URDF '{path}' declares XML entities (<!ENTITY ...>); a URDF is "
                        "read without entity declarations: remove them")
    parser = etree.XMLParser(resolve_entities=False, load_dtd=False, no_network=True,
                             huge_tree=False, remove_comments=True, remove_pis=True)
    try:
        root = etree.fromstring(data, parser)
    except etree.XMLSyntaxError as err:
        raise UrdfError(f"URDF '{path}' is not well-formed XML: {str(err).splitlines()[0]}"
                        ) from None
    info = root.getroottree().docinfo
    if info.system_url or info.public_id:
        raise UrdfError(f"URDF '{path}' names an external DTD ({info.doctype}); a URDF is "
                        "read without one: remove the <!DOCTYPE ...> line")
    elements = sum(1 for _ in root.iter())
    if elements > MAX_URDF_ELEMENTS:
        raise _too_big(path, "XML elements", elements, MAX_URDF_ELEMENTS)
    for tag in ("link", "joint"):
        count = len(root.findall(tag))
        if count > MAX_URDF_LINKS:
            raise _too_big(path, f"{tag}s", count, MAX_URDF_LINKS)
    for element in root.iter():
        for attr in ("name", "link", "joint"):
            value = element.get(attr)
            if value is not None and len(value) > MAX_NAME_CHARS:
                raise UrdfError(f"URDF '{path}': a <{element.tag}> {attr} of {len(value)} "
                                f"characters; at most {MAX_NAME_CHARS}")
    _check_values(root, path)
    check_tree(root, path)  # urdfdom crashes on some malformed trees (a link of two parents)


MAX_LINK_MASS_KG = 1e4
"""Largest link mass read, kg (example-robot-data's heaviest link: 116 kg)."""
MAX_INERTIA_KGM2 = 1e4
"""Largest |inertia entry| read, kg·m² (example-robot-data's largest: 9.2)."""
MAX_LENGTH_M = 100.0
"""Largest |coordinate| of an origin and largest geometry size read, m (largest: 1.6)."""

_VALUES = (  # element, attribute, values, (lowest, highest), unit
    ("mass", "value", 1, (0.0, MAX_LINK_MASS_KG), "kg"),
    ("origin", "xyz", 3, (-MAX_LENGTH_M, MAX_LENGTH_M), "m"),
    ("origin", "rpy", 3, (-1e3, 1e3), "rad"),
    ("box", "size", 3, (0.0, MAX_LENGTH_M), "m"),
    ("cylinder", "radius", 1, (0.0, MAX_LENGTH_M), "m"),
    ("cylinder", "length", 1, (0.0, MAX_LENGTH_M), "m"),
    ("sphere", "radius", 1, (0.0, MAX_LENGTH_M), "m"),
    ("mesh", "scale", 3, (-1e3, 1e3), ""),
    ("axis", "xyz", 3, (-1e3, 1e3), ""),
    *(("inertia", k, 1, (-1e-12 if k in ("ixx", "iyy", "izz") else -MAX_INERTIA_KGM2,
                         MAX_INERTIA_KGM2), "kg·m²")
      for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")),
)
"""The numbers of a URDF that must be finite and in range, wherever they appear (a moment
of inertia may be rounding noise below 0, never really negative)."""


def _owner(element) -> str:
    """``link 'NAME'`` or ``joint 'NAME'`` for the element's enclosing link or joint."""
    for parent in element.iterancestors():
        if parent.tag in ("link", "joint"):
            return f"{parent.tag} '{parent.get('name')}'"
    return "the robot"


def _check_values(root, path: Path) -> None:
    """Every number of :data:`_VALUES` finite and in its range; the error quotes the
    element and attribute as written (``link 'l1' <box size="nan 1 1">``)."""
    for tag, attr, count, (lo, hi), unit in _VALUES:
        for element in root.iter(tag):
            text = element.get(attr)
            if text is None:
                continue
            try:
                values = [float(v) for v in text.split()]
            except ValueError:
                values = []
            if len(values) != count or not all(math.isfinite(v) and lo <= v <= hi
                                               for v in values):
                where = f"{_owner(element)} <{tag} {attr}=\"{text[:40]}\">"
                bounds = f"[{max(lo, 0.0) if lo > -1e-9 else lo:g}, {hi:g}] {unit}".rstrip()
                raise UrdfError(f"URDF '{path}': {where}: expected {count} finite "
                                f"number{'s' if count > 1 else ''} in {bounds}")

_FRAME_KINDS = {"link": (pin.FrameType.BODY,),
                "joint": (pin.FrameType.JOINT, pin.FrameType.FIXED_JOINT)}


def resolve_frame(model: pin.Model, name: str) -> int:
    """The id of the frame ``name`` in ``model``: ``link:NAME`` or ``joint:NAME`` pick the
    link or the joint of that name; a bare name shared by a link and a joint means the
    link. Raises :class:`FrameNotFound` (with the nearest names) when there is none."""
    kind, _, bare = name.partition(":") if name.split(":", 1)[0] in _FRAME_KINDS \
        else ("", "", name)
    hits = [i for i, f in enumerate(model.frames) if f.name == bare
            and (not kind or f.type in _FRAME_KINDS[kind])]
    if not hits:
        names = list(dict.fromkeys(f.name for f in model.frames))
        near = difflib.get_close_matches(bare, names, n=5, cutoff=0.4)
        raise FrameNotFound(name, near or names, near=bool(near))
    links = [i for i in hits if model.frames[i].type == pin.FrameType.BODY]
    return links[0] if links else hits[0]


def _pinocchio_xml(urdf, path: Path) -> tuple[str | None, dict[str, str]]:
    """The URDF text as Pinocchio should read it, or None when the file can be read as is,
    and the joints renamed. Every ``continuous`` joint becomes a revolute one over
    [-pi, pi] rad (one configuration value, as the arm analyses need); a joint named like a
    link is renamed ``NAME__joint`` (Pinocchio cannot reduce a model whose frames share a
    name; ``joint:NAME`` still finds it)."""
    links = {link.name for link in urdf.robot.links}
    clash = {j.name for j in urdf.robot.joints if j.name in links}
    if not clash and not any(j.type == "continuous" for j in urdf.robot.joints):
        return None, {}
    import xml.etree.ElementTree as ET

    root = ET.fromstring(path.read_text(encoding="utf-8", errors="replace"))
    renamed = {}
    for joint in root.iter("joint"):
        name = joint.get("name")
        if name in clash and joint.find("parent") is not None:
            renamed[name] = f"{name}__joint"
            joint.set("name", renamed[name])
        if joint.get("type") != "continuous":
            continue
        joint.set("type", "revolute")
        limit = joint.find("limit")
        if limit is None:
            limit = ET.SubElement(joint, "limit", effort="0", velocity="0")
        limit.set("lower", repr(-math.pi))
        limit.set("upper", repr(math.pi))
    return ET.tostring(root, encoding="unicode"), renamed


def _check_axis(urdf, joint_name: str, path: Path) -> None:
    joint = urdf.joint_map.get(joint_name)
    if joint is None or joint.type not in ("revolute", "continuous", "prismatic"):
        return
    axis = np.asarray(joint.axis if joint.axis is not None else [1.0, 0.0, 0.0], dtype=float)
    if not np.all(np.isfinite(axis)) or np.linalg.norm(axis) < 1e-9:
        raise UrdfError(f"URDF '{path}': joint '{joint_name}' has axis {axis.tolist()}; a "
                        "joint axis must be a non-zero vector")


def _check_inertials(path: Path, urdf) -> None:
    """Every link's mass must be a finite number >= 0 and its inertia finite."""
    for link in urdf.robot.links:
        inertial = link.inertial
        if inertial is None or inertial.mass is None:
            continue
        mass = float(inertial.mass)
        if not math.isfinite(mass) or mass < 0.0:
            raise UrdfError(f"URDF '{path}': link '{link.name}' has mass {mass} kg; a mass "
                            "must be a finite number >= 0")
        if inertial.inertia is not None and not np.all(np.isfinite(inertial.inertia)):
            raise UrdfError(f"URDF '{path}': link '{link.name}' has a non-finite inertia")


def _root_inertial(urdf) -> tuple[str, float, np.ndarray, np.ndarray]:
    children = {j.child for j in urdf.robot.joints}
    roots = [link.name for link in urdf.robot.links if link.name not in children]
    if len(roots) != 1:
        raise UrdfError(f"URDF must have exactly one root link, found {roots}")
    root = roots[0]
    link = urdf.link_map[root]
    if link.inertial is None or link.inertial.mass is None:
        return root, 0.0, np.zeros(3), np.zeros((3, 3))
    origin = link.inertial.origin if link.inertial.origin is not None else np.eye(4)
    R = origin[:3, :3]
    inertia = np.asarray(link.inertial.inertia, dtype=float)
    return root, float(link.inertial.mass), origin[:3, 3].copy(), R @ inertia @ R.T


ARM_LIMIT = 100.0
"""Largest |joint limit| of an arm joint, rad (revolute) or m (prismatic); ±1e308 made
the sampled range overflow."""
MAX_EFFORT = 1e6
"""Largest effort limit of an arm joint, N·m or N (the design files' magnitude limit)."""


def check_arm_joints(urdf, model: pin.Model, renamed: dict[str, str], path: Path) -> None:
    """The arm joints of the reduced ``model``: no mimic joint among them or mimicking one
    (Pinocchio would follow it, every analysis here takes one value per joint: refused
    rather than moved wrongly), limits within ±:data:`ARM_LIMIT`, effort in [0,
    :data:`MAX_EFFORT`]. One-line UrdfError naming the joint and the URDF element."""
    back = {v: k for k, v in renamed.items()}
    arm = [back.get(model.names[j], model.names[j]) for j in range(1, model.njoints)]
    for joint in urdf.robot.joints:
        mimic = joint.mimic
        if mimic is not None and (joint.name in arm or mimic.joint in arm):
            raise UrdfError(
                f"URDF '{path}': joint '{joint.name}' <mimic joint=\"{mimic.joint}\">: a "
                "mimic joint on the arm (or mimicking an arm joint) is not followed by the "
                "analyses; remove the <mimic> to analyse it as its own joint, or choose an "
                "end-effector frame before it")
    for k, name in enumerate(arm):
        lo, hi = float(model.lowerPositionLimit[k]), float(model.upperPositionLimit[k])
        unit = "m" if slides(model.joints[k + 1]) else "rad"
        if max(abs(lo), abs(hi)) > ARM_LIMIT:
            raise UrdfError(f"URDF '{path}': joint '{name}' <limit lower=\"{lo:g}\" "
                            f"upper=\"{hi:g}\">: an arm joint's limits lie within "
                            f"[-{ARM_LIMIT:g}, {ARM_LIMIT:g}] {unit}")
        effort = float(model.effortLimit[k])
        if not (math.isfinite(effort) and 0.0 <= effort <= MAX_EFFORT):
            raise UrdfError(f"URDF '{path}': joint '{name}' <limit effort=\"{effort:g}\">: "
                            f"an arm joint's effort lies in [0, {MAX_EFFORT:g}] "
                            f"{'N' if unit == 'm' else 'N·m'}")
