"""The planar runs the report shows and judges: the paper's touch-down cases and the free
flight to contact, by key, with their captions (read from the one assessment)."""

from __future__ import annotations

from amdesign.assessment import Assessment
from amdesign.fullsystem.cases import CASE_A, CASE_B

CAPTIONS = {
    "case_a_paper": "Paper case A (θ0 = 0.1 rad) under the paper's controller (x–θ model)",
    "case_b_paper": "Paper case B (θ0 = 0.04 rad) under the paper's controller (x–θ model)",
    "case_a_force": "Paper case A under the force-feedback controller (x–θ model)",
    "transition": "Free flight to contact (x–z–θ model)",
}
"""The touch-down runs of the simulation section, by key, each naming its model (the
paper's x–θ for the touch-downs, as the paper; ``amdesign simulate`` runs x–z–θ unless
``--model paper``, so the same case can read otherwise there)."""


def report_simulations(a: Assessment) -> dict:
    """The planar runs the report shows and judges, by key (:data:`CAPTIONS`)."""
    return {
        "case_a_paper": a.simulation(CASE_A, "paper", "paper"),
        "case_b_paper": a.simulation(CASE_B, "paper", "paper"),
        "case_a_force": a.simulation(CASE_A, "force", "paper"),
        "transition": a.free_flight(),
    }
