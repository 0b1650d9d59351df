"""Run a protocol on a model: continuation over steps, every condition in one batch.

Each increment of each step is one batched, compiled equilibrium solve warm-started from
the last; a limited step bisects the load fraction where a condition's channel crosses its
limit, so every load–displacement curve ends exactly at "2 N·m or 40°, whichever first".
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass
from typing import Any

import jax.numpy as jnp
import numpy as np
import xarray as xr
from numpy.typing import ArrayLike

from ligsim._errors import ConvergenceError, ProtocolError
from ligsim._validate import Verbatim, format_problem
from ligsim._version import __version__
from ligsim.model.kinematics import element_strains
from ligsim.model.labels import unit_coords
from ligsim.model.model import Model
from ligsim.protocols.spec import ProtocolSpec, Setting
from ligsim.solvers.equilibrium import (
    SolverOptions,
    actuator_pairs,
    initial_unknowns,
    solve_batch,
)
from ligsim.solvers.newton import STATUS_MESSAGES, Status
from ligsim.solvers.parameters import check_parameters
from ligsim.units import ANGLE_UNITS, LENGTH_UNITS

__all__ = ["run_frames", "run_protocol"]

_BISECTIONS = 30
#: Relative tolerance on the limited channel at the end of a limited ramp.
_LIMIT_TOL = 1e-10
#: Load-fraction bracket below which a limited ramp's end is final (the channel cannot be
#: resolved more finely than the equilibrium tolerance allows).
_FRACTION_TOL = 1e-12
_MOMENT = {"N*m": 1.0, "N*mm": 1e-3}


@dataclass
class _State:
    """Current values per condition: prescribed (n, n_p), loads (n, n_l), free x (n, n_f)."""

    prescribed: np.ndarray
    loads: np.ndarray
    x: np.ndarray
    active: np.ndarray


class _Runner:
    def __init__(self, model: Model, protocol: ProtocolSpec, options: SolverOptions,
                 samples: Mapping[str, np.ndarray] | None = None,
                 parameters: Mapping[str, ArrayLike] | None = None) -> None:
        self.model, self.protocol, self.options = model, protocol, options
        self.samples = samples
        self.values = parameters
        self.axis_values: dict[str, Collection[Any]] = dict(protocol.conditions)
        self.condition_paths: list[set[str]] = []  # paths each condition sets
        s = model.structure
        self.s = s
        self.presc_names = [s.coordinate_names[i] for i in s.prescribed]
        self.params = {k: jnp.asarray(v) for k, v in model.params.items()}
        u = protocol.units
        self.scale_coord = {n: (ANGLE_UNITS[u.angle] if t == "rotation" else LENGTH_UNITS[u.length])
                            for n, t in zip(s.coordinate_names, s.coordinate_types, strict=True)}
        self.scale_load = {n: (1.0 if k == "force" else _MOMENT[u.moment])
                           for n, k in zip(s.load_names, s.load_kinds, strict=True)}
        self.channels = list(s.coordinate_names) + list(s.measure_channels)
        self._check_names()

    def _check_names(self) -> None:
        where = self.protocol.source
        settings: list[tuple[str, Setting]] = [(f"steps.{i}", st)
                                               for i, st in enumerate(self.protocol.steps)]
        settings += [(f"conditions.{a}.{v}", st) for a, vals in self.protocol.conditions.items()
                     for v, st in vals.items()]
        for path, st in settings:
            for name in st.prescribed:
                if name not in self.presc_names:
                    raise ProtocolError(f"{where}: {path}.prescribed.{name}: must name a "
                                        f"prescribed coordinate of model {self.model.name} "
                                        f"({', '.join(self.presc_names) or 'none'}); got {name!r}")
            for name in st.loads:
                if name not in self.s.load_names:
                    raise ProtocolError(f"{where}: {path}.loads.{name}: must name a load of "
                                        f"model {self.model.name} "
                                        f"({', '.join(self.s.load_names) or 'none'}); got {name!r}")
        for i, st in enumerate(self.protocol.steps):
            if st.limit and st.limit.channel not in self.channels:
                raise ProtocolError(f"{where}: steps.{i}.limit.channel: must name a coordinate "
                                    f"or measure channel ({', '.join(self.channels)}); "
                                    f"got {st.limit.channel!r}")

    def conditions(self) -> tuple[list[str], list[tuple[str, ...]], _State]:
        axes = list(self.protocol.conditions)
        labels = list(itertools.product(*(self.protocol.conditions[a] for a in axes))) or [()]
        n = len(labels)
        presc = np.tile(self.model.params["coordinate_value"][list(self.s.prescribed)], (n, 1))
        loads = np.tile(self.model.params["load_value"], (n, 1))
        for i, label in enumerate(labels):
            for axis, value in zip(axes, label, strict=True):
                self._apply(self.protocol.conditions[axis][value], presc[i], loads[i])
        self.per_condition = self._parameters(axes, labels)
        rows = self._with_values() if self.values else {}
        if rows and self.samples is not None:
            raise ProtocolError(f"{self.protocol.source}: parameters: values per condition "
                                "cannot be combined with samples; got both")
        if rows or self.samples is not None:
            values = rows or {p: np.asarray(v, float).ravel()
                              for p, v in (self.samples or {}).items()}
            axes, labels, presc, loads = self._with_samples(axes, labels, presc, loads, values,
                                                            "condition" if rows else "sample")
            n = len(labels)
        x = np.tile(self.model.params["coordinate_value"][list(self.s.free)], (n, 1))
        x = initial_unknowns(self.model, x, self.options.actuators)
        return axes, labels, _State(presc, loads, x, np.ones(n, bool))

    def _with_samples(self, axes, labels, presc, loads, values, axis):
        """Every condition repeated for each row of ``values`` (row-major), along ``axis``.

        ``values``: SI values by path, (n_rows, *parameter shape) each. They join the
        per-condition parameters, so the whole set is one compiled batch.
        """
        n_s, n_c = len(next(iter(values.values()))), len(labels)
        base = dict(self.per_condition or {})
        for path in values:
            key = self.model.location(path).key
            if key not in base:
                base[key] = np.broadcast_to(self.params[key], (n_c, *np.shape(self.params[key])))
        tiled = {k: np.tile(np.asarray(v), (n_s,) + (1,) * (np.ndim(v) - 1))
                 for k, v in base.items()}
        for path, v in values.items():
            loc = self.model.location(path)
            # A value a condition sets (e.g. a removed ligament's zero stiffness) wins.
            kept = np.tile([path in paths for paths in self.condition_paths], n_s)
            kept = kept.reshape(kept.shape + (1,) * (np.ndim(v) - 1))
            at = (slice(None), *loc.index)
            tiled[loc.key][at] = np.where(kept, tiled[loc.key][at], np.repeat(v, n_c, axis=0))
        self.per_condition = {k: jnp.asarray(v) for k, v in tiled.items()}
        self.condition_paths = self.condition_paths * n_s
        self.axis_values = {axis: list(range(n_s)), **self.axis_values}
        labels = [(i, *label) for i in range(n_s) for label in labels]
        return [axis, *axes], labels, np.tile(presc, (n_s, 1)), np.tile(loads, (n_s, 1))

    def _with_values(self) -> dict[str, np.ndarray]:
        """Set the shared ``parameters`` values (SI) where no condition sets the path.

        Returns the values with a leading axis (one row per new ``condition``), checked.
        """
        values, _ = check_parameters(self.model, self.values, None)
        for path in values:
            if self.model.location(path).key in ("load_value", "coordinate_value"):
                raise ProtocolError(format_problem(
                    self.model.source, f"parameters.{path}", "must not be a load or "
                    "coordinate value (the protocol's steps set those)", Verbatim(repr(path))))
        rows = {p: v for p, v in values.items() if v.ndim > np.ndim(self.model.si_value(p))}
        per = {k: np.array(v) for k, v in (self.per_condition or {}).items()}
        shared = {k: np.array(v) for k, v in self.params.items()}
        for path, value in values.items():
            if path in rows:
                continue
            loc = self.model.location(path)
            kept = np.array([path in paths for paths in self.condition_paths])
            if not kept.any():
                shared[loc.key][loc.index] = value
            if loc.key in per:  # conditions that do not set the path take the value
                at: tuple[slice | int, ...] = (slice(None), *loc.index)
                mask = kept.reshape(kept.shape + (1,) * value.ndim)
                per[loc.key][at] = np.where(mask, per[loc.key][at], value)
        self.params = {k: jnp.asarray(v) for k, v in shared.items()}
        self.per_condition = {k: jnp.asarray(v) for k, v in per.items()} or None
        return rows

    def _parameters(self, axes: list[str], labels: list[tuple[str, ...]]) -> dict | None:
        """SI parameter arrays that differ between conditions, (n, ...) each, or None."""
        where = self.protocol.source
        edited: dict[tuple, dict[str, np.ndarray]] = {}
        rows = []
        self.condition_paths = []
        for label in labels:
            changes: dict[str, Any] = {}
            for axis, value in zip(axes, label, strict=True):
                for path, v in self.protocol.conditions[axis][value].parameters.items():
                    if path in changes and changes[path] != v:
                        raise ProtocolError(f"{where}: conditions.{axis}.{value}.parameters."
                                            f"{path}: set to different values by two axes; "
                                            f"got {changes[path]!r} and {v!r}")
                    changes[path] = v
            self.condition_paths.append(set(changes))
            key = tuple(sorted((k, str(v)) for k, v in changes.items()))
            if key not in edited:
                edited[key] = self._edited_params(changes, where)
            rows.append(edited[key])
        if len(edited) <= 1:
            if any(edited):  # every condition sets the same (one key, not empty) parameters
                self.params = {k: jnp.asarray(v) for k, v in rows[0].items()}
            return None
        varying = [k for k in self.model.params
                   if any(not np.array_equal(r[k], rows[0][k]) for r in rows)]
        return {k: jnp.asarray(np.stack([r[k] for r in rows])) for k in varying} or None

    def _apply(self, setting: Setting, presc: np.ndarray, loads: np.ndarray) -> None:
        for name, v in setting.prescribed.items():
            presc[..., self.presc_names.index(name)] = v * self.scale_coord[name]
        for name, v in setting.loads.items():
            loads[..., self.s.load_names.index(name)] = v * self.scale_load[name]

    def _edited_params(self, changes: dict[str, Any], where: str) -> dict[str, np.ndarray]:
        """The model's current params with ``changes`` (file units) set, in SI.

        Set on the params, not rebuilt from the document, so models edited in memory (e.g.
        identified values) keep their edits; the document's rules still check the values.
        """
        if not changes:
            return self.model.params
        for path in changes:
            if path not in self.model.parameters:
                raise ProtocolError(f"{where}: conditions: parameters.{path}: must be a "
                                    f"numeric parameter of model {self.model.name}; got {path!r}")
        try:
            self.model.replace(changes)
        except ValueError as err:
            raise ProtocolError(f"{where}: conditions: parameters: {err}") from None
        params = {k: np.array(v) for k, v in self.model.params.items()}
        for path, value in changes.items():
            loc = self.model.location(path)
            params[loc.key][loc.index] = np.asarray(value, float) * loc.scale
        return params

    def solve(self, presc: np.ndarray, loads: np.ndarray, x0: np.ndarray) -> dict[str, np.ndarray]:
        values = (self.per_condition or {}).get("coordinate_value")  # locked ones may vary
        q_base = (np.array(values) if values is not None
                  else np.tile(self.model.params["coordinate_value"], (presc.shape[0], 1)))
        q_base[:, list(self.s.prescribed)] = presc
        out = solve_batch(self.s, self.options, self.params, q_base, loads, x0,
                          self.per_condition)
        return {k: np.asarray(v) for k, v in out.items()}

    def limit_si(self, limit) -> float:
        """The limit's ``max`` in SI (rad or m), from the protocol's units."""
        u = self.protocol.units
        if limit.channel in self.s.coordinate_names:
            return limit.max * self.scale_coord[limit.channel]
        unit = self.s.measure_units[list(self.s.measure_channels).index(limit.channel)]
        return limit.max * (ANGLE_UNITS[u.angle] if unit == "rad" else LENGTH_UNITS[u.length])

    def channel(self, out: Mapping[str, np.ndarray], name: str) -> np.ndarray:
        if name in self.s.coordinate_names:
            return out["q"][:, self.s.coordinate_names.index(name)]
        return out["measures"][:, list(self.s.measure_channels).index(name)]


def _bisect_limit(run: _Runner, start: _State, target: tuple[np.ndarray, np.ndarray],
                  lo: np.ndarray, hi: np.ndarray, limit, crossing: np.ndarray,
                  at_hi: Mapping[str, np.ndarray],
                  ) -> tuple[np.ndarray, Mapping[str, np.ndarray]]:
    """Load fraction in [lo, hi] where |channel| meets the limit, for ``crossing`` conditions.

    Regula falsi with the Anderson–Björck modification on ``g(f) = |channel(f)| - limit``:
    it brackets the root like bisection but converges superlinearly, so a few batched
    solves instead of tens. Each solve starts from the previous one's pose (the nearest
    fraction), which keeps Newton's iterations few; the channel then meets the limit to
    ``_LIMIT_TOL`` or to what the equilibrium tolerance resolves, whichever is coarser.
    ``at_hi`` is the solution already at hand at ``hi``.
    """
    p0, l0 = start.prescribed, start.loads
    p1, l1 = target
    bound = run.limit_si(limit)
    x = start.x

    def excess(f):
        out = run.solve(p0 + f[:, None] * (p1 - p0), l0 + f[:, None] * (l1 - l0), x)
        return np.abs(run.channel(out, limit.channel)) - bound, out

    g_lo, _ = excess(lo)
    out = at_hi
    g_hi = np.abs(run.channel(out, limit.channel)) - bound
    x = _unknowns(run, out)
    f = hi
    for _ in range(_BISECTIONS):
        f = np.where(g_hi != g_lo, hi - g_hi * (hi - lo) / (g_hi - g_lo), 0.5 * (lo + hi))
        f = np.clip(f, np.minimum(lo, hi), np.maximum(lo, hi))
        g, out = excess(f)
        x = _unknowns(run, out)
        # Done where the channel meets the limit, or where the equilibrium no longer moves
        # (Newton started within its tolerance: the channel is resolved as far as it can be).
        settled = (np.abs(hi - lo) <= _FRACTION_TOL) | (out["iterations"] == 0)
        if np.all((np.abs(g) <= _LIMIT_TOL * bound) | settled | ~crossing):
            break
        over = g > 0
        # Anderson-Björck: scale the value kept at the end that did not move.
        kept = np.where(over, g_lo, g_hi)
        replaced = np.where(over, g_hi, g_lo)
        m = np.where(replaced != 0, 1.0 - g / np.where(replaced != 0, replaced, 1.0), 0.5)
        kept = kept * np.where(m > 0, m, 0.5)
        g_lo, lo = np.where(over, kept, g), np.where(over, lo, f)
        g_hi, hi = np.where(over, g, kept), np.where(over, f, hi)
    return f, out


def _unknowns(run: _Runner, out: Mapping[str, np.ndarray]) -> np.ndarray:
    """The solver's unknowns at ``out``: free coordinates, then actuator tensions."""
    return np.hstack([out["q"][:, list(run.s.free)], out["actuator_forces"]])


_DEFAULT_TOLERANCE = 1e-6  # N and N·m, as solve_equilibrium's


def _tolerances(protocol: ProtocolSpec, force: float | None,
                moment: float | None) -> tuple[float, float]:
    """The caller's tolerances, else the protocol's, else the default (N, N·m)."""
    given = protocol.tolerances
    default_force, default_moment = ((given.force, given.moment) if given else
                                     (_DEFAULT_TOLERANCE, _DEFAULT_TOLERANCE))
    return (default_force if force is None else force,
            default_moment if moment is None else moment)


def run_protocol(
    model: Model,
    protocol: ProtocolSpec | Mapping[str, Any],
    *,
    tol_force: float | None = None,
    tol_moment: float | None = None,
    on_fail: str = "raise",
    progress: Callable[[int, int, str], None] | None = None,
    samples: Mapping[str, np.ndarray] | None = None,
    parameters: Mapping[str, ArrayLike] | None = None,
) -> xr.Dataset:
    """Run ``protocol`` on ``model`` and return every increment of every condition.

    Parameters
    ----------
    model : Model
    protocol : ProtocolSpec or mapping
        Steps and condition axes (see :mod:`ligsim.protocols.spec`).
    tol_force, tol_moment : float, optional
        Equilibrium tolerances (N, N·m); default: the protocol's ``tolerances``, else
        1e-6 each.
    on_fail : {"raise", "flag"}
        Raise :class:`ConvergenceError` at the first unconverged increment, or keep going
        and flag it in ``status``.
    progress : callable, optional
        ``progress(done, total, label)`` after each increment.
    samples : dict of str to array, optional
        SI values of scalar parameters by dotted path, shape (n_samples,) each: every
        condition of the protocol is run for every sample, in one batch, along a leading
        ``sample`` axis (the sampling of :mod:`ligsim.sweeps`).
    parameters : dict of str to array-like, optional
        SI values of model parameters by dotted path (as in
        :func:`~ligsim.solvers.equilibrium.solve_equilibrium`): the parameter's own shape
        for every condition, or a leading axis of length ``n``: then every condition of
        the protocol runs for each of the ``n`` values, along a new leading ``condition``
        axis, in one batch. A value a condition of the protocol sets itself wins. Loads
        and prescribed values are the protocol's: ``loads.*.value`` and coordinate values
        are refused here. Not combined with ``samples``.

    Returns
    -------
    xarray.Dataset
        Dims: the condition axes, ``frame`` (every increment; coords ``step``,
        ``increment``, ``fraction``), ``coordinate``, ``element``, ``channel``, ``load``,
        ``prescribed``. Variables ``q``, ``length``, ``strain``, ``force``, ``reaction``,
        ``measure``, ``load_value``, ``status``, ``iterations``, ``active`` (false once a
        limited ramp has stopped). Every variable has a ``units`` attribute, per label
        where it differs (``q``: ``coordinate_unit``, rad or m per coordinate; see
        :mod:`ligsim.model.labels`).
    """
    run, axes, labels, frames = run_frames(model, protocol, tol_force=tol_force,
                                           tol_moment=tol_moment, on_fail=on_fail,
                                           progress=progress, samples=samples,
                                           parameters=parameters)
    return _dataset(run, axes, labels, frames)


def run_frames(model: Model, protocol: ProtocolSpec | Mapping[str, Any], *,
               tol_force: float | None, tol_moment: float | None, on_fail: str,
               progress: Callable[[int, int, str], None] | None = None,
               samples: Mapping[str, np.ndarray] | None = None,
               parameters: Mapping[str, ArrayLike] | None = None,
               ) -> tuple[_Runner, list[str], list[tuple], list[dict]]:
    """The continuation of :func:`run_protocol`: the runner, axes, labels and frames.

    Each frame records, per condition, its solver outputs, the ramp it lies on (``begin_*``
    and ``target_*`` prescribed values and loads) and ``limited``: whether its load
    fraction was set by the step's limit (what :mod:`ligsim.protocols.derivatives` needs).
    """
    if not isinstance(protocol, ProtocolSpec):
        protocol = ProtocolSpec.model_validate(protocol)
    pairs = actuator_pairs(model, protocol.actuators)
    run = _Runner(model, protocol, SolverOptions(*_tolerances(protocol, tol_force, tol_moment),
                                                 actuators=pairs),
                  samples, parameters)
    axes, labels, state = run.conditions()
    start = _State(state.prescribed.copy(), state.loads.copy(), state.x.copy(), state.active)
    frames, total = list[dict[str, Any]](), sum(st.increments for st in protocol.steps)
    for step in protocol.steps:
        if step.reset:
            state = _State(start.prescribed.copy(), start.loads.copy(), state.x, np.ones_like(
                state.active))
        target_p, target_l = state.prescribed.copy(), state.loads.copy()
        run._apply(step, target_p, target_l)
        begin = _State(state.prescribed.copy(), state.loads.copy(), state.x.copy(), state.active)
        active = np.ones(len(labels), bool)
        previous_x = None
        for k in range(1, step.increments + 1):
            f_prev, f = (k - 1) / step.increments, k / step.increments
            frac = np.full(len(labels), f)
            presc = begin.prescribed + f * (target_p - begin.prescribed)
            loads = begin.loads + f * (target_l - begin.loads)
            # Secant predictor along the ramp (equal increments): start from the straight-line
            # continuation of the last two solutions, not from the last one.
            guess = state.x if previous_x is None else 2.0 * state.x - previous_x
            previous_x = state.x
            out = run.solve(presc, loads, guess)
            limited = np.zeros(len(labels), bool)
            ramp = [begin.prescribed, target_p, begin.loads, target_l]
            if step.limit:
                reached = np.abs(run.channel(out, step.limit.channel)) > run.limit_si(step.limit)
                over = active & reached
                if over.any():
                    lo = np.full(len(labels), f_prev)
                    cut, cut_out = _bisect_limit(
                        run, _State(begin.prescribed, begin.loads, state.x, active),
                        (target_p, target_l), lo, np.full(len(labels), f), step.limit, over,
                        out)
                    frac = np.where(over, cut, frac)
                    limited = over.copy()
                    out = _select(over, cut_out, out)
                    presc = begin.prescribed + frac[:, None] * (target_p - begin.prescribed)
                    loads = begin.loads + frac[:, None] * (target_l - begin.loads)
            # Conditions whose ramp already stopped hold their last frame.
            if frames and not active.all():
                held = frames[-1]
                out = _select(~active, held["out"], out)
                presc = np.where(active[:, None], presc, held["prescribed"])
                loads = np.where(active[:, None], loads, held["loads"])
                frac = np.where(active, frac, held["fraction"])
                limited = np.where(active, limited, held["limited"])
                ramp = [np.where(active[:, None], r, h) for r, h in zip(ramp, held["ramp"],
                                                                         strict=True)]
            _check(out, step.name, k, on_fail)
            frames.append({"step": step.name, "increment": k, "fraction": frac, "out": out,
                           "prescribed": presc, "loads": loads, "active": active.copy(),
                           "limited": limited, "ramp": ramp, "spec": step})
            if step.limit:
                active = active & ~over
            state = _State(presc, loads, _unknowns(run, out), active)
            if progress:
                progress(len(frames), total, f"{step.name} {k}/{step.increments}")
    return run, axes, labels, frames


#: Solver outputs with a leading condition axis (``slack`` is shared by all conditions).
_PER_CONDITION = ("q", "lengths", "forces", "reactions", "measures", "status", "iterations",
                  "residual", "actuator_forces")


def _select(mask: np.ndarray, chosen: Mapping[str, np.ndarray],
            other: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Per condition, ``chosen`` where ``mask`` holds, else ``other``."""
    out = dict(other)
    for key in _PER_CONDITION:
        v = other[key]
        out[key] = np.where(mask.reshape(mask.shape + (1,) * (v.ndim - 1)), chosen[key], v)
    return out


def _check(out: Mapping[str, np.ndarray], step: str, k: int, on_fail: str) -> None:
    bad = np.flatnonzero(out["status"] != int(Status.CONVERGED))
    if bad.size and on_fail == "raise":
        status = Status(int(out["status"][bad[0]]))
        raise ConvergenceError(
            f"step {step!r}, increment {k}: {bad.size} condition(s) did not converge "
            f"(first: condition {bad[0]}, {STATUS_MESSAGES[status]}). Use more increments, "
            "or keep the flagged results with on_fail='flag' (command line: "
            "--flag-failures)."
        )


def _dataset(run: _Runner, axes: list[str], labels: list[tuple[str, ...]],
             frames: list[dict]) -> xr.Dataset:
    s = run.s
    stacked = {key: np.stack([fr["out"][key] for fr in frames], axis=1)
               for key in ("q", "lengths", "forces", "reactions", "measures", "status",
                           "iterations", "actuator_forces")}
    slack = frames[0]["out"]["slack"]  # (n_elements,), or (n, n_elements) per condition
    per_frame = slack[:, None, :] if slack.ndim == 2 else slack
    strain = np.asarray(element_strains(stacked["lengths"], per_frame))
    shape = [len(run.axis_values[a]) for a in axes]

    def unflatten(arr: np.ndarray) -> np.ndarray:
        return arr.reshape(shape + list(arr.shape[1:])) if axes else arr[0]

    cdims = tuple(axes)
    data = {
        "q": (("frame", "coordinate"), stacked["q"], "coordinate_unit"),
        "length": (("frame", "element"), stacked["lengths"], "m"),
        "strain": (("frame", "element"), strain, "1"),
        "force": (("frame", "element"), stacked["forces"], "N"),
        "reaction": (("frame", "prescribed"), stacked["reactions"], "reaction_unit"),
        "actuator_force": (("frame", "actuator"), stacked["actuator_forces"], "N"),
        "measure": (("frame", "channel"), stacked["measures"], "channel_unit"),
        "load_value": (("frame", "load"), np.stack([f["loads"] for f in frames], 1),
                       "load_unit"),
        "prescribed_value": (("frame", "prescribed"),
                             np.stack([f["prescribed"] for f in frames], 1), "prescribed_unit"),
        "fraction": (("frame",), np.stack([f["fraction"] for f in frames], 1), "1"),
        "status": (("frame",), stacked["status"].astype(int), "1"),
        "iterations": (("frame",), stacked["iterations"].astype(int), "1"),
        "active": (("frame",), np.stack([f["active"] for f in frames], 1), "1"),
    }
    variables = {k: (cdims + dims, unflatten(v), {"units": u}) for k, (dims, v, u) in data.items()}
    coords: dict[str, Any] = {a: list(run.axis_values[a]) for a in axes}
    coords.update(
        frame=np.arange(len(frames)),
        step=("frame", [f["step"] for f in frames]),
        increment=("frame", [f["increment"] for f in frames]),
        coordinate=list(s.coordinate_names), element=list(s.element_names),
        channel=list(s.measure_channels), load=list(s.load_names),
        prescribed=[s.coordinate_names[i] for i in s.prescribed],
        actuator=list(run.protocol.actuators),
        **unit_coords(s, ("coordinate", "prescribed", "channel", "load")),
    )
    ds = xr.Dataset(variables, coords=coords)
    slack_dims = ("element",) if slack.ndim == 1 else (*cdims, "element")
    ds["slack_length"] = (slack_dims, slack if slack.ndim == 1 else unflatten(slack),
                          {"units": "m"})
    ds.attrs.update(model=run.model.name, model_hash=run.model.hash, protocol=run.protocol.name,
                    ligsim_version=__version__, units="SI: m, N, rad, N*m")
    return ds
