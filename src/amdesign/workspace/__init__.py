"""Workspace analysis: reach, X-Z section, volume, application space, CoG shift.

Modules (one concept each):

- :mod:`.geometry`: arm structure, reach, the X-Z section from joint-space cells, its
  revolution, voxel meshes.
- :mod:`.cells`: regions from joint-space cells (the union of the cells' X-Z images).
- :mod:`.appspace`: the application space — where the tool presses the wall the right way
  without the rotors touching it.
- :mod:`.cog`: whole-vehicle CoG shift and manipulability over configuration sets.
- :mod:`.analysis`: :func:`analyse_workspace`, the entry point, returning a frozen
  :class:`WorkspaceResult`.
- :mod:`.figures`: the X-Z and CoG figures, mesh and sample files.
"""

from amdesign._lazy import lazy_dir, lazy_getattr

_LAZY = {
    "analyse_workspace": "amdesign.workspace.analysis",
    "WorkspaceResult": "amdesign.workspace.result",
    "application_space": "amdesign.workspace.application",
    "ApplicationSpace": "amdesign.workspace.application",
}
__getattr__ = lazy_getattr(__name__, _LAZY)
__dir__ = lazy_dir(globals(), _LAZY)
__all__ = list(_LAZY)
