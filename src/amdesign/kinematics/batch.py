"""A batched kinematics engine: FK, translational Jacobians and CoM for N configurations.

The chain is read once from the Pinocchio model (joint placements, joint axes from
each joint's motion subspace, body inertias, the end-effector frame placement) and
compiled, once per kind of request, into a flat *plan*: a list of elementwise numpy
operations on (chunk,) rows with preassigned scratch buffers (``out=``), run chunk by
chunk with no per-chunk symbolic work. The chain's lengths, masses and levers enter a
plan as run-time constants, so chains that differ only in those numbers share one
compiled plan, each bound to its own numbers (:mod:`._structure`). Any serial chain of
1-DoF revolute or prismatic joints works (aligned or unaligned axes). Results agree
with Pinocchio to ~1e-12; the work is done in chunks so memory stays bounded at any N.

How the plan stays short (all exact, decided from the model's numbers; a run-time
constant is never taken for 0 or ±1):
- entries are linear combinations ``const + Σ coef·node`` of computed rows, so sums,
  sign flips, scalings and products with the constants 0 and ±1 of axis-aligned joints
  cost nothing until a product or an output needs a row;
- identical sub-expressions are computed once; rows no output needs are never computed;
- cos and sin come from one tangent of the half angle;
- consecutive joints about the same axis (parallel pitch joints) add their angles
  (``Rot(a, q2) · Rot(a, q3) = Rot(a, q2 + q3)``) instead of multiplying rotations;
- outputs are written in place into the result arrays.

Frames: positions and rotations are in the body frame (the fixed base);
``jacobian`` is the linear part of the end-effector Jacobian, LOCAL_WORLD_ALIGNED.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from amdesign.errors import ConfigurationError, UrdfError
from amdesign.kinematics._expr import (
    _c,
    _Chain,
    _cmat,
    _cvec,
    _Graph,
    _Joint,
    _Lin,
    _lin_add,
    _lin_scale,
    _matmul,
    _pieces,
    _vadd,
    _Vec,
)
from amdesign.kinematics._params import exact
from amdesign.kinematics._plan import _compile, _Plan, _run
from amdesign.kinematics._scalars import Scalar, scalar_outputs
from amdesign.kinematics._structure import Numbers, chain_numbers, shared_plan
from amdesign.robot import Robot

__all__ = ["BatchKinematics", "BatchResult", "Scalar"]

CHUNK = 65536
"""Configurations processed at once (measured: large chunks keep the threads busy)."""
@dataclass(frozen=True)
class BatchResult:
    """FK of N configurations: ``p_ee_body`` (N,3) m, ``R_ee_body`` (N,3,3),
    ``J_ee_world`` (N,3,nq) m/rad (None unless asked), ``com_body`` (N,3) m (None unless asked).

    With ``statics``: ``joint_pos_body`` (N, nj, 3) joint origins, m; ``joint_axis_body``
    (N, nj, 3) unit joint axes; ``gravity_Nm`` (N, nq) Pinocchio's generalised gravity
    (the torque that holds the arm still with the body level), N·m.
    """

    p_ee_body: np.ndarray
    R_ee_body: np.ndarray
    J_ee_world: np.ndarray | None
    com_body: np.ndarray | None
    joint_pos_body: np.ndarray | None = None
    joint_axis_body: np.ndarray | None = None
    gravity_Nm: np.ndarray | None = None
    gravity_lever: np.ndarray | None = None
    """With ``levers``: (N, nq, 3) m·kg, the gravity torque is ``−gravity_lever @ g`` for
    any gravity g (3,) m/s² in body axes (instead of ``gravity_Nm`` at one g)."""


class BatchKinematics:
    """Vectorised forward kinematics of a :class:`Robot`'s arm chain."""

    def __init__(self, robot: Robot, threads: int | None = None, gravity=None) -> None:
        """Read the chain of ``robot``; ``threads`` (default: all cores) share the chunks.

        ``gravity`` (3,) m/s², body frame, replaces the model's gravity in the gravity
        torques (a tilted body sees gravity off its z axis).

        numpy releases the GIL inside its loops, so chunks run in parallel threads;
        every chunk writes its own slice, so the result does not depend on ``threads``.
        """
        model = robot.model
        self.threads = max(1, threads if threads is not None else (os.cpu_count() or 1))
        self.nq = model.nq
        self.joint_names = list(robot.joint_names)
        q0 = pin.neutral(model)
        joints: list[_Joint] = []
        for j in range(1, model.njoints):
            jm = model.joints[j]
            jd = jm.createData()
            jm.calc(jd, q0)
            S = np.array(jd.S).reshape(6)
            lin, ang = S[:3], S[3:]
            revolute = bool(np.linalg.norm(ang) > 0.5)
            axis = ang if revolute else lin
            place = model.jointPlacements[j]
            inertia = model.inertias[j]
            joints.append(
                _Joint(
                    parent=model.parents[j] - 1,
                    R_place=np.array(place.rotation),
                    p_place=np.array(place.translation),
                    axis=axis / np.linalg.norm(axis),
                    revolute=revolute,
                    col=model.idx_qs[j],
                    mass=float(inertia.mass),
                    lever=np.array(inertia.lever),
                )
            )
        self._joints = joints
        frame = model.frames[robot.ee_frame_id]
        self._ee_joint = frame.parentJoint - 1
        self._ee_R = np.array(frame.placement.rotation)
        self._ee_p = np.array(frame.placement.translation)
        root = model.inertias[0]
        self._root_mass = float(root.mass)
        self._root_mc = float(root.mass) * np.array(root.lever)
        self.robot_name = robot.name
        self.total_mass_kg = self._root_mass + sum(jt.mass for jt in joints)
        self._gravity = np.array(model.gravity.linear if gravity is None else gravity,
                                 dtype=float)
        self._plans: dict[tuple, _Plan] = {}
        self._values: list[float] | None = None  # the parameter vector (made on first use)

    def _plan(self, jacobian: bool, com: bool, statics: bool = False, rotation: bool = True,
              scalars: tuple[Scalar, ...] = (), joints: bool = False, levers: bool = False
              ) -> _Plan:
        """The compiled plan of a request, bound to this chain's numbers: compiled once
        per structure (:mod:`._structure`: chains that differ only in lengths, masses and
        levers share it), or for this chain alone when the shared one cannot take its
        numbers."""
        joints = joints and not statics  # the statics outputs hold the joint origins
        levers = levers and statics
        key = (jacobian, com, statics, rotation, scalars) + ((True,) if joints else ()) \
            + (("levers",) if levers else ())
        if key in self._plans:
            return self._plans[key]
        request = (jacobian, com, statics, rotation, scalars, joints, levers)
        if com and not self.total_mass_kg > 0.0:
            raise UrdfError(f"robot '{self.robot_name}' has no mass (no <inertial> on any "
                            "link of its URDF): the CoG shift and the loads need masses")
        plan = shared_plan(self, key, request)
        if plan is None:  # a long chain, or numbers the shared plan cannot take: its own
            plan = self._build_plan(*request, nums=chain_numbers(self, float))
        self._plans[key] = plan
        return plan

    def _statics_outputs(self, g: _Graph, chain: _Chain, nums: Numbers, levers: bool = False
                         ) -> list[tuple[str, tuple, _Lin]]:
        """Joint origins and axes, and the gravity torque of every joint (``levers``: the
        vectors ``V_j`` with τ_j = −g · V_j instead, so that g is given at run time).

        Gravity: τ_j = −g · (w_j × (S_j − M_j p_j)) for a revolute joint and
        τ_j = −M_j (a_j · g) for a prismatic one, with M_j and S_j the mass and first mass
        moment (Σ m_b c_b) of the bodies joint j carries.
        """
        joints = nums.joints
        n = len(joints)
        moment: list[_Vec] = []
        for k, jt in enumerate(joints):
            c_k = _vadd(chain.p[k], chain.apply(k, _cvec(jt.lever)))
            moment.append([_lin_scale(x, jt.mass) for x in c_k])
        sub_m = [jt.mass for jt in joints]
        sub_mc = [list(m) for m in moment]
        for k in range(n - 1, -1, -1):
            par = joints[k].parent
            if par >= 0:
                sub_m[par] += sub_m[k]
                sub_mc[par] = _vadd(sub_mc[par], sub_mc[k])
        outputs: list[tuple[str, tuple, _Lin]] = []
        gvec = self._gravity
        for k, jt in enumerate(joints):
            w = chain.axis_world(k)
            outputs += [("Pj", (i, k), chain.p[k][i]) for i in range(3)]
            outputs += [("Aj", (i, k), w[i]) for i in range(3)]
            if jt.revolute:
                v = _vadd(sub_mc[k], [_lin_scale(x, sub_m[k]) for x in chain.p[k]], -1.0)
                cross = [
                    _lin_add(g.mul(w[1], v[2]), g.mul(w[2], v[1]), -1.0),
                    _lin_add(g.mul(w[2], v[0]), g.mul(w[0], v[2]), -1.0),
                    _lin_add(g.mul(w[0], v[1]), g.mul(w[1], v[0]), -1.0),
                ]
                if levers:
                    outputs += [("V", (jt.col, i), cross[i]) for i in range(3)]
                    continue
                tau = _c(0.0)
                for i in range(3):
                    if abs(gvec[i]) > 0.0:
                        tau = _lin_add(tau, cross[i], -float(gvec[i]))
            elif levers:
                outputs += [("V", (jt.col, i), _lin_scale(w[i], sub_m[k])) for i in range(3)]
                continue
            else:
                tau = _c(0.0)
                for i in range(3):
                    if abs(gvec[i]) > 0.0:
                        tau = _lin_add(tau, w[i], exact(-(sub_m[k] * float(gvec[i]))))
            outputs.append(("G", (jt.col,), tau))
        return outputs

    def _chain(self, nums: Numbers) -> tuple:
        """The symbolic chain (graph, chain, ee position and rotation) plans compile from."""
        g = _Graph(self.nq)
        chain = _Chain(g, nums.joints)
        e = self._ee_joint
        if e < 0:
            return g, chain, _cvec(nums.ee_p), _cmat(self._ee_R)
        p_ee = chain._settle(_vadd(chain.p[e], chain.apply(e, _cvec(nums.ee_p))))
        return g, chain, p_ee, _matmul(g, chain.R(e), _cmat(self._ee_R))

    def prepare(self, *requests: dict) -> None:
        """Compile the plans of several :meth:`compute` requests (keyword dicts:
        ``jacobian``, ``com``, ``statics``, ``joints``, ``levers``): one symbolic chain per
        structure serves all of them (each plan keeps only the rows its outputs need)."""
        for req in requests:
            self._plan(req.get("jacobian", True), req.get("com", False),
                       req.get("statics", False), joints=req.get("joints", False),
                       levers=req.get("levers", False))

    def _build_plan(self, jacobian: bool, com: bool, statics: bool = False,
                    rotation: bool = True, scalars: tuple[Scalar, ...] = (),
                    joints: bool = False, levers: bool = False, *, nums: Numbers,
                    base=None) -> _Plan:
        """The plan of a request from the chain's numbers ``nums`` (floats, or the
        structure's symbols) and its symbolic chain ``base`` (built when None)."""
        g, chain, p_ee, R_ee = self._chain(nums) if base is None else base
        e = self._ee_joint
        outputs: list[tuple[str, tuple, _Lin]] = []
        outputs += [("p", (i,), p_ee[i]) for i in range(3)]
        if rotation:
            outputs += [("R", (i, j), R_ee[i][j]) for i in range(3) for j in range(3)]
        cols: dict[int, _Vec] = {}
        if jacobian or any(sc.kind == "det_J" for sc in scalars):
            k = e
            suffix = chain.apply(e, _cvec(nums.ee_p))  # p_ee − p_k as a sum of steps
            while k >= 0:
                jt = nums.joints[k]
                w = chain.axis_world(k)
                if jt.revolute:
                    # per component, the shorter of (p_ee − p_k) and the sum of the steps
                    # after k (near the tip the latter reuses products of R and p)
                    diff = _vadd(p_ee, chain.p[k], -1.0)
                    d = [a if _pieces(a) <= _pieces(b) else b
                         for a, b in zip(suffix, diff, strict=True)]
                    cols[jt.col] = [
                        _lin_add(g.mul(w[1], d[2]), g.mul(w[2], d[1]), -1.0),
                        _lin_add(g.mul(w[2], d[0]), g.mul(w[0], d[2]), -1.0),
                        _lin_add(g.mul(w[0], d[1]), g.mul(w[1], d[0]), -1.0),
                    ]
                else:
                    cols[jt.col] = w
                suffix = _vadd(suffix, chain.step[k])
                k = jt.parent
        zero = _cvec(np.zeros(3))
        J_cols = [cols.get(c, zero) for c in range(self.nq)]
        if jacobian:
            for c, col in enumerate(J_cols):
                outputs += [("J", (i, c), col[i]) for i in range(3)]
        if com:
            mc = _cvec(nums.root_mc)
            for k, sym in enumerate(nums.joints):
                if sym.mass != 0.0:  # as in the structure key: any non-zero mass
                    c_k = _vadd(chain.p[k], chain.apply(k, _cvec(sym.lever)))
                    mc = _vadd(mc, [_lin_scale(x, sym.mass) for x in c_k])
            outputs += [("C", (i,), _lin_scale(mc[i], 1.0 / nums.total_mass))
                        for i in range(3)]
        if statics:
            outputs += self._statics_outputs(g, chain, nums, levers)
        elif joints:  # the joint origins alone (the FK computes them on the way)
            outputs += [("Pj", (i, k), chain.p[k][i]) for k in range(len(self._joints))
                        for i in range(3)]
        outputs += scalar_outputs(g, p_ee, R_ee, J_cols, scalars)
        return _compile(g, outputs, self.nq)

    @property
    def plan_length(self) -> int:
        """Number of array operations per chunk for FK + Jacobian (a cost measure)."""
        return len(self._plan(True, False).steps)

    def _check(self, Q) -> np.ndarray:
        Q = np.asarray(Q, dtype=float)
        if Q.ndim == 1:
            Q = Q.reshape(1, -1)
        if Q.ndim != 2 or Q.shape[1] != self.nq:
            raise ConfigurationError(
                f"configurations must be shaped (N, {self.nq}) for joints "
                f"{', '.join(self.joint_names)}; got {Q.shape}"
            )
        # min and max propagate NaN and show ±inf: two passes without an (N, nq) temporary
        if Q.size and not (np.isfinite(Q.min()) and np.isfinite(Q.max())):
            raise ConfigurationError("configurations must be finite numbers")
        return Q

    def compute(
        self, Q, jacobian: bool = True, com: bool = False, statics: bool = False,
        joints: bool = False, levers: bool = False,
    ) -> BatchResult:
        """FK (and optionally translational Jacobians, whole-vehicle CoM, and with
        ``statics`` the joint origins, axes and gravity torques) of ``Q`` (N, nq), rad.
        ``joints``: the joint origins ``joint_pos_body`` alone (no axes, no gravity);
        ``levers`` (with ``statics``): ``gravity_lever`` instead of ``gravity_Nm``.

        The arrays are component-major in memory and returned as (N, ...) views, which
        keeps every write contiguous.
        """
        Q = np.ascontiguousarray(self._check(Q))
        n = Q.shape[0]
        levers = levers and statics
        plan = self._plan(jacobian, com, statics, joints=joints, levers=levers)
        out = {"p": np.empty((3, n)), "R": np.empty((3, 3, n))}
        nj = len(self._joints)
        if statics or joints:
            out["Pj"] = np.empty((3, nj, n))
        if statics:
            out["Aj"] = np.empty((3, nj, n))
            out["V" if levers else "G"] = np.empty((self.nq, 3, n) if levers else (self.nq, n))
        if jacobian:
            out["J"] = np.empty((3, self.nq, n))
        if com:
            out["C"] = np.empty((3, n))
        chunk = max(1, int(CHUNK))

        def run(start: int) -> None:
            sl = slice(start, min(start + chunk, n))
            rows = [Q[sl, k] for k in range(self.nq)]  # strided views: each is read once or twice
            _run(plan, rows, {name: arr[..., sl] for name, arr in out.items()})

        starts = range(0, n, chunk)
        workers = min(self.threads, len(starts))
        if workers <= 1:
            for start in starts:
                run(start)
        else:
            with ThreadPoolExecutor(max_workers=workers) as pool:
                list(pool.map(run, starts))
        return BatchResult(
            p_ee_body=out["p"].T,
            R_ee_body=out["R"].transpose(2, 0, 1),
            J_ee_world=out["J"].transpose(2, 0, 1) if jacobian else None,
            com_body=out["C"].T if com else None,
            joint_pos_body=out["Pj"].transpose(2, 1, 0) if statics or joints else None,
            joint_axis_body=out["Aj"].transpose(2, 1, 0) if statics else None,
            gravity_Nm=out["G"].T if statics and not levers else None,
            gravity_lever=out["V"].transpose(2, 0, 1) if levers else None,
        )

    def compute_into(self, Q: np.ndarray, out: dict[str, np.ndarray], jacobian: bool,
                     com: bool, scalars: tuple[Scalar, ...] = (),
                     scratch: list[np.ndarray] | None = None) -> None:
        """FK of ``Q`` (m, nq) rad written into preallocated component-major arrays, in
        this thread, allocating nothing: ``out["p"]`` (3, m) m, ``out["J"]`` (3, nq, m)
        m/rad with ``jacobian``, ``out["C"]`` (3, m) m with ``com``, and one (m,) array
        per :class:`Scalar` under its name; no rotation. ``scratch``: at least
        :meth:`scratch_rows` arrays of m floats (allocated when None). The numbers are
        those of :meth:`compute` with the same outputs; ``Q`` is not checked."""
        plan = self._plan(jacobian, com, False, False, tuple(scalars))
        _run(plan, [Q[:, k] for k in range(self.nq)], out, scratch)

    def scratch_rows(self, jacobian: bool, com: bool, scalars: tuple[Scalar, ...] = ()
                     ) -> int:
        """Scratch arrays :meth:`compute_into` needs for these outputs."""
        return self._plan(jacobian, com, False, False, tuple(scalars)).n_scratch

    def positions(self, Q) -> np.ndarray:
        """End-effector origins ``p_ee_body`` (N,3) of ``Q`` (N, nq), m."""
        return self.compute(Q, jacobian=False).p_ee_body

    def com(self, Q) -> np.ndarray:
        """Whole-vehicle CoM (root body included) in the body frame, (N,3) m."""
        return self.compute(Q, jacobian=False, com=True).com_body  # type: ignore[return-value]
