"""A seeded simulator of a glove user recording the paper's calibration protocol."""

from ._simulator import ANGLES, PHYSICS, GlovePhysics, GloveSimulator, ProtocolTiming, simulate_session

__all__ = ["ANGLES", "PHYSICS", "GlovePhysics", "GloveSimulator", "ProtocolTiming", "simulate_session"]
