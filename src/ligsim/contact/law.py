r"""The contact law of seed 001 (its eq. 5): a power of the overlap, plus damping in dynamics.

.. math::

    F = k_c\,\delta^\tau + C_c\,\dot\delta \quad (\delta > 0), \qquad F = 0 \quad (\delta \le 0)

with the overlap :math:`\delta` (m), the stiffness :math:`k_c` (N/m^τ) and the exponent
:math:`\tau`. The elastic part derives from the energy

.. math::

    E(\delta) = \frac{k_c\,\delta^{\tau+1}}{\tau+1}, \qquad F = \frac{dE}{d\delta},

which is what ligsim's equilibrium uses (forces as ``-dV/dq`` of one total energy).

**Damping acts only in dynamics.** The term :math:`C_c\,\dot\delta` vanishes at rest, so a
quasi-static equilibrium — every state ligsim solves for — drops it; :func:`damped_force`
is given for completeness and for any future dynamic use, and nothing in the equilibrium
path calls it.

Units. The seed quotes :math:`k_c` = 5000 "N/mm" with :math:`\tau` = 2.2, i.e. 5000
N/mm^2.2 (it is the force at 1 mm of overlap). In SI that is
``5000 * 1000**2.2`` N/m^2.2 ≈ 1.99e10 N/m^2.2; :func:`stiffness_to_si` does the conversion.
Sources: seed 001 eq. 5 (ADAMS contact, "as recommended in the software documentation");
``data/tka_implant_geometry.csv`` row ``seed 001 ADAMS contact`` (source column: seed 001).
"""

from __future__ import annotations

from typing import Any

import jax.numpy as jnp

__all__ = [
    "SEED001_DAMPING",
    "SEED001_EXPONENT",
    "SEED001_STIFFNESS_N_PER_MM_TAU",
    "damped_force",
    "impact_energy",
    "impact_force",
    "stiffness_to_si",
]

Array = Any

#: Seed 001 eq. 5: k_c = 5000 N/mm^τ (force at 1 mm overlap). data/tka_implant_geometry.csv.
SEED001_STIFFNESS_N_PER_MM_TAU = 5000.0
#: Seed 001 eq. 5: τ = 2.2.
SEED001_EXPONENT = 2.2
#: Seed 001 eq. 5: C_c = 10 N·s/mm = 1e4 N·s/m (dynamics only).
SEED001_DAMPING = 10.0 * 1e3


def stiffness_to_si(stiffness: float, exponent: float, length_scale: float) -> float:
    """Convert a stiffness given in N per (length unit)^τ to N/m^τ.

    Parameters
    ----------
    stiffness : float
        In N/unit^τ (e.g. N/mm^2.2).
    exponent : float
        τ (-).
    length_scale : float
        Metres per length unit (1e-3 for mm).

    Returns
    -------
    float
        N/m^τ. ``stiffness_to_si(5000, 2.2, 1e-3) == 5000 * 1000**2.2``.
    """
    return stiffness / length_scale**exponent


def _positive_part(delta: Array) -> tuple[Array, Array]:
    """``(mask, safe)``: where δ > 0, and δ with the other entries set to 1.

    Powers are taken of ``safe`` only, so every derivative of every order is finite at and
    below δ = 0 (a plain ``maximum(δ, 0) ** τ`` gives NaN in higher derivatives).
    """
    mask = delta > 0
    return mask, jnp.where(mask, delta, 1.0)


def impact_force(delta: Array, stiffness: Array, exponent: float) -> Array:
    """Elastic contact force ``k δ^τ`` for δ > 0, else 0 (N).

    Parameters
    ----------
    delta : array, any shape
        Overlap (m); negative means a gap.
    stiffness : array, broadcastable
        k (N/m^τ).
    exponent : float
        τ (-), > 1 for a force whose stiffness is continuous at first touch.
    """
    mask, safe = _positive_part(delta)
    return jnp.where(mask, stiffness * safe**exponent, 0.0)


def impact_energy(delta: Array, stiffness: Array, exponent: float) -> Array:
    """Elastic contact energy ``k δ^(τ+1) / (τ+1)`` for δ > 0, else 0 (J).

    Its derivative with respect to ``delta`` is :func:`impact_force`. Same arguments.
    """
    mask, safe = _positive_part(delta)
    return jnp.where(mask, stiffness * safe ** (exponent + 1.0) / (exponent + 1.0), 0.0)


def damped_force(
    delta: Array, delta_rate: Array, stiffness: Array, exponent: float, damping: Array
) -> Array:
    """Seed 001 eq. 5 in full, ``k δ^τ + C δ̇`` while in contact (N); dynamics only.

    Quasi-static equilibrium has δ̇ = 0 and never calls this.

    Parameters
    ----------
    delta : array
        Overlap (m).
    delta_rate : array
        Overlap rate (m/s).
    stiffness : array
        k (N/m^τ).
    exponent : float
        τ (-).
    damping : array
        C (N·s/m); seed 001: :data:`SEED001_DAMPING`.
    """
    elastic = impact_force(delta, stiffness, exponent)
    return jnp.where(delta > 0, elastic + damping * delta_rate, 0.0)
