"""Servo selection: one catalogue servo per joint, least arm mass, enough torque everywhere.

Model (the URDF the design builds): servo k's housing sits at the origin of joint k, on
the link before it (servo 1 on the body, servo 2 at the shoulder on link 1, servo 3 at the
elbow on link 2). Its mass therefore loads joints i < k only, and the gravity torque is
affine in the servo masses m (the model: :mod:`amdesign.sizing.selection_model`):

    g_i(q; m) = g_i(q; m0) + Σ_k A_ik(q) (m_k − m0_k),

with A_ik(q) the gravity torque at joint i of 1 kg at joint k's origin
(:meth:`BatchStatics.point_mass_gravity`) and m0 the design's current servo masses.
The requirement at joint i over a configuration set C is

    T_i >= SF · (f_i(q) + |g_i(q; m) + n_i(q)|)   for every q in C,

with n_i = F_n J_iᵀn_b the normal-force torque, f_i = F_f ‖(I − n_b n_bᵀ)J_i‖ the
friction torque (the exact worst case over the friction directions, gravity in the
pitched frame: :mod:`amdesign.sizing.loads`) and T_i the rated torque of the chosen servo. With
binaries x_ks (servo s at joint k), T = x·tau, m = x·mass, this is a mixed-integer linear
program (the |.| splits into two rows). It is solved by constraint generation: start from
each joint's worst configuration, solve, add the most violated configuration per joint,
repeat until none is violated over the whole set. Each round's problem (the cut
configurations only) is solved exactly by enumerating the catalogue's combinations
(:mod:`amdesign.sizing.combinations`: a joint keeps the servos its torque lower bound
allows, one per mass), or with HiGHS (scipy.optimize.milp) when there are more than
:data:`ENUMERATE_MAX` of them. Among equally light choices the enumeration takes the one
with the largest total peak torque, then the first in catalogue order.

Two checks per joint, as the sizing states them (:mod:`amdesign.sizing.rating`): the peak
one above against each servo's peak rating (its stall torque), and the heat one, the RMS
torque over the task's duty cycle (the press at the contact pose, the rest pose held with
the body level) against its continuous rating. The press and rest torques are affine in
the servo masses as well (the same A at those two poses), so the enumeration checks the
RMS exactly per combination; HiGHS, beyond :data:`ENUMERATE_MAX` combinations, takes the
conservative linear bound RMS <= √d τp + √(1 − d) τr (d the pressed fraction), which may
reject a combination the exact check keeps. The answer is then verified by rebuilding the
robot with the chosen servos and recomputing the torques.
"""


from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass

import numpy as np

from amdesign.design import design_from_dict
from amdesign.errors import AmdesignError
from amdesign.results import dataclass_dict
from amdesign.robot import Robot, robot_from_design
from amdesign.servos import Servo
from amdesign.sizing.combinations import candidates, lightest
from amdesign.sizing.loads import BatchStatics, LoadCase, torques
from amdesign.sizing.selection_model import Duty, SelectionModel, duty_model, selection_model

_TOL_NM = 1e-9
ENUMERATE_MAX = 100_000
"""Largest number of catalogue combinations a round enumerates; beyond, HiGHS solves it."""


def _milp(model: SelectionModel, catalogue: list[Servo], cuts: list[set[int]]
          ) -> np.ndarray | None:
    """Solve the MILP over the cut configurations; returns the servo index per joint or None.

    Binaries x[k, s] (servo s at joint k), flattened k-major; rows per joint i and cut
    configuration r: ``T_i ∓ SF·A[r, i]·(m − m0) >= SF·(f[r, i] ± (g0 + n)[r, i])``. Solved by
    HiGHS through :func:`scipy.optimize.milp` (built in microseconds; a modelling layer
    cost more than the solve inside an optimisation).
    """
    from scipy.optimize import Bounds, LinearConstraint, milp

    nq = model.m0.size
    ns = len(catalogue)
    tau = np.array([s.peak_torque_Nm for s in catalogue])
    cont = np.array([s.continuous_torque_Nm for s in catalogue])
    mass = np.array([s.mass_kg for s in catalogue])
    sf = model.safety_factor
    rows, lower = [], []
    for i in range(nq):
        for r in sorted(cuts[i]):
            a = model.A[r, i]  # (nq,) N·m/kg of each joint's servo mass
            base = np.zeros((nq, ns))
            base[i] += tau
            grav = sf * np.outer(a, mass)
            shift = float(a @ model.m0)
            f = model.friction[r, i]
            g0 = model.gravity0[r, i] + model.normal[r, i]  # gravity + normal-force torque
            rows.append((base - grav).ravel())  # T_i >= SF (f + g_affine + n)
            lower.append(sf * (f + g0 - shift))
            rows.append((base + grav).ravel())  # T_i >= SF (f - g_affine - n)
            lower.append(sf * (f - g0 + shift))
    if model.duty is not None:  # C_i >= √d (fp ± (gp + np)) + √(1 − d) (± gr): four rows
        du = model.duty
        wp, wr = math.sqrt(du.duty), math.sqrt(1.0 - du.duty)
        for i in range(nq):
            base = np.zeros((nq, ns))
            base[i] += cont
            ap, ar = du.A[i], du.rest_A[i]
            gp = du.gravity0[i] + du.normal[i] - float(ap @ model.m0)
            gr = du.rest_gravity0[i] - float(ar @ model.m0)
            for sp in (1.0, -1.0):
                for sr in (1.0, -1.0):
                    coef = wp * sp * np.outer(ap, mass) + wr * sr * np.outer(ar, mass)
                    rows.append((base - coef).ravel())
                    lower.append(wp * (du.friction[i] + sp * gp) + wr * sr * gr)
    one = np.kron(np.eye(nq), np.ones(ns))  # one servo per joint
    cons = [LinearConstraint(one, 1.0, 1.0),
            LinearConstraint(np.array(rows), np.array(lower), np.inf)]
    try:
        res = milp(np.tile(mass, nq), constraints=cons, integrality=np.ones(nq * ns),
                   bounds=Bounds(0.0, 1.0))
    except ValueError:  # non-finite bounds from extreme loads: no solution
        return None
    if res.status != 0 or res.x is None:
        return None
    return np.argmax(res.x.reshape(nq, ns), axis=1)


@dataclass(frozen=True)
class JointChoice:
    """The servo chosen for one joint and how it does (N·m, kg): the peak check (margin =
    peak rating / required, pass >= SF) and the heat check (heat margin = continuous / RMS
    over the duty cycle, pass >= 1; None without a duty cycle)."""

    name: str
    servo: str
    peak_rating_Nm: float
    servo_mass_kg: float
    required_Nm: float
    margin: float
    continuous_rating_Nm: float
    rms_Nm: float | None
    heat_margin: float | None
    ok: bool

    def to_dict(self) -> dict:
        return dataclass_dict(self)


@dataclass(frozen=True)
class Selection:
    """Result of the servo selection.

    Attributes:
        feasible: some choice meets every requirement.
        joints: per joint the choice (required torque = the worst total, no safety factor,
            with the chosen masses, from the rebuilt robot; margin = peak rating / required,
            ok when margin >= the safety factor and the RMS over the duty cycle is within
            the continuous rating).
        servo_mass_kg: sum of the chosen servos' masses; arm_mass_kg: the rebuilt arm's mass.
        arm_mass_model_kg: the arm mass the linear model predicted.
        verified: the rebuilt robot's torques meet every requirement.
        model_error_Nm: largest |gravity(rebuilt) − gravity(linear model)| over the set.
        iterations, cuts: constraint-generation rounds and configurations used as rows.
        configurations: size of the configuration set; safety_factor; message.
    """

    feasible: bool
    joints: list[JointChoice]
    servo_mass_kg: float | None
    arm_mass_kg: float | None
    arm_mass_model_kg: float | None
    verified: bool
    model_error_Nm: float | None
    iterations: int
    cuts: int
    configurations: int
    safety_factor: float
    catalogue_size: int
    message: str

    @property
    def servos(self) -> list[str]:
        return [j.servo for j in self.joints]

    def to_dict(self) -> dict:
        return dataclass_dict(self)


_PROOF_MARGIN_NM = 1e-6
"""How far (N·m) the torque bound must exceed the strongest servo to call the MILP
infeasible without solving it (well above HiGHS's feasibility tolerance)."""


def required_lower_bound(model: SelectionModel, mass_range: tuple[float, float]
                         ) -> np.ndarray:
    """A lower bound on the torque each joint must be rated for, whatever servos (masses in
    ``mass_range``, kg) are chosen: SF × max over the set of f_i + min over the mass box
    of |g_i(m) + n_i| (g is affine in m, so its range over the box is exact), N·m (nq,)."""
    lo_m, hi_m = mass_range
    d_lo, d_hi = lo_m - model.m0, hi_m - model.m0  # (nq,) the mass changes' ends
    lo_sum = hi_sum = 0.0
    for k in range(model.m0.size):  # by servo: (N, nq) slices, no (N, nq, nq) temporaries
        Ak = model.A[:, :, k]
        a, b = Ak * d_lo[k], Ak * d_hi[k]
        lo_sum, hi_sum = lo_sum + np.minimum(a, b), hi_sum + np.maximum(a, b)
    base = model.gravity0 + model.normal
    low, high = base + lo_sum, base + hi_sum
    gap = np.maximum(np.maximum(low, -high), 0.0)  # distance of [low, high] from 0
    return model.safety_factor * np.max(model.friction + gap, axis=0)


def solve_selection(model: SelectionModel, catalogue: list[Servo], max_iter: int = 50,
                    need: np.ndarray | None = None) -> tuple[np.ndarray | None, int, int]:
    """Constraint generation on the MILP: (servo index per joint or None, rounds, cuts);
    each round by :func:`~amdesign.sizing.combinations.lightest` over
    :func:`~amdesign.sizing.combinations.candidates`, or by HiGHS beyond
    :data:`ENUMERATE_MAX` combinations.

    When even the strongest servo is short of :func:`required_lower_bound` at some joint
    the MILP has no solution, and it is not solved (0 rounds, 0 cuts). ``need``: that
    bound over the catalogue's mass range, if the caller has it (N·m, per joint)."""
    nq = model.m0.size
    tau = np.array([s.peak_torque_Nm for s in catalogue])
    cont = np.array([s.continuous_torque_Nm for s in catalogue])
    mass = np.array([s.mass_kg for s in catalogue])
    if need is None:
        need = required_lower_bound(model, (float(mass.min()), float(mass.max())))
    if np.any(need > tau.max() + _PROOF_MARGIN_NM):
        return None, 0, 0
    keep = candidates(model, catalogue, need, _PROOF_MARGIN_NM)
    enumerate_ = math.prod(k.size for k in keep) <= ENUMERATE_MAX
    start = np.argmax(model.load(model.m0), axis=0)
    cuts = [{int(start[i])} for i in range(nq)]
    for it in range(1, max_iter + 1):
        choice = lightest(model, catalogue, cuts, keep, _TOL_NM) if enumerate_ \
            else _milp(model, catalogue, cuts)
        if choice is None:
            return None, it, sum(len(c) for c in cuts)
        m = mass[choice]
        T = tau[choice]
        if not np.all(model.heat_ok(m, cont[choice], _TOL_NM)):  # HiGHS's bound is safe
            raise AmdesignError("servo selection: the chosen servos fail the heat check the "
                                "selection imposed (a numerical tolerance problem)")
        load = model.safety_factor * model.load(m)  # (N, nq)
        viol = load - T[None, :]
        added = False
        for i in range(nq):
            r = int(np.argmax(viol[:, i]))
            if viol[r, i] > _TOL_NM and r not in cuts[i]:
                cuts[i].add(r)
                added = True
        if not added:
            return choice, it, sum(len(c) for c in cuts)
    raise AmdesignError(f"servo selection did not converge in {max_iter} rounds")


def brute_force_selection(model: SelectionModel, catalogue: list[Servo]
                          ) -> tuple[np.ndarray | None, float | None]:
    """Every combination of the catalogue over the whole set: (best indices, servo mass kg)."""
    nq = model.m0.size
    tau = np.array([s.peak_torque_Nm for s in catalogue])
    cont = np.array([s.continuous_torque_Nm for s in catalogue])
    mass = np.array([s.mass_kg for s in catalogue])
    best, best_mass = None, None
    for combo in itertools.product(range(len(catalogue)), repeat=nq):
        c = np.array(combo)
        total = float(mass[c].sum())
        if best_mass is not None and total >= best_mass - 1e-15:
            continue
        if np.all(tau[c] >= model.required(mass[c]) - _TOL_NM) and np.all(
                model.heat_ok(mass[c], cont[c], _TOL_NM)):
            best, best_mass = c, total
    return best, best_mass


URDF_REMASS_NOTE = ("URDF link masses kept as they are; each selected servo's catalogue "
                     "mass is added at its joint's origin, on the link before it (the "
                     "URDF's own actuator masses are not removed)")


def with_added_servo_masses(robot: Robot, masses_kg) -> Robot:
    """A copy of ``robot`` whose link before each arm joint carries that joint's servo
    mass (kg) as a point mass at the joint's origin (the selection's model, for a URDF)."""
    import pinocchio as pin

    model = robot.model.copy()
    for name, m in zip(robot.joint_names, masses_kg, strict=True):
        jid = model.getJointId(name)
        lever = np.asarray(model.jointPlacements[jid].translation)
        model.inertias[model.parents[jid]] = model.inertias[model.parents[jid]] + pin.Inertia(
            float(m), lever, np.zeros((3, 3)))
    return dataclasses.replace(robot, model=model, data=model.createData())


def with_servos(robot: Robot, servos: list[str]) -> Robot:
    """The same design with ``arm.servos`` replaced, rebuilt into a Robot (for a URDF: the
    servo masses added by :func:`with_added_servo_masses`, and the servos' ratings in place
    of the URDF's effort limits, :attr:`.Robot.fitted_servos`)."""
    if not robot.from_design:
        fitted = [robot.design.servo_named(s) for s in servos]
        built = with_added_servo_masses(robot, [s.mass_kg for s in fitted])
        return dataclasses.replace(
            built, fitted_servos=tuple(servos),
            effort_limit_Nm=np.array([s.peak_torque_Nm for s in fitted], dtype=float))
    design = robot.design
    if {s.name for s in design.catalogue}.issuperset(servos) \
            and len(servos) == len(design.arm.servos):
        # catalogue names in place of catalogue names: nothing the design's validation
        # checks changes, so the copy skips the dump and the validation
        arm = design.arm.model_copy(update={"servos": list(servos)})
        return robot_from_design(design.model_copy(update={"arm": arm}))
    data = design.model_dump()
    data["arm"]["servos"] = list(servos)
    return robot_from_design(design_from_dict(data, source="selected servos"))


def select_servos(robot: Robot, configs, load: LoadCase, catalogue: list[Servo] | None = None,
                  safety_factor: float | None = None,
                  engine: BatchStatics | None = None, duty: Duty | None = None) -> Selection:
    """Lightest servo per joint from ``catalogue`` (default: the design's), verified:
    the peak check over ``configs`` and, with ``duty``, the heat check over the duty
    cycle. An arm with a prismatic joint gets none (infeasible, saying so): the catalogue's
    servos are rotary."""
    cat = list(robot.design.catalogue if catalogue is None else catalogue)
    if not cat:
        raise AmdesignError("servo selection needs a non-empty catalogue")
    engine = engine or BatchStatics(robot)
    model = selection_model(robot, configs, load, safety_factor, engine, duty=duty)
    need = model.required(np.array([min(s.mass_kg for s in cat)] * model.m0.size))
    strongest = max(s.peak_torque_Nm for s in cat)
    short = [robot.joint_names[i] for i in range(need.size) if not need[i] <= strongest]
    n = int(model.configs.shape[0])

    def infeasible(message: str, rounds: int = 0, ncuts: int = 0) -> Selection:
        return Selection(
            feasible=False, joints=[], servo_mass_kg=None, arm_mass_kg=None,
            arm_mass_model_kg=None, verified=False, model_error_Nm=None, iterations=rounds,
            cuts=ncuts, configurations=n, safety_factor=model.safety_factor,
            catalogue_size=len(cat), message=message)

    slides = robot.joint_units.sliding
    if slides:  # a rotary servo's N·m rating cannot drive a slide's force
        i = robot.joint_names.index(slides[0])
        return infeasible(f"the catalogue's servos are rotary and joint {i + 1} "
                          f"({slides[0]}) is prismatic: it needs a linear actuator "
                          f"of peak force ≥ safety factor × required = {need[i]:.3g} N; no "
                          "selection made")
    if short:  # no solve: no servo is strong enough even at the lightest arm
        i = robot.joint_names.index(short[0])
        return infeasible(f"no catalogue servo's peak rating reaches safety factor × "
                          f"required = {need[i]:.3g} N·m at joint {i + 1} ({short[0]}); the "
                          f"strongest gives {strongest:.2f} N·m")
    choice, rounds, ncuts = solve_selection(model, cat)
    if choice is None:
        return infeasible("no catalogue combination passes both checks (peak: safety factor "
                          "× required within the peak rating; heat: the RMS over the duty "
                          f"cycle within the continuous rating); strongest peak "
                          f"{strongest:.2f} N·m", rounds, ncuts)
    names = [cat[k].name for k in choice]
    m = np.array([cat[k].mass_kg for k in choice])
    tau = np.array([cat[k].peak_torque_Nm for k in choice])
    cont = np.array([cat[k].continuous_torque_Nm for k in choice])
    arm_model = robot.arm_mass_kg + float(np.sum(m - model.m0))
    rebuilt = with_servos(robot, names)
    eng_b = BatchStatics(rebuilt)
    ts = torques(rebuilt, model.configs, load, eng_b)
    model_err = float(np.max(np.abs(ts.gravity - model.gravity(m))))
    worst = np.max(ts.total, axis=0)
    rms = None
    if duty is not None:  # the heat check on the rebuilt robot
        joint_ids = [rebuilt.model.getJointId(jn) for jn in rebuilt.joint_names]
        rb = duty_model(rebuilt, duty, load, eng_b, joint_ids)
        rms = rb.rms(np.zeros(rebuilt.nq))
    joints = []
    for i, jn in enumerate(robot.joint_names):
        margin = float(tau[i] / worst[i]) if worst[i] > 0 else float("inf")
        heat = None if rms is None else (float(cont[i] / rms[i]) if rms[i] > 0
                                         else float("inf"))
        joints.append(JointChoice(
            name=jn, servo=names[i], peak_rating_Nm=float(tau[i]), servo_mass_kg=float(m[i]),
            required_Nm=float(worst[i]), margin=margin, continuous_rating_Nm=float(cont[i]),
            rms_Nm=None if rms is None else float(rms[i]), heat_margin=heat,
            ok=bool(tau[i] >= model.safety_factor * worst[i] - 1e-9
                    and (heat is None or heat >= 1.0 - 1e-9)),
        ))
    verified = all(j.ok for j in joints)
    return Selection(
        feasible=True, joints=joints, servo_mass_kg=float(m.sum()),
        arm_mass_kg=float(rebuilt.arm_mass_kg), arm_mass_model_kg=arm_model, verified=verified,
        model_error_Nm=model_err, iterations=rounds, cuts=ncuts, configurations=n,
        safety_factor=model.safety_factor, catalogue_size=len(cat),
        message=("verified on the rebuilt model" if verified
                 else "the rebuilt model does not meet the requirement (see joints)")
        + ("" if robot.from_design else f"; {URDF_REMASS_NOTE}"),
    )
