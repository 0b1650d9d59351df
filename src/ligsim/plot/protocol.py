"""Figures of protocol runs: load–displacement curves and element forces per frame."""

from __future__ import annotations

from typing import Any

import numpy as np
import xarray as xr

__all__ = ["protocol_figure"]


def protocol_figure(ds: xr.Dataset, model: Any) -> Any:
    """Two panels per run: each free coordinate against frame, and element tensions.

    Returns a matplotlib Figure (Agg backend; the caller saves it).
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    s = model.structure
    stacked = ds.stack(run=[d for d in ds["q"].dims if d not in ("frame", "coordinate")]) \
        if len(ds["q"].dims) > 2 else ds.expand_dims(run=[0])
    fig, (ax_q, ax_f) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    frames = ds["frame"].values
    for r in range(stacked.sizes["run"]):
        run = stacked.isel(run=r)
        for i in s.free or range(len(s.coordinate_names)):
            values = run["q"].values[:, i]
            scale, unit = (np.degrees(1.0), "deg") if s.coordinate_types[i] == "rotation" \
                else (1e3, "mm")
            ax_q.plot(frames, values * scale, label=f"{s.coordinate_names[i]} ({unit})")
        for e, name in enumerate(s.element_names):
            ax_f.plot(frames, run["force"].values[:, e], label=name)
    ax_q.set(xlabel="frame (increments of every step)", ylabel="coordinate",
             title=f"{ds.attrs.get('protocol', '')}: coordinates")
    ax_f.set(xlabel="frame", ylabel="tension (N)", title="line-element tension")
    for ax in (ax_q, ax_f):
        if ax.lines and len(ax.lines) <= 20:
            ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    return fig
