"""One verdict: typed findings built from the analyses' results by one function.

Every decision amdesign states (the report's findings table, ``report.json``'s
``findings``, the CLI summaries, ``--strict``, the optimiser's feasibility) comes from
:func:`findings`, which reads the analyses' typed results, never their message text.
A finding is OK, WARN or FAIL; FAIL means the design does not do the task.

Codes (subject, value, limit, unit):

- ``servo_margin``: the peak check over the application space (worst configuration): a
  joint's peak rating / required torque against the safety factor; FAIL below it.
- ``servo_margin_contact``: the same at the contact pose; FAIL below the safety factor.
- ``servo_margin_workspace``: the same over the whole workspace; WARN below it (the task
  is pressed inside the application space only).
- ``servo_margin_application``: with a given contact pose (``servo_margin`` is then that
  pose's check), the worst case over the application space that the default pose's
  sizing judges; WARN below the safety factor (the given pose decides).
- ``servo_unrated``: a joint without a peak rating (a URDF joint whose effort limit is 0
  or missing): none of its servo checks runs; WARN, and the headline names it.
- ``servo_heat``: the heat check: continuous rating / RMS torque over the task's duty
  cycle (value; limit 1); FAIL below 1.
- ``force_capacity``: the smallest normal force the servos hold within the peak check
  over the application space (at the task's attitude), N, against the task's force; FAIL
  below it.
- ``servo_selection``: no catalogue servos do the job; WARN.
- ``mass_budget``: arm mass against the payload limit, kg; FAIL above it.
- ``application_space``: its X-Z area at the contact equilibrium, m²; FAIL when empty.
- ``contact_pose``: the contact pose is in the application space; FAIL when not.
- ``static_force``: the largest force the vehicle holds within its thrust limits, N,
  against the task's force; FAIL below it.
- ``cog_shift``: the CoG shift over the workspace, m, against the paper's 20 mm; WARN.
- ``simulation``: a planar touch-down run is infeasible; WARN, naming every cause in
  words. The runs start from the paper's fixed touch-down states (case A, case B): an
  infeasible one says that approach must be gentler, not that the vehicle cannot hold the
  task's force, which ``static_force`` and the servo findings decide. Value: the peak
  thrust demand when the limit is exceeded (or the run is feasible), else the lowest.
- ``contact_model``, ``transition``: the planar model's caveats; a free flight that
  switched mode other than once; WARN.
- ``simulation_3d``: a 3-D run (:mod:`amdesign.fullsystem.wholebody`): FAIL when its
  statics at rest rule the task out or a scenario shows a cause during the run; WARN when
  only a touch-down from a fixed state shows causes during its run.
- ``servo_peak_dynamic``: a 3-D run's largest applied torque of a joint against its peak
  rating, N·m: FAIL when the servo saturated (with the time), WARN when the peak × the
  safety factor exceeds the rating without saturating, or when the joint has no rating
  (the plant gave it any torque asked: not checked).
- ``envelope_3d``: the 3-D touch-down envelope; WARN when nothing on its grid survives.
- ``fullsystem_not_run``: the full-system models refused the task (e.g. its wall); WARN.

Modules: :mod:`.finding` (the Finding, levels, order), :mod:`.stages` (the static
stages), :mod:`.simulations` (the runs), :mod:`.summary` (the Verdict, fixes, one design's
line, the optimiser's verdict); this module: :func:`findings` over the stages given.
"""

from __future__ import annotations

from amdesign.formatting import JointUnits
from amdesign.task import Task
from amdesign.verdict.finding import FAIL, LEVELS, OK, WARN, Finding, has_fail, sort_findings
from amdesign.verdict.simulations import (
    envelope_findings,
    not_run_finding,
    note_findings,
    planar_findings,
    run_3d_findings,
    run_3d_words,
    simulation_finding,
    switch_findings,
)
from amdesign.verdict.stages import (
    PAPER_COG_SHIFT_M,
    contact_finding,
    servo_findings,
    sizing_findings,
    statics_findings,
    unrated_findings,
    workspace_findings,
)
from amdesign.verdict.summary import (
    ASSUMPTION_WORDS,
    PEAK_CODES,
    Block,
    Verdict,
    attach_fixes,
    design_summary,
    optimization_findings,
    verdict,
)

__all__ = ["ASSUMPTION_WORDS", "FAIL", "LEVELS", "OK", "PAPER_COG_SHIFT_M", "PEAK_CODES",
           "WARN", "Block", "Finding", "Verdict", "attach_fixes", "design_summary",
           "envelope_findings", "findings", "has_fail", "not_run_finding",
           "optimization_findings", "run_3d_findings", "run_3d_words", "sort_findings",
           "verdict"]


def findings(task: Task, sizing=None, workspace=None, statics=None, simulations=None,
             contact=None, contact_servos=None, planar=None, captions: dict | None = None,
             runs_3d: list | None = None, tool_limit_N: float | None = None,
             units: JointUnits | None = None, statics_notes: list[str] | None = None
             ) -> list[Finding]:
    """The verdict of whatever stages are given (results or their ``to_dict()``s) for
    ``task``.

    ``sizing`` a SizingReport, ``workspace`` a workspace summary, ``statics`` a
    StaticsResult, ``simulations`` {key: SimulationResult}, ``contact`` a ContactPose;
    ``contact_servos`` (joints, safety factor): the servo check at the contact pose alone
    (for the views that do not size); ``planar`` the planar model's PlanarParams (its
    caveats: all with ``simulations``, those the statics share with ``statics`` alone);
    ``statics_notes`` the notes the statics share, for ``statics`` without ``planar``
    (:func:`~amdesign.fullsystem.planar.params.statics_notes`: a robot the planar model
    refuses keeps them);
    ``captions`` {key: words} for simulations; ``runs_3d`` the 3-D runs' findings
    (:func:`run_3d_findings`, already judged); ``tool_limit_N`` the force the tool's spring
    holds before its end stop, N (a force held above it is said to be beyond the tool);
    ``units`` the arm's joint units (a prismatic joint's value in m, its load and rating in
    N; None: every joint revolute). Sorted FAIL, WARN, OK.
    """
    out: list[Finding] = []
    if workspace is not None:
        out += workspace_findings(workspace)
    if contact is not None:
        out.append(contact_finding(contact, units))
    if sizing is not None:
        out += sizing_findings(sizing, tool_limit_N, units)
    if contact_servos is not None:
        joints, sf = contact_servos
        out += unrated_findings(joints, units)
        out += servo_findings(joints, "servo_margin_contact", "at the contact pose",
                              float(sf), FAIL, units)
    if statics is not None:
        out += statics_findings(statics, float(task.force_N), tool_limit_N)
    for key, d in (simulations or {}).items():
        caption = (captions or {}).get(key, key.replace("_", " "))
        out.append(simulation_finding(key, d, caption, WARN))
        out += switch_findings(key, d)
    if planar is not None and (simulations is not None or statics is not None):
        out += planar_findings(planar, runs=simulations is not None)
    elif statics is not None and statics_notes:
        out += note_findings(statics_notes)
    out += list(runs_3d or [])
    return sort_findings(out)
