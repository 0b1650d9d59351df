"""Newton's two step tests: the residual norm's line search and the natural monotonicity test."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import ligsim
from ligsim.solvers.newton import NewtonOptions, Status, newton_solve

# A stiff curved valley beside a soft nonlinear spring: V = K/2 (x1 - x2^2)^2 + x2^2/2 +
# x2^4/4 - F x2, stiffnesses 1e6 against 1. Its minimum: x2 + x2^3 = F, x1 = x2^2.
STIFF, LOAD = 1e6, 1.0


def _energy(x):
    return (0.5 * STIFF * (x[0] - x[1] ** 2) ** 2 + 0.5 * x[1] ** 2 + 0.25 * x[1] ** 4
            - LOAD * x[1])


def _solve(globalization: str, start):
    residual = lambda x: -jax.grad(_energy)(x)  # noqa: E731
    options = NewtonOptions(max_iter=500, globalization=globalization)
    return jax.jit(lambda x0: newton_solve(residual, x0, jnp.full(2, 1e-9),
                                           jnp.array([0.25, 0.25]), options))(start)


def test_natural_test_finds_the_valleys_minimum_where_the_residual_test_stalls():
    roots = np.roots([1.0, 0.0, 1.0, -LOAD])  # x2^3 + x2 - F: one real root
    x2 = roots[np.argmin(np.abs(roots.imag))].real
    exact = np.array([x2**2, x2])
    failed = 0
    for start in ([0.0, 0.0], [0.5, -1.0], [2.0, 3.0]):
        x, info = _solve("natural", jnp.array(start))
        assert int(info["status"]) == Status.CONVERGED
        np.testing.assert_allclose(np.asarray(x), exact, rtol=1e-8)
        _, info = _solve("residual", jnp.array(start))
        failed += int(info["status"]) != Status.CONVERGED
    assert failed == 3  # why the natural test exists: the residual norm's search stalls


def test_both_tests_find_the_same_equilibrium_of_a_model():
    model = ligsim.load_model("hinge-demo")
    loads = {"flexion_moment": np.linspace(-1.0, 1.5, 6)}
    a = ligsim.solve_equilibrium(model, loads=loads)
    b = ligsim.solve_equilibrium(model, loads=loads, globalization="natural")
    assert bool(b.converged.all())
    np.testing.assert_allclose(b.q.values, a.q.values, rtol=0, atol=1e-9)


def test_an_unknown_globalization_is_refused_in_one_line():
    with pytest.raises(ValueError, match=r"^globalization: must be 'residual' or 'natural'; "
                                         r"got 'armijo'$"):
        NewtonOptions(globalization="armijo")


@pytest.mark.parametrize("globalization", ["residual", "natural"])
def test_a_converged_solve_returns_the_tangent_at_its_solution(globalization):
    # The implicit derivative (ligsim.solvers.equilibrium) solves with the tangent Newton
    # ended with: it must be the tangent at the returned x, also when the last step was
    # backtracked (arctan from far away overshoots and halves).
    def residual(x):
        return jnp.arctan(x - jnp.array([8.0, -12.0])) + 0.05 * (x - jnp.array([8.0, -12.0]))

    options = NewtonOptions(globalization=globalization)
    x, info = jax.jit(lambda x0: newton_solve(residual, x0, jnp.full(2, 1e-12),
                                              jnp.full(2, 50.0), options))(jnp.zeros(2))
    assert int(info["status"]) == Status.CONVERGED
    np.testing.assert_allclose(np.asarray(info["tangent"]), np.asarray(jax.jacfwd(residual)(x)),
                               rtol=1e-12)
    assert info["extra"].shape == (0, 2)


def test_no_iterations_still_reports_the_start():
    # max_iter 0: the start's residual and status, as before any step.
    residual = lambda x: x - 1.0  # noqa: E731
    for x0, status in ((jnp.array([1.0]), Status.CONVERGED), (jnp.array([0.0]),
                                                               Status.MAX_ITERATIONS)):
        x, info = newton_solve(residual, x0, jnp.full(1, 1e-9), jnp.full(1, 1.0),
                               NewtonOptions(max_iter=0))
        assert int(info["status"]) == status and int(info["iterations"]) == 0
        np.testing.assert_allclose(np.asarray(info["residual"]), np.asarray(x0 - 1.0),
                                   rtol=1e-15)
        np.testing.assert_array_equal(np.asarray(x), np.asarray(x0))
