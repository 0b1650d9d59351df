"""``view.html`` of each reference study: which model and frames ``reproduce`` shows.

:func:`write_study_view` is the one hook the study runner calls after a study's tables and
figures: ``write_study_view(name, result, out_dir)``. Each adapter turns the study's
``StudyResult.scene`` (the models and solved frames it exposes) into a model and
:class:`ViewFrames`; a study without an adapter or a scene gets no view.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ligsim.model.model import Model
from ligsim.viewer.frames import ViewFrames, from_dataset, from_poses

__all__ = ["ADAPTERS", "envelope_samples", "write_study_view"]


def _ankle_torque(result: dict[str, Any]) -> tuple[Model, ViewFrames, str]:
    """The robot's three sweeps (dp, then ie, then aa) at knee 90°, one frame per 2°."""
    from ligsim.studies.ankle_torque import _poses

    model = result["model"]
    q, labels, force = [], [], []
    for dof, ds in result["sweeps"].items():
        keep = np.arange(0, ds.sizes["pose"], 2)
        angles = np.stack([ds[f"{d}_deg"].values[keep] for d in ("dp", "ie", "aa")], axis=1)
        q.append(_poses(model, np.radians(angles)))
        force.append(ds["force"].sel(element=list(model.element_names)).values[keep])
        labels += [f"{dof} sweep · {dof} {a:.0f} deg" for a in ds[f"{dof}_deg"].values[keep]]
    frames = from_poses(model, np.concatenate(q), labels=labels, force=np.concatenate(force))
    return model, frames, "force"


def _knee_tka(result: dict[str, Any]) -> tuple[Model, ViewFrames, str]:
    """The balanced knee's squat (first variant): every solved frame."""
    variant = "balanced" if "balanced" in result["squats"] else next(iter(result["squats"]))
    sq = result["squats"][variant]
    model = sq.model
    base = from_poses(model, sq.out["q"], force=sq.out["force"],
                      labels=[f"{variant} squat · flexion {f:.1f} deg"
                              for f in np.degrees(sq.flexion)])
    slack = np.asarray(sq.out["slack_length"])
    strain = np.where(slack > 0, sq.out["length"] / np.where(slack > 0, slack, 1.0) - 1.0,
                      np.nan)
    channels = dict(base.channels)
    for i, name in enumerate(getattr(_tka(), "CONTACTS", ())):
        channels[f"{name} contact"] = (np.asarray(sq.out["contact"])[:, i], "N")
    frames = ViewFrames(base.q, base.labels, np.asarray(sq.out["length"]), strain,
                        base.force, channels, base.note)
    return model, frames, "strain"


def _tka():
    from ligsim.studies import knee_tka

    return knee_tka


def _ankle_ser(result: dict[str, Any]) -> tuple[Model, ViewFrames, str] | None:
    """The fitted model's protocol runs, SER stages one after another (when exposed)."""
    import xarray as xr

    runs, model = result.get("results"), result.get("model")
    if not runs or model is None:
        return None
    ds = xr.concat(list(runs.values()), dim="stage").assign_coords(stage=list(runs))
    return model, from_dataset(model, ds), "strain"


def envelope_samples(factor: NDArray[np.float64], score: NDArray[np.float64],
                     what: str) -> dict[str, int]:
    """Three samples of a sweep to show: its middle and the two ends of ``score``.

    The middle is the sample nearest the mean of the sampled factors in z-scores (factor
    minus its mean, over its standard deviation); the ends are the samples with the lowest
    and highest ``score`` (one value per sample, e.g. an output's mean over the frames).

    Returns
    -------
    dict
        Label (e.g. ``"lowest <what>"``) -> sample index, in display order.
    """
    factor = np.asarray(factor, float)
    spread = factor.std(axis=0)
    z = (factor - factor.mean(axis=0)) / np.where(spread > 0, spread, 1.0)
    return {"middle of the factors": int(np.argmin((z ** 2).sum(axis=1))),
            f"lowest {what}": int(np.nanargmin(score)),
            f"highest {what}": int(np.nanargmax(score))}


def _sweep(scene: dict[str, Any]) -> tuple[Model, ViewFrames, str]:
    """A sweep's envelope: the samples :func:`envelope_samples` picks, every frame of each.

    ``scene``: ``model``, ``sweep`` (the store: ``q``, ``force``, ``factor`` by sample),
    ``score`` (values per sample) and ``score_name``.
    """
    model, ds = scene["model"], scene["sweep"]
    factors = ds["factor"].values
    picks = envelope_samples(factors, np.asarray(scene["score"]), scene["score_name"])
    names = [str(p) for p in ds["parameter"].values]
    labels = [f"{i} ({what}: "
              + ", ".join(f"{n} {v:.3g}" for n, v in zip(names, factors[i], strict=True)) + ")"
              for what, i in picks.items()]
    keep = [v for v in ("q", "force", "measure") if v in ds]
    chosen = ds[keep].isel(sample=list(picks.values())).compute()
    return model, from_dataset(model, chosen.assign_coords(sample=labels)), "strain"


#: Study name -> adapter(result) -> (model, frames, colour variable) or None.
ADAPTERS: dict[str, Callable[[Any], tuple[Model, ViewFrames, str] | None]] = {
    "ankle-torque": _ankle_torque, "knee-tka": _knee_tka, "ankle-ser": _ankle_ser,
    "knee-tka-sobol": _sweep, "ankle-ser-sobol": _sweep}


def write_study_view(name: str, result: Any, out_dir: str | Path) -> Path | None:
    """Write ``out_dir/view.html`` for study ``name`` from its result; None without adapter.

    Needs plotly (extra ``[view]``); without it nothing is written.
    """
    from importlib.util import find_spec

    if name not in ADAPTERS or find_spec("plotly") is None:
        return None
    scene = getattr(result, "scene", result)  # a StudyResult, or a bare scene mapping
    if not scene:
        return None
    made = ADAPTERS[name](scene)
    if made is None:
        return None
    model, frames, color_by = made
    from ligsim.viewer import write_view

    return write_view(out_dir, model, frames, color_by=color_by,
                      title=f"{name}: {model.name}, paths coloured by {color_by}")
