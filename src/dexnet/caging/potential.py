"""Potential energy fields over planar part poses (thesis 6.1.2 and 6.5).

EBCS-2D needs a potential ``P : SE(2) -> R`` that depends only on the part's translation and
is concave there (thesis 6.1, Theorem 2 conditions 2-5). Both fields of the thesis are linear,
``P(x, y) = scale * (d . (x, y))``, so the minimum over any simplex is at a vertex (6.2.1).

Frames: ``(x, y)`` is the part's center of mass in the world (gripper) frame, meters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dexnet.errors import ConfigError

#: Standard gravity, m/s^2 (thesis 6.1.2).
GRAVITY = 9.81


@dataclass(frozen=True)
class LinearPotential:
    """``P(x, y) = scale * (cos(angle) * x + sin(angle) * y)``: energy rises along ``angle``.

    Parameters
    ----------
    angle : float, radians
        Direction in which the part must move to gain energy ("up" for gravity; the push
        direction for pushing).
    scale : float, > 0
        Energy per meter of travel along ``angle`` (newtons, or 1 for "per unit force").
    name : str
        "gravity" or "push", for reports.
    """

    angle: float
    scale: float = 1.0
    name: str = "linear"

    def __post_init__(self) -> None:
        if not (math.isfinite(self.angle) and math.isfinite(self.scale) and self.scale > 0):
            raise ConfigError(
                f"a potential needs a finite angle and a positive finite scale; "
                f"got angle={self.angle!r}, scale={self.scale!r}"
            )

    @property
    def direction(self) -> np.ndarray:
        """``(2,) float64``: unit vector along which the potential rises."""
        return np.array([math.cos(self.angle), math.sin(self.angle)])

    def __call__(self, xy: np.ndarray) -> np.ndarray:
        """Potential of translations.

        Parameters
        ----------
        xy : (..., 2) float, meters, world frame
            Part translations (poses' first two coordinates; the angle, if present as a third
            column, is ignored).

        Returns
        -------
        (...,) float64
            Energy relative to the origin, in units of ``scale`` times meters.
        """
        xy = np.asarray(xy, dtype=np.float64)
        return self.scale * (xy[..., 0] * math.cos(self.angle) + xy[..., 1] * math.sin(self.angle))

    def describe(self) -> dict:
        """JSON-ready description."""
        return {"name": self.name, "angle": self.angle, "scale": self.scale}


def gravity(weight: float = 1.0) -> LinearPotential:
    """Gravity in the vertical plane, ``P = m g y`` (thesis 6.1.2).

    Parameters
    ----------
    weight : float, newtons
        ``m g``. The default 1 returns energies per unit weight: a height in meters.
    """
    return LinearPotential(angle=math.pi / 2, scale=weight, name="gravity")


def push(
    direction: float,
    *,
    friction: float | None = None,
    mass: float | None = None,
    disturbance: float = 0.0,
) -> LinearPotential:
    """Constant-velocity quasi-static push on a horizontal surface (thesis 6.1.2, 6.5).

    The gripper moves along ``direction``; Coulomb friction with the surface resists the part,
    so in the gripper's frame leaving the jaws ahead of the push costs work ``F_p`` per meter,
    ``F_p = mu M g + lambda`` (6.5). The constant ``kappa`` of 6.5 (contact torques) is not
    subtracted, as the thesis (the linear potential alone bounds the work).

    Parameters
    ----------
    direction : float, radians
        Push direction in the gripper frame (pi/2 = the gripper's +y axis).
    friction, mass : float, optional
        Surface friction coefficient ``mu`` and total mass ``M`` (kg). Without them the force
        bound is 1 (the thesis's ``F_p = 1.0``) and energies read as meters of travel.
    disturbance : float, newtons
        Bound ``lambda`` on external disturbance forces.
    """
    if (friction is None) != (mass is None):
        raise ConfigError(
            f"give both friction and mass for a push force bound, or neither; "
            f"got friction={friction!r}, mass={mass!r}"
        )
    if friction is None:
        if disturbance:
            raise ConfigError(
                "a disturbance bound needs friction and mass too (F_p = mu M g + lambda)"
            )
        force = 1.0
    else:
        if friction < 0 or mass <= 0 or disturbance < 0:
            raise ConfigError(
                f"push needs friction >= 0, mass > 0, disturbance >= 0; got "
                f"friction={friction}, mass={mass}, disturbance={disturbance}"
            )
        force = friction * mass * GRAVITY + disturbance
    return LinearPotential(angle=direction, scale=force, name="push")
