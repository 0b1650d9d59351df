"""A public, traceable equilibrium: a pure JAX function of parameters, loads and drives.

:func:`equilibrium_function` closes a model over its structure and returns one condition's
equilibrium as a function of JAX arrays, so users compose it with ``jit``, ``vmap`` (over
conditions, parameter sets or both) and ``grad``. Derivatives come from the implicit
function theorem (a custom JVP rule of the solver), never from differentiating the Newton
iterations; ``grad`` transposes that rule.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import jax.numpy as jnp
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ligsim._errors import ProtocolError
from ligsim.model.kinematics import element_strains, slack_lengths
from ligsim.model.model import Model
from ligsim.solvers.equilibrium import (
    SolverOptions,
    _jnp_params,
    _labels,
    _solve_one,
    actuator_pairs,
    condition_arrays,
    initial_unknowns,
    parameter_vector,
    with_parameters,
)
from ligsim.solvers.newton import NewtonOptions

__all__ = ["OUTPUTS", "EquilibriumFunction", "equilibrium_function"]

Array = Any

#: Everything one condition's solve can return (the names of the Dataset results), with
#: its unit, and the solver's own key for it.
OUTPUTS = {
    "q": ("rad or m per coordinate (EquilibriumFunction.coordinate_units)", "q"),
    "length": ("m", "lengths"),
    "strain": ("1", "strains"),
    "force": ("N", "forces"),
    "slack_length": ("m", "slack"),
    "reaction": ("N or N*m per prescribed coordinate", "reactions"),
    "measure": ("per channel (Model.structure.measure_units)", "measures"),
    "actuator_force": ("N", "actuator_forces"),
    "residual": ("N or N*m per free coordinate", "residual"),
    "status": ("Status code as float (0: converged)", "status"),
    "iterations": ("1", "iterations"),
}
_DEFAULT_OUTPUTS = ("q", "length", "strain", "force", "reaction", "measure", "status")


@dataclass(frozen=True, eq=False)
class EquilibriumFunction:
    """One condition's equilibrium as a pure function; call it as ``f(values, loads, drives)``.

    Parameters of the call
    ----------------------
    values : array, shape (n_values,)
        SI values of ``parameters``, flattened in their order (see ``labels``).
    loads : array, shape (n_loads,)
        Values of the loads named in ``load_names`` (N or N·m).
    prescribed : array, shape (n_prescribed,)
        Values of the coordinates named in ``prescribed_names`` (rad or m).

    The call returns a dict of the requested ``outputs`` for that condition (SI). Loads and
    coordinates not named take the model's values, *through* ``values`` when a parameter is
    one of them, so their derivatives are not lost. ``status`` is 0 where the solve
    converged; a derivative at an unconverged pose is meaningless, so check it.

    Attributes
    ----------
    labels : tuple of str
        One label per entry of ``values`` (``path`` or ``path[i]``).
    values0, loads0, prescribed0 : ndarray
        The model's own values: ``f(f.values0, f.loads0, f.prescribed0)`` is the model as
        loaded.
    coordinate_units : tuple of str
        ``"rad"`` or ``"m"`` per coordinate of ``q``.
    """

    model: Model = field(repr=False)
    parameters: tuple[str, ...]
    outputs: tuple[str, ...]
    load_names: tuple[str, ...]
    prescribed_names: tuple[str, ...]
    options: SolverOptions = field(repr=False)
    start: NDArray[np.float64] = field(repr=False)
    labels: tuple[str, ...] = ()
    values0: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0), repr=False)
    loads0: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0), repr=False)
    prescribed0: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0), repr=False)

    @property
    def coordinate_units(self) -> tuple[str, ...]:
        """``"rad"`` or ``"m"`` for each coordinate, in model order."""
        return tuple("rad" if t == "rotation" else "m"
                     for t in self.model.structure.coordinate_types)

    def __call__(self, values: Array, loads: Array, prescribed: Array) -> dict[str, Array]:
        """Solve one condition; see the class docstring."""
        s = self.model.structure
        params = with_parameters(self.model, self.parameters, jnp.asarray(values, float))
        load_values = params["load_value"]
        for k, name in enumerate(self.load_names):
            load_values = load_values.at[s.load_names.index(name)].set(loads[k])
        q_base = params["coordinate_value"]
        for k, name in enumerate(self.prescribed_names):
            q_base = q_base.at[s.coordinate_names.index(name)].set(prescribed[k])
        slack = slack_lengths(s, params)
        out = _solve_one(s, self.options, params, slack, q_base, load_values,
                         jnp.asarray(self.start))
        out = {**out, "slack": slack, "strains": element_strains(out["lengths"], slack)}
        return {k: out[OUTPUTS[k][1]] for k in self.outputs}


def _names(given: Sequence[str] | None, known: Sequence[str], what: str, kind: str,
           source: str) -> tuple[str, ...]:
    if given is None:
        return tuple(known)
    for name in given:
        if name not in known:
            raise ProtocolError(f"{source}: {what}.{name}: must name a {kind} of the model "
                                f"({', '.join(known) or 'the model has none'}); got {name!r}")
    return tuple(given)


def equilibrium_function(
    model: Model,
    parameters: Sequence[str] = (),
    outputs: Sequence[str] = _DEFAULT_OUTPUTS,
    *,
    loads: Sequence[str] | None = None,
    prescribed: Sequence[str] | None = None,
    q0: ArrayLike | None = None,
    actuators: Mapping[str, str] | None = None,
    tol_force: float = 1e-6,
    tol_moment: float = 1e-6,
    max_iter: int = 60,
) -> EquilibriumFunction:
    """A pure JAX function ``(values, loads, prescribed) -> outputs`` of one condition.

    Parameters
    ----------
    model : Model
    parameters : sequence of str
        Dotted model paths (``model.parameters``) that ``values`` sets, in SI.
    outputs : sequence of str
        Which of :data:`OUTPUTS` to return.
    loads, prescribed : sequence of str, optional
        The loads and prescribed coordinates the call's arrays give, in that order; all of
        the model's, in model order, by default.
    q0 : array-like, shape (n_coords,), optional
        Starting pose of the Newton solve; the model's coordinate values by default.
    actuators : mapping of str to str, optional
        ``{ConstantForce element: prescribed coordinate}`` tensions to solve, as in
        :func:`ligsim.solve_equilibrium`.
    tol_force, tol_moment : float
        Residual tolerances (N, N·m).
    max_iter : int
        Newton iterations.

    Returns
    -------
    EquilibriumFunction
        Works under ``jax.jit``, ``jax.vmap`` and ``jax.grad``/``jax.jacfwd``.

    Examples
    --------
    >>> import jax, ligsim
    >>> model = ligsim.load_model("hinge-demo")
    >>> f = ligsim.equilibrium_function(model, ["elements.lig.law.stiffness"], ["q"])
    >>> dq = jax.jacfwd(lambda v: f(v, f.loads0 + 1.0, f.prescribed0)["q"])(f.values0)
    >>> dq.shape
    (1, 1)
    """
    s = model.structure
    unknown = [o for o in outputs if o not in OUTPUTS]
    if unknown:
        raise ProtocolError(f"outputs: must be among {', '.join(OUTPUTS)}; got {unknown[0]!r}")
    for path in parameters:
        model.location(path)  # one clear line when a path is not a parameter
    load_names = _names(loads, s.load_names, "loads", "load", model.source)
    presc_all = [s.coordinate_names[i] for i in s.prescribed]
    presc_names = _names(prescribed, presc_all, "prescribed", "prescribed coordinate",
                         model.source)
    pairs = actuator_pairs(model, actuators)
    options = SolverOptions(tol_force, tol_moment, replace(NewtonOptions(), max_iter=max_iter),
                            pairs)
    _, _, x0 = condition_arrays(model, None, None, q0)
    start = initial_unknowns(model, x0, pairs)[0]
    params = _jnp_params(model.params)
    return EquilibriumFunction(
        model=model, parameters=tuple(parameters), outputs=tuple(outputs),
        load_names=load_names, prescribed_names=presc_names, options=options, start=start,
        labels=tuple(_labels(model, parameters)),
        values0=parameter_vector(model, parameters),
        loads0=np.asarray([params["load_value"][s.load_names.index(n)] for n in load_names]),
        prescribed0=np.asarray([params["coordinate_value"][s.coordinate_names.index(n)]
                                for n in presc_names]),
    )

