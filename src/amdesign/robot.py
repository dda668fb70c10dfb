"""URDF -> Robot: the Pinocchio model of a multirotor with a serial arm.

The root link of the URDF is the multirotor body; the model has a fixed base at
the body frame, so "world" in Pinocchio is the body frame with the body level.
Joints that are not on the chain from the root to the end-effector frame are
locked at their neutral value (``buildReducedModel``), so ``model.nq`` is the
arm's joint count.

Pinocchio leaves the root body out of ``centerOfMass`` and ``data.mass[0]`` on a
fixed-base model; :meth:`Robot.total_mass_kg`, :meth:`Robot.com` and
:meth:`Robot.inertia_about_com` add it back (tests check them against a
free-flyer model of the same URDF).

A design's robot is built in memory (:mod:`amdesign.model`, no URDF text, no yourdfpy or
trimesh); its URDF file is written by an explicit :meth:`Robot.urdf_file` (the 3-D
model, the report, the viewer) or :meth:`Robot.write_urdf`; reading :attr:`Robot.urdf_path`
writes nothing. yourdfpy is imported only to read a third-party URDF.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
import pinocchio as pin

from amdesign.design import Design, default_design
from amdesign.errors import AmdesignError, ConfigurationError, DesignError, UrdfError
from amdesign.formatting import JointUnits
from amdesign.gravity import set_gravity
from amdesign.io import atomic_write_text, captured_native_stderr, note_input, safe_file_name
from amdesign.layout import EE_FRAME, design_layout
from amdesign.meshes import geometry_from_urdf
from amdesign.model import build_model
from amdesign.robot_source import example_robot_data_dir, example_robot_urdf  # noqa: F401
from amdesign.urdf_cache import cached_urdf
from amdesign.urdf_read import (
    _check_axis,
    _check_inertials,
    _pinocchio_xml,
    _root_inertial,
    check_arm_joints,
    check_urdf_file,
    resolve_frame,
    slides,
)

MAX_ARM_JOINTS = 100
"""Most joints of the arm chain (root to the end-effector frame). Measured on a 100-joint
planar chain: ``workspace`` peaks at 0.39 GB, ``size`` at 0.48 GB, ``report`` at 0.68 GB;
Pinocchio's data alone takes 0.5 GB at 200 joints and 4 GB at 400."""


def _package_dirs(urdf_path: Path) -> list[str]:
    dirs = [str(urdf_path.parent), str(urdf_path.parent.parent)]
    from importlib import metadata

    try:
        dirs.append(str(example_robot_data_dir().parent))
    except metadata.PackageNotFoundError:
        pass
    return dirs


@dataclass(frozen=True)
class Robot:
    """A multirotor-with-arm model: Pinocchio model, data, collision geometry, frames.

    Frozen: a field is never reassigned (a variant is a new Robot, :func:`dataclasses.replace`);
    ``data`` and ``collision_data`` are Pinocchio's work buffers, written by every
    computation, and ``source_urdf`` is filled once by :meth:`urdf_file` (the file the
    robot already stands for, written on first need).

    Attributes:
        name: robot name (design name or URDF robot name).
        urdf_path: the URDF it was built from (a design's robot: written to the cache by
            :meth:`urdf_file`; ``source_urdf`` is None until then).
        model, data: Pinocchio model (fixed base at the body frame) and its data.
        collision_model, collision_data: Pinocchio geometry model (coal) and data.
        ee_frame: end-effector frame name; ``ee_frame_id`` its Pinocchio id.
        joint_names: the arm's joints, root to tip; one configuration entry each.
        q_lower, q_upper: joint limits, rad (m at a prismatic joint: :attr:`joint_units`).
        effort_limit_Nm: joint effort limits from the URDF, N·m (N at a prismatic joint).
        root_link: name of the multirotor body link.
        platform_mass_kg, platform_com_m, platform_inertia_kgm2: the root link's own
            inertial from the URDF (body frame; inertia about its CoM).
        design: the design that supplies platform limits and contact parameters
            (the default design when a bare URDF is analysed).
        from_design: True when the URDF was generated from ``design`` (servos known).
        source_note: one line saying which platform limits and task a bare URDF borrowed
            and from where (empty when the URDF comes with its own design).
        pinocchio_xml: the rewritten URDF text Pinocchio read, or None (see the field).
        fitted_servos: catalogue servos fitted to a bare URDF's joints (root to tip; what
            :func:`amdesign.sizing.selection.with_servos` makes: their ratings, not the
            URDF's effort limits, rate the joints), or None.
    """

    name: str
    source_urdf: Path | None
    model: pin.Model
    data: pin.Data
    collision_model: pin.GeometryModel
    collision_data: pin.GeometryData
    ee_frame: str
    ee_frame_id: int
    joint_names: list[str]
    q_lower: np.ndarray
    q_upper: np.ndarray
    effort_limit_Nm: np.ndarray
    root_link: str
    platform_mass_kg: float
    platform_com_m: np.ndarray
    platform_inertia_kgm2: np.ndarray
    design: Design
    from_design: bool
    source_note: str = ""
    pinocchio_xml: str | None = field(default=None, repr=False)
    """The URDF text Pinocchio was given when the file needed rewriting (continuous joints,
    a joint named like a link); None when the file is read as it is."""
    fitted_servos: tuple[str, ...] | None = None

    @property
    def urdf_path(self) -> Path:
        """The URDF file of this robot (reading it writes nothing): the file it was loaded
        from, or the design's once :meth:`urdf_file` has written it; AmdesignError before
        that."""
        if self.source_urdf is None:
            raise AmdesignError(f"robot '{self.name}': its URDF file is not written yet "
                                "(Robot.urdf_file() writes it)")
        return self.source_urdf

    def urdf_file(self) -> Path:
        """The URDF file of this robot, written when needed: the file it was loaded from, or
        the design's URDF in the cache (:func:`design_urdf_file`; the same text is the same
        file), remembered as :attr:`source_urdf`."""
        if self.source_urdf is None:
            # the memo of a file the robot stands for; its value is unchanged
            object.__setattr__(self, "source_urdf", design_urdf_file(self.design))
        return self.source_urdf

    def write_urdf(self, path: str | Path) -> Path:
        """Write this robot's URDF to ``path`` (atomic; the robot is unchanged): the file it
        was loaded from, copied, or the design's URDF text."""
        if self.source_urdf is not None:
            text = Path(self.source_urdf).read_text(encoding="utf-8")
        else:
            from amdesign.urdf import urdf_string  # lazy: yourdfpy (heavy), only to write a URDF

            text = urdf_string(self.design)
        return atomic_write_text(Path(path), text)

    @cached_property
    def joint_units(self) -> JointUnits:
        """Each arm joint's units: a prismatic joint's value is in m and its effort (load,
        rating) in N; a revolute (or continuous) joint's in rad and N·m."""
        return JointUnits(tuple(self.joint_names),
                          tuple(slides(self.model.joints[j])
                                for j in range(1, self.model.njoints)))

    @property
    def nq(self) -> int:
        """Number of arm joints (configuration size)."""
        return self.model.nq

    def check_q(self, q, name: str = "configuration") -> np.ndarray:
        """Validate a configuration (size and finiteness); returns it as float array, rad."""
        arr = np.asarray(q, dtype=float).reshape(-1)
        if arr.size != self.nq:
            raise ConfigurationError(
                f"{name}: expected {self.nq} joint values ({', '.join(self.joint_names)}), "
                f"got {arr.size}"
            )
        if not np.all(np.isfinite(arr)):
            raise ConfigurationError(f"{name}: joint values must be finite numbers, got {arr}")
        return arr

    def within_limits(self, q, tol: float = 1e-9) -> bool:
        """True when every joint is inside its limits (rad)."""
        q = np.asarray(q, dtype=float)
        return bool(np.all(q >= self.q_lower - tol) and np.all(q <= self.q_upper + tol))

    def require_within_limits(self, q, name: str = "configuration") -> np.ndarray:
        """:meth:`check_q`, and raise ConfigurationError when a joint is outside its limits."""
        q = self.check_q(q, name)
        if not self.within_limits(q):
            raise ConfigurationError(
                f"{name} {np.round(q, 4).tolist()} {self.joint_units.values_after} is outside the "
                "joint limits "
                f"[{np.round(self.q_lower, 4).tolist()}, {np.round(self.q_upper, 4).tolist()}]"
            )
        return q

    def total_mass_kg(self) -> float:
        """Whole-vehicle mass, kg: every body of the model including the root body."""
        return float(sum(inertia.mass for inertia in self.model.inertias))

    @property
    def arm_mass_kg(self) -> float:
        """Mass of everything that is not the root link's own inertial, kg."""
        return self.total_mass_kg() - self.platform_mass_kg

    def composite_inertia(self, q) -> pin.Inertia:
        """Whole-vehicle spatial inertia at ``q`` in the body frame (root body included)."""
        q = self.check_q(q)
        pin.forwardKinematics(self.model, self.data, q)
        total = self.model.inertias[0].copy()
        for j in range(1, self.model.njoints):
            total += self.data.oMi[j].act(self.model.inertias[j])
        return total

    def com(self, q) -> np.ndarray:
        """Whole-vehicle centre of mass in the body frame at ``q``, m (root body included)."""
        return np.array(self.composite_inertia(q).lever)

    def inertia_about_com(self, q) -> np.ndarray:
        """Whole-vehicle rotational inertia about its CoM, body axes, kg·m²."""
        return np.array(self.composite_inertia(q).inertia)

    def ee_placement(self, q) -> pin.SE3:
        """End-effector pose in the body frame at ``q``."""
        q = self.check_q(q)
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self.ee_frame_id].copy()

    def joint_placement(self, q, joint_name: str) -> pin.SE3:
        """Pose of a joint frame in the body frame at ``q``."""
        q = self.check_q(q)
        pin.forwardKinematics(self.model, self.data, q)
        return self.data.oMi[self.model.getJointId(joint_name)].copy()

    def neutral(self) -> np.ndarray:
        """The neutral configuration clipped into the joint limits, rad."""
        return np.clip(pin.neutral(self.model), self.q_lower, self.q_upper)


def load_robot(
    urdf_path: str | Path,
    ee_frame: str,
    design: Design | None = None,
    from_design: bool = False,
    name: str | None = None,
    source_note: str = "",
) -> Robot:
    """Build a :class:`Robot` from a URDF file and the name of its end-effector frame.

    Raises :class:`UrdfError` when the file is missing or not a valid URDF, and
    :class:`FrameNotFound` when the frame does not exist.
    """
    path = Path(urdf_path)
    if path.is_dir():  # '' on the command line arrives as '.'
        raise UrdfError(f"URDF file '{path}' is a folder; give a URDF file")
    if not path.is_file():
        raise UrdfError(f"URDF file '{path}' does not exist")
    note_input(path)
    check_urdf_file(path)  # before yourdfpy, urdfdom and Pinocchio see it
    with captured_native_stderr() as native:
        try:
            return _load_robot(path, ee_frame, design, from_design, name, source_note)
        except UrdfError:
            raise
        except (RuntimeError, ValueError) as err:  # what urdfdom or coal raised
            detail = native[0] if native else " ".join(str(err).split())
            raise UrdfError(f"URDF '{path}' cannot be loaded: {detail}") from None


def _load_robot(path: Path, ee_frame: str, design: Design | None, from_design: bool,
                name: str | None = None, source_note: str = "") -> Robot:
    import yourdfpy  # lazy: only third-party URDFs are parsed (design robots: build_model)

    try:
        urdf = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
    except Exception as err:  # yourdfpy raises many kinds on malformed files
        raise UrdfError(f"URDF '{path}' cannot be parsed: {str(err).splitlines()[0]}") from None
    if urdf.robot is None or not urdf.robot.links:
        raise UrdfError(f"URDF '{path}' has no links")
    _check_inertials(path, urdf)
    pkg = _package_dirs(path)
    xml, renamed = _pinocchio_xml(urdf, path)
    try:
        full = pin.buildModelFromUrdf(str(path)) if xml is None else pin.buildModelFromXML(xml)
    except (RuntimeError, ValueError) as err:
        raise UrdfError(f"URDF '{path}' cannot be loaded by Pinocchio: {err}") from None
    kind, _, bare = ee_frame.partition(":")
    wanted = f"joint:{renamed[bare]}" if kind == "joint" and bare in renamed else ee_frame
    frame = full.frames[resolve_frame(full, wanted)]
    chain = []
    j = frame.parentJoint
    while j > 0:
        chain.append(j)
        j = full.parents[j]
    chain.reverse()
    if not chain:
        raise UrdfError(f"frame '{ee_frame}' is fixed to the root link: no arm joints move it")
    if len(chain) > MAX_ARM_JOINTS:
        raise UrdfError(f"URDF '{path}': the arm to frame '{ee_frame}' has {len(chain)} joints; "
                        f"at most {MAX_ARM_JOINTS} are analysed (Pinocchio's data of a chain "
                        "grows with the cube of its joint count: 0.5 GB at 200)")
    for j in chain:
        if full.nqs[j] != 1 or full.nvs[j] != 1:
            raise UrdfError(
                f"joint '{full.names[j]}' has {full.nqs[j]} configuration values; only 1-DoF "
                "revolute, continuous or prismatic joints are supported on the arm chain"
            )
        _check_axis(urdf, {v: k for k, v in renamed.items()}.get(full.names[j], full.names[j]),
                    path)
    lock = [j for j in range(1, full.njoints) if j not in chain]
    try:
        geom_full = geometry_from_urdf(full, path, pin.COLLISION, pkg, xml)
    except (RuntimeError, ValueError) as err:
        raise UrdfError(f"URDF '{path}': collision geometry cannot be loaded: {err}") from None
    if lock:
        model, collision_model = pin.buildReducedModel(full, geom_full, lock, pin.neutral(full))
    else:
        model, collision_model = full, geom_full
    set_gravity(model)
    lower = np.array(model.lowerPositionLimit, dtype=float)
    upper = np.array(model.upperPositionLimit, dtype=float)
    if not (np.all(np.isfinite(lower)) and np.all(np.isfinite(upper))) or np.any(lower >= upper):
        names = [model.names[j] for j in range(1, model.njoints)]
        raise UrdfError(f"URDF '{path}': arm joints {names} need finite limits lower < upper")
    check_arm_joints(urdf, model, renamed, path)
    root, m_root, c_root, i_root = _root_inertial(urdf)
    return Robot(
        name=name or (design.name if (design is not None and from_design) else urdf.robot.name),
        source_urdf=path,
        model=model,
        data=model.createData(),
        collision_model=collision_model,
        collision_data=pin.GeometryData(collision_model),
        ee_frame=frame.name,
        ee_frame_id=model.getFrameId(frame.name, frame.type),
        joint_names=[model.names[j] for j in range(1, model.njoints)],
        q_lower=lower,
        q_upper=upper,
        effort_limit_Nm=np.array(model.effortLimit, dtype=float),
        root_link=root,
        platform_mass_kg=m_root,
        platform_com_m=c_root,
        platform_inertia_kgm2=i_root,
        design=design if design is not None else default_design(),
        from_design=from_design,
        source_note=source_note,
        pinocchio_xml=xml,
    )


def design_urdf_file(design: Design, workdir: Path | None = None) -> Path:
    """Write the design's URDF into ``workdir`` (as ``<name>.urdf``) or into the URDF cache
    (see :func:`cached_urdf`); returns its path."""
    from amdesign.urdf import urdf_string  # lazy: yourdfpy (heavy), only to write a URDF

    text = urdf_string(design)
    if workdir is None:
        return cached_urdf(design.name, text)
    return atomic_write_text(Path(workdir) / f"{safe_file_name(design.name)}.urdf", text)


def _robot_from_source(design: Design, workdir: Path | None) -> Robot:
    """The Robot of a design with ``[robot]``: its URDF, or its arm URDF composed onto the
    generated body (written to ``workdir`` or a cache folder)."""
    src = design.robot
    note = ("borrowed from the default design: " + ", ".join(src.borrowed)) \
        if src.borrowed else ""
    path = Path(src.urdf) if src.urdf is not None else None
    if path is None:
        from amdesign.compose import composed_urdf_string  # lazy: yourdfpy (heavy)

        text = composed_urdf_string(design)
        if workdir is None:
            path = cached_urdf(design.name, text)
        else:
            path = atomic_write_text(Path(workdir) / f"{safe_file_name(design.name)}.urdf",
                                     text)
    return load_robot(path, src.ee_frame, design=design, from_design=False, name=design.name,
                      source_note=note)


def robot_from_design(design: Design, workdir: Path | None = None) -> Robot:
    """The design's robot, its Pinocchio model built in memory (:mod:`amdesign.model`,
    equal to loading its URDF). ``workdir``: write the URDF there now (else when
    :meth:`Robot.urdf_file` is called, in a cache folder). A design around a URDF (``[robot]``)
    loads that URDF (or composes its arm onto the generated body) with its frame."""
    if design.robot is not None:
        return _robot_from_source(design, workdir)
    layout = design_layout(design)
    model, collision_model = build_model(layout)
    set_gravity(model)
    _check_finite_model(design, model)
    root = layout.links[0]
    m_root, c_root, i_root = root.inertial()
    return Robot(
        name=design.name,
        source_urdf=design_urdf_file(design, workdir) if workdir is not None else None,
        model=model,
        data=model.createData(),
        collision_model=collision_model,
        collision_data=pin.GeometryData(collision_model),
        ee_frame=EE_FRAME,
        ee_frame_id=model.getFrameId(EE_FRAME),
        joint_names=[model.names[j] for j in range(1, model.njoints)],
        q_lower=np.array(model.lowerPositionLimit, dtype=float),
        q_upper=np.array(model.upperPositionLimit, dtype=float),
        effort_limit_Nm=np.array(model.effortLimit, dtype=float),
        root_link=root.name,
        platform_mass_kg=float(m_root),
        platform_com_m=np.asarray(c_root, dtype=float).copy(),
        platform_inertia_kgm2=np.asarray(i_root, dtype=float).copy(),
        design=design,
        from_design=True,
    )


def _check_finite_model(design: Design, model: pin.Model) -> None:
    """A design whose numbers give a NaN or infinite mass or inertia is an error."""
    for name, inertia in zip(model.names, model.inertias, strict=True):
        # a finite sum has finite terms (one test per joint instead of three); a sum that
        # overflows from finite terms falls through to the full test
        if math.isfinite(inertia.mass + float(np.sum(inertia.inertia))
                         + float(np.sum(inertia.lever))):
            continue
        if not (math.isfinite(inertia.mass) and np.all(np.isfinite(inertia.inertia))
                and np.all(np.isfinite(inertia.lever))):
            raise DesignError(f"design '{design.name}': its dimensions give a non-finite "
                              f"mass or inertia at joint '{name}'; check the lengths, masses "
                              "and tube sizes")


def robot_from_design_urdf(design: Design, workdir: Path | None = None) -> Robot:
    """The design's robot through its URDF file (write, parse, load): the reference that
    :func:`robot_from_design` is tested against."""
    path = design_urdf_file(design, workdir)
    return load_robot(path, EE_FRAME, design=design, from_design=True)
