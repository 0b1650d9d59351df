"""Tables, ``summary.json`` and ``report.md`` of the seed 002 reproduction.

Sets ligsim's numbers beside the paper's and labels every input as published (SEED/FOUND),
ASSUMPTION or SYNTHETIC. Takes the result of :func:`ligsim.studies.ankle_torque.run_study`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pandas as pd

__all__ = ["write_outputs"]

_PAPER_TABLE4 = "seed002_table4.csv"


def _paper_table4() -> pd.DataFrame:
    from importlib import resources

    path = resources.files("ligsim.studies") / "data" / _PAPER_TABLE4
    return pd.read_csv(str(path), dtype={"participant": str})


def write_tables(result: dict[str, Any], out_dir: Path) -> list[Path]:
    """Tables II–V equivalents (and the modelled curves) as CSV; mm, N·m, % in headers."""
    out_dir.mkdir(parents=True, exist_ok=True)
    names = {"table2": "table2_scaling_factors.csv", "table3": "table3_neutral_lengths.csv",
             "table4": "table4_torque_fit_SYNTHETIC.csv", "table5": "table5_mri_lengths.csv",
             "curves": "curves_SYNTHETIC_with_model.csv"}
    paths = []
    for key, filename in names.items():
        path = out_dir / filename
        result["tables"][key].to_csv(path, index=False, float_format="%.6g")
        paths.append(path)
    return paths


def _md(df: pd.DataFrame, digits: int = 2) -> str:
    cols = list(df.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, row in df.iterrows():
        cells = []
        for c in cols:
            v = row[c]
            cells.append(f"{v:.{digits}f}" if isinstance(v, float) else str(v))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _table2_md(t2: pd.DataFrame) -> str:
    df = pd.DataFrame({
        "No.": t2.participant, "sex": t2.sex, "H (cm)": t2.height_cm, "M (kg)": t2.mass_kg,
        "G paper": t2.G_table.map(lambda g: ", ".join(f"{v:.2f}" for v in g)),
        "G ligsim": t2.G_calc.map(lambda g: ", ".join(f"{v:.2f}" for v in g)),
        "S1 paper": t2.S1_table, "S1 ligsim": t2.S1_calc, "S2 paper": t2.S2_table,
        "S2 ligsim": t2.S2_calc, "2-dp match": t2.match})
    return _md(df)


def _table4_md(ours: pd.DataFrame) -> str:
    paper = _paper_table4().set_index("participant")
    rows = []
    for _, r in ours.iterrows():
        key = next((k for k in paper.index if k.rstrip("f") == str(r.participant)), None)
        row = {"No.": r.participant}
        for s in ("NS", "S1", "S2"):
            row[f"NRMSD {s} ligsim/SYNTH (%)"] = r[f"NRMSD_{s}_pct"]
            row[f"NRMSD {s} paper (%)"] = paper.loc[key, f"NRMSD_{s}_pct"] if key else float("nan")
        rows.append(row)
    return _md(pd.DataFrame(rows))


def _table5_md(t5: pd.DataFrame) -> str:
    df = t5.rename(columns={"model_mm": "ligsim (mm)", "paper_model_mm": "paper model (mm)",
                            "measured_mm": "MRI measured (mm)",
                            "model_minus_measured_mm": "ligsim - measured (mm)"})
    return _md(df, 1)


def report_text(result: dict[str, Any]) -> str:
    """The Markdown report."""
    s, t = result["summary"], result["tables"]
    meta = result["model"].spec.metadata
    t3 = t["table3"].rename(columns={"model_mm": "ligsim (mm)", "published_mean_mm": "paper mean",
                                     "published_sd_mm": "SD", "difference_mm": "diff (mm)"})
    torque = ", ".join(f"{k}°: {v:.2f}" for k, v in s["torque_at_dp_deg"].items())
    parts = [
        "# Seed 002 reproduction: robot-driven 3-DOF ankle, passive torque",
        f"Model `{s['model']}` (hash `{s['model_hash']}`), ligsim {s['ligsim_version']}.",
        "**Status of the inputs.** Published (SEED/FOUND): Gait2392 muscle points and Fmax, "
        "joint offsets, Table II anthropometrics, Table III/V lengths, the scaling formulas. "
        "ASSUMPTION: ligament attachments, ligament stiffness (GM-foot), the passive muscle law "
        "(Thelen 2003), the axis mapping, the women's fat-regression coefficient (see below). "
        "**SYNTHETIC**: every torque curve of Table IV / Fig. 9 here; no participant data are "
        "public, so the Table IV numbers below test the pipeline, not the paper's claim.",
        f"**Torque sign.** {s['torque_sign']}. Base-model DP torque (N·m) at DP angle: {torque}."
        " In plantarflexion the extensors (EXTDIG, EXTHAL, TIBANT) and the TiNL dominate: the "
        "Thelen law is normalised to the short ankle-spanning segment of each muscle (README "
        "2.4), so small elongations are large strains. The paper's torque curves are not "
        "available to compare with.",
        "## Table II: scaling factors (published vs ligsim)",
        "Women's fat regression uses c2 = 0.000156 (our copy prints 0.000159, with which "
        "participants 8 and 9 miss S2 by 0.01).",
        _table2_md(t["table2"]),
        f"All printed factors reproduced to two decimals: **{s['table2_all_match_2dp']}**.",
        "## Table III: neutral ligament lengths of the base model vs the meta-analysis",
        _md(t3),
        "## Table V: scaled neutral lengths of the two MRI subjects",
        "TiCL (and the female TiNL) entries are truncated in our copy of the paper.",
        _table5_md(t["table5"]),
        "## Table IV layout: MAD / RMSD / NRMSD per participant (SYNTHETIC data)",
        "ligsim's values are computed against the SYNTHETIC curves of "
        "`studies/data/ankle_torque_synthetic.csv`; the paper's column is what the paper "
        "reports against its (unpublished) measurements. They are not comparable; the "
        "synthetic truth is S2-scaled, so S2 fits best by construction.",
        _table4_md(t["table4"]),
        "## Figures",
        "- `figures/torque_dp_elements.png`: DP torque, muscles vs ligaments, per element "
        "(Figs. 3-5)\n- `figures/torque_ie_aa.png`: IE and AA torque (Fig. 6)\n"
        "- `figures/participants_synthetic.png`: per-participant NS/S1/S2 (Fig. 9; SYNTHETIC)\n"
        "- `figures/ligament_neutral_lengths.png`: Fig. 2",
        "## Model assumptions (from the model file's metadata)",
        "\n".join(f"- {a}" for a in meta.get("assumptions", [])),
        f"- Axes: {meta.get('coordinates', {}).get('axes', '')}",
    ]
    return "\n\n".join(parts) + "\n"


def write_outputs(result: dict[str, Any], out_dir: str | Path) -> dict[str, Any]:
    """Write ``tables/``, ``summary.json`` and ``report.md`` into ``out_dir``.

    Returns
    -------
    dict
        The summary written to ``summary.json``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    write_tables(result, out / "tables")
    summary = result["summary"]
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    (out / "report.md").write_text(report_text(result))
    return summary
