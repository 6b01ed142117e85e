"""Suction cup gripper model (Dex-Net 3.0, thesis 7.2, 7.6, 7.7).

The cup is the quasi-static spring model of thesis 7.2.1: a right pyramid whose base is a
regular n-gon of circumradius ``radius`` (the contact ring) and whose apex lies ``height``
behind it on the approach line. Behind the cup sits a cylindrical housing used for collision
checks. Lengths in meters, forces in newtons.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

__all__ = ["SuctionGripper"]


class SuctionGripper(BaseModel):
    """A single suction cup. Defaults are the Dex-Net 3.0 values where the thesis gives them.

    ``height`` and the housing size are not given in the thesis; the defaults describe a
    common 15 mm bellows cup on a 2 cm tube.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    name: str = Field("suction", description="Name used in datasets and reports.")
    radius: float = Field(0.0075, gt=0, description="Ring radius r: 15 mm diameter cup [7.5.2].")
    height: float = Field(0.01, gt=0, description="Cone height h of the spring model [7.2.1].")
    num_vertices: int = Field(8, ge=3, description="Ring vertices n [7.2.1, Fig. 7.3].")
    stretch_limit: float = Field(0.1, gt=0, description="Per-spring length change limit [7.6].")
    vacuum_force: float = Field(250.0, gt=0, description="Vacuum force V, N [7.7.1].")
    # Deviation from thesis 7.7.1 (κ = 0.005): with r in meters that bounds the elastic
    # restoring torque at π r κ / √2 = 8.3e-5 N·m, so a 1 kg object fails whenever the approach
    # misses its COM by more than ~10 µm (measured: 0 of 800 sampled grasps on 8 objects have
    # RWR > 0.5), contradicting the model's premise (7.2.2) that the ring resists tangent
    # torques. κ = 10 gives 0.17 N·m per axis, the order of a real 15 mm bellows cup, and 6 %
    # positives on the same grasps (κ ≥ 50: 26 %, seal-limited). Pass 0.005 for the literal model.
    material_limit: float = Field(
        10.0,
        gt=0,
        description="Elastic limit κ [7.7.1]: √2|τx|, √2|τy| ≤ π r κ, in N·m with r in m.",
    )
    samples_per_edge: int = Field(4, ge=1, description="Surface samples per perimeter spring.")
    interior_rings: int = Field(2, ge=0, description="Rings of samples inside the contact ring.")
    housing_radius: float = Field(0.01, gt=0, description="Housing cylinder radius (collision).")
    housing_length: float = Field(0.1, gt=0, description="Housing length behind the cup apex.")
    approach_distance: float = Field(0.05, ge=0, description="Straight approach checked.")
