"""One parameter type for calibration, studies and sensitivity: :class:`Parameter`.

A parameter is a dotted model path (``"elements.ATFL.law.stiffness"``) or a named group of
paths scaled together (every deltoid bundle's stiffness), with SI bounds, a transform of
the optimiser's variable (``"linear"`` or ``"log"``) and an optional Gaussian prior. The
functions here map a vector of parameter values to a model's SI params (pure JAX, for
derivatives through the solver) and to a new :class:`~ligsim.model.model.Model` (by
:meth:`~ligsim.model.model.Model.with_values`, so the result is a single-truth model).

A group's value ``v`` scales the model's own values of its paths by ``v / reference``: with
the default ``reference=1`` it is a plain factor; with ``reference`` set to a model
coefficient (the SER model's ligament strength coefficient) the value reads as that
coefficient. With ``combine="offset"`` it shifts them instead, path ``i`` by
``weights[i] * (v - reference)`` (a whole ligament's stiffness shared equally by its
bundles: ``reference`` the ligament's stiffness, weights ``1 / n_bundles``). With
``combine="set"`` it replaces them, path ``i`` by ``weights[i] * v`` (a sweep factor in a
file's units: weights the paths' unit scales).

Bounds may be omitted (``None``: unbounded) where nothing optimises the parameter, as for
a sweep factor, which a distribution describes; :func:`ligsim.calibrate` needs them.

Two more kinds of path address what a dotted path alone cannot (:func:`resolve_path`):

- ``"<dotted path>[i]"`` (or ``[i, j]``): one component of a vector parameter, e.g. the y
  component of an attachment, ``"elements.LCL.path.0.position[1]"``;
- ``"params:<key>[i, ...]"``: an entry of a compiled parameter array that has no document
  path, e.g. the contact geometry ``"params:contact.tf_medial.b.0.point[1]"``. Such a
  parameter works in :func:`apply_values` (derivatives, sensitivity) but cannot be written
  back to a model document, so :func:`model_with_values` refuses it.

A locked coordinate's value is an ordinary dotted path
(``"joints.<joint>.coordinates.<name>.value"``).
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import jax.numpy as jnp
import numpy as np
from numpy.typing import NDArray

from ligsim._errors import ModelError
from ligsim.model.model import Model

__all__ = ["Parameter", "Prior", "apply_values", "from_internal", "model_with_values",
           "path_values", "resolve_path", "start_values", "to_internal"]

TRANSFORMS = ("linear", "log")
#: Prefix of a path that names a compiled params array directly (no document path).
PARAMS_PREFIX = "params:"
_COMPONENT = re.compile(r"^(?P<base>[^\[\]]+)\[(?P<index>\s*\d+\s*(,\s*\d+\s*)*)\]$")


def _split(path: str) -> tuple[str, tuple[int, ...]]:
    """``"a.b[1, 2]"`` -> ``("a.b", (1, 2))``; a path without brackets -> ``(path, ())``."""
    m = _COMPONENT.match(path)
    if m is None:
        return path, ()
    return m["base"], tuple(int(i) for i in m["index"].split(","))


def resolve_path(model: Model, path: str) -> tuple[str, tuple[int, ...]]:
    """The ``Model.params`` key and index of a parameter path (see the module docstring).

    Raises
    ------
    ModelError
        One line naming the path when it is not a parameter, a component index is out of
        range, or the addressed entry is not a scalar where one is needed.
    """
    base, component = _split(path)
    index: tuple[int, ...] = ()
    if base.startswith(PARAMS_PREFIX):
        key = base[len(PARAMS_PREFIX):]
        if key not in model.params:
            raise ModelError(f"{model.source}: {path}: must name a compiled parameter array "
                             f"(Model.params); got {key!r}")
    else:
        if "[" in path and not component:
            raise ModelError(f"{model.source}: {path}: a component must be written "
                             "path[i] or path[i, j]")
        loc = model.location(base)
        key, index = loc.key, loc.index
    full = (*index, *component)
    shape = np.shape(model.params[key])
    if len(full) > len(shape) or any(not 0 <= i < n for i, n in zip(full, shape, strict=False)):
        raise ModelError(f"{model.source}: {path}: index {list(component)} is out of range "
                         f"for a value of shape {np.shape(model.params[key][index])}")
    return key, full


def _is_plain(path: str) -> bool:
    """Whether ``path`` is a whole dotted document path (no component, no ``params:``)."""
    return _split(path)[1] == () and not path.startswith(PARAMS_PREFIX)


@dataclass(frozen=True)
class Prior:
    """A Gaussian prior: ``mean`` in SI, ``sd`` in the optimiser's variable.

    For a ``log`` parameter the SD is in log units (1.0: a factor e); for a ``linear`` one it
    is in SI.
    """

    mean: float
    sd: float

    def __post_init__(self) -> None:
        if not (np.isfinite(self.sd) and self.sd > 0):
            raise ModelError(f"Prior: sd: must be finite and > 0; got {self.sd}")


@dataclass(frozen=True)
class Parameter:
    """A scalar to identify or vary: one dotted path, or a group of paths scaled together.

    Attributes
    ----------
    path : str or tuple of str
        One dotted model path (its SI value is the parameter), or a tuple of paths (a group:
        the parameter scales all of them together; give ``name``).
    lower, upper : float, optional
        Bounds of the value, SI (a group's value is dimensionless: a factor or coefficient);
        ``None``: unbounded on that side (sampling only; calibration needs both).
    transform : {"linear", "log"}
        The optimiser's variable: the value, or its natural log (needs ``lower > 0``).
    prior : Prior or (mean, sd), optional
        Gaussian prior on the optimiser's variable (mean in SI; see :class:`Prior`).
    nominal : float, optional
        Starting value (SI); the model's value (a group: ``reference``) when omitted.
    name : str, optional
        Label; the path by default. Required for a group.
    reference : float
        A group's value at which its paths take the model's own values (default 1).
    combine : {"scale", "offset", "set"}
        A group's rule: multiply its paths by ``value / reference``, add
        ``weights * (value - reference)``, or set them to ``weights * value``.
    weights : tuple of float, optional
        Per path of an offset or set group (default: 1 each).

    Examples
    --------
    >>> from ligsim.parameters import Parameter
    >>> Parameter("elements.lig.law.stiffness", 10.0, 2000.0, transform="log").label
    'elements.lig.law.stiffness'
    >>> p = Parameter(("elements.a.law.stiffness", "elements.b.law.stiffness"), 0.5, 2.0,
    ...               name="k_ab")
    >>> p.is_group, p.paths
    (True, ('elements.a.law.stiffness', 'elements.b.law.stiffness'))
    """

    path: str | tuple[str, ...]
    lower: float | None = None
    upper: float | None = None
    transform: Literal["linear", "log"] = "linear"
    prior: Prior | tuple[float, float] | None = None
    nominal: float | None = None
    name: str | None = None
    reference: float = 1.0
    combine: Literal["scale", "offset", "set"] = "scale"
    weights: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        label = self.name or self.path
        lower = -np.inf if self.lower is None else self.lower
        upper = np.inf if self.upper is None else self.upper
        given = [b for b in (self.lower, self.upper) if b is not None]
        if not (np.all(np.isfinite(given)) and lower < upper):
            raise ModelError(f"Parameter {label}: bounds must be finite with lower < upper; "
                             f"got [{self.lower}, {self.upper}]")
        if self.transform not in TRANSFORMS:
            raise ModelError(f"Parameter {label}: transform: must be one of {TRANSFORMS}; "
                             f"got {self.transform!r}")
        if self.transform == "log" and not (self.lower is not None and self.lower > 0):
            raise ModelError(f"Parameter {label}: a log transform needs lower > 0; "
                             f"got {self.lower}")
        if not isinstance(self.path, str):
            object.__setattr__(self, "path", tuple(self.path))
            if not self.path or self.name is None:
                raise ModelError(f"Parameter {label}: a group needs at least one path and a "
                                 "name")
            if len(set(self.path)) != len(self.path):
                raise ModelError(f"Parameter {label}: a group's paths must be distinct")
        if self.combine not in ("scale", "offset", "set"):
            raise ModelError(f"Parameter {label}: combine: must be 'scale', 'offset' or 'set'; "
                             f"got {self.combine!r}")
        if self.weights is not None:
            object.__setattr__(self, "weights", tuple(float(w) for w in self.weights))
        if self.weights is not None and len(self.weights) != len(self.paths):
            raise ModelError(f"Parameter {label}: weights: must give one per path "
                             f"({len(self.paths)}); got {len(self.weights)}")
        if self.prior is not None and not isinstance(self.prior, Prior):
            object.__setattr__(self, "prior", Prior(*self.prior))

    @property
    def label(self) -> str:
        """The parameter's name (its path unless named)."""
        return self.name or str(self.path)

    @property
    def is_group(self) -> bool:
        """Whether the parameter scales a group of paths."""
        return not isinstance(self.path, str)

    @property
    def paths(self) -> tuple[str, ...]:
        """The dotted paths the parameter sets."""
        return self.path if self.is_group else (self.path,)  # type: ignore[return-value]

    def model_value(self, model: Model) -> float:
        """The value the model has now (SI; a group: ``reference``)."""
        if self.is_group:
            for path in self.paths:
                resolve_path(model, path)  # a clear error for a wrong path
            return float(self.reference)
        if not _is_plain(self.path):  # type: ignore[arg-type]
            key, index = resolve_path(model, self.path)  # type: ignore[arg-type]
            if np.size(model.params[key][index]) != 1:
                raise ModelError(f"{model.source}: {self.path}: parameters must be scalars; "
                                 "name one component")
            return float(model.params[key][index])
        loc = model.location(self.path)  # type: ignore[arg-type]
        if np.size(model.params[loc.key][loc.index]) != 1:
            raise ModelError(f"{model.source}: {self.path}: parameters must be scalars; name "
                             "one component")
        return float(model.si_value(self.path))  # type: ignore[arg-type]

    def start(self, model: Model) -> float:
        """The starting value (SI): ``nominal`` or the model's, checked against the bounds."""
        value = self.model_value(model) if self.nominal is None else float(self.nominal)
        lower = -np.inf if self.lower is None else self.lower
        upper = np.inf if self.upper is None else self.upper
        if not lower <= value <= upper:
            raise ModelError(f"{model.source}: {self.label}: start must lie within "
                             f"[{lower:g}, {upper:g}]; got {value:g}")
        return value


def start_values(model: Model, parameters: Sequence[Parameter]) -> NDArray[np.float64]:
    """Starting values (SI) of ``parameters``, shape (n,)."""
    return np.asarray([p.start(model) for p in parameters], dtype=float)


def _is_log(parameters: Sequence[Parameter]) -> NDArray[np.bool_]:
    return np.asarray([p.transform == "log" for p in parameters], dtype=bool)


def to_internal(parameters: Sequence[Parameter], values: Any) -> NDArray[np.float64]:
    """Optimiser variables of SI ``values``: log where the transform says so, shape (n,)."""
    return np.asarray([np.log(v) if p.transform == "log" else v
                       for p, v in zip(parameters, np.asarray(values, float), strict=True)])


def from_internal(parameters: Sequence[Parameter], z: Any) -> Any:
    """SI values of optimiser variables ``z`` (inverse of :func:`to_internal`; JAX)."""
    return jnp.where(jnp.asarray(_is_log(parameters)), jnp.exp(z), z)


def apply_values(model: Model, parameters: Sequence[Parameter], values: Any,
                 params: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """SI params (JAX arrays) with ``values`` (SI, shape (n,)) of ``parameters`` set.

    Pure and differentiable in ``values``. Single paths are set; a group multiplies the
    model's values of its paths by ``value / reference``.
    """
    from ligsim.solvers.equilibrium import with_parameters

    values = jnp.asarray(values)
    single = [i for i, p in enumerate(parameters)
              if not p.is_group and _is_plain(p.path)]  # type: ignore[arg-type]
    out = with_parameters(model, [parameters[i].path for i in single],  # type: ignore[misc]
                          values[jnp.asarray(single, int)], params)
    for i, p in enumerate(parameters):
        if not p.is_group and i not in single:  # a component or a compiled array entry
            key, index = resolve_path(model, p.path)  # type: ignore[arg-type]
            out[key] = out[key].at[index].set(values[i])
        elif p.is_group and p.combine == "offset":
            shift = values[i] - p.reference
            for path, w in zip(p.paths, p.weights or (1.0,) * len(p.paths), strict=True):
                key, index = resolve_path(model, path)
                out[key] = out[key].at[index].add(w * shift)
        elif p.is_group and p.combine == "set":
            for path, w in zip(p.paths, p.weights or (1.0,) * len(p.paths), strict=True):
                key, index = resolve_path(model, path)
                out[key] = out[key].at[index].set(w * values[i])
        elif p.is_group:
            factor = values[i] / p.reference
            for key, index in _group_indices(model, p).items():
                if index is None:
                    out[key] = out[key] * factor
                else:
                    out[key] = out[key].at[index].multiply(factor, unique_indices=True)
    return out


def _group_indices(model: Model, p: Parameter) -> dict[str, Any]:
    """Map each params key to the index array of a group's paths (None: the whole array)."""
    rows: dict[str, list] = {}
    for path in p.paths:
        key, index = resolve_path(model, path)
        rows.setdefault(key, []).append(index)
    out: dict[str, Any] = {}
    for key, idx in rows.items():
        size = np.shape(model.params[key])[0] if np.ndim(model.params[key]) else 0
        whole = all(len(i) == 1 for i in idx) and sorted(i[0] for i in idx) == list(range(size))
        out[key] = None if whole else tuple(np.asarray(idx).T)
    return out


def model_with_values(model: Model, parameters: Sequence[Parameter], values: Any, *,
                      metadata: Mapping[str, Any] | None = None) -> Model:
    """A new model (single truth: spec, params and hash agree) with ``values`` (SI) set.

    A group's paths get the model's values times ``value / reference``; a component path
    (``path[i]``) changes that component of its vector. Parameters that share a path
    apply in order, as in :func:`apply_values`: a ``scale`` group multiplies and an
    ``offset`` group shifts the value the earlier ones left; ``set`` and single paths
    replace it.

    Raises
    ------
    ModelError
        For a ``params:`` path: compiled-only arrays have no place in the document.
    """
    changes: dict[str, Any] = {}

    def change(path: str, rule: Any) -> None:
        if path.startswith(PARAMS_PREFIX):
            raise ModelError(f"{model.source}: {path}: a compiled-only parameter cannot be "
                             "written to a model document; use apply_values")
        base, component = _split(path)
        current = np.array(changes.get(base, model.si_value(base)), dtype=float)
        if component:  # components of one vector accumulate
            current[component] = rule(current[component])
            changes[base] = current
        else:
            changes[base] = rule(current)

    for p, v in zip(parameters, np.asarray(values, float), strict=True):
        if p.is_group and p.combine == "offset":
            for path, w in zip(p.paths, p.weights or (1.0,) * len(p.paths), strict=True):
                change(path, lambda x, w=w, v=v, p=p: x + w * (v - p.reference))
        elif p.is_group and p.combine == "set":
            for path, w in zip(p.paths, p.weights or (1.0,) * len(p.paths), strict=True):
                change(path, lambda _x, w=w, v=v: w * v)
        elif p.is_group:
            for path in p.paths:
                change(path, lambda x, v=v, p=p: x * (v / p.reference))
        else:
            change(p.path, lambda _x, v=v: v)  # type: ignore[arg-type]
    return model.with_values(changes, si=True, metadata=metadata)


def path_values(model: Model, parameters: Sequence[Parameter],
                values: Sequence[Any]) -> dict[str, NDArray[np.float64]]:
    """SI values of every path of ``parameters`` for rows of ``values`` (NumPy).

    Parameters
    ----------
    model : Model
        Gives the paths' own values (groups with ``scale`` and ``offset``).
    parameters : sequence of Parameter
    values : sequence of array-like
        Per parameter, its values (SI; a group's: factor, coefficient or, with ``set``, the
        number its weights multiply), each of shape (n,) or scalar.

    Returns
    -------
    dict of str to ndarray
        ``{path: SI values}``, shape (n,) for scalar paths: ``parameters=`` or
        ``samples=`` of :func:`ligsim.run_protocol`. The same arithmetic as
        :func:`model_with_values` (parameters sharing a path compose in order), so a row
        gives that model's values bit for bit.
    """
    out: dict[str, NDArray[np.float64]] = {}
    for p, v in zip(parameters, values, strict=True):
        v = np.asarray(v, dtype=float)
        weights = p.weights or (1.0,) * len(p.paths)
        for path, w in zip(p.paths, weights, strict=True):
            own = out.get(path, np.asarray(model.si_value(path)))  # after earlier parameters
            if not p.is_group:
                out[path] = v
            elif p.combine == "offset":
                out[path] = own + w * (v - p.reference)
            elif p.combine == "set":
                out[path] = w * v
            else:
                out[path] = own * (v / p.reference)
    return out
