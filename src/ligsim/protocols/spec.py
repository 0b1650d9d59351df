"""Protocols as data: condition axes and a sequence of steps of prescribed values and loads.

A protocol document (YAML or Python) reads::

    name: laxity
    units: {angle: deg, length: mm, moment: N*m}
    conditions:                      # axes whose cartesian product is solved as one batch
      position:
        neutral: {prescribed: {flexion: 0}}
        flexed: {prescribed: {flexion: 30}}
      stage:                         # model parameters per condition (model file units)
        intact: {}
        torn: {parameters: {elements.ACL.law.stiffness: 0}}
    steps:
      - {name: preload, loads: {axial: 45}, increments: 3}
      - name: external_rotation
        loads: {torque: 2}           # ramp to 2 N*m ...
        increments: 20
        limit: {channel: rotation, max: 40}   # ... or 40 deg, whichever first

Every step ramps linearly, in ``increments`` equal parts, from the values the previous step
ended at to its own targets; values a step does not name keep their current value.
``reset: true`` returns every load and prescribed value to the condition's start first.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, model_validator

__all__ = ["RESERVED_DIMENSIONS", "Condition", "Limit", "ProtocolSpec", "Setting", "Step",
           "Tolerances"]

#: Dimension and coordinate names of protocol results, unavailable as condition axes.
RESERVED_DIMENSIONS = frozenset({"frame", "step", "increment", "coordinate", "element",
                                 "channel", "load", "prescribed", "actuator", "condition",
                                 "sample", "parameter"})

Finite = Annotated[float, Field(allow_inf_nan=False)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class ProtocolUnits(_Strict):
    """Units of the protocol's numbers (SI inside)."""

    length: Literal["m", "mm", "cm"] = "m"
    angle: Literal["rad", "deg"] = "rad"
    force: Literal["N"] = "N"
    moment: Literal["N*m", "N*mm"] = "N*m"


class Setting(_Strict):
    """Values of prescribed coordinates and named loads."""

    prescribed: dict[str, Finite] = {}
    loads: dict[str, Finite] = {}


class Condition(Setting):
    """A value of a condition axis: prescribed values, loads and model parameters.

    ``parameters`` maps dotted model paths (as :meth:`ligsim.Model.replace`, in the model
    file's units) to the value they take in this condition, e.g. an injury stage's
    ``elements.ATFL.law.stiffness: 0``. Conditions that differ only in parameters still
    solve as one batch: nothing recompiles.
    """

    parameters: dict[str, Finite | list[Finite]] = {}


class Limit(_Strict):
    """Stop a ramp where ``|channel|`` (a coordinate or measure channel) reaches ``max``."""

    channel: str
    max: Annotated[float, Field(gt=0, allow_inf_nan=False)]


class Tolerances(_Strict):
    """Equilibrium tolerances a protocol needs, with the rule they come from.

    For models whose residual cannot reach the solver's default (1e-6 N, 1e-6 N·m), e.g.
    mesh contact with per-face layers, whose forces jump where a ray's hit face changes.
    """

    force: Annotated[float, Field(gt=0, allow_inf_nan=False)]  #: N
    moment: Annotated[float, Field(gt=0, allow_inf_nan=False)]  #: N·m
    rule: str = Field(min_length=1)


class Step(Setting):
    """One step: ramp to these targets in ``increments`` parts, optionally up to a limit."""

    name: str = Field(min_length=1)
    increments: Annotated[int, Field(ge=1, le=10_000)] = 1
    limit: Limit | None = None
    reset: bool = False


class ProtocolSpec(_Strict):
    """A whole protocol."""

    name: str = Field(min_length=1)
    description: str = ""
    units: ProtocolUnits = ProtocolUnits()
    conditions: dict[str, dict[str, Condition]] = {}
    steps: list[Step] = Field(min_length=1)
    #: ``{ConstantForce element: prescribed coordinate}`` whose tension holds that coordinate.
    actuators: dict[str, str] = {}
    #: Tolerances in SI (N, N·m) that replace the solver's defaults, with their rule.
    tolerances: Tolerances | None = None
    metadata: dict = {}
    #: The file it was read from (set by :func:`ligsim.load_protocol`), for messages.
    _source: str = PrivateAttr(default="")

    @property
    def source(self) -> str:
        """How messages name this protocol: its file, or ``protocol NAME``."""
        return self._source or f"protocol {self.name}"

    @model_validator(mode="after")
    def _axis_names_are_free(self) -> ProtocolSpec:
        taken = sorted(set(self.conditions) & RESERVED_DIMENSIONS)
        if taken:
            raise ValueError(f"condition axis names must not be one of the result dimensions "
                             f"{sorted(RESERVED_DIMENSIONS)}; got {taken[0]!r}")
        return self

    @model_validator(mode="after")
    def _unique_step_names(self) -> ProtocolSpec:
        names = [s.name for s in self.steps]
        dupes = sorted({n for n in names if names.count(n) > 1})
        if dupes:
            raise ValueError(f"step names must be unique; got {dupes[0]!r} more than once")
        return self
