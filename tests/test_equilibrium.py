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

TOL = 1e-12  # N and N·m: one tolerance everywhere, so each model compiles few variants
SOLVE = {"tol_force": TOL, "tol_moment": TOL}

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


@pytest.fixture(scope="module")
def springs_taut(springs_model):
    loads = np.array([0.0, 2.0, 5.0, -7.5, -12.0])
    return loads, ligsim.solve_equilibrium(springs_model, loads={"push": loads}, **SOLVE)


def test_springs_displacement_is_load_over_total_stiffness(springs_taut):
    loads, eq = springs_taut
    assert eq.converged.all()
    assert np.all(np.abs(eq.residual.values) <= TOL)
    x = eq.q.sel(coordinate="x").values
    np.testing.assert_allclose(x - x[0], loads / (SPRINGS["k1"] + SPRINGS["k2"]), atol=1e-12)
    np.testing.assert_allclose(x, [_springs_closed_form(f) for f in loads], atol=1e-12)
    # Both taut throughout: tensions k (L - L0) with L = a ± x.
    a = SPRINGS["a"]
    np.testing.assert_allclose(eq.force.sel(element="left").values, SPRINGS["k1"] * (a + x - 0.09),
                               rtol=1e-10)
    np.testing.assert_allclose(eq.force.sel(element="right").values,
                               SPRINGS["k2"] * (a - x - 0.09), rtol=1e-10)
    np.testing.assert_allclose(eq.length.values, np.stack([a + x, a - x], axis=1), atol=1e-15)


def test_springs_slack_case(springs_model):
    # Beyond |F| of about 60 N one spring goes slack and the other holds the whole load.
    loads = np.array([60.0, 100.0, -110.0, -200.0, 0.0])
    eq = ligsim.solve_equilibrium(springs_model, loads={"push": loads}, **SOLVE)
    assert eq.converged.all()
    expected = [_springs_closed_form(f) for f in loads]
    np.testing.assert_allclose(eq.q.sel(coordinate="x").values, expected, atol=1e-12)
    left, right = eq.force.sel(element="left").values, eq.force.sel(element="right").values
    assert right[0] == 0.0 and right[1] == 0.0
    assert left[2] == 0.0 and left[3] == 0.0
    np.testing.assert_allclose(eq.force.sel(element="left").values[:2], loads[:2], rtol=1e-10)
    np.testing.assert_allclose(eq.force.sel(element="right").values[2:4], -loads[2:4], rtol=1e-10)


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


MOMENTS = np.array([-2.0, -0.3, 0.0, 0.5, 2.0])  # N·m about −z


@pytest.fixture(scope="module")
def hinge_solved(hinge_model):
    return ligsim.solve_equilibrium(hinge_model, loads={"moment": MOMENTS}, **SOLVE)


def test_hinge_matches_scalar_closed_form(hinge_solved):
    reference = [brentq(_hinge_generalized_force, -1.2, 1.2, args=(m,), xtol=1e-15)
                 for m in MOMENTS]
    assert hinge_solved.converged.all()
    np.testing.assert_allclose(hinge_solved.q.sel(coordinate="theta").values, reference, atol=1e-10)
    np.testing.assert_allclose(hinge_solved.force.sel(element="lig").values,
                               [_hinge_tension(t) for t in reference],
                               rtol=1e-7, atol=1e-9)


def test_hinge_slack_ligament_leaves_the_spring_alone(hinge_solved):
    # -2 N·m drives theta positive until the ligament is slack: theta = -M / k.
    assert MOMENTS[0] == -2.0
    assert hinge_solved.force.sel(element="lig").values[0] == 0.0
    assert hinge_solved.q.sel(coordinate="theta").values[0] == pytest.approx(2.0 / HINGE["k_rot"],
                                                                             rel=1e-12)


def test_warm_start_at_the_solution_takes_no_iteration(hinge_model, hinge_solved):
    again = ligsim.solve_equilibrium(hinge_model, loads={"moment": MOMENTS},
                                     q0=hinge_solved.q.values,
                                     **SOLVE)
    np.testing.assert_array_equal(again.iterations.values, 0)
    np.testing.assert_array_equal(again.q.values, hinge_solved.q)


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
    assert list(eq.prescribed.values) == ["theta"]
    np.testing.assert_allclose(eq.reaction.values[:, 0], holding, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(eq.q.sel(coordinate="theta").values, thetas)


def test_reaction_vanishes_at_the_free_equilibrium(hinge_solved, prescribed_hinge):
    held = ligsim.solve_equilibrium(prescribed_hinge, prescribed={"theta": hinge_solved.q.values[:,
                                                                                                 0]},
                                    loads={"moment": MOMENTS})
    np.testing.assert_allclose(held.reaction.values[:, 0], 0.0, atol=1e-11)


def test_batched_conditions_equal_one_by_one_solves(ball_model):
    rng = np.random.default_rng(7)
    n = 6
    loads = {
        "flex_moment": rng.uniform(-1.0, 1.0, n),
        "varus_moment": rng.uniform(-0.5, 0.5, n),
        "torque": rng.uniform(-0.3, 0.3, n),
        "drawer": rng.uniform(-20.0, 20.0, n),
    }
    batch = ligsim.solve_equilibrium(ball_model, loads=loads, **SOLVE)
    assert batch.converged.all()
    for i in range(n):
        one = ligsim.solve_equilibrium(ball_model, loads={k: v[i] for k, v in loads.items()},
                                       **SOLVE)
        np.testing.assert_allclose(one.q.values[0], batch.q.values[i], atol=1e-12)
        np.testing.assert_allclose(one.force.values[0], batch.force.values[i], rtol=1e-9, atol=1e-9)
        assert one.iterations.values[0] == batch.iterations.values[i]


def test_large_batches_split_over_threads_keep_condition_order(ball_model, monkeypatch):
    from ligsim.solvers import equilibrium

    monkeypatch.setattr(equilibrium.os, "cpu_count", lambda: 3)  # 3 shares, last one padded
    n = 3 * equilibrium._MIN_SHARD + 7
    drawer = np.linspace(-20.0, 20.0, n)
    batch = ligsim.solve_equilibrium(ball_model, loads={"drawer": drawer}, **SOLVE)
    assert batch.q.shape[0] == n and batch.converged.all()
    for i in (0, equilibrium._MIN_SHARD, n - 1):
        one = ligsim.solve_equilibrium(ball_model, loads={"drawer": drawer[i]}, **SOLVE)
        np.testing.assert_allclose(one.q.values[0], batch.q.values[i], atol=1e-12)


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
    assert eq.status.values[0] == Status.CONVERGED
    assert eq.status.values[1] != Status.CONVERGED
    assert not eq.converged[1]
    # The pose is not passed off as an equilibrium: the whole moment is left over.
    assert abs(eq.residual.values[1, 0]) == pytest.approx(1.5, rel=1e-12)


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
    assert list(info.value.result.converged.values) == [True, False]


def test_iteration_limit_is_never_reported_converged(springs_model):
    # 150 N needs 0.09 m of travel; the step limit is 0.01 m per iteration.
    eq = ligsim.solve_equilibrium(springs_model, loads={"push": 150.0}, max_iter=2,
                                  on_fail="flag", **SOLVE)
    assert eq.status.values[0] == Status.MAX_ITERATIONS
    assert eq.iterations.values[0] == 2
    assert abs(eq.residual.values[0, 0]) > 50.0  # N: most of the load is still unbalanced


def test_bad_on_fail_is_refused(hinge_model):
    expected = "on_fail: must be 'raise' or 'flag'; got 'warn'"
    with pytest.raises(ValueError, match=f"^{re.escape(expected)}$"):
        ligsim.solve_equilibrium(hinge_model, on_fail="warn")


# ------------------------------------------------------------ implicit derivatives


def _fd(model, path, index, h, solve_kwargs, keys=("q", "force", "length")):
    """Central finite difference of solve outputs in the SI value of one parameter entry."""
    loc = model.location(path)
    base = np.array(_file_value(model, path), dtype=float)
    outs = []
    for sign in (1.0, -1.0):
        value = base.copy()
        flat = value.reshape(-1)
        flat[index] += sign * h / loc.scale
        edited = model.replace({path: value.tolist() if value.ndim else float(value)})
        eq = ligsim.solve_equilibrium(edited, **SOLVE, **solve_kwargs)
        outs.append({k: eq[k].values for k in keys})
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
            for key in ("q", "force", "length"):
                got = deriv[key].values[..., column]
                scale = np.max(np.abs(fd[key])) + 1e-12
                np.testing.assert_allclose(got, fd[key], rtol=2e-5, atol=2e-5 * scale,
                                           err_msg=f"d{key}/d{path}[{index}]")
            column += 1
    assert column == deriv["q"].shape[-1] == deriv.sizes["parameter"]


def test_hinge_derivatives_match_finite_differences(hinge_model):
    paths = [
        "elements.lig.law.stiffness",
        "elements.lig.reference_strain",
        "elements.lig.path.1.position",
        "joints.hinge.coordinates.theta.stiffness.stiffness",
        "joints.hinge.coordinates.theta.stiffness.neutral",
    ]
    steps = {"joints.hinge.coordinates.theta.stiffness.neutral": 1e-7,
             "elements.lig.law.stiffness": 1e-2, "elements.lig.reference_strain": 1e-6,
             "elements.lig.path.1.position": 1e-7,
             "joints.hinge.coordinates.theta.stiffness.stiffness": 1e-5}
    _check_derivatives(hinge_model, paths, {"loads": {"moment": MOMENTS}}, steps.get)


def test_ball_derivatives_match_finite_differences(ball_model):
    paths = [
        "elements.ACL.law.stiffness",
        "elements.MCL.slack_length",
        "elements.PCL.reference_strain",
        "elements.LCL.path.0.position",
    ]
    steps = {"elements.ACL.law.stiffness": 1e-1, "elements.MCL.slack_length": 1e-8,
             "elements.PCL.reference_strain": 1e-7, "elements.LCL.path.0.position": 1e-8}
    loads = {"flex_moment": 0.3, "varus_moment": 0.2, "drawer": -10.0}  # all four taut
    _check_derivatives(ball_model, paths, {"loads": loads}, steps.get)


def test_reaction_derivative_matches_closed_form(prescribed_hinge):
    """d(reaction)/dk_spring = theta for the holding moment k θ − F r + M."""
    theta = 0.3
    deriv = ligsim.equilibrium_derivatives(
        prescribed_hinge, ["joints.hinge.coordinates.theta.stiffness.stiffness"],
        prescribed={"theta": theta}, loads={"moment": 0.2})
    assert deriv["reaction"].values[0, 0, 0] == pytest.approx(theta, rel=1e-12)


def _hinge_stiffness(theta, moment, h=1e-7):
    """dG/dθ of the hand-written hinge equation by central differences (N·m/rad)."""
    return (_hinge_generalized_force(theta + h, moment)
            - _hinge_generalized_force(theta - h, moment)) / (2 * h)


def test_derivative_with_respect_to_a_load_value(hinge_model):
    moment = 0.5
    model = hinge_model.replace({"loads.moment.value": moment})
    theta = brentq(_hinge_generalized_force, -1.2, 1.2, args=(moment,), xtol=1e-15)
    deriv = ligsim.equilibrium_derivatives(model, ["loads.moment.value"])
    # G(θ(M), M) = 0 with ∂G/∂M = −1: dθ/dM = 1 / G_θ.
    assert deriv["q"].values[0, 0, 0] == pytest.approx(1.0 / _hinge_stiffness(theta, moment),
                                                       rel=1e-5)


def test_derivative_with_respect_to_a_prescribed_value(prescribed_hinge):
    # At the file's value (0), so the reference pose that sets the slack length stays put:
    # replace() of the value would also move the default reference pose.
    deriv = ligsim.equilibrium_derivatives(prescribed_hinge,
                                           ["joints.hinge.coordinates.theta.value"])
    theta = 0.0
    assert deriv["q"].values[0, 0, 0] == pytest.approx(1.0, rel=1e-12)
    # The holding moment is −G(θ): its derivative is −G_θ.
    assert deriv["reaction"].values[0, 0, 0] == pytest.approx(-_hinge_stiffness(theta, 0.0),
                                                              rel=1e-5)


# ---------------------------------------------------------------------- bushing

BUSHING_DOC = {
    "name": "bushing-block",
    "units": {"length": "m", "angle": "rad"},
    "bodies": ["block"],
    "joints": {"free6": {"parent": "ground", "child": "block", "coordinates": {
        **{f"t{a}": {"type": "translation", "axis": a, "mode": "free"} for a in "xyz"},
        **{f"r{a}": {"type": "rotation", "axis": a, "mode": "free"} for a in "xyz"},
    }}},
    "bushings": {"mount": {"body_a": "ground", "body_b": "block",
                           "translational_stiffness": [1000.0, 2000.0, 4000.0],
                           "rotational_stiffness": [10.0, 20.0, 40.0]}},
    "loads": {
        "fx": {"kind": "force", "body": "block", "direction": [1, 0, 0]},
        "fy": {"kind": "force", "body": "block", "direction": [0, 1, 0]},
        "mz": {"kind": "moment", "body": "block", "direction": [0, 0, 1]},
    },
}


def test_bushing_deflections_are_load_over_stiffness():
    model = build(BUSHING_DOC, "bushing")
    eq = ligsim.solve_equilibrium(model, loads={"fx": [5.0, 0.0, 3.0], "fy": [0.0, -8.0, 4.0],
                                                "mz": [0.0, 0.0, 2.0]}, **SOLVE)
    expected = np.zeros((3, 6))
    expected[0, 0] = 5.0 / 1000.0
    expected[1, 1] = -8.0 / 2000.0
    # A force at the block's origin and a moment about z: the Cardan z angle is the rotation.
    expected[2, [0, 1, 5]] = [3.0 / 1000.0, 4.0 / 2000.0, 2.0 / 40.0]
    np.testing.assert_allclose(eq.q.values, expected, atol=1e-12)


def test_batched_conditions_keep_the_iterates_they_have_alone():
    # Newton linearizes at the trial point while it has the tangent at the current one, and
    # at the point a backtracked step reached otherwise; under vmap each condition runs its
    # own sequence: iterates, iteration count and status are those it has when solved alone,
    # whatever the rest of the batch does.
    import jax
    import jax.numpy as jnp

    from ligsim.solvers.newton import NewtonOptions, newton_solve

    def residual(x, a):  # arctan: full Newton steps from far away overshoot and backtrack
        return jnp.arctan(x - a) + 0.05 * (x - a)

    def solve(a, x0):
        return newton_solve(lambda x: residual(x, a), x0, jnp.full(2, 1e-12), jnp.full(2, 50.0),
                            NewtonOptions())

    a = jnp.array([[0.3, -0.2], [8.0, 1.0], [0.1, 0.0], [-12.0, 5.0]])
    x0 = jnp.zeros((4, 2))
    together = jax.jit(jax.vmap(solve))(a, x0)
    for i in range(4):
        alone = jax.jit(solve)(a[i], x0[i])
        np.testing.assert_array_equal(together[0][i], alone[0])
        assert together[1]["iterations"][i] == alone[1]["iterations"]
        assert together[1]["status"][i] == alone[1]["status"] == Status.CONVERGED
        np.testing.assert_allclose(together[0][i], a[i], atol=1e-11)
    pair = jnp.array([0, 2])  # these two never backtrack
    easy = jax.jit(jax.vmap(solve))(a[pair], x0[pair])
    np.testing.assert_array_equal(easy[0], together[0][pair])
