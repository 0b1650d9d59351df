"""Derivatives of a protocol run with respect to model parameters (implicit, not by FD).

Every frame is an equilibrium ``Q(x, θ, a) = 0`` at applied values ``a`` (prescribed
coordinates and loads). Its derivative in ``θ`` and ``a`` comes from the implicit function
theorem (the solver's custom JVP rule). The applied values of a frame lie on its step's
ramp ``a = b + f (t - b)``; ``b``, the end of the previous step, depends on ``θ`` when that
step was stopped by a limit, and so does ``t`` where the step does not set a value. A
frame whose fraction ``f`` the limit set (``|c| = limit``) moves along the ramp:
``df/dθ = -(dc/dθ at fixed f) / (∂c/∂a · (t - b))``. Totals then follow by the chain rule:
``dy/dθ = ∂y/∂θ + ∂y/∂a · da/dθ``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from functools import partial
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
import xarray as xr
from numpy.typing import ArrayLike

from ligsim._errors import ConvergenceError, ProtocolError
from ligsim._validate import Verbatim, format_problem
from ligsim.model.model import Model
from ligsim.protocols.run import _unknowns, run_frames
from ligsim.protocols.spec import ProtocolSpec
from ligsim.solvers.equilibrium import derivative_dataset, solve_batch
from ligsim.solvers.newton import Status

__all__ = ["protocol_derivatives"]

#: Solver outputs that are differentiated.
_KEYS = ("q", "lengths", "forces", "reactions", "measures", "actuator_forces")


def _targets(model: Model, paths: Sequence[str]) -> tuple[tuple[str, tuple[int, ...]], ...]:
    """``(params key, index)`` of every number of the ``paths``, in order (static)."""
    out = []
    for path in paths:
        loc = model.location(path)
        if loc.key in ("load_value", "coordinate_value"):
            raise ProtocolError(format_problem(
                model.source, f"parameters.{path}", "must not be a load or coordinate value "
                "(the protocol's steps set those)", Verbatim(repr(path))))
        out += [(loc.key, (*loc.index, *sub)) for sub in np.ndindex(np.shape(
            model.si_value(path)))]
    return tuple(out)


@partial(jax.jit, static_argnums=(0, 1, 2))
def _frame_jacobian(structure, options, targets, params, per, kept, q_base, presc, loads, x):
    """Outputs' derivatives in ``[δθ, δprescribed, δloads]`` at one frame.

    Shapes (n, ..., n_theta + n_prescribed + n_loads). ``δθ`` is added to each target
    where no condition sets it (``kept`` false).
    """
    presc_idx = jnp.asarray(structure.prescribed, int)
    n_t, n_p = len(targets), presc.shape[1]

    def outputs(z):
        p, pc = dict(params), dict(per or {})
        for i, (key, idx) in enumerate(targets):
            if key in pc:
                pc[key] = pc[key].at[(slice(None), *idx)].add(
                    jnp.where(kept[:, i], 0.0, z[i]))
            else:
                p[key] = p[key].at[idx].add(jnp.where(jnp.all(kept[:, i]), 0.0, z[i]))
        qb = q_base.at[:, presc_idx].set(presc + z[n_t:n_t + n_p]) if n_p else q_base
        out = solve_batch(structure, options, p, qb, loads + z[n_t + n_p:], x, pc or None)
        return {k: out[k] for k in _KEYS}, out["status"]

    return jax.jacfwd(outputs, has_aux=True)(jnp.zeros(n_t + n_p + loads.shape[1]))


def _channel(run, jac: Mapping[str, np.ndarray], name: str) -> np.ndarray:
    """Derivatives of a coordinate or measure channel, (n, n_columns)."""
    s = run.s
    if name in s.coordinate_names:
        return jac["q"][:, s.coordinate_names.index(name)]
    return jac["measures"][:, list(s.measure_channels).index(name)]


def _set_mask(run, step) -> np.ndarray:
    """Which applied values (prescribed, then loads) the step sets, (n_applied,)."""
    return np.array([n in step.prescribed for n in run.presc_names]
                    + [n in step.loads for n in run.s.load_names])


def _chain(jac: Mapping[str, np.ndarray], n_t: int, da: np.ndarray) -> dict[str, np.ndarray]:
    """``∂y/∂θ + ∂y/∂a · da`` for every output, (n, ..., n_theta)."""
    return {k: v[..., :n_t] + np.einsum("n...a,nat->n...t", v[..., n_t:], da)
            for k, v in jac.items()}


class _Chain:
    """Walks the frames in order, carrying ``da/dθ`` (n, n_applied, n_theta) along."""

    def __init__(self, run, targets, kept) -> None:
        self.run, self.targets, self.kept = run, targets, kept
        values = (run.per_condition or {}).get("coordinate_value")
        n = kept.shape[0]
        self.q_base = (np.array(values) if values is not None
                       else np.tile(run.model.params["coordinate_value"], (n, 1)))
        n_a = len(run.presc_names) + len(run.s.load_names)
        self.da = np.zeros((n, n_a, len(targets)))
        self.dy: dict[str, np.ndarray] | None = None
        self.db = self.dt = self.da

    def frame(self, fr: dict) -> dict[str, np.ndarray]:
        run, step, n_t = self.run, fr["spec"], len(self.targets)
        if fr["increment"] == 1:  # a new ramp starts where the last frame ended
            self.db = np.zeros_like(self.da) if step.reset else self.da
            self.dt = np.where(_set_mask(run, step)[None, :, None], 0.0, self.db)
        jac, status = _frame_jacobian(run.s, run.options, self.targets, run.params,
                                      run.per_condition, self.kept, self.q_base,
                                      fr["prescribed"], fr["loads"], _unknowns(run, fr["out"]))
        if np.any(np.asarray(status) != int(Status.CONVERGED)):
            raise ConvergenceError(f"protocol_derivatives: step {fr['step']!r}, increment "
                                   f"{fr['increment']}: the equilibrium did not converge; "
                                   "derivatives at an unconverged pose are meaningless")
        jac = {k: np.asarray(v) for k, v in jac.items()}
        f = fr["fraction"][:, None, None]
        da = self.db + f * (self.dt - self.db)
        if step.limit is not None and fr["limited"].any():
            b, t = np.hstack(fr["ramp"][0::2]), np.hstack(fr["ramp"][1::2])
            dc = _channel(run, jac, step.limit.channel)  # (n, n_t + n_a)
            dc_fixed = dc[:, :n_t] + np.einsum("na,nat->nt", dc[:, n_t:], da)
            dc_df = np.einsum("na,na->n", dc[:, n_t:], t - b)
            lim = fr["limited"]
            df = np.where(lim[:, None], -dc_fixed / np.where(lim, dc_df, 1.0)[:, None], 0.0)
            da = da + (t - b)[:, :, None] * df[:, None, :]
        dy = _chain(jac, n_t, da)
        held = ~fr["active"]
        if held.any() and self.dy is not None:  # held conditions keep their last frame
            dy = {k: np.where(held.reshape((-1,) + (1,) * (v.ndim - 1)), self.dy[k], v)
                  for k, v in dy.items()}
            da = np.where(held[:, None, None], self.da, da)
        self.da, self.dy = da, dy
        return dy


def protocol_derivatives(
    model: Model,
    protocol: ProtocolSpec | Mapping[str, Any],
    parameters: Sequence[str],
    *,
    values: Mapping[str, ArrayLike] | None = None,
    tol_force: float = 1e-9,
    tol_moment: float = 1e-9,
) -> xr.Dataset:
    """Derivatives of every frame of a protocol run with respect to SI model parameters.

    By the implicit function theorem at each frame's equilibrium; a frame that a step's
    limit ended moves along its ramp as the parameters change, and that is included (see
    :mod:`ligsim.protocols.derivatives`). A parameter that a condition of the protocol
    sets has zero derivative in that condition.

    Parameters
    ----------
    model : Model
    protocol : ProtocolSpec or mapping
    parameters : list of str
        Dotted paths of ``model.parameters`` (not loads or coordinate values: the
        protocol sets those).
    values : dict of str to array-like, optional
        Per-condition SI values, as ``parameters=`` of :func:`run_protocol`.
    tol_force, tol_moment : float
        Equilibrium tolerances (N, N·m): tight, since derivatives are taken at the pose.

    Returns
    -------
    xarray.Dataset
        Dims: the protocol's condition axes, ``frame``, the output's label dim and
        ``parameter``. Variables ``q``, ``length``, ``force``, ``reaction``, ``measure``,
        ``actuator_force``: ``d output / d parameter`` in ``output_unit/parameter_unit``.

    Examples
    --------
    >>> import ligsim
    >>> model = ligsim.load_model("hinge-demo")
    >>> d = ligsim.protocol_derivatives(model, ligsim.load_protocol("hinge-demo-sweep"),
    ...                                 ["elements.lig.law.stiffness"])
    >>> d["force"].dims
    ('frame', 'element', 'parameter')
    """
    run, axes, labels, frames = run_frames(model, protocol, tol_force=tol_force,
                                           tol_moment=tol_moment, on_fail="raise",
                                           parameters=values)
    targets = _targets(model, parameters)
    paths = [p for p in parameters for _ in np.ndindex(np.shape(model.si_value(p)))]
    kept = np.array([[p in c for p in paths] for c in run.condition_paths])
    kept = np.broadcast_to(kept, (len(labels), len(paths))) if kept.size else \
        np.zeros((len(labels), len(paths)), bool)
    chain = _Chain(run, targets, kept)
    per_frame = [chain.frame(fr) for fr in frames]
    shape = [len(run.axis_values[a]) for a in axes]
    jac = {}
    for key in _KEYS:
        stacked = np.stack([j[key] for j in per_frame], axis=1)
        jac[key] = stacked.reshape(shape + list(stacked.shape[1:])) if axes else stacked[0]
    coords: dict[str, Any] = {a: list(run.axis_values[a]) for a in axes}
    coords.update(frame=np.arange(len(frames)), step=("frame", [f["step"] for f in frames]),
                  increment=("frame", [f["increment"] for f in frames]))
    ds = derivative_dataset(model, jac, parameters, (*axes, "frame"), coords,
                            tuple(run.protocol.actuators))
    ds.attrs["protocol"] = run.protocol.name
    return ds
