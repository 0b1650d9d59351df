"""Damped Newton for one condition, globalized by one of two step tests.

Levenberg–Marquardt with a backtracking line search on the residual norm (the default), or
Deuflhard's affine-invariant natural monotonicity test.

The core is a pure function of JAX arrays so that ``vmap`` batches it over conditions; it
returns the tangent it ended with, from which :mod:`ligsim.solvers.equilibrium`
differentiates the solution by the implicit function theorem.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import IntEnum
from typing import Any

import jax
import jax.numpy as jnp

__all__ = ["NewtonOptions", "Status", "newton_solve", "uses_lapack"]

Array = Any


class Status(IntEnum):
    """Outcome of one equilibrium solve."""

    CONVERGED = 0
    MAX_ITERATIONS = 1
    STALLED = 2
    NOT_FINITE = 3


STATUS_MESSAGES = {
    Status.CONVERGED: "converged: every residual is within its tolerance",
    Status.MAX_ITERATIONS: "stopped at the iteration limit before reaching the tolerances",
    Status.STALLED: "stalled: no step reduced the residual (singular or non-smooth system)",
    Status.NOT_FINITE: "the residual became NaN or infinite",
}


@dataclass(frozen=True)
class NewtonOptions:
    """Static solver options (hashable, so they key the compilation cache).

    Attributes
    ----------
    max_iter : int
        Newton iterations per solve.
    max_rotation_step, max_translation_step : float
        Largest change of one coordinate in one iteration (rad, m): keeps a step from
        jumping across a tension-only kink or out of the physical range.
    line_search : int
        Most backtracking halvings per iteration.
    globalization : {"residual", "natural"}
        How a step is accepted. ``"residual"``: Levenberg–Marquardt steps, halved until the
        squared residual norm drops (Armijo). ``"natural"``: full Newton steps, halved until
        Deuflhard's natural monotonicity test passes, ``|J_k^-1 r(x_k + λ d)| <= (1 - λ/4)
        |J_k^-1 r(x_k)|`` (displacements scaled by the step limits). The natural test is
        affine invariant: it weighs a residual by the displacement it implies, so a soft
        mode (a knee under a small manual moment, its stiffnesses spanning 10^6) is not
        drowned by round-off-sized residuals of the stiff ones, which stall the residual
        test there. A step whose test fails at every halving ends the solve as stalled.
    """

    max_iter: int = 60
    max_rotation_step: float = 0.25
    max_translation_step: float = 0.01
    line_search: int = 8
    globalization: str = "residual"

    def __post_init__(self) -> None:
        if self.globalization not in ("residual", "natural"):
            raise ValueError(f"globalization: must be 'residual' or 'natural'; got "
                             f"{self.globalization!r}")


#: Largest system :func:`_eliminate` unrolls into the program; larger ones loop over the
#: pivots. Measured (``vmap`` over 1024 damped steps, 2-core x86-64, JAX 0.10.2, idle): 6
#: unknowns 1.5 µs unrolled, 2.1 looped, 3.3 by LAPACK's LU; 13 unknowns 6.2 (compiling
#: 4.9 s), 7.8 (0.6 s) and 11.9; 18 unknowns 16.7 (15 s), 19.6 and 19.3.
UNROLLED_MAX = 8


def _eliminate(normal: Array, rhs: Array) -> Array:
    """``normal^-1 rhs`` by Gaussian elimination without pivoting.

    The damped normal matrix is symmetric positive definite, for which elimination needs no
    pivoting (it is as stable as Cholesky); a singular one gives a non-finite step, which the
    line search rejects (and the damping then grows). Unrolled up to :data:`UNROLLED_MAX`
    unknowns, a loop over the pivots above. No LAPACK call, so that chunks of a batch may run
    on every CPU at once (:func:`ligsim.solvers.equilibrium.concurrent_chunks`).
    """
    n = normal.shape[0]
    if n <= UNROLLED_MAX:
        rows, b = [normal[i] for i in range(n)], [rhs[i] for i in range(n)]
        for k in range(n):
            for i in range(k + 1, n):
                f = rows[i][k] / rows[k][k]
                rows[i], b[i] = rows[i] - f * rows[k], b[i] - f * b[k]
        x: list[Array] = [jnp.zeros(())] * n
        for i in reversed(range(n)):
            total = b[i]
            for j in range(i + 1, n):
                total = total - rows[i][j] * x[j]
            x[i] = total / rows[i][i]
        return jnp.stack(x)
    index = jnp.arange(n)

    def forward(k, state):
        a, b = state
        f = jnp.where(index > k, a[:, k] / a[k, k], 0.0)
        return a - f[:, None] * a[k], b - f * b[k]

    a, b = jax.lax.fori_loop(0, n, forward, (normal, rhs))

    def backward(i, x):  # x[k:] still zero when row k is solved
        k = n - 1 - i
        return x.at[k].set((b[k] - a[k] @ x) / a[k, k])

    return jax.lax.fori_loop(0, n, backward, jnp.zeros(n))


def _step(jac: Array, res: Array, damping: Array, scale: Array) -> Array:
    """Solve ``min |J d + r|² + damping |D d|²`` by its normal equations.

    ``(J^T J + damping D²) d = -J^T r``: cheaper than a QR of the stacked system in batched
    CPU runs. Squaring the condition number is harmless here: the residual, not the step,
    decides convergence, and ``D`` scales the columns. Solved by :func:`_eliminate`.
    """
    normal = jnp.sum(jac[:, :, None] * jac[:, None, :], axis=0) + damping * jnp.diag(scale**2)
    rhs = -jnp.sum(jac * res[:, None], axis=0)
    return _eliminate(normal, rhs)


def uses_lapack(options: NewtonOptions) -> bool:
    """Whether a solve with ``options`` calls LAPACK (the natural test's LU of the tangent).

    jaxlib 0.10's batched LAPACK kernels split a large batch over XLA's intra-op thread pool
    and wait for the parts, so programs that call them must leave a pool thread free.
    """
    return options.globalization == "natural"


def _natural_body(linear: Callable, scaled: Callable, done: Callable, step_limit: Array,
                  line_search: int) -> Callable:
    """One trip of Newton globalized by the natural monotonicity test (Deuflhard).

    The full Newton step ``d = -J^-1 r``, clipped to the step limits, is halved until
    ``|J^-1 r(x + λ d)| <= (1 - λ/4) |J^-1 r(x)|`` in step-limit units, λ being the
    fraction of the full step taken (the halving times the clip), with ``J`` the tangent at
    ``x``. Each trip linearizes at ``x`` (three solves with the tangent per trial: cheap for
    the small systems here) and takes one step, its trials by residuals; a converged solve
    takes one trip more, without a step, for the tangent at its solution. ``linear``,
    ``scaled``, ``done`` and the state tuple are :func:`newton_solve`'s.
    """

    def body(state):
        x, r, _, valid, damping, it, status = state
        r_x, tangent = linear(x)
        # The first trip gives the first residual and the start's status.
        first = (it == 0) & ~valid & (status < 0)
        r = jnp.where(first, r_x, r)
        status = jnp.where(first, _status_at(r_x, done), status)
        stepping = status < 0
        jac = tangent[0]
        full = jnp.linalg.solve(jac, -r)
        size = jnp.linalg.norm(full / step_limit)
        clip = jnp.minimum(1.0, jnp.min(step_limit / jnp.maximum(jnp.abs(full), 1e-300)))

        def level(r_t):  # the simplified Newton correction's scaled size
            bar = jnp.linalg.norm(jnp.linalg.solve(jac, r_t) / step_limit)
            return jnp.where(jnp.all(jnp.isfinite(r_t)), bar, jnp.inf)

        def short(search):  # k = -1: the full step is not tried yet
            alpha, r_a, k = search
            fails = level(r_a) > (1.0 - alpha * clip / 4.0) * size
            return ((k < 0) | (fails & (k < line_search))) & stepping

        def halve(search):
            alpha, _, k = search
            alpha = jnp.where(k < 0, 1.0, alpha / 2)
            return alpha, scaled(x + alpha * clip * full), k + 1

        alpha, r_a, _ = jax.lax.while_loop(short, halve, (2.0, r, -1))
        accepted = (stepping & jnp.isfinite(size)
                    & (level(r_a) <= (1.0 - alpha * clip / 4.0) * size))
        x_new = jnp.where(accepted, x + alpha * clip * full, x)
        r_new = jnp.where(accepted, r_a, r)
        moved = jnp.where(
            ~jnp.all(jnp.isfinite(r_new)), int(Status.NOT_FINITE),
            jnp.where(done(r_new), int(Status.CONVERGED),
                      jnp.where(accepted, -1, int(Status.STALLED))))
        status = jnp.where(stepping, moved, status)
        return x_new, r_new, tangent, ~accepted, damping, it + stepping, status

    return body


def _status_at(r: Array, done: Callable) -> Array:
    """Status of a point with scaled residual ``r``: not finite, converged or -1 (running)."""
    return jnp.where(~jnp.all(jnp.isfinite(r)), int(Status.NOT_FINITE),
                     jnp.where(done(r), int(Status.CONVERGED), -1))


def newton_solve(
    residual: Callable[[Array], Array],
    x0: Array,
    tolerance: Array,
    step_limit: Array,
    options: NewtonOptions,
    linearize: Callable[[Array], tuple[Array, ...]] | None = None,
    max_iter: Array | None = None,
) -> tuple[Array, dict[str, Array]]:
    """Drive ``residual(x)`` to within ``tolerance`` componentwise.

    The solve is a loop of trips, each with one linearization; the program holds one
    linearization and one residual. The residual globalization linearizes at the start
    (which gives the first residual), then at each step's trial point, which a full step
    accepts, so the next step has its tangent; a backtracked step (its trials by residuals
    only) is followed by a trip that linearizes where it ended and takes no step. The
    natural one linearizes at the current point each trip (its steps backtrack often, and
    its trials are residuals). Either way a converged solve ends with one more trip if its
    last linearization was not at its solution, so it returns the tangent there.

    Parameters
    ----------
    residual : callable
        ``x (n,) -> r (n,)``, generalized forces on the free coordinates (N, N·m).
    x0 : array, shape (n,)
        Start (warm start from the previous step of a sequence).
    tolerance : array, shape (n,)
        Acceptable ``|r_i|`` (N or N·m).
    step_limit : array, shape (n,)
        Largest change of each unknown per iteration (rad or m).
    options : NewtonOptions
    linearize : callable, optional
        ``x (n,) -> (r (n,), dr/dx (n, n))`` or ``(r, dr/dx, extra)`` in one pass (closed
        form; ``extra`` (m, n): any other rows taken with the tangent); forward-mode
        autodiff of ``residual`` when omitted. Exact Newton: every step uses the tangent at
        the current point.
    max_iter : int array, optional
        The iteration limit as a traced value, in place of ``options.max_iter``: solves
        that differ only in their limit then share one compiled program.

    Returns
    -------
    x : array, shape (n,)
    info : dict
        ``status`` (:class:`Status` as float), ``iterations`` (float), ``residual``
        (r at x, N or N·m), ``tangent`` (dr/dx (n, n) at the last linearization: at ``x``
        when converged) and ``extra`` (its extra rows, (m, n); (0, n) without).
    """
    scaled = lambda x: residual(x) / tolerance  # noqa: E731
    limit = options.max_iter if max_iter is None else max_iter

    def linear(x):  # (r, (dr/dx, extra)), r and dr/dx in tolerance units
        if linearize is None:
            return scaled(x), (jax.jacfwd(scaled)(x), jnp.zeros((0, x.shape[0])))
        r, jac, *extra = linearize(x)
        rows = extra[0] if extra else jnp.zeros((0, x.shape[0]))
        return r / tolerance, (jac / tolerance[:, None], rows)

    def merit(r):
        return jnp.where(jnp.all(jnp.isfinite(r)), 0.5 * jnp.sum(r**2), jnp.inf)

    def done(r):
        return jnp.all(jnp.abs(r) <= 1.0)

    def cond(state):
        *_, valid, _, it, status = state
        # Past the limit or the tolerances a condition stops, except that it linearizes at
        # its start first (which gives its first residual), and that a converged one whose
        # tangent is not at its solution takes one more linearization there.
        return (((it < limit) & (status < 0))
                | (~valid & ((it == 0) | (status == int(Status.CONVERGED)))))

    def body(state):
        # One linearization per trip: at the trial point x + d while the tangent at x is at
        # hand (valid), else at x itself (a trip that takes no step). No batch-wide choice:
        # under vmap every condition runs its own trips, with the iterates it has alone.
        x, r, tangent, valid, damping, it, status = state
        jac = tangent[0]
        stepping = valid & (status < 0)
        scale = jnp.maximum(jnp.linalg.norm(jac, axis=0), 1e-12)
        d = _step(jac, r, damping, scale)
        # Clip so no coordinate moves more than its step limit.
        d = d * jnp.minimum(1.0, jnp.min(step_limit / jnp.maximum(jnp.abs(d), 1e-300)))
        r_z, tangent_z = linear(jnp.where(stepping, x + d, x))
        current = 0.5 * jnp.sum(r**2)

        # Backtrack from the full step: halve until the merit drops (Armijo), at most
        # ``line_search`` times, with residuals only. Usually the full step passes.
        def short(search):
            alpha, r_a, k = search
            return ((merit(r_a) >= current * (1.0 - 1e-4 * alpha)) & (k < options.line_search)
                    & stepping)

        def halve(search):
            alpha, _, k = search
            return alpha / 2, scaled(x + alpha / 2 * d), k + 1

        alpha, r_a, k = jax.lax.while_loop(short, halve, (1.0, r_z, 0))
        accepted = stepping & (merit(r_a) < current * (1.0 - 1e-4 * alpha))
        whole = accepted & (k == 0)
        x_new = jnp.where(accepted, x + alpha * d, x)
        r_new = jnp.where(accepted, r_a, r)
        stepped = jnp.where(whole, damping * 0.1, damping * 10.0)
        damping = jnp.where(stepping, jnp.clip(stepped, 1e-14, 1e10), damping)
        moved = jnp.where(
            ~jnp.all(jnp.isfinite(r_new)),
            int(Status.NOT_FINITE),
            jnp.where(done(r_new), int(Status.CONVERGED),
                      jnp.where(damping >= 1e10, int(Status.STALLED), -1)),
        )
        # A trip at x itself gives its residual (the first one) and, before the first step,
        # its status. The tangent stays valid after a full step (taken at x_new) and a
        # rejected one (x unchanged); a backtracked step needs a linearization at x_new.
        r_new = jnp.where(stepping, r_new, r_z)
        status = jnp.where(stepping, moved,
                           jnp.where(status < 0, _status_at(r_z, done), status))
        keep = whole | ~stepping
        tangent = jax.tree.map(lambda new, old: jnp.where(keep, new, old), tangent_z, tangent)
        valid = ~stepping | whole | ~accepted
        return x_new, r_new, tangent, valid, damping, it + stepping, status

    if options.globalization == "natural":
        body = _natural_body(linear, scaled, done, step_limit, options.line_search)
    r0, status0 = jnp.zeros_like(x0), jnp.asarray(-1)  # the first trip computes them
    # The shapes of the tangent and its extra rows, without computing them.
    tangent0 = jax.tree.map(lambda a: jnp.zeros(a.shape, a.dtype),
                            jax.eval_shape(lambda y: linear(y)[1], x0))
    init = (x0, r0, tangent0, jnp.asarray(False), jnp.asarray(1e-10), jnp.asarray(0), status0)
    x, r, (jac, extra), _, _, it, status = jax.lax.while_loop(cond, body, init)
    status = jnp.where(status < 0, int(Status.MAX_ITERATIONS), status)
    # Floats, not ints: derivative rules need differentiable-typed outputs.
    info = {"status": status.astype(float), "iterations": it.astype(float)}
    return x, {**info, "residual": r * tolerance, "tangent": jac * tolerance[:, None],
               "extra": extra}
