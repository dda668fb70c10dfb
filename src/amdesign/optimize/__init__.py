"""Design optimisation over link lengths, with the servo selection inside each evaluation.

Modules (one concept each):

- :mod:`.space`: :class:`OptimizeOptions` and the design space (grid over link lengths).
- :mod:`.evaluation`: :func:`evaluate_design` — one candidate through the analyses
  (the order and the figures are documented there).
- :mod:`.shared`: the pieces one evaluation shares per robot (one FK+CoM plan, one statics
  plan, both from one symbolic chain and shared by the as-built robot, the contact pose
  from the same application space, the CoG refinement from the same starts as
  ``workspace``'s).
- :mod:`.mass_shift`: the CoM of a robot whose servo masses alone differ (the as-built
  design) from the design's CoMs and joint origins.
- :mod:`.clearance`: the conservative vectorised collision pre-test before coal (and the
  sure collisions it need not ask coal about).
- :mod:`.reference`: the same evaluation through the analyses' entry points (for tests).
- :mod:`.feasibility`: the figures -> named constraints and their shortfalls (swappable).
- :mod:`.pareto`: non-dominated sets and the relative cost behind the recommendation.
- :mod:`.refine`: the continuous refinement after the grid (Nelder-Mead, scipy).
- :mod:`.result`: :class:`OptimizeResult`, the front, the recommended design as TOML, the
  design nearest to feasible when nothing is.
- :mod:`.execution`: :func:`run_optimize`, the entry point — the design's own lengths,
  the grid, the refinement; in-process, a local pool or a Dask cluster.
- :mod:`.figures`: Pareto front, heat maps, CSV and the design file.
"""

from amdesign._lazy import lazy_getattr

_LAZY = {
    "run_optimize": "amdesign.optimize.execution",
    "OptimizeResult": "amdesign.optimize.result",
    "OptimizeOptions": "amdesign.optimize.space",
    "evaluate_design": "amdesign.optimize.evaluation",
}
__getattr__ = lazy_getattr(__name__, _LAZY)
__all__ = list(_LAZY)
