"""Stiffness laws of a single free coordinate about its neutral value (FDK stiffness).

Each returns the generalized force (N for translations, N·m for rotations) that the
coordinate's spring applies, and the stored energy (J).
"""

from __future__ import annotations

from typing import Any

import jax.numpy as jnp

__all__ = ["linear_coordinate_stiffness", "quadratic_coordinate_stiffness"]

Array = Any


def linear_coordinate_stiffness(q: Array, neutral: Array, stiffness: Array) -> tuple[Array, Array]:
    r"""Linear spring on a coordinate: :math:`Q = -k (q - q_0)`, :math:`E = k (q-q_0)^2/2`.

    Parameters
    ----------
    q, neutral : array
        Coordinate value and its neutral value (rad or m).
    stiffness : array
        ``k`` in N·m/rad (rotation) or N/m (translation).

    Returns
    -------
    generalized_force, energy : array
    """
    d = q - neutral
    return -stiffness * d, 0.5 * stiffness * d**2


def quadratic_coordinate_stiffness(
    q: Array, neutral: Array, stiffness: Array, quadratic: Array
) -> tuple[Array, Array]:
    r"""Linear plus quadratic spring: :math:`Q = -(k d + k_2 d|d|)`, :math:`d = q - q_0`.

    The odd quadratic term stiffens the coordinate at large displacement, the nonlinear FDK
    stiffness seed 000 proposes for injured ankles. Energy :math:`k d^2/2 + k_2 |d|^3/3`.
    ``quadratic`` ``k_2`` is in N·m/rad² or N/m².
    """
    d = q - neutral
    absd = jnp.abs(d)  # d|d| is C1: its tangent 2|d| is finite everywhere
    return -(stiffness * d + quadratic * d * absd), 0.5 * stiffness * d**2 + quadratic * absd**3 / 3
