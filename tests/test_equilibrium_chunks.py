"""solve_equilibrium runs any batch as padded chunks of a few fixed sizes (issue 16)."""

from __future__ import annotations

import numpy as np
import pytest

import ligsim
from ligsim.solvers.equilibrium import CHUNK_SIZES, chunk_plan, solve_batch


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
