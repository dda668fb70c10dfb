"""One workspace analysis: reach, X-Z section, volume, application space, CoG, manipulability.

:func:`analyse_workspace` runs the whole chain on one :class:`Robot` and returns a frozen
:class:`~amdesign.workspace.result.WorkspaceResult` (``to_dict()`` for JSON; the geometry,
mesh and sample arrays ride along for figures and files but stay out of the JSON, the
latter two made on first use). SI units, body frame.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np

from amdesign.errors import AmdesignError
from amdesign.kinematics.batch import BatchKinematics
from amdesign.robot import Robot
from amdesign.task import Task
from amdesign.workspace.application import ApplicationSpace
from amdesign.workspace.appspace import GRID_MAX_JOINTS, Constraints
from amdesign.workspace.cog import (
    cog_stats,
    manipulability,
    manipulability_unit,
    shift_independent_joints,
)
from amdesign.workspace.geometry import (
    YAW_PLANAR,
    detect_structure,
    pappus_volume,
    reach,
    refine_extremum,
    revolve_section,
    revolved_volume,
    smallest,
    xz_section,
)
from amdesign.workspace.occupancy import (
    PIXEL_DIVISIONS,
    VOXEL_DIVISIONS,
    CellAccumulator,
    pixel_region,
    voxel_result,
    voxel_volume,
)
from amdesign.workspace.projection import project_onto_cone
from amdesign.workspace.region import Region, application_region
from amdesign.workspace.result import WorkspaceResult
from amdesign.workspace.summary import (
    ApplicationDiagnosis,
    ApplicationSpaceSummary,
    CogApplicationSummary,
    ManipulabilitySummary,
    WorkspaceSummary,
    empty_reason,
)
from amdesign.workspace.sweep import CHUNK, KEEP_SAMPLES, Sweep, kept_rows, run_sweep

DEFAULT_SAMPLES = 200_000
"""Default sweep size: about a second of work for the default design on two cores."""
STEPS = ("sweep", "reach", "section", "volume", "application space", "CoG shift")


def _bounds_dict(b: np.ndarray) -> dict | None:
    """Per-axis [min, max], m; None for an empty set (NaN bounds)."""
    if not np.all(np.isfinite(b)):
        return None
    return {"x": list(b[0]), "y": list(b[1]), "z": list(b[2])}


def _volume(robot: Robot, structure, section, sw: Sweep, notes: list[str]):
    """(mesh builder, volume m³, method, Pappus volume or None) of the workspace."""
    if structure.kind == YAW_PLANAR:
        lo1, hi1 = float(robot.q_lower[0]), float(robot.q_upper[0])
        axis = structure.base_origin_m[:2]

        def mesh():
            return revolve_section(section, axis, lo1, hi1)

        pappus = pappus_volume(section, float(structure.base_origin_m[0]), lo1, hi1)
        notes.append("structure yaw+planar: xz_area_m2 is the section in the body X-Z plane at "
                     "base yaw 0 with joints 2-3 swept; volume_m3 revolves it about the base "
                     "joint axis over the base joint's range.")
        return (mesh, revolved_volume(section, axis, lo1, hi1), "X-Z section revolved about "
                "the base joint axis over its range (trimesh)", pappus)
    vox_volume, pitch = voxel_volume(sw.voxels)

    def mesh():
        return voxel_result(sw.voxels)[0]

    notes.append(f"structure general ({structure.reason}): xz_area_m2 is the projection "
                 "of the workspace on the body X-Z plane; the revolve method does not apply.")
    if sw.rank >= 3:
        return mesh, vox_volume, (f"voxels of the sample cloud (pitch {pitch * 1000:.1f} mm, "
                                  "one closing step, voids filled)"), None
    return mesh, 0.0, (f"zero: the tool tip moves on a {sw.rank}-D set (translational "
                       f"Jacobian rank {sw.rank}); the mesh is its voxel shell (pitch "
                       f"{pitch * 1000:.1f} mm)"), None


def _section(robot: Robot, engine, structure, sw: Sweep) -> tuple[object, str]:
    """The X-Z section (or projection) and how it was built."""
    if structure.kind == YAW_PLANAR or robot.nq <= GRID_MAX_JOINTS:
        how = ("joint-space cells at base yaw 0" if structure.kind == YAW_PLANAR
               else "joint-box cells projected on X-Z")
        return xz_section(robot, engine, structure), how
    region, pitch = pixel_region(sw.pixels)
    return region, (f"X-Z pixels of the sampled tool tips (pitch {pitch * 1000:.1f} mm, one "
                    "closing step, holes filled)")


def _app_volume(robot, structure, cons, app_section, app_res, rank) -> tuple[float, str]:
    if structure.kind == YAW_PLANAR:
        lo1, hi1 = float(robot.q_lower[0]), float(robot.q_upper[0])
        tol = cons.orientation_tolerance_rad
        a, b = max(lo1, -tol), min(hi1, tol)
        vol = revolved_volume(app_section, structure.base_origin_m[:2], a, b) \
            if (a < b and not app_section.is_empty) else 0.0
        return (vol,
                "application section revolved about the base axis over base yaw within "
                "+-tolerance (an upper bound: off yaw 0 the cone couples yaw with pitch and "
                "clearance/collision are not re-checked)")
    if rank >= 3 and app_res is not None and app_res.p_ee_body.shape[0] >= 50:
        acc = CellAccumulator(3, VOXEL_DIVISIONS)
        acc.add(app_res.p_ee_body)
        vol, pitch = voxel_volume(acc)
        return vol, f"voxels of the application-space points (pitch {pitch * 1000:.1f} mm)"
    return 0.0, "zero: a surface (rank < 3) or fewer than 50 points"


def _app_pixels(region: Region, P: np.ndarray, sw: Sweep):
    """(X-Z pixels of the application points P (m), on the workspace's pixel grid when
    there is one; the region with its method saying so)."""
    acc = CellAccumulator(2, PIXEL_DIVISIONS)
    if sw.pixels is not None:
        acc.pitch, acc.origin = sw.pixels.pitch, sw.pixels.origin
    acc.add(P[:, [0, 2]])
    section, pitch = pixel_region(acc)
    return section, Region(section, region.configs, region.positions,
                           f"{region.method}; X-Z pixels of the application points, sampled "
                           f"and projected (pitch {pitch * 1000:.1f} mm; no error bound)",
                           float(section.area), None)


def _kept_notes(sw: Sweep, kept: int, kept_app: int) -> list[str]:
    notes = []
    if sw.counts["accepted"] > kept_app:
        notes.append(f"application-space statistics hold the first {kept_app} of "
                     f"{sw.counts['accepted']} sampled application-space configurations")
    if sw.samples > kept:
        notes.append(f"figures and the sample file hold the first {kept} of "
                     f"{sw.samples} samples; every statistic is over all of them")
    return notes


def _typical(region, app_section, sampled_app: np.ndarray, engine) -> np.ndarray | None:
    """The application configuration nearest the region's centroid (or the samples')."""
    if region.configs.shape[0] and not app_section.is_empty:
        cx, cz = app_section.centroid.x, app_section.centroid.y
        k = int(np.argmin((region.positions[:, 0] - cx) ** 2 + (region.positions[:, 2] - cz) ** 2))
        return region.configs[k]
    pool = np.vstack([sampled_app, region.configs]) if region.configs.size else sampled_app
    if not pool.shape[0]:
        return None
    Pa = engine.positions(pool)
    return pool[int(np.argmin(np.sum((Pa - Pa.mean(axis=0)) ** 2, axis=1)))]


def _diagnosis(robot: Robot, cons, sw: Sweep) -> ApplicationDiagnosis:
    c = sw.counts
    x_max = max(c["tip_x_max_m"], refined_max_along(robot, sw.ext_Q, sw.ext_P,
                                                    cons.wall_normal_body))
    best = c["best_cos_ahead"]
    return ApplicationDiagnosis(
        samples=sw.samples, orientation_failed=c["orientation_failed"],
        clearance_failed=c["clearance_failed"], thrust_failed=c["thrust_failed"],
        collision_failed=c["collision_failed"],
        accepted=c["accepted"], ahead_of_rotors=c["ahead_of_rotors"], tool_tip_x_max_m=x_max,
        reach_shortfall_m=max(0.0, cons.tip_min_m - x_max),
        best_angle_ahead_rad=math.acos(min(1.0, best)) if math.isfinite(best) else None)


def refined_max_along(robot: Robot, Q: np.ndarray, P: np.ndarray, n: np.ndarray,
                      starts: int = 3) -> float:
    """The largest tool-tip extent along the unit direction ``n`` (body frame), m, within
    the joint limits: :func:`refine_extremum` from the ``starts`` samples of ``Q``
    (positions ``P``) that reach furthest along it."""
    import pinocchio as pin

    n = np.asarray(n, dtype=float)

    def neg_along(q):
        pin.framesForwardKinematics(robot.model, robot.data, q)
        x = float(np.asarray(robot.data.oMf[robot.ee_frame_id].translation) @ n)
        J = pin.computeFrameJacobian(robot.model, robot.data, q, robot.ee_frame_id,
                                     pin.LOCAL_WORLD_ALIGNED)
        return -x, -(n @ np.asarray(J[:3]))

    along = P @ n
    v, _ = refine_extremum(neg_along, Q[smallest(-along, starts)], robot.q_lower,
                           robot.q_upper)
    return max(-v, float(along.max()))


def _finite_or_none(a) -> np.ndarray | None:
    """``a`` when every entry is finite, else None (no configuration in an empty set)."""
    a = np.asarray(a, dtype=float)
    return a if np.all(np.isfinite(a)) else None


def analyse_workspace(
    robot: Robot,
    task: Task,
    samples: int = DEFAULT_SAMPLES,
    seed: int = 0,
    sampler: str = "uniform",
    progress: Callable[[str], None] | None = None,
    threads: int | None = None,
    attitude: str = "contact",
    chunk: int = CHUNK,
    keep: int = KEEP_SAMPLES,
    sweep_progress: Callable[[float], None] | None = None,
    application: ApplicationSpace | None = None,
) -> WorkspaceResult:
    """Analyse the workspace of ``robot`` from ``samples`` seeded joint samples, and its
    application space for ``task``.

    The application space is computed at ``attitude`` ("contact": the vehicle's
    equilibrium pressing the task's force; "level": the body level, the paper's figure);
    the other attitude's X-Z area is reported next to it. ``application``: the assessment's
    application space (same task and attitude), whose configurations and region the
    statistics then use instead of computing them again. ``progress`` is called with the
    name of each step as it starts (see :data:`STEPS`). The sweep runs in chunks of
    ``chunk`` samples and keeps the first ``keep`` for figures
    (:mod:`amdesign.workspace.sweep`): memory is bounded whatever ``samples`` is;
    ``sweep_progress(fraction)`` is told how much of it is done.
    """
    if application is not None and application.constraints.attitude != attitude:
        raise AmdesignError(f"analyse_workspace: the application space given is at the "
                            f"{application.constraints.attitude} attitude, not {attitude}")
    cons = application.constraints if application is not None else \
        Constraints.of(robot, task, attitude)
    other = "level" if attitude == "contact" else "contact"
    cons_other = Constraints.of(robot, task, other)
    tick = progress or (lambda _step: None)
    notes: list[str] = []

    tick("sweep")
    engine = BatchKinematics(robot, threads=threads)
    structure = detect_structure(robot, task.tool_axis)
    yaw_planar = structure.kind == YAW_PLANAR
    sw = run_sweep(robot, engine, cons, samples, seed, sampler, structure.base_origin_m,
                   voxels=not yaw_planar, pixels=not yaw_planar and robot.nq > GRID_MAX_JOINTS,
                   project=not yaw_planar and robot.nq >= 4, keep=keep, chunk=chunk,
                   rows=False, tick=sweep_progress)
    n_kept = min(int(samples), kept_rows(keep, robot.nq))

    def kept_samples() -> tuple:
        """The first n_kept samples swept again with their rows (see WorkspaceResult)."""
        s = run_sweep(robot, engine, cons, n_kept, seed, sampler, structure.base_origin_m,
                      voxels=False, pixels=False, keep=keep, chunk=chunk)
        return (s.kept("Q", robot.nq), s.kept("P", 3), s.kept("com", 3),
                s.app_mask[0] if s.app_mask else np.zeros(0, dtype=bool))

    sampled_app = sw.kept("app_configs", robot.nq)
    projected = project_onto_cone(robot, cons, sw.face_Q) if sw.face_Q is not None \
        else np.zeros((0, robot.nq))
    notes += _kept_notes(sw, n_kept, sampled_app.shape[0])

    tick("reach")
    rc = reach(robot, sw.ext_Q, sw.ext_P, structure.base_origin_m)

    tick("section")
    section, section_method = _section(robot, engine, structure, sw)

    tick("volume")
    mesh, volume, volume_method, pappus = _volume(robot, structure, section, sw, notes)

    tick("application space")
    if application is not None:
        region = application.region
        sampled_app = application.configs[:application.sampled]
    else:
        region = application_region(robot, engine, cons, yaw_planar)
    other_area = float(application_region(robot, engine, cons_other, yaw_planar).area_m2)
    app_Q = np.vstack([sampled_app, projected, region.configs])
    app_res = engine.compute(app_Q, jacobian=True, com=True) if app_Q.size else None
    app_section = region.section
    if app_section.is_empty and app_Q.shape[0] and not yaw_planar:
        app_section, region = _app_pixels(region, app_res.p_ee_body, sw)
    app_volume, app_volume_method = _app_volume(robot, structure, cons, app_section, app_res,
                                                sw.rank)
    typical = _typical(region, app_section, np.vstack([sampled_app, projected]), engine)
    w_app = manipulability(app_res.J_ee_world) if app_res is not None else np.zeros(0)

    tick("CoG shift")
    cog = cog_stats(robot, sw.ext_Q, sw.ext_com, refine=True)
    cog_app = cog_stats(robot, app_Q, app_res.com_body if app_res is not None
                        else np.zeros((0, 3)), refine=False)
    xr = zr = None
    if not app_section.is_empty:
        minx, minz, maxx, maxz = app_section.bounds
        xr, zr = [minx, maxx], [minz, maxz]
    unit = manipulability_unit(robot.joint_units.prismatic)
    app_summary = ApplicationSpaceSummary(
        attitude=cons.attitude, body_pitch_rad=cons.pitch_rad,
        wall_normal_body=cons.wall_normal_body, area_m2=float(region.area_m2),
        area_error_m2=region.area_error_m2, other_area_m2=other_area, volume_m3=app_volume,
        volume_method=app_volume_method, x_range_m=xr, z_range_m=zr,
        orientation_tolerance_rad=cons.orientation_tolerance_rad, clearance_m=cons.clearance_m,
        propeller_tip_x_m=cons.tip_min_m - cons.clearance_m,
        tool_tip_x_min_m=cons.tip_min_m, section_method=region.method,
        sampled_configs=int(sampled_app.shape[0]), grid_configs=int(region.configs.shape[0]),
        projected_configs=int(projected.shape[0]),
        collision_pairs=len(cons.checker.pairs), typical_contact_config_rad=typical,
        typical_contact_point_m=None if typical is None
        else robot.ee_placement(typical).translation,
        tool_axis_ee=np.asarray(cons.tool_axis_ee), diagnosis=_diagnosis(robot, cons, sw))
    app_summary = dataclasses.replace(app_summary, empty_reason=empty_reason(app_summary))
    summary = WorkspaceSummary(
        robot=robot.name, structure=structure.kind, joint_names=list(robot.joint_names),
        samples=int(samples), seed=int(seed), sampler=sampler,
        reach_origin_m=structure.base_origin_m, reach_max_m=rc.max_m,
        reach_max_config_rad=rc.max_config_rad, reach_min_m=rc.min_m,
        reach_min_config_rad=rc.min_config_rad, xz_area_m2=float(section.area),
        xz_bounds_m=list(section.bounds) if not section.is_empty else None,
        volume_m3=volume, volume_method=volume_method, volume_pappus_m3=pappus,
        positional_rank=sw.rank, application_space=app_summary,
        total_mass_kg=robot.total_mass_kg(), platform_mass_kg=robot.platform_mass_kg,
        platform_com_m=robot.platform_com_m, cog_shift_max_m=cog.shift_max_m,
        cog_shift_config_rad=cog.shift_config_rad,
        cog_shift_independent_joints=[robot.joint_names[i] for i in
                                      shift_independent_joints(robot, cog.shift_config_rad)],
        cog_bounds_m=_bounds_dict(cog.bounds_m),
        cog_application_space=CogApplicationSummary(
            shift_max_m=cog_app.shift_max_m,
            shift_config_rad=_finite_or_none(cog_app.shift_config_rad),
            bounds_m=_bounds_dict(cog_app.bounds_m)),
        manipulability=ManipulabilitySummary(
            kind="Yoshikawa, translational: sqrt(det(J J^T))" if robot.nq >= 3
            else "Yoshikawa, translational: sqrt(det(J^T J))", unit=unit,
            workspace_min=sw.w_min, workspace_mean=sw.w_sum / sw.samples,
            application_min=float(w_app.min()) if w_app.size else None,
            application_mean=float(w_app.mean()) if w_app.size else None),
        assumes_yaw_planar=["xz_area_m2", "volume_m3", "application_space.area_m2",
                            "application_space.volume_m3"] if yaw_planar else [],
        notes=notes + [
            "application-space statistics (CoG, manipulability) are over the sampled "
            "application-space configurations plus the valid configurations of the "
            "application-region grid" + (" and the samples projected onto the orientation "
                                         "cone" if projected.shape[0] else ""),
        ],
        section_method=section_method, samples_kept=n_kept)
    if not math.isfinite(summary.xz_area_m2):
        raise AmdesignError("the X-Z section has no finite area")
    return WorkspaceResult(summary, section, app_section, mesh, kept_samples, sampled_app,
                           typical)
