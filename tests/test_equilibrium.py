"""Equilibria with closed forms, reactions, batching, failure reporting, implicit derivatives.

Reference solutions are computed here from the geometry written out by hand (and SciPy's
``brentq`` for the nonlinear hinge), never from ligsim's own functions.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from conftest import HINGE, HINGE_YAML, SPRINGS, build, spec_dict
from scipy.optimize import brentq

import ligsim
from ligsim import ConvergenceError, Status

# ---------------------------------------------------------------- two opposing springs


def _springs_closed_form(load: float) -> float:
    """Slider position x (m) under a load F (N) along +x, allowing either spring to go slack."""
    a, k1, k2, l1, l2 = (SPRINGS[k] for k in ("a", "k1", "k2", "slack1", "slack2"))
    # Both taut: -k1 (a + x - l1) + k2 (a - x - l2) + F = 0.
    x = (load + k2 * (a - l2) - k1 * (a - l1)) / (k1 + k2)
    if a - x < l2:  # right spring slack
        x = load / k1 - (a - l1)
    elif a + x < l1:  # left spring slack
        x = load / k2 + (a - l2)
    return x


def test_springs_displacement_is_load_over_total_stiffness(springs_model):
    loads = np.array([0.0, 2.0, 5.0, -7.5, -12.0])
    eq = ligsim.solve_equilibrium(springs_model, loads={"push": loads}, tol_force=1e-9)
    assert eq.converged.all()
    x = eq.coordinate("x")
    rest = x[0]
    np.testing.assert_allclose(x - rest, loads / (SPRINGS["k1"] + SPRINGS["k2"]), atol=1e-12)
    np.testing.assert_allclose(x, [_springs_closed_form(f) for f in loads], atol=1e-12)
    # Both taut throughout: tensions k (L - L0) with L = a ± x.
    a = SPRINGS["a"]
    np.testing.assert_allclose(eq.force("left"), SPRINGS["k1"] * (a + x - 0.09), rtol=1e-10)
    np.testing.assert_allclose(eq.force("right"), SPRINGS["k2"] * (a - x - 0.09), rtol=1e-10)
    np.testing.assert_allclose(eq.lengths, np.stack([a + x, a - x], axis=1), atol=1e-15)


def test_springs_slack_case(springs_model):
    # Past F = k1 (2a - l1 - l2) + ... the right spring goes slack; only the left one holds.
    loads = np.array([60.0, 100.0, -110.0])
    eq = ligsim.solve_equilibrium(springs_model, loads={"push": loads}, tol_force=1e-9)
    assert eq.converged.all()
    expected = [_springs_closed_form(f) for f in loads]
    np.testing.assert_allclose(eq.coordinate("x"), expected, atol=1e-12)
    assert eq.force("right")[0] == 0.0 and eq.force("right")[1] == 0.0
    assert eq.force("left")[2] == 0.0
    np.testing.assert_allclose(eq.force("left")[:2], loads[:2], rtol=1e-10)


def test_springs_residual_within_tolerance(springs_model):
    eq = ligsim.solve_equilibrium(springs_model, loads={"push": [3.0, 30.0]}, tol_force=1e-7)
    assert np.all(np.abs(eq.residual) <= 1e-7)


# ---------------------------------------------------------------------- hinge


def _hinge_length(theta):
    (ax, ay), r = HINGE["A"], HINGE["r"]
    return np.sqrt(ax**2 + ay**2 + r**2 - 2.0 * r * (ax * np.cos(theta) + ay * np.sin(theta)))


def _hinge_arm(theta):
    """Moment arm (m) of the ligament about theta: r (A_y cos θ − A_x sin θ) / L."""
    (ax, ay), r = HINGE["A"], HINGE["r"]
    return r * (ay * np.cos(theta) - ax * np.sin(theta)) / _hinge_length(theta)


def _hinge_tension(theta):
    slack = _hinge_length(0.0) / (1.0 + HINGE["reference_strain"])
    strain = _hinge_length(theta) / slack - 1.0
    k, el = HINGE["stiffness"], HINGE["eps_l"]
    if strain <= 0:
        return 0.0
    return k * strain**2 / (4 * el) if strain <= 2 * el else k * (strain - el)


def _hinge_generalized_force(theta, moment):
    """Spring + ligament + load (a moment about −z) on theta (N·m)."""
    return -HINGE["k_rot"] * theta + _hinge_tension(theta) * _hinge_arm(theta) - moment


@pytest.mark.parametrize("moment", [-2.0, -0.3, 0.0, 0.5, 2.0])
def test_hinge_matches_scalar_closed_form(hinge_model, moment):
    theta_ref = brentq(_hinge_generalized_force, -1.2, 1.2, args=(moment,), xtol=1e-15)
    eq = ligsim.solve_equilibrium(hinge_model, loads={"moment": moment}, tol_moment=1e-10)
    assert eq.converged.all()
    assert eq.coordinate("theta")[0] == pytest.approx(theta_ref, abs=1e-9)
    assert eq.force("lig")[0] == pytest.approx(_hinge_tension(theta_ref), rel=1e-7, abs=1e-9)


def test_hinge_slack_ligament_leaves_the_spring_alone(hinge_model):
    moment = -2.0  # drives theta positive until the ligament is slack
    eq = ligsim.solve_equilibrium(hinge_model, loads={"moment": moment}, tol_moment=1e-12)
    assert eq.force("lig")[0] == 0.0
    assert eq.coordinate("theta")[0] == pytest.approx(-moment / HINGE["k_rot"], rel=1e-12)


@pytest.fixture(scope="module")
def prescribed_hinge():
    doc = spec_dict(HINGE_YAML)
    doc["joints"]["hinge"]["coordinates"]["theta"]["mode"] = "prescribed"
    return build(doc, "prescribed-hinge")


def test_reaction_on_prescribed_coordinate_is_the_holding_moment(prescribed_hinge):
    thetas = np.array([-0.4, -0.1, 0.0, 0.2, 0.6])
    moments = np.array([0.3, 0.0, -1.0, 0.5, 2.0])
    eq = ligsim.solve_equilibrium(prescribed_hinge, prescribed={"theta": thetas},
                                  loads={"moment": moments})
    holding = [-_hinge_generalized_force(t, m) for t, m in zip(thetas, moments, strict=True)]
    assert eq.prescribed_names == ("theta",)
    np.testing.assert_allclose(eq.reactions[:, 0], holding, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(eq.coordinate("theta"), thetas)


def test_reaction_vanishes_at_the_free_equilibrium(hinge_model, prescribed_hinge):
    free = ligsim.solve_equilibrium(hinge_model, loads={"moment": 0.7}, tol_moment=1e-12)
    held = ligsim.solve_equilibrium(prescribed_hinge, prescribed={"theta": free.q[:, 0]},
                                    loads={"moment": 0.7})
    assert held.reactions[0, 0] == pytest.approx(0.0, abs=1e-11)


def test_batched_conditions_equal_one_by_one_solves(ball_model):
    rng = np.random.default_rng(7)
    n = 6
    loads = {
        "flex_moment": rng.uniform(-1.0, 1.0, n),
        "varus_moment": rng.uniform(-0.5, 0.5, n),
        "torque": rng.uniform(-0.3, 0.3, n),
        "drawer": rng.uniform(-20.0, 20.0, n),
    }
    batch = ligsim.solve_equilibrium(ball_model, loads=loads, tol_moment=1e-10)
    assert batch.converged.all()
    for i in range(n):
        one = ligsim.solve_equilibrium(ball_model, loads={k: v[i] for k, v in loads.items()},
                                       tol_moment=1e-10)
        np.testing.assert_allclose(one.q[0], batch.q[i], atol=1e-12)
        np.testing.assert_allclose(one.forces[0], batch.forces[i], rtol=1e-9, atol=1e-9)
        assert one.iterations[0] == batch.iterations[i]


# --------------------------------------------------------------------- failures


@pytest.fixture(scope="module")
def unrestrained():
    """The hinge without its spring and ligament: nothing resists the moment."""
    doc = spec_dict(HINGE_YAML)
    del doc["joints"]["hinge"]["coordinates"]["theta"]["stiffness"]
    doc["elements"] = {}
    return build(doc, "unrestrained")


def test_unrestrained_coordinate_is_flagged(unrestrained):
    eq = ligsim.solve_equilibrium(unrestrained, loads={"moment": [0.0, 1.5]}, on_fail="flag")
    assert eq.status[0] == Status.CONVERGED
    assert eq.status[1] != Status.CONVERGED
    assert not eq.converged[1]
    # The pose is not passed off as an equilibrium: the whole moment is left over.
    assert abs(eq.residual[1, 0]) == pytest.approx(1.5, rel=1e-12)


def test_unrestrained_coordinate_raises_with_explanation(unrestrained):
    with pytest.raises(ConvergenceError) as info:
        ligsim.solve_equilibrium(unrestrained, loads={"moment": [0.0, 1.5]})
    text = str(info.value)
    pattern = (
        r"1 of 2 equilibrium conditions did not converge:\n"
        r"  condition 1: (stalled: no step reduced the residual \(singular or non-smooth "
        r"system\)|stopped at the iteration limit before reaching the tolerances) after "
        r"\d+ iterations; largest residual 1\.5 \(N or N·m\)\n"
        r"Try a load ramp \(more steps\), a better q0, or check that every free coordinate "
        r"is restrained \(stiffness, ligaments or a bushing\)\."
    )
    assert re.fullmatch(pattern, text), text
    assert info.value.result is not None
    assert list(info.value.result.converged) == [True, False]


def test_iteration_limit_is_never_reported_converged(ball_model):
    eq = ligsim.solve_equilibrium(ball_model, loads={"flex_moment": 3.0}, max_iter=1,
                                  on_fail="flag", tol_moment=1e-12)
    assert eq.status[0] == Status.MAX_ITERATIONS
    assert np.max(np.abs(eq.residual)) > 1e-12


def test_bad_on_fail_is_refused(hinge_model):
    with pytest.raises(ValueError, match=re.escape("on_fail: must be 'raise' or 'flag'; got 'warn'")):
        ligsim.solve_equilibrium(hinge_model, on_fail="warn")


# ------------------------------------------------------------ implicit derivatives


def _fd(model, path, index, h, solve_kwargs, keys=("q", "forces", "lengths")):
    """Central finite difference of solve outputs in the SI value of one parameter entry."""
    loc = model.location(path)
    base = np.array(_file_value(model, path), dtype=float)
    outs = []
    for sign in (1.0, -1.0):
        value = base.copy()
        flat = value.reshape(-1)
        flat[index] += sign * h / loc.scale
        edited = model.replace({path: value.tolist() if value.ndim else float(value)})
        eq = ligsim.solve_equilibrium(edited, tol_force=1e-12, tol_moment=1e-12, **solve_kwargs)
        outs.append({k: getattr(eq, k) for k in keys})
    return {k: (outs[0][k] - outs[1][k]) / (2.0 * h) for k in keys}


def _file_value(model, path):
    node = model.spec.model_dump(mode="python")
    for key in path.split("."):
        node = node[int(key)] if isinstance(node, (list, tuple)) else node[key]
    return node


def _check_derivatives(model, paths, solve_kwargs, h_of):
    deriv = ligsim.equilibrium_derivatives(model, paths, **solve_kwargs)
    column = 0
    for path in paths:
        size = int(np.size(model.si_value(path)))
        for index in range(size):
            fd = _fd(model, path, index, h_of(path), solve_kwargs)
            for key in ("q", "forces", "lengths"):
                got = deriv[key][..., column]
                scale = np.max(np.abs(fd[key])) + 1e-12
                np.testing.assert_allclose(got, fd[key], rtol=2e-5, atol=2e-5 * scale,
                                           err_msg=f"d{key}/d{path}[{index}]")
            column += 1
    assert column == deriv["q"].shape[-1] == len(deriv["parameters"])


def test_hinge_derivatives_match_finite_differences(hinge_model):
    paths = [
        "elements.lig.law.stiffness",
        "elements.lig.reference_strain",
        "elements.lig.path.1.position",
        "joints.hinge.coordinates.theta.stiffness.stiffness",
    ]
    steps = {"elements.lig.law.stiffness": 1e-2, "elements.lig.reference_strain": 1e-6,
             "elements.lig.path.1.position": 1e-7,
             "joints.hinge.coordinates.theta.stiffness.stiffness": 1e-5}
    _check_derivatives(hinge_model, paths, {"loads": {"moment": [0.4, -0.2]}}, steps.get)


def test_ball_derivatives_match_finite_differences(ball_model):
    paths = [
        "elements.ACL.law.stiffness",
        "elements.MCL.slack_length",
        "elements.PCL.reference_strain",
        "elements.LCL.path.0.position",
    ]
    steps = {"elements.ACL.law.stiffness": 1e-1, "elements.MCL.slack_length": 1e-8,
             "elements.PCL.reference_strain": 1e-7, "elements.LCL.path.0.position": 1e-8}
    loads = {"flex_moment": 0.6, "varus_moment": -0.2, "drawer": 15.0}
    _check_derivatives(ball_model, paths, {"loads": loads}, steps.get)


def test_reaction_derivative_matches_closed_form(prescribed_hinge):
    """d(reaction)/dk_spring = theta for the holding moment k θ − F r + M."""
    theta = 0.3
    deriv = ligsim.equilibrium_derivatives(
        prescribed_hinge, ["joints.hinge.coordinates.theta.stiffness.stiffness"],
        prescribed={"theta": theta}, loads={"moment": 0.2})
    assert deriv["reactions"][0, 0, 0] == pytest.approx(theta, rel=1e-12)
