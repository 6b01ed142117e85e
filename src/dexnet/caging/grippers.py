"""Planar gripper polygons for caging (thesis 6.3.1: parallel jaws, Zymark Zymate, four fingers).

Every gripper is built in its own frame, which is the world frame of caging: the gripper's
center at the origin, its approach (push) axis along +y, jaws closing along x. Sizes in meters.
"""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import Polygon, box

from dexnet.caging.polygons import Obstacles, make_obstacles
from dexnet.errors import ConfigError


def _positive(**values: float) -> None:
    bad = {k: v for k, v in values.items() if not (math.isfinite(v) and v > 0)}
    if bad:
        raise ConfigError(f"gripper sizes must be positive and finite; got {bad}")


def parallel_jaws(
    opening: float, *, jaw_width: float = 0.01, jaw_length: float = 0.04
) -> Obstacles:
    """Two rectangular jaws ``opening`` apart (inner faces at ``x = +-opening / 2``).

    Parameters
    ----------
    opening : float, meters
        Distance between the inner jaw faces.
    jaw_width : float, meters
        Jaw thickness along x.
    jaw_length : float, meters
        Jaw extent along y, centred on y = 0.
    """
    _positive(opening=opening, jaw_width=jaw_width, jaw_length=jaw_length)
    half, length = opening / 2, jaw_length / 2
    left = box(-half - jaw_width, -length, -half, length)
    right = box(half, -length, half + jaw_width, length)
    return make_obstacles([left, right], name=f"parallel jaws {opening * 1000:.1f} mm")


def zymark_jaws(
    opening: float,
    *,
    jaw_width: float = 0.008,
    jaw_length: float = 0.05,
    tip_length: float = 0.012,
    tip_depth: float = 0.008,
) -> Obstacles:
    """Parallel jaws with inward hooked tips, an overhead outline like the Zymark Zymate's.

    Each jaw is a bar along y with a tip at its front end (+y) that reaches ``tip_depth``
    inward and tapers back over ``tip_length``: a non-convex profile whose hooks hold a part
    that lags behind a push along +y (the sweep's approach direction). Inner bar faces at
    ``x = +-opening / 2``.

    Parameters
    ----------
    opening : float, meters
        Distance between the inner bar faces.
    jaw_width : float, meters
        Bar thickness along x.
    jaw_length : float, meters
        Bar extent along y, centred on y = 0.
    tip_length : float, meters
        Length along y over which the tip tapers back into the bar.
    tip_depth : float, meters
        How far the tip reaches inward past the bar face; below ``opening / 2``.

    Returns
    -------
    Obstacles
        The two jaws, gripper frame.

    Raises
    ------
    ConfigError
        If a size is not positive and finite, or the tips would meet.
    """
    _positive(
        opening=opening,
        jaw_width=jaw_width,
        jaw_length=jaw_length,
        tip_length=tip_length,
        tip_depth=tip_depth,
    )
    if tip_depth >= opening / 2:
        raise ConfigError(f"tip_depth {tip_depth} must be below half the opening {opening / 2}")
    half, top, bottom = opening / 2, jaw_length / 2, -jaw_length / 2
    right = Polygon(
        [
            (half, bottom),
            (half + jaw_width, bottom),
            (half + jaw_width, top),
            (half - tip_depth, top),
            (half - tip_depth, top - tip_length / 3),
            (half, top - tip_length),
        ]
    )
    left = Polygon([(-x, y) for x, y in reversed(right.exterior.coords[:-1])])
    return make_obstacles([left, right], name=f"zymark jaws {opening * 1000:.1f} mm")


def four_finger_disc(
    spread: float, *, finger_radius: float = 0.006, sides: int = 24, rotation: float = math.pi / 4
) -> Obstacles:
    """Four disc fingers on a square, centers ``spread`` from the gripper center.

    Each disc is its inscribed regular ``sides``-gon: a subset of the true finger, so a cage
    certified for the polygons is a cage of the discs too (more obstacle only raises escape
    energies).

    Parameters
    ----------
    spread : float, meters
        Distance of each finger center from the gripper center.
    finger_radius : float, meters
        Disc radius (circumradius of its polygon).
    sides : int
        Vertices of each finger polygon (≥ 3).
    rotation : float, radians
        Angle of the first finger center from +x, counter-clockwise; the others follow at
        quarter turns.

    Returns
    -------
    Obstacles
        The four fingers, gripper frame.

    Raises
    ------
    ConfigError
        If a size is not positive and finite, or ``sides`` is below 3.
    """
    _positive(spread=spread, finger_radius=finger_radius)
    if sides < 3:
        raise ConfigError(f"a finger polygon needs at least 3 sides, got {sides}")
    angles = np.arange(sides) * 2 * math.pi / sides
    circle = finger_radius * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    fingers = []
    for k in range(4):
        a = rotation + k * math.pi / 2
        fingers.append(Polygon(circle + spread * np.array([math.cos(a), math.sin(a)])))
    return make_obstacles(fingers, name=f"four fingers {spread * 1000:.1f} mm")


def u_cup(width: float, depth: float, *, wall: float = 0.01) -> Obstacles:
    """A U-shaped cup opening toward +y: floor top at y = 0, inner walls at ``x = +-width / 2``.

    The walls rise to ``y = depth``; a test fixture with a closed-form gravity escape energy.

    Parameters
    ----------
    width : float, meters
        Distance between the inner wall faces.
    depth : float, meters
        Height of the walls above the floor's top.
    wall : float, meters
        Thickness of the floor and the walls.

    Returns
    -------
    Obstacles
        Floor and two walls, world (gripper) frame.

    Raises
    ------
    ConfigError
        If a size is not positive and finite.
    """
    _positive(width=width, depth=depth, wall=wall)
    half = width / 2
    floor = box(-half - wall, -wall, half + wall, 0.0)
    left = box(-half - wall, 0.0, -half, depth)
    right = box(half, 0.0, half + wall, depth)
    return make_obstacles(
        [floor, left, right], name=f"cup {width * 1000:.0f} x {depth * 1000:.0f} mm"
    )


#: Gripper builders by name, for the CLI: ``name -> (builder, size parameter name)``.
GRIPPERS = {
    "parallel-jaw": (parallel_jaws, "opening"),
    "zymark": (zymark_jaws, "opening"),
    "four-finger": (four_finger_disc, "spread"),
}
