"""Model hooks: compile a document's ``contacts`` and evaluate their total energy.

``compile_contacts(spec, body_index, length_scale)`` returns a hashable static structure
and a flat dict of SI arrays (names start with ``contact``) that join the model's
``structure`` and ``params``; ``contact_energy(static, params, R, p)`` is the scalar energy
(J) that joins :func:`ligsim.model.forces.elastic_energy`, so contact forces are ``-dV/dq``
like every other conservative element.

A pair reads (file units)::

    contacts:
      medial_tf:
        body_a: femur                # carries the spheres (point) or the samples (pressure)
        body_b: tibia                # carries the signed-distance surface
        surface_a: {type: sphere, center: [-23.8, 0, 0], radius: 36}
        surface_b: {type: sphere, center: [-23.8, 0, 40], radius: 37.2, invert: true}
        stiffness: 5000              # point: N/length^τ ; pressure: N/length^(2+τ)
        exponent: 2.2
        method: point                # optional once ContactPair has it; default point

``surface_a`` may also carry ``sample_spacing`` (length; pressure method) and, for
point-method spheres clipped by planes, ``clip``: ``gate`` (the default; each sphere is
its own contact, counted while its contact point is kept, with a smooth ``blend`` width
and an optional ``clip_axis``, a direction in ``body_b``'s frame along which the contact
point is read in place of B's local normal) or ``cap`` (the clipped spheres are one solid
with one contact at its deepest point, one clip plane per sphere: exact, and no clip
weight whose energy can fold; ``blend`` is then the width of overlap over which the
maximum over the spheres is smoothed; :func:`ligsim.contact.pairs.cap_overlaps`). The
exponent is static (fixed at compile time); the stiffness and all geometry are
differentiable.

Knee recipes for the point method (each tested in ``tests/test_contact.py``):

- insert: ``intersection`` of the top plane (normal up) and one inverted sphere per dish;
- condyle: a sphere, or a J-curve as the ``union`` of a distal and a posterior sphere, each
  ``intersection``-clipped by the plane through the distal centre and the tangency line
  (``clip: gate`` with a ``blend``, as the bundled knees; ``clip: cap`` makes the two one
  solid, whose edge on the clip plane then counts off the midline);
- trochlear groove: an inverted torus about the flexion axis (``major_radius`` = sagittal
  radius of the groove floor + coronal radius, ``minor_radius`` = coronal radius), with
  the patellar dome as a sphere on the patella (body A);
- post–cam: spheres on the post (body A, tibia) against a capped cylinder cam (body B).

A body A sphere sees only the pair's surface B, so give each condyle its own pair or make
B the whole insert (an inverted dish sphere alone is solid everywhere outside its cavity).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from ligsim._errors import ModelError
from ligsim.contact.ef_pairs import compile_ef_pair, ef_pair_energy, ef_pair_outputs
from ligsim.contact.elastic_foundation import layer_thickness
from ligsim.contact.pairs import (
    point_energy,
    point_force_magnitude,
    point_overlaps,
    pressure_energy,
    pressure_force_magnitude,
    relative_points,
)
from ligsim.contact.proximity import face_set, triangle_grid
from ligsim.contact.surfaces import (
    MeshArrays,
    Node,
    compile_surface,
    sample_surface,
    signed_distance,
)

__all__ = [
    "clip_options",
    "compile_contacts",
    "contact_energy",
    "contact_forces",
    "contact_parameter_locations",
    "contact_reports",
]

Array = Any
METHODS = ("point", "pressure", "elastic_foundation")
CLIPS = ("gate", "cap")
EF = "elastic_foundation"


def _method(pair: Any, source: str, name: str) -> str:
    method = getattr(pair, "method", None) or "point"
    if method not in METHODS:
        raise ModelError(f"{source}: contacts.{name}.method: must be one of "
                         f"{', '.join(METHODS)}; "
                         f"got {method!r}")
    return method


def _sphere_parts(node: Node, source: str, path: str) -> list[tuple[str, list[Node]]]:
    """``(sphere key, clip plane nodes)`` of a point-method surface A."""
    kind, key, invert, children = node
    if kind == "sphere" and not invert:
        return [(key, [])]
    if kind == "union" and not invert:
        return [s for c in children for s in _sphere_parts(c, source, path)]
    if kind == "intersection" and not invert:
        spheres = [c for c in children if c[0] == "sphere" and not c[2]]
        planes = [c for c in children if c[0] == "plane"]
        if len(spheres) == 1 and len(spheres) + len(planes) == len(children):
            return [(spheres[0][1], planes)]
    raise ModelError(
        f"{source}: {path}: method point needs spheres, unions of them, or a sphere "
        f"intersected with planes (use method: pressure for other shapes); got type {kind!r}"
    )


def _point_arrays(node: Node, p: dict, source: str, path: str,
                  clip: str) -> dict[str, np.ndarray]:
    parts = _sphere_parts(node, source, path)
    g = max((len(planes) for _, planes in parts), default=0)
    if clip == "cap" and g > 1:
        raise ModelError(f"{source}: {path}: clip cap takes at most one clip plane per "
                         f"sphere; got {g}")
    m = len(parts)
    out = {"centers": np.zeros((m, 3)), "radii": np.zeros(m), "gate_point": np.zeros((m, g, 3)),
           "gate_normal": np.zeros((m, g, 3)), "gate_mask": np.zeros((m, g))}
    for i, (key, planes) in enumerate(parts):
        out["centers"][i] = p[f"{key}.center"]
        out["radii"][i] = p[f"{key}.radius"]
        for j, (_, pk, inv, _) in enumerate(planes):
            out["gate_point"][i, j] = p[f"{pk}.point"]
            out["gate_normal"][i, j] = -p[f"{pk}.normal"] if inv else p[f"{pk}.normal"]
            out["gate_mask"][i, j] = 1.0
    return out


def _clip_axis(surface: dict, method: str, source: str, path: str) -> np.ndarray | None:
    """The unit ``clip_axis`` of ``surface`` (point method only), or None when absent."""
    value = surface.get("clip_axis")
    if value is None:
        return None
    try:
        vec = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        vec = np.zeros(0)
    if method != "point" or vec.shape != (3,) or not np.all(np.isfinite(vec)) \
            or not np.linalg.norm(vec) > 0:
        raise ModelError(f"{source}: {path}.clip_axis: must be a nonzero direction [x, y, z] "
                         f"in body_b's frame, with method point; got {value!r}")
    return vec / np.linalg.norm(vec)


def _clip(surface: dict, method: str, scale: float, source: str,
          path: str) -> tuple[str, float]:
    """``(mode, blend width in m)`` of a pair's clipped spheres."""
    mode = surface.get("clip", "gate")
    if mode not in CLIPS or (mode == "cap" and method != "point"):
        raise ModelError(f"{source}: {path}.clip: must be one of {', '.join(CLIPS)} (cap "
                         f"with method point); got {mode!r}")
    if mode == "cap" and "clip_axis" in surface:
        raise ModelError(f"{source}: {path}.clip_axis: applies to clip gate, not cap; got "
                         f"{surface['clip_axis']!r}")
    return mode, _length_option(surface, "blend", scale, source, path)


def clip_options(clip: tuple[str, float]) -> dict[str, Any]:
    """Keywords of :func:`~ligsim.contact.pairs.point_overlaps` for a compiled ``clip``."""
    return {"blend": clip[1], "cap": clip[0] == "cap"}


def point_spheres(params: Mapping[str, Array], name: str) -> dict[str, Array]:
    """The point-method sphere arrays of pair ``name`` (:func:`point_overlaps`' ``spheres``)."""
    pre = f"contact.{name}.a."
    fields = ("centers", "radii", "gate_point", "gate_normal", "gate_mask", "clip_axis")
    return {f: params[pre + f] for f in fields if pre + f in params}


def _length_option(surface: dict, field: str, scale: float, source: str, path: str) -> float:
    value = surface.get(field, 0.0)
    if isinstance(value, bool) or not isinstance(value, int | float) or value < 0:
        raise ModelError(f"{source}: {path}.{field}: must be a number >= 0; got {value!r}")
    return float(value) * scale


def compile_contacts(
    spec: Any, body_index: dict[str, int], length_scale: float, *,
    meshes: Mapping[str, MeshArrays] | None = None, source: str = "<model>",
) -> tuple[tuple, dict[str, np.ndarray]]:
    """Compile ``spec.contacts`` into a static structure and SI parameter arrays.

    Parameters
    ----------
    spec : ModelSpec
        Any object with a ``contacts`` mapping of name → ContactPair.
    body_index : dict
        Body name → index into the model's body arrays (``ground`` included).
    length_scale : float
        Metres per file length unit.
    meshes : mapping of str to MeshArrays, optional
        Vertices and faces of every mesh surface, keyed by its ``file`` as written
        (read by :func:`ligsim.io.mesh.read_meshes`; this module opens no file).
    source : str
        File name for error messages.

    Returns
    -------
    static : tuple
        One hashable entry per pair:
        ``(name, body_a, body_b, method, exponent, clip, node_b)`` with ``clip`` the
        ``(mode, blend width in m)`` of :func:`clip_options`, or for an
        ``elastic_foundation`` pair the entry of
        :func:`~ligsim.contact.ef_pairs.compile_ef_pair` (method at index 3 as well).
    params : dict of numpy arrays
        ``contact_stiffness`` (n_pairs,), SI (N/m^τ or N/m^(2+τ)); per pair
        ``contact.<name>.a.*`` (spheres or samples of A) and ``contact.<name>.b.*``
        (surface B). Empty when there are no contacts.
    """
    static, params, stiffness = [], {}, []
    for name, pair in spec.contacts.items():
        path = f"contacts.{name}"
        method = _method(pair, source, name)
        if method == EF:
            entry, arrays = _ef_pair(name, pair, body_index, length_scale, meshes or {}, source)
            static.append(entry)
            params.update(arrays)
            stiffness.append(0.0)  # keeps contact_stiffness indexed by pair; EF has its own
            continue
        tau = float(pair.exponent)
        if tau < 1.0:
            raise ModelError(f"{source}: {path}.exponent: must be >= 1 (a contact stiffness "
                             f"finite at first touch); got {tau!r}")
        kw: dict[str, Any] = {"length_scale": length_scale, "meshes": meshes, "source": source}
        node_a, pa, aux_a = compile_surface(pair.surface_a, key=f"contact.{name}.a_surface",
                                            path=f"{path}.surface_a", **kw)
        node_b, pb, _ = compile_surface(pair.surface_b, key=f"contact.{name}.b",
                                        path=f"{path}.surface_b", **kw)
        params.update(pb)
        clip = _clip(pair.surface_a, method, length_scale, source, f"{path}.surface_a")
        axis = _clip_axis(pair.surface_a, method, source, f"{path}.surface_a")
        if method == "point":
            arrays = _point_arrays(node_a, pa, source, f"{path}.surface_a", clip[0])
            if axis is not None:
                arrays["clip_axis"] = axis
            stiffness.append(pair.stiffness / length_scale**tau)
        else:
            spacing = _length_option(pair.surface_a, "sample_spacing", length_scale, source,
                                     f"{path}.surface_a")
            if spacing <= 0:
                raise ModelError(f"{source}: {path}.surface_a.sample_spacing: method pressure "
                                 f"needs a sample spacing > 0; got {spacing!r}")
            pts, wts = sample_surface(node_a, pa, spacing, aux_a)
            arrays = {"points": pts, "weights": wts}
            stiffness.append(pair.stiffness / length_scale ** (tau + 2.0))
        params.update({f"contact.{name}.a.{k}": v for k, v in arrays.items()})
        static.append((name, body_index[pair.body_a], body_index[pair.body_b], method, tau,
                       clip, node_b))
    if static:
        params["contact_stiffness"] = np.asarray(stiffness, dtype=float)
    return tuple(static), params


def _ef_surface(surface: Mapping[str, Any], meshes: Mapping[str, MeshArrays],
                length_scale: float, source: str, path: str) -> dict[str, Any]:
    """An EF pair's surface in SI: mesh arrays (file units × scale × unit), sphere or plane."""
    kind = surface.get("type")
    if kind == "mesh":
        file = str(surface.get("file"))
        if file not in meshes:
            raise ModelError(f"{source}: {path}: mesh surface has no vertex and face arrays "
                             f"(mesh files are read by ligsim.load_model); got {file!r}")
        scale = length_scale * float(surface.get("scale", 1.0))
        vertices, faces = meshes[file]
        return {"type": "mesh", "vertices": np.asarray(vertices, float) * scale,
                "faces": np.asarray(faces, np.int64)}
    if kind == "sphere":
        return {"type": "sphere", "center": np.asarray(surface["center"], float) * length_scale,
                "radius": float(surface["radius"]) * length_scale}
    if kind == "plane":
        return {"type": "plane", "point": np.asarray(surface["point"], float) * length_scale,
                "normal": np.asarray(surface["normal"], float)}
    raise ModelError(f"{source}: {path}.type: method elastic_foundation takes a mesh, sphere "
                     f"or plane; got {kind!r}")


def _ef_layer(layer: Mapping[str, Any] | None, length_scale: float,
              per_face: np.ndarray | None = None) -> dict[str, Any] | None:
    """A layer in SI: modulus force/length² → Pa, thickness length → m (ν as given).

    A layer measured to its bone (``per_face``) stands in its thinnest face's thickness;
    the per-face values replace it in :func:`compile_ef_pair`.
    """
    if layer is None:
        return None
    out = {k: v for k, v in layer.items() if k != "thickness_from"}
    if per_face is not None:
        out["thickness"] = float(np.min(per_face)) / length_scale
    for key, power in (("elastic_modulus", -2), ("thickness", 1)):
        if isinstance(out.get(key), int | float) and not isinstance(out.get(key), bool):
            out[key] = float(out[key]) * length_scale**power
    return out


_THICKNESS_FROM = ("file", "min_thickness", "max_thickness")


def _positive_length(d: Mapping[str, Any], key: str, length_scale: float, source: str,
                     path: str) -> float:
    value = d.get(key)
    if isinstance(value, bool) or not (isinstance(value, int | float) and value > 0):
        raise ModelError(f"{source}: {path}.{key}: must be a length > 0; got {value!r}")
    return float(value) * length_scale


def _thickness_from(layer: Mapping[str, Any] | None, surface: Mapping[str, Any],
                    meshes: Mapping[str, MeshArrays], length_scale: float, source: str,
                    path: str) -> np.ndarray | None:
    """Per-face thickness (m) of a layer on ``surface`` measured to its bone mesh.

    Smith 2018's ``use_variable_thickness`` as ``Smith2018ContactMesh`` computes it: along
    each face's inward normal to the first bone triangle facing it; thinner than
    ``min_thickness`` reads as ``min_thickness``, and so does a face with no bone within
    ``max_thickness``. None when the layer has no ``thickness_from``.
    """
    layer = layer or {}
    back = layer.get("thickness_from")
    if back is None:
        return None
    where = f"{path}.thickness_from"
    if not isinstance(back, Mapping):
        raise ModelError(f"{source}: {where}: must be a mapping {{file, min_thickness, "
                         f"max_thickness}}; got {back!r}")
    unknown = sorted(set(back) - set(_THICKNESS_FROM))
    if unknown:
        raise ModelError(f"{source}: {where}.{unknown[0]}: unknown field (one of "
                         f"{', '.join(_THICKNESS_FROM)}); got {unknown[0]!r}")
    if "thickness" in layer:
        raise ModelError(f"{source}: {path}: give thickness or thickness_from, not both; got "
                         f"thickness {layer['thickness']!r}")
    if surface.get("type") != "mesh":
        raise ModelError(f"{source}: {where}: needs a mesh surface; got type "
                         f"{surface.get('type')!r}")
    lo = _positive_length(back, "min_thickness", length_scale, source, where)
    hi = _positive_length(back, "max_thickness", length_scale, source, where)
    if hi <= lo:
        raise ModelError(f"{source}: {where}.max_thickness: must exceed min_thickness; got "
                         f"{back['max_thickness']!r}")
    bone_spec = {"type": "mesh", "file": back.get("file")}
    bone = _ef_surface(bone_spec, meshes, length_scale, source, where)
    mesh = _ef_surface(surface, meshes, length_scale, source, path)
    # the same arrays measured the same way give the same thicknesses: a model rebuilt by
    # with_values/replace, or a mesh shared by two pairs, is measured once
    raw = (meshes[str(surface["file"])], meshes[str(bone_spec["file"])])
    key = (*map(id, raw), float(surface.get("scale", 1.0)), length_scale, lo, hi)
    cached = _MEASURED.get(key)
    if cached is not None and all(a is b for a, b in zip(cached[0], raw, strict=True)):
        return cached[1]
    grid = triangle_grid(bone["vertices"], bone["faces"], max_proximity=hi,
                         what=f"{source}: {where}")
    faces = face_set(mesh["vertices"], mesh["faces"], what=f"{source}: {path}")
    h = np.asarray(_measured_thickness(faces, grid, default=lo, min_thickness=lo,
                                       max_thickness=hi))
    if len(_MEASURED) >= 32:
        _MEASURED.clear()
    _MEASURED[key] = (raw, h)
    return h


#: Measured thicknesses by (mesh arrays, bone arrays, scales, limits); the arrays are kept
#: so that a reused ``id`` never matches another mesh.
_MEASURED: dict[tuple, tuple[tuple[MeshArrays, MeshArrays], np.ndarray]] = {}
# one compiled program per mesh size, not one per operation (seconds per large mesh)
_measured_thickness = jax.jit(layer_thickness,
                              static_argnames=("default", "min_thickness", "max_thickness"))


def _ef_pair(name: str, pair: Any, body_index: dict[str, int], length_scale: float,
             meshes: Mapping[str, MeshArrays], source: str) -> tuple[tuple, dict]:
    """One ``method: elastic_foundation`` pair compiled by :func:`compile_ef_pair`."""
    path = f"contacts.{name}"
    mesh_a = _ef_surface(pair.surface_a, meshes, length_scale, source, f"{path}.surface_a")
    if mesh_a["type"] != "mesh":
        raise ModelError(f"{source}: {path}.surface_a.type: method elastic_foundation casts "
                         f"from a mesh on body A; got {mesh_a['type']!r}")
    surface_b = _ef_surface(pair.surface_b, meshes, length_scale, source, f"{path}.surface_b")
    h_a, h_b = (_thickness_from(layer, surface, meshes, length_scale, source, f"{path}.{side}")
                for layer, surface, side in ((pair.layer, pair.surface_a, "layer"),
                                             (pair.target_layer, pair.surface_b,
                                              "target_layer")))
    options = dict(pair.options or {})
    for key in ("min_proximity", "max_proximity"):
        if isinstance(options.get(key), int | float) and not isinstance(options[key], bool):
            options[key] = float(options[key]) * length_scale
    return compile_ef_pair(
        name, (body_index[pair.body_a], body_index[pair.body_b]),
        (mesh_a["vertices"], mesh_a["faces"]), surface_b,
        layer=_ef_layer(pair.layer, length_scale, h_a) or {},
        target_layer=_ef_layer(pair.target_layer, length_scale, h_b), options=options,
        thickness_per_face=h_a, target_thickness_per_face=h_b, source=source)


def contact_parameter_locations(
    spec: Any, length_scale: float, length_unit: str,
) -> dict[str, tuple[str, tuple[int, ...], float, str]]:
    """Dotted paths of the pairs' stiffnesses → ``(key, index, scale, unit)``.

    Wrap each value in :class:`ligsim.model.model.ParameterLocation` to expose
    ``contacts.<name>.stiffness`` to ``model.replace``, fitting and sensitivities.
    """
    out: dict[str, tuple[str, tuple[int, ...], float, str]] = {}
    for i, (name, pair) in enumerate(spec.contacts.items()):
        if getattr(pair, "method", None) == EF:
            continue  # its layer's modulus and thickness live in the document
        tau = float(pair.exponent)
        power = tau if (getattr(pair, "method", None) or "point") == "point" else tau + 2.0
        out[f"contacts.{name}.stiffness"] = (
            "contact_stiffness", (i,), length_scale**-power, f"N/{length_unit}^{power:g}")
    return out


def _ef_magnitude(entry: tuple, params: Mapping[str, Array], pose_a, pose_b) -> Array:
    """Normal force of an EF pair (N): the norm of its summed face forces."""
    force = ef_pair_outputs(entry, params, pose_a, pose_b)["force"]
    return jnp.sqrt(jnp.sum(force * force) + 1e-300)


def _pair_terms(entry: tuple, i: int, params: Mapping[str, Array], body_r: Array,
                body_p: Array):
    if entry[3] == EF:
        ia, ib = entry[1], entry[2]
        ef_args = (entry, params, (body_r[ia], body_p[ia]), (body_r[ib], body_p[ib]))
        return ef_pair_energy, _ef_magnitude, ef_args, {}
    name, ia, ib, method, tau, clip, node_b = entry
    pose_a, pose_b = (body_r[ia], body_p[ia]), (body_r[ib], body_p[ib])
    k = params["contact_stiffness"][i]
    pre = f"contact.{name}.a."
    if method == "point":
        args: tuple[Any, ...] = (point_spheres(params, name), node_b, params, pose_a, pose_b)
        return point_energy, point_force_magnitude, args, {"stiffness": k, "exponent": tau,
                                                           **clip_options(clip)}
    args = (params[pre + "points"], params[pre + "weights"], node_b, params, pose_a, pose_b)
    return pressure_energy, pressure_force_magnitude, args, {"stiffness": k, "exponent": tau}


def contact_energy(static: tuple, params: Mapping[str, Array], body_R: Array,
                   body_p: Array) -> Array:
    """Total elastic contact energy (J) at one pose; pure ``jax.numpy``.

    Parameters
    ----------
    static : tuple
        From :func:`compile_contacts`.
    params : dict of arrays
        The model's parameters (containing the ``contact*`` entries).
    body_R : array, shape (n_bodies, 3, 3)
    body_p : array, shape (n_bodies, 3), m
        Body poses in ground (:func:`ligsim.model.kinematics.body_poses`).
    """
    total = jnp.zeros(())
    for i, entry in enumerate(static):
        energy, _, args, kw = _pair_terms(entry, i, params, body_R, body_p)
        total = total + energy(*args, **kw)
    return total


def contact_forces(static: tuple, params: dict[str, Array], body_R: Array,
                   body_p: Array) -> tuple[Array, Array]:
    """Per pair: the resultant contact force on body B in ground (N), and its normal sum.

    Returns
    -------
    resultant : array, shape (n_pairs, 3)
        ``-∂E/∂p_B``: the net force A exerts on B, in ground axes.
    normal_sum : array, shape (n_pairs,)
        Sum of the local normal force magnitudes (N), e.g. medial + lateral of one pair.
    """
    if not static:
        return jnp.zeros((0, 3)), jnp.zeros(0)
    res, mag = [], []
    for i, entry in enumerate(static):
        energy, magnitude, args, kw = _pair_terms(entry, i, params, body_R, body_p)
        ib = entry[2]

        def shifted(dp, energy=energy, ib=ib, i=i, entry=entry):
            e, _, a, k = _pair_terms(entry, i, params, body_R, body_p.at[ib].add(dp))
            return e(*a, **k)

        res.append(-jax.grad(shifted)(jnp.zeros(3)))
        mag.append(magnitude(*args, **kw))
    return jnp.stack(res), jnp.stack(mag)


def contact_reports(static: tuple, params: dict[str, Array], body_R: Array,
                    body_p: Array) -> Array:
    """Largest overlap (m) of every pair at one pose, shape (n_pairs,); negative = gap."""
    out = []
    for entry in static:
        if entry[3] == EF:
            ia, ib = entry[1], entry[2]
            depth = ef_pair_outputs(entry, params, (body_R[ia], body_p[ia]),
                                    (body_R[ib], body_p[ib]))["depth"]
            out.append(jnp.max(depth))
            continue
        name, ia, ib, method, _tau, clip, node_b = entry
        pose_a, pose_b = (body_R[ia], body_p[ia]), (body_R[ib], body_p[ib])
        pre = f"contact.{name}.a."
        if method == "point":
            overlap, weight = point_overlaps(point_spheres(params, name), node_b, params,
                                             pose_a, pose_b, **clip_options(clip))
            out.append(jnp.max(jnp.where(weight > 0, overlap, -jnp.inf)))
        else:
            x = relative_points(params[pre + "points"], pose_a, pose_b)
            out.append(jnp.max(-signed_distance(node_b, params, x)))
    return jnp.stack(out) if out else jnp.zeros(0)
