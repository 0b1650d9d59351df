"""Figures of the seed 001 knee-TKA reproduction (Figs. 2-3 equivalents, heat map)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["make_figures"]

_LABELS = {"vv_deg": "valgus (deg)", "ie_deg": "external rotation (deg)",
           "ap_mm": "anterior (mm)", "ml_mm": "medial (mm)", "is_mm": "proximal (mm)"}


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def figure2(result: dict[str, Any], path: Path) -> None:
    """Grood-Suntay kinematics over the squat per variant (+ the SYNTHETIC fit data)."""
    plt = _plt()
    variants = list(result["squats"])
    fig, axes = plt.subplots(len(variants), 5, figsize=(16, 3.2 * len(variants)),
                             squeeze=False)
    for row, variant in enumerate(variants):
        kin = result["squats"][variant].kinematics()
        flex = np.degrees(result["squats"][variant].flexion)
        for col, (key, label) in enumerate(_LABELS.items()):
            ax = axes[row, col]
            ax.plot(flex, kin[key], "r-", label=f"ligsim {variant}")
            if variant == "balanced" and "fit" in result:
                data = result["fit"]["data"]
                ax.plot(data["flexion_deg"], data[key], "b.", label="SYNTHETIC data")
                ax.plot(flex, result["fit"]["squat"].kinematics()[key], "g--", label="fitted")
            ax.set_xlabel("flexion (deg)")
            ax.set_ylabel(label)
            if col == 0:
                ax.legend(fontsize=7)
    fig.suptitle("Squat kinematics (generic knee; seed 001 Fig. 2 equivalent)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def figure3(result: dict[str, Any], path: Path) -> None:
    """VV and IE over flexion: nominal, US-error stiffnesses, implant malrotation."""
    plt = _plt()
    variants = list(result["sensitivity"])
    fig, axes = plt.subplots(len(variants), 2, figsize=(11, 3.4 * len(variants)),
                             squeeze=False)
    for row, variant in enumerate(variants):
        flex = np.degrees(result["squats"][variant].flexion)
        curves = result["sensitivity"][variant]["curves"]
        for col, key in enumerate(("vv_deg", "ie_deg")):
            ax = axes[row, col]
            for label, kin in curves.items():
                style = "k-" if label == "nominal" else ("--" if "implant" in label else ":")
                ax.plot(flex, kin[key], style, label=label)
            ax.set_title(f"{variant}: {_LABELS[key]}")
            ax.set_xlabel("flexion (deg)")
            if col == 0:
                ax.legend(fontsize=7)
    fig.suptitle("US-error stiffness vs implant IE ±3.2 deg (seed 001 Fig. 3 equivalent)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def heat_map(table, path: Path, title: str) -> None:
    """Parameters x outputs, colour = squat-mean change per parameter step."""
    plt = _plt()
    values = table.to_numpy()
    fig, ax = plt.subplots(figsize=(7, 0.38 * len(table) + 1.5))
    lim = float(np.max(np.abs(values))) or 1.0
    im = ax.imshow(values, cmap="RdBu_r", vmin=-lim, vmax=lim, aspect="auto")
    ax.set_xticks(range(values.shape[1]), [_LABELS[c] for c in table.columns], rotation=30,
                  ha="right", fontsize=8)
    ax.set_yticks(range(values.shape[0]), list(table.index), fontsize=8)
    for i in range(values.shape[0]):
        for j in range(values.shape[1]):
            ax.text(j, i, f"{values[i, j]:.2f}", ha="center", va="center", fontsize=6)
    fig.colorbar(im, ax=ax, label="deg or mm per step")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def make_figures(result: dict[str, Any], out_dir: str | Path) -> list[Path]:
    """Write figure2_kinematics.png, figure3_sensitivity.png and heat_map_<variant>.png."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [out_dir / "figure2_kinematics.png", out_dir / "figure3_sensitivity.png"]
    figure2(result, paths[0])
    figure3(result, paths[1])
    for variant, table in result["heat_maps"].items():
        p = out_dir / f"heat_map_{variant}.png"
        heat_map(table, p, f"{variant}: local sensitivity (implicit derivatives)")
        paths.append(p)
    return paths
