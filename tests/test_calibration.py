"""Calibration recovers the parameters that generated synthetic data."""

from __future__ import annotations

import re

import jax.numpy as jnp
import numpy as np
import pytest

import ligsim
from ligsim.calibration import Calibrator, Parameter, calibrate
from ligsim.solvers.equilibrium import SolverOptions, condition_arrays, solve_batch

LIG_K = "elements.lig.law.stiffness"
HINGE_K = "joints.knee.coordinates.flexion.stiffness.stiffness"
MOMENTS = np.linspace(0.2, 3.0, 8)  # N*m


@pytest.fixture(scope="module")
def truth() -> ligsim.Model:
    return ligsim.load_model("hinge-demo")


def _flexion(model, params, q_base, loads, x0):
    out = solve_batch(model.structure, SolverOptions(1e-10, 1e-10), params, q_base, loads, x0)
    return out["q"][:, 0]


def test_recovers_ligament_and_joint_stiffness(truth):
    q_base, loads, x0 = condition_arrays(truth, None, {"flexion_moment": MOMENTS}, None)
    measured = np.asarray(_flexion(truth, {k: jnp.asarray(v) for k, v in truth.params.items()},
                                   q_base, loads, x0))
    wrong = truth.replace({"elements.lig.law.stiffness": 150.0,
                           "joints.knee.coordinates.flexion.stiffness.stiffness": 0.09})
    k_lig, k_hinge = truth.si_value(LIG_K), truth.si_value(HINGE_K)
    parameters = [Parameter(LIG_K, 10.0, 2000.0), Parameter(HINGE_K, 0.1, 20.0)]

    def residuals(params):
        return _flexion(wrong, params, q_base, loads, x0) - measured

    found = calibrate(wrong, parameters, residuals)
    assert found.params_[LIG_K] == pytest.approx(float(k_lig), rel=1e-5)
    assert found.params_[HINGE_K] == pytest.approx(float(k_hinge), rel=1e-5)
    assert found.rmse_ < 1e-7
    assert all(found.identifiable_.values())
    assert found.model_.spec.elements["lig"].law.stiffness == pytest.approx(400.0, rel=1e-5)
    estimator = Calibrator(parameters).fit(wrong, residuals)
    assert estimator.params_ == pytest.approx(found.params_)
    assert estimator.clone().get_params()["parameters"] == parameters


def test_bounds_and_start_are_validated(truth):
    with pytest.raises(ligsim.ModelError, match=re.escape(
            "Parameter x: bounds must be finite with lower < upper; got [2.0, 1.0]")):
        Parameter("x", 2.0, 1.0)
    with pytest.raises(ligsim.ModelError, match=re.escape(
            f"hinge-demo: {LIG_K}: start must lie within [1, 2]; got 400")):
        calibrate(truth, [Parameter(LIG_K, 1.0, 2.0)], lambda p: jnp.zeros(1))
