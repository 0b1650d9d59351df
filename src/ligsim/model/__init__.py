"""Model layer: schema, compilation, kinematics and forces of a joint model."""

from ligsim.model.model import Model, ParameterLocation, Structure
from ligsim.model.spec import GROUND, ModelSpec

__all__ = ["GROUND", "Model", "ModelSpec", "ParameterLocation", "Structure"]
