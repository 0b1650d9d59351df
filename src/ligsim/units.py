"""SI conventions and the few conversions ligsim performs at its edges.

Inside ligsim every value is SI: m, N, rad, N·m. Model files state their length and
angle units once (``units: {length: mm, angle: deg}``); these helpers convert.
"""

from __future__ import annotations

import math

__all__ = ["ANGLE_UNITS", "FORCE_UNITS", "LENGTH_UNITS", "deg", "rad"]

#: Factor that turns a value in the named unit into SI.
LENGTH_UNITS = {"m": 1.0, "mm": 1e-3, "cm": 1e-2}
ANGLE_UNITS = {"rad": 1.0, "deg": math.pi / 180.0}
FORCE_UNITS = {"N": 1.0}


def deg(value_rad: float) -> float:
    """Convert radians to degrees."""
    return value_rad * 180.0 / math.pi


def rad(value_deg: float) -> float:
    """Convert degrees to radians."""
    return value_deg * math.pi / 180.0
