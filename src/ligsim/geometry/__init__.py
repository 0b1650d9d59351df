"""Pure rigid-body geometry: rotations, joint coordinate systems."""

from ligsim.geometry.rotations import (
    axis_angle_matrix,
    cardan_angles,
    cardan_matrix,
    grood_suntay,
)

__all__ = ["axis_angle_matrix", "cardan_angles", "cardan_matrix", "grood_suntay"]
