"""One quantity, several models: the pitch, the servo torques, the largest thrust and the
force held at the contact pose.

The report's stages answer the same task with different models, so one quantity can have
several numbers: the pitch of the planar contact equilibrium (friction μ F downward) is not
the planar controller's reference (the paper's Eq. 2, a frictionless wall), and the sizing
torque (quasi-static, friction in each joint's worst direction, rigid arm) is not the 3-D
static equilibrium's (friction downward, the arm deflected where its servos hold it) nor the
3-D run's hold. This section puts them side by side in one table, each row read from the
stage or run that the rest of the report shows (no number computed here), and says why they
differ. It is built after the other sections because the 3-D rows are the full-system
section's run (``report.json``'s ``fullsystem``).
"""

from __future__ import annotations

from dataclasses import dataclass

from amdesign.assessment import Assessment
from amdesign.formatting import torque
from amdesign.fullsystem.cases import CASE_A
from amdesign.fullsystem.causes import Cause, causes_in_words
from amdesign.fullsystem.wholebody.precheck import HOLD_LIMITS
from amdesign.report.context import POSE_SECTION, Part
from amdesign.report.document import Section, Table, angle, angles, cell

__all__ = ["Row", "reconcile_part", "reconcile_rows"]


@dataclass(frozen=True)
class Row:
    """One model's numbers for the same quantities: ``pitch_rad`` (rad, None: the model has
    no attitude), ``torques_Nm`` per arm joint (N·m, None: the model has a rigid arm),
    ``config_rad`` (the arm configuration it holds, rad; None: not in the run's
    result), where it is in the report
    (``source``) and why it differs from the sizing row (``why``)."""

    key: str
    model: str
    pitch_rad: float | None
    torques_Nm: list[float] | None
    config_rad: list[float] | None
    source: str
    why: str
    thrust: str | None = None
    """The largest rotor thrust against its limit there, in words with units (None: the
    model has no rotors)."""
    holds: str | None = None
    """The largest force that model holds at rest, in words with units and what limits it
    (None: it does not say)."""

    def to_dict(self) -> dict:
        return {"key": self.key, "model": self.model, "pitch_rad": self.pitch_rad,
                "torques_Nm": self.torques_Nm, "config_rad": self.config_rad,
                "source": self.source, "why": self.why, "thrust": self.thrust,
                "holds": self.holds}


def _planar_rows(a: Assessment, runs: bool) -> list[Row]:
    """The sizing, the peak check's comparison and the planar models' rows (the
    touch-down reference only when the report ``runs`` its in-flight sections: the vehicle
    hovers at the contact pose and the tool can touch the wall, :attr:`ReportContext.runs`)."""
    q = [float(v) for v in a.contact.config_rad]
    sz = a.sizing
    tau = [float(j.torque_total_Nm) for j in sz.contact_joints]
    sf = float(sz.safety_factor)
    mu = a.task.friction_coefficient
    eq = a.equilibrium
    rows = [
        Row("sizing", "servo sizing at the contact pose (quasi-static)", float(sz.load.pitch_rad),
            tau, q, "sizing: the heat check's press torque; the peak check's total",
            f"friction μ F = {cell(a.task.friction_force_N)} N in each joint's worst "
            "direction in the wall plane (an upper bound for any friction direction), "
            "rigid arm, no safety factor"),
        Row("sizing_sf", f"the same × safety factor {sf:g}", None, [t * sf for t in tau], q,
            "the peak findings: 'peak × safety factor', compared with the peak rating",
            "what the peak check compares with the peak rating (the rating must cover "
            "the safety factor)"),
        Row("planar_statics", "planar contact equilibrium (statics)", float(eq.pitch_rad),
            None, q, "statics; the application space's attitude",
            f"tan θ = F / (M g + μ F): friction μ = {mu:.3g} downward adds to the weight; "
            "the planar model has a rigid arm (no servo torques) and one front and one rear "
            "thrust (each side's rotors together)",
            thrust=(f"T1 (front) {eq.T1_N:.2f} N" if eq.T1_N >= eq.T2_N else
                    f"T2 (rear) {eq.T2_N:.2f} N") + f" of {cell(eq.thrust_limit_N)} N per side",
            holds=_planar_holds(a)),
    ]
    if runs:
        sim = a.simulation(CASE_A, "paper", "paper")
        rows.append(Row(
            "planar_reference", "planar touch-down controller's pitch reference θ_d",
            float(sim.theta_desired_rad), None, q,
            "contact simulation: report.json simulation.*.theta_desired_rad",
            "tan θ_d = F / (M g), the paper's Eq. 2: a frictionless wall, so no friction "
            "load on the weight"))
    return rows


def _planar_holds(a: Assessment) -> str:
    """The planar statics' largest force held, in words."""
    st = a.statics
    if st.max_static_force_N is None:
        return "none (not even F = 0)"
    return f"{cell(st.max_static_force_N)} N ({st.limiting})"


def _rotor_words(thrusts, limit) -> str | None:
    """The largest of ``thrusts`` (N) against the per-rotor ``limit`` (N), in words."""
    if not thrusts or limit is None:
        return None
    return f"{max(thrusts):.2f} N of {cell(limit)} N per rotor"


def _holds_3d(held: float | None, causes: list) -> str:
    """The 3-D statics' largest force held at rest, in words, with what limits it at the
    task's force (``held``: the precheck's bisection, N; None: the task's force is held, or
    not even 1 % of it)."""
    limits = [c for c in causes if Cause(c) in HOLD_LIMITS]
    if not limits:
        return "at least the task's force (no limit at rest)"
    why = causes_in_words(limits) + (
        "; the servos give way and the arm's levers move with them"
        if str(Cause.SERVO_TORQUE) in limits else "")
    if held is None:
        return f"under 1 % of the task's force (at the task's force: {why})"
    return f"{cell(held)} N (at the task's force: {why})"


def _fullsystem_rows(fullsystem: dict | None) -> list[Row]:
    """The 3-D rows from the full-system section's run (None or not run: none)."""
    if not fullsystem or "scenario3d" not in fullsystem:
        return []
    rows = []
    run = fullsystem["scenario3d"]
    limit = run.get("rotor_thrust_limit_N")
    static = run.get("static_equilibrium")
    if static:
        holds = _holds_3d(run.get("static_holdable_force_N"), run.get("static_causes") or [])
        rows.append(Row(
            "3d_statics_friction", "3-D static equilibrium, friction μ F downward",
            static["pitch_rad"], static["servo_torques_Nm"], static["config_rad"],
            "full-system: the 3-D scenario's check at rest (its servo finding)",
            "the planar equilibrium's friction on the whole body (RNEA), not the worst "
            "direction; the arm deflected where its servos' stiffness holds it under that "
            "load (the configuration column), so the levers and torques move with it; each "
            "rotor on its own (the planar row sums a side)",
            thrust=_rotor_words(static.get("rotor_thrusts_N"), limit), holds=holds))
    steady = fullsystem.get("steady_contact")
    if steady:
        eq = steady["equilibrium"]
        rows.append(Row(
            "3d_statics_rest", "3-D static equilibrium at rest, pad unloaded (μ = 0)",
            eq["pitch_rad"], eq["servo_torques_Nm"], eq["config_rad"],
            "full-system: '3-D steady contact', statics column",
            "no friction load at rest (the state the 3-D hold starts from): the pitch of "
            "the paper's Eq. 2, the arm deflected by its servos' stiffness",
            thrust=_rotor_words(eq.get("rotor_thrusts_N"), limit)))
        if steady.get("steady_pitch_rad") is not None:
            rows.append(Row(
                "3d_hold", "3-D scenario, hold (its last second)", steady["steady_pitch_rad"],
                steady["steady_servo_torques_Nm"], None,
                "full-system: '3-D steady contact', 3-D scenario column",
                "dynamic: the pad's sticking friction is whatever the pressing needs (near "
                "zero), the controllers still settling, servos saturating at their peaks",
                thrust=_rotor_words(steady.get("steady_rotor_thrusts_N"), limit)))
    return rows


def reconcile_rows(a: Assessment, fullsystem: dict | None, runs: bool = True) -> list[Row]:
    """Every model's pitch and torques at the contact pose and the task's force, the
    sizing first; ``fullsystem``: the full-system section's data (or None); ``runs``:
    whether the report ran the in-flight sections."""
    return _planar_rows(a, runs) + _fullsystem_rows(fullsystem)


def reconcile_part(a: Assessment, fullsystem: dict | None, runs: bool = True) -> Part:
    """The reconciliation section: one table, the models' pitch and servo torques at the
    contact pose and the task's force, and why they differ."""
    rows = reconcile_rows(a, fullsystem, runs)
    names = list(a.vehicle.joint_names)
    units = a.vehicle.joint_units
    header = ["model", "pitch", *[f"{n} [{units.effort(i)}]" for i, n in enumerate(names)],
              "arm configuration",
              "largest thrust", "holds at rest", "why it differs from the sizing row"]
    cells = [[r.model, angle(r.pitch_rad),
              *([torque(t) for t in r.torques_Nm] if r.torques_Nm is not None
                else ["— (rigid arm)"] * len(names)),
              angles(r.config_rad, units=units), r.thrust or "—", r.holds or "—", r.why]
             for r in rows]
    lengths = (f"; lengths in m ({', '.join(units.sliding)} is prismatic: its value is a "
               "length, its load a force in N)" if units.sliding else "")
    text = (f"The contact pose is {angles(a.contact.config_rad, units=units)} everywhere in "
            f"this report ({a.contact.description}); the task presses "
            f"{cell(a.task.force_N)} N. Angles are in rad throughout{lengths}. The models "
            "below answer the same question with different assumptions, so their pitch and "
            "servo torques differ; the sizing row is what the servo checks use.")
    if not any(r.key.startswith("3d") for r in rows):
        text += (" The 3-D models did not run for this report (see the full-system section)."
                 if runs else " The 3-D models did not run for this report (see the "
                 "contact dynamics section: why they do not apply).")
    section = Section(id="reconcile", title=POSE_SECTION,
                      paragraphs=[text],
                      tables=[Table(f"Pitch, servo torques, thrusts and the force held at "
                                    f"the contact pose and {cell(a.task.force_N)} N, by model",
                                    header, cells)])
    return Part([section], [], {"reconciliation": {
        "contact_config_rad": [float(v) for v in a.contact.config_rad],
        "force_N": a.task.force_N, "rows": [r.to_dict() for r in rows]}}, [])
