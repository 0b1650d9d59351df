"""Report of the seed 001 Sobol sweep (``ligsim reproduce knee-tka-sobol``): formatting only."""

from __future__ import annotations

from ligsim.report.sobol import convergence
from ligsim.studies.result import StudyResult

__all__ = ["markdown"]


def markdown(result: StudyResult) -> str:
    """``report.md`` of :func:`ligsim.studies.knee_tka_sobol.reproduce`."""
    table, summary = result.tables["sobol_indices"], result.summary
    ranges = "; ".join(f"{k} {lo:g} to {hi:g}" for k, (lo, hi) in
                       result.details["factors"].items())
    lines = [
        "# Seed 001 post-TKA knee: Sobol sensitivity of the squat to stiffness error and "
        "implant malrotation",
        "",
        "No measured data enter this analysis: it propagates the paper's own ranges "
        f"(uniform: {ranges}; stiffness in N per unit strain, seed 001 Table 5, specimen 1, "
        "the stiffnesses an ultrasound strain error of ±0.27 % MCL / ±0.57 % LCL implies) "
        "through ligsim's generic `knee-tka-balanced` knee squatting on the virtual "
        "simulator. It asks the paper's question globally: does the squat's kinematics "
        "depend more on the ligament stiffness error or on the implant rotation?",
        "",
        f"Saltelli base size N = {summary['n_base']} ({summary['samples']} squats of "
        f"{summary['frames']} frames, {summary['unconverged']} unconverged). N is the "
        "smallest power of two that keeps `ligsim reproduce all` within CI's budget; grow "
        "it with `--n`. " + convergence(result) + " S1 or ST outside [0, 1] is sampling "
        "noise.",
        "",
        "Factor with the largest total index, per DOF (squat mean): "
        + ", ".join(f"{dof} {top}" for dof, top in summary["top_factor_by_dof"].items())
        + ". The paper's Table 6 finds the implant rotation up to 10x more influential "
        "than the stiffness error; in this knee the collaterals act as near-length "
        "constraints (see the knee-tka report's diagnosis), which favours the implant.",
        "",
        "| DOF (squat mean) | factor | S1 | ±95% | ST | ±95% | ST at N/2 |",
        "|---|---|---|---|---|---|---|",
    ]
    for _, r in table.iterrows():
        lines.append(f"| {r['dof']} | {r['parameter']} | {r['S1']:.2f} | "
                     f"{r['S1_conf']:.2f} | {r['ST']:.2f} | {r['ST_conf']:.2f} | "
                     f"{r['ST_half']:.2f} |")
    return "\n".join(lines) + "\n"
