"""Declarative protocols and their runner."""

from ligsim.protocols.run import run_protocol
from ligsim.protocols.spec import Limit, ProtocolSpec, Setting, Step

__all__ = ["Limit", "ProtocolSpec", "Setting", "Step", "run_protocol"]
