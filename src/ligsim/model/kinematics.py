"""Forward kinematics of the joint tree and the geometry of line elements.

Pure ``jax.numpy`` functions of ``(structure, params, q)`` for one pose; batch them with
``jax.vmap``. ``q`` holds every coordinate of the model (rad, m), in model order.
"""

from __future__ import annotations

from typing import Any

import jax
import jax.numpy as jnp

from ligsim.geometry.rotations import axis_angle_matrix
from ligsim.model.model import Structure

__all__ = [
    "body_poses",
    "element_directions",
    "element_lengths",
    "landmark_positions",
    "measures",
    "moment_arms",
    "path_points",
    "slack_lengths",
]

Array = Any
Params = dict[str, Array]


def body_poses(structure: Structure, params: Params, q: Array) -> tuple[Array, Array]:
    """Orientation and origin of every body in ground.

    Each joint places its child by ``parent body → parent frame → translations (along the
    parent frame's axes) → rotations (body-fixed, in listed order) → inverse child frame``.

    Returns
    -------
    R : array, shape (n_bodies, 3, 3)
    p : array, shape (n_bodies, 3), m
    """
    n = len(structure.body_names)
    rot = [jnp.eye(3)] * n
    org = [jnp.zeros(3)] * n
    for j, coords in enumerate(structure.joint_coordinates):
        parent, child = structure.joint_parent[j], structure.joint_child[j]
        r = rot[parent] @ params["joint_parent_R"][j]
        p = org[parent] + rot[parent] @ params["joint_parent_p"][j]
        axes = params["coordinate_axis"]
        shift = sum(
            (q[c] * axes[c] for c in coords if structure.coordinate_types[c] == "translation"),
            jnp.zeros(3),
        )
        p = p + r @ shift
        for c in coords:
            if structure.coordinate_types[c] == "rotation":
                r = r @ axis_angle_matrix(axes[c], q[c])
        child_r = params["joint_child_R"][j]
        rot[child] = r @ child_r.T
        org[child] = p - rot[child] @ params["joint_child_p"][j]
    return jnp.stack(rot), jnp.stack(org)


def _to_ground(poses: tuple[Array, Array], bodies: tuple[int, ...], local: Array) -> Array:
    rot, org = poses
    idx = jnp.asarray(bodies, dtype=int)
    return jnp.einsum("nij,nj->ni", rot[idx], local) + org[idx]


def path_points(structure: Structure, params: Params, q: Array) -> Array:
    """Every path point of every element in ground, shape (n_points, 3), m."""
    if not structure.point_bodies:
        return jnp.zeros((0, 3))
    poses = body_poses(structure, params, q)
    return _to_ground(poses, structure.point_bodies, params["point_position"])


def landmark_positions(structure: Structure, params: Params, q: Array) -> Array:
    """Every landmark in ground, shape (n_landmarks, 3), m."""
    if not structure.landmark_bodies:
        return jnp.zeros((0, 3))
    poses = body_poses(structure, params, q)
    return _to_ground(poses, structure.landmark_bodies, params["landmark_position"])


def _segments(structure: Structure) -> tuple[Array, Array, Array]:
    """Start and end point indices of every path segment, and the element each belongs to."""
    starts, ends, owner = [], [], []
    bounds = structure.element_point_start
    for e in range(len(structure.element_names)):
        for k in range(bounds[e], bounds[e + 1] - 1):
            starts.append(k)
            ends.append(k + 1)
            owner.append(e)
    return jnp.asarray(starts, int), jnp.asarray(ends, int), jnp.asarray(owner, int)


def element_lengths(structure: Structure, params: Params, q: Array) -> Array:
    """Path length of every line element (sum over its segments), shape (n_elements,), m."""
    n = len(structure.element_names)
    if n == 0:
        return jnp.zeros(0)
    pts = path_points(structure, params, q)
    a, b, owner = _segments(structure)
    seg = jnp.linalg.norm(pts[b] - pts[a], axis=-1)
    return jax.ops.segment_sum(seg, owner, num_segments=n)


def element_directions(structure: Structure, params: Params, q: Array) -> Array:
    """Unit direction of each element's first segment, origin → next point, (n_elements, 3)."""
    pts = path_points(structure, params, q)
    first = jnp.asarray(structure.element_point_start[:-1], int)
    d = pts[first + 1] - pts[first]
    return d / jnp.linalg.norm(d, axis=-1, keepdims=True)


def moment_arms(structure: Structure, params: Params, q: Array) -> Array:
    """Moment arms ``-dL/dq`` of every element about every coordinate, (n_elements, n_coords).

    In m for rotations (N·m per N of tension) and dimensionless for translations; the sign
    is OpenSim's: a positive moment arm means tension drives the coordinate positive.
    """
    return -jax.jacfwd(lambda x: element_lengths(structure, params, x))(q)


def slack_lengths(structure: Structure, params: Params) -> Array:
    """Slack length of every element, (n_elements,), m.

    Elements with a reference strain get ``L0 = L(reference pose) / (1 + reference strain)``,
    so geometry edits and scaling carry the reference strain, not a stale length.
    """
    n = len(structure.element_names)
    if n == 0:
        return jnp.zeros(0)
    uses = jnp.asarray(structure.element_uses_reference)
    poses = params["element_reference_pose"]
    lengths_at_reference = jax.vmap(lambda x: element_lengths(structure, params, x))(poses)
    reference = jnp.diagonal(lengths_at_reference)
    from_strain = reference / (1.0 + params["element_reference_strain"])
    return jnp.where(uses, from_strain, params["element_slack"])


def measures(structure: Structure, params: Params, q: Array) -> Array:
    """Every measure channel of the model at ``q``, (n_channels,), rad or m."""
    from ligsim.model.measures import measure_values

    rot, org = body_poses(structure, params, q)
    marks = (_to_ground((rot, org), structure.landmark_bodies, params["landmark_position"])
             if structure.landmark_bodies else jnp.zeros((0, 3)))
    return measure_values(structure, params, rot, org, marks)
