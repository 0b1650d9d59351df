"""What the viewer shows at each frame: poses, element paths and their values, in SI.

A :class:`ViewFrames` is the renderer-independent content of a view: for every frame the
pose ``q``, the label of its condition, the element values (length, strain, force) and the
channel values to print. It is built from a ``run_protocol`` Dataset (variables read by
name), from the ``results.csv`` that ``ligsim run`` writes, or from bare poses; the
geometry (body poses, path points) comes from the model's own kinematics.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
import pandas as pd
import xarray as xr
from numpy.typing import NDArray

from ligsim._errors import InputError
from ligsim._validate import format_problem
from ligsim.model.kinematics import body_poses, path_points, slack_lengths
from ligsim.model.model import Model

__all__ = ["ViewFrames", "from_dataset", "from_poses", "from_table", "geometry"]

#: Most frames a view keeps; longer runs are subsampled evenly (first and last kept).
MAX_FRAMES = 240
#: Dimensions of a ``run_protocol`` Dataset that are not frames.
_ITEM_DIMS = {"coordinate", "element", "channel", "load", "prescribed", "actuator"}


@dataclass(frozen=True)
class ViewFrames:
    """Content of a view, SI units.

    Attributes
    ----------
    q : ndarray, shape (n_frames, n_coords)
        Every coordinate (rad, m), in model order.
    labels : list of str, length n_frames
        Condition and step of each frame, e.g. ``"stage=SER2 · step flex 3"``.
    length, strain, force : ndarray, shape (n_frames, n_elements)
        m, 1, N; NaN where an element has no value (a muscle–tendon unit's strain).
    channels : dict of str to (ndarray (n_frames,), str)
        Values to print beside each frame in display units, with the unit.
    note : str
        What was left out (subsampling), shown on the page.
    """

    q: NDArray[np.float64]
    labels: list[str]
    length: NDArray[np.float64]
    strain: NDArray[np.float64]
    force: NDArray[np.float64]
    channels: dict[str, tuple[NDArray[np.float64], str]] = field(default_factory=dict)
    note: str = ""


@partial(jax.jit, static_argnums=0)
def _batched_geometry(structure, params, q):
    poses = jax.vmap(lambda qi: body_poses(structure, params, qi))(q)
    points = jax.vmap(lambda qi: path_points(structure, params, qi))(q)
    return poses[0], poses[1], points


def geometry(model: Model, q: NDArray[np.float64]) -> dict[str, NDArray[np.float64]]:
    """Body poses and path points of ``model`` at each pose of ``q`` (n, n_coords).

    Returns
    -------
    dict
        ``R`` (n, n_bodies, 3, 3), ``p`` (n, n_bodies, 3) m, ``points`` (n, n_points, 3) m.

    Examples
    --------
    >>> import ligsim
    >>> m = ligsim.load_model("hinge-demo")
    >>> geometry(m, np.zeros((1, 1)))["points"][0].round(3).tolist()
    [[0.02, 0.0, 0.0], [0.02, -0.03, 0.0]]
    """
    params = {k: jnp.asarray(v) for k, v in model.params.items()}
    rot, org, pts = _batched_geometry(model.structure, params, jnp.asarray(q, float))
    return {"R": np.asarray(rot), "p": np.asarray(org), "points": np.asarray(pts)}


def _element_values(model: Model, q: NDArray[np.float64]) -> dict[str, NDArray[np.float64]]:
    """Lengths (m) and strains of every element at poses ``q``, from the path points."""
    pts = geometry(model, q)["points"]
    bounds = model.structure.element_point_start
    seg = np.linalg.norm(np.diff(pts, axis=1), axis=-1)
    length = np.zeros((len(pts), 0))
    if model.element_names:
        length = np.stack([seg[:, bounds[e]:bounds[e + 1] - 1].sum(axis=1)
                           for e in range(len(model.element_names))], axis=1)
    params = {k: jnp.asarray(v) for k, v in model.params.items()}
    slack = np.asarray(slack_lengths(model.structure, params))
    strain = np.where(slack > 0, length / np.where(slack > 0, slack, 1.0) - 1.0, np.nan)
    return {"length": length, "strain": strain}


def _subsample(n: int) -> NDArray[np.int_]:
    if n <= MAX_FRAMES:
        return np.arange(n)
    return np.unique(np.linspace(0, n - 1, MAX_FRAMES).round().astype(int))


def _display(values: NDArray[np.float64], unit: str) -> tuple[NDArray[np.float64], str]:
    """SI values in the units a reader expects: rad → deg, m → mm."""
    if unit == "rad":
        return np.degrees(values), "deg"
    if unit == "m":
        return values * 1e3, "mm"
    return values, unit


def _coordinate_channels(model: Model, q: NDArray[np.float64]) -> dict:
    s = model.structure
    return {name: _display(q[:, i], "rad" if s.coordinate_types[i] == "rotation" else "m")
            for i, name in enumerate(s.coordinate_names)}


def _pick(n: int, q, labels, length, strain, force, channels) -> ViewFrames:
    keep = _subsample(n)
    note = "" if len(keep) == n else f"showing {len(keep)} of {n} frames, evenly spaced"
    return ViewFrames(q[keep], [labels[i] for i in keep], length[keep], strain[keep],
                      force[keep], {k: (v[keep], u) for k, (v, u) in channels.items()}, note)


def _require(ds: xr.Dataset, names: Sequence[str], where: str) -> None:
    for name in names:
        if name not in ds:
            raise InputError(format_problem(where, name, "the results must hold this variable "
                                            "(a run_protocol Dataset does)", "missing"))


def from_dataset(model: Model, ds: xr.Dataset, *, where: str = "results") -> ViewFrames:
    """The frames of a ``run_protocol`` Dataset: every condition × frame, in order.

    Reads the variables ``q`` (…, coordinate), ``force`` and, when present, ``strain``,
    ``length`` (…, element) and ``measure`` (…, channel) by name; every other dimension
    (condition axes, ``frame``) is a frame of the view. Absent lengths and strains are
    those of the drawn paths (the model's slack lengths), as a sweep's store has none.
    """
    _require(ds, ("q", "force"), where)
    q_da = ds["q"].sel(coordinate=list(model.coordinate_names))
    frame_dims = [str(d) for d in q_da.dims if d not in _ITEM_DIMS]
    stacked = q_da.stack(view=frame_dims).transpose("view", "coordinate")
    q = np.asarray(stacked.values, float)
    labels = [_label(frame_dims, key, ds) for key in stacked["view"].values]

    def per_element(name: str) -> NDArray[np.float64]:
        da = ds[name].sel(element=list(model.element_names))
        return np.asarray(da.stack(view=frame_dims).transpose("view", "element").values, float)

    drawn = _element_values(model, q) if not {"length", "strain"} <= set(ds) else {}
    length = per_element("length") if "length" in ds else drawn["length"]
    strain = per_element("strain") if "strain" in ds else drawn["strain"]
    force = per_element("force")
    channels = _coordinate_channels(model, q)
    if "measure" in ds and ds.sizes.get("channel", 0):
        units = dict(zip(model.structure.measure_channels, model.structure.measure_units,
                         strict=True))
        m = ds["measure"].stack(view=frame_dims).transpose("view", "channel")
        for j, name in enumerate(m["channel"].values):
            channels[str(name)] = _display(np.asarray(m.values[:, j], float),
                                           units.get(str(name), ""))
    return _pick(len(q), q, labels, length, strain, force, channels)


def _label(dims: Sequence[str], key: Any, ds: xr.Dataset) -> str:
    key = key if isinstance(key, tuple) else (key,)
    parts = []
    for dim, value in zip(dims, key, strict=True):
        if dim == "frame" and "step" in ds.coords:
            inc = int(ds["increment"].values[value]) if "increment" in ds.coords else value
            parts.append(f"step {ds['step'].values[value]} {inc}")
        else:
            parts.append(f"{dim}={value}")
    return " · ".join(parts)


def from_poses(model: Model, q: NDArray[np.float64], *, labels: Sequence[str] | None = None,
               force: NDArray[np.float64] | None = None) -> ViewFrames:
    """Frames at given poses ``q`` (n, n_coords) rad/m; strains from the geometry.

    ``force`` (n, n_elements) N, when given, is shown as is; otherwise each element's force
    at its length (:func:`~ligsim.model.evaluate.evaluate_poses`).
    """
    q = np.atleast_2d(np.asarray(q, float))
    values = _element_values(model, q)
    n = len(q)
    labels = list(labels) if labels is not None else [f"pose {i}" for i in range(n)]
    if force is None:
        from ligsim.model.evaluate import evaluate_poses

        force = evaluate_poses(model, q)["force"].values
    f = np.asarray(force, float)
    return _pick(n, q, labels, values["length"], values["strain"], f,
                 _coordinate_channels(model, q))


def from_table(model: Model, path: str | Path) -> ViewFrames:
    """The frames of the ``results.csv`` that ``ligsim run`` writes (one row per frame).

    Columns ``q_<coordinate>_<deg|mm>``, ``strain_<element>_1``, ``force_<element>_N`` and
    ``measure_<channel>_<deg|mm>``; the columns before ``frame`` are the condition axes.
    """
    path = Path(path)
    table = pd.read_csv(path)
    where = str(path)
    s = model.structure
    cols = []
    for name, kind in zip(s.coordinate_names, s.coordinate_types, strict=True):
        unit = "deg" if kind == "rotation" else "mm"
        cols.append((f"q_{name}_{unit}", np.pi / 180 if unit == "deg" else 1e-3))
    cols_e = [f"{v}_{e}_{u}" for v, u in (("strain", "1"), ("force", "N"))
              for e in s.element_names]
    for col in [c for c, _ in cols] + cols_e:
        if col not in table.columns:
            raise InputError(format_problem(where, col, f"must be a column for model "
                                            f"{model.name}", "missing"))
    q = np.stack([table[c].to_numpy(float) * f for c, f in cols], axis=1)
    strain = table[[f"strain_{e}_1" for e in s.element_names]].to_numpy(float)
    force = table[[f"force_{e}_N" for e in s.element_names]].to_numpy(float)
    length = _element_values(model, q)["length"]
    axes = list(table.columns[:list(table.columns).index("frame")])
    labels = [" · ".join([f"{a}={row[a]}" for a in axes] +
                         [f"step {row['step']}" if "step" in table else f"frame {row['frame']}"])
              for _, row in table.iterrows()]
    channels = _coordinate_channels(model, q)
    for c in table.columns:
        if c.startswith("measure_"):
            name, unit = c[len("measure_"):].rsplit("_", 1)
            channels[name] = (table[c].to_numpy(float), unit)
    return _pick(len(q), q, labels, length, strain, force, dict(channels))
