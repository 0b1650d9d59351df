"""Rigid contact: signed-distance surfaces, the seed-001 power law, and pair energies.

- :mod:`~ligsim.contact.law`: ``F = k δ^τ`` and its energy (damping only in dynamics).
- :mod:`~ligsim.contact.surfaces`: analytic and mesh signed-distance surfaces in a body frame.
- :mod:`~ligsim.contact.pairs`: closed-form sphere contacts and sampled pressure contacts.
- :mod:`~ligsim.contact.compile`: the model hooks ``compile_contacts`` and ``contact_energy``.
"""

from ligsim.contact.compile import (
    compile_contacts,
    contact_energy,
    contact_forces,
    contact_parameter_locations,
    contact_reports,
)
from ligsim.contact.law import (
    SEED001_DAMPING,
    SEED001_EXPONENT,
    SEED001_STIFFNESS_N_PER_MM_TAU,
    damped_force,
    impact_energy,
    impact_force,
    stiffness_to_si,
)
from ligsim.contact.surfaces import compile_surface, sample_surface, signed_distance

__all__ = [
    "SEED001_DAMPING",
    "SEED001_EXPONENT",
    "SEED001_STIFFNESS_N_PER_MM_TAU",
    "compile_contacts",
    "compile_surface",
    "contact_energy",
    "contact_forces",
    "contact_parameter_locations",
    "contact_reports",
    "damped_force",
    "impact_energy",
    "impact_force",
    "sample_surface",
    "signed_distance",
    "stiffness_to_si",
]
