"""Global sensitivity of a Saltelli sweep (SALib) and percentile bands of a Monte Carlo one.

Each output channel is summarised over the protocol's frames (``mean``, ``peak`` = the
largest value, ``range`` = largest minus smallest); Sobol first-order (S1) and total (ST)
indices with bootstrap confidence intervals come from ``SALib.analyze.sobol`` on each
summary, per protocol condition where the protocol has condition axes.
"""

from __future__ import annotations

import itertools
import json
from collections.abc import Sequence

import numpy as np
import pandas as pd
import xarray as xr

from ligsim._errors import InputError
from ligsim._validate import format_problem
from ligsim.sweeps.sampling import salib_problem
from ligsim.sweeps.spec import SweepSpec

__all__ = ["CONVERGED_WITHIN", "SUMMARIES", "is_converged", "percentile_bands", "sobol_convergence",
           "sobol_figure", "sobol_indices", "summarise"]

#: Summaries over frames.
SUMMARIES = ("mean", "peak", "range")


def summarise(da: xr.DataArray, how: str) -> xr.DataArray:
    """``da`` summarised over ``frame`` (unchanged if it has no frame dimension)."""
    if "frame" not in da.dims:
        return da
    if how == "mean":
        return da.mean("frame")
    if how == "peak":
        return da.max("frame")
    if how == "range":
        return da.max("frame") - da.min("frame")
    raise ValueError(f"summary must be one of {', '.join(SUMMARIES)}; got {how!r}")


def _spec_of(ds: xr.Dataset) -> SweepSpec:
    spec = SweepSpec.parse(json.loads(ds.attrs["sweep"]), ds.attrs.get("sweep_name", "store"))
    if not spec.is_saltelli:
        raise InputError(format_problem(spec.source, "method", "Sobol indices need a "
                                        "saltelli (sobol) sweep", spec.method))
    return spec


def sobol_indices(
    ds: xr.Dataset,
    variable: str,
    *,
    channels: Sequence[str] | None = None,
    summaries: Sequence[str] = SUMMARIES,
    num_resamples: int = 200,
    conf_level: float = 0.95,
    seed: int = 1,
) -> pd.DataFrame:
    """Sobol S1 and ST with bootstrap confidence half-widths for one store variable.

    Parameters
    ----------
    ds : xarray.Dataset
        A sweep store (:func:`ligsim.sweeps.sweep`) of a ``saltelli`` sweep.
    variable : str
        ``q``, ``measure``, ``force`` or an analytic hook's output.
    channels : sequence of str, optional
        Labels along the variable's last non-frame dimension (coordinates, channels,
        elements) to analyse; all by default.
    summaries : sequence of str
        Summaries over frames (see :data:`SUMMARIES`).
    num_resamples, conf_level, seed
        Bootstrap settings of ``SALib.analyze.sobol.analyze``. ``seed`` must be >= 1:
        SALib leaves the bootstrap unseeded for 0, and the intervals would change from run
        to run.

    Returns
    -------
    pandas.DataFrame
        One row per channel, summary, condition and parameter: ``S1``, ``S1_conf``,
        ``ST``, ``ST_conf`` and ``unconverged`` (samples whose solve was flagged; they are
        kept, and counted here, because Saltelli's estimator needs every sample).
    """
    from SALib.analyze import sobol as salib_sobol

    if seed < 1:
        raise ValueError(f"seed must be >= 1 (SALib does not seed its bootstrap for 0); "
                         f"got {seed}")
    spec = _spec_of(ds)
    problem = salib_problem(spec)
    da = ds[variable]
    if channels is not None:
        channel_dim = [d for d in da.dims if d not in ("sample", "frame")][-1]
        da = da.sel({channel_dim: list(channels)})
    bad = _unconverged(ds)
    rows = []
    for how in summaries if "frame" in da.dims else ("value",):
        y = summarise(da, how).load()
        other = [d for d in y.dims if d != "sample"]
        for labels in itertools.product(*(y[d].values for d in other)):
            sel = dict(zip(other, labels, strict=True))
            values = np.asarray(y.sel(sel).values, float)
            res = salib_sobol.analyze(problem, values, calc_second_order=False,
                                      num_resamples=num_resamples, conf_level=conf_level,
                                      seed=seed)
            n_bad = int(_bad_at(bad, sel))
            for j, name in enumerate(problem["names"]):
                rows.append({"variable": variable, **{d: str(v) for d, v in sel.items()},
                             "summary": how, "parameter": name,
                             "S1": res["S1"][j], "S1_conf": res["S1_conf"][j],
                             "ST": res["ST"][j], "ST_conf": res["ST_conf"][j],
                             "unconverged": n_bad})
    return pd.DataFrame(rows)


#: Rule of "converged" indices, fixed before any run: every total index's 95 % bootstrap
#: half-width and its change from N/2 to N at most this.
CONVERGED_WITHIN = 0.05


def sobol_convergence(ds: xr.Dataset, variable: str, **options) -> pd.DataFrame:
    """:func:`sobol_indices` at the sweep's N and at N/2, side by side.

    The first half of a Saltelli design's base rows (the first ``N/2 * (D + 2)`` samples)
    is itself the design of base size N/2, so the same store gives both. Adds the columns
    ``S1_half``, ``ST_half`` and ``ST_change`` (``|ST - ST_half|``); ``options`` as for
    :func:`sobol_indices`. Indices are converged by :data:`CONVERGED_WITHIN` when every
    ``ST_conf`` and every ``ST_change`` is at most it.
    """
    spec = _spec_of(ds)
    if spec.n < 2:
        raise InputError(format_problem(spec.source, "n", "convergence needs N >= 2 (it "
                                        "compares N with N/2)", spec.n))
    half = spec.n // 2 * (len(spec.parameters) + 2)
    full = sobol_indices(ds, variable, **options)
    part = sobol_indices(ds.isel(sample=slice(0, half)), variable, **options)
    return full.assign(S1_half=part["S1"].values, ST_half=part["ST"].values,
                       ST_change=np.abs(full["ST"].values - part["ST"].values))


def is_converged(table: pd.DataFrame, within: float = CONVERGED_WITHIN) -> bool:
    """Whether a :func:`sobol_convergence` table meets the rule (see there)."""
    return bool((table["ST_conf"] <= within).all() and (table["ST_change"] <= within).all())


def _unconverged(ds: xr.Dataset) -> xr.DataArray | None:
    return (~ds["converged"]).load() if "converged" in ds else None


def _bad_at(bad: xr.DataArray | None, sel: dict) -> int:
    if bad is None:
        return 0
    keep = {d: v for d, v in sel.items() if d in bad.dims}
    sub = bad.sel(keep) if keep else bad
    return int(sub.any([d for d in sub.dims if d != "sample"]).sum()) if sub.ndim > 1 \
        else int(sub.sum())


def percentile_bands(ds: xr.Dataset, variable: str,
                     percentiles: Sequence[float] = (5, 25, 50, 75, 95)) -> xr.DataArray:
    """Percentiles over samples of ``variable`` at every frame (and channel, condition).

    Returns an array with a leading ``percentile`` dimension; loads one variable at a time.
    """
    da = ds[variable].load()
    bands = da.quantile(np.asarray(percentiles) / 100.0, dim="sample")
    return bands.rename(quantile="percentile").assign_coords(percentile=list(percentiles))


def sobol_figure(table: pd.DataFrame, *, summary: str | None = None,
                 row: str | None = None):
    """Bars of S1 and ST (with confidence intervals) per output, and a heat map of ST.

    Parameters
    ----------
    table : DataFrame
        From :func:`sobol_indices` (several can be concatenated).
    summary : str, optional
        Which summary to draw (the first in the table by default).
    row : str, optional
        Column naming the outputs (default: the first condition/channel column).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    summary = summary or str(table["summary"].iloc[0])
    t = table[table["summary"] == summary]
    fixed = {"variable", "summary", "parameter", "S1", "S1_conf", "ST", "ST_conf",
             "unconverged", "S1_half", "ST_half", "ST_change"}
    keys = [c for c in t.columns if c not in fixed]
    row = row or (keys[-1] if keys else "variable")
    t = t.assign(output=t[keys].astype(str).agg(" ".join, axis=1) if keys else t["variable"])
    outputs = list(dict.fromkeys(t["output"]))
    params = list(dict.fromkeys(t["parameter"]))
    fig = Figure(figsize=(4 + 1.2 * len(params), 2.2 + 0.9 * len(outputs)),
                 layout="constrained")
    ax_bar, ax_map = fig.subplots(1, 2, width_ratios=[3, 2])
    width = 0.8 / max(len(params), 1)
    ypos = np.arange(len(outputs))
    for j, p in enumerate(params):
        tp = t[t["parameter"] == p].set_index("output").loc[outputs]
        ax_bar.barh(ypos + j * width, tp["ST"], width, xerr=tp["ST_conf"], alpha=0.35,
                    color=f"C{j}")
        ax_bar.barh(ypos + j * width, tp["S1"], width * 0.5, xerr=tp["S1_conf"],
                    color=f"C{j}", label=p)
    ax_bar.set_yticks(ypos + 0.4 - width / 2, outputs)
    ax_bar.set_xlabel("Sobol index (dark: first order S1, light: total ST; 95% CI)")
    ax_bar.invert_yaxis()
    ax_bar.legend(fontsize="small", loc="lower right")
    grid = t.pivot(index="output", columns="parameter", values="ST").loc[outputs, params]
    im = ax_map.imshow(grid.values, vmin=0, vmax=1, cmap="viridis", aspect="auto")
    ax_map.set_xticks(range(len(params)), params, rotation=45, ha="right", fontsize="small")
    ax_map.set_yticks(range(len(outputs)), outputs)
    ax_map.set_title(f"total index ST ({summary})")
    fig.colorbar(im, ax=ax_map)
    return fig
