"""Distance from the origin to the boundary of the convex hull of wrenches (6D), via qhull.

For the origin inside a convex polytope, the distance to the boundary is the smallest distance
to a facet hyperplane; the nearest facet's foot point lies in that facet, so this equals the
original Dex-Net's minimum over facets of the min-norm point in each facet (a QP per facet),
computed here from qhull's facet equations directly.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError

__all__ = ["origin_depth_in_hull"]

#: qhull options tried in order: no pre-merging is ~6x faster and exact on general-position
#: input; qhull's default merging handles near-degenerate sets; joggling is the last resort.
_QHULL_OPTIONS = ("Q0", "Qx", "QJ")


def origin_depth_in_hull(points: np.ndarray) -> float:
    """Signed depth of the origin inside the convex hull of ``points``.

    Parameters
    ----------
    points : (m, d) float
        Wrenches (rows), any dimension d ≥ 2.

    Returns
    -------
    float
        Distance from the origin to the nearest facet hyperplane, positive when the origin is
        inside, negative (minus the largest facet violation) when outside, and 0.0 when the
        points do not span d dimensions (the hull is flat: nothing is strictly inside).
    """
    points = np.asarray(points, dtype=np.float64)
    if len(points) <= points.shape[1] or not np.isfinite(points).all():
        return 0.0
    for options in _QHULL_OPTIONS:
        try:
            hull = ConvexHull(points, qhull_options=options)
        except QhullError:
            continue
        return float(np.min(-hull.equations[:, -1]))
    return 0.0  # flat input: every option failed
