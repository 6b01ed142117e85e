"""Named planar test parts (meters) and object silhouettes, for the CLI, tests and benchmarks.

The thesis used seven parts projected from YCB and 3DNet models (6.3); we ship procedural
outlines of similar size (3-5 cm) and kind, and any dexnet object's silhouette in a stable
pose (``object:<key>``, e.g. ``object:builtin/mug`` ... see ``dexnet objects list``).
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import Point, Polygon, box

from dexnet.caging.polygons import Part, make_part, mesh_silhouette
from dexnet.errors import UnknownNameError


def _star(points: int, outer: float, inner: float) -> Polygon:
    angles = np.arange(2 * points) * math.pi / points
    radii = np.where(np.arange(2 * points) % 2 == 0, outer, inner)
    return Polygon(np.stack([radii * np.cos(angles), radii * np.sin(angles)], axis=1))


def _shapes() -> dict:
    return {
        "square": box(-0.01, -0.01, 0.01, 0.01),
        "disk": Point(0, 0).buffer(0.012, quad_segs=8),
        "l-bracket": Polygon(
            [(0, 0), (0.04, 0), (0.04, 0.012), (0.012, 0.012), (0.012, 0.035), (0, 0.035)]
        ),
        "tee": Polygon(
            [
                (-0.02, 0.02),
                (0.02, 0.02),
                (0.02, 0.008),
                (0.006, 0.008),
                (0.006, -0.02),
                (-0.006, -0.02),
                (-0.006, 0.008),
                (-0.02, 0.008),
            ]
        ),
        "cross": shapely.union_all(
            [box(-0.02, -0.006, 0.02, 0.006), box(-0.006, -0.02, 0.006, 0.02)]
        ),
        "trapezoid": Polygon([(-0.022, -0.012), (0.022, -0.012), (0.01, 0.014), (-0.01, 0.014)]),
        "dumbbell": shapely.union_all(
            [
                box(-0.016, -0.004, 0.016, 0.004),
                Point(-0.016, 0).buffer(0.009, quad_segs=4),
                Point(0.016, 0).buffer(0.009, quad_segs=4),
            ]
        ),
        "star": _star(5, 0.02, 0.009),
        "hook": Polygon(
            [
                (0, 0),
                (0.03, 0),
                (0.03, 0.03),
                (0.018, 0.03),
                (0.018, 0.01),
                (0.01, 0.01),
                (0.01, 0.02),
                (0, 0.02),
            ]
        ),
    }


#: Names of the procedural parts.
PART_NAMES = tuple(_shapes())


def named_part(name: str) -> Part:
    """A procedural part by name, or ``object:<key>[#pose]`` for an object's silhouette.

    ``#pose`` picks the stable pose by rank (0 = likeliest, the default).

    Raises
    ------
    UnknownNameError
        Lists the known names.
    """
    if name.startswith("object:"):
        key, _, rank = name[len("object:") :].partition("#")
        return object_part(key, int(rank or 0))
    shapes = _shapes()
    if name not in shapes:
        raise UnknownNameError(
            f"unknown part {name!r}; known: {', '.join(shapes)}, or object:<key>"
        )
    return make_part(shapes[name], name=name)


def object_part(key: str, pose_rank: int = 0) -> Part:
    """The silhouette of a dexnet object resting in one of its stable poses.

    Parameters
    ----------
    key : str
        Object key (``dexnet objects list``).
    pose_rank : int
        Stable pose by rank, 0 = likeliest; ranks past the last pose take the last one.

    Returns
    -------
    Part
        The footprint on the table plane (:func:`~dexnet.caging.polygons.mesh_silhouette`),
        meters, moved so its centroid is the origin; named ``"<key>#<pose_rank>"``.

    Raises
    ------
    UnknownNameError
        If ``key`` is not an object key.
    PolygonError
        If the silhouette is unusable.
    """
    from dexnet.objects import load, stable_poses

    obj = load(key)
    poses = stable_poses(obj)
    pose = poses[min(pose_rank, len(poses) - 1)]
    return make_part(mesh_silhouette(obj.mesh, pose.T_table_obj), name=f"{key}#{pose_rank}")
