"""Local sensitivity from implicit derivatives: batched derivatives and heat maps as data.

:func:`batch_derivatives` solves a batch of conditions (one per frame of a sweep, each with
its own warm start) and returns their equilibria *and* the implicit derivatives with
respect to :class:`~ligsim.parameters.Parameter` values, in one compiled function per model
structure: a parameter change is a traced value, never new geometry, so nothing recompiles.
The derivatives come from the implicit function theorem (the solver's custom JVP rule),
never from finite differences; :func:`local_sensitivity` turns them into tables.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from functools import partial
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from ligsim.model.model import Model
from ligsim.parameters import Parameter, apply_values
from ligsim.solvers.equilibrium import SolverOptions, actuator_pairs, solve_batch
from ligsim.solvers.function import OUTPUTS
from ligsim.solvers.newton import NewtonOptions

__all__ = ["DIFFERENTIABLE", "batch_derivatives", "local_sensitivity", "parameter_applier"]

#: Outputs of :func:`batch_derivatives` that carry derivatives (names of
#: :data:`ligsim.solvers.function.OUTPUTS`).
DIFFERENTIABLE = ("q", "length", "force", "actuator_force", "measure")


@partial(jax.jit, static_argnums=(0, 1, 2, 3))
def _solve_and_derive(structure, options, columns, apply, params, prescribed, loads, start,
                      values, max_iter):
    """Equilibria of the batch and their forward-mode derivatives in ``values``."""

    def outputs(v):
        p = apply(params, v)
        n = start.shape[0]
        q_base = jnp.tile(p["coordinate_value"], (n, 1))
        q_base = q_base.at[:, jnp.asarray(columns[0], int)].set(prescribed)
        load_rows = jnp.tile(p["load_value"], (n, 1))
        load_rows = load_rows.at[:, jnp.asarray(columns[1], int)].set(loads)
        out = solve_batch(structure, options, p, q_base, load_rows, start, max_iter=max_iter)
        named = {name: out[key] for name, (_, key) in OUTPUTS.items() if key in out}
        return {k: named[k] for k in DIFFERENTIABLE}, named

    return jax.jacfwd(outputs, has_aux=True)(values)


class _Apply:
    """``(params, values) -> params`` of fixed Parameters, hashable for ``jit``'s cache.

    Two instances are equal when they apply the same paths with the same rule and numbers
    on the same structure (bounds and priors do not enter), so models that differ only in
    their values share one compiled function.
    """

    def __init__(self, model: Model, parameters: tuple[Parameter, ...]):
        self.model, self.parameters = model, parameters
        self.key = (model.structure, tuple((p.paths, p.is_group, p.combine, p.reference,
                                            p.weights) for p in parameters))
        self._hash = hash(self.key)

    def __call__(self, params: Mapping[str, Any], values: Any) -> dict[str, Any]:
        return apply_values(self.model, self.parameters, values, params)

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other: object) -> bool:
        return isinstance(other, _Apply) and other.key == self.key


def parameter_applier(model: Model, parameters: Sequence[Parameter]) -> Any:
    """A hashable pure function ``(params, values) -> params`` of fixed ``parameters``.

    :func:`ligsim.parameters.apply_values` closed over ``model`` and ``parameters``, usable
    as a static argument of ``jax.jit``: models with the same structure and the same
    parameter rules share one compiled function.
    """
    return _Apply(model, tuple(parameters))


def batch_derivatives(
    model: Model,
    parameters: Sequence[Parameter],
    values: ArrayLike,
    *,
    start: ArrayLike,
    prescribed: Mapping[str, ArrayLike] | None = None,
    loads: Mapping[str, ArrayLike] | None = None,
    actuators: Mapping[str, str] | None = None,
    params: Mapping[str, Any] | None = None,
    tol_force: float = 1e-6,
    tol_moment: float = 1e-6,
    max_iter: int = 60,
    globalization: str = "residual",
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Equilibria of ``n`` conditions and their implicit derivatives in ``parameters``.

    The conditions are solved together (one program; each condition runs its own iterates,
    as in :func:`ligsim.solve_equilibrium`), each from its own ``start``.

    Parameters
    ----------
    model : Model
    parameters : sequence of Parameter
        What ``values`` sets (:func:`ligsim.parameters.apply_values`: single paths, groups,
        components ``path[i]`` and compiled entries ``params:key[i]``).
    values : array_like, (n_parameters,)
        Their SI values (an offset group's nominal is its ``reference``).
    start : array_like, (n, n_free + n_actuators)
        Starting unknowns per condition: the free coordinates (rad, m) in model order, then
        the actuators' tensions (N).
    prescribed : mapping of str to array_like, optional
        Prescribed coordinate values per condition (rad, m), each shape (n,); the others
        (and locked coordinates) take the params' values, so a Parameter on a locked
        coordinate's value moves every condition.
    loads : mapping of str to array_like, optional
        Load values per condition (N, N·m), each shape (n,); the others take the params'.
    actuators : mapping of str to str, optional
        ``{ConstantForce element: prescribed coordinate}`` tensions solved, as in
        :func:`ligsim.solve_equilibrium`.
    params : mapping, optional
        SI params to start from (default ``model.params``), e.g. with fixed muscle tensions.
    tol_force, tol_moment : float
        Residual tolerances (N, N·m).
    max_iter : int
        Newton iterations; a traced value, so batches that differ only in it share one
        compiled program.
    globalization : {"residual", "natural"}
        Newton's step test (:class:`ligsim.solvers.newton.NewtonOptions`).

    Returns
    -------
    out : dict of ndarray
        Every output of :data:`ligsim.solvers.function.OUTPUTS` the batch solve gives, with
        a leading axis ``n`` (``slack_length`` is shared: (n_elements,)); SI.
    jac : dict of ndarray
        For each name in :data:`DIFFERENTIABLE`: ``d output / d values``, shape
        ``out[name].shape + (n_parameters,)``. Meaningless where ``out["status"] != 0``.
    """
    s = model.structure
    prescribed, loads = dict(prescribed or {}), dict(loads or {})
    start = jnp.asarray(start, float)
    n = start.shape[0]
    columns = (tuple(s.coordinate_names.index(k) for k in prescribed),
               tuple(s.load_names.index(k) for k in loads))
    presc = jnp.asarray(np.reshape([np.broadcast_to(np.asarray(v, float), n)
                                    for v in prescribed.values()], (len(prescribed), n)).T)
    load_values = jnp.asarray(np.reshape([np.broadcast_to(np.asarray(v, float), n)
                                          for v in loads.values()], (len(loads), n)).T)
    # The limit is traced: solves that differ only in it share one compiled program.
    newton = NewtonOptions(globalization=globalization)
    options = SolverOptions(tol_force, tol_moment, newton, actuator_pairs(model, actuators))
    base = {k: jnp.asarray(v) for k, v in (model.params if params is None else params).items()}
    jac, out = _solve_and_derive(s, options, columns,
                                 parameter_applier(model, parameters), base, presc,
                                 load_values, start, jnp.asarray(values, float),
                                 jnp.asarray(max_iter, jnp.int32))
    return ({k: np.asarray(v) for k, v in out.items()},
            {k: np.asarray(v) for k, v in jac.items()})


def local_sensitivity(jacobian: ArrayLike, steps: ArrayLike, *, outputs: Sequence[str],
                      parameters: Sequence[str], scale: ArrayLike | None = None,
                      ) -> pd.DataFrame:
    """Frame-mean change of each output for one step of each parameter (a heat map).

    ``table[p, o] = mean over frames of d(output o)/d(parameter p) * scale[o] * steps[p]``.

    Parameters
    ----------
    jacobian : array_like, (n_frames, n_outputs, n_parameters)
        Derivatives of each output per frame, in SI units per parameter unit.
    steps : array_like, (n_parameters,)
        The step of each parameter (its unit), e.g. 10 % of a stiffness.
    outputs : sequence of str, n_outputs
        Column labels (with units, e.g. ``"ie_deg"``).
    parameters : sequence of str, n_parameters
        Row labels (with their step, e.g. ``"MCL k (+10 %)"``).
    scale : array_like, (n_outputs,), optional
        Factor from SI to the output's unit (e.g. 180/pi for deg, 1000 for mm); default 1.

    Returns
    -------
    DataFrame
        Rows ``parameters``, columns ``outputs``: change in the output's unit per step.

    Examples
    --------
    >>> jac = np.array([[[1.0, 0.0]], [[3.0, 2.0]]])        # 2 frames, 1 output, 2 params
    >>> local_sensitivity(jac, [0.5, 1.0], outputs=["y_mm"], parameters=["a", "b"],
    ...                   scale=[1000.0]).to_dict()
    {'y_mm': {'a': 1000.0, 'b': 1000.0}}
    """
    jac = np.asarray(jacobian, dtype=float)
    if jac.ndim != 3 or jac.shape[1:] != (len(outputs), len(parameters)):
        raise ValueError(f"jacobian: must have shape (n_frames, {len(outputs)}, "
                         f"{len(parameters)}); got {jac.shape}")
    factors = np.ones(len(outputs)) if scale is None else np.asarray(scale, dtype=float)
    step = np.asarray(steps, dtype=float)
    data = {name: (jac[:, i, :] * factors[i]).mean(axis=0) * step
            for i, name in enumerate(outputs)}
    return pd.DataFrame(data, index=list(parameters))
