"""The result of one workspace analysis: the typed summary (JSON) and, for figures and
files, the geometry, the mesh and the first samples — the last two made on first use.
SI units, body frame.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from amdesign.workspace.summary import WorkspaceSummary

if TYPE_CHECKING:  # for the hints only
    import trimesh  # imported when the mesh is first asked for (figures, report), not before

    from amdesign.robot import Robot


TYPICAL_POSE_KEYS = ("typical_contact_config_rad", "typical_contact_point_m")
"""The application space's keys of the analysis's own 'typical' contact pose."""

_CACHED = ("mesh", "_samples")
"""The cached properties a copy at another pose shares (:meth:`WorkspaceResult.at_pose`)."""


@dataclass(frozen=True)
class WorkspaceResult:
    """Everything ``amdesign workspace`` reports; see :meth:`to_dict` for the JSON.

    ``Q``, ``P``, ``com`` and ``app_mask`` are the first ``summary.samples_kept`` samples
    (all of them up to :data:`~amdesign.workspace.sweep.KEEP_SAMPLES`), swept again on
    first use by ``samples_builder`` (same seed, same blocks: the same numbers; the
    statistics do not need them, so a JSON run never holds them); ``app_configs`` every
    sampled application-space configuration. ``mesh`` (the workspace surface) is built
    on first use by ``mesh_builder``: the volume does not need it."""

    summary: WorkspaceSummary
    section: object = field(repr=False)
    app_section: object = field(repr=False)
    mesh_builder: Callable[[], trimesh.Trimesh] = field(repr=False, compare=False)
    samples_builder: Callable[[], tuple] = field(repr=False, compare=False)
    app_configs: np.ndarray = field(repr=False)
    typical_config_rad: np.ndarray | None = field(repr=False)

    def to_dict(self, typical_pose: bool = True) -> dict:
        """The JSON-ready summary (no NaN: missing values are None); without the analysis's
        own 'typical' contact pose and point when ``typical_pose`` is False (a view that
        names the assessment's one contact pose instead)."""
        d = self.summary.to_dict()
        if not typical_pose:
            for key in TYPICAL_POSE_KEYS:
                d["application_space"].pop(key, None)
        return d

    def at_pose(self, robot: Robot, q_rad) -> WorkspaceResult:
        """This result with ``q_rad`` (rad) as the pose its figures draw and its summary's
        application space names, with ``robot``'s tool tip there (body frame, m): a view's
        one contact pose in place of the analysis's own 'typical' one (the median of the
        application-space samples, another pose). The mesh and the samples are built here
        (once) and shared with the copy."""
        q = np.asarray(q_rad, dtype=float)
        app = dataclasses.replace(self.summary.application_space,
                                  typical_contact_config_rad=q,
                                  typical_contact_point_m=np.asarray(
                                      robot.ee_placement(q).translation, dtype=float))
        drawn = dataclasses.replace(self, summary=dataclasses.replace(
            self.summary, application_space=app), typical_config_rad=q)
        for name in _CACHED:  # built once, shared (a copy would build its own)
            drawn.__dict__[name] = getattr(self, name)
        return drawn

    @functools.cached_property
    def _samples(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        return self.samples_builder()

    @property
    def Q(self) -> np.ndarray:
        """Configurations (K, nq) rad of the first ``summary.samples_kept`` samples."""
        return self._samples[0]

    @property
    def P(self) -> np.ndarray:
        """Their tool tips (K, 3) m, body frame."""
        return self._samples[1]

    @property
    def com(self) -> np.ndarray:
        """Their whole-vehicle CoMs (K, 3) m, body frame."""
        return self._samples[2]

    @property
    def app_mask(self) -> np.ndarray:
        """Which of them are in the application space (K,)."""
        return self._samples[3]

    @functools.cached_property
    def mesh(self) -> trimesh.Trimesh:
        """The workspace surface (m, body frame): the revolved section or the voxel shell."""
        return self.mesh_builder()
