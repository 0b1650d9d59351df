"""The record an equilibrium solve returns."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import xarray as xr
from numpy.typing import NDArray

from ligsim.solvers.newton import STATUS_MESSAGES, Status

if TYPE_CHECKING:
    from ligsim.model.model import Model

__all__ = ["Equilibrium"]

F64 = NDArray[np.float64]


@dataclass(frozen=True)
class Equilibrium:
    """Equilibria of ``n`` conditions (SI units).

    Attributes
    ----------
    q : ndarray, shape (n, n_coords)
        Every coordinate (rad, m).
    lengths, strains, forces : ndarray, shape (n, n_elements)
        Element lengths (m), strains ``L/L0 - 1`` and tensions (N).
    slack_lengths : ndarray, shape (n_elements,)
        ``L0`` (m).
    reactions : ndarray, shape (n, n_prescribed)
        Generalized force each prescribed coordinate's drive supplies (N or N·m).
    residual : ndarray, shape (n, n_free)
        Generalized forces left on the free coordinates (N or N·m).
    status : ndarray of int, shape (n,)
        :class:`~ligsim.solvers.newton.Status` per condition.
    iterations : ndarray of int, shape (n,)
    measures : ndarray, shape (n, n_channels)
        The model's measure channels (rad or m).
    actuator_forces : ndarray, shape (n, n_actuators)
        Tensions (N) the solve found for the ``actuators`` it was given.
    """

    coordinate_names: tuple[str, ...]
    free_names: tuple[str, ...]
    prescribed_names: tuple[str, ...]
    element_names: tuple[str, ...]
    model_hash: str
    q: F64
    lengths: F64
    strains: F64
    forces: F64
    slack_lengths: F64
    reactions: F64
    residual: F64
    status: NDArray[np.int64]
    iterations: NDArray[np.int64]
    measure_channels: tuple[str, ...] = ()
    measures: F64 | None = None
    actuator_forces: F64 | None = None

    @classmethod
    def from_arrays(cls, model: Model, out: dict[str, np.ndarray]) -> Equilibrium:
        """Wrap the compiled solver's output arrays."""
        s = model.structure
        slack = out["slack"]
        strains = out["lengths"] / np.where(slack > 0, slack, np.nan) - 1.0
        strains = np.where(slack > 0, strains, 0.0)
        return cls(
            coordinate_names=s.coordinate_names,
            free_names=tuple(s.coordinate_names[i] for i in s.free),
            prescribed_names=tuple(s.coordinate_names[i] for i in s.prescribed),
            element_names=s.element_names,
            model_hash=model.hash,
            q=out["q"], lengths=out["lengths"], strains=strains, forces=out["forces"],
            slack_lengths=slack, reactions=out["reactions"], residual=out["residual"],
            status=out["status"].astype(np.int64), iterations=out["iterations"].astype(np.int64),
            measure_channels=s.measure_channels, measures=out["measures"],
            actuator_forces=out["actuator_forces"],
        )

    @property
    def converged(self) -> NDArray[np.bool_]:
        """Whether each condition reached its tolerances, shape (n,)."""
        return self.status == int(Status.CONVERGED)

    def coordinate(self, name: str) -> F64:
        """Values of one coordinate over the conditions, shape (n,)."""
        return self.q[:, self.coordinate_names.index(name)]

    def force(self, name: str) -> F64:
        """Tension of one element over the conditions (N), shape (n,)."""
        return self.forces[:, self.element_names.index(name)]

    def failure_message(self) -> str:
        """A readable account of the conditions that did not converge."""
        bad = np.flatnonzero(~self.converged)
        lines = [f"{bad.size} of {self.status.size} equilibrium conditions did not converge:"]
        for i in bad[:10]:
            worst = np.max(np.abs(self.residual[i])) if self.residual.shape[1] else 0.0
            lines.append(
                f"  condition {i}: {STATUS_MESSAGES[Status(int(self.status[i]))]} after "
                f"{self.iterations[i]} iterations; largest residual {worst:.3g} (N or N·m)"
            )
        if bad.size > 10:
            lines.append(f"  ... and {bad.size - 10} more")
        lines.append("Try a load ramp (more steps), a better q0, or check that every free "
                     "coordinate is restrained (stiffness, ligaments or a bushing).")
        return "\n".join(lines)

    def to_dataset(self) -> xr.Dataset:
        """Labeled arrays: dims ``condition``, ``coordinate``, ``element``; units in attrs."""
        coords = {
            "condition": np.arange(self.q.shape[0]),
            "coordinate": list(self.coordinate_names),
            "element": list(self.element_names),
            "prescribed": list(self.prescribed_names),
            "free": list(self.free_names),
            "channel": list(self.measure_channels),
        }
        ds = xr.Dataset(
            {
                "q": (("condition", "coordinate"), self.q, {"units": "rad or m"}),
                "length": (("condition", "element"), self.lengths, {"units": "m"}),
                "strain": (("condition", "element"), self.strains, {"units": "1"}),
                "force": (("condition", "element"), self.forces, {"units": "N"}),
                "slack_length": (("element",), self.slack_lengths, {"units": "m"}),
                "reaction": (("condition", "prescribed"), self.reactions,
                             {"units": "N or N*m"}),
                "residual": (("condition", "free"), self.residual, {"units": "N or N*m"}),
                "measure": (("condition", "channel"), self.measures, {"units": "rad or m"}),
                "status": (("condition",), self.status),
                "iterations": (("condition",), self.iterations),
            },
            coords=coords,
        )
        ds.attrs["model_hash"] = self.model_hash
        return ds
