"""Batched quasi-static equilibrium: solve ``Q_free(q) = 0`` for many conditions at once.

A condition is a set of prescribed coordinate values and load values. Every condition of a
batch is solved by the same compiled, ``vmap``-ed damped Newton; derivatives of any output
with respect to model parameters come from the implicit function theorem
(a custom JVP rule at the solution), never from differentiating the iterations.
"""

from __future__ import annotations

import os
import re
import weakref
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import partial
from typing import Any, Literal

import jax
import jax.numpy as jnp
import numpy as np
import xarray as xr
from numpy.typing import ArrayLike, NDArray

from ligsim._errors import ConvergenceError, ProtocolError
from ligsim._version import __version__
from ligsim.model.forces import element_forces
from ligsim.model.kinematics import element_lengths, measures, moment_arms, slack_lengths
from ligsim.model.labels import unit_coords
from ligsim.model.model import Model, Structure
from ligsim.model.statics import forces_and_stiffness, generalized_forces
from ligsim.progress import CompileNotice
from ligsim.solvers.newton import NewtonOptions, Status, newton_solve, uses_lapack
from ligsim.solvers.parameters import check_parameters, split_parameters
from ligsim.solvers.result import Equilibrium

__all__ = [
    "SolverOptions",
    "derivative_dataset",
    "equilibrium_derivatives",
    "parameter_vector",
    "solve_batch",
    "solve_equilibrium",
    "with_parameters",
]

Array = Any


@dataclass(frozen=True)
class SolverOptions:
    """Tolerances and Newton settings of an equilibrium solve.

    Attributes
    ----------
    tol_force : float
        Largest residual generalized force on a free translation (N).
    tol_moment : float
        Largest residual generalized moment on a free rotation (N·m).
    newton : NewtonOptions
        Iteration limit, step limits and line search.
    actuators : tuple of (int, int)
        ``(element, coordinate)`` index pairs: the tension of each ``ConstantForce`` element
        is an unknown whose equation is the equilibrium of the (prescribed) coordinate — a
        rig's controller at equilibrium, e.g. the quadriceps holding a flexion angle.
    """

    tol_force: float = 1e-6
    tol_moment: float = 1e-6
    newton: NewtonOptions = field(default_factory=NewtonOptions)
    actuators: tuple[tuple[int, int], ...] = ()


# Jitted once per structure: inside vmap, grad and the Newton loop the solver calls these
# many times, and tracing a jitted call reuses its jaxpr instead of re-tracing the Python.
_generalized_forces = jax.jit(generalized_forces, static_argnums=0)
_lengths = jax.jit(element_lengths, static_argnums=0)
_forces = jax.jit(element_forces, static_argnums=0)
_measures = jax.jit(measures, static_argnums=0)
_forces_and_stiffness = jax.jit(forces_and_stiffness, static_argnums=0)
_moment_arms = jax.jit(moment_arms, static_argnums=0)


#: Device copies of read-only arrays (a model's ``params``), by identity, each dropped with
#: its array: a model's numbers cannot change in place, so a repeated solve of the same
#: model transfers only the arrays that differ (measured: 1.7 ms of a 93 ms solve of 1000).
_ON_DEVICE: dict[int, tuple[weakref.ref, Array]] = {}


def _forget(ident: int):
    """The weakref callback that drops array ``ident``'s device copy."""
    return lambda _ref: _ON_DEVICE.pop(ident, None)


def _jnp_params(params: Mapping[str, Array]) -> dict[str, Array]:
    """``params`` on the device in one transfer (an ``asarray`` per entry cost ~8 ms)."""
    return dict(jax.device_put(dict(params)))


def _device_params(params: Mapping[str, Array]) -> dict[str, Array]:
    """:func:`_jnp_params` with cached copies of read-only arrays, for calls outside a trace.

    Only :func:`solve_equilibrium` uses it: inside a trace a cached array would enter the
    program as a constant, where :func:`_jnp_params` gives a traced transfer.
    """
    out, fresh = {}, {}
    for key, value in params.items():
        hit = _ON_DEVICE.get(id(value))
        if hit is not None and hit[0]() is value:
            out[key] = hit[1]
        else:
            fresh[key] = value
    moved = _jnp_params(fresh)
    for key, value in fresh.items():
        if (isinstance(value, np.ndarray) and not value.flags.writeable
                and not isinstance(moved[key], jax.core.Tracer)):
            _ON_DEVICE[id(value)] = (weakref.ref(value, _forget(id(value))), moved[key])
    return {key: out[key] if key in out else moved[key] for key in params}


def _solve_one(structure, options, params, slack, q_base, load_values, x0,
               max_iter: Array | None = None):
    """Equilibrium of one condition; returns a dict of outputs for that condition.

    The unknowns are the free coordinates followed by the actuator tensions. Each condition
    runs its own iterates, also under ``vmap`` (the batch shares nothing but its program).
    ``max_iter``: a traced iteration limit in place of ``options.newton.max_iter``.
    Derivatives of the solution (and of the reactions) come from the implicit function
    theorem (:func:`_equilibrium`), never from the iterations.
    """
    n_free = len(structure.free)
    equations, prescribed = _balanced(structure, options)
    if equations.size:
        x, reactions, info = _equilibrium(structure, options, params, slack, q_base,
                                          load_values, x0, max_iter)
    else:
        x = x0
        info = {"status": jnp.asarray(0.0), "iterations": jnp.asarray(0.0),
                "residual": jnp.zeros(0)}
        total = _all_forces(structure, options, params, slack, q_base, load_values, x)
        reactions = -total[prescribed]
    q, params = _state_of(structure, options, params, q_base, x)
    lengths = _lengths(structure, params, q)
    return {
        "q": q,
        "lengths": lengths,
        "forces": _forces(structure, params, lengths, slack),
        "actuator_forces": x[n_free:],
        "reactions": reactions,
        "measures": _measures(structure, params, q),
        **info,
    }


def _state_of(structure, options, params, q_base, x):
    """Coordinates and params of the unknowns ``x`` (free coordinates, then tensions)."""
    n_free = len(structure.free)
    q = q_base.at[jnp.asarray(structure.free, int)].set(x[:n_free])
    if not options.actuators:
        return q, params
    act_elements = jnp.asarray([a[0] for a in options.actuators], int)
    tensions = params["law_force"].at[act_elements].set(x[n_free:])
    return q, {**params, "law_force": tensions}


def _balanced(structure, options) -> tuple[np.ndarray, np.ndarray]:
    """Coordinates whose generalized force the unknowns balance, and the prescribed ones."""
    return (np.asarray(list(structure.free) + [a[1] for a in options.actuators], int),
            np.asarray(structure.prescribed, int))


def _newton(structure, options, params, slack, q_base, load_values, x0, max_iter):
    """Newton's solve of one condition: ``(x, info)`` (:func:`newton_solve`'s info).

    Its linearization carries, besides the tangent of the balanced equations, the rows of
    the prescribed coordinates (``info["extra"]``): the reactions' tangent.
    """
    free = jnp.asarray(structure.free, int)
    equations, prescribed = _balanced(structure, options)
    act_elements = jnp.asarray([a[0] for a in options.actuators], int)

    def residual(x):
        return _all_forces(structure, options, params, slack, q_base, load_values, x)[equations]

    def linearize(x):
        q, p = _state_of(structure, options, params, q_base, x)
        total, stiffness = _forces_and_stiffness(structure, p, q, load_values, slack)
        jac = stiffness[:, free]
        if options.actuators:  # dQ/dT of a constant-force element is its moment arm
            arms = _moment_arms(structure, p, q)[act_elements]
            jac = jnp.concatenate([jac, arms.T], axis=1)
        return total[equations], jac[equations], jac[prescribed]

    balanced = equations.tolist()
    rotation = jnp.asarray([structure.coordinate_types[i] == "rotation" for i in balanced])
    tol = jnp.where(rotation, options.tol_moment, options.tol_force)
    limit = jnp.where(rotation, options.newton.max_rotation_step,
                      options.newton.max_translation_step)
    limit = limit.at[len(structure.free):].set(1e4)  # tensions may move 10 kN per step
    return newton_solve(residual, x0, tol, limit, options.newton, linearize, max_iter)


#: What :func:`_equilibrium` returns of Newton's info (the tangent stays inside).
_INFO = ("status", "iterations", "residual")


@partial(jax.custom_jvp, nondiff_argnums=(0, 1))
def _equilibrium(structure, options, params, slack, q_base, load_values, x0, max_iter):
    """``(x, reactions, info)`` of one condition, differentiable by the implicit function.

    At a solution ``Q_eq(x, a) = 0`` (``a``: params, slack, coordinates, loads), so
    ``dx = -K^-1 ∂Q_eq/∂a da`` with ``K = ∂Q_eq/∂x`` the tangent Newton ended with, and the
    reactions ``-Q_p`` move by ``-(∂Q_p/∂a da + ∂Q_p/∂x dx)``. One derivative of the
    generalized forces in ``a`` serves both; the iterations are never differentiated.
    """
    x, info = _newton(structure, options, params, slack, q_base, load_values, x0, max_iter)
    _, prescribed = _balanced(structure, options)
    reactions = jnp.zeros(0)
    if prescribed.size:  # only prescribed coordinates have reactions
        total = _all_forces(structure, options, params, slack, q_base, load_values, x)
        reactions = -total[prescribed]
    return x, reactions, {k: info[k] for k in _INFO}


def _all_forces(structure, options, params, slack, q_base, load_values, x):
    """Generalized forces on every coordinate at the unknowns ``x`` (N, N·m)."""
    q, p = _state_of(structure, options, params, q_base, x)
    return _generalized_forces(structure, p, q, load_values, slack)


@_equilibrium.defjvp
def _equilibrium_jvp(structure, options, primals, tangents):
    params, slack, q_base, load_values, x0, max_iter = primals
    x, info = _newton(structure, options, params, slack, q_base, load_values, x0, max_iter)
    equations, prescribed = _balanced(structure, options)
    total, d_total = jax.jvp(
        lambda p, s, qb, lv: _all_forces(structure, options, p, s, qb, lv, x),
        primals[:4], tangents[:4])
    dx = -jnp.linalg.solve(info["tangent"], d_total[equations])
    reactions = d_reactions = jnp.zeros(0)  # as the primal, which computes none
    if prescribed.size:
        reactions = -total[prescribed]
        d_reactions = -(d_total[prescribed] + info["extra"] @ dx)
    out_info = {k: info[k] for k in _INFO}
    zeros = jax.tree.map(jnp.zeros_like, out_info)
    return (x, reactions, out_info), (dx, d_reactions, zeros)


@partial(jax.jit, static_argnums=(0, 1))
def solve_batch(
    structure: Structure,
    options: SolverOptions,
    params: Mapping[str, Array],
    q_base: Array,
    load_values: Array,
    x0: Array,
    per_condition: Mapping[str, Array] | None = None,
    max_iter: Array | None = None,
) -> dict[str, Array]:
    """Compiled core: solve ``n`` conditions; every array input has a leading axis ``n``.

    Parameters
    ----------
    structure, options : static
    params : dict of arrays
        SI parameters shared by the batch.
    per_condition : dict of arrays, optional
        Entries of ``params`` that differ between conditions, each with a leading axis
        ``n``; ``slack`` is then per condition too, shape (n, n_elements).
    q_base : array, shape (n, n_coords)
        Every coordinate; prescribed and locked ones hold their values.
    load_values : array, shape (n, n_loads)
    x0 : array, shape (n, n_free)
        Starting values of the free coordinates.
    max_iter : int array, optional
        Newton's iteration limit as a traced value (else ``options.newton.max_iter``), so
        that batches that differ only in their limit share one compiled program.
    """
    if per_condition:
        def one(q, loads, x, changed):
            merged = {**params, **changed}
            slack = slack_lengths(structure, merged)
            return {**_solve_one(structure, options, merged, slack, q, loads, x,
                                 max_iter=max_iter), "slack": slack}

        return jax.vmap(one)(q_base, load_values, x0, dict(per_condition))
    slack = slack_lengths(structure, params)
    one = partial(_solve_one, structure, options, params, slack, max_iter=max_iter)
    out = jax.vmap(one)(q_base, load_values, x0)
    out["slack"] = slack
    return out


def _batch_size(values: Sequence[Array]) -> int:
    shapes = [np.shape(v) for v in values]
    try:
        shape = np.broadcast_shapes(*shapes) if shapes else ()
    except ValueError:
        rule = "condition arrays must broadcast together"
        raise ProtocolError(f"{rule}; got shapes {shapes}") from None
    if len(shape) > 1:
        raise ProtocolError(f"conditions must be scalars or 1-D arrays; got shape {shape}")
    return shape[0] if shape else 1


def condition_arrays(
    model: Model,
    prescribed: Mapping[str, ArrayLike] | None,
    loads: Mapping[str, ArrayLike] | None,
    q0: ArrayLike | None,
    *,
    size: int | None = None,
    defaults: Mapping[str, np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``q_base (n, n_coords)``, ``load_values (n, n_loads)`` and ``x0 (n, n_free)`` (SI).

    ``size`` fixes ``n`` (else the broadcast of the given values); ``defaults`` may hold
    per-condition ``coordinate_value`` (n, n_coords) and ``load_value`` (n, n_loads) for
    what ``prescribed`` and ``loads`` leave unset (else the model's values).
    """
    s = model.structure
    prescribed, loads = dict(prescribed or {}), dict(loads or {})
    presc_names = [s.coordinate_names[i] for i in s.prescribed]
    for name in prescribed:
        if name not in presc_names:
            raise ProtocolError(
                f"{model.source}: prescribed.{name}: must name a prescribed coordinate "
                f"({', '.join(presc_names) or 'the model has none'}); got {name!r}"
            )
    for name in loads:
        if name not in s.load_names:
            raise ProtocolError(
                f"{model.source}: loads.{name}: must name a load of the model "
                f"({', '.join(s.load_names) or 'the model has none'}); got {name!r}"
            )
    values = [*prescribed.values(), *loads.values()]
    for name, v in [*prescribed.items(), *loads.items()]:
        if not np.all(np.isfinite(np.asarray(v, dtype=float))):
            raise ProtocolError(f"{model.source}: {name}: must be finite; got {v!r}")
    n = _batch_size(values) if size is None else size
    defaults = dict(defaults or {})
    q_base = np.array(np.broadcast_to(
        defaults.get("coordinate_value", model.params["coordinate_value"]),
        (n, len(s.coordinate_names))))
    for name, v in prescribed.items():
        q_base[:, s.coordinate_names.index(name)] = np.broadcast_to(np.asarray(v, float), n)
    load_values = np.array(np.broadcast_to(
        defaults.get("load_value", model.params["load_value"]), (n, len(s.load_names))))
    for name, v in loads.items():
        load_values[:, s.load_names.index(name)] = np.broadcast_to(np.asarray(v, float), n)
    free = list(s.free)
    if q0 is None:
        x0 = q_base[:, free]
    else:
        q0 = np.asarray(q0, dtype=float)
        if q0.shape[-1] != len(s.coordinate_names):
            raise ProtocolError(
                f"q0: must have one value per coordinate ({len(s.coordinate_names)}); "
                f"got shape {q0.shape}"
            )
        x0 = np.broadcast_to(q0, (n, q0.shape[-1]))[:, free]
    return q_base, load_values, np.ascontiguousarray(x0)


def actuator_pairs(
    model: Model, actuators: Mapping[str, str] | None
) -> tuple[tuple[int, int], ...]:
    """Index pairs ``(element, coordinate)`` of ``{element: prescribed coordinate}``."""
    s, pairs = model.structure, []
    presc = [s.coordinate_names[i] for i in s.prescribed]
    for element, coordinate in (actuators or {}).items():
        if element not in s.element_names or \
                s.element_laws[s.element_names.index(element)] != "ConstantForce":
            raise ProtocolError(f"{model.source}: actuators.{element}: must name a "
                                f"ConstantForce element; got {element!r}")
        if coordinate not in presc:
            raise ProtocolError(f"{model.source}: actuators.{element}: must name a prescribed "
                                f"coordinate ({', '.join(presc) or 'none'}); got {coordinate!r}")
        pairs.append((s.element_names.index(element), s.coordinate_names.index(coordinate)))
    return tuple(pairs)


def initial_unknowns(model: Model, x_free: np.ndarray, pairs: tuple,
                     params: Mapping[str, Array] | None = None) -> np.ndarray:
    """Starting unknowns: free coordinates, then each actuator's current tension (N)."""
    params = model.params if params is None else params
    tensions = np.asarray(params["law_force"])[[e for e, _ in pairs]]
    return np.hstack([x_free, np.broadcast_to(tensions, (x_free.shape[0], len(pairs)))])


#: The batch sizes :func:`solve_batch` is compiled for by :func:`solve_equilibrium`: any
#: number of conditions runs as padded chunks of these, so a new batch size compiles nothing
#: new and the solver's working memory is bounded by the largest chunk.
CHUNK_SIZES = (4, 16, 64, 256, 1024, 4096)

#: Smallest share of a batch worth a CPU thread of its own.
_MIN_SHARD = 256

def _cpus() -> int:
    """CPUs this process may run on (its affinity where the OS has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def concurrent_chunks(lapack: bool = True) -> int:
    """Chunks solved at once: every CPU, or one fewer (at least one) if ``lapack``.

    XLA runs each chunk on its intra-op thread pool (one thread per CPU). jaxlib's batched
    LAPACK kernels (the natural globalization's LU) split a large batch over that same pool,
    then wait for the parts: as many concurrent chunks as pool threads can each hold a thread
    while waiting for parts that no thread is left to run (two 4096-condition chunks on 2 CPUs
    hung for good, both pool threads blocked in ``ParallelBatchMap`` inside
    ``lapack_dgetrf``). One pool thread kept free always runs the parts. The residual
    globalization's damped steps call no LAPACK (:func:`ligsim.solvers.newton.uses_lapack`).
    """
    return _cpus() if not lapack else max(1, _cpus() - 1)


def chunk_plan(n: int, workers: int) -> list[tuple[int, int, int]]:
    """``(start, stop, size)`` of the chunks that solve ``n`` conditions on ``workers`` threads.

    Chunks take the largest of :data:`CHUNK_SIZES` that still gives every thread a share
    (``size <= ceil(n / workers)``; the smallest size at least); the remainder runs in the
    smallest size that holds it. ``stop - start`` conditions are real, the rest padding.
    """
    target = -(-n // max(workers, 1))
    size = max([c for c in CHUNK_SIZES if c <= target], default=CHUNK_SIZES[0])
    plan = [(a, min(a + size, n)) for a in range(0, n, size)]
    return [(a, e, size if e - a == size else
             min(c for c in CHUNK_SIZES if c >= e - a)) for a, e in plan]


#: The chunk programs :func:`_solve_sharded` has run in this process (structure, options,
#: chunk size, per-condition shapes), whose first chunk need not run alone.
_RAN: set[tuple] = set()


def _solve_sharded(structure: Structure, options: SolverOptions, params: Mapping[str, Array],
                   *conditions: np.ndarray,
                   per_condition: Mapping[str, np.ndarray] | None = None,
                   label: str = "equilibrium") -> dict[str, np.ndarray]:
    """:func:`solve_batch` over fixed-size chunks of the conditions, spread over CPU threads.

    Every chunk has one of :data:`CHUNK_SIZES` (a short one is padded by repeating its last
    condition), so batches of any size reuse the same few compiled programs. XLA releases
    the GIL while it runs, so :func:`concurrent_chunks` chunks run at once. Padding cannot
    change a condition's iterates: each condition of a batch runs its own. A compile longer
    than a second shows ``compiling <label> solver…`` on a terminal.
    """
    n = conditions[0].shape[0]
    per = dict(per_condition) if per_condition else None
    arrays = [*conditions, *(per or {}).values()]
    n_cond = len(conditions)

    def chunk(part: tuple[int, int, int]) -> dict[str, np.ndarray]:
        a, e, size = part
        piece = [np.concatenate([c[a:e], np.repeat(c[e - 1:e], size - (e - a), axis=0)])
                 for c in arrays]
        changed = dict(zip(per, piece[n_cond:], strict=True)) if per else None
        out = solve_batch(structure, options, params, *piece[:n_cond], changed)
        return {k: np.asarray(v) if k == "slack" and per is None else np.asarray(v)[:e - a]
                for k, v in out.items()}

    if n == 0:
        out = solve_batch(structure, options, params, *conditions, per)
        return {k: np.asarray(v) for k, v in out.items()}
    plan = chunk_plan(n, min(_cpus(), max(n // _MIN_SHARD, 1)))
    # The first chunk of each size not yet run in this process runs on this thread (compiling
    # it), so no two threads ever compile at once; the other chunks then spread over the
    # threads.
    shapes = tuple((c.shape[1:], c.dtype.str) for c in arrays)
    program = {size: (structure, options, size, shapes, tuple(per or ())) for *_, size in plan}
    first = {size: i for i, (_, _, size) in reversed(list(enumerate(plan)))
             if program[size] not in _RAN}
    with CompileNotice(label):
        done = {i: chunk(plan[i]) for i in sorted(first.values())}
    _RAN.update(program[size] for size in first)
    rest = [i for i in range(len(plan)) if i not in done]
    threads = min(concurrent_chunks(uses_lapack(options.newton)), len(rest))
    if threads > 1:
        # Threads live for this call only (as before chunking): none outlives the solve.
        with ThreadPoolExecutor(threads, thread_name_prefix="ligsim-solve") as pool:
            done.update(zip(rest, pool.map(chunk, [plan[i] for i in rest]), strict=True))
    else:
        done.update((i, chunk(plan[i])) for i in rest)
    parts = [done[i] for i in range(len(plan))]
    return {k: parts[0][k] if k == "slack" and per is None
            else np.concatenate([p[k] for p in parts]) for k in parts[0]}


def solve_equilibrium(
    model: Model,
    *,
    prescribed: Mapping[str, ArrayLike] | None = None,
    loads: Mapping[str, ArrayLike] | None = None,
    parameters: Mapping[str, ArrayLike] | None = None,
    q0: ArrayLike | None = None,
    tol_force: float = 1e-6,
    tol_moment: float = 1e-6,
    max_iter: int = 60,
    actuators: Mapping[str, str] | None = None,
    on_fail: Literal["raise", "flag"] = "raise",
    globalization: Literal["residual", "natural"] = "residual",
) -> xr.Dataset:
    """Quasi-static equilibrium of ``model`` for one or many conditions.

    Parameters
    ----------
    model : Model
    prescribed : mapping of str to array-like, optional
        Values of prescribed coordinates (rad or m), scalars or shape (n,).
    loads : mapping of str to array-like, optional
        Values of the model's named loads (N or N·m), scalars or shape (n,).
    parameters : mapping of str to array-like, optional
        SI values of model parameters by dotted path (``model.parameters``; a document
        value times ``model.location(path).scale``), each with the parameter's shape (all
        conditions) or a leading axis ``n`` (one per condition): the conditions solve
        ``model`` with those values, in one batch, without building new models.
    q0 : array-like, shape (n_coords,) or (n, n_coords), optional
        Starting pose; defaults to the model's coordinate values.
    tol_force, tol_moment : float
        Residual tolerances on free translations (N) and rotations (N·m).
    max_iter : int
        Newton iterations per condition.
    actuators : mapping of str to str, optional
        ``{element: coordinate}``: solve the tension of each ``ConstantForce`` element so
        that its prescribed coordinate is in equilibrium (its reaction becomes zero).
    on_fail : {"raise", "flag"}
        Raise :class:`ConvergenceError` when any condition fails, or return the result with
        its ``status`` flagged.
    globalization : {"residual", "natural"}
        Newton's step test (:class:`ligsim.solvers.newton.NewtonOptions`): the residual
        norm's line search, or the affine-invariant natural monotonicity test, for
        models whose stiffnesses span many decades under small loads.

    Returns
    -------
    xarray.Dataset
        Dims ``condition`` (n), ``coordinate``, ``element``, ``prescribed``, ``free``,
        ``channel``, ``actuator``. Variables ``q``, ``length``, ``strain``, ``force``,
        ``slack_length`` (per condition when ``parameters`` vary it), ``reaction``,
        ``residual``, ``measure``, ``actuator_force``, ``status``, ``iterations``,
        ``converged``; every variable has a ``units`` attribute (see
        :mod:`ligsim.model.labels`: ``q`` is in ``coordinate_unit``, rad or m per
        coordinate).

    Examples
    --------
    >>> import ligsim
    >>> model = ligsim.load_model("hinge-demo")
    >>> eq = ligsim.solve_equilibrium(model, loads={"flexion_moment": [0.0, 1.0]},
    ...                               parameters={"elements.lig.law.stiffness": [800.0, 900.0]})
    >>> bool(eq.converged.all()), eq.force.dims
    (True, ('condition', 'element'))
    """
    if on_fail not in ("raise", "flag"):
        raise ValueError(f"on_fail: must be 'raise' or 'flag'; got {on_fail!r}")
    pairs = actuator_pairs(model, actuators)
    newton = NewtonOptions(max_iter=max_iter, globalization=globalization)
    options = SolverOptions(tol_force, tol_moment, newton, pairs)
    given = [*(prescribed or {}).values(), *(loads or {}).values()]
    n_given = _batch_size(given) if any(np.ndim(v) for v in given) else None
    values, n = check_parameters(model, parameters, n_given)
    n = n or _batch_size(given)
    params, per_condition = split_parameters(model, values, n)
    defaults = {k: v for k, v in (per_condition or {}).items()
                if k in ("coordinate_value", "load_value")}
    defaults.update({k: params[k] for k in ("coordinate_value", "load_value")
                     if k not in defaults})
    q_base, load_values, x0 = condition_arrays(model, prescribed, loads, q0, size=n,
                                               defaults=defaults)
    x0 = initial_unknowns(model, x0, pairs, params)
    out = _solve_sharded(model.structure, options, _device_params(params), q_base,
                         load_values, x0, per_condition=per_condition, label=model.name)
    result = Equilibrium.from_arrays(model, out, actuators)
    if on_fail == "raise" and not result.converged.all():
        raise ConvergenceError(result.failure_message(), result.to_dataset())
    return result.to_dataset()


def parameter_vector(model: Model, paths: Sequence[str]) -> NDArray[np.float64]:
    """Current SI values of the dotted parameter ``paths``, flattened into one vector."""
    return np.concatenate([np.ravel(model.si_value(p)) for p in paths]) if paths else np.zeros(0)


def with_parameters(
    model: Model, paths: Sequence[str], theta: Array, params: Mapping[str, Array] | None = None
) -> dict[str, Array]:
    """``params`` with the dotted ``paths`` set from the flat SI vector ``theta``.

    Pure and differentiable in ``theta``: the building block of calibration and
    sensitivity.
    """
    out = _jnp_params(model.params if params is None else params)
    offset = 0
    for path in paths:
        loc = model.location(path)
        size = int(np.size(model.params[loc.key][loc.index]))
        shape = np.shape(model.params[loc.key][loc.index])
        out[loc.key] = out[loc.key].at[loc.index].set(
            jnp.reshape(theta[offset : offset + size], shape)
        )
        offset += size
    return out


def equilibrium_derivatives(
    model: Model,
    parameters: Sequence[str],
    *,
    prescribed: Mapping[str, ArrayLike] | None = None,
    loads: Mapping[str, ArrayLike] | None = None,
    q0: ArrayLike | None = None,
    tol_force: float = 1e-9,
    tol_moment: float = 1e-9,
    actuators: Mapping[str, str] | None = None,
) -> xr.Dataset:
    """Derivatives of equilibrium outputs with respect to SI model parameters.

    By the implicit function theorem: ``dx/dθ = -(∂Q/∂x)^-1 ∂Q/∂θ`` at the solution.

    Returns
    -------
    xarray.Dataset
        ``q`` (condition, coordinate, parameter), ``length`` and ``force`` (condition,
        element, parameter), ``reaction`` (condition, prescribed, parameter), ``measure``
        (condition, channel, parameter), ``actuator_force`` (condition, actuator,
        parameter) for the ``actuators`` given (as in :func:`solve_equilibrium`). The
        ``parameter`` labels are the paths (``path[i]`` for each number of a vector);
        units ``output_unit/parameter_unit`` per SI unit of each parameter.
    """
    pairs = actuator_pairs(model, actuators)
    options = SolverOptions(tol_force, tol_moment, actuators=pairs)
    q_base, load_values, x0 = condition_arrays(model, prescribed, loads, q0)
    x0 = initial_unknowns(model, x0, pairs)
    theta0 = jnp.asarray(parameter_vector(model, parameters))
    keys = ("q", "lengths", "forces", "reactions", "measures", "actuator_forces")

    # Loads and coordinates the conditions do not set take their values from the
    # (differentiated) params, so derivatives with respect to them are not lost.
    s = model.structure
    load_default = jnp.asarray([n not in (loads or {}) for n in s.load_names])
    coord_default = jnp.asarray([n not in (prescribed or {}) for n in s.coordinate_names])

    def outputs(theta):
        params = with_parameters(model, parameters, theta)
        values = jnp.where(load_default[None, :], params["load_value"][None, :], load_values)
        base = jnp.where(coord_default[None, :], params["coordinate_value"][None, :], q_base)
        out = solve_batch(s, options, params, base, values, x0)
        return {k: out[k] for k in keys}, out["status"]

    jac, status = jax.jacfwd(outputs, has_aux=True)(theta0)
    if np.any(np.asarray(status) != int(Status.CONVERGED)):
        raise ConvergenceError("equilibrium_derivatives: the equilibrium did not converge; "
                               "derivatives at an unconverged pose are meaningless")
    return derivative_dataset(model, {k: np.asarray(v) for k, v in jac.items()}, parameters,
                              ("condition",), {"condition": np.arange(q_base.shape[0])},
                              tuple(actuators or {}))


#: Solver output -> (dataset variable, its label dimension, the output's unit).
_DERIVED = {"q": ("q", "coordinate", "coordinate_unit"),
            "lengths": ("length", "element", "m"),
            "forces": ("force", "element", "N"),
            "reactions": ("reaction", "prescribed", "reaction_unit"),
            "measures": ("measure", "channel", "channel_unit"),
            "actuator_forces": ("actuator_force", "actuator", "N")}


def derivative_dataset(model: Model, jac: Mapping[str, np.ndarray], paths: Sequence[str],
                       dims: tuple[str, ...], coords: Mapping[str, Any],
                       actuator_names: tuple[str, ...]) -> xr.Dataset:
    """Derivatives ``jac[key]`` (``dims`` + (label, n_theta)) as a labeled dataset.

    Each variable is ``d output / d parameter`` with units ``output_unit/parameter_unit``;
    ``parameter_unit`` holds each parameter's SI unit.
    """
    s = model.structure
    variables = {}
    for key, (name, label, unit) in _DERIVED.items():
        if key in jac:
            variables[name] = ((*dims, label, "parameter"), jac[key],
                               {"units": f"{unit}/parameter_unit",
                                "long_name": f"d {name} / d parameter"})
    labels = _labels(model, paths)
    units = [si_unit(model.location(p).unit) for p in paths
             for _ in range(int(np.size(model.si_value(p))))]
    all_coords = {
        **coords, "coordinate": list(s.coordinate_names), "element": list(s.element_names),
        "prescribed": [s.coordinate_names[i] for i in s.prescribed],
        "channel": list(s.measure_channels), "actuator": list(actuator_names),
        "parameter": labels, "parameter_unit": ("parameter", units),
        **unit_coords(s, ("coordinate", "prescribed", "channel")),
    }
    ds = xr.Dataset(variables, coords=all_coords)
    ds.attrs.update(model=model.name, model_hash=model.hash, ligsim_version=__version__,
                    method="implicit function theorem at the converged equilibrium")
    return ds


def si_unit(unit: str) -> str:
    """The SI unit of a document unit: ``mm`` -> ``m``, ``N*m/deg`` -> ``N*m/rad``."""
    return re.sub(r"\b(mm|cm)\b", "m", re.sub(r"\bdeg\b", "rad", unit))


def _labels(model: Model, paths: Sequence[str]) -> list[str]:
    labels = []
    for p in paths:
        size = int(np.size(model.si_value(p)))
        labels += [p] if size == 1 else [f"{p}[{i}]" for i in range(size)]
    return labels

