"""The one small error hierarchy of ligsim.

Every error a user can trigger derives from :class:`LigError`, so ``except LigError``
catches all of them, while the builtin bases keep ``except ValueError`` working.
"""

from __future__ import annotations

__all__ = ["ConvergenceError", "LigError", "ModelError", "ProtocolError"]


class LigError(Exception):
    """Base class of every ligsim error."""


class ModelError(ValueError, LigError):
    """A model file or model edit breaks a rule of the schema.

    Messages read ``file: key.path: rule; got value``.
    """


class ProtocolError(ValueError, LigError):
    """A protocol names something the model lacks or breaks a rule of the protocol schema."""


class ConvergenceError(RuntimeError, LigError):
    """An equilibrium solve did not reach its tolerances.

    Attributes
    ----------
    result : object
        The flagged result record, for inspection of the failed conditions.
    """

    def __init__(self, message: str, result: object = None) -> None:
        super().__init__(message)
        self.result = result
