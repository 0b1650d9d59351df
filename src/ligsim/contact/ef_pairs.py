"""Elastic-foundation pairs as model parts: a hashable static entry and flat SI parameters.

The adapter between :mod:`~ligsim.contact.elastic_foundation` and the model's contact hooks
(:mod:`~ligsim.contact.compile`): :func:`compile_ef_pair` turns one pair (arrays in SI, as
the mesh reader delivers them) into ``(static, params)``; :func:`ef_pair_energy` is its
energy for ``contact_energy``; :func:`ef_pair_outputs` its per-face and resultant outputs.
Every array lives in ``params`` under ``contact.<name>.ef.*`` (index tables as float64, cast
back exactly), so the model's parameter handling needs no new kind of value.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import jax.numpy as jnp
import numpy as np

from ligsim._errors import ModelError
from ligsim.contact.elastic_foundation import (
    MODES,
    ef_contact,
    ef_energy,
    foundation_modulus,
    lumped_layers,
    series_layers,
)
from ligsim.contact.proximity import FaceSet, TriangleGrid, face_set, triangle_grid

__all__ = ["compile_ef_pair", "ef_pair_energy", "ef_pair_outputs"]

Array = Any
_GRID = TriangleGrid._fields
_FACES = FaceSet._fields
_KINDS = ("mesh", "sphere", "plane")


def _layer(d: Mapping[str, Any], what: str) -> tuple[float, float, float]:
    e, nu, h = d.get("elastic_modulus"), d.get("poissons_ratio"), d.get("thickness")
    if not (isinstance(e, int | float) and e > 0):
        raise ModelError(f"{what}.elastic_modulus: must be a number > 0 Pa; got {e!r}")
    if not (isinstance(nu, int | float) and 0 <= nu < 0.5):
        raise ModelError(f"{what}.poissons_ratio: must be in [0, 0.5); got {nu!r}")
    if not (isinstance(h, int | float) and h > 0):
        raise ModelError(f"{what}.thickness: must be a number > 0 m; got {h!r}")
    return float(e), float(nu), float(h)


def _material(layer: Mapping, target_layer: Mapping | None, law: str, layers: str,
              what: str) -> tuple[np.ndarray, np.ndarray]:
    a = _layer(layer, f"{what}.layer")
    if target_layer is None:
        k, h = lumped_layers(a)
        return np.asarray(k), np.asarray(h)
    b = _layer(target_layer, f"{what}.target_layer")
    if layers == "lumped":
        k, h = lumped_layers(a, b)
        return np.asarray(k), np.asarray(h)
    if layers != "series":
        raise ModelError(f"{what}.layers: must be one of lumped, series; got {layers!r}")
    if law == "nonlinear":
        return (np.asarray([foundation_modulus(a[0], a[1]), foundation_modulus(b[0], b[1])]),
                np.asarray([a[2], b[2]]))
    k, h = series_layers(a, b)
    return np.asarray(k), np.asarray(h)


def _variable_material(layer: Mapping, target_layer: Mapping, layers: str, law: str,
                       what: str) -> tuple[np.ndarray, str]:
    """Modulus and law of two layers whose thicknesses are per face (Smith 2018).

    The lumped model averages E and ν and adds the two thicknesses; the series model keeps
    both moduli (``*_series`` laws). Either way the target's thickness is read at the hit
    face at run time.
    """
    a, b = _layer(layer, f"{what}.layer"), _layer(target_layer, f"{what}.target_layer")
    if layers == "lumped":
        return np.asarray(lumped_layers(a, b)[0]), law
    if layers != "series":
        raise ModelError(f"{what}.layers: must be one of lumped, series; got {layers!r}")
    return (np.asarray([foundation_modulus(a[0], a[1]), foundation_modulus(b[0], b[1])]),
            f"{law}_series")


def _target_params(surface: Mapping[str, Any], pre: str, proximity: str, max_p: float | None,
                   what: str) -> tuple[str, dict[str, np.ndarray]]:
    kind = surface.get("type")
    if kind not in _KINDS:
        raise ModelError(f"{what}.type: must be one of {', '.join(_KINDS)}; got {kind!r}")
    if kind == "mesh":
        if max_p is None:
            raise ModelError(f"{what}: a mesh target needs max_proximity (m); got None")
        grid = triangle_grid(surface["vertices"], surface["faces"], max_proximity=max_p,
                             query=proximity, what=what)
        return kind, {f"{pre}{f}": np.asarray(getattr(grid, f), dtype=float) for f in _GRID}
    keys = ("center", "radius") if kind == "sphere" else ("point", "normal")
    return kind, {f"{pre}{k}": np.asarray(surface[k], dtype=float) for k in keys}


_OPTIONS = {"layers": "lumped", "law": "linear", "proximity": "ray", "min_proximity": 0.0,
            "max_proximity": None, "two_sided": False}


def compile_ef_pair(
    name: str, bodies: tuple[int, int], mesh_a: tuple[Any, Any], surface_b: Mapping[str, Any],
    *, layer: Mapping[str, Any], target_layer: Mapping[str, Any] | None = None,
    options: Mapping[str, Any] | None = None, thickness_per_face: Any = None,
    target_thickness_per_face: Any = None, source: str = "<model>",
) -> tuple[tuple, dict[str, np.ndarray]]:
    """Compile one EF pair (everything in SI) into a static entry and parameter arrays.

    Parameters
    ----------
    name : str
        Pair name (parameter keys start with ``contact.<name>.ef.``).
    bodies : (int, int)
        Body indices of the casting mesh (A) and of the target (B).
    mesh_a : (vertices (n, 3) m, faces (m, 3) int)
        The casting mesh in A's frame.
    surface_b : mapping
        ``{"type": "mesh", "vertices", "faces"}``, ``{"type": "sphere", "center",
        "radius"}`` or ``{"type": "plane", "point", "normal"}``, in B's frame (m).
    layer, target_layer : mapping
        ``{"elastic_modulus" Pa, "poissons_ratio", "thickness" m}`` of A's layer and,
        for cartilage on cartilage, of B's.
    options : mapping, optional
        ``layers`` (``lumped`` or ``series``: Smith 2018's ``use_lumped_contact_model``
        true/false), ``law``, ``proximity``, ``min_proximity``, ``max_proximity`` (as
        :func:`~ligsim.contact.elastic_foundation.ef_contact`), ``two_sided`` (OpenSim's
        mesh-on-mesh ``ElasticFoundationForce``: B's faces also carry springs against A and
        each side counts half; B must be a mesh). Defaults: ``lumped, linear, ray, 0, None, False``.
    thickness_per_face : array (n_a,), optional
        Per-face thickness of A's layer, m (e.g. from ``layer_thickness``); replaces
        ``layer["thickness"]``.
    target_thickness_per_face : array (n_b,), optional
        Per-face thickness of B's layer (a mesh target in ray mode), m; replaces
        ``target_layer["thickness"]``. With either per-face thickness and a
        ``target_layer``, the lumped model adds the two thicknesses and the series model
        keeps both layers, the target's read at each ray's hit face (Smith 2018 with
        ``use_variable_thickness``).
    """
    what = f"{source}: contacts.{name}"
    unknown = sorted(set(options or {}) - set(_OPTIONS))
    if unknown:
        raise ModelError(f"{what}.{unknown[0]}: unknown option (one of "
                         f"{', '.join(_OPTIONS)}); got {unknown[0]!r}")
    opt = {**_OPTIONS, **(options or {})}
    layers, law, proximity = opt["layers"], opt["law"], opt["proximity"]
    min_proximity, max_proximity, two_sided = (opt["min_proximity"], opt["max_proximity"],
                                               opt["two_sided"])
    body_a, body_b = bodies
    vertices_a, faces_a = mesh_a
    if proximity not in MODES:
        raise ModelError(f"{what}.proximity: must be one of {', '.join(MODES)}; got "
                         f"{proximity!r}")
    pre = f"contact.{name}.ef."
    faces = face_set(vertices_a, faces_a, what=f"{what}.surface_a")
    params = {f"{pre}a.{f}": np.asarray(getattr(faces, f)) for f in _FACES}
    variable = thickness_per_face is not None or target_thickness_per_face is not None
    if variable and target_layer is not None:
        if surface_b.get("type") != "mesh" or proximity != "ray" or two_sided:
            raise ModelError(f"{what}.target_layer: per-face layer thicknesses on two layers "
                             f"need a mesh surface_b, proximity ray and one side; got type "
                             f"{surface_b.get('type')!r}, {proximity}, two_sided {two_sided}")
        h = _per_face(thickness_per_face, _layer(layer, f"{what}.layer")[2], len(faces_a))
        h_b = _per_face(target_thickness_per_face,
                        _layer(target_layer, f"{what}.target_layer")[2],
                        len(surface_b["faces"]))
        k, law = _variable_material(layer, target_layer, layers, law, what)
        params[f"{pre}target_thickness"] = h_b
    else:
        if target_thickness_per_face is not None:
            raise ModelError(f"{what}.target_thickness_per_face: needs a target_layer; got "
                             f"none")
        k, h = _material(layer, target_layer, law, layers, what)
        if law == "nonlinear" and np.ndim(k) == 1:
            law = "nonlinear_series"
        if thickness_per_face is not None:
            h = np.asarray(thickness_per_face, dtype=float)
    params[f"{pre}modulus"], params[f"{pre}thickness"] = k, h
    kind, target = _target_params(surface_b, f"{pre}b.", proximity, max_proximity,
                                  f"{what}.surface_b")
    params.update(target)
    if two_sided:
        if kind != "mesh":
            raise ModelError(f"{what}.two_sided: needs a mesh surface_b; got type {kind!r}")
        back = face_set(surface_b["vertices"], surface_b["faces"], what=f"{what}.surface_b")
        params.update({f"{pre}b_faces.{f}": np.asarray(getattr(back, f)) for f in _FACES})
        _, grid_a = _target_params({"type": "mesh", "vertices": vertices_a, "faces": faces_a},
                                   f"{pre}a_grid.", proximity, max_proximity,
                                   f"{what}.surface_a")
        params.update(grid_a)
    static = (name, body_a, body_b, "elastic_foundation", kind, law, proximity,
              float(min_proximity), None if max_proximity is None else float(max_proximity),
              bool(two_sided))
    return static, params


def _per_face(values: Any, default: float, n: int) -> np.ndarray:
    return np.full(n, default) if values is None else np.asarray(values, dtype=float)


def _faces(params: Mapping[str, Array], pre: str) -> FaceSet:
    return FaceSet(*(jnp.asarray(params[pre + f]) for f in _FACES))


def _target(params: Mapping[str, Array], pre: str, kind: str) -> Any:
    if kind == "mesh":
        return TriangleGrid(*(jnp.asarray(params[pre + f]) for f in _GRID))
    keys = ("center", "radius") if kind == "sphere" else ("point", "normal")
    return {k: jnp.asarray(params[pre + k]) for k in keys}


def _sides(static: tuple, params: Mapping[str, Array]):
    """``(faces, target kind, target, A-is-caster, weight)`` of each side of the pair."""
    name, _ia, _ib, _, kind, *_rest, two_sided = static
    pre = f"contact.{name}.ef."
    sides = [(_faces(params, pre + "a."), kind, _target(params, pre + "b.", kind), True,
              0.5 if two_sided else 1.0)]
    if two_sided:
        sides.append((_faces(params, pre + "b_faces."), "mesh",
                      _target(params, pre + "a_grid.", "mesh"), False, 0.5))
    return sides


def _kw(static: tuple, params: Mapping[str, Array]) -> dict[str, Any]:
    name, *_, law, proximity, min_p, max_p, _two = static
    pre = f"contact.{name}.ef."
    modulus: Any = jnp.asarray(params[pre + "modulus"])
    thickness: Any = jnp.asarray(params[pre + "thickness"])
    target_thickness = params.get(pre + "target_thickness")
    if law.endswith("_series"):
        modulus = (modulus[0], modulus[1])
        if target_thickness is None:
            thickness = (thickness[0], thickness[1])
    return {"modulus": modulus, "thickness": thickness, "law": law, "mode": proximity,
            "min_proximity": min_p, "max_proximity": max_p,
            "target_thickness": None if target_thickness is None
            else jnp.asarray(target_thickness)}


def ef_pair_energy(static: tuple, params: Mapping[str, Array], pose_a: tuple[Array, Array],
                   pose_b: tuple[Array, Array]) -> Array:
    """Elastic energy (J) of one compiled pair at body poses ``(R, p)`` of A and B."""
    kw = _kw(static, params)
    total = jnp.zeros(())
    for faces, kind, target, a_casts, weight in _sides(static, params):
        pa, pb = (pose_a, pose_b) if a_casts else (pose_b, pose_a)
        total = total + weight * ef_energy(faces, kind, target, pa, pb, **kw)
    return total


def ef_pair_outputs(static: tuple, params: Mapping[str, Array], pose_a: tuple[Array, Array],
                    pose_b: tuple[Array, Array]) -> dict[str, Array]:
    """Outputs of A's faces (:func:`ef_contact`).

    The explicit ``force`` and ``moment`` on A are summed over both sides of a two-sided
    pair.
    """
    kw = _kw(static, params)
    outs = []
    for faces, kind, target, a_casts, weight in _sides(static, params):
        pa, pb = (pose_a, pose_b) if a_casts else (pose_b, pose_a)
        out = ef_contact(faces, kind, target, pa, pb, **kw)
        sign = weight if a_casts else -weight
        outs.append((out, sign))
    first = dict(outs[0][0])
    first["force"] = sum(sign * o["force"] for o, sign in outs)
    first["moment"] = sum(sign * o["moment"] for o, sign in outs)
    return first
