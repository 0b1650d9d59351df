"""Calibration of model parameters against data, with exact gradients through equilibria.

``calibrate`` is the functional core: parameters by dotted path with bounds, a residual
function of the SI parameter dict (pure JAX; it may call the equilibrium solver, whose
implicit derivatives make the gradient exact), SciPy's SLSQP (or any bounded method) on the
bound-normalised parameters, and an identifiability report from the singular values of the
residual Jacobian. ``Calibrator`` is the estimator shell.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
import scipy.optimize
from numpy.typing import NDArray

from ligsim._errors import ConvergenceError, ModelError
from ligsim.model.model import Model
from ligsim.solvers.equilibrium import with_parameters

__all__ = ["CalibrationResult", "Calibrator", "Parameter", "calibrate"]

Residuals = Callable[[Mapping[str, Any]], Any]


@dataclass(frozen=True)
class Parameter:
    """A scalar model parameter to identify, by dotted path, with SI bounds.

    Attributes
    ----------
    path : str
        Dotted model path, e.g. ``"elements.ATFL.law.stiffness"``.
    lower, upper : float
        Bounds in SI units (N, m, rad, ...).
    nominal : float, optional
        Starting value (SI); the model's current value when omitted.
    """

    path: str
    lower: float
    upper: float
    nominal: float | None = None

    def __post_init__(self) -> None:
        if not (np.isfinite(self.lower) and np.isfinite(self.upper) and self.lower < self.upper):
            raise ModelError(f"Parameter {self.path}: bounds must be finite with lower < upper; "
                             f"got [{self.lower}, {self.upper}]")


@dataclass(frozen=True)
class CalibrationResult:
    """What a calibration found.

    Attributes
    ----------
    params_ : dict of str to float
        Identified SI values by path.
    model_ : Model
        The model with the identified values.
    result_ : scipy.optimize.OptimizeResult
    rmse_ : float
        Root-mean-square residual at the optimum (residual units).
    singular_values_ : ndarray
        Of the residual Jacobian in bound-normalised parameters, largest first.
    identifiable_ : dict of str to bool
        Whether each parameter lies outside the near-null space of that Jacobian.
    cov_ : ndarray
        Gauss–Newton covariance of the SI parameters, ``s² (JᵀJ)⁻¹`` (pseudo-inverse).
    """

    params_: dict[str, float]
    model_: Model
    result_: Any
    rmse_: float
    singular_values_: NDArray[np.float64]
    identifiable_: dict[str, bool]
    cov_: NDArray[np.float64]
    #: RMSE at each loss evaluation of the optimiser.
    history_: list[float] = field(default_factory=list)


def _check(model: Model, parameters: Sequence[Parameter]) -> np.ndarray:
    start = []
    for p in parameters:
        loc = model.location(p.path)
        if np.size(model.params[loc.key][loc.index]) != 1:
            raise ModelError(f"{model.source}: {p.path}: calibration parameters must be scalars; "
                             "name one component")
        value = float(model.si_value(p.path)) if p.nominal is None else p.nominal
        if not p.lower <= value <= p.upper:
            raise ModelError(f"{model.source}: {p.path}: start must lie within "
                             f"[{p.lower:g}, {p.upper:g}]; got {value:g}")
        start.append(value)
    return np.asarray(start)


def calibrate(
    model: Model,
    parameters: Sequence[Parameter],
    residuals: Residuals,
    *,
    method: str = "SLSQP",
    max_iter: int = 200,
    tol: float = 1e-12,
    progress: Callable[[int, int, str], None] | None = None,
) -> CalibrationResult:
    """Minimise the mean square of ``residuals(params)`` over ``parameters``.

    Parameters
    ----------
    model : Model
    parameters : sequence of Parameter
    residuals : callable
        ``params (dict of SI arrays) -> r (m,)``, pure JAX (model minus data, in any unit).
    method : str
        A bounded :func:`scipy.optimize.minimize` method; SLSQP by default.
    max_iter : int
    tol : float
        Optimiser tolerance on the loss.
    progress : callable, optional
        ``progress(iteration, max_iter, text)``.

    Returns
    -------
    CalibrationResult
    """
    paths = [p.path for p in parameters]
    lower = np.array([p.lower for p in parameters])
    span = np.array([p.upper for p in parameters]) - lower
    start = _check(model, parameters)

    def r_of_u(u):
        return jnp.ravel(residuals(with_parameters(model, paths, lower + span * u)))

    # Normalise by the starting loss so that ``tol`` is relative, whatever the data's unit.
    u0 = (start - lower) / span
    scale = float(jnp.mean(r_of_u(jnp.asarray(u0)) ** 2)) or 1.0

    def loss(u):
        return jnp.mean(r_of_u(u) ** 2) / scale

    value_and_grad = jax.jit(jax.value_and_grad(loss))
    history: list[float] = []

    def fun(u):
        v, g = value_and_grad(jnp.asarray(u))
        if not np.isfinite(v):
            raise ConvergenceError("calibrate: the residuals became NaN or infinite "
                                   "(an equilibrium failed to converge?)")
        history.append(float(np.sqrt(v * scale)))
        if progress:
            progress(len(history), max_iter, f"rmse {history[-1]:.4g}")
        return float(v), np.asarray(g)

    result = scipy.optimize.minimize(fun, u0, jac=True, method=method,
                                     bounds=[(0.0, 1.0)] * len(parameters),
                                     options={"maxiter": max_iter, "ftol": tol})
    u = np.clip(result.x, 0.0, 1.0)
    theta = lower + span * u
    jac = np.asarray(jax.jacfwd(r_of_u)(jnp.asarray(u)))
    r = np.asarray(r_of_u(jnp.asarray(u)))
    return _result(model, parameters, theta, span, jac, r, result, history)


def _result(model, parameters, theta, span, jac, r, result, history) -> CalibrationResult:
    sv = np.linalg.svd(jac, compute_uv=False) if jac.size else np.zeros(0)
    _, _, vt = np.linalg.svd(jac, full_matrices=True) if jac.size else (None, None, np.eye(0))
    # A parameter is unidentifiable when it loads on directions whose singular value is
    # below 1e-6 of the largest: the data cannot tell it apart.
    weak = sv < 1e-6 * (sv[0] if sv.size else 1.0)
    null = vt[len(sv):] if len(sv) < vt.shape[0] else np.zeros((0, vt.shape[1]))
    null = np.vstack([null, vt[: len(sv)][weak]])
    identifiable = {p.path: bool(np.all(np.abs(null[:, i]) < 0.5)) for i, p in
                    enumerate(parameters)}
    dof = max(r.size - len(parameters), 1)
    j_si = jac / span[None, :]
    cov = (r @ r / dof) * np.linalg.pinv(j_si.T @ j_si)
    values = {p.path: float(v) for p, v in zip(parameters, theta, strict=True)}
    changes = {p.path: v / model.location(p.path).scale for p, v in
               zip(parameters, theta, strict=True)}
    return CalibrationResult(params_=values, model_=model.replace(changes), result_=result,
                             rmse_=float(np.sqrt(np.mean(r**2))) if r.size else 0.0,
                             singular_values_=sv, identifiable_=identifiable, cov_=cov,
                             history_=history)


class Calibrator:
    """Estimator shell over :func:`calibrate`: ``Calibrator(parameters).fit(model, residuals)``.

    Parameters
    ----------
    parameters : sequence of Parameter
    method : str
        SciPy method (SLSQP by default).
    max_iter : int
    """

    def __init__(self, parameters: Sequence[Parameter], *, method: str = "SLSQP",
                 max_iter: int = 200) -> None:
        self.parameters = list(parameters)
        self.method = method
        self.max_iter = max_iter

    def get_params(self) -> dict[str, Any]:
        """Constructor arguments, for cloning."""
        return {"parameters": self.parameters, "method": self.method, "max_iter": self.max_iter}

    def clone(self) -> Calibrator:
        """An unfitted copy with the same arguments."""
        params = self.get_params()
        return Calibrator(params.pop("parameters"), **params)

    def fit(self, model: Model, residuals: Residuals) -> Calibrator:
        """Identify the parameters; sets ``params_``, ``model_``, ``result_``, ``cov_``."""
        found = calibrate(model, self.parameters, residuals, method=self.method,
                          max_iter=self.max_iter)
        self.params_, self.model_, self.result_ = found.params_, found.model_, found.result_
        self.cov_, self.rmse_ = found.cov_, found.rmse_
        self.identifiable_ = found.identifiable_
        return self

