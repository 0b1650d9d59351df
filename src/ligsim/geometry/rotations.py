"""Rotation matrices, Cardan sequences and the Grood–Suntay joint coordinate system.

Rotations are active and act on column vectors: ``p_parent = R @ p_child``. A Cardan
sequence such as ``"zyx"`` is body-fixed (intrinsic): ``R = Rz(a) @ Ry(b) @ Rx(c)``.
All functions are ``jax.numpy`` and broadcast over leading batch axes.
"""

from __future__ import annotations

from typing import Any

import jax.numpy as jnp

__all__ = ["axis_angle_matrix", "cardan_angles", "cardan_matrix", "grood_suntay"]

Array = Any
_AXIS = {"x": 0, "y": 1, "z": 2}


def axis_angle_matrix(axis: Array, angle: Array) -> Array:
    """Rotation by ``angle`` (rad) about the unit ``axis``, by Rodrigues' formula.

    Parameters
    ----------
    axis : array, shape (..., 3)
        Unit rotation axis.
    angle : array, shape (...)
        Angle in rad, right-handed about ``axis``.

    Returns
    -------
    array, shape (..., 3, 3)
    """
    axis = jnp.asarray(axis)
    angle = jnp.asarray(angle)[..., None, None]
    x, y, z = axis[..., 0], axis[..., 1], axis[..., 2]
    zero = jnp.zeros_like(x)
    skew = jnp.stack(
        [jnp.stack([zero, -z, y], -1), jnp.stack([z, zero, -x], -1), jnp.stack([-y, x, zero], -1)],
        -2,
    )
    outer = axis[..., :, None] * axis[..., None, :]
    eye = jnp.eye(3)
    return jnp.cos(angle) * eye + jnp.sin(angle) * skew + (1.0 - jnp.cos(angle)) * outer


def cardan_matrix(angles: Array, sequence: str = "xyz") -> Array:
    """Body-fixed Cardan rotation ``R = R_a1(angles[0]) @ R_a2(angles[1]) @ R_a3(angles[2])``.

    Parameters
    ----------
    angles : array, shape (..., 3)
        Rad, in the order of ``sequence``.
    sequence : str
        Three distinct axis letters, e.g. ``"xyz"`` or ``"zyx"``.
    """
    angles = jnp.asarray(angles)
    out = jnp.broadcast_to(jnp.eye(3), (*angles.shape[:-1], 3, 3))
    for i, letter in enumerate(sequence):
        out = out @ axis_angle_matrix(jnp.eye(3)[_AXIS[letter]], angles[..., i])
    return out


def cardan_angles(matrix: Array, sequence: str = "xyz") -> Array:
    """Invert :func:`cardan_matrix` for a sequence of three distinct axes.

    Returns angles (rad), shape (..., 3); the middle angle lies in [-pi/2, pi/2].
    """
    i, j, k = (_AXIS[c] for c in sequence)
    # Sign of the permutation (i, j, k): +1 for cyclic xyz, yzx, zxy.
    sign = 1.0 if (j - i) % 3 == 1 else -1.0
    m = jnp.asarray(matrix)
    # atan2 keeps full precision near +-90 deg, where arcsin loses it.
    middle = jnp.arctan2(sign * m[..., i, k], jnp.hypot(m[..., i, i], m[..., i, j]))
    first = jnp.arctan2(-sign * m[..., j, k], m[..., k, k])
    last = jnp.arctan2(-sign * m[..., i, j], m[..., i, i])
    return jnp.stack([first, middle, last], -1)


def grood_suntay(
    femur_rotation: Array,
    femur_origin: Array,
    tibia_rotation: Array,
    tibia_origin: Array,
    *,
    right: bool = True,
) -> dict[str, Array]:
    """Grood & Suntay (1983) knee joint coordinate system.

    ``e1`` is the femoral medio-lateral axis (femur z), ``e3`` the tibial long axis
    (tibia y), ``e2 = e3 × e1 / |e3 × e1|`` the floating axis. Frames are OpenSim/ISB
    (x anterior, y superior, z lateral for a right knee; a left knee is mirrored by
    ``right=False``). Signs follow seed 001: flexion, valgus and external rotation positive;
    medial, anterior and proximal (superior) translation of the tibia positive.

    Parameters
    ----------
    femur_rotation, tibia_rotation : array, shape (..., 3, 3)
        Body orientations in ground.
    femur_origin, tibia_origin : array, shape (..., 3)
        Origins of the femoral and tibial joint frames in ground (m).
    right : bool
        Whether the knee is a right knee.

    Returns
    -------
    dict
        ``flexion, valgus, external`` (rad) and ``medial, anterior, superior`` (m).
    """
    lateral_sign = 1.0 if right else -1.0  # a left knee's z axis points medially
    e1 = femur_rotation[..., :, 2]
    e3 = tibia_rotation[..., :, 1]
    e2 = jnp.cross(e3, e1)
    e2 = e2 / jnp.linalg.norm(e2, axis=-1, keepdims=True)  # anterior on both sides

    def angle_about(axis, a, b):
        """Signed angle (rad) that turns ``a`` onto ``b`` about ``axis``."""
        return jnp.arctan2(jnp.sum(jnp.cross(a, b) * axis, -1), jnp.sum(a * b, -1))

    # Flexion turns the tibia negatively about the femoral z axis (OpenSim's knee_angle).
    flexion = -angle_about(e1, femur_rotation[..., :, 0], e2)
    # The tibial long axis tilting towards +z at its top is varus on a right knee.
    valgus = -lateral_sign * jnp.arcsin(jnp.clip(jnp.sum(e1 * e3, -1), -1.0, 1.0))
    # A positive turn about the tibial y axis is internal rotation on a right knee.
    external = -lateral_sign * angle_about(e3, e2, tibia_rotation[..., :, 0])
    d = tibia_origin - femur_origin
    return {
        "flexion": flexion,
        "valgus": valgus,
        "external": external,
        "medial": -lateral_sign * jnp.sum(d * e1, -1),
        "anterior": jnp.sum(d * e2, -1),
        "superior": jnp.sum(d * e3, -1),
    }
