"""Wrapped line elements: the length a path's wraps add to its straight segments.

A path wrap lets each segment of the element's path in its ``range`` wrap over one surface
(:mod:`ligsim.geometry.wrapping`). As OpenSim's ``GeometryPath``: the first segment whose
straight line crosses the surface wraps; failing that, the one-sided ("wrapped") segment
with the smallest length change. The element's length is its straight length plus
:func:`wrap_corrections`; moment arms and the tangent stiffness add the correction's
derivatives (autodiff). Each wrap acts on the segments between the element's own path
points: two wraps on the same segment (OpenSim then iterates up to 8 passes over inserted
tangent points) are not modelled.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from ligsim.geometry.wrapping import wrap_segment
from ligsim.model.model import Model, Structure

__all__ = ["with_ellipsoid_discretization", "wrap_corrections", "wrap_corrections_and_jacobian"]

Array = Any
Params = Mapping[str, Array]


@lru_cache(maxsize=64)
def _candidates(structure: Structure) -> tuple:
    """Per surface option group: (options, starts, ends, surfaces, entry) index arrays."""
    groups: dict[tuple, list] = {}
    for entry, (_el, surface, first, last) in enumerate(structure.element_wraps):
        kind, _body, quadrant, discretization = structure.wraps[surface]
        key = (kind, quadrant, discretization)
        for k in range(first, last):
            groups.setdefault(key, []).append((k, k + 1, surface, entry))
    return tuple((key, *(np.asarray(col, int) for col in zip(*rows, strict=True)))
                 for key, rows in groups.items())


def _segment_changes(structure: Structure, params: Params, q: Array):
    """Status and length change of every candidate segment, grouped by entry."""
    from ligsim.model.kinematics import body_poses, path_points

    rot, org = body_poses(structure, params, q)
    pts = path_points(structure, params, q)
    bodies = np.asarray([w[1] for w in structure.wraps], int)
    wrap_rot = jnp.einsum("wij,wjk->wik", rot[bodies], params["wrap_R"])
    wrap_org = org[bodies] + jnp.einsum("wij,wj->wi", rot[bodies], params["wrap_p"])
    out = []
    for (kind, quadrant, discretization), a, b, surf, entry in _candidates(structure):
        def local(idx, surf=surf):
            return jnp.einsum("nij,ni->nj", wrap_rot[surf], pts[idx] - wrap_org[surf])

        p1, p2 = local(a), local(b)
        status, length = jax.vmap(
            lambda x, y, d, kind=kind, quadrant=quadrant, disc=discretization: wrap_segment(
                kind, x, y, d, quadrant=quadrant, discretization=disc)
        )(p1, p2, params["wrap_dims"][surf])
        straight = jnp.sqrt(jnp.sum((p2 - p1) ** 2, axis=1))
        out.append((entry, status, length - straight))
    return out


def wrap_corrections(structure: Structure, params: Params, q: Array) -> Array:
    """Length every element's wraps add to its straight path, (n_elements,) m."""
    n = len(structure.element_names)
    if not structure.element_wraps:
        return jnp.zeros(n)
    per_entry: dict[int, list] = {}
    for entry, status, change in _segment_changes(structure, params, q):
        for i, e in enumerate(entry):
            per_entry.setdefault(int(e), []).append((status[i], change[i]))
    total = jnp.zeros(n)
    for e, rows in sorted(per_entry.items()):
        chosen: Array
        best: Array
        chosen, found = 0.0, False
        best = jnp.inf
        for status, change in rows:  # the first crossing segment, else the smallest change
            take = (status == 2.0) & ~jnp.asarray(found)
            chosen = jnp.where(take, change, chosen)
            found = found | (status == 2.0)
        for status, change in rows:
            better = (status == 1.0) & (change < best)
            best = jnp.where(better, change, best)
        chosen = jnp.where(found, chosen, jnp.where(jnp.isfinite(best), best, 0.0))
        element = structure.element_wraps[e][0]
        total = total.at[element].add(chosen)
    return total


def wrap_corrections_and_jacobian(structure: Structure, params: Params,
                                  q: Array) -> tuple[Array, Array]:
    """:func:`wrap_corrections` and its Jacobian in ``q``, (n_elements, n_coords)."""
    def f(x):
        return wrap_corrections(structure, params, x)

    return f(q), jax.jacfwd(f)(q)


def with_ellipsoid_discretization(model: Model, discretization: str) -> Model:
    """``model`` with every ellipsoid wrap surface in ``discretization``.

    ``"opensim"`` (OpenSim's polyline and stopped iterations: its lengths to 1e-6, what
    ``ligsim model import`` gives) or ``"smooth"`` (exact tangent points and arc: smooth
    and reverse-differentiable). Mesh arrays are reused; no file is read.
    """
    doc = model.to_dict()
    for surface in (doc.get("wraps") or {}).values():
        if surface.get("type") == "ellipsoid":
            surface["discretization"] = discretization
    return Model.from_spec(doc, meshes=model.meshes, source=model.source)
