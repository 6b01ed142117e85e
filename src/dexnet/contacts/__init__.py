"""Contact models and the wrench bases they generate (soft-finger friction cones)."""

from __future__ import annotations

from dexnet.contacts.model import DEFAULT_CONTACT_MODEL, ContactModel
from dexnet.contacts.soft_finger import friction_cone_edges, tangent_frames, wrench_basis

__all__ = [
    "DEFAULT_CONTACT_MODEL",
    "ContactModel",
    "friction_cone_edges",
    "tangent_frames",
    "wrench_basis",
]
