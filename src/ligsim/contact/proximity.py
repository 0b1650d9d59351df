r"""Proximity of a triangle mesh's faces to an opposing surface, for elastic-foundation contact.

Every face ``i`` of the *casting* mesh (body A) has a centroid :math:`c_i`, an outward unit
normal :math:`n_i` and an area :math:`A_i`. Its proximity (penetration depth) into the
opposing *target* surface (body B) is measured in one of two ways:

``ray`` (Bei & Fregly 2004; Smith et al. 2018)
    the distance :math:`t` along the inward ray :math:`c_i - t\,n_i` to the first point where
    the ray leaves the target solid (a target face whose outward normal has a positive
    component along the ray), with ``min_proximity < t <= max_proximity``; no hit = no
    contact. Closed form for spheres and planes; for meshes, Möller–Trumbore ray–triangle
    tests against the candidate triangles of a uniform grid (:func:`triangle_grid`).
``nearest`` (Simbody/OpenSim ``ElasticFoundationForce``)
    :math:`d_i = -\mathrm{sdf}_B(c_i)`, the distance to the closest point of the target,
    positive inside it; any surface :func:`ligsim.contact.surfaces.signed_distance` knows.

Both are pure ``jax.numpy`` and piecewise smooth in the poses (the choice of the hit
triangle and of the grid cell are piecewise constant), so forces and tangents come from
autodiff. The grid is built once in NumPy in the target's body frame: the target is rigid,
so its triangles never move in that frame.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from ligsim._errors import ModelError
from ligsim.contact.surfaces import Node, signed_distance

__all__ = [
    "FaceSet",
    "TriangleGrid",
    "face_set",
    "nearest_depth",
    "nearest_mesh",
    "ray_mesh",
    "ray_plane",
    "ray_sphere",
    "triangle_grid",
]

Array = Any
_FAR = 1e30


class FaceSet(NamedTuple):
    """The faces of a casting mesh in its body frame (SI)."""

    centroids: Array  #: (n, 3) m
    normals: Array  #: (n, 3) outward unit normals
    areas: Array  #: (n,) m²


class TriangleGrid(NamedTuple):
    """A target mesh in its body frame, with a uniform grid of candidate triangles.

    ``rows[cell]`` indexes ``table``; ``table[row]`` lists (−1 padded) every triangle whose
    bounding box, grown by half a cell, overlaps the cell. Row 0 is empty (cells outside).
    A ray is probed at ``offsets`` (spaced at most one cell apart from 0 to the longest
    ray), so the point where it crosses a triangle lies within half a cell of a probe and
    that triangle is among the probe's candidates.
    """

    triangles: Array  #: (m, 3, 3) m
    normals: Array  #: (m, 3) outward unit normals
    origin: Array  #: (3,) m, corner of cell (0, 0, 0)
    cell: Array  #: () m, cell edge
    shape: Array  #: (3,) int32, cells per axis
    rows: Array  #: (nx*ny*nz,) int32
    table: Array  #: (n_rows, k) int32
    offsets: Array  #: (s,) m, probe distances along a ray, 0 .. max_proximity


def _check_mesh(vertices: Any, faces: Any, what: str) -> tuple[np.ndarray, np.ndarray]:
    v = np.asarray(vertices, dtype=float)
    f = np.asarray(faces)
    if v.ndim != 2 or v.shape[1] != 3:
        raise ModelError(f"{what}.vertices: must have shape (n, 3); got {v.shape}")
    if f.ndim != 2 or f.shape[1] != 3 or not np.issubdtype(f.dtype, np.integer) or len(f) == 0:
        raise ModelError(f"{what}.faces: must be a nonempty integer array of shape (m, 3); "
                         f"got {f.dtype} {f.shape}")
    if f.min() < 0 or f.max() >= len(v):
        raise ModelError(f"{what}.faces: vertex indices must lie in [0, {len(v) - 1}]; got "
                         f"{f.min()}..{f.max()}")
    return v, f.astype(np.int64)


def _normals_areas(tri: np.ndarray, what: str) -> tuple[np.ndarray, np.ndarray]:
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    norm = np.linalg.norm(cross, axis=1)
    if np.any(norm <= 0):
        raise ModelError(f"{what}.faces: face {int(np.argmin(norm))} is degenerate (zero area); "
                         f"got area 0")
    return cross / norm[:, None], 0.5 * norm


def face_set(vertices: Any, faces: Any, *, what: str = "mesh") -> FaceSet:
    """Centroids, outward normals (right-hand rule on the vertex order) and areas of faces.

    Parameters
    ----------
    vertices : array, shape (n, 3), m
    faces : int array, shape (m, 3)
    what : str
        Name used in error messages.
    """
    v, f = _check_mesh(vertices, faces, what)
    tri = v[f]
    normals, areas = _normals_areas(tri, what)
    return FaceSet(tri.mean(axis=1), normals, areas)


def triangle_grid(vertices: Any, faces: Any, *, max_proximity: float,
                  cell: float | None = None, query: str = "ray",
                  what: str = "mesh") -> TriangleGrid:
    """Index a target mesh for rays no longer than ``max_proximity`` (m).

    Parameters
    ----------
    vertices : array, shape (n, 3), m, target body frame
    faces : int array, shape (m, 3)
    max_proximity : float
        Longest ray, m (:func:`ray_mesh` refuses nothing longer, it just finds no hit).
    cell : float, optional
        Grid cell edge, m (default: the mean edge length). Smaller cells mean fewer
        candidates per probe but more probes per ray.
    query : {"ray", "nearest"}
        ``ray``: probes along rays, cells list triangles within half a cell. ``nearest``:
        one probe at the query point, cells list every triangle within ``max_proximity``
        so that a point at most that deep finds its closest triangle (:func:`nearest_mesh`).
    """
    v, f = _check_mesh(vertices, faces, what)
    if not max_proximity > 0:
        raise ModelError(f"{what}: max_proximity: must be > 0 m; got {max_proximity!r}")
    tri = v[f]
    normals, _ = _normals_areas(tri, what)
    if cell is None:
        cell = float(np.mean(np.linalg.norm(tri[:, 1] - tri[:, 0], axis=1)))
    if not cell > 0:
        raise ModelError(f"{what}: cell: must be > 0 m; got {cell!r}")
    if query not in ("ray", "nearest"):
        raise ModelError(f"{what}: query: must be one of ray, nearest; got {query!r}")
    # a query point anywhere in a cell: its ball of radius max_proximity lies in the cell
    # box grown by max_proximity (nearest), its crossing within half a cell of a probe (ray)
    reach = (0.5 * cell if query == "ray" else max_proximity) * (1 + 1e-9)
    origin = tri.reshape(-1, 3).min(axis=0) - reach - cell
    top = tri.reshape(-1, 3).max(axis=0) + reach + cell
    shape = tuple(int(s) for s in np.ceil((top - origin) / cell).astype(int) + 1)
    lo = np.floor((tri.min(axis=1) - reach - origin) / cell).astype(int).clip(0)
    hi = np.floor((tri.max(axis=1) + reach - origin) / cell).astype(int)
    hi = np.minimum(hi, np.asarray(shape) - 1)
    span = (hi - lo).max(axis=0) + 1
    offsets = np.stack(np.meshgrid(*[np.arange(s) for s in span], indexing="ij"), -1)
    offsets = offsets.reshape(-1, 3)
    idx = lo[:, None, :] + offsets[None, :, :]  # (m, o, 3)
    keep = np.all(idx <= hi[:, None, :], axis=-1)
    tri_id = np.broadcast_to(np.arange(len(f))[:, None], keep.shape)[keep]
    flat = np.ravel_multi_index(tuple(idx[keep].T), shape)
    order = np.lexsort((tri_id, flat))
    flat, tri_id = flat[order], tri_id[order]
    cells, start, count = np.unique(flat, return_index=True, return_counts=True)
    k = int(count.max())
    table = np.full((len(cells) + 1, k), -1, dtype=np.int32)
    slot = np.arange(len(flat)) - np.repeat(start, count)
    table[np.repeat(np.arange(len(cells)) + 1, count), slot] = tri_id
    rows = np.zeros(int(np.prod(shape)), dtype=np.int32)
    rows[cells] = np.arange(len(cells)) + 1
    probes = np.linspace(0.0, max_proximity, int(np.ceil(max_proximity / cell)) + 1) \
        if query == "ray" else np.zeros(1)
    return TriangleGrid(tri, normals, origin, np.asarray(float(cell)),
                        np.asarray(shape, dtype=np.int32), rows, table, probes)


def _safe_div(a: Array, b: Array) -> Array:
    ok = jnp.abs(b) > 1e-300
    return jnp.where(ok, a / jnp.where(ok, b, 1.0), _FAR)


def _candidates(grid: TriangleGrid, x: Array) -> Array:
    """Candidate triangle ids (n, k) of query points ``x`` (n, 3) in the target frame."""
    # index arrays may arrive as float64 model parameters: exact integers, cast back
    ijk = jnp.floor((x - grid.origin) / grid.cell).astype(jnp.int32)
    shape = jnp.asarray(grid.shape).astype(jnp.int32)
    inside = jnp.all((ijk >= 0) & (ijk < shape), axis=-1)
    flat = (ijk[:, 0] * shape[1] + ijk[:, 1]) * shape[2] + ijk[:, 2]
    row = jnp.where(inside, jnp.asarray(grid.rows).astype(jnp.int32)[jnp.where(inside, flat, 0)], 0)
    return jnp.asarray(grid.table).astype(jnp.int32)[row]


def ray_mesh(grid: TriangleGrid, x: Array, u: Array, *, min_proximity: float = 0.0,
             max_proximity: float, side: str = "exit") -> tuple[Array, Array, Array, Array]:
    """First exit of the rays ``x + t u`` from a target mesh, ``min < t <= max``.

    ``side="entry"`` finds the first triangle facing the ray instead (e.g. the bone under a
    cartilage layer, for Smith 2018's variable thickness), ``"any"`` the first of either.

    Parameters
    ----------
    grid : TriangleGrid
        The target (:func:`triangle_grid`, built for at least this ``max_proximity``).
    x, u : arrays, shape (n, 3)
        Ray origins (m) and unit directions, in the target's frame.

    Returns
    -------
    t : array, shape (n,), m (0 where there is no hit)
    hit : bool array, shape (n,)
    normal : array, shape (n, 3), the hit triangle's outward normal (target frame)
    triangle : int array, shape (n,), the hit triangle's index (meaningless without a hit),
        e.g. to read a per-face property of the target such as its layer thickness
    """
    if side not in ("exit", "entry", "any"):
        raise ModelError(f"ray_mesh: side: must be one of exit, entry, any; got {side!r}")
    if not min_proximity >= 0:  # the probes cover t in [0, max_proximity] only
        raise ModelError(f"ray_mesh: min_proximity: must be >= 0 m against a mesh; got "
                         f"{min_proximity!r}")
    xs, us = jax.lax.stop_gradient(x), jax.lax.stop_gradient(u)
    hit, best = _first_exit(grid, xs, us, min_proximity, max_proximity, side)
    # the hit triangle is piecewise constant in the pose: recompute t on it alone, so that
    # derivatives cost one ray–triangle test per face, not one per candidate
    a, e1, e2, normal = _triangle_rows(grid, best)
    t = _moller_trumbore(x, u, a, e1, e2)[2]
    return jnp.where(hit, t, 0.0), hit, normal, best


def _triangle_rows(grid: TriangleGrid, ids: Array) -> tuple[Array, Array, Array, Array]:
    tri = jnp.asarray(grid.triangles)[ids]
    a = tri[..., 0, :]
    return a, tri[..., 1, :] - a, tri[..., 2, :] - a, jnp.asarray(grid.normals)[ids]


def _moller_trumbore(x: Array, u: Array, a: Array, e1: Array,
                     e2: Array) -> tuple[Array, Array, Array]:
    """Barycentric ``(b_u, b_v)`` and ray parameter ``t`` of ``x + t u`` on triangles."""
    pvec = jnp.cross(u, e2)
    inv = _safe_div(1.0, jnp.sum(e1 * pvec, axis=-1))
    s = x - a
    qvec = jnp.cross(s, e1)
    return (jnp.sum(s * pvec, axis=-1) * inv, jnp.sum(u * qvec, axis=-1) * inv,
            jnp.sum(e2 * qvec, axis=-1) * inv)


_RAY_BATCH = 512  # rays searched at once: bounds the candidate arrays' memory


def _first_exit(grid: TriangleGrid, x: Array, u: Array, min_proximity: float,
                max_proximity: float, side: str = "exit") -> tuple[Array, Array]:
    """Whether each ray hits, and the id of the triangle where it first leaves the target.

    Rays are searched in batches: a large mesh's candidate triangles for every ray at once
    would take gigabytes (a ray probes tens of cells of tens of triangles each).
    """
    def one(ray):
        hit, best = _first_exit_batch(grid, ray[None, 0], ray[None, 1], min_proximity,
                                      max_proximity, side)
        return hit[0], best[0]

    return jax.lax.map(one, jnp.stack([x, u], axis=1), batch_size=_RAY_BATCH)


def _first_exit_batch(grid: TriangleGrid, x: Array, u: Array, min_proximity: float,
                      max_proximity: float, side: str) -> tuple[Array, Array]:
    probes = x[:, None, :] + jnp.asarray(grid.offsets)[None, :, None] * u[:, None, :]
    n = probes.shape[0]
    cand = _candidates(grid, probes.reshape(-1, 3)).reshape(n, -1)  # (n, s*k)
    ids = jnp.maximum(cand, 0)
    a, e1, e2, nrm = _triangle_rows(grid, ids)
    uu = u[:, None, :]
    bu, bv, t = _moller_trumbore(x[:, None, :], uu, a, e1, e2)
    tol = 1e-12
    cos = jnp.sum(nrm * uu, axis=-1)
    facing = {"exit": cos > 0, "entry": cos < 0, "any": cos != 0}[side]
    valid = ((cand >= 0) & (bu >= -tol) & (bv >= -tol) & (bu + bv <= 1 + tol)
             & (t > min_proximity) & (t <= max_proximity) & facing)
    best = jnp.argmin(jnp.where(valid, t, _FAR), axis=1)
    return jnp.any(valid, axis=1), jnp.take_along_axis(ids, best[:, None], axis=1)[:, 0]


def ray_sphere(center: Array, radius: Array, x: Array, u: Array, *,
               min_proximity: float = 0.0, max_proximity: float = jnp.inf,
               ) -> tuple[Array, Array, Array]:
    """Where the rays ``x + t u`` leave a solid sphere (the far root), ``min < t <= max``.

    The first three returns of :func:`ray_mesh`; the normal is the sphere's outward normal there.
    """
    w = x - center
    b = jnp.sum(w * u, axis=-1)
    disc = b * b - (jnp.sum(w * w, axis=-1) - radius**2)
    root = jnp.sqrt(jnp.where(disc > 0, disc, 1.0))
    t = -b + root
    hit = (disc > 0) & (t > min_proximity) & (t <= max_proximity)
    normal = (w + t[:, None] * u) / radius
    return jnp.where(hit, t, 0.0), hit, normal


def ray_plane(point: Array, normal: Array, x: Array, u: Array, *, min_proximity: float = 0.0,
              max_proximity: float = jnp.inf) -> tuple[Array, Array, Array]:
    """Where the rays ``x + t u`` leave the half-space behind a plane (normal outward)."""
    cos = u @ normal
    t = _safe_div(-((x - point) @ normal), cos)
    hit = (cos > 0) & (t > min_proximity) & (t <= max_proximity)
    return jnp.where(hit, t, 0.0), hit, jnp.broadcast_to(normal, x.shape)


def nearest_depth(node: Node, params: dict[str, Array], x: Array) -> tuple[Array, Array]:
    """Closest-point depth into any signed-distance surface, and the outward direction.

    Returns
    -------
    depth : array, shape (n,), m; ``-sdf(x)``, positive inside the target
    direction : array, shape (n, 3); ``∇sdf`` at ``x`` (from ``x`` to its closest point
        on the surface when inside), target frame
    """
    sdf = lambda y: signed_distance(node, params, y[None])[0]  # noqa: E731
    value, grad = jax.vmap(jax.value_and_grad(sdf))(x)
    return -value, grad


def _closest_on_triangle(x: Array, a: Array, b: Array, c: Array) -> Array:
    """Closest points of triangles ``(a, b, c)`` to points ``x`` (all (..., 3)).

    Voronoi-region tests after Ericson, *Real-Time Collision Detection* (2005) §5.1.5, as in
    :func:`ligsim.contact.surfaces._closest_on_triangles`, in ``jax.numpy``.
    """
    dot = lambda p, q: jnp.sum(p * q, axis=-1)  # noqa: E731
    ab, ac, ap, bp, cp = b - a, c - a, x - a, x - b, x - c
    d1, d2, d3, d4, d5, d6 = dot(ab, ap), dot(ac, ap), dot(ab, bp), dot(ac, bp), dot(ab, cp), \
        dot(ac, cp)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    sd = lambda p, q: _safe_div(p, q)  # noqa: E731
    denom = va + vb + vc
    out = a + sd(vb, denom)[..., None] * ab + sd(vc, denom)[..., None] * ac
    cases = [
        ((va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0),
         b + sd(d4 - d3, (d4 - d3) + (d5 - d6))[..., None] * (c - b)),
        ((vb <= 0) & (d2 >= 0) & (d6 <= 0), a + sd(d2, d2 - d6)[..., None] * ac),
        ((vc <= 0) & (d1 >= 0) & (d3 <= 0), a + sd(d1, d1 - d3)[..., None] * ab),
        ((d6 >= 0) & (d5 <= d6), c), ((d3 >= 0) & (d4 <= d3), b), ((d1 <= 0) & (d2 <= 0), a),
    ]
    for cond, point in cases:  # later entries take precedence, as in Ericson's order
        out = jnp.where(cond[..., None], point, out)
    return out


def nearest_mesh(grid: TriangleGrid, x: Array) -> tuple[Array, Array, Array]:
    """Closest-point depth into a closed target mesh (Simbody's rule for inside).

    ``x`` (n, 3) in the target frame; ``grid`` from :func:`triangle_grid` with
    ``query="nearest"``. A point is inside when it lies behind the closest triangle's plane
    (its face normal), as Simbody's ``TriangleMesh::findNearestPoint`` decides.

    Returns
    -------
    depth : array, shape (n,), m; distance to the closest point, 0 outside or out of reach
    inside : bool array, shape (n,)
    direction : array, shape (n, 3); unit vector from ``x`` to its closest point (target
        frame), the direction that pushes an inside point out
    """
    xs = jax.lax.stop_gradient(x)
    cand = _candidates(grid, xs)
    ids = jnp.maximum(cand, 0)
    tri = jnp.asarray(grid.triangles)[ids]
    cp = _closest_on_triangle(xs[:, None, :], tri[..., 0, :], tri[..., 1, :], tri[..., 2, :])
    dist2 = jnp.where(cand >= 0, jnp.sum((xs[:, None, :] - cp) ** 2, axis=-1), _FAR)
    best = jnp.take_along_axis(ids, jnp.argmin(dist2, axis=1)[:, None], axis=1)[:, 0]
    found = jnp.any(cand >= 0, axis=1)
    tri = jnp.asarray(grid.triangles)[best]
    point = _closest_on_triangle(x, tri[:, 0], tri[:, 1], tri[:, 2])
    delta = point - x
    dist = jnp.sqrt(jnp.sum(delta * delta, axis=-1) + 1e-300)
    inside = found & (jnp.sum(delta * jnp.asarray(grid.normals)[best], axis=-1) > 0)
    return jnp.where(inside, dist, 0.0), inside, delta / dist[:, None]
