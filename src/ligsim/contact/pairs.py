r"""Contact energy of a pair of rigid bodies: closed-form spheres, or sampled pressure.

Two methods, both pure ``jax.numpy`` energies of the two body poses, so that forces,
tangent stiffness and parameter sensitivities come from autodiff:

``point`` — closed form, the seed's law (``F = k δ^τ`` per contact, k in N/m^τ).
    Body A carries spheres (centre ``c``, radius ``r``); body B any signed-distance
    surface. The overlap of sphere i is exactly :math:`\delta_i = r_i - \mathrm{sdf}_B(c_i)`
    whenever ``sdf_B`` is a Euclidean distance (plane, sphere, spherical dish = inverted
    sphere, cylinder, torus, and a union outside its parts), so sphere-on-plane and
    sphere-in-dish are exact. A sphere may be clipped by half-spaces of body A (an
    ``intersection`` of one sphere with planes): its contact counts only while its contact
    point :math:`c_i - r_i\nabla\mathrm{sdf}_B` lies in the clip region, with an optional
    smooth ``blend`` (m) — this builds J-curve condyles from a distal and a posterior arc.
    Energy :math:`\sum_i g_i\,k\,\delta_i^{\tau+1}/(\tau+1)`.
    With ``clip: cap`` the spheres and their clips are one solid, with one contact: the
    overlap is the depth of its deepest point, :math:`\delta = \max_i \delta_i^{cap}`, where
    a clipped sphere's :math:`\delta_i^{cap}` is its own overlap while its contact point is
    kept, else that of the deepest point of its clip circle: exact against planes and
    dishes, and no clip weight to fold. Where two spheres of different radii meet on a clip
    plane the solid has an edge, and the deepest point can jump between the edge and the
    other sphere (a kink in the energy), so the maximum may be smoothed over a ``blend``
    width of overlap (:func:`smooth_max`: exact where the overlaps differ by more, C2).

``pressure`` — sampled surface against an SDF (any shapes, meshes included).
    Area-weighted points :math:`x_i, w_i` fixed on body A; local pressure
    :math:`p = k_p d^\tau` with :math:`d_i = \max(-\mathrm{sdf}_B(x_i), 0)` and
    :math:`k_p` in Pa/m^τ; energy :math:`\sum_i w_i\,k_p\,d_i^{\tau+1}/(\tau+1)`, which
    tends to the continuous elastic-foundation integral as the spacing shrinks. For a sphere
    of radius R on a plane this integrates exactly (Archimedes' hat-box theorem) to
    :math:`F = 2\pi R\,k_p\,\delta^{\tau+1}/(\tau+1)` (:func:`sphere_plane_pressure_force`):
    a distributed law raises the apparent exponent by one, so its stiffness is not the
    seed's k_c.

The knee (seed 001, ADAMS ``F = k_c δ^τ``) should use ``point``: condyles as (clipped)
spheres on insert dishes, the patellar dome as a sphere on the trochlea; ``pressure`` is the
route for STL meshes and for surfaces that are not spheres (e.g. a cylindrical cam).
"""

from __future__ import annotations

import math
from typing import Any

import jax
import jax.numpy as jnp

from ligsim.contact.law import impact_energy, impact_force
from ligsim.contact.surfaces import Node, signed_distance

__all__ = [
    "cap_overlaps",
    "point_energy",
    "point_overlaps",
    "pressure_energy",
    "relative_points",
    "smooth_max",
    "sphere_plane_pressure_force",
]

Array = Any


def relative_points(points_a: Array, pose_a: tuple[Array, Array],
                    pose_b: tuple[Array, Array]) -> Array:
    """Points fixed in body A, expressed in body B's frame, shape (n, 3), m.

    ``pose = (R (3, 3), p (3,))`` of each body in ground.
    """
    (ra, pa), (rb, pb) = pose_a, pose_b
    ground = points_a @ ra.T + pa
    return (ground - pb) @ rb


def _gate(distance: Array, mask: Array, blend: float) -> Array:
    """1 inside a clip half-space (distance ≤ 0), 0 outside; smoothstep across ``blend``."""
    if blend > 0:
        u = jnp.clip(0.5 - distance / blend, 0.0, 1.0)
        inside = u * u * (3.0 - 2.0 * u)
    else:
        inside = jnp.where(distance <= 0, 1.0, 0.0)
    return jnp.prod(jnp.where(mask > 0.5, inside, 1.0), axis=-1)


def point_overlaps(
    spheres: dict[str, Array], node_b: Node, params: dict[str, Array],
    pose_a: tuple[Array, Array], pose_b: tuple[Array, Array], *, blend: float = 0.0,
    cap: bool = False,
) -> tuple[Array, Array]:
    """Overlap (m) and clip weight (-) of each sphere of body A against surface B.

    Parameters
    ----------
    spheres : dict
        ``centers`` (m, 3) and ``radii`` (m,) in A's frame, m; ``gate_point``,
        ``gate_normal`` (m, g, 3) and ``gate_mask`` (m, g; 1 = used, 0 = padding) of
        the clip half-spaces (outward normals: the kept region is ``(x - point)·normal ≤ 0``).
        Optional ``clip_axis`` (3,): a unit direction fixed in B's frame, from B's surface
        toward A, along which each sphere's contact point is read for its clip, in place of
        B's local normal at the sphere. In a nearly conforming pair (a condyle in a
        congruent dish) the local normal turns by the bodies' displacement over the small
        difference of radii, so the contact point slides many times faster than the bodies
        and a clip read there is crossed within micrometres, where the clipped energy is not
        convex; read along a fixed axis, the clip follows only the bodies' orientation.
    node_b, params
        B's surface (:func:`ligsim.contact.surfaces.compile_surface`) and its parameters.
    pose_a, pose_b : tuple
        ``(R, p)`` of each body in ground.
    blend : float
        Width (m) of the smooth clip transition; 0 switches sharply. With ``cap``, the
        width of the smooth maximum over the spheres' overlaps (:func:`smooth_max`).
    cap : bool
        The spheres are one solid with one contact (:func:`cap_overlaps`): the result
        has shape (1,), its deepest overlap, with weight 1.

    Returns
    -------
    overlap : array, shape (m,)
        Positive while in contact.
    weight : array, shape (m,)
    """
    if cap:
        overlaps = cap_overlaps(spheres, node_b, params, pose_a, pose_b)[0]
        return smooth_max(overlaps, blend)[None], jnp.ones(1)
    sdf = lambda x: signed_distance(node_b, params, x)  # noqa: E731
    centers = relative_points(spheres["centers"], pose_a, pose_b)
    overlap = spheres["radii"] - sdf(centers)
    if spheres["gate_mask"].shape[-1] == 0:
        return overlap, jnp.ones_like(overlap)
    axis = spheres.get("clip_axis")
    normal_b = (jax.vmap(jax.grad(sdf))(centers) if axis is None
                else jnp.broadcast_to(axis, centers.shape))
    contact_b = centers - spheres["radii"][:, None] * normal_b
    (ra, pa), (rb, pb) = pose_a, pose_b
    contact_a = (contact_b @ rb.T + pb - pa) @ ra
    dist = jnp.einsum("mgk,mgk->mg", contact_a[:, None, :] - spheres["gate_point"],
                      spheres["gate_normal"])
    return overlap, _gate(dist, spheres["gate_mask"], blend)


#: Regularises the direction of the deepest point on a clip circle where B's normal is
#: perpendicular to the circle's plane (every point of the circle is then as deep).
_UNIT_EPS = 1e-9


def smooth_max(values: Array, width: float) -> Array:
    """The maximum of ``values`` (shape (m,)), smoothed where two are within ``width``.

    Pairwise ``max(a, b) + (w - |a - b|)³ / (6 w²)`` while ``|a - b| < w``: equal to the
    maximum where the two differ by ``w`` or more, twice continuously differentiable, and at
    most ``w / 6`` above it (where they are equal). ``width`` 0 gives the plain maximum.
    Written as ``(a + b)/2 + w/6 + d²/(2w) - |d|³/(6w²)`` in the band (``d = a - b``), whose
    autodiff gradient is the symmetric (1/2, 1/2) where ``a == b`` (``max`` and ``|d|`` would
    pick a side there).
    """
    if width <= 0 or values.shape[0] == 1:
        return jnp.max(values)
    out = values[0]
    for v in values[1:]:
        d = out - v
        gap = jnp.abs(d)
        band = width / 6.0 + d * d / (2.0 * width) - gap**3 / (6.0 * width**2)
        out = 0.5 * (out + v) + jnp.where(gap < width, band, 0.5 * gap)
    return out


def cap_overlaps(
    spheres: dict[str, Array], node_b: Node, params: dict[str, Array],
    pose_a: tuple[Array, Array], pose_b: tuple[Array, Array],
) -> tuple[Array, Array]:
    r"""Overlap (m) of each clipped sphere's deepest point, and that point in B's frame (m).

    A sphere clipped by one plane is the solid ball ∩ half-space, whose deepest point in B
    is either the sphere's own contact point :math:`c - r\nabla\mathrm{sdf}_B(c)`, when the
    clip keeps it, or the deepest point of the clip circle (centre ``o``, radius ``ρ``):
    :math:`o + ρ\,w`, with ``w`` B's inward normal at ``o`` projected on the circle's plane.
    Exact where B's depth ``-sdf_B`` is a convex function of the distance to a point or a
    plane (a plane or a dish, the inverted sphere of an insert), whose maximum over the
    solid lies on the sphere or on the circle; against a convex B a contact on the flat
    clip face is not seen. The two meet continuously where the contact point crosses the
    circle. A sphere whose clip keeps none of it gets overlap ``-r`` (no contact).

    Parameters
    ----------
    spheres, node_b, params, pose_a, pose_b
        As :func:`point_overlaps`; at most one clip plane per sphere.

    Returns
    -------
    overlap : array, shape (m,)
    deepest : array, shape (m, 3)
    """
    sdf = lambda x: signed_distance(node_b, params, x)  # noqa: E731
    grad = jax.vmap(jax.grad(sdf))
    radii = spheres["radii"]
    centers = relative_points(spheres["centers"], pose_a, pose_b)
    overlap = radii - sdf(centers)
    deepest = centers - radii[:, None] * grad(centers)
    if spheres["gate_mask"].shape[-1] == 0:
        return overlap, deepest
    (ra, _), (rb, _) = pose_a, pose_b
    used = spheres["gate_mask"][:, 0] > 0.5
    point = relative_points(spheres["gate_point"][:, 0], pose_a, pose_b)
    normal = spheres["gate_normal"][:, 0] @ ra.T @ rb
    offset = jnp.sum((centers - point) * normal, axis=-1)       # centre above its plane
    circle = centers - offset[:, None] * normal
    rho = jnp.sqrt(jnp.maximum(radii**2 - offset**2, 0.0))
    inward = -grad(circle)
    inward = inward - jnp.sum(inward * normal, axis=-1, keepdims=True) * normal
    w = inward / jnp.sqrt(jnp.sum(inward**2, axis=-1, keepdims=True) + _UNIT_EPS**2)
    rim = circle + rho[:, None] * w
    kept = jnp.sum((deepest - point) * normal, axis=-1) <= 0.0
    own = kept | ~used
    overlap = jnp.where(own, overlap, -sdf(rim))
    overlap = jnp.where(used & (offset >= radii), -radii, overlap)
    return overlap, jnp.where(own[:, None], deepest, rim)


def point_energy(
    spheres: dict[str, Array], node_b: Node, params: dict[str, Array],
    pose_a: tuple[Array, Array], pose_b: tuple[Array, Array], *, stiffness: Array,
    exponent: float, blend: float = 0.0, cap: bool = False,
) -> Array:
    """Closed-form contact energy (J) of A's spheres on surface B, ``Σ g k δ^(τ+1)/(τ+1)``.

    ``stiffness`` k in N/m^τ; other arguments as :func:`point_overlaps`.
    """
    overlap, weight = point_overlaps(spheres, node_b, params, pose_a, pose_b,
                                     blend=blend, cap=cap)
    return jnp.sum(weight * impact_energy(overlap, stiffness, exponent))


def point_force_magnitude(
    spheres: dict[str, Array], node_b: Node, params: dict[str, Array],
    pose_a: tuple[Array, Array], pose_b: tuple[Array, Array], *, stiffness: Array,
    exponent: float, blend: float = 0.0, cap: bool = False,
) -> Array:
    """Sum over A's spheres of the normal force magnitudes ``g k δ^τ`` (N)."""
    overlap, weight = point_overlaps(spheres, node_b, params, pose_a, pose_b,
                                     blend=blend, cap=cap)
    return jnp.sum(weight * impact_force(overlap, stiffness, exponent))


def pressure_energy(
    points: Array, weights: Array, node_b: Node, params: dict[str, Array],
    pose_a: tuple[Array, Array], pose_b: tuple[Array, Array], *, stiffness: Array,
    exponent: float,
) -> Array:
    """Sampled elastic-foundation energy (J), ``Σ w k_p d^(τ+1)/(τ+1)``.

    Parameters
    ----------
    points : array, shape (n, 3)
        Samples fixed in body A's frame, m.
    weights : array, shape (n,)
        Their areas, m².
    node_b, params
        B's surface and parameters.
    pose_a, pose_b : tuple
        ``(R, p)`` of each body in ground.
    stiffness : array
        k_p, Pa/m^τ (N/m^(2+τ)).
    exponent : float
        τ.
    """
    depth = -signed_distance(node_b, params, relative_points(points, pose_a, pose_b))
    return jnp.sum(weights * impact_energy(depth, stiffness, exponent))


def pressure_force_magnitude(
    points: Array, weights: Array, node_b: Node, params: dict[str, Array],
    pose_a: tuple[Array, Array], pose_b: tuple[Array, Array], *, stiffness: Array,
    exponent: float,
) -> Array:
    """Sum of the local normal forces ``Σ w k_p d^τ`` (N); arguments as :func:`pressure_energy`."""
    depth = -signed_distance(node_b, params, relative_points(points, pose_a, pose_b))
    return jnp.sum(weights * impact_force(depth, stiffness, exponent))


def sphere_plane_pressure_force(overlap: float, radius: float, stiffness: float,
                                exponent: float) -> float:
    """Closed-form normal force (N) of the pressure method for a sphere on a plane.

    A sphere's zone between two parallel planes has area ``2πR·height`` (Archimedes), so
    ``∫ k_p d^τ dA = 2πR k_p δ^(τ+1)/(τ+1)`` for overlap δ ≤ 2R, radius R (m), k_p in Pa/m^τ.
    """
    if overlap <= 0:
        return 0.0
    return 2.0 * math.pi * radius * stiffness * overlap ** (exponent + 1.0) / (exponent + 1.0)
