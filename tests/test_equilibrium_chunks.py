"""solve_equilibrium runs any batch as padded chunks of a few fixed sizes (issue 16)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import ligsim
from ligsim.solvers.equilibrium import CHUNK_SIZES, chunk_plan, solve_batch

REF = Path(__file__).parent / "reference" / "iterates"


@pytest.mark.parametrize("n", [1, 3, 4, 5, 17, 48, 513, 1000, 4097, 100_000])
@pytest.mark.parametrize("workers", [1, 2])
def test_chunk_plan_covers_the_batch_in_fixed_sizes(n: int, workers: int) -> None:
    plan = chunk_plan(n, workers)
    assert [a for a, _, _ in plan] == [0] + [e for _, e, _ in plan[:-1]]
    assert plan[-1][1] == n
    assert all(size in CHUNK_SIZES and e - a <= size for a, e, size in plan)
    assert sum(size - (e - a) for a, e, size in plan) < max(CHUNK_SIZES)  # padding bounded
    if n >= 2 * CHUNK_SIZES[0] * workers:
        assert len(plan) >= workers  # every thread gets a share


def test_new_batch_sizes_reuse_the_compiled_chunks() -> None:
    model = ligsim.load_model("hinge-demo")
    one = ligsim.solve_equilibrium(model, loads={"flexion_moment": np.array([0.7])})
    cached = {}
    for n in (5, 7, 6):
        moments = np.linspace(-1.0, 1.0, n)
        eq = ligsim.solve_equilibrium(model, loads={"flexion_moment": moments})
        cached[n] = solve_batch._cache_size()
        # The same equilibria as one condition at a time, whatever the chunk and padding.
        for i in (0, n - 1):
            single = ligsim.solve_equilibrium(model, loads={"flexion_moment": moments[i:i + 1]})
            np.testing.assert_allclose(eq.q.values[i], single.q.values[0], rtol=1e-12,
                                       atol=1e-15)
            assert int(eq.iterations[i]) == int(single.iterations[0])
    assert len(set(cached.values())) == 1  # 5, 7 and 6 compiled nothing new
    assert one.q.shape[0] == 1


@pytest.mark.parametrize(("cpus", "expected"), [(1, 1), (2, 1), (3, 2), (16, 15)])
def test_chunks_at_once_leave_one_xla_pool_thread_free(monkeypatch, cpus, expected):
    # Two 4096-condition chunks on 2 CPUs deadlocked: each held one of XLA's two pool
    # threads inside jaxlib's batched LU, waiting for parts no free thread could run.
    from ligsim.solvers import equilibrium

    monkeypatch.setattr(equilibrium, "_cpus", lambda: cpus)
    assert equilibrium.concurrent_chunks() == expected
    assert equilibrium.concurrent_chunks(lapack=False) == cpus  # no LAPACK: every CPU


def test_only_the_natural_globalization_calls_lapack():
    """The rule behind the thread count, read off the compiled programs themselves."""
    import jax

    from ligsim.solvers.equilibrium import SolverOptions, condition_arrays, solve_batch
    from ligsim.solvers.newton import NewtonOptions, uses_lapack

    model = ligsim.Model.from_spec(json.loads((REF / "bench-6dof.json").read_text()),
                                   source="bench-6dof")
    q, loads, x0 = condition_arrays(model, None, None, None, size=4)
    params = {k: jax.numpy.asarray(v) for k, v in model.params.items()}
    for globalization in ("residual", "natural"):
        options = SolverOptions(newton=NewtonOptions(globalization=globalization))
        text = solve_batch.lower(model.structure, options, params, q, loads, x0).as_text()
        assert ("lapack" in text) is uses_lapack(options.newton) is (globalization == "natural")


@pytest.mark.parametrize("unknowns", [3, 8, 9, 14])
def test_damped_step_solves_the_normal_equations(unknowns):
    """Unrolled (up to UNROLLED_MAX unknowns) and looped elimination against LAPACK."""
    import jax

    from ligsim.solvers.newton import UNROLLED_MAX, _step

    assert UNROLLED_MAX == 8  # the sizes above straddle it
    rng = np.random.default_rng(unknowns)
    jac = rng.normal(size=(5, unknowns, unknowns))
    res, damping = rng.normal(size=(5, unknowns)), np.full(5, 1e-3)
    scale = np.linalg.norm(jac, axis=1)
    step = np.asarray(jax.jit(jax.vmap(_step))(jac, res, damping, scale))
    normal = np.einsum("bki,bkj->bij", jac, jac) + damping[:, None, None] * np.einsum(
        "bi,ij->bij", scale**2, np.eye(unknowns))
    expected = np.linalg.solve(normal, -np.einsum("bki,bk->bi", jac, res)[..., None])[..., 0]
    np.testing.assert_allclose(step, expected, rtol=1e-9, atol=1e-12)
    singular = np.zeros_like(jac[:1])
    bad = jax.jit(jax.vmap(_step))(singular, res[:1], np.zeros(1), np.full((1, unknowns), 1e-12))
    assert not np.all(np.isfinite(np.asarray(bad)))  # the line search rejects it


def _cached(equilibrium, array) -> bool:
    """Whether ``array`` itself has a device copy (ids of dead arrays are reused)."""
    hit = equilibrium._ON_DEVICE.get(id(array))
    return hit is not None and hit[0]() is array


def test_read_only_params_are_sent_to_the_device_once():
    import gc

    from ligsim.solvers import equilibrium

    model = ligsim.load_model("hinge-demo")
    first = equilibrium._device_params(model.params)
    again = equilibrium._device_params(model.params)
    assert all(again[k] is first[k] for k in model.params)  # cached: the same device arrays
    changed = {**model.params, "law_stiffness": np.array(model.params["law_stiffness"]) * 2}
    moved = equilibrium._device_params(changed)  # a writeable (per-call) array is not cached
    np.testing.assert_array_equal(moved["law_stiffness"], changed["law_stiffness"])
    assert not _cached(equilibrium, changed["law_stiffness"])
    assert moved["law_force"] is first["law_force"]
    ident = id(model.params["law_stiffness"])
    assert _cached(equilibrium, model.params["law_stiffness"])
    del model, first, again, changed, moved
    gc.collect()
    # Dropped with its array (an entry now under that id is another, live array's).
    hit = equilibrium._ON_DEVICE.get(ident)
    assert hit is None or hit[0]() is not None


def test_params_sent_inside_a_trace_are_not_cached():
    import jax

    from ligsim.solvers import equilibrium

    model = ligsim.load_model("hinge-demo")
    params = {k: np.array(v) for k, v in model.params.items()}
    for v in params.values():
        v.flags.writeable = False  # read-only, as a model's, but never sent outside a trace
    jax.jit(lambda x: x + equilibrium._device_params(params)["law_stiffness"].sum())(1.0)
    assert not any(_cached(equilibrium, v) for v in params.values())
    assert float(jax.jit(lambda x: x * equilibrium._device_params(params)["law_stiffness"][0])(
        1.0)) == float(params["law_stiffness"][0])
