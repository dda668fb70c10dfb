"""One round of the servo selection solved exactly: every catalogue combination checked.

The selection (:mod:`amdesign.sizing.selection`) solves its MILP by constraint
generation; each round asks for the lightest combination that meets the requirement at
a few cut configurations. With a catalogue of tens of servos and three joints that is a
few thousand combinations after :func:`candidates` prunes them, checked at once in
numpy (HiGHS spent ~2 ms on the same 105-binary problem). ``model`` is a
:class:`~amdesign.sizing.selection_model.SelectionModel`; torques N·m, masses kg.
"""

from __future__ import annotations

import numpy as np

from amdesign.servos import Servo

_TIE_KG = 1e-12
"""Total masses this close (kg) are equally light (float sums in another order)."""


def candidates(model, catalogue: list[Servo], need: np.ndarray, margin_Nm: float
               ) -> list[np.ndarray]:
    """Per joint, the catalogue indices worth trying: a peak rating at least the joint's
    lower bound ``need`` less ``margin_Nm`` (N·m; ``required_lower_bound`` of
    :mod:`amdesign.sizing.selection`: a weaker servo can never hold it), and among servos
    of equal mass only those no other of that mass beats on both ratings (peak and
    continuous; the first of equals) — with the same mass a servo loads the other joints
    the same way, so one beaten on both ratings passes nothing the other does not."""
    tau = np.array([s.peak_torque_Nm for s in catalogue])
    cont = np.array([s.continuous_torque_Nm for s in catalogue])
    mass = np.array([s.mass_kg for s in catalogue])
    out = []
    for i in range(model.m0.size):
        ok = np.flatnonzero(tau >= need[i] - margin_Nm)
        keep = []
        for k in ok:
            same = ok[mass[ok] == mass[k]]
            beaten = any((tau[j] >= tau[k] and cont[j] >= cont[k])
                         and ((tau[j], cont[j]) != (tau[k], cont[k]) or j < k)
                         for j in same if j != k)
            if not beaten:
                keep.append(int(k))
        out.append(np.array(sorted(keep), dtype=int))
    return out


def lightest(model, catalogue: list[Servo], cuts: list[set[int]], keep: list[np.ndarray],
             tol_Nm: float) -> np.ndarray | None:
    """The lightest combination of ``keep`` (per joint, catalogue indices) that meets the
    requirement at the cut configurations (to ``tol_Nm``), or None: every combination
    checked at once.
    Ties (within :data:`_TIE_KG`): the largest total peak torque, then the first in
    catalogue order. With a duty model the heat check (RMS over the duty cycle within the
    continuous rating) is checked exactly too."""
    tau = np.array([s.peak_torque_Nm for s in catalogue])
    cont = np.array([s.continuous_torque_Nm for s in catalogue])
    mass = np.array([s.mass_kg for s in catalogue])
    nq, sf = model.m0.size, model.safety_factor
    grids = np.meshgrid(*keep, indexing="ij")
    combos = np.stack([g.ravel() for g in grids], axis=1)  # (C, nq), catalogue order
    T, dm = tau[combos], mass[combos] - model.m0
    ok = np.ones(combos.shape[0], dtype=bool)
    for i in range(nq):
        for r in sorted(cuts[i]):
            g = dm @ model.A[r, i] + (model.gravity0[r, i] + model.normal[r, i])
            ok &= T[:, i] >= sf * (model.friction[r, i] + np.abs(g)) - tol_Nm
    if model.duty is not None and ok.any():  # the heat check, exact per combination
        rms = model.duty.rms(dm[ok])
        keep_ok = np.all(cont[combos[ok]] >= rms - tol_Nm, axis=1)
        ok[np.flatnonzero(ok)[~keep_ok]] = False
    if not ok.any():
        return None
    idx = np.flatnonzero(ok)
    total = mass[combos[idx]].sum(axis=1)
    idx = idx[total <= total.min() + _TIE_KG]
    strength = T[idx].sum(axis=1)
    return combos[idx[int(np.argmax(strength))]]
