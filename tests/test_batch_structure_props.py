"""Property tests of the plans shared by the chains of one structure (604541e).

A structure's plans are compiled from symbols valued by the *first* chain that asks;
every later chain of that structure binds them to its own numbers. These tests build
random serial chains (1-7 revolute/prismatic joints, aligned and unaligned axes, rotated
placements, zero and non-zero translations, masses and levers, the end-effector frame on
any link or on the body) directly as Pinocchio models, compile a structure's plans on
one chain and compute on another (random numbers, and numbers chosen to trip a plan
built on the first chain's values: equal lengths, every number ±1, levers that cancel
placements, lengths over 17 decades, huge lengths with tiny masses), and hold every
request kind against Pinocchio and against the plan compiled from the second chain's
own numbers. They also cover chains that differ only in a zero (which must not share),
the scalars of ``compute_into``, a negative mass, threads compiling one structure at
once, an evicted structure cache, perturbed example-robot-data arms, and the algebra of
:class:`~amdesign.kinematics._params.Table` (hypothesis). Lengths in m, masses in kg.
"""

from __future__ import annotations

import dataclasses
import math
import threading
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import amdesign.kinematics.batch as batch
from amdesign.kinematics import _structure
from amdesign.kinematics._params import Table
from amdesign.kinematics._structure import (
    chain_numbers,
    parameter_values,
    structure_key,
    structure_of,
)
from amdesign.kinematics.batch import BatchKinematics, Scalar

AXES = [np.array(a, float) for a in ((1, 0, 0), (0, 1, 0), (0, 0, 1), (0, -1, 0))]
ROTS = [np.eye(3), pin.rpy.rpyToMatrix(0, np.pi / 2, 0), pin.rpy.rpyToMatrix(np.pi / 2, 0, 0),
        pin.rpy.rpyToMatrix(0, 0, -np.pi / 2)]
REQUESTS = [dict(jacobian=True, com=True), dict(jacobian=True, statics=True),
            dict(jacobian=False, statics=True, levers=True),
            dict(jacobian=False, com=True, joints=True)]
MODES = (None, "equal", "ones", "cancel", "tiny", "huge")


@pytest.fixture(autouse=True)
def _fresh_structures(monkeypatch):
    """Each test starts with an empty structure cache (and leaves the real one alone)."""
    monkeypatch.setattr(_structure, "_STRUCTURES", {})


# --- random chains -----------------------------------------------------------------------


def random_spec(rng, nq: int | None = None) -> dict:
    """A structure: per joint (revolute, axis, placement rotation, which translation
    entries, mass and lever entries are non-zero); the ee frame's joint (-1: the body),
    rotation and non-zero translation entries; the root body's mass and lever."""
    nq = nq or int(rng.integers(1, 8))
    joints = []
    for _ in range(nq):
        if rng.random() < 0.25:
            axis = rng.normal(size=3)
            axis /= np.linalg.norm(axis)
        else:
            axis = AXES[rng.integers(len(AXES))]
        R = ROTS[rng.integers(len(ROTS))] if rng.random() < 0.8 else \
            pin.rpy.rpyToMatrix(*rng.uniform(-1, 1, 3))
        joints.append(dict(rev=bool(rng.random() < 0.75), axis=axis, R=R,
                           pmask=rng.random(3) < 0.6, mass=bool(rng.random() < 0.8),
                           lmask=rng.random(3) < 0.5))
    ee = dict(joint=int(rng.integers(-1, nq)) if rng.random() < 0.2 else nq - 1,
              R=ROTS[rng.integers(len(ROTS))], mask=rng.random(3) < 0.6)
    return dict(joints=joints, ee=ee, root=dict(mass=bool(rng.random() < 0.8),
                                                lmask=rng.random(3) < 0.5))


def random_numbers(rng, spec: dict, mode: str | None = None) -> dict:
    """Numbers for ``spec``, non-zero exactly where its masks say; ``mode`` (see the
    module docstring) picks adversarial ones."""

    def vec(mask):
        v = rng.uniform(-0.3, 0.3, 3)
        v[np.abs(v) < 1e-3] = 1e-3
        return np.where(mask, v, 0.0)

    n = dict(joints=[dict(p=vec(j["pmask"]), m=float(rng.uniform(0.01, 2.0)) * j["mass"],
                          c=vec(j["lmask"])) for j in spec["joints"]],
             ee_p=vec(spec["ee"]["mask"]), root_m=float(rng.uniform(0.5, 3.0)) *
             spec["root"]["mass"], root_c=vec(spec["root"]["lmask"]))
    L = float(rng.choice([0.1, 0.25, 1.0]))
    for j, s in zip(n["joints"], spec["joints"], strict=True):
        if mode == "equal":
            j.update(p=np.where(s["pmask"], L, 0.0), c=np.where(s["lmask"], L, 0.0),
                     m=float(s["mass"]))
        elif mode == "ones":
            sign = rng.choice([-1.0, 1.0], 3)
            j.update(p=np.where(s["pmask"], sign, 0.0), c=np.where(s["lmask"], -sign, 0.0),
                     m=float(s["mass"]))
        elif mode == "cancel":
            j["c"] = np.where(s["lmask"] & s["pmask"], -j["p"], j["c"])
        elif mode == "tiny":
            mag = 10.0 ** rng.uniform(-14, 3, 3) * rng.choice([-1.0, 1.0], 3)
            j.update(p=np.where(s["pmask"], mag, 0.0),
                     m=float(10.0 ** rng.uniform(-12, 3)) * s["mass"])
        elif mode == "huge":
            j.update(p=j["p"] * 1e6, c=j["c"] * 1e6, m=j["m"] * 1e-6)
    if mode in ("equal", "ones"):
        n["ee_p"] = np.where(spec["ee"]["mask"], L if mode == "equal" else -1.0, 0.0)
        n["root_m"] = float(spec["root"]["mass"])
    if mode == "cancel":
        last, ee = n["joints"][-1]["p"], spec["ee"]["mask"]
        n["ee_p"] = np.where(ee & spec["joints"][-1]["pmask"], -last, n["ee_p"])
    return n


def build(spec: dict, nums: dict, gravity=(0.0, 0.0, -9.81)) -> SimpleNamespace:
    """What BatchKinematics reads of a Robot (model, joint_names, ee_frame_id, name)."""
    model = pin.Model()
    model.gravity.linear = np.array(gravity, float)
    parent, names = 0, []
    for k, (j, n) in enumerate(zip(spec["joints"], nums["joints"], strict=True)):
        aligned = np.array_equal(j["axis"], [1.0, 0.0, 0.0])
        if j["rev"]:
            jm = pin.JointModelRX() if aligned else pin.JointModelRevoluteUnaligned(j["axis"])
        else:
            jm = pin.JointModelPX() if aligned else pin.JointModelPrismaticUnaligned(j["axis"])
        parent = model.addJoint(parent, jm, pin.SE3(j["R"], n["p"]), f"j{k}")
        inertia = np.diag([1e-3, 2e-3, 1.5e-3]) * abs(n["m"])
        # set, not appended: appending a negative mass to the joint's empty body gives a
        # lever of ~1e14 m (Pinocchio divides by the summed mass with a guard)
        model.inertias[parent] = pin.Inertia(n["m"], n["c"], inertia)
        names.append(f"j{k}")
    model.inertias[0] = pin.Inertia(nums["root_m"], nums["root_c"], np.eye(3) * 0.01)
    e = spec["ee"]
    fid = model.addFrame(pin.Frame("tip", e["joint"] + 1, 0, pin.SE3(e["R"], nums["ee_p"]),
                                   pin.FrameType.OP_FRAME))
    return SimpleNamespace(model=model, data=model.createData(), joint_names=names,
                           ee_frame_id=fid, name="random")


def reference(robot, Q) -> dict[str, np.ndarray]:
    """Pinocchio's p, R, J (linear, LOCAL_WORLD_ALIGNED), whole-vehicle CoM, generalised
    gravity, joint origins and joint axes (body frame) of every row of ``Q``."""
    m, d = robot.model, robot.data
    out: dict[str, list] = {k: [] for k in ("p", "R", "J", "C", "G", "Pj", "Aj")}
    for q in Q:
        pin.framesForwardKinematics(m, d, q)
        J = pin.computeFrameJacobian(m, d, q, robot.ee_frame_id, pin.LOCAL_WORLD_ALIGNED)
        out["G"].append(np.asarray(pin.computeGeneralizedGravity(m, d, q)).reshape(-1))
        M = d.oMf[robot.ee_frame_id]
        total = m.inertias[0].copy()
        axes = []
        for j in range(1, m.njoints):
            total += d.oMi[j].act(m.inertias[j])
            jd = m.joints[j].createData()
            m.joints[j].calc(jd, q)
            S = np.array(jd.S).reshape(6)
            axes.append(d.oMi[j].rotation @ (S[3:] if np.linalg.norm(S[3:]) > 0.5 else S[:3]))
        out["p"].append(M.translation.copy())
        out["R"].append(M.rotation.copy())
        out["J"].append(np.asarray(J).reshape(6, -1)[:3].copy())
        out["C"].append(np.array(total.lever))
        out["Pj"].append([d.oMi[j].translation.copy() for j in range(1, m.njoints)])
        out["Aj"].append(axes)
    return {k: np.array(v) for k, v in out.items()}


def outputs(eng: BatchKinematics, Q, robot) -> dict[tuple, np.ndarray]:
    """Every output of every request kind, keyed by (request number, output name); the
    gravity of a ``levers`` request as −V g with the model's gravity."""
    out = {}
    for i, req in enumerate(REQUESTS):
        if req.get("com") and not eng.total_mass_kg > 0.0:
            continue
        r = eng.compute(Q, **req)
        out[i, "p"], out[i, "R"] = r.p_ee_body, r.R_ee_body
        for key, value in (("J", r.J_ee_world), ("C", r.com_body), ("Pj", r.joint_pos_body),
                           ("Aj", r.joint_axis_body), ("G", r.gravity_Nm)):
            if value is not None:
                out[i, key] = value
        if r.gravity_lever is not None:
            out[i, "G"] = -(r.gravity_lever @ robot.model.gravity.linear)
    return out


def own(robot) -> BatchKinematics:
    """An engine that compiles its own plans (the shared ones refuse its numbers)."""
    eng = BatchKinematics(robot, threads=1)
    eng._values = [math.nan] * len(parameter_values(eng))
    return eng


def tolerances(robot, ref) -> dict[str, float]:
    """Absolute tolerances per output: 1e-12 of the output's scale (positions for J, whose
    columns are differences of positions; Σ|m| over |Σm| for the CoM)."""
    masses = [float(i.mass) for i in robot.model.inertias]
    reach = 1.0 + max(float(np.max(np.abs(ref["p"]))), float(np.max(np.abs(ref["Pj"]))))
    spread = sum(abs(x) for x in masses) / max(abs(sum(masses)), 1e-300)
    lever = 9.81 * sum(abs(x) for x in masses) * reach
    return {"p": 1e-12 * reach, "R": 1e-12, "J": 1e-12 * reach, "Pj": 1e-12 * reach,
            "Aj": 1e-12, "C": 1e-12 * reach * spread, "G": 1e-12 * (1.0 + lever)}


def check_pair(a, b, Q, where: str) -> None:
    """Compile every request on chain ``a``, compute on chain ``b`` (same structure):
    Pinocchio's numbers, and those of ``b``'s own plans."""
    ea, eb = BatchKinematics(a, threads=1), BatchKinematics(b, threads=1)
    assert structure_key(ea) == structure_key(eb), where
    outputs(ea, Q[:1], a)  # the structure's plans, from a's values
    assert structure_of(eb) is structure_of(ea)
    ref = reference(b, Q)
    tol = tolerances(b, ref)
    mine, theirs = outputs(eb, Q, b), outputs(own(b), Q, b)
    assert mine.keys() == theirs.keys()
    for (i, name), got in mine.items():
        np.testing.assert_allclose(got, ref[name], rtol=0, atol=tol[name],
                                   err_msg=f"{where} {REQUESTS[i]} {name} vs Pinocchio")
        np.testing.assert_allclose(got, theirs[i, name], rtol=0, atol=tol[name] / 10,
                                   err_msg=f"{where} {REQUESTS[i]} {name} vs own plan")


@pytest.mark.parametrize("mode_b", MODES)
@pytest.mark.parametrize("mode_a", MODES)
def test_a_plan_compiled_on_one_chain_serves_another(mode_a, mode_b):
    """36 mode pairs x 3 random structures: a's values decide nothing wrong for b."""
    base = 1000 * MODES.index(mode_a) + 100 * MODES.index(mode_b)
    for seed in range(base, base + 3):
        rng = np.random.default_rng(seed)
        spec = random_spec(rng)
        a = build(spec, random_numbers(rng, spec, mode_a))
        b = build(spec, random_numbers(rng, spec, mode_b))
        _structure._STRUCTURES.clear()
        check_pair(a, b, rng.uniform(-2.0, 2.0, (30, len(spec["joints"]))),
                   f"seed {seed} ({mode_a} -> {mode_b})")


@pytest.mark.parametrize("nq", [1, 2, 7, 9])
def test_short_and_long_chains(nq):
    for seed in range(3):
        rng = np.random.default_rng(50 + 10 * nq + seed)
        spec = random_spec(rng, nq)
        a, b = (build(spec, random_numbers(rng, spec)) for _ in range(2))
        _structure._STRUCTURES.clear()
        check_pair(a, b, rng.uniform(-2.0, 2.0, (20, nq)), f"nq {nq} seed {seed}")


def _flip(rng, spec: dict) -> dict:
    """``spec`` with one zero made non-zero or one non-zero made zero (a translation, lever,
    mass, ee translation or root mass entry)."""
    spec = {**spec, "joints": [dict(j, pmask=j["pmask"].copy(), lmask=j["lmask"].copy())
                               for j in spec["joints"]],
            "ee": dict(spec["ee"], mask=spec["ee"]["mask"].copy()), "root": dict(spec["root"])}
    k, i = int(rng.integers(len(spec["joints"]))), int(rng.integers(3))
    what = int(rng.integers(5))
    if what == 0:
        spec["joints"][k]["pmask"][i] ^= True
    elif what == 1:
        spec["joints"][k]["lmask"][i] ^= True
        spec["joints"][k]["mass"] = True
    elif what == 2:
        spec["joints"][k]["mass"] ^= True
    elif what == 3:
        spec["ee"]["mask"][i] ^= True
    else:
        spec["root"]["mass"] ^= True
    return spec


def test_chains_that_differ_in_a_zero_do_not_share():
    """A zero decides the plan (terms vanish): a chain with one number more or one less
    is another structure, and the second chain's numbers come out right."""
    for seed in range(40):
        rng = np.random.default_rng(7000 + seed)
        spec = random_spec(rng)
        other = _flip(rng, spec)
        a, b = build(spec, random_numbers(rng, spec)), build(other, random_numbers(rng, other))
        ea, eb = BatchKinematics(a, threads=1), BatchKinematics(b, threads=1)
        Q = rng.uniform(-2.0, 2.0, (10, len(spec["joints"])))
        outputs(ea, Q[:1], a)
        ref = reference(b, Q)
        tol = tolerances(b, ref)
        for (i, name), got in outputs(eb, Q, b).items():
            np.testing.assert_allclose(got, ref[name], rtol=0, atol=tol[name],
                                       err_msg=f"seed {seed} {REQUESTS[i]} {name}")
        assert structure_key(ea) != structure_key(eb), seed


def test_parameter_order_matches_the_structure():
    """The parameter vector of a chain is in the order of its structure's parameters
    (made from another chain): the same count, and the first chain's own values."""
    for seed in range(30):
        rng = np.random.default_rng(8000 + seed)
        spec = random_spec(rng)
        a, b = (BatchKinematics(build(spec, random_numbers(rng, spec, m)), threads=1)
                for m in (None, "tiny"))
        st_ = structure_of(a)
        params = [s for s in st_.table.syms if s.op == "p"]
        assert [s.v for s in params] == parameter_values(a)
        assert len(parameter_values(b)) == len(params) == st_.table.n_params
        table = Table()
        chain_numbers(b, table.param)
        assert [s.v for s in table.syms if s.op == "p"] == parameter_values(b)


def _scalars(nq: int) -> tuple[Scalar, ...]:
    n, t, o = (0.8, 0.36, 0.48), (0.0, 0.6, 0.8), (0.05, -0.02, 0.1)
    sc = (Scalar("cos", "dot_R", n, t), Scalar("along", "dot_p", n), Scalar("d2", "dist2", o),
          Scalar("cx", "dot_R", (1.0, 0.0, 0.0), (0.0, 0.0, -1.0)))
    return sc + ((Scalar("det", "det_J", (0.0, 0.0, 0.0)),) if nq == 3 else ())


def _into(eng, Q, jacobian: bool, sc) -> dict[str, np.ndarray]:
    m = Q.shape[0]
    out = {"p": np.empty((3, m)), "J": np.empty((3, eng.nq, m)), "C": np.empty((3, m))}
    out.update({s.name: np.empty(m) for s in sc})
    eng.compute_into(np.ascontiguousarray(Q), out, jacobian, True, sc)
    return out


def test_compute_into_scalars_of_a_shared_plan():
    """dot_R, dot_p, dist2 and det_J computed in the shared plan: Pinocchio's formulas
    and the chain's own plan (with and without the Jacobian)."""
    for seed in range(24):
        rng = np.random.default_rng(9000 + seed)
        spec = random_spec(rng, 3 if seed % 2 else None)
        spec["root"]["mass"] = True  # compute_into always asks for the CoM
        a = build(spec, random_numbers(rng, spec, MODES[seed % 6]))
        b = build(spec, random_numbers(rng, spec, MODES[(seed // 6) % 6]))
        nq = len(spec["joints"])
        sc = _scalars(nq)
        Q = rng.uniform(-2.0, 2.0, (25, nq))
        _structure._STRUCTURES.clear()
        ea = BatchKinematics(a, threads=1)
        for jac in (True, False):
            _into(ea, Q[:1], jac, sc)
        ref = reference(b, Q)
        tol = tolerances(b, ref)
        for jac in (True, False):
            got = _into(BatchKinematics(b, threads=1), Q, jac, sc)
            theirs = _into(own(b), Q, jac, sc)
            p, R, J = ref["p"], ref["R"], ref["J"]
            want = {"p": p.T, "C": ref["C"].T, "cos": np.einsum("i,nij,j->n", sc[0].u, R, sc[0].v),
                    "along": p @ np.array(sc[1].u), "d2": np.sum((p - sc[2].u) ** 2, axis=1),
                    "cx": -R[:, 0, 2]}
            if jac:
                want["J"] = J.transpose(1, 2, 0)
            if nq == 3:
                want["det"] = np.linalg.det(J)
            scale = {"p": tol["p"], "C": tol["C"], "J": tol["J"], "cos": 1e-12, "cx": 1e-12,
                     "along": tol["p"], "d2": tol["p"] * (1.0 + np.max(np.abs(p))),
                     "det": tol["J"] * (1.0 + np.max(np.abs(J))) ** 2}
            for name, value in want.items():
                np.testing.assert_allclose(got[name], value, rtol=0, atol=scale[name],
                                           err_msg=f"seed {seed} {name} jac={jac}")
                np.testing.assert_allclose(got[name], theirs[name], rtol=0,
                                           atol=scale[name] / 10,
                                           err_msg=f"seed {seed} {name} own jac={jac}")


def test_a_negative_mass_on_the_first_chain():
    """The key tells masses apart by zero / non-zero: a chain whose body has a negative
    mass shares the plans of the chains whose body has a positive one, so the CoM must
    take that body whatever its sign (``jt.mass > 0`` dropped it for every chain)."""
    rng = np.random.default_rng(3)
    spec = random_spec(rng, 3)
    for j in spec["joints"]:
        j["mass"] = True
    spec["root"]["mass"] = True
    na, nb = random_numbers(rng, spec), random_numbers(rng, spec)
    na["joints"][1]["m"] = -0.2
    Q = rng.uniform(-2.0, 2.0, (20, 3))
    check_pair(build(spec, na), build(spec, nb), Q, "negative first")
    _structure._STRUCTURES.clear()
    check_pair(build(spec, nb), build(spec, na), Q, "negative second")


def test_threads_compiling_one_structure_at_once(monkeypatch):
    """Engines of one structure compile its plans in several threads at once (and
    compute in chunks on two threads): every chain still gets Pinocchio's numbers."""
    monkeypatch.setattr(batch, "CHUNK", 7)
    rng = np.random.default_rng(12)
    specs = [random_spec(rng, n) for n in (3, 6)]
    robots = [build(s, random_numbers(rng, s)) for s in specs for _ in range(3)]
    Q = {n: rng.uniform(-2.0, 2.0, (40, n)) for n in (3, 6)}
    start = threading.Barrier(len(robots) * 2)
    results, errors = {}, []

    def work(i: int, order: int) -> None:
        try:
            r = robots[i]
            eng = BatchKinematics(r, threads=2)
            start.wait()
            reqs = REQUESTS if order == 0 else REQUESTS[::-1]
            for req in reqs:
                results[i, order, str(req)] = eng.compute(Q[eng.nq], **req)
        except BaseException as exc:  # noqa: BLE001 - reported below
            errors.append(exc)

    threads = [threading.Thread(target=work, args=(i, o)) for i in range(len(robots))
               for o in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    assert len(_structure._STRUCTURES) == 2
    for i, r in enumerate(robots):
        ref = reference(r, Q[len(r.joint_names)])
        tol = tolerances(r, ref)
        for order in (0, 1):
            for req in REQUESTS:
                res = results[i, order, str(req)]
                for name, got in (("p", res.p_ee_body), ("J", res.J_ee_world),
                                  ("C", res.com_body), ("Pj", res.joint_pos_body),
                                  ("G", res.gravity_Nm)):
                    if got is not None:
                        np.testing.assert_allclose(got, ref[name], rtol=0, atol=tol[name],
                                                   err_msg=f"robot {i} {req} {name}")


def test_an_evicted_structure_cache(monkeypatch):
    """Past MAX_STRUCTURES the cache is emptied: engines keep their bound plans, ask new
    requests of a new structure made from whichever chain comes first, and stay right."""
    monkeypatch.setattr(_structure, "MAX_STRUCTURES", 2)
    rng = np.random.default_rng(21)
    specs = [random_spec(rng, n) for n in (2, 3, 4, 5)]
    pairs = [[build(s, random_numbers(rng, s)) for _ in range(2)] for s in specs]
    engines = [[BatchKinematics(r, threads=1) for r in p] for p in pairs]
    Qs = [rng.uniform(-2.0, 2.0, (15, len(s["joints"]))) for s in specs]
    for i, req in enumerate(REQUESTS):  # request i of every structure, round and round
        for k in range(len(specs)):
            for j in (0, 1) if (i + k) % 2 else (1, 0):
                engines[k][j].compute(Qs[k], **req)
                assert len(_structure._STRUCTURES) <= 2
    for k in range(len(specs)):
        for j in (0, 1):
            r = pairs[k][j]
            ref = reference(r, Qs[k])
            tol = tolerances(r, ref)
            for (_, name), got in outputs(engines[k][j], Qs[k], r).items():
                np.testing.assert_allclose(got, ref[name], rtol=0, atol=tol[name],
                                           err_msg=f"structure {k} chain {j} {name}")


@pytest.mark.parametrize("relative,frame", [
    ("ur_description/urdf/ur5_robot.urdf", "tool0"),
    ("panda_description/urdf/panda.urdf", "panda_hand"),
    ("panda_description/urdf/panda.urdf", "panda_link5"),
])
def test_perturbed_example_robot_data_arms(relative, frame):
    """An example-robot-data arm compiles the structure; copies with every non-zero
    placement entry, mass and lever scaled (one copy: two links made of equal length)
    compute on it."""
    from amdesign.robot import example_robot_urdf, load_robot

    robot = load_robot(example_robot_urdf(relative), frame)
    rng = np.random.default_rng(4)
    Q = rng.uniform(robot.q_lower, robot.q_upper, (25, robot.nq))
    outputs(BatchKinematics(robot, threads=1), Q[:1], robot)
    for equal in (False, True):
        model = robot.model.copy()
        for j in range(1, model.njoints):
            pl = model.jointPlacements[j].copy()
            t = np.array(pl.translation)
            t = np.where(np.abs(t) >= 1e-15, t * rng.uniform(0.5, 1.5, 3), 0.0)
            if equal:
                t = np.where(np.abs(t) >= 1e-15, np.sign(t) * 0.1, 0.0)
            pl.translation = t
            model.jointPlacements[j] = pl
            inertia = model.inertias[j]
            if inertia.mass != 0.0:
                lever = np.array(inertia.lever)
                lever = np.where(np.abs(lever) >= 1e-15, lever * rng.uniform(0.5, 2.0, 3), 0.0)
                model.inertias[j] = pin.Inertia(inertia.mass * rng.uniform(0.5, 2.0), lever,
                                                inertia.inertia)
        other = dataclasses.replace(robot, model=model, data=model.createData())
        eng = BatchKinematics(other, threads=1)
        assert structure_key(eng) == structure_key(BatchKinematics(robot, threads=1))
        ref = reference(other, Q)
        tol = tolerances(other, ref)
        for (i, name), got in outputs(eng, Q, other).items():
            np.testing.assert_allclose(got, ref[name], rtol=0, atol=tol[name],
                                       err_msg=f"{frame} equal={equal} {REQUESTS[i]} {name}")


# --- the symbols' algebra --------------------------------------------------------------------

_LEAF = st.one_of(st.integers(0, 3).map(lambda i: ("p", i)),
                  st.sampled_from([0.0, 1.0, -1.0, 2.0, 0.5, -3.0, 1e-9]).map(lambda f: ("f", f)))


def _tree(depth: int):
    if depth == 0:
        return _LEAF
    sub = _tree(depth - 1)
    # divisions by a parameter times a float only (as a plan divides by a coefficient)
    den = st.tuples(st.integers(0, 3), st.sampled_from([1.0, -2.0, 0.25]))
    return st.one_of(sub, st.tuples(st.sampled_from(["add", "sub", "mul"]), sub, sub),
                     st.tuples(st.just("div"), sub, den))


def _eval(node, p, sym=None, mag=False):
    """The tree's value with floats ``p`` (``mag``: a bound on its terms' magnitudes), or
    with the symbols ``sym``."""
    if node[0] == "p":
        x = p[node[1]] if sym is None else sym[node[1]]
        return abs(x) if mag else x
    if node[0] == "f":
        return abs(node[1]) if mag else node[1]
    op, a = node[0], _eval(node[1], p, sym, mag)
    if op == "div":
        i, k = node[2]
        d = (p[i] if sym is None else sym[i]) * k
        return (a / abs(d)) if mag else a / d
    b = _eval(node[2], p, sym, mag)
    if mag:
        return a * b if op == "mul" else a + b
    return {"add": a + b, "sub": a - b, "mul": a * b}[op]


@settings(derandomize=True, max_examples=300, deadline=None)
@given(_tree(3), st.lists(st.floats(0.05, 20.0), min_size=4, max_size=4),
       st.lists(st.floats(0.05, 20.0), min_size=4, max_size=4),
       st.lists(st.booleans(), min_size=4, max_size=4))
def test_symbols_evaluate_as_the_float_build(tree, first, second, signs):
    """An expression built on symbols valued by ``first`` (its simplifications: x + 0,
    x·1, x·0, k·A ± k'·A, k·(k'·S), (k·S)/(k'·S)) evaluates, for ``second``, to what the
    same expression of floats gives."""
    second = [-x if s else x for x, s in zip(second, signs, strict=True)]
    table = Table()
    syms = [table.param(v) for v in first]
    built = _eval(tree, first, syms)
    want, bound = _eval(tree, second), _eval(tree, second, mag=True)
    if isinstance(built, float):  # folded to a number: the same for any values
        assert abs(built - _eval(tree, first)) <= 1e-12 * (1.0 + _eval(tree, first, mag=True))
        assert abs(built - want) <= 1e-12 * (1.0 + bound)
        return
    assert abs(built.v - _eval(tree, first)) <= 1e-12 * (1.0 + _eval(tree, first, mag=True))
    (got,) = table.evaluator([built])(second)
    assert abs(got - want) <= 1e-12 * (1.0 + bound), (got, want)


def test_evaluator_constants_not_finite_or_signed_zero():
    """Non-finite literals go through the constants tuple (repr(inf) is not Python), and a
    value that is not finite makes bind refuse; −0.0 stays a float literal."""
    from amdesign.kinematics._plan import _Plan, bind

    table = Table()
    a, b = table.param(2.0), table.param(3.0)
    big, neg = a * math.inf, (-0.0) - b
    f = table.evaluator([big, neg, a * 1e-300, b / a])
    vals = f([4.0, 5.0])
    assert vals[0] == math.inf and vals[1] == -5.0 and vals[2] == 4.0 * 1e-300 and vals[3] == 1.25
    plan = _Plan(steps=(("muls", 1, 0, big),), n_scratch=0, outputs=(), fills=(), copies=(),
                 symbols=(big,))
    assert bind(plan, f([4.0, 5.0])[:1]) is None
    assert table.evaluator([b / a])([0.0, 1.0]) is None


# --- defects the review found, fixed ----------------------------------------------------


def test_a_chains_numbers_do_not_depend_on_which_chain_compiled_first():
    """The same candidate, alone in a process or after another candidate of its
    structure: the optimiser's 'same numbers wherever it runs' needs the same bits."""
    from amdesign.design import default_design
    from amdesign.robot import robot_from_design

    design = default_design()
    target = robot_from_design(design.with_lengths([0.06, 0.3, 0.2]))
    Q = np.random.default_rng(0).uniform(target.q_lower, target.q_upper, (2000, 3))
    alone = BatchKinematics(target, threads=1).compute(Q, statics=True).gravity_Nm
    _structure._STRUCTURES.clear()
    first = BatchKinematics(robot_from_design(design.with_lengths([0.3, 0.06, 0.2])),
                            threads=1)
    first.compute(Q[:1], statics=True)
    after = BatchKinematics(target, threads=1).compute(Q, statics=True).gravity_Nm
    assert np.array_equal(alone, after), float(np.max(np.abs(alone - after)))


def test_a_child_forked_while_another_thread_compiles_can_compile():
    import os
    import signal

    eng = BatchKinematics(build(*_one_chain()), threads=1)
    held, release = threading.Event(), threading.Event()

    def holder() -> None:  # another thread compiling (the lock held) at the fork
        with _structure.LOCK:
            held.set()
            release.wait()

    t = threading.Thread(target=holder)
    t.start()
    held.wait()
    pid = os.fork()
    if pid == 0:  # the child: a plan not compiled yet; SIGALRM ends it if it blocks
        signal.alarm(1)
        eng.compute(np.zeros((1, eng.nq)))
        os._exit(0)
    release.set()
    t.join()
    _, status = os.waitpid(pid, 0)
    assert os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0


def _one_chain() -> tuple[dict, dict]:
    rng = np.random.default_rng(1)
    spec = random_spec(rng, 3)
    return spec, random_numbers(rng, spec)
