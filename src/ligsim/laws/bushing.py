"""Six-degree-of-freedom linear bushing between two frames."""

from __future__ import annotations

from typing import Any

import jax.numpy as jnp

__all__ = ["linear_bushing"]

Array = Any


def linear_bushing(
    translation: Array, rotation: Array, translational_stiffness: Array, rotational_stiffness: Array
) -> Array:
    r"""Elastic energy (J) of a diagonal linear bushing.

    .. math:: E = \tfrac12 \sum_i k^t_i d_i^2 + \tfrac12 \sum_i k^r_i \theta_i^2

    Parameters
    ----------
    translation : array, shape (..., 3)
        Origin of frame B relative to frame A, in A (m).
    rotation : array, shape (..., 3)
        Body-fixed X-Y-Z Cardan angles of B relative to A (rad), as OpenSim's BushingForce.
    translational_stiffness : array, shape (3,)
        N/m along A's axes.
    rotational_stiffness : array, shape (3,)
        N·m/rad about the Cardan axes.
    """
    return 0.5 * jnp.sum(translational_stiffness * translation**2, axis=-1) + 0.5 * jnp.sum(
        rotational_stiffness * rotation**2, axis=-1
    )
