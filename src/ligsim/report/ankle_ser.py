"""Report of the ankle SER study (seed 000, issue 4).

Qualitative checks of the paper's findings, tables, ``summary.json`` and ``report.md``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

__all__ = ["qualitative_checks", "stage_table", "write_outputs"]

_STAGES = ("uninjured", "SER2", "SER4a", "SER4b")
SYNTHETIC_NOTE = ("**The data are SYNTHETIC** (a virtual cadaver dataset generated from a "
                  "perturbed model plus noise, `studies/data/ankle_ser_synthetic.csv`): seed "
                  "000's robotic measurements are not public. Agreement below shows that the "
                  "pipeline works, not that the model matches cadavers.")


def qualitative_checks(outcomes: pd.DataFrame, tensions: pd.DataFrame,
                       unchanged_rel: float = 0.05, unchanged_abs_n: float = 0.5,
                       rising_rel: float = 0.01) -> dict[str, Any]:
    """Seed 000's qualitative findings, checked on the model.

    * ``dpttl_unchanged_ser2``: |T(SER2) - T(uninjured)| <= max(5 %, 0.5 N) in every test;
    * ``dpttl_higher_ser4a``: T(SER4a) > T(SER2) in every test;
    * ``instability_rising``: every test's outcome is non-decreasing over the stages
      (a drop of at most ``rising_rel`` of the value, 1 %, counts as unchanged) and larger
      at SER4b than uninjured; ``rotations_rising``: the same for the 9 rotation tests.
    """
    t = tensions[tensions.ligament == "dPTTL"].pivot_table(
        index=["position", "test"], columns="stage", values="tension_N")
    out: dict[str, Any] = {}
    if {"uninjured", "SER2"} <= set(t.columns):
        d = (t["SER2"] - t["uninjured"]).abs()
        ok = d <= np.maximum(unchanged_rel * t["uninjured"].abs(), unchanged_abs_n)
        out["dpttl_unchanged_ser2"] = {"pass": bool(ok.all()), "max_change_N": float(d.max()),
                                       "failing": [list(i) for i in ok.index[~ok]]}
    if {"SER2", "SER4a"} <= set(t.columns):
        ok = t["SER4a"] > t["SER2"]
        out["dpttl_higher_ser4a"] = {"pass": bool(ok.all()),
                                     "mean_increase_N": float((t["SER4a"] - t["SER2"]).mean()),
                                     "failing": [list(i) for i in ok.index[~ok]]}
    p = outcomes.pivot_table(index=["position", "test"], columns="stage", values="model")
    stages = [s for s in _STAGES if s in p.columns]
    v = p[stages].to_numpy()
    tol = 1e-12 + rising_rel * np.abs(v[:, :-1])
    ok = np.all(np.diff(v, axis=1) >= -tol, axis=1) & (v[:, -1] > v[:, 0])
    rot = np.asarray([t != "lateral_translation" for _, t in p.index])
    for name, sel in (("instability_rising", np.ones_like(ok)), ("rotations_rising", rot)):
        out[name] = {"pass": bool(ok[sel].all()), "n_tests": int(sel.sum()),
                     "n_monotone": int(ok[sel].sum()),
                     "failing": [list(i) for i in p.index[sel & ~ok]]}
    return out


def _md_table(df: pd.DataFrame, floatfmt: str = "{:.4g}") -> str:
    cols = list(df.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for row in df.itertuples(index=False):
        cells = [floatfmt.format(v) if isinstance(v, float) else str(v) for v in row]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def stage_table(outcomes: pd.DataFrame) -> pd.DataFrame:
    """Model and data outcome per test, position and stage.

    Columns ``test, position``, then per stage (seed 000's order) ``<stage>`` (model) and
    ``<stage> data``; deg, or mm for the MCS.
    """
    stages = [s for s in _STAGES if s in set(outcomes.stage)]
    cols = {}
    for col, label in (("model", ""), ("data", " data")):
        p = outcomes.pivot_table(index=["test", "position"], columns="stage", values=col,
                                 sort=False)
        for st in stages:
            if st in p.columns:
                cols[st + label] = p[st]
    out = pd.DataFrame(cols).reset_index()
    return out[["test", "position", *[c for st in stages for c in (st, st + " data")
                                      if c in out.columns]]]


def write_outputs(out_dir: Path, *, summary: dict[str, Any], outcomes: pd.DataFrame,
                  tensions: pd.DataFrame, validation: pd.DataFrame, curves: pd.DataFrame,
                  checks: dict[str, Any]) -> dict[str, Any]:
    """Write ``summary.json``, ``tables/*.csv`` and ``report.md``; returns the summary."""
    tables = out_dir / "tables"
    tables.mkdir(parents=True, exist_ok=True)
    outcomes.to_csv(tables / "outcomes.csv", index=False)
    tensions.to_csv(tables / "ligament_tension.csv", index=False)
    validation.to_csv(tables / "validation.csv", index=False)
    curves.to_csv(tables / "load_displacement.csv", index=False)
    summary = {**summary, "qualitative_checks": checks, "data": "SYNTHETIC"}
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
    pear = validation[validation.table == "pearson_r"][["position", "test", "value", "band"]]
    rm = validation[validation.table == "rmse"].pivot_table(
        index="stage", columns="test", values="value").reindex(_STAGES).reset_index()
    ident = summary.get("identification", {})
    rup = summary.get("progressive_rupture", {})
    lines = [
        "# Ankle SER injury model (seed 000) - reproduction report", "", SYNTHETIC_NOTE, "",
        f"Model `{summary.get('model')}` (hash {summary.get('model_hash')}), positions "
        f"`{summary.get('positions')}`, stage method `{summary.get('stage_method')}`.", "",
        "## Identification (uninjured data only, SLSQP, implicit gradients)", "",
        f"- success: {ident.get('success')} ({ident.get('message')}); iterations "
        f"{ident.get('iterations')}, model evaluations {ident.get('model_evaluations')}, "
        f"wall {ident.get('wall_s', float('nan')):.1f} s",
        f"- normalised RMSE: {ident.get('rmse_normalised_initial', float('nan')):.4g} -> "
        f"{ident.get('rmse_normalised', float('nan')):.4g}",
        f"- singular values of the sensitivity matrix: "
        f"{np.round(ident.get('singular_values', []), 4).tolist()}",
        "- resolution diagonal (1 = determined by the data, 0 = by the prior only):", "",
        _md_table(pd.DataFrame(sorted(ident.get("resolution_diagonal", {}).items()),
                               columns=["parameter", "resolution"])), "",
        "## Validation: Pearson r per test over the stages (cf. Table 2; seed bands)", "",
        _md_table(pear), "",
        "## RMSE per stage and test type (cf. Table 3; deg, mm for lateral translation)", "",
        _md_table(rm), "",
        "## Outcomes per stage (model, and SYNTHETIC data means; deg, mm for the MCS)", "",
        _md_table(stage_table(outcomes)), "",
        "## Qualitative findings of seed 000", "",
    ]
    for name, c in checks.items():
        lines.append(f"- **{name}**: {'PASS' if c['pass'] else 'FAIL'} - "
                     + ", ".join(f"{k}={v}" for k, v in c.items() if k != "pass"))
    lines += ["", "## Progressive rupture (ASSUMPTION: strengths)", "",
              f"Failure order under {rup.get('sequence', '')}: "
              + (", ".join(o["ligament"] for o in rup.get("order", [])) or "none"), "",
              "## Figures", "", "- figures/fig6_model_vs_data.png",
              "- figures/fig7_dpttl_tension.png", "- figures/load_displacement.png", ""]
    (out_dir / "report.md").write_text("\n".join(lines))
    return summary
