"""Labeled results → tables (CSV, Parquet) with units in the column headers."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

__all__ = ["protocol_tables", "write_tables"]

_DEGREE_CHANNELS = ("rad",)


def _wide(ds: xr.Dataset, var: str, dim: str, unit_of) -> pd.DataFrame:
    frame_dims = [d for d in ds[var].dims if d != dim]
    df = ds[var].to_dataframe().reset_index()
    df = df.pivot_table(index=frame_dims, columns=dim, values=var, sort=False)
    df.columns = [f"{var}_{c}_{unit_of(c)}" for c in df.columns]
    return df


def protocol_tables(ds: xr.Dataset, model) -> pd.DataFrame:
    """One row per condition and frame, units in the headers.

    Columns: coordinates (deg, mm), element forces (N) and strains, measures (deg, mm),
    loads and reactions, status.
    """
    s = model.structure
    types = dict(zip(s.coordinate_names, s.coordinate_types, strict=True))
    kinds = dict(zip(s.load_names, s.load_kinds, strict=True))
    chan_units = dict(zip(s.measure_channels, s.measure_units, strict=True))
    out = ds.copy()
    for var, dim, lookup in (("q", "coordinate", types), ("prescribed_value", "prescribed", types)):
        factor = np.array([np.degrees(1.0) if lookup[c] == "rotation" else 1e3
                           for c in out[dim].values])
        out[var] = out[var] * xr.DataArray(factor, dims=dim)
    factor = np.array([np.degrees(1.0) if chan_units[c] == "rad" else 1e3
                       for c in out["channel"].values])
    out["measure"] = out["measure"] * xr.DataArray(factor, dims="channel")
    parts = [
        _wide(out, "q", "coordinate", lambda c: "deg" if types[c] == "rotation" else "mm"),
        _wide(out, "force", "element", lambda c: "N"),
        _wide(out, "strain", "element", lambda c: "1"),
        _wide(out, "load_value", "load", lambda c: "N" if kinds[c] == "force" else "Nm"),
    ]
    if out.sizes["channel"]:
        parts.append(_wide(out, "measure", "channel",
                           lambda c: "deg" if chan_units[c] == "rad" else "mm"))
    if out.sizes["prescribed"]:
        units = lambda c: "Nm" if types[c] == "rotation" else "N"  # noqa: E731
        parts.append(_wide(out, "reaction", "prescribed", units))
    table = pd.concat(parts, axis=1)
    extra = out[["status", "iterations", "active", "fraction"]].to_dataframe()
    table = table.join(extra[["status", "iterations", "active", "fraction"]])
    table = table.reset_index()
    table.insert(list(table.columns).index("frame") + 1, "step",
                 [str(ds["step"].values[f]) for f in table["frame"]])
    return table


def write_tables(table: pd.DataFrame, out_dir: Path, stem: str) -> list[Path]:
    """Write ``table`` as ``stem.csv`` and, when pyarrow is installed, ``stem.parquet``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    written = [out_dir / f"{stem}.csv"]
    table.to_csv(written[0], index=False)
    try:
        table.to_parquet(out_dir / f"{stem}.parquet", index=False)
        written.append(out_dir / f"{stem}.parquet")
    except ImportError:
        pass
    return written
