"""Exceptions of the physics layer (subclasses of :class:`dexnet.errors.DexnetError`)."""

from __future__ import annotations

from dexnet.errors import DexnetError

__all__ = ["PhysicsUnavailableError", "SimulationError"]


class SimulationError(DexnetError, RuntimeError):
    """A simulation request is invalid, or the simulator diverged.

    Invalid requests: an object added twice, a pose that is not rigid, a stale snapshot.
    """


class PhysicsUnavailableError(SimulationError, ImportError):
    """The physics engine (MuJoCo) or the convex decomposer (CoACD) is not installed."""
