"""Signed-distance surfaces fixed in a body frame: analytic primitives, unions, meshes.

A surface is a document mapping (body-frame lengths in the model's length unit)::

    {type: sphere,   center: [x, y, z], radius: r}
    {type: plane,    point: [x, y, z], normal: [nx, ny, nz]}     # half-space; normal points out
    {type: torus,    center: [..], axis: [..], major_radius: R, minor_radius: r}
    {type: cylinder, center: [..], axis: [..], radius: r, half_length: h}   # h optional: infinite
    {type: box,      center: [..], half_extents: [hx, hy, hz]}   # axis-aligned in the body frame
    {type: union,        parts: [surface, ...]}                  # min of the parts
    {type: intersection, parts: [surface, ...]}                  # max of the parts
    {type: mesh, file: part.stl, spacing: 0.5, padding: 3, scale: 1,   # needs ligsim[mesh]
     interpolation: linear}                                        # or cubic (C1)

(``scale``: file length units per model length unit.)

Any surface may add ``invert: true``: the solid becomes the complement (a sphere becomes a
spherical dish or cavity). The signed distance ``sdf(x)`` (m) is negative inside the solid,
positive outside; its gradient is the outward unit normal (by autodiff).

:func:`compile_surface` turns a mapping into ``(node, params, aux)``: a hashable static
``node``, a flat dict of SI arrays (all differentiable), and numpy mesh data for sampling.
:func:`signed_distance` evaluates a node, pure ``jax.numpy``; :func:`sample_surface` places
area-weighted points on it (numpy, at compile time).

This module opens no file: a mesh surface takes its vertices and faces from the ``meshes``
mapping (``{file as written: MeshArrays}``) that :mod:`ligsim.io.mesh` reads and
:func:`ligsim.load_model` passes down. Each mesh's exact signed distance is precomputed on
a regular grid (closest triangle among the nearest candidates, sign by angle-weighted
pseudonormals) and evaluated by trilinear interpolation (``interpolation: linear``, the
default: continuous, gradient piecewise smooth, exact on planar faces, error O(spacing²))
or by tricubic Catmull-Rom interpolation (``cubic``: a continuous gradient, so a smooth
tangent stiffness for Newton, at 8x the cost per point).
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Mapping
from typing import Any, NamedTuple

import jax.numpy as jnp
import numpy as np

from ligsim._errors import ModelError

__all__ = [
    "MeshArrays",
    "compile_surface",
    "mesh_signed_distance_grid",
    "sample_surface",
    "signed_distance",
]

Array = Any
Node = tuple  # (kind, key, invert, children)
_PRIMITIVES = ("sphere", "plane", "torus", "cylinder", "box", "mesh")
_COMPOSITES = ("union", "intersection")
_FIELDS = {
    "sphere": {"center": "point", "radius": "length"},
    "plane": {"point": "point", "normal": "direction"},
    "torus": {"center": "point", "axis": "direction", "major_radius": "length",
              "minor_radius": "length"},
    "cylinder": {"center": "point", "axis": "direction", "radius": "length"},
    "box": {"center": "point", "half_extents": "extent"},
}
_OPTIONAL = {"cylinder": {"half_length"},
             "mesh": {"spacing", "padding", "scale", "candidates", "interpolation"}}


class MeshArrays(NamedTuple):
    """The triangles of one mesh file, as read by :func:`ligsim.io.mesh.read_mesh`.

    Attributes
    ----------
    vertices : ndarray, shape (n, 3)
        In the file's own length unit (a surface's ``scale`` and the model's length unit
        convert them to m).
    faces : ndarray of int, shape (m, 3)
        Vertex indices of each triangle.
    """

    vertices: np.ndarray
    faces: np.ndarray


# ---------------------------------------------------------------- evaluation (pure jnp) --


def _norm(v: Array) -> Array:
    """Euclidean norm over the last axis with finite derivatives at 0."""
    s = jnp.sum(v * v, axis=-1)
    pos = s > 0
    return jnp.where(pos, jnp.sqrt(jnp.where(pos, s, 1.0)), 0.0)


def _axial(x: Array, center: Array, axis: Array) -> tuple[Array, Array]:
    """Axial coordinate and distance from the axis through ``center`` along ``axis``."""
    rel = x - center
    z = rel @ axis
    return z, _norm(rel - z[..., None] * axis)


def _sphere(p: dict, k: str, x: Array) -> Array:
    return _norm(x - p[f"{k}.center"]) - p[f"{k}.radius"]


def _plane(p: dict, k: str, x: Array) -> Array:
    return (x - p[f"{k}.point"]) @ p[f"{k}.normal"]


def _torus(p: dict, k: str, x: Array) -> Array:
    z, rho = _axial(x, p[f"{k}.center"], p[f"{k}.axis"])
    tube = jnp.stack([rho - p[f"{k}.major_radius"], z], axis=-1)
    return _norm(tube) - p[f"{k}.minor_radius"]


def _cylinder(p: dict, k: str, x: Array) -> Array:
    z, rho = _axial(x, p[f"{k}.center"], p[f"{k}.axis"])
    radial = rho - p[f"{k}.radius"]
    half = p.get(f"{k}.half_length")
    if half is None:
        return radial
    d = jnp.stack([radial, jnp.abs(z) - half], axis=-1)
    return jnp.minimum(jnp.max(d, axis=-1), 0.0) + _norm(jnp.maximum(d, 0.0))


def _box(p: dict, k: str, x: Array) -> Array:
    q = jnp.abs(x - p[f"{k}.center"]) - p[f"{k}.half_extents"]
    return _norm(jnp.maximum(q, 0.0)) + jnp.minimum(jnp.max(q, axis=-1), 0.0)


def _catmull_rom(f: Array) -> tuple[Array, Array, Array, Array]:
    """Cubic-convolution weights (Keys 1981, a = -1/2) of nodes -1, 0, 1, 2 at fraction f."""
    f2, f3 = f * f, f * f * f
    return ((-f3 + 2 * f2 - f) / 2, (3 * f3 - 5 * f2 + 2) / 2, (-3 * f3 + 4 * f2 + f) / 2,
            (f3 - f2) / 2)


def _mesh(p: dict, k: str, x: Array, cubic: bool = False) -> Array:
    """Trilinear (C0) or tricubic Catmull-Rom (C1) interpolation of the grid.

    Outside the grid, the distance to the grid's box is added.
    """
    grid, origin, h = p[f"{k}.grid"], p[f"{k}.origin"], p[f"{k}.spacing"]
    n = jnp.asarray(grid.shape)
    u = (x - origin) / h
    uc = jnp.clip(u, 0.0, n - 1.0)
    i0 = jnp.clip(jnp.floor(uc), 0, n - 2).astype(int)
    f = uc - i0
    if cubic:
        w = [jnp.stack(_catmull_rom(f[..., a]), axis=-1) for a in range(3)]  # (..., 4) each
        value = 0.0
        for a in range(4):
            ia = jnp.clip(i0[..., 0] + a - 1, 0, n[0] - 1)
            for b in range(4):
                ib = jnp.clip(i0[..., 1] + b - 1, 0, n[1] - 1)
                for c in range(4):
                    ic = jnp.clip(i0[..., 2] + c - 1, 0, n[2] - 1)
                    value = value + w[0][..., a] * w[1][..., b] * w[2][..., c] * grid[ia, ib, ic]
        return value + _norm(u - uc) * h
    value = 0.0
    for corner in range(8):
        bits = jnp.asarray([(corner >> a) & 1 for a in range(3)])
        idx = i0 + bits
        wt = jnp.prod(jnp.where(bits == 1, f, 1.0 - f), axis=-1)
        value = value + wt * grid[idx[..., 0], idx[..., 1], idx[..., 2]]
    return value + _norm(u - uc) * h


_EVAL = {"sphere": _sphere, "plane": _plane, "torus": _torus, "cylinder": _cylinder,
         "box": _box, "mesh": _mesh}


def signed_distance(node: Node, params: dict[str, Array], x: Array) -> Array:
    """Signed distance (m) of points ``x`` (..., 3) in the body frame, shape (...).

    Negative inside the solid. ``jax.grad`` of it is the outward unit normal (exactly for
    the primitives away from their medial axes; for unions and intersections, that of the
    part that decides the min or max).
    """
    kind, key, invert, children = node
    if kind in _COMPOSITES:
        parts = jnp.stack([signed_distance(c, params, x) for c in children], axis=0)
        d = jnp.min(parts, axis=0) if kind == "union" else jnp.max(parts, axis=0)
    elif kind == "mesh_cubic":
        d = _mesh(params, key, x, cubic=True)
    else:
        d = _EVAL[kind](params, key, x)
    return -d if invert else d


# ------------------------------------------------------------ compilation from a mapping --


def _fail(source: str, path: str, rule: str, got: Any) -> ModelError:
    return ModelError(f"{source}: {path}: {rule}; got {got!r}")


def _vector(value: Any, source: str, path: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float) if isinstance(value, list | tuple) else None
    if arr is None or arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise _fail(source, path, "must be a list of 3 finite numbers", value)
    return arr


def _scalar(value: Any, source: str, path: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0 \
            or not math.isfinite(value):
        raise _fail(source, path, "must be a finite number > 0", value)
    return float(value)


def _primitive_params(kind: str, d: dict, key: str, scale: float, source: str,
                      path: str) -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    for name, what in _FIELDS[kind].items():
        if name not in d:
            raise _fail(source, f"{path}.{name}", "required field is missing", None)
        if what == "length":
            out[f"{key}.{name}"] = np.asarray(_scalar(d[name], source, f"{path}.{name}") * scale)
            continue
        vec = _vector(d[name], source, f"{path}.{name}")
        if what == "direction":
            if np.linalg.norm(vec) == 0:
                raise _fail(source, f"{path}.{name}", "must be a nonzero vector", d[name])
            vec = vec / np.linalg.norm(vec)
        elif what == "extent" and np.any(vec <= 0):
            raise _fail(source, f"{path}.{name}", "must be > 0", d[name])
        out[f"{key}.{name}"] = vec * (1.0 if what == "direction" else scale)
    if kind == "cylinder" and "half_length" in d:
        h = _scalar(d["half_length"], source, f"{path}.half_length")
        out[f"{key}.half_length"] = np.asarray(h * scale)
    return out


def _check_keys(kind: str, d: dict, source: str, path: str) -> None:
    allowed = {"type", "invert"} | set(_FIELDS.get(kind, {})) | _OPTIONAL.get(kind, set())
    allowed |= {"parts"} if kind in _COMPOSITES else set()
    allowed |= {"file"} if kind == "mesh" else set()
    # Pair-level options, read by ligsim.contact.compile.
    allowed |= {"sample_spacing", "blend", "clip", "clip_axis"}
    extra = sorted(set(d) - allowed)
    if extra:
        raise _fail(source, f"{path}.{extra[0]}", "unknown field", d[extra[0]])


def compile_surface(
    d: dict[str, Any],
    *,
    key: str,
    length_scale: float,
    meshes: Mapping[str, MeshArrays] | None = None,
    source: str = "<model>",
    path: str = "surface",
) -> tuple[Node, dict[str, np.ndarray], dict[str, Any]]:
    """Compile a surface mapping into a static node, SI parameters and mesh data.

    Parameters
    ----------
    d : dict
        The surface document (see the module docstring), lengths in the file's unit.
    key : str
        Prefix of this surface's parameter names (``f"{key}.radius"`` ...).
    length_scale : float
        Metres per file length unit.
    meshes : mapping of str to MeshArrays, optional
        The arrays of every mesh surface, keyed by its ``file`` as written
        (:func:`ligsim.io.mesh.read_meshes`). A mesh surface without them is refused.
    source, path : str
        Where the mapping came from, for error messages.

    Returns
    -------
    node : tuple
        Hashable static description, for :func:`signed_distance`.
    params : dict of numpy arrays
        SI values, names prefixed by ``key``.
    aux : dict
        ``{key: (vertices (n, 3) m, faces (m, 3))}`` of every mesh, for sampling.
    """
    if not isinstance(d, dict) or d.get("type") not in _PRIMITIVES + _COMPOSITES:
        got = d.get("type") if isinstance(d, dict) else d
        raise _fail(source, f"{path}.type",
                    f"must be one of {', '.join(_PRIMITIVES + _COMPOSITES)}", got)
    kind = d["type"]
    _check_keys(kind, d, source, path)
    invert = bool(d.get("invert", False))
    if kind in _COMPOSITES:
        parts = d.get("parts")
        if not isinstance(parts, list) or not parts:
            raise _fail(source, f"{path}.parts", "must be a nonempty list of surfaces", parts)
        nodes, params, aux = [], {}, {}
        for i, part in enumerate(parts):
            n, p, a = compile_surface(part, key=f"{key}.{i}", length_scale=length_scale,
                                      meshes=meshes, source=source, path=f"{path}.parts.{i}")
            nodes.append(n)
            params.update(p)
            aux.update(a)
        return (kind, key, invert, tuple(nodes)), params, aux
    if kind == "mesh":
        return _compile_mesh(d, key, length_scale, meshes or {}, source, path, invert)
    params = _primitive_params(kind, d, key, length_scale, source, path)
    return (kind, key, invert, ()), params, {}


def _mesh_arrays(d: dict, meshes: Mapping[str, MeshArrays], source: str,
                 path: str) -> MeshArrays:
    file = d.get("file")
    if not isinstance(file, str):
        raise _fail(source, f"{path}.file", "must be the path of an STL file", file)
    if file not in meshes:
        raise _fail(source, path, "mesh surface has no vertex and face arrays (mesh files "
                    "are read by ligsim.load_model or ligsim.io.mesh.read_meshes, then "
                    "Model.from_spec(doc, meshes=...))", file)
    arrays = meshes[file]
    if len(arrays[1]) == 0:
        raise _fail(source, path, "mesh has no triangles", file)
    return MeshArrays(np.asarray(arrays[0], dtype=float), np.asarray(arrays[1], dtype=np.int64))


def _compile_mesh(d: dict, key: str, length_scale: float, meshes: Mapping[str, MeshArrays],
                  source: str, path: str, invert: bool) -> tuple[Node, dict, dict]:
    raw = _mesh_arrays(d, meshes, source, path)
    scale = length_scale * (_scalar(d["scale"], source, f"{path}.scale") if "scale" in d else 1.0)
    vertices = raw.vertices * scale
    extent = float(np.max(np.ptp(vertices, axis=0)))
    spacing = _scalar(d["spacing"], source, f"{path}.spacing") * length_scale \
        if "spacing" in d else extent / 48.0
    padding = _scalar(d["padding"], source, f"{path}.padding") * length_scale \
        if "padding" in d else 3.0 * spacing
    candidates = int(d.get("candidates", 24))
    grid, origin = (a.copy() for a in _grid(raw, scale, spacing, padding, candidates))
    interpolation = d.get("interpolation", "linear")
    if interpolation not in ("linear", "cubic"):
        raise _fail(source, f"{path}.interpolation", "must be one of linear, cubic",
                    interpolation)
    params = {f"{key}.grid": grid, f"{key}.origin": origin, f"{key}.spacing": np.asarray(spacing)}
    kind = "mesh" if interpolation == "linear" else "mesh_cubic"
    return (kind, key, invert, ()), params, {key: (vertices, raw.faces)}


# ------------------------------------------------------------------------------ meshes --

#: Signed-distance grids already computed in this process (memory only), keyed by a digest
#: of the mesh arrays and the grid options; the oldest is dropped beyond ``_GRID_CACHE_SIZE``.
_GRIDS: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}
_GRID_CACHE_SIZE = 16


def _grid(raw: MeshArrays, scale: float, spacing: float, padding: float,
          candidates: int) -> tuple[np.ndarray, np.ndarray]:
    """The grid of one mesh, computed once per process and set of options."""
    digest = hashlib.sha256(np.ascontiguousarray(raw.vertices).tobytes()
                            + np.ascontiguousarray(raw.faces).tobytes()).hexdigest()
    key = (digest, raw.vertices.shape, raw.faces.shape, scale, spacing, padding, candidates)
    if key not in _GRIDS:
        grid, origin = mesh_signed_distance_grid(raw.vertices * scale, raw.faces,
                                                 spacing=spacing, padding=padding,
                                                 candidates=candidates)
        grid.setflags(write=False)
        if len(_GRIDS) >= _GRID_CACHE_SIZE:
            _GRIDS.pop(next(iter(_GRIDS)))
        _GRIDS[key] = grid, origin
    return _GRIDS[key]


def _closest_on_triangles(x: np.ndarray, a: np.ndarray, b: np.ndarray,
                          c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Closest points of triangles (a, b, c) to points ``x`` (all (..., 3)), and the feature.

    Feature codes: 0-2 vertex a, b, c; 3 edge ab, 4 edge bc, 5 edge ca; 6 face interior.
    (Region tests after Ericson, *Real-Time Collision Detection*, 2005, §5.1.5.)
    """
    dot = lambda u, v: np.sum(u * v, axis=-1)  # noqa: E731
    ab, ac, ap = b - a, c - a, x - a
    d1, d2 = dot(ab, ap), dot(ac, ap)
    bp = x - b
    d3, d4 = dot(ab, bp), dot(ac, bp)
    cp = x - c
    d5, d6 = dot(ab, cp), dot(ac, cp)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        t_ab = d1 / (d1 - d3)
        t_ac = d2 / (d2 - d6)
        t_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        denom = va + vb + vc
        v, w = vb / denom, vc / denom
    cases = [
        (d1 <= 0) & (d2 <= 0),
        (d3 >= 0) & (d4 <= d3),
        (d6 >= 0) & (d5 <= d6),
        (vc <= 0) & (d1 >= 0) & (d3 <= 0),
        (va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0),
        (vb <= 0) & (d2 >= 0) & (d6 <= 0),
    ]
    points = [a, b, c, a + t_ab[..., None] * ab, b + t_bc[..., None] * (c - b),
              a + t_ac[..., None] * ac]
    closest = a + v[..., None] * ab + w[..., None] * ac
    feature = np.full(x.shape[:-1], 6)
    for code in range(5, -1, -1):  # earlier tests take precedence
        closest = np.where(cases[code][..., None], points[code], closest)
        feature = np.where(cases[code], code, feature)
    return closest, feature


def _pseudonormals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Angle-weighted pseudonormals (Bærentzen & Aanæs 2005) per face and feature, (m, 7, 3)."""
    tri = vertices[faces]
    fn = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    fn = fn / np.maximum(np.linalg.norm(fn, axis=1, keepdims=True), 1e-300)
    vn = np.zeros_like(vertices)
    for i in range(3):
        e1 = tri[:, (i + 1) % 3] - tri[:, i]
        e2 = tri[:, (i + 2) % 3] - tri[:, i]
        cosang = np.sum(e1 * e2, 1) / np.maximum(
            np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1), 1e-300)
        np.add.at(vn, faces[:, i], np.arccos(np.clip(cosang, -1, 1))[:, None] * fn)
    edges = np.sort(np.stack([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]], 1), -1)
    uniq, inverse = np.unique(edges.reshape(-1, 2), axis=0, return_inverse=True)
    en = np.zeros((len(uniq), 3))
    np.add.at(en, inverse.ravel(), np.repeat(fn, 3, axis=0))
    out = np.concatenate([vn[faces], en[inverse.reshape(-1, 3)], fn[:, None]], axis=1)
    return out / np.maximum(np.linalg.norm(out, axis=-1, keepdims=True), 1e-300)


def mesh_signed_distance_grid(
    vertices: np.ndarray, faces: np.ndarray, *, spacing: float, padding: float,
    candidates: int = 24, chunk: int = 20000,
) -> tuple[np.ndarray, np.ndarray]:
    """Signed distance (m) of a closed triangle mesh on a regular grid around it.

    Each grid point's distance is the exact distance to the closest of its ``candidates``
    nearest triangles (by centroid); its sign, that of the angle-weighted pseudonormal at
    the closest feature (negative inside).

    Returns
    -------
    grid : array, shape (nx, ny, nz), m
    origin : array, shape (3,), m; node ``(i, j, k)`` sits at ``origin + spacing * (i, j, k)``.
    """
    from scipy.spatial import cKDTree

    lo = vertices.min(axis=0) - padding
    n = np.ceil((vertices.max(axis=0) + padding - lo) / spacing).astype(int) + 1
    axes = [lo[i] + spacing * np.arange(n[i]) for i in range(3)]
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    tri = vertices[faces]
    normals = _pseudonormals(vertices, faces)
    tree = cKDTree(tri.mean(axis=1))
    k = min(candidates, len(faces))
    out = np.empty(len(pts))
    for s in range(0, len(pts), chunk):
        x = pts[s:s + chunk]
        _, cand = tree.query(x, k=k)
        cand = cand.reshape(len(x), k)
        xb = np.repeat(x[:, None], k, axis=1)
        cp, feat = _closest_on_triangles(xb, tri[cand, 0], tri[cand, 1], tri[cand, 2])
        dist = np.linalg.norm(xb - cp, axis=-1)
        best = np.argmin(dist, axis=1)
        rows = np.arange(len(x))
        face, code = cand[rows, best], feat[rows, best]
        side = np.sum((x - cp[rows, best]) * normals[face, code], axis=-1)
        out[s:s + chunk] = np.where(side < 0, -1.0, 1.0) * dist[rows, best]
    return out.reshape(n), lo


# ---------------------------------------------------------------------------- sampling --


def _fibonacci_sphere(center: np.ndarray, radius: float, spacing: float):
    area = 4.0 * math.pi * radius**2
    n = max(math.ceil(area / spacing**2), 32)
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    phi = math.pi * (3.0 - math.sqrt(5.0)) * i
    r = np.sqrt(1.0 - z * z)
    pts = np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)
    return center + radius * pts, np.full(n, area / n)


def _frame(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors completing ``axis`` to a right-handed orthonormal frame."""
    helper = np.eye(3)[int(np.argmin(np.abs(axis)))]
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(axis, e1)


def _revolved(center, axis, spacing, radial, axial, dlength):
    """Midpoint samples of a surface of revolution given by a profile (radial(t), axial(t))."""
    e1, e2 = _frame(axis)
    rmax = float(np.max(radial))
    n_phi = max(math.ceil(2 * math.pi * rmax / spacing), 16)
    phi = (np.arange(n_phi) + 0.5) * 2 * math.pi / n_phi
    ring = np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2
    pts = center + radial[None, :, None] * ring[:, None, :] + axial[None, :, None] * axis
    w = np.broadcast_to(2 * math.pi / n_phi * radial * dlength, (n_phi, len(radial)))
    return pts.reshape(-1, 3), w.reshape(-1)


def _sample_primitive(kind: str, p: dict, key: str, spacing: float, aux: dict):
    g = lambda name: np.asarray(p[f"{key}.{name}"], dtype=float)  # noqa: E731
    if kind == "sphere":
        return _fibonacci_sphere(g("center"), float(g("radius")), spacing)
    if kind == "torus":
        big, small = float(g("major_radius")), float(g("minor_radius"))
        n = max(math.ceil(2 * math.pi * small / spacing), 16)
        theta = (np.arange(n) + 0.5) * 2 * math.pi / n
        radial = big + small * np.cos(theta)
        keep = radial > 0
        return _revolved(g("center"), g("axis"), spacing, radial[keep],
                         small * np.sin(theta)[keep], np.full(keep.sum(), 2 * math.pi * small / n))
    if kind == "cylinder" and f"{key}.half_length" in p:
        half = float(g("half_length"))
        n = max(math.ceil(2 * half / spacing), 2)
        z = -half + (np.arange(n) + 0.5) * 2 * half / n
        return _revolved(g("center"), g("axis"), spacing, np.full(n, float(g("radius"))), z,
                         np.full(n, 2 * half / n))
    if kind in ("mesh", "mesh_cubic"):
        vertices, faces = aux[key]
        tri = vertices[faces]
        area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), 1)
        return tri.mean(axis=1), area
    return None


def sample_surface(node: Node, params: dict[str, Array], spacing: float,
                   aux: dict[str, Any] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Area-weighted points on a surface, about ``spacing`` (m) apart.

    Spheres use a Fibonacci lattice, tori and capped cylinders a midpoint grid (cylinder
    caps are not sampled), meshes their face centroids with face areas. Planes, boxes and
    infinite cylinders are not sampled: in an intersection they only clip. A union keeps a
    part's samples that lie inside no other part; an intersection, those inside all others.

    Returns
    -------
    points : array, shape (n, 3), m, body frame
    weights : array, shape (n,), m² (sum ≈ the area)
    """
    aux = aux or {}
    kind, key, _invert, children = node
    if kind not in _COMPOSITES:
        out = _sample_primitive(kind, params, key, spacing, aux)
        if out is None:
            raise ModelError(f"contacts: {key}: a {kind} surface cannot be sampled (it can only "
                             f"clip, inside an intersection); got type {kind!r}")
        return out
    pts, wts = [], []
    for i, child in enumerate(children):
        if child[0] in ("plane", "box") or (child[0] == "cylinder"
                                            and f"{child[1]}.half_length" not in params):
            continue
        x, w = sample_surface(child, params, spacing, aux)
        jp = {k: jnp.asarray(v) for k, v in params.items()}
        keep = np.ones(len(x), bool)
        for j, other in enumerate(children):
            if j != i:
                d = np.asarray(signed_distance(other, jp, jnp.asarray(x)))
                keep &= (d >= -1e-9) if kind == "union" else (d <= 1e-9)
        pts.append(x[keep])
        wts.append(w[keep])
    if not pts:
        raise ModelError(f"contacts: {key}: no part of this {kind} can be sampled; got "
                         f"{[c[0] for c in children]}")
    return np.concatenate(pts), np.concatenate(wts)
