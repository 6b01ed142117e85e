"""The contact model of parallel-jaw fingers: one typed, validated value (DESIGN section 5).

Every function that builds contact wrenches (:func:`dexnet.contacts.wrench_basis`,
:func:`dexnet.quality.ferrari_canny`, :func:`dexnet.quality.force_closure`,
:func:`dexnet.quality.wrench_resistance`, :func:`dexnet.quality.force_closure_two_contacts`)
takes a :class:`ContactModel` instead of four loose keyword arguments, so a setting is
checked once, at construction, and travels as one thing.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from dexnet.config import DexnetModel

__all__ = ["DEFAULT_CONTACT_MODEL", "ContactModel"]


class ContactModel(DexnetModel):
    """Soft-finger point contacts with Coulomb friction, as in the original Dex-Net.

    The friction coefficient is not part of it: it is perturbed per grasp by the robust
    metrics, so it stays an array argument of the functions.
    """

    num_cone_facets: int = Field(
        8, ge=3, description="Edges l of each contact's friction pyramid [orig: 8]."
    )
    soft_fingers: bool = Field(
        True, description="Add the two torsion columns ±π r² μ n per contact (soft fingers)."
    )
    finger_radius: float = Field(
        0.01, ge=0, description="Soft-finger contact radius r, meters (YuMi pad: 0.01)."
    )
    torque_scaling: float = Field(
        1000.0,
        gt=0,
        description="Multiplier of the torque rows [orig: 1000]: the wrench norm is "
        "‖f‖² + torque_scaling² ‖τ‖², so torques in N·m count like forces in N at 1 mm.",
    )
    tangent_convention: Literal["original", "continuous"] = Field(
        "original",
        description="Orientation of the friction pyramids about the normal "
        "(dexnet.contacts.soft_finger): the original Dex-Net's, or continuous in the normal.",
    )


#: The thesis and original-code values; what every function uses when given none.
DEFAULT_CONTACT_MODEL = ContactModel()
