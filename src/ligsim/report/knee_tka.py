"""Tables, ``summary.json`` and ``report.md`` of the seed 001 knee-TKA reproduction.

The paper's numbers below are copied from seed 001 (Tables 4-6) as carried in
``shared/data/seed001_table4_validation.csv``, ``seed001_table6_sensitivity.csv`` and
``seed001_parameters.csv`` (rows T5); they are printed beside ligsim's, never used in a
computation.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from ligsim.studies.knee_tka_compare import DOFS, PAPER_TABLE4, PAPER_TABLE5, PAPER_TABLE6
from ligsim.studies.knee_tka_drawer import DRAWER_FORCE_N as DRAWER_N
from ligsim.studies.knee_tka_drawer import DRAWER_STEPS_N, MIN_STEP_N
from ligsim.studies.result import StudyResult

__all__ = ["PAPER_TABLE5", "PAPER_TABLE6", "markdown"]



def _md(df: pd.DataFrame) -> str:
    """A markdown table of a DataFrame (no optional dependency)."""
    head = "| " + " | ".join(map(str, df.columns)) + " |"
    rule = "|" + "---|" * len(df.columns)
    rows = ["| " + " | ".join(str(v) for v in r) + " |" for r in df.itertuples(index=False)]
    return "\n".join([head, rule, *rows])


def _fmt(k: float | None) -> str:
    return "/" if k is None or (isinstance(k, float) and np.isnan(k)) else f"{k:.0f}"


def _table6_md(tabs: dict[str, pd.DataFrame]) -> list[str]:
    sens = tabs["sensitivity"]
    lines = ["| variant | perturbation | " + " | ".join(f"Δ{d}" for d in DOFS) + " |",
             "|---|---|" + "---|" * len(DOFS)]
    for (variant, pert), g in sens.groupby(["variant", "perturbation"], sort=False):
        cells = [f"{r['mean']:.2f} ± {r['sd']:.2f}" for _, r in g.set_index("dof").loc[
            list(DOFS)].iterrows()]
        lines.append(f"| {variant} | {pert} | " + " | ".join(cells) + " |")
    lines += ["", "Paper (seed 001 Table 6; specimens 1 and 2):", "",
              "| column | " + " | ".join(f"Δ{d}" for d in DOFS) + " |",
              "|---|" + "---|" * len(DOFS)]
    lines += [f"| {k} | " + " | ".join(v) + " |" for k, v in PAPER_TABLE6.items()]
    return lines


def _collateral_ie(result: Mapping[str, Any]) -> str:
    """Range of |squat-mean d(IE)| per +10 % of a taut MCL or LCL's k (deg)."""
    vals = [abs(hm.loc[f"{lig} k (+10 %)", "ie_deg"]) for hm in result["heat_maps"].values()
            for lig in ("MCL", "LCL") if f"{lig} k (+10 %)" in hm.index]
    vals = [v for v in vals if v > 0.0]   # a slack ligament has no effect at all
    return f"{min(vals):.4f}-{max(vals):.4f}" if vals else "n/a"


def _collateral_notes(result: Mapping[str, Any]) -> list[str]:
    """Collateral loads and the strain change a 10 % change of k makes (implicit derivs)."""
    lines = [f"- {r.variant} {r.ligament}: {r.force_min_N:.0f}-{r.force_max_N:.0f} N over the "
             f"squat, taut in {r.taut_frames}/{r.frames} frames; +10 % k changes its "
             f"squat-mean strain by {100 * r.strain_change_per_10pct_k:+.4f} % (US error "
             f"{100 * r.us_strain_error:.2f} %)."
             for r in result["collateral_strain"].itertuples()]
    lines += ["", "With the paper's Table 3 k (N per unit strain) a collateral at a "
              "physiological strain (≤ 10 %) carries tens of N, while the seated, conforming "
              "implant under a few hundred N of contact fixes the kinematics: the ligaments' "
              "strains follow the implant, not their own stiffness. Table 6's US rows run the "
              "paper's Table 5 stiffnesses (every cell compares the same perturbation)."]
    return lines


def _report(result: Mapping[str, Any], tabs: dict[str, pd.DataFrame], summary: dict) -> str:
    t5 = tabs["table5_stiffness"]
    lines = [
        "# knee-tka: seed 001 reproduction (post-TKA squat, US strain error vs implant "
        "malrotation)", "",
        "**ligsim's knee is generic, not the paper's two specimens.** Its attachments are "
        "lenhart2015's (a natural knee; MPFL and LPFL femoral ends from the AMMR TKA knee "
        "simulator), the femur placed on the implant so that flexion and extension gaps are "
        "balanced, its posterior-stabilised implant is assumed "
        "(CAMS Mplus and Grand Challenge radii; Genesis II geometry is not public), its "
        "ligament k and eps_r are the paper's Table 3. `balanced` takes specimen 1's values, "
        "`lax` specimen 2's, its LCL femoral end taken from a second knee (the AMMR knee "
        "simulator's), which makes it shorten with flexion and go slack over the squat "
        "with Table 3's eps_r = 0.08. Numbers are comparable in kind and order of magnitude "
        "only.", "",
        "Inputs: published (seed 001 Tables 2-3, eq. 1, eq. 5, protocol; CAMS/GC6 radii; "
        "lenhart2015 attachments) and ASSUMPTIONS listed in each model file's metadata "
        "(implant post/cam, trochlea, femoral component rotation, rig lengths, quadriceps "
        "clamp, hamstring paths, patellar rotation springs). The fitting demo uses "
        "**SYNTHETIC** data generated by ligsim.", "",
        "## Squat", "",
        f"Quasi-static sweep of {summary['frames']} frames from "
        f"{summary['flexion_range_deg'][0]:.0f} to {summary['flexion_range_deg'][1]:.0f} deg, "
        "90 N vertical ankle load, hamstrings 50 N each, quadriceps solved as the actuator "
        "(its passive α·exp(β·excursion) + preload + PID split is bookkeeping: at "
        "equilibrium only the total matters). `tables/squat.csv` has every frame.", ""]
    for variant in result["variants"]:
        s = summary[variant]
        lines.append(f"- {variant}: post-cam engages at "
                     f"{_fmt(s['post_cam_engagement_deg'])} deg (target 60-90 deg); "
                     f"quadriceps {s['quad_N_range'][0]:.0f}-{s['quad_N_range'][1]:.0f} N "
                     "(paper: mean about 1040 N and 775 N).")
    lines += ["", "## Table 3 equivalent (ligament parameters)", "",
              _md(tabs["table3_ligaments"].round(3)), "",
              "## Table 5 equivalent (k for the US strain error, inverse problem with "
              "implicit derivatives)", "",
              "| variant | ligament | strain change | k nominal (N) | k range (N) | paper |",
              "|---|---|---|---|---|---|"]
    paper_key = {"balanced": "1 (balanced)", "lax": "2 (lax)"}
    for r in t5.itertuples():
        lo, hi = r.k_for_plus_N, r.k_for_minus_N   # a softer ligament strains more
        rng = f"{_fmt(lo)}-{_fmt(hi)}" if lo is not None or hi is not None else "/"
        paper = PAPER_TABLE5.get(paper_key.get(r.variant, ""), {}).get(r.ligament, "")
        lines.append(f"| {r.variant} | {r.ligament} | ±{100 * r.strain_change:.2f} % | "
                     f"{r.k_nominal_N:.0f} | {rng} | {paper} |")
    lines += ["", "k for +Δ strain first, then for −Δ; '/' where the ligament is slack all "
              "squat long or no k in (0, 20 k0] reaches the change.", "",
              *_collateral_notes(result), "",
              *_implant_ml_note(summary), "",
              "## Table 6 equivalent (mean ± SD over the squat of nominal − perturbed; deg, "
              "mm)", "", *_table6_md(tabs), "",
              "## Local sensitivity (beyond the paper)", "",
              "Squat-mean derivative of each output times a parameter step (implicit "
              "derivatives, autodiff): `tables/heat_map_*.csv`, `figures/heat_map_*.png`.", ""]
    if "fit" in result:
        lines += ["## Table 4 equivalent: fitting on SYNTHETIC data", "",
                  f"Synthetic measured squat: the balanced model with k "
                  f"{summary['fit_synthetic']['true_k_N']} N plus "
                  "noise (SYNTHETIC, `tables/synthetic_measurements.csv`). Fitted k: "
                  f"{summary['fit_synthetic']['fitted_k_N']} N, standard errors "
                  f"{summary['fit_synthetic']['standard_error_N']} N. In this generic knee "
                  "the collaterals barely move the squat kinematics (the heat map: "
                  f"{_collateral_ie(result)} deg of IE per 10 % of k), so noise of "
                  "0.05-0.1 deg / mm "
                  "leaves their k poorly identifiable; noise-free synthetic data are "
                  "recovered to 0.1 % (tests/test_knee_tka.py).", "",
                  _md(tabs["table4_fit_validation_synthetic"].round(3)),
                  "", "Paper Table 4 (specimen 1, real data): " + ", ".join(
                      f"{k} RMSE {v[0]} ρ {v[1]}" for k, v in PAPER_TABLE4.items()), ""]
    lines += ["## Timing", "", json.dumps(summary["timing_s"]), ""]
    if "compare" in result:
        lines[lines.index("## Squat"):lines.index("## Squat")] = _issue14(result, tabs)
    return "\n".join(lines)


def _implant_ml_note(summary: Mapping[str, Any]) -> list[str]:
    """Why the implant rows' ML has its size and sign (issue 14)."""
    from ligsim.studies.knee_tka import IMPLANT_IE_DEG

    dish = 6.0 * np.sin(np.radians(IMPLANT_IE_DEG))   # the inlay centre is 6 mm ahead
    ml = summary.get("balanced", {}).get("max_abs_mean_dML_implant_mm")
    size = ("" if ml is None else
            f" The balanced knee's largest implant |ΔML| is {ml:.2f} mm (paper: 0.70 mm), "
            f"{dish:.2f} mm of it the dishes' shift and {ml - dish:.2f} mm the rest.")
    return [
        "Implant rows: the paper states neither the baseplate's pivot nor its ML direction. "
        "ligsim's pivot follows a rule stated before it was run (session 12): a tray is "
        "centred on the tibial mechanical axis, so a rotational error turns it about the "
        "tibial long axis through the inlay's centre, 6 mm anterior of the dish lowest "
        "points (CAMS Mplus inlay; the model file's metadata). The femur follows the dishes, "
        f"which move 6 mm x sin {IMPLANT_IE_DEG} deg = {dish:.2f} mm medially for "
        f"+{IMPLANT_IE_DEG} deg; the tibia's IE change about an axis a few mm from the tibial "
        "origin adds to it." + size + " ligsim's ML is the Grood-Suntay translation of the "
        "tibial origin relative to the femoral origin, medial positive, and it is kept: the "
        "implant ML cells have the paper's size and the opposite sign, and are reported as "
        "differing. Under the opposite direction convention (the femur relative to the "
        "tibia) their sign would agree; the paper does not say which it uses."]


def markdown(study: StudyResult) -> str:
    """``report.md`` of :func:`ligsim.studies.knee_tka_outputs.reproduce` (formatting only)."""
    return _report(study.details, dict(study.tables), study.summary)


def _fmtk(x) -> str:
    return "/" if x is None or (isinstance(x, float) and np.isnan(x)) else f"{x:.0f}"


def _issue14(result: Mapping[str, Any], tabs: dict[str, pd.DataFrame]) -> list[str]:
    """Diagnosis, Tables 1/5/6 side by side with verdicts and the headline (issue 14)."""
    from ligsim.studies.knee_tka_compare import __doc__ as rules

    cmp = result["compare"]
    lines = ["## Headline: implant malrotation vs US strain error, per DOF (computed)", "",
             "Effect = largest |squat-mean difference| over the two implant columns or over "
             "the US columns of Table 6 (US columns at the paper's Table 5 k).", "",
             "| specimen | DOF | paper implant | paper US | paper ordering | ligsim implant "
             "| ligsim US | ligsim ordering | agrees |", "|---|---|---|---|---|---|---|---|---|"]
    for r in cmp["headline"].itertuples():
        lines.append(f"| {r.specimen} | {r.dof} | {r.paper_implant:.2f} | {r.paper_us:.2f} | "
                     f"{r.paper_ordering} ({r.paper_ratio:.1f}x) | {r.ligsim_implant:.3f} | "
                     f"{r.ligsim_us:.3f} | {r.ligsim_ordering} ({r.ligsim_ratio:.1f}x) | "
                     f"{'yes' if r.ordering_agrees else 'NO'} |")
    n = int(cmp["headline"].ordering_agrees.sum())
    lines += ["", f"The ordering agrees with the paper's in {n} of {len(cmp['headline'])} "
              "specimen-DOF pairs.", "",
              "## Verdict rules (fixed before the results were computed)", "",
              rules.split("verdict rules were fixed before any model number was looked at "
                          "(issue 14):", 1)[-1].strip(), "",
              "## Table 6 side by side (mean ± SD over the squat of nominal − perturbed)", "",
              "| specimen | column | DOF | paper | ligsim | verdict |", "|---|---|---|---|---|---|"]
    for r in cmp["table6"].itertuples():
        lines.append(f"| {r.specimen} | {r.column} | {r.dof} | {r.paper_mean:.2f} ± "
                     f"{r.paper_sd:.2f} | {r.ligsim_mean:.3f} ± {r.ligsim_sd:.3f} | "
                     f"{r.verdict} |")
    counts = cmp["table6"].verdict.value_counts().to_dict()
    lines += ["", f"Verdict counts over the {len(cmp['table6'])} cells: {counts}.", "",
              "## Table 5 side by side (k for the US strain error)", "",
              "| specimen | ligament | strain change | paper k (N) | ligsim k (N) | verdict |",
              "|---|---|---|---|---|---|"]
    for r in cmp["table5"].itertuples():
        lines.append(f"| {r.specimen} | {r.ligament} | {r.strain_change} | "
                     f"{_fmtk(r.paper_k_N)} | {_fmtk(r.ligsim_k_N)} | {r.verdict} |")
    lines += ["", "Paper range lo-hi read as lo for +Δ strain (a softer ligament strains "
              "more), hi for −Δ. ligsim's k from its inverse problem ('/' = none in "
              "(0, 20 k0] or slack all squat).", ""]
    lines += _diagnosis_md(result, tabs)
    if "table1" in cmp:
        lines += ["## Table 1 side by side: passive flexion-extension laxity "
                  "(protocol knee-tka-passive)", "",
                  "0-110 deg, knee free except flexion (held by the hand), ankle load 30 N, "
                  "quadriceps tone 20 N per cable segment, hamstrings unloaded (ASSUMPTIONS: "
                  "the paper states no loads; see the protocol file). Load cases: neutral, "
                  "and manual moments on the tibia of ±2 N·m varus–valgus and ±1 N·m "
                  "internal–external (ASSUMPTIONS fixed before any laxity was computed), each "
                  "applied at once from the neutral poses at every angle, else ramped up "
                  "from them (continuation in load); Newton globalized by the natural "
                  "monotonicity test (the residual-norm line search stalls under these small "
                  "loads). Laxity = max − min over the range and the load cases, the paper's "
                  "definition; a DOF whose own manual case did not converge is marked "
                  "incomplete (its range is then a lower bound), never counted as a match.",
                  "",
                  "| specimen | DOF | paper | ligsim | ratio | verdict | tolerance held |",
                  "|---|---|---|---|---|---|---|"]
        for v, err in result.get("passive_errors", {}).items():
            lines.append(f"| {v} | all | | NOT COMPUTED: {err[:160]} | | | |")
        for r in cmp["table1"].itertuples():
            lines.append(f"| {r.specimen} | {r.dof} ({r.unit}) | {r.paper:.2f} | "
                         f"{r.ligsim:.2f} | {r.ratio:.2f} | {r.verdict} | "
                         f"{'yes' if r.held_to_tolerance else 'no (origin-dependent)'} |")
        lines.append("")
        if result.get("passive_errors"):
            lines += [*STALL_TEXT, ""]
    return lines


def _diagnosis_md(result: Mapping[str, Any], tabs: dict[str, pd.DataFrame]) -> list[str]:
    """Why the collaterals behave as length constraints (issue 14 item 1)."""
    lines = ["## Diagnosis: why collateral strain hardly depends on collateral stiffness", ""]
    resp = tabs["diagnosis_strain_response"]
    for (variant, lig), g in resp.groupby(["variant", "ligament"], sort=False):
        lines.append(f"- {variant} {lig}: taut in {int(g.taut.sum())}/{len(g)} frames, "
                     f"{g.force_N.min():.1f}-{g.force_N.max():.1f} N, strain "
                     f"{100 * g.strain.min():.2f}-{100 * g.strain.max():.2f} %; +10 % k "
                     f"changes strain by {100 * g.d_strain_10pct.min():+.4f} to "
                     f"{100 * g.d_strain_10pct.max():+.4f} % (squat mean "
                     f"{100 * g.d_strain_10pct.mean():+.4f} %; paper: ±0.27 % MCL, ±0.57 % LCL "
                     "for ±10 %, −57/+92 % of k).")
    summ = tabs["diagnosis_summary"]
    lines += ["", "Squat-mean |generalized moment| (N·m) and tangent stiffness (N·m/rad) each "
              "group contributes to the knee's valgus and external-rotation coordinates "
              "(`tables/diagnosis_moment_shares.csv` per frame):", "",
              "| variant | DOF | group | mean abs moment | stiffness | share of stiffness |",
              "|---|---|---|---|---|---|"]
    for r in summ.itertuples():
        lines.append(f"| {r.variant} | {r.dof} | {r.group} | {r.abs_moment:.3f} | "
                     f"{r.stiffness_Nm_per_rad:.2f} | {r.stiffness_share:.3f} |")
    svk = tabs["diagnosis_strain_vs_stiffness"]
    lines += ["", "Strain vs stiffness (squat-mean strain change from nominal, absolute %):", "",
              "| variant | ligament | " + " | ".join(f"k x{f:g}" for f in
                                                     sorted(svk.k_factor.unique())) + " |",
              "|---|---|" + "---|" * svk.k_factor.nunique()]
    for (variant, lig), g in svk.groupby(["variant", "ligament"], sort=False):
        lines.append(f"| {variant} | {lig} | " + " | ".join(
            f"{100 * v:+.4f}" for v in g.sort_values("k_factor").d_strain) + " |")
    imp = tabs["diagnosis_implied"]
    lines += ["", "Consistency of the paper's Tables 5 and 6 through ligsim's geometry: the "
              "squat-mean strain change that the paper's own Table 6 mean kinematic changes "
              "(VV, IE, AP, ML, IS at unchanged flexion) produce in ligsim's collateral:", "",
              "| variant | column | paper Δstrain | implied by the paper's Δkinematics |",
              "|---|---|---|---|"]
    for r in imp.itertuples():
        lines.append(f"| {r.variant} | {r.column} | ±{100 * r.paper_strain_change:.2f} % | "
                     f"{100 * r.implied_strain_change:+.4f} % |")
    lines += ["", *DIAGNOSIS_TEXT, "", *CANDIDATE_TEXT, *_independent_md(result)]
    return lines


#: The diagnosis in words; numbers in the tables above (issue 14).
DIAGNOSIS_TEXT = [
    "Reading of Table 3 (fixed before looking): k in N per unit strain, as eq. 1 makes it "
    "(f = k(ε − ε_l), ε dimensionless, Table 3 header 'k (N)'), the whole ligament's k "
    "shared by its bundles. A collateral's axial stiffness is then k/L0 ≈ 4-12 N/mm.",
    "",
    "A ligament in parallel with a joint that resists its elongation with a stiffness "
    "K_joint (along its line) changes its strain, for a +10 % change of k, by about "
    "−0.1 F / ((k/L0 + K_joint) L0): it is a spring whose strain follows its stiffness "
    "(force-controlled) only when K_joint << k/L0, and a length constraint when K_joint >> "
    "k/L0. With both condyles loaded by a few hundred N, the contacts provide 99 % of the "
    "varus-valgus stiffness and, with the patellar ligament, most of the IE stiffness "
    "(table above); the collaterals add a few per cent at most. Along the MCL's line "
    "K_joint is hundreds of N/mm, so F ≈ 10 N gives a few thousandths of a per cent.",
    "",
    "The paper's ±0.27 % for ±10 % of k_MCL needs a force-controlled MCL (K_joint ≈ 0, "
    "ε − ε_l ≈ 2.7 %). Its own Table 6 kinematic changes for those perturbations (VV "
    "0.03-0.08 deg, IE 0.26-0.29 deg, AP/ML/IS ≤ 0.05 mm), put through ligsim's attachment "
    "geometry, change the MCL strain by only 0.02-0.05 % (consistency table): the paper's "
    "MCL rows of Tables 5 and 6 are not consistent with each other in this knee, by a factor "
    "5-15. Its LCL rows are (IE ±0.6-0.7 deg implies ±0.27-0.29 %, half the ±0.57 %). ",
    "",
    "Lowering the insert's sagittal conformity does not change the picture: with an "
    "inverted-torus dish of sagittal radius 60 mm or 100 mm instead of the ultra-congruent "
    "37.2 mm (scan during issue 14, 6 frames, balanced), +10 % k moved the MCL strain by "
    "0.003-0.004 % and the LCL's by at most 0.016-0.021 %, and the patellar ligament under "
    "the quadriceps load then carried about half of the IE stiffness; the assumed implant "
    "was therefore left as it was (the build script keeps the option R_DISH_SAGITTAL). "
    "Even a tenfold k moves the squat-mean strain by only −0.29 % (MCL) and −0.45 % (LCL) "
    "(strain vs stiffness table): the strains are set by the implant's geometry. The "
    "collateral strain sensitivity of seed 001 (Table 5) is NOT reproduced; ligsim's "
    "inverse problem finds no k for +Δ strain and k 5-8 times the paper's for −Δ.",
]


#: Why manual load cases of the passive protocol stall: measured in session 13 by
#: scripts/knee_tka_passive_stall.py (lax, external moment), and the remedies tried in
#: sessions 13 and 14 (scripts/knee_tka_clip_axis.py, scripts/knee_tka_clip_cap.py); not
#: rerun by the study.
STALL_TEXT = [
    "Why a case is NOT COMPUTED (measured for the lax knee's external case by "
    "`scripts/knee_tka_passive_stall.py`, session 13): the stable branch ends where a "
    "condyle's arc switches, a fold made by the contact model. At 21.73 deg the lateral "
    "distal arc's contact point lies 6 nm outside the edge of its clip blend (-0.500006 "
    "blend widths from its clip plane). One micrometre further in knee AP, inside the "
    "blend, the tangent stiffness has a positive eigenvalue (+1.8e6, against at most -9 "
    "behind the edge): the contact energy, clip weight times the arc's energy, is not "
    "convex there, so no stable equilibrium continues the branch. The one-sided second "
    "derivatives of the lateral contact's energy along knee AP are -4.5e6 N/m ahead and "
    "+9.5e4 N/m behind; no Newton step from that pose passes either step test, even for a "
    "0.001 deg flexion step. Why so steep: in the ultra-congruent dish (sagittal radius "
    "37.2 mm against the 36 mm condyle) the contact point slides about 30 times faster "
    "than the bones move, so the 1 mm blend is crossed within tens of micrometres of bone "
    "travel. A C2 blend (smootherstep) does not cure it: tried in session 13, it moved the "
    "stall into the lax neutral case (29.18 deg).",
    "",
    "A clip read along a fixed axis (the model option `clip_axis`, session 13) removes the "
    "fold: along the insert's up axis both tibiofemoral clips follow only the femur's "
    "orientation. With it (`scripts/knee_tka_clip_axis.py`, both variants built in memory) "
    "every load case converges; the laxities become balanced VV 10.21 deg, IE 27.92 deg, "
    "AP 11.50, ML 3.54, IS 5.19 mm and lax VV 19.43 deg, IE 43.10 deg, AP 10.46, ML 4.94, "
    "IS 8.37 mm; the squat does not change (every kinematic the same to 1e-4). It is NOT "
    "adopted for the bundled knees: a numerical remedy should not move solutions that "
    "already converge (a rule set after this run, not before it, which is why both sets of "
    "numbers are given here). "
    "It moves them by up to 6.62 deg IE and 3.15 mm AP (balanced, internal case, 22 deg) "
    "and 3.62 deg IE (lax, varus, 14.7 deg), because a fixed axis picks the arc without "
    "regard to how far the condyle has climbed the dish wall.",
    "",
    "Session 14 tried the remedy that would keep both, a condyle whose arcs need no clip "
    "weight: the model option `clip: cap` makes the two clipped spheres one solid with one "
    "contact at its deepest point (exact for a sphere clipped by a plane in a dish), with a "
    "0.002 mm smooth maximum over the two arcs (`scripts/knee_tka_clip_cap.py`; the rule "
    "for adopting it, stated in the script before its first run: every case converges, no "
    "squat kinematic moves by more than 0.05 deg or mm, no converged passive one by more "
    "than 0.1). It fails the rule: the neutral passive case itself stalls (balanced at "
    "28.29 deg, lax at 29.09 deg) and the squat's first frame moves 0.43 mm in ML. The "
    "exact solid shows why: two spheres of different radii clipped at one plane are a "
    "J-curve only on the sagittal midline. On the clip plane the distal sphere's 36 mm "
    "edge circle stands out of the posterior sphere's 18 mm one, so beside the midline the "
    "deepest point jumps between that edge and the posterior sphere, a kink in the energy "
    "(without the smooth maximum the lax neutral case stalls at 14.18 deg, where the two "
    "arcs' overlaps are equal, 0.0811 mm, with slopes 4 % apart), and past the tangency "
    "the distal hemisphere's edge, 72 mm wide, digs into the insert's flat top beside the "
    "dish (the stalls above). With the flat top removed, each condyle against its dish "
    "sphere alone, the edge becomes the lateral condyle's load-bearing contact and the "
    "branch folds (lax neutral at 31.65 deg, a positive tangent eigenvalue; the squat "
    "stalls at 45 deg). The gate clips never see that edge, which is why they converge "
    "more often. A condyle smooth in 3D needs its posterior part as the distal coronal "
    "profile turned about the posterior arc's axis (a spindle-torus segment: sagittal "
    "radius 18 mm, coronal 36 mm, meeting the distal sphere with a common tangent plane "
    "along the whole clip circle), whose deepest point in a dish has no closed form; it is "
    "not built. The bundled knees keep the gate clips.",
]


#: Session 3 (issue 14, item 1): candidate MODEL changes measured by
#: scripts/knee_tka_candidate_changes.py (balanced, 16 frames; not rerun by the study, about
#: 10 min). Columns: squat-mean strain change for +10 % k (absolute %), mean strain (%), VV
#: stiffness shares (%).
CANDIDATE_ROWS = [
    '| nominal | -0.0041 | -0.0079 | 3.76 | 5.11 | 98.7 | 0.14 | 0.55 |',
    '| contact_k x0.3 | -0.0045 | -0.0079 | 3.51 | 4.67 | 97.8 | 0.24 | 0.85 |',
    '| contact_k x0.1 | -0.0050 | -0.0073 | 3.13 | 4.00 | 96.7 | 0.38 | 1.18 |',
    '| contact_k x0.03 | -0.0055 | -0.0049 | 2.44 | 2.78 | 95.2 | 0.60 | 1.36 |',
    '| contact_k x0.01 | -0.0055 | -0.0008 | 1.39 | 0.91 | 94.2 | 0.81 | 0.71 |',
    '| vv_moment -2 N*m | -0.0037 | -0.0082 | 3.64 | 5.15 | 98.7 | 0.14 | 0.55 |',
    '| vv_moment +2 N*m | -0.0049 | -0.0077 | 3.89 | 5.06 | 98.6 | 0.15 | 0.54 |',
    '| vv_moment -5 N*m | -0.0033 | -0.0087 | 3.50 | 5.22 | 98.6 | 0.14 | 0.56 |',
    '| vv_moment +5 N*m | -0.0080 | -0.0076 | 4.18 | 4.97 | 98.6 | 0.16 | 0.54 |',
]

CANDIDATE_TEXT = [
    "## Candidate model changes tried (issue 14, session 3; measured, not rerun here)", "",
    "Rule stated before the runs: a change counts as a fix only if it is a physical reading "
    "of the paper's own model (its contact law, loading or insertion sites) AND brings "
    "+10 % k to a squat-mean strain change of at least 0.05 % for the MCL and the LCL. The "
    "paper's contact law is already ligsim's (eq. 5: k_c 5000 N/mm^2.2, exponent 2.2), so "
    "softer contacts were scanned only to bound what a contact change can do; the loading "
    "candidate is a varus (−) / valgus (+) moment on the tibia through the squat (the rig's "
    "ankle is free in rotation, so a load-line offset of a few cm under the 90 N ankle load "
    "gives 2-5 N·m). Balanced variant, 16 frames, warm-started from the nominal squat:", "",
    "| case | MCL Δε (+10 % k) | LCL Δε (+10 % k) | MCL ε | LCL ε | VV share TF contacts "
    "| VV share MCL | VV share LCL |",
    "|---|---|---|---|---|---|---|---|",
    *CANDIDATE_ROWS, "",
    "No candidate reaches 0.05 %: the largest change is −0.0080 % (MCL, +5 N·m valgus), a "
    "sixth of the threshold and 1/34 of the paper's ±0.27 %. A contact 100 times softer "
    "seats the condyles deeper (the collaterals slacken: MCL 3.76 → 1.39 %, LCL 5.11 → "
    "0.91 %) but the two loaded condyles still give 94 % of the VV stiffness; a VV moment "
    "of 5 N·m is carried by shifting load between the condyles, not by the collaterals. "
    "Nothing was changed in the model; the strict-xfail tests keep these numbers. What "
    "would make a collateral force-controlled is a joint that does not resist along its "
    "line (one condyle unloaded, lift-off), which the squat under a 90 N ankle load and a "
    "quadriceps of several hundred N does not produce in this knee; the insertion sites "
    "(the other candidate) change the strain level (the lax LCL, set B, is slack) but not "
    "the parallel-stiffness argument above. Not tried: a real implant geometry (no openly "
    "licensed one was reached).", "",
]

INDEPENDENT_TEXT = [
    "## Independent laxity data (issue 14, item 4)", "",
    "`src/ligsim/studies/data/markolf1984_ap_laxity.csv`: Markolf, Kochan, Amstutz 1984, "
    "JBJS 66(2):242-252 — AP laxity of native (uninjured) knees in vivo at ±200 N, at 0, 20 "
    "and 90 deg: 7.95, 9.65, 7.35 mm, DERIVED from the abstract's FOUND increases of the "
    "ACL-deficient knees (3.1 mm = +39 %, 5.5 mm = +57 %, 2.5 mm = +34 %). Tolerance fixed "
    "before any model run: within a factor 2 (as Table 1), a native knee against a "
    "PS implant without cruciates. No published varus-valgus or internal-external laxity "
    "with a stated moment or torque was reached (see the issue-14 note for what was "
    "searched); the passive protocol's manual VV (±2 N·m) and IE (±1 N·m) load cases "
    "(Table 1 above) are computed where they converge.", "",
    "The simulator holds the ankle in AP (seed 001 Fig. 1, bushing `ankle_ap`), so the "
    "drawer runs on a rig of its own (session 14, `ligsim.studies.knee_tka_drawer`): the "
    "femur fixed, the rig's AP bushing removed so that the knee alone holds the tibia "
    "(every knee coordinate free but flexion), the passive protocol's quadriceps tone, no "
    "ankle load, and a force on the tibia at its Grood-Suntay origin along its AP axis, "
    f"ramped {', '.join(f'{f:g}' for f in DRAWER_STEPS_N)} N each way from the neutral "
    f"pose (a failed step halved down to {MIN_STEP_N:g} N). Rules: laxity = AP translation "
    "at +200 N minus at −200 N, with Table 1's verdict words and the CSV's factor-2 "
    "tolerance (both fixed before any run); where a direction stops short of 200 N the "
    "range between the forces reached is a lower bound, so the cell differs when that bound "
    "already exceeds twice the source's laxity and is not computed otherwise (added after "
    "an exploratory run of the balanced knee had shown ramps stopping short, before the "
    "comparison was computed).", "",
]


#: The 20 deg posterior drawer, measured in session 14 on the balanced knee in steps of
#: 0.25 N (not rerun by the study).
DRAWER_20_TEXT = [
    "At 20 deg the posterior drawer is very soft, 0.34 mm/N (balanced: AP −2.20 mm at 0 N, "
    "−2.71 mm at −1.5 N). The study's ramp, halving its steps to 1 N, stops at −1.25 N; in "
    "steps of 0.25 N it reaches −1.5 N and fails at −1.75 N. Along it the medial "
    "condyle's distal arc, whose clip weight is 0, keeps an overlap of its own 14 times the "
    "posterior arc's (0.87 against 0.06 mm at −1.5 N), so its contact point entering the "
    "clip blend switches that overlap on within micrometres: the fold that stops the "
    "passive cases (the Table 1 section below), by its signature (not shown directly). Why "
    "the 0 and 20 deg anterior drawers stop (at 27-59 N) was not diagnosed.",
]


def _independent_md(result: Mapping[str, Any]) -> list[str]:
    """The drawer against Markolf 1984 (issue 14, item 4)."""
    lines = [*INDEPENDENT_TEXT]
    for v, err in result.get("drawer_errors", {}).items():
        lines.append(f"- {v}: the drawer's neutral pose did not converge: {err}")
    side = result["compare"].get("markolf1984")
    if side is None:
        return [*lines, ""]
    lines += ["| variant | flexion (deg) | anterior force reached (N) | AP there (mm) | "
              "posterior force reached (N) | AP there (mm) | laxity (mm) | Markolf (mm) | "
              "ratio | verdict |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in side.itertuples():
        lax = f"{r.laxity_mm:.2f}" if np.isfinite(r.laxity_mm) else f"≥ {r.bound_mm:.2f}"
        ratio = r.ratio if np.isfinite(r.ratio) else r.bound_ratio
        lines.append(f"| {r.variant} | {r.flexion_deg:.0f} | {r.anterior_N:.1f} | "
                     f"{r.anterior_mm:+.2f} | {r.posterior_N:.1f} | {r.posterior_mm:+.2f} | "
                     f"{lax} | {r.markolf_mm:.2f} | {ratio:.2f} | {r.verdict} |")
    short = side[(side.anterior_N < DRAWER_N) | (side.posterior_N > -DRAWER_N)]
    lines += ["", f"{len(side) - len(short)} of {len(side)} cells reach ±{DRAWER_N:.0f} N "
              "both ways. Where a direction stops short, the rig has no equilibrium beyond "
              "the force reached (the solver's continuation in force stalls); with the "
              "cruciates resected, the tibia is held in AP only by the insert's dishes, the "
              "post-cam and the soft tissues under the small passive loads, while a native "
              "knee's cruciates carry most of a drawer (the source's ACL-deficient knees "
              "open 34-57 % more).", "", *DRAWER_20_TEXT, ""]
    # A posterior drawer in flexion that ends far back with the post-cam unloaded has
    # jumped the cam over the post (measured on the ramp in session 14: held to -1.8 mm at
    # -100 N at 90 deg, then -25 mm and 0 N at -150 N in the balanced knee).
    jumped = side[(side.posterior_mm - side.ap_neutral_mm < -10.0)
                  & (side.posterior_post_cam_N < 1e-6) & (side.flexion_deg >= 75.0)]
    for r in jumped.itertuples():
        lines += [f"At {r.flexion_deg:.0f} deg the {r.variant} knee's posterior drawer ends "
                  f"at AP {r.posterior_mm:+.1f} mm (neutral {r.ap_neutral_mm:+.1f} mm) with "
                  "the post-cam unloaded: the cam has ridden over the post, so this range is "
                  "that of a dislocated posterior-stabilised knee.", ""]
    return lines
