"""What the reports of the Sobol studies share: the sentence on convergence."""

from __future__ import annotations

from ligsim.studies.result import StudyResult

__all__ = ["convergence"]


def convergence(result: StudyResult) -> str:
    """The report's sentence on how converged a Sobol study's indices are, by its rule."""
    summary, within = result.summary, result.details["converged_within"]
    verdict = ("converged" if summary["converged"] else "not converged: at this N they rank "
               "the factors at best")
    return (f"Convergence, by a rule fixed before the run (every total index's 95 % "
            f"bootstrap half-width and its change from N/2 to N at most {within:g}): the "
            f"largest half-width is {summary['max_ci_halfwidth_ST']:.2f} and the largest "
            f"change {summary['max_ST_change_half_to_full']:.2f}, so the indices are "
            f"{verdict}.")
