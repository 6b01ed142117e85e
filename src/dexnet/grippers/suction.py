"""Suction cup gripper model (Dex-Net 3.0, thesis 7.2, 7.6, 7.7).

The cup is the quasi-static spring model of thesis 7.2.1: a right pyramid whose base is a
regular n-gon of circumradius ``radius`` (the contact ring) and whose apex lies ``height``
behind it on the approach line. Behind the cup sits a cylindrical housing used for collision
checks. Lengths in meters, forces in newtons.
"""

from __future__ import annotations

import math

from pydantic import Field

from dexnet.config import DexnetModel

__all__ = ["HOLDING_PRESSURE", "PAYLOAD_MASS", "SuctionGripper", "ring_limits"]

#: Pressure difference across a sealed cup, Pa: the 15 mm cup's ~0.9 kg payload [7.5.2]
#: (ΔP·π r² = 0.9 kg × 9.81 m/s² at r = 7.5 mm). The physics judge's cup uses it too.
HOLDING_PRESSURE = 50e3
#: The load the ring limits are set for, kg: the YuMi payload of the physical trials [5.3].
PAYLOAD_MASS = 0.25
_G = 9.81


def ring_limits(radius: float, pressure: float = HOLDING_PRESSURE, payload: float = PAYLOAD_MASS):
    """Vacuum force V (N) and elastic limit κ of a cup of ``radius`` m at ``pressure`` Pa.

    V = ΔP·π r². κ makes the ring's torque limit π r κ / √2 per axis equal to the torque at
    which a ring of linear springs pulled by V and loaded by ``payload`` peels,
    (V − m g)·r / 2 (the physics judge's lip, ``dexnet.sim.suction_physics``), so
    κ = (V − m g) / (√2 π): the cup's own limits instead of free constants (docs/deviations.md).

    Parameters
    ----------
    radius : float
        Contact ring radius r, meters.
    pressure : float
        Pressure difference ΔP across the sealed cup, pascals.
    payload : float
        Mass m the cup must hold, kilograms.

    Returns
    -------
    vacuum : float
        Vacuum force V, newtons.
    material_limit : float
        Elastic limit κ, newtons (so that π r κ is a torque in N·m); negative when the
        payload's weight exceeds V.
    """
    vacuum = pressure * math.pi * radius**2
    return vacuum, (vacuum - payload * _G) / (math.sqrt(2.0) * math.pi)


_V, _KAPPA = ring_limits(0.0075)


class SuctionGripper(DexnetModel):
    """A single suction cup. Defaults are the Dex-Net 3.0 values where the thesis gives them.

    ``height`` and the housing size are not given in the thesis; the defaults describe a
    common 15 mm bellows cup on a 2 cm tube.
    """

    name: str = Field("suction", description="Name used in datasets and reports.")
    radius: float = Field(0.0075, gt=0, description="Ring radius r: 15 mm diameter cup [7.5.2].")
    height: float = Field(0.01, gt=0, description="Cone height h of the spring model [7.2.1].")
    num_vertices: int = Field(8, ge=3, description="Ring vertices n [7.2.1, Fig. 7.3].")
    stretch_limit: float = Field(0.1, gt=0, description="Per-spring length change limit [7.6].")
    # Deviation from thesis 7.7.1 (V = 250 N, κ = 0.005; docs/deviations.md): V is the cup's
    # holding force at 50 kPa (the thesis's ~0.9 kg payload) and κ the torque at which that
    # cup, loaded with the 0.25 kg payload, peels (:func:`ring_limits`). κ = 0.005 bounds the
    # torque at 8.3e-5 N·m (no grasp 10 µm off the COM holds); the κ = 10 used before resisted
    # 7× what the simulated lip holds, so the labels said "holds" where physics drops.
    vacuum_force: float = Field(
        round(_V, 3), gt=0, description="Vacuum force V, N: ΔP·π r² at 50 kPa [7.5.2, 7.7.1]."
    )
    material_limit: float = Field(
        round(_KAPPA, 3),
        gt=0,
        description="Elastic limit κ [7.7.1]: √2|τx|, √2|τy| ≤ π r κ, N·m with r in m; the "
        "peel torque of the cup at the 0.25 kg payload (ring_limits).",
    )
    samples_per_edge: int = Field(4, ge=1, description="Surface samples per perimeter spring.")
    interior_rings: int = Field(2, ge=0, description="Rings of samples inside the contact ring.")
    housing_radius: float = Field(0.01, gt=0, description="Housing cylinder radius (collision).")
    housing_length: float = Field(0.1, gt=0, description="Housing length behind the cup apex.")
    approach_distance: float = Field(0.05, ge=0, description="Straight approach checked.")
