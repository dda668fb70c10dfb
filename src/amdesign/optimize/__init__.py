"""Co-design optimisation: the arm's mount, link lengths and tool, the servos chosen inside
each evaluation, answering "the lightest build that does the task".

Modules (one concept each):

- :mod:`.variables`: the six continuous design variables and how a design takes them.
- :mod:`.space`: :class:`OptimizeOptions`, the rule's words, the ranges and the grid.
- :mod:`.evaluation`: :func:`evaluate_design` — one candidate through the single-design
  assessment (:func:`amdesign.assessment.assess`), servos chosen, as built.
- :mod:`.rule`: the requirements (defaults from the default design), feasibility, the
  ranking and the deduplicated Pareto front.
- :mod:`.search`: the grid and pymoo's NSGA-II over one remembering evaluator.
- :mod:`.checks`: bound flags, the local-optimum check, the robustness band, the
  re-assessment at the report's samples.
- :mod:`.breaks`: each tolerance's break point (where the recommendation changes), from
  the evaluations made.
- :mod:`.pareto`: non-dominated sets.
- :mod:`.result`: :class:`OptimizeResult`, the recommended design as TOML.
- :mod:`.execution`: :func:`run_optimize`, in-process, a local pool or a Dask cluster.
- :mod:`.figures`: Pareto front, map, CSV and the design file.
"""

from amdesign._lazy import lazy_dir, lazy_getattr

_LAZY = {
    "run_optimize": "amdesign.optimize.execution",
    "OptimizeResult": "amdesign.optimize.result",
    "OptimizeOptions": "amdesign.optimize.space",
    "evaluate_design": "amdesign.optimize.evaluation",
}
__getattr__ = lazy_getattr(__name__, _LAZY)
__dir__ = lazy_dir(globals(), _LAZY)
__all__ = list(_LAZY)
