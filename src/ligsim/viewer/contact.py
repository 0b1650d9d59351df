"""What the viewer draws of a model's contacts: where each pair touches, and how hard.

For every contact pair and frame, markers in ground (m) with a value each:

- ``point`` pairs: one marker per sphere of body A, at the foot of its centre on surface B
  (``c − sdf_B(c) ∇sdf_B(c)``), valued by its normal force ``g k δ^τ`` (N); the markers of a pair
  sum to the pair's normal force (:func:`ligsim.contact.contact_forces`). A ``clip: cap``
  pair (one solid, one contact) puts each sphere's marker at the deepest point of its cap
  and its whole force on the deepest one.
- ``pressure`` pairs: one marker per sample of body A, valued by its local pressure
  ``k_p d^τ`` (Pa), the sampled pressure map of the pair.
- ``elastic_foundation`` pairs: one marker per face of A's layer mesh, at its centroid,
  valued by the face's elastic-foundation pressure (Pa).

Markers out of contact carry 0, so a reader sees the whole contact patch and where it is
loaded. The values come from the same contact functions as the solver's energy.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np
from numpy.typing import NDArray

from ligsim.contact.compile import clip_options, point_spheres
from ligsim.contact.ef_pairs import ef_pair_outputs
from ligsim.contact.law import impact_force
from ligsim.contact.pairs import cap_overlaps, point_overlaps, relative_points
from ligsim.contact.surfaces import signed_distance
from ligsim.model.kinematics import body_poses
from ligsim.model.model import Model

__all__ = ["ContactLayer", "contact_layers"]

#: Unit of each method's marker values.
UNITS = {"point": "N", "pressure": "Pa", "elastic_foundation": "Pa"}


@dataclass(frozen=True)
class ContactLayer:
    """One contact pair's markers over the frames.

    Attributes
    ----------
    name, method : str
        The pair's name and contact method (``point``, ``pressure``, ``elastic_foundation``).
    points : ndarray, shape (n_frames, n_markers, 3)
        Marker positions in ground, m.
    values : ndarray, shape (n_frames, n_markers)
        Normal force per contact point (N, ``point``) or local pressure (Pa, ``pressure``
        and ``elastic_foundation``).
    unit : str
        ``"N"`` or ``"Pa"``.
    """

    name: str
    method: str
    points: NDArray[np.float64]
    values: NDArray[np.float64]
    unit: str


def _point_markers(entry, i, params, body_r, body_p):
    name, ia, ib, _method, tau, clip, node_b = entry
    spheres = point_spheres(params, name)
    pose_a, pose_b = (body_r[ia], body_p[ia]), (body_r[ib], body_p[ib])
    k = params["contact_stiffness"][i]
    overlap, weight = point_overlaps(spheres, node_b, params, pose_a, pose_b,
                                     **clip_options(clip))
    if clip_options(clip)["cap"]:   # the pair's one (smoothed) overlap, at the deepest cap
        each, deepest = cap_overlaps(spheres, node_b, params, pose_a, pose_b)
        deepest_one = jnp.arange(each.shape[0]) == jnp.argmax(each)
        force = jnp.where(deepest_one, impact_force(overlap[0], k, tau), 0.0)
        return deepest @ body_r[ib].T + body_p[ib], force
    centers = relative_points(spheres["centers"], pose_a, pose_b)
    sdf = lambda x: signed_distance(node_b, params, x)  # noqa: E731
    # The foot of each centre on surface B: where the pair touches, drawn on B.
    touch_b = centers - jax.vmap(sdf)(centers)[:, None] * jax.vmap(jax.grad(sdf))(centers)
    force = weight * impact_force(overlap, k, tau)
    return touch_b @ body_r[ib].T + body_p[ib], force


def _pressure_markers(entry, i, params, body_r, body_p):
    name, ia, ib, _method, tau, _clip, node_b = entry
    pre = f"contact.{name}.a."
    pose_a, pose_b = (body_r[ia], body_p[ia]), (body_r[ib], body_p[ib])
    local = params[pre + "points"]
    depth = -signed_distance(node_b, params, relative_points(local, pose_a, pose_b))
    pressure = impact_force(depth, params["contact_stiffness"][i], tau)
    return local @ body_r[ia].T + body_p[ia], pressure


def _ef_markers(entry, i, params, body_r, body_p):
    name, ia, ib = entry[:3]
    out = ef_pair_outputs(entry, params, (body_r[ia], body_p[ia]), (body_r[ib], body_p[ib]))
    centroids = params[f"contact.{name}.ef.a.centroids"]
    return centroids @ body_r[ia].T + body_p[ia], out["pressure"]


_MARKERS = {"point": _point_markers, "pressure": _pressure_markers,
            "elastic_foundation": _ef_markers}


@partial(jax.jit, static_argnums=0)
def _markers(structure, params, q):
    def one(qi):
        body_r, body_p = body_poses(structure, params, qi)
        out = []
        for i, entry in enumerate(structure.contacts):
            out.append(_MARKERS[entry[3]](entry, i, params, body_r, body_p))
        return out

    return jax.vmap(one)(q)


def contact_layers(model: Model, q: NDArray[np.float64]) -> list[ContactLayer]:
    """Every contact pair's markers at poses ``q`` (n_frames, n_coords) rad/m.

    Examples
    --------
    >>> import ligsim
    >>> contact_layers(ligsim.load_model("hinge-demo"), np.zeros((1, 1)))
    []
    """
    contacts = model.structure.contacts
    if not contacts:
        return []
    params = {k: jnp.asarray(v) for k, v in model.params.items()}
    made = _markers(model.structure, params, jnp.asarray(np.atleast_2d(q), float))
    return [ContactLayer(entry[0], entry[3], np.asarray(pts), np.asarray(val), UNITS[entry[3]])
            for entry, (pts, val) in zip(contacts, made, strict=True)]
