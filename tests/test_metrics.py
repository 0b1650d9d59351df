"""Tests of ligsim.analysis.metrics: hand values, identities, scipy agreement, bands, errors."""

from __future__ import annotations

import dataclasses
import doctest
import math
import re
from contextlib import AbstractContextManager

import numpy as np
import pytest
from scipy import stats

from ligsim._errors import LigError
from ligsim.analysis import metrics
from ligsim.analysis.metrics import (
    BlandAltman,
    MetricError,
    bland_altman,
    correlation_band,
    mad,
    nrmsd,
    pearson_r,
    rmsd,
    rmse,
)

PAIR_FUNCS = [rmse, rmsd, mad, nrmsd, pearson_r]


def _raises(message: str) -> AbstractContextManager[pytest.ExceptionInfo[MetricError]]:
    """Expect a MetricError whose whole message is exactly ``message``."""
    return pytest.raises(MetricError, match=f"^{re.escape(message)}$")


# ── hand-computed values ─────────────────────────────────────────────────────


def test_rmse_hand_value():
    # Residuals 0, 0, 2 -> sqrt(4 / 3).
    assert rmse([1.0, 2.0, 3.0], [1.0, 2.0, 5.0]) == pytest.approx(math.sqrt(4.0 / 3.0), rel=1e-15)
    assert rmse([0, 0, 0, 0], [1, -1, 1, -1]) == 1.0


def test_mad_is_mean_absolute_difference_of_pairs():
    # Seed 002 eq. (7): sum |m_i - e_i| / n = (1 + 0 + 2) / 3.
    assert mad([1.0, 2.0, 3.0], [2.0, 2.0, 5.0]) == pytest.approx(1.0, rel=1e-15)
    # Not the spread of one series: a constant offset gives MAD == offset.
    assert mad([5.0, 6.0, 7.0], [3.0, 4.0, 5.0]) == pytest.approx(2.0, rel=1e-15)


def test_rmsd_hand_value():
    # Seed 002 eq. (8): sqrt((1 + 4 + 0 + 9) / 4).
    assert rmsd([1.0, 2.0, 3.0, 4.0], [0.0, 0.0, 3.0, 7.0]) == pytest.approx(
        math.sqrt(14.0 / 4.0), rel=1e-15
    )


def test_nrmsd_hand_value_is_a_fraction():
    # Unit residuals -> RMSD 1; data range 4 - 0 = 4 -> 0.25 (i.e. 25 %).
    assert nrmsd([1.0, 2.0, 3.0, 4.0, 5.0], [0.0, 1.0, 2.0, 3.0, 4.0]) == pytest.approx(0.25)


def test_nrmsd_normalises_by_the_range_of_data_not_model():
    model, data = [0.0, 10.0, 20.0], [1.0, 2.0, 3.0]
    assert nrmsd(model, data) == pytest.approx(rmsd(model, data) / 2.0, rel=1e-15)
    assert nrmsd(data, model) == pytest.approx(rmsd(model, data) / 20.0, rel=1e-15)


def test_pearson_hand_value():
    # x dev (-1, 0, 1); y dev (-7/3, -1/3, 8/3): sxy = 5, sxx = 2, syy = 114/9.
    expected = 5.0 / math.sqrt(2.0 * 114.0 / 9.0)
    assert pearson_r([1.0, 2.0, 3.0], [2.0, 4.0, 7.0]) == pytest.approx(expected, rel=1e-14)


def test_bland_altman_hand_values():
    # d = (1, 0, 2): bias 1, SD (ddof=1) sqrt((0 + 1 + 1) / 2) = 1.
    ba = bland_altman([10.0, 12.0, 14.0], [9.0, 12.0, 12.0])
    assert isinstance(ba, BlandAltman)
    assert ba.bias == pytest.approx(1.0, rel=1e-15)
    assert ba.sd == pytest.approx(1.0, rel=1e-15)
    assert ba.lower == pytest.approx(1.0 - 1.96, rel=1e-15)
    assert ba.upper == pytest.approx(1.0 + 1.96, rel=1e-15)


def test_bland_altman_z_keyword():
    ba = bland_altman([10.0, 12.0, 14.0], [9.0, 12.0, 12.0], z=2.576)
    assert (ba.lower, ba.upper) == pytest.approx((1.0 - 2.576, 1.0 + 2.576), rel=1e-15)


# ── identities ───────────────────────────────────────────────────────────────


def test_rmse_equals_rmsd_on_random_data():
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=(5, 40)), rng.normal(size=(5, 40))
    assert rmse(a, b) == rmsd(a, b)
    np.testing.assert_array_equal(rmse(a, b, axis=1), rmsd(a, b, axis=1))


def test_identical_arrays_have_zero_error():
    x = np.linspace(-3.0, 7.0, 11)
    assert rmse(x, x) == 0.0
    assert rmsd(x, x) == 0.0
    assert mad(x, x) == 0.0
    assert nrmsd(x, x) == 0.0


def test_mad_never_exceeds_rmse():
    rng = np.random.default_rng(1)
    a, b = rng.normal(size=100), rng.normal(size=100)
    assert mad(a, b) <= rmse(a, b)


@pytest.mark.parametrize(("slope", "expected"), [(2.5, 1.0), (1e-3, 1.0), (-4.0, -1.0)])
def test_pearson_of_linear_transform(slope, expected):
    x = np.random.default_rng(2).normal(size=50)
    assert pearson_r(x, slope * x + 3.0) == pytest.approx(expected, abs=1e-14)
    assert -1.0 <= pearson_r(x, slope * x + 3.0) <= 1.0


def test_pearson_is_symmetric():
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=30), rng.normal(size=30)
    assert pearson_r(a, b) == pytest.approx(pearson_r(b, a), rel=1e-14)


def test_bland_altman_bias_sign_is_a_minus_b():
    high, low = [11.0, 13.0, 15.0, 17.0], [10.0, 12.0, 14.0, 16.0]
    assert bland_altman(high, low).bias == pytest.approx(1.0)
    assert bland_altman(low, high).bias == pytest.approx(-1.0)
    ba = bland_altman(high, low)
    assert ba.sd == 0.0
    assert ba.lower == ba.upper == ba.bias


def test_bland_altman_is_frozen():
    ba = bland_altman([1.0, 2.0], [1.0, 3.0])
    with pytest.raises(dataclasses.FrozenInstanceError):
        ba.bias = 0.0  # type: ignore[misc]


# ── scipy agreement ──────────────────────────────────────────────────────────


@pytest.mark.parametrize("n", [2, 3, 10, 1000])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_pearson_matches_scipy(n, seed):
    rng = np.random.default_rng(seed)
    a = rng.normal(size=n)
    b = 0.3 * a + rng.normal(size=n)
    assert pearson_r(a, b) == pytest.approx(stats.pearsonr(a, b).statistic, rel=1e-12, abs=1e-15)


def test_pearson_matches_scipy_along_axis():
    rng = np.random.default_rng(4)
    a, b = rng.normal(size=(4, 25)), rng.normal(size=(4, 25))
    expected = [stats.pearsonr(a[i], b[i]).statistic for i in range(4)]
    np.testing.assert_allclose(pearson_r(a, b, axis=1), expected, rtol=1e-12)
    np.testing.assert_allclose(pearson_r(a.T, b.T, axis=0), expected, rtol=1e-12)
    np.testing.assert_allclose(pearson_r(a, b, axis=-1), expected, rtol=1e-12)


# ── axis, types and inputs ───────────────────────────────────────────────────


def test_axis_reductions():
    a = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    b = np.array([[1.0, 2.0], [1.0, 2.0], [1.0, 2.0]])
    np.testing.assert_allclose(rmse(a, b, axis=0), [1.0, 2.0])
    np.testing.assert_allclose(mad(a, b, axis=1), [1.5, 1.5, 1.5])
    assert rmse(a, b, axis=(0, 1)) == pytest.approx(rmse(a, b))
    assert rmse(a, b, axis=(0, 1)) == pytest.approx(math.sqrt(2.5))


def test_bland_altman_along_axis():
    a = np.array([[10.0, 12.0, 14.0], [1.0, 2.0, 3.0]])
    b = np.array([[9.0, 12.0, 12.0], [2.0, 3.0, 4.0]])
    ba = bland_altman(a, b, axis=1)
    np.testing.assert_allclose(ba.bias, [1.0, -1.0])
    np.testing.assert_allclose(ba.sd, [1.0, 0.0])
    np.testing.assert_allclose(ba.upper, [2.96, -1.0])


def test_scalar_results_are_floats_and_lists_are_accepted():
    for func in PAIR_FUNCS:
        assert type(func([1, 2, 4], [1, 3, 3])) is float
    assert type(bland_altman([1, 2, 4], [1, 3, 3]).bias) is float
    assert rmse(np.ones((2, 3)), np.zeros((2, 3)), axis=0).dtype == np.float64


def test_options_are_keyword_only():
    with pytest.raises(TypeError):
        rmse([1.0, 2.0], [1.0, 2.0], 0)  # type: ignore[misc]
    with pytest.raises(TypeError):
        bland_altman([1.0, 2.0], [1.0, 2.0], None, 2.0)  # type: ignore[misc]
    with pytest.raises(TypeError):
        correlation_band(0.5, "seed001")  # type: ignore[misc]


# ── correlation bands ────────────────────────────────────────────────────────


def _below(x: float) -> float:
    return float(np.nextafter(x, -np.inf))


def _above(x: float) -> float:
    return float(np.nextafter(x, np.inf))


@pytest.mark.parametrize(
    ("r", "band"),
    [
        (0.5, "moderate"),
        (0.6, "moderate"),
        (0.75, "moderate"),
        (_above(0.75), "good"),
        (0.9, "good"),
        (_above(0.9), "excellent"),
        (1.0, "excellent"),
    ],
)
def test_band_seed000(r, band):
    assert correlation_band(r, scheme="seed000") == band


def test_band_seed000_below_its_lowest_band_raises():
    with _raises(
        "r: scheme 'seed000' names no band below 0.5; got 0.49999999999999994; "
        "use scheme='seed001' to band the full range [-1, 1]"
    ):
        correlation_band(_below(0.5), scheme="seed000")
    with _raises(
        "r: scheme 'seed000' names no band below 0.5; got -0.3 at index 1; "
        "use scheme='seed001' to band the full range [-1, 1]"
    ):
        correlation_band([0.8, -0.3], scheme="seed000")


@pytest.mark.parametrize(
    ("r", "band"),
    [
        (-1.0, "weak"),
        (0.0, "weak"),
        (0.35, "weak"),
        (_above(0.35), "moderate"),
        (0.67, "moderate"),
        (_above(0.67), "strong"),
        (0.9, "strong"),
        (_above(0.9), "excellent"),
        (1.0, "excellent"),
    ],
)
def test_band_seed001(r, band):
    assert correlation_band(r, scheme="seed001") == band


def test_band_seed001_reproduces_the_papers_table4_values():
    # Seed 001 Table 4 rho values (both specimens) and their bands under its own rule.
    rho = [1, 0.85, 0.15, 0.96, 0, 0.99, 0.8, 0.99, 0.99, 0.98, -0.20, 0.99, 0.93, 0.99, -0.11]
    expected = ["excellent", "strong", "weak", "excellent", "weak", "excellent", "strong"]
    expected += ["excellent", "excellent", "excellent", "weak", "excellent", "excellent"]
    expected += ["excellent", "weak"]
    assert correlation_band(rho, scheme="seed001").tolist() == expected


def test_band_returns_str_for_scalars_and_shaped_arrays_otherwise():
    assert type(correlation_band(0.95, scheme="seed001")) is str
    assert type(correlation_band(np.float64(0.95), scheme="seed001")) is str
    out = correlation_band([[0.6, 0.8], [0.95, 0.9]], scheme="seed000")
    assert out.shape == (2, 2)
    assert out.tolist() == [["moderate", "good"], ["excellent", "good"]]


def test_band_schemes_disagree_at_the_same_r():
    assert correlation_band(0.7, scheme="seed000") == "moderate"
    assert correlation_band(0.7, scheme="seed001") == "strong"


def test_band_rejects_out_of_range_unknown_scheme_and_nan():
    with _raises("r: must be in [-1, 1]; got 1.5"):
        correlation_band(1.5, scheme="seed001")
    with _raises("r: must be in [-1, 1]; got -1.01 at index 2"):
        correlation_band([0.0, 0.1, -1.01], scheme="seed001")
    with _raises("scheme: must be one of 'seed000', 'seed001'; got 'seed002'"):
        correlation_band(0.5, scheme="seed002")  # type: ignore[arg-type]
    with _raises("r: must be finite; got nan"):
        correlation_band(float("nan"), scheme="seed001")


# ── error messages ───────────────────────────────────────────────────────────


def test_errors_belong_to_the_hierarchy():
    assert issubclass(MetricError, ValueError)
    assert issubclass(MetricError, LigError)


@pytest.mark.parametrize("func", PAIR_FUNCS)
def test_nan_in_model_names_argument_rule_value_and_index(func):
    with _raises("model: must be finite; got nan at index 3"):
        func([1.0, 2.0, 3.0, np.nan], [1.0, 2.0, 3.0, 4.0])


@pytest.mark.parametrize("func", PAIR_FUNCS)
def test_inf_in_data(func):
    with _raises("data: must be finite; got -inf at index 0"):
        func([1.0, 2.0, 3.0], [-np.inf, 2.0, 3.0])


def test_nan_index_in_2d_and_scalar_inputs():
    with _raises("model: must be finite; got nan at index (1, 2)"):
        rmse([[1.0, 2.0, 3.0], [1.0, 2.0, np.nan]], np.zeros((2, 3)))
    with _raises("model: must be finite; got inf"):
        rmse(np.inf, 1.0)
    with _raises("b: must be finite; got nan at index 1"):
        bland_altman([1.0, 2.0], [1.0, np.nan])


@pytest.mark.parametrize("func", PAIR_FUNCS)
def test_shape_mismatch_names_both_shapes(func):
    with _raises("model and data: must have the same shape; got (3,) and (4,)"):
        func([1.0, 2.0, 3.0], [1.0, 2.0, 3.0, 4.0])


def test_shape_mismatch_is_not_broadcast():
    with _raises("model and data: must have the same shape; got (2, 3) and (3,)"):
        rmse(np.ones((2, 3)), np.ones(3))
    with _raises("a and b: must have the same shape; got (2,) and (3,)"):
        bland_altman([1.0, 2.0], [1.0, 2.0, 3.0])


def test_pearson_constant_series_raises():
    with _raises(
        "model: must not be constant for pearson_r (zero variance leaves r undefined);"
        " got a constant series"
    ):
        pearson_r([2.0, 2.0, 2.0], [1.0, 2.0, 3.0])
    with _raises(
        "data: must not be constant for pearson_r (zero variance leaves r undefined);"
        " got a constant series at index 1"
    ):
        pearson_r([[1.0, 2.0], [1.0, 2.0]], [[1.0, 3.0], [5.0, 5.0]], axis=1)


def test_nrmsd_zero_range_raises():
    with _raises(
        "data: must have a nonzero range (max - min) for nrmsd; got 0.0;"
        " use rmsd, or normalise by another scale"
    ):
        nrmsd([1.0, 2.0, 3.0], [4.0, 4.0, 4.0])
    with _raises(
        "data: must have a nonzero range (max - min) for nrmsd; got 0.0 at index 0;"
        " use rmsd, or normalise by another scale"
    ):
        nrmsd(np.ones((2, 2)), [[3.0, 3.0], [1.0, 2.0]], axis=1)


def test_too_few_values_raise():
    with _raises("model: pearson_r needs at least 2 value(s) along axis; got 1"):
        pearson_r([1.0], [2.0])
    with _raises("model: rmse needs at least 1 value(s) along axis; got 0"):
        rmse([], [])
    with _raises("a: bland_altman needs at least 2 value(s) along axis; got 1"):
        bland_altman(np.ones((3, 1)), np.ones((3, 1)), axis=1)


def test_bad_axis_raises():
    with _raises("axis: must be None or in range(-1, 1); got 2"):
        rmse([1.0, 2.0], [1.0, 2.0], axis=2)
    with _raises("axis: must be None or in range(-2, 2); got (0, -3)"):
        mad(np.ones((2, 2)), np.ones((2, 2)), axis=(0, -3))


def test_bad_z_raises():
    with _raises("z: must be a finite number > 0; got -1.0"):
        bland_altman([1.0, 2.0], [1.0, 3.0], z=-1.0)
    with _raises("z: must be a finite number > 0; got inf"):
        bland_altman([1.0, 2.0], [1.0, 3.0], z=math.inf)
    with _raises("z: must be a finite number > 0; got True"):
        bland_altman([1.0, 2.0], [1.0, 3.0], z=True)


def test_non_numeric_and_complex_inputs_raise():
    with _raises("model: must be an array-like of real numbers; got str"):
        rmse("abc", [1.0])
    with _raises("data: must be real; got complex values"):
        rmse([1.0], [1.0 + 2.0j])


# ── docstring examples run ───────────────────────────────────────────────────


def test_docstring_examples():
    result = doctest.testmod(metrics, raise_on_error=False)
    assert result.attempted > 0
    assert result.failed == 0
