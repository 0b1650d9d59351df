"""Report of the seed 000 Sobol sweep (``ligsim reproduce ankle-ser-sobol``): formatting only."""

from __future__ import annotations

from ligsim.report.sobol import convergence
from ligsim.studies.result import StudyResult

__all__ = ["markdown"]


def markdown(result: StudyResult) -> str:
    """``report.md`` of :func:`ligsim.studies.ankle_ser_sobol.reproduce`."""
    table, summary = result.tables["sobol_indices"], result.summary
    rows = table[(table["summary"] != "peak") | (table["variable"] == "force")]
    factors = ", ".join(f"`{name}`" for name in dict.fromkeys(table["parameter"]))
    lines = [
        "# Seed 000 SER: Sobol sensitivity of medial clear space and dPTTL tension",
        "",
        "No measured data enter this analysis: it propagates ASSUMED spreads (log-normal "
        f"factors, sigma {result.details['sigma']}) through the bundled generic `ankle-ser` "
        "model; it says which quantity the model's outcomes depend on, not what ankles do.",
        "",
        f"Factors: {factors}. The joint stiffnesses and the ligament strength coefficient "
        "are what seed 000 identifies (its supplementary caption); the strength "
        "coefficient scales every ligament's stiffness and is not a rupture threshold "
        "(ligaments tear by removal, per stage). The group factors scale one ligament "
        "group's stiffness on top of it.",
        "",
        f"Saltelli base size N = {summary['n_base']} ({summary['samples']} samples, "
        f"{summary['conditions']} conditions, {summary['unconverged']} flagged unconverged "
        "and kept). N is the largest power of two whose sweep takes at most a minute on "
        "two cores, so that `ligsim reproduce all` stays within CI's budget; grow it with "
        "`--n`. " + convergence(result),
        "",
        "| output | stage | summary | factor | S1 | ±95% | ST | ±95% | ST at N/2 |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for _, r in rows.iterrows():
        name = r["channel"] if isinstance(r.get("channel"), str) else r.get("element")
        lines.append(f"| {name} | {r['stage']} | {r['summary']} | {r['parameter']} | "
                     f"{r['S1']:.2f} | {r['S1_conf']:.2f} | {r['ST']:.2f} | "
                     f"{r['ST_conf']:.2f} | {r['ST_half']:.2f} |")
    return "\n".join(lines) + "\n"
