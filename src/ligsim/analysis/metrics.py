"""Agreement statistics between model predictions and measured data.

Pure NumPy reductions over array-likes. ``axis`` is ``None`` (all values), an int or a tuple of
ints, as in NumPy; the result is a float for ``axis=None``, else an array of the remaining
dimensions. Results carry the unit of the inputs except :func:`nrmsd` and :func:`pearson_r`
(dimensionless). Nothing is dropped silently: non-finite values, mismatched shapes and
degenerate inputs raise :class:`MetricError` (a ``ValueError``).

References
----------
.. [S0] "A Pilot Validation Study of a Biomechanical Simulation Model for Rotational Ankle
   Injuries Using Robotic Cadaveric Testing", Foot Ankle Orthop., doi:10.1177/24730114251356497.
.. [S1] "Sensitivity of Model-Based Predictions of Post-TKA Kinematic Behavior to Residual
   Errors in Ultrasound-Based Knee Collateral Ligament Strain Assessment".
.. [S2] "A Robot-Driven Computational Model for Estimating Passive Ankle Torque with
   Subject-Specific Adaptation", eqs. (7)-(9).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ligsim._errors import LigError

__all__ = ["BlandAltman", "MetricError", "bland_altman", "correlation_band"]
__all__ += ["mad", "nrmsd", "pearson_r", "rmsd", "rmse"]

Axis = int | tuple[int, ...] | None
FloatOrArray = float | NDArray[np.float64]

# Per scheme: lowest r that has a band, inclusive upper bounds, band names.
_BANDS: dict[str, tuple[float, tuple[float, ...], tuple[str, ...]]] = {
    "seed000": (0.5, (0.75, 0.9, 1.0), ("moderate", "good", "excellent")),
    "seed001": (-1.0, (0.35, 0.67, 0.9, 1.0), ("weak", "moderate", "strong", "excellent")),
}


class MetricError(ValueError, LigError):
    """Inputs to an agreement statistic break a rule; messages read ``what: rule; got value``."""


@dataclass(frozen=True)
class BlandAltman:
    """Bland–Altman agreement of two methods, all in the unit of the inputs.

    Attributes
    ----------
    bias : float or ndarray
        Mean difference ``mean(a - b)``.
    sd : float or ndarray
        Sample standard deviation (``ddof=1``) of ``a - b``.
    lower, upper : float or ndarray
        Limits of agreement ``bias - z * sd`` and ``bias + z * sd``.
    """

    bias: FloatOrArray
    sd: FloatOrArray
    lower: FloatOrArray
    upper: FloatOrArray


def _at(idx: tuple[int, ...]) -> str:
    """Describe where a bad value sits, or nothing for a scalar."""
    return "" if not idx else f" at index {idx[0] if len(idx) == 1 else idx}"


def _first(mask: NDArray[np.bool_]) -> tuple[int, ...]:
    """Index of the first True of ``mask``, as a tuple of ints."""
    return tuple(int(i) for i in np.unravel_index(int(np.argmax(mask)), mask.shape))


def _finite(x: ArrayLike, name: str) -> NDArray[np.float64]:
    """Convert ``x`` to float64 and reject non-real or non-finite values."""
    if np.iscomplexobj(x):
        raise MetricError(f"{name}: must be real; got complex values")
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        msg = f"{name}: must be an array-like of real numbers; got {type(x).__name__}"
        raise MetricError(msg) from exc
    bad = ~np.isfinite(arr)
    if bad.any():
        idx = _first(bad)
        raise MetricError(f"{name}: must be finite; got {float(arr[idx])}{_at(idx)}")
    return arr


def _pair(
    a: ArrayLike, b: ArrayLike, names: tuple[str, str], axis: Axis, *, min_n: int, func: str
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Validate two same-shape finite inputs with at least ``min_n`` values per reduction."""
    (na, nb), x, y = names, _finite(a, names[0]), _finite(b, names[1])
    if x.shape != y.shape:
        raise MetricError(f"{na} and {nb}: must have the same shape; got {x.shape} and {y.shape}")
    axes = () if axis is None else (axis,) if isinstance(axis, int) else tuple(axis)
    if any(not -x.ndim <= ax < x.ndim for ax in axes):
        raise MetricError(f"axis: must be None or in range(-{x.ndim}, {x.ndim}); got {axis}")
    n = x.size if axis is None else math.prod(x.shape[ax] for ax in axes)
    if n < min_n:
        raise MetricError(f"{na}: {func} needs at least {min_n} value(s) along axis; got {n}")
    return x, y


def _out(value: Any) -> FloatOrArray:
    """Return a Python float for a 0-d result, else a float64 array."""
    arr = np.asarray(value, dtype=np.float64)
    return float(arr) if arr.ndim == 0 else arr


def _rms(x: NDArray[np.float64], y: NDArray[np.float64], axis: Axis) -> FloatOrArray:
    return _out(np.sqrt(np.mean((x - y) ** 2, axis=axis)))


def rmse(model: ArrayLike, data: ArrayLike, *, axis: Axis = None) -> FloatOrArray:
    """Root-mean-square error ``sqrt(mean((model - data)**2))``, in the unit of the inputs.

    Parameters
    ----------
    model, data : array_like
        Predicted and measured values of the same shape, e.g. ``(n_steps,)`` in rad or N.
    axis : None or int or tuple of int, optional
        Axis to reduce over; ``None`` reduces over all values.

    Returns
    -------
    float or ndarray
        RMSE >= 0, of the input shape without ``axis``.

    Examples
    --------
    >>> float(rmse([0.0, 0.0, 0.0, 0.0], [1.0, -1.0, 1.0, -1.0]))
    1.0
    """
    return _rms(*_pair(model, data, ("model", "data"), axis, min_n=1, func="rmse"), axis)


def rmsd(model: ArrayLike, data: ArrayLike, *, axis: Axis = None) -> FloatOrArray:
    """Root-mean-square deviation, eq. (8) of [S2]: ``sqrt(sum((m_i - e_i)**2) / n)``.

    The same quantity as :func:`rmse`, under the name [S2] uses; parameters and units as there.

    Examples
    --------
    >>> float(rmsd([1.0, 2.0, 3.0], [1.0, 2.0, 3.0]))
    0.0
    """
    return _rms(*_pair(model, data, ("model", "data"), axis, min_n=1, func="rmsd"), axis)


def mad(model: ArrayLike, data: ArrayLike, *, axis: Axis = None) -> FloatOrArray:
    """Mean absolute deviation of model from data, eq. (7) of [S2]: ``sum(|m_i - e_i|) / n``.

    [S2] names it "mean average deviation (MAD)": the mean absolute *difference* of paired
    values (the mean absolute error), not the spread of one series about its mean or median.
    Parameters and units as in :func:`rmse`.

    Examples
    --------
    >>> float(mad([1.0, 2.0, 3.0], [2.0, 2.0, 5.0]))
    1.0
    """
    x, y = _pair(model, data, ("model", "data"), axis, min_n=1, func="mad")
    return _out(np.mean(np.abs(x - y), axis=axis))


def nrmsd(model: ArrayLike, data: ArrayLike, *, axis: Axis = None) -> FloatOrArray:
    """Range-normalised RMSD, eq. (9) of [S2]: ``RMSD / (max(data) - min(data))``.

    Returned as a dimensionless **fraction**, not percent: [S2] reports ``100 * nrmsd``.
    The range is that of the measured ``data`` along ``axis``. Parameters as in :func:`rmse`.

    Raises
    ------
    MetricError
        If the range of ``data`` is zero, which leaves the normalisation undefined.

    Examples
    --------
    >>> float(nrmsd([1.0, 2.0, 3.0, 4.0, 5.0], [0.0, 1.0, 2.0, 3.0, 4.0]))
    0.25
    """
    x, y = _pair(model, data, ("model", "data"), axis, min_n=1, func="nrmsd")
    span = np.ptp(y, axis=axis)
    if (zero := np.asarray(span == 0.0)).any():
        raise MetricError(
            f"data: must have a nonzero range (max - min) for nrmsd; got 0.0{_at(_first(zero))};"
            " use rmsd, or normalise by another scale"
        )
    return _out(_rms(x, y, axis) / span)


def pearson_r(model: ArrayLike, data: ArrayLike, *, axis: Axis = None) -> FloatOrArray:
    """Pearson product-moment correlation of model and data, dimensionless in [-1, 1].

    Parameters and returns as in :func:`rmse`; ``axis`` is the axis to correlate along
    (``None`` treats all values as one series), with at least 2 values along it.

    Raises
    ------
    MetricError
        If a series is constant: its variance is zero and ``r`` is undefined.

    Examples
    --------
    >>> float(pearson_r([1.0, 2.0, 3.0], [2.0, 4.0, 6.0]))
    1.0
    """
    x, y = _pair(model, data, ("model", "data"), axis, min_n=2, func="pearson_r")
    for name, arr in (("model", x), ("data", y)):
        if (flat := np.asarray(np.ptp(arr, axis=axis) == 0.0)).any():
            raise MetricError(
                f"{name}: must not be constant for pearson_r (zero variance leaves r undefined);"
                f" got a constant series{_at(_first(flat))}"
            )
    xm = x - np.mean(x, axis=axis, keepdims=True)
    ym = y - np.mean(y, axis=axis, keepdims=True)
    r = np.sum(xm * ym, axis=axis) / np.sqrt(np.sum(xm**2, axis=axis) * np.sum(ym**2, axis=axis))
    return _out(np.clip(r, -1.0, 1.0))


def bland_altman(a: ArrayLike, b: ArrayLike, *, axis: Axis = None, z: float = 1.96) -> BlandAltman:
    """Bland–Altman bias and limits of agreement of method ``a`` against method ``b``.

    Parameters
    ----------
    a, b : array_like
        Paired measurements of one quantity, same shape, at least 2 pairs along ``axis``.
    axis : None or int or tuple of int, optional
        Axis of the pairs; ``None`` uses all values.
    z : float, optional
        Multiple of the SD for the limits; 1.96 gives 95 % limits for normal differences.

    Returns
    -------
    BlandAltman
        ``bias = mean(a - b)`` (positive when ``a`` reads higher), ``sd`` of ``a - b`` with
        ``ddof=1`` and ``lower, upper = bias -/+ z * sd``, in the unit of the inputs.

    Examples
    --------
    >>> ba = bland_altman([10.0, 12.0, 14.0], [9.0, 12.0, 12.0])
    >>> float(ba.bias), float(ba.sd), round(float(ba.lower), 2), round(float(ba.upper), 2)
    (1.0, 1.0, -0.96, 2.96)
    """
    if isinstance(z, bool) or not isinstance(z, numbers.Real) or not (math.isfinite(z) and z > 0):
        raise MetricError(f"z: must be a finite number > 0; got {z!r}")
    x, y = _pair(a, b, ("a", "b"), axis, min_n=2, func="bland_altman")
    bias, sd = np.mean(x - y, axis=axis), np.std(x - y, axis=axis, ddof=1)
    lower, upper = bias - z * sd, bias + z * sd
    return BlandAltman(bias=_out(bias), sd=_out(sd), lower=_out(lower), upper=_out(upper))


def correlation_band(
    r: ArrayLike, *, scheme: Literal["seed000", "seed001"]
) -> str | NDArray[np.str_]:
    """Verbal band of a correlation coefficient under a published scheme.

    ``"seed000"``, [S0]: "Values between 0.5 and 0.75, 0.75 and 0.9, and greater than 0.9 are
    classified as moderate, good, and excellent reliability, respectively." The shared
    endpoints are read upper-inclusive, as "greater than 0.9" forces at 0.9: ``0.5 <= r <=
    0.75`` moderate, ``0.75 < r <= 0.9`` good, ``0.9 < r`` excellent. [S0] names no band
    below 0.5, so such ``r`` raise.

    ``"seed001"``, [S1]: "ρ categorized as ρ ≤ 0.35, 0.35 < ρ ≤ 0.67, 0.67 < ρ ≤ 0.9, 0.9 < ρ
    to be weak, moderate, strong or excellent correlations": ``r <= 0.35`` weak (negative
    ``r`` included, as written), ``0.35 < r <= 0.67`` moderate, ``0.67 < r <= 0.9`` strong,
    ``0.9 < r`` excellent. Both schemes band the signed ``r``, not ``|r|``, as the papers do.

    Parameters
    ----------
    r : float or array_like
        Correlation coefficients in [-1, 1], any shape.
    scheme : {"seed000", "seed001"}
        Which paper's bands to use; required, as the two schemes disagree.

    Returns
    -------
    str or ndarray of str
        The band name for a scalar ``r``, else an array of names of the shape of ``r``.

    Examples
    --------
    >>> correlation_band(0.9, scheme="seed000"), correlation_band(0.9, scheme="seed001")
    ('good', 'strong')
    >>> correlation_band([-0.2, 0.5, 0.95], scheme="seed001").tolist()
    ['weak', 'moderate', 'excellent']
    """
    if scheme not in _BANDS:
        raise MetricError(f"scheme: must be one of 'seed000', 'seed001'; got {scheme!r}")
    arr = _finite(r, "r")
    if (outside := (arr < -1.0) | (arr > 1.0)).any():
        idx = _first(outside)
        raise MetricError(f"r: must be in [-1, 1]; got {float(arr[idx])}{_at(idx)}")
    floor, uppers, names = _BANDS[scheme]
    if (below := arr < floor).any():
        idx = _first(below)
        raise MetricError(
            f"r: scheme {scheme!r} names no band below {floor}; got {float(arr[idx])}{_at(idx)};"
            " use scheme='seed001' to band the full range [-1, 1]"
        )
    bands = np.asarray(names)[np.searchsorted(uppers, arr, side="left")]
    return str(bands) if bands.ndim == 0 else bands
