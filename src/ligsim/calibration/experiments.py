"""What a calibration compares with data: protocol experiments and function experiments.

Every experiment predicts a vector of observations from the SI parameter values and holds
the measured values beside it, with a channel label per observation (for per-channel RMSE
and Pearson r), a ``sigma`` (residuals are divided by it) and a ``weight`` (residuals are
multiplied by it): residual ``= (prediction - data) / sigma * weight``.

* :class:`ProtocolExperiment`: a protocol (ProtocolSpec document) plus a measured table
  whose rows name a step (its last frame is compared), the condition labels, a variable
  (``measure``, ``q`` or ``force``), a channel (measure channel, coordinate or element
  name) and the SI ``value``. The protocol is run by :func:`ligsim.protocols.run_protocol`
  on the model with the values set; its derivatives are the implicit ones of
  :func:`ligsim.protocol_derivatives` (chained through load-to-limit steps). Forward
  differences remain only where that function refuses: a parameter that is a load or a
  coordinate value (the protocol's steps set those), or a frame whose equilibrium does
  not converge at its tight tolerance (see :mod:`ligsim.calibration.core`).
* :class:`FunctionExperiment`: a pure-JAX prediction function of the SI params dict, for a
  study whose solve sequence is not a protocol (the SER end-of-ramp equilibria). Its
  derivatives are exact (``jax.jacfwd`` through the solver's implicit derivatives). With
  ``jacobian=True`` the function is instead a plain NumPy function of the SI parameter
  values returning ``(prediction, d prediction / d values)``: a solve sequence that keeps
  its own continuation state and computes its own implicit derivatives (the knee squat).
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from ligsim._errors import ModelError

__all__ = ["FunctionExperiment", "ProtocolExperiment", "batch_equilibrium"]

VARIABLES = {"measure": "channel", "q": "coordinate", "force": "element"}


def _vector(value: Any, n: int, what: str, name: str) -> NDArray[np.float64]:
    out = np.broadcast_to(np.asarray(1.0 if value is None else value, dtype=float), (n,))
    if not np.all(np.isfinite(out)) or (what == "sigma" and np.any(out <= 0)):
        raise ModelError(f"experiment {name}: {what}: must be finite"
                         + (" and > 0" if what == "sigma" else "") + f"; got {value}")
    return np.array(out)


@dataclass(frozen=True, eq=False)
class FunctionExperiment:
    """Observations predicted by a function of the SI parameters.

    Attributes
    ----------
    predict : callable
        Pure JAX ``params (dict of SI arrays) -> prediction (n,)`` or ``(prediction,
        status)`` (status: an integer, 0 when every equilibrium converged). With
        ``jacobian=True``: NumPy ``values (n_parameters,) SI -> (prediction (n,),
        jacobian (n, n_parameters))``.
    data : array-like, shape (n,)
        Measured values, in the prediction's unit.
    channels : sequence of str, optional
        Channel label of each observation (one channel ``name`` by default).
    sigma, weight : float or array-like (n,), optional
        Residual ``(prediction - data) / sigma * weight``; 1 by default.
    name : str
    jacobian : bool
        Whether ``predict`` is a NumPy function of the values that returns its Jacobian.
    source : str, optional
        The data file, hashed into the fitted model's provenance.
    """

    predict: Callable[..., Any]
    data: Any
    channels: Sequence[str] | None = None
    sigma: Any = None
    weight: Any = None
    name: str = "experiment"
    jacobian: bool = False
    source: str | None = None
    y: NDArray[np.float64] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        y = np.asarray(self.data, dtype=float).ravel()
        object.__setattr__(self, "y", y)
        object.__setattr__(self, "sigma", _vector(self.sigma, y.size, "sigma", self.name))
        object.__setattr__(self, "weight", _vector(self.weight, y.size, "weight", self.name))
        chans = [self.name] * y.size if self.channels is None else [str(c) for c in
                                                                     self.channels]
        if len(chans) != y.size:
            raise ModelError(f"experiment {self.name}: channels: must label each of the "
                             f"{y.size} observations; got {len(chans)}")
        object.__setattr__(self, "channels", chans)

    def data_hash(self) -> str:
        """SHA-256 of the data file (``source``) or else of the data values."""
        return _sha256(self.source, self.y)


@dataclass(frozen=True, eq=False)
class ProtocolExperiment:
    """A protocol plus the measured table it is compared with.

    Attributes
    ----------
    protocol : ProtocolSpec or mapping
        The protocol document.
    table : DataFrame
        One row per observation: ``step`` (its last frame), a column per condition axis of
        the protocol (its label), ``channel``, ``value`` (SI), and optionally ``variable``
        (``measure`` by default; or ``q``, ``force``), ``sigma`` and ``weight``.
    name : str
    source : str, optional
        The data file, hashed into the fitted model's provenance.
    """

    protocol: Any
    table: pd.DataFrame
    name: str = "protocol"
    source: str | None = None

    def __post_init__(self) -> None:
        missing = [c for c in ("step", "channel", "value") if c not in self.table.columns]
        if missing:
            raise ModelError(f"experiment {self.name}: table: must have columns step, "
                             f"channel, value; missing {missing}")
        variables = set(self.table.get("variable", pd.Series(["measure"])))
        if not variables <= set(VARIABLES):
            raise ModelError(f"experiment {self.name}: variable: must be one of "
                             f"{sorted(VARIABLES)}; got {sorted(variables - set(VARIABLES))}")

    @property
    def y(self) -> NDArray[np.float64]:
        """Measured values (SI), shape (n,)."""
        return self.table["value"].to_numpy(float)

    @property
    def sigma(self) -> NDArray[np.float64]:
        """Per-observation sigma (1 without a ``sigma`` column)."""
        return _vector(self.table.get("sigma"), len(self.table), "sigma", self.name)

    @property
    def weight(self) -> NDArray[np.float64]:
        """Per-observation weight (1 without a ``weight`` column)."""
        return _vector(self.table.get("weight"), len(self.table), "weight", self.name)

    @property
    def channels(self) -> list[str]:
        """Channel label per observation."""
        return [str(c) for c in self.table["channel"]]

    def _rows(self, ds: Any) -> list[Any]:
        """The table's rows picked from a protocol Dataset ``ds`` (run or derivatives)."""
        steps = np.asarray(ds["step"].values).astype(str)
        out = []
        for _, row in self.table.iterrows():
            var = str(row.get("variable", "measure")) if "variable" in row else "measure"
            frames = np.flatnonzero(steps == str(row["step"]))
            if not frames.size:
                raise ModelError(f"experiment {self.name}: step: no step {row['step']!r} in "
                                 "the protocol")
            sel = {d: row[d] for d in ds[var].dims if d in row.index}
            value = ds[var].sel({VARIABLES[var]: row["channel"], **sel})
            out.append(np.asarray(value.isel(frame=int(frames[-1])).values, dtype=float))
        return out

    def predict_model(self, model: Any) -> NDArray[np.float64]:
        """The protocol's predictions of the table's rows on ``model`` (SI), shape (n,)."""
        from ligsim.protocols import run_protocol

        ds = run_protocol(model, self.protocol, on_fail="flag")
        return np.asarray([float(v) for v in self._rows(ds)])

    def derivatives_model(self, model: Any, paths: Sequence[str]) -> NDArray[np.float64]:
        """Implicit derivatives of the predictions in SI ``paths`` on ``model``.

        Returns
        -------
        ndarray, shape (n, n_components)
            ``d prediction / d value``, one column per number of the paths (a vector path
            gives one column per component), from :func:`ligsim.protocol_derivatives`.

        Raises
        ------
        ProtocolError
            When a path is a load or coordinate value (the protocol sets those).
        ConvergenceError
            When a frame does not converge at the derivatives' tolerance.
        """
        from ligsim.protocols import protocol_derivatives

        ds = protocol_derivatives(model, self.protocol, list(paths))
        return np.stack(self._rows(ds))

    def data_hash(self) -> str:
        """SHA-256 of the data file (``source``) or else of the table's values."""
        return _sha256(self.source, self.y)


def _sha256(source: str | None, values: np.ndarray) -> str:
    if source is not None:
        try:
            with open(source, "rb") as fh:
                return hashlib.sha256(fh.read()).hexdigest()
        except OSError:
            pass
    return hashlib.sha256(np.ascontiguousarray(values).tobytes()).hexdigest()


def channel_statistics(experiments: Sequence[Any], predictions: Sequence[np.ndarray]
                       ) -> pd.DataFrame:
    """Per experiment and channel: n, RMSE (prediction unit) and Pearson r.

    Pearson r is NaN with fewer than 3 observations or a constant side.
    """
    rows = []
    for ex, pred in zip(experiments, predictions, strict=True):
        chans = np.asarray(ex.channels)
        for ch in dict.fromkeys(chans):
            m = chans == ch
            a, b = np.asarray(pred)[m], ex.y[m]
            r = (float(np.corrcoef(a, b)[0, 1]) if a.size >= 3 and np.ptp(a) > 0
                 and np.ptp(b) > 0 else float("nan"))
            rows.append({"experiment": ex.name, "channel": str(ch), "n": int(a.size),
                         "rmse": float(np.sqrt(np.mean((a - b) ** 2))), "pearson_r": r})
    return pd.DataFrame(rows, columns=["experiment", "channel", "n", "rmse", "pearson_r"])


def provenance(model: Any, experiments: Sequence[Any], method: str,
               extra: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The ``fit`` metadata of a fitted model: nominal hash, method, date, data hashes."""
    import datetime

    return {"nominal_model_hash": model.hash, "method": method,
            "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "data_sha256": {ex.name: ex.data_hash() for ex in experiments},
            **(extra or {})}


def batch_equilibrium(model: Any, *, prescribed: Mapping[str, Any] | None = None,
                      loads: Mapping[str, Any] | None = None, options: Any = None
                      ) -> Callable[[Mapping[str, Any]], dict[str, Any]]:
    """A batch of conditions' equilibria as a pure JAX function of the SI params dict.

    The building block of a :class:`FunctionExperiment` whose conditions are solved
    together, each condition with its own iterates, as in :func:`ligsim.solve_equilibrium`,
    so the equilibria equal that function's.
    ``prescribed`` (rad, m) and ``loads`` (N, N·m) as in :func:`ligsim.solve_equilibrium`;
    derivatives in the params by the implicit function theorem.

    Returns
    -------
    callable
        ``params -> dict`` with ``q``, ``lengths``, ``forces``, ``measures``, ``reactions``,
        ``status``, ... each with a leading axis of the conditions.
    """
    from ligsim.solvers.equilibrium import SolverOptions, condition_arrays, solve_batch

    arrays = condition_arrays(model, prescribed, loads, None)
    opts = SolverOptions() if options is None else options
    structure = model.structure

    def solve(params: Mapping[str, Any]) -> dict[str, Any]:
        return solve_batch(structure, opts, params, *arrays)

    return solve
