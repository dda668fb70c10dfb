"""The structure a URDF must have before urdfdom (Pinocchio's parser) reads it.

urdfdom crashes the process on some malformed trees (a link that is the child of two
joints: a segmentation fault, exit 139) and says only "does not contain a valid URDF model"
on others (two root links, a revolute joint without ``<limit>``). :func:`check_tree` reads
the element tree :func:`amdesign.urdf_read.check_urdf_file` parsed and refuses, in one
line naming the elements, what urdfdom refuses or dies on:

- a link or joint name used twice;
- a joint without ``type`` or of a type urdfdom does not know (:data:`JOINT_TYPES`);
- a joint without ``<parent link>`` / ``<child link>``, or naming a link the file lacks;
- a link that is the child of two joints (the crash);
- a cycle of joints;
- more than one root link (a link that is no joint's child);
- a revolute or prismatic joint without ``<limit>``, or a ``<limit>`` on any joint without
  ``effort`` or ``velocity`` (urdfdom's rule: ``lower`` and ``upper`` default to 0, a
  continuous joint needs no ``<limit>``, any joint's ``<limit>`` is read).
"""

from __future__ import annotations

import difflib
from pathlib import Path

from amdesign.errors import UrdfError

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
"""The joint types urdfdom reads."""

LIMITED_TYPES = ("revolute", "prismatic")
"""The joint types urdfdom refuses without a ``<limit effort velocity>``."""

TREE = "a URDF is a tree: each link is the child of at most one joint"


def _quoted(names) -> str:
    return ", ".join(f"'{n}'" for n in names)


def _unique(elements, what: str, path: Path) -> list[str]:
    names = [e.get("name") for e in elements]
    seen: set[str] = set()
    for name in names:
        if name is None:
            raise UrdfError(f"URDF '{path}': a <{what}> has no name; every {what} needs one")
        if name in seen:
            raise UrdfError(f"URDF '{path}': {what} '{name}' is defined twice; {what} names "
                            "must be unique")
        seen.add(name)
    return names


def _link_of(joint, role: str, links: set[str], path: Path) -> str:
    """The link the joint's ``<parent>`` or ``<child>`` names, which must exist."""
    element = joint.find(role)
    link = element.get("link") if element is not None else None
    name = joint.get("name")
    if link is None:
        raise UrdfError(f"URDF '{path}': joint '{name}' has no <{role} link=\"...\">; every "
                        "joint names its parent and its child link")
    if link not in links:
        near = difflib.get_close_matches(link, sorted(links), n=3, cutoff=0.5)
        hint = f" (nearest: {_quoted(near)})" if near else ""
        raise UrdfError(f"URDF '{path}': joint '{name}' <{role} link=\"{link}\">: the file has "
                        f"no link '{link}'{hint}")
    return link


def _check_limit(joint, kind: str, path: Path) -> None:
    name = joint.get("name")
    need = ("a revolute or prismatic joint needs <limit lower=\"…\" upper=\"…\" effort=\"…\" "
            "velocity=\"…\"> (rad or m; N·m or N; rad/s or m/s; a continuous joint needs none)")
    limit = joint.find("limit")
    if limit is None:
        if kind in LIMITED_TYPES:
            raise UrdfError(f"URDF '{path}': {kind} joint '{name}' has no <limit>; {need}")
        return
    missing = [a for a in ("effort", "velocity") if limit.get(a) is None]
    if missing:  # urdfdom reads any joint's <limit>, and refuses one without these
        fix = (need if kind in LIMITED_TYPES else
               f"a {kind} joint needs no <limit>: remove it, or give it effort and velocity")
        raise UrdfError(f"URDF '{path}': {kind} joint '{name}' <limit> has no "
                        f"{' or '.join(missing)}; {fix}")


def _cycle(start: str, parent_of: dict[str, tuple[str, str]]) -> list[str]:
    """The joints of the cycle reached by following parents up from ``start`` (a link no
    root reaches: with at most one parent per link, its ancestors end in a cycle)."""
    order: list[str] = []
    link = start
    while link not in order:
        order.append(link)
        link = parent_of[link][1]
    loop = order[order.index(link):]
    return [parent_of[k][0] for k in reversed(loop)]


def check_tree(root, path: Path) -> None:
    """Refuse a URDF whose links and joints do not form one tree with one root, or whose
    revolute / prismatic joints lack what urdfdom needs (the module's list). ``root``: the
    ``<robot>`` element (lxml or ElementTree). One-line UrdfError naming the elements."""
    link_names = _unique(root.findall("link"), "link", path)
    joints = root.findall("joint")
    _unique(joints, "joint", path)
    links = set(link_names)
    parent_of: dict[str, tuple[str, str]] = {}  # child link -> (joint, parent link)
    children: dict[str, list[str]] = {}
    for joint in joints:
        name, kind = joint.get("name"), joint.get("type")
        if kind not in JOINT_TYPES:
            got = "has no type" if kind is None else f"has type '{kind}'"
            raise UrdfError(f"URDF '{path}': joint '{name}' {got}; a joint's type is one of "
                            + ", ".join(JOINT_TYPES))
        parent = _link_of(joint, "parent", links, path)
        child = _link_of(joint, "child", links, path)
        if child in parent_of:
            raise UrdfError(f"URDF '{path}': link '{child}' is the child of two joints, "
                            f"'{parent_of[child][0]}' and '{name}'; {TREE}")
        parent_of[child] = (name, parent)
        children.setdefault(parent, []).append(child)
        _check_limit(joint, kind, path)
    roots = [n for n in link_names if n not in parent_of]
    size: dict[str, int] = {}  # links of each root's tree
    reached: set[str] = set()
    for r in roots:
        stack = [r]
        while stack:
            link = stack.pop()
            reached.add(link)
            size[r] = size.get(r, 0) + 1
            stack.extend(children.get(link, []))
    if len(reached) < len(link_names):
        start = next(n for n in link_names if n not in reached)
        loop = _cycle(start, parent_of)
        if len(loop) == 1:
            raise UrdfError(f"URDF '{path}': joint '{loop[0]}' has link '{start}' as its "
                            "parent and its child; a URDF is a tree: no joint leads back to "
                            "the link it starts from")
        raise UrdfError(f"URDF '{path}': joints {_quoted(loop)} form a cycle (each one's "
                        "child is the next one's parent); a URDF is a tree: no chain of "
                        "joints leads back to the link it starts from")
    if len(roots) > 1:
        main = max(roots, key=lambda r: size[r])  # the first of the largest trees
        extra = [r for r in roots if r != main]
        raise UrdfError(f"URDF '{path}': link{'s' if len(extra) > 1 else ''} {_quoted(extra)} "
                        f"{'are' if len(extra) > 1 else 'is'} the child of no joint besides "
                        f"the root link '{main}'; a URDF has one root link: attach "
                        f"{'them' if len(extra) > 1 else 'it'} by a joint or remove "
                        f"{'them' if len(extra) > 1 else 'it'}")
