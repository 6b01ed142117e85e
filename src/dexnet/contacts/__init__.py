"""Contact models and the wrench bases they generate (soft-finger friction cones)."""

from __future__ import annotations

from dexnet.contacts.soft_finger import friction_cone_edges, tangent_frames, wrench_basis

__all__ = ["friction_cone_edges", "tangent_frames", "wrench_basis"]
