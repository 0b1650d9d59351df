"""ligsim: ligament-level joint biomechanics.

Describe a joint in YAML, apply a protocol, and get batched, differentiable quasi-static
equilibria: kinematics, ligament lengths, strains and forces, reactions.
"""

from ligsim import _jax  # noqa: F401  (float64 and the compilation cache, before any jax use)
from ligsim._errors import ConvergenceError, LigError, ModelError, ProtocolError
from ligsim._version import __version__
from ligsim.io.yaml_model import bundled_models, load_model, save_model
from ligsim.model import Model, ModelSpec
from ligsim.solvers import (
    Equilibrium,
    Status,
    equilibrium_derivatives,
    solve_equilibrium,
)

__all__ = [
    "ConvergenceError",
    "Equilibrium",
    "LigError",
    "Model",
    "ModelError",
    "ModelSpec",
    "ProtocolError",
    "Status",
    "__version__",
    "bundled_models",
    "equilibrium_derivatives",
    "load_model",
    "save_model",
    "solve_equilibrium",
]
