"""Brute-force judge of planar escape energies, independent of EBCS-2D (thesis chapter 6).

EBCS-2D certifies a *lower* bound on a part's minimum escape energy. This module estimates the
same quantity by exhaustive search, sharing no code with the algorithm, so tests can compare
the two: a regular grid over SE(2), collision checked node by node with shapely on the placed
part polygon itself (no configuration-space construction), and a bottleneck ("minimax")
search over 6-connected free nodes.

Conventions
-----------
* The part is a shapely ``Polygon`` in its own frame, meters, with its center of mass at the
  origin (the potential is evaluated at the part frame's origin).
* Obstacles are shapely ``Polygon`` (or ``MultiPolygon``) in the world frame, meters.
* A pose ``(x, y, theta)`` places the part by rotating it about its origin by ``theta``
  (radians, counter-clockwise), then translating it by ``(x, y)`` (meters, world frame).
* A pose is in collision iff the interior of the placed part meets an obstacle, which for
  polygons is the same as "the interiors meet": touching boundaries is free.
* The minimum escape energy of a free pose ``q0`` is the infimum over free paths from ``q0`` to
  "far away" of ``max_q P(q) - P(q0)``, infinite if there is no such path (a complete cage).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np
import shapely
from scipy import ndimage, sparse
from scipy.sparse import csgraph
from shapely import affinity
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from dexnet.errors import ConfigError, PolygonError, PoseInCollisionError

#: A potential: ``(..., 2)`` translations (meters, world frame) to ``(...)`` energies, e.g.
#: :class:`dexnet.caging.potential.LinearPotential`.
Potential = Callable[[np.ndarray], np.ndarray]

#: Default number of angle nodes over ``[0, 2 pi)`` (5 degrees).
DEFAULT_ANGLES = 72
#: Upper limit on the automatic raise of ``angles`` (half a degree).
MAX_ANGLES = 720
#: Default densification step of :func:`path_is_free`, meters of motion of any part point.
DEFAULT_MAX_STEP = 2.5e-4
#: Default limit on grid nodes (memory and minutes, not correctness).
MAX_NODES = 20_000_000

_CHUNK = 32768  # poses per batch of placed polygons
_SIX = ndimage.generate_binary_structure(3, 1)  # +-x, +-y, +-theta


@dataclass(frozen=True, eq=False)
class GridEscape:
    """Result of :func:`grid_escape_energy`.

    Attributes
    ----------
    energy : float
        Grid estimate of the minimum escape energy, in the potential's units (meters of height
        for ``gravity()``); ``math.inf`` when no free grid path reaches the window border.
    path : (K, 3) float64, read-only
        Poses ``(x, y, theta)`` (meters, meters, radians; world frame) of one optimal grid path,
        from the start pose (row 0, exactly as given) to a free node on the window border.
        Consecutive rows differ by one grid step in exactly one coordinate; ``theta`` is
        unwrapped (continuous, may leave ``[0, 2 pi)``). Shape ``(0, 3)`` when none exists.
    resolution : float, meters
        Grid step in ``x`` and ``y``.
    angles : int
        Number of angle nodes over ``[0, 2 pi)`` actually used (possibly raised, see notes).
    nodes : int
        Grid nodes, ``nx * ny * angles``.
    free_fraction : float
        Fraction of nodes that are collision free.
    seconds : float
        Wall-clock time of the call.
    notes : tuple of str
        Adjustments made to the requested parameters (e.g. ``angles`` raised).
    """

    energy: float
    path: np.ndarray
    resolution: float
    angles: int
    nodes: int
    free_fraction: float
    seconds: float
    notes: tuple[str, ...] = ()


# --------------------------------------------------------------------------------------------
# Input validation


def _check_polygon(geom: object, what: str) -> Polygon:
    if not isinstance(geom, Polygon):
        raise PolygonError(f"{what} must be a shapely Polygon; got {type(geom).__name__}")
    if geom.is_empty:
        raise PolygonError(f"{what} is an empty polygon")
    coords = shapely.get_coordinates(geom)
    if not np.isfinite(coords).all():
        raise PolygonError(f"{what} has non-finite vertex coordinates")
    if not geom.is_valid:
        raise PolygonError(f"{what} is not a valid polygon: {shapely.is_valid_reason(geom)}")
    if not geom.area > 0:
        raise PolygonError(f"{what} has no area")
    return geom


def _check_obstacles(obstacles: object) -> list[Polygon]:
    if isinstance(obstacles, BaseGeometry):
        obstacles = [obstacles]
    if not isinstance(obstacles, Iterable):
        raise ConfigError(
            f"obstacles must be a sequence of shapely Polygons; got {type(obstacles).__name__}"
        )
    out: list[Polygon] = []
    for index, geom in enumerate(obstacles):
        if isinstance(geom, MultiPolygon):
            if geom.is_empty:
                raise PolygonError(f"obstacle {index} is an empty MultiPolygon")
            if not geom.is_valid:
                raise PolygonError(
                    f"obstacle {index} is not a valid MultiPolygon: {shapely.is_valid_reason(geom)}"
                )
            out.extend(
                _check_polygon(g, f"obstacle {index} part {k}") for k, g in enumerate(geom.geoms)
            )
        else:
            out.append(_check_polygon(geom, f"obstacle {index}"))
    if not out:
        raise ConfigError("at least one obstacle polygon is needed to define escape")
    return out


def _check_pose(pose: object, what: str = "pose") -> np.ndarray:
    try:
        arr = np.asarray(pose, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{what} must be (x, y, theta) numbers; got {pose!r}") from exc
    if arr.shape != (3,):
        raise ConfigError(f"{what} must be (x, y, theta); got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise ConfigError(f"{what} must be finite; got {tuple(arr.tolist())}")
    return arr


def _positive(value: object, what: str) -> float:
    try:
        out = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{what} must be a positive number; got {value!r}") from exc
    if not (math.isfinite(out) and out > 0):
        raise ConfigError(f"{what} must be positive and finite; got {value!r}")
    return out


def _circumradius(part: Polygon) -> float:
    """Largest distance from the part origin to a vertex, meters (bounds every part point)."""
    coords = np.asarray(part.exterior.coords)
    return float(np.hypot(coords[:, 0], coords[:, 1]).max())


# --------------------------------------------------------------------------------------------
# Collision checking of placed part polygons


class _Collider:
    """Vectorized exact collision test of many part poses against fixed obstacles."""

    def __init__(self, part: Polygon, obstacles: list[Polygon]) -> None:
        geom_type, coords, offsets = shapely.to_ragged_array([part])
        self._type = geom_type
        self._coords = np.asarray(coords, dtype=np.float64)  # (k, 2): all rings, closed
        rings = np.asarray(offsets[0], dtype=np.int64)  # ring start offsets, (n_rings + 1,)
        self._k = len(self._coords)
        self._ring_starts = rings[:-1]
        self._n_ext = int(rings[1])  # exterior ring coordinates come first
        self._obstacles = np.array(obstacles, dtype=object)
        for geom in self._obstacles:
            shapely.prepare(geom)
        self._tree = shapely.STRtree(self._obstacles)
        self._bounds = shapely.bounds(self._obstacles)  # (n_obs, 4)
        # A point strictly inside the part: if it lies in a (closed) obstacle after placement,
        # the part interior meets the obstacle and the pose collides. A cheap exact shortcut.
        probe = part.representative_point()
        self._probe = (
            np.array([probe.x, probe.y]) if shapely.contains_properly(part, probe) else None
        )

    def collides(self, poses: np.ndarray) -> np.ndarray:
        """``(m,) bool``: whether each ``(m, 3)`` pose's placed part interior meets an obstacle."""
        poses = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
        out = np.zeros(len(poses), dtype=bool)
        for start in range(0, len(poses), _CHUNK):
            out[start : start + _CHUNK] = self._chunk(poses[start : start + _CHUNK])
        return out

    def _chunk(self, poses: np.ndarray) -> np.ndarray:
        m = len(poses)
        hit = np.zeros(m, dtype=bool)
        cos = np.cos(poses[:, 2])[:, None]
        sin = np.sin(poses[:, 2])[:, None]
        tx = poses[:, 0][:, None]
        ty = poses[:, 1][:, None]
        ex = self._coords[: self._n_ext, 0][None]
        ey = self._coords[: self._n_ext, 1][None]
        # Bounding boxes of the placed exterior rings, (m,) each.
        px = cos * ex - sin * ey + tx
        py = sin * ex + cos * ey + ty
        lo_x, hi_x = px.min(axis=1), px.max(axis=1)
        lo_y, hi_y = py.min(axis=1), py.max(axis=1)
        b = self._bounds
        # Strict overlap: boxes that only touch cannot hold overlapping interiors.
        near = (
            (lo_x[:, None] < b[None, :, 2])
            & (hi_x[:, None] > b[None, :, 0])
            & (lo_y[:, None] < b[None, :, 3])
            & (hi_y[:, None] > b[None, :, 1])
        )  # (m, n_obs)
        cand = np.flatnonzero(near.any(axis=1))
        if len(cand) == 0:
            return hit
        if self._probe is not None:
            qx = (cos[cand, 0] * self._probe[0] - sin[cand, 0] * self._probe[1]) + tx[cand, 0]
            qy = (sin[cand, 0] * self._probe[0] + cos[cand, 0] * self._probe[1]) + ty[cand, 0]
            inside = np.zeros(len(cand), dtype=bool)
            for j, geom in enumerate(self._obstacles):
                sel = near[cand, j] & ~inside
                if sel.any():
                    inside[sel] = shapely.intersects_xy(geom, qx[sel], qy[sel])
            hit[cand[inside]] = True
            cand = cand[~inside]
            if len(cand) == 0:
                return hit
        placed = self._place(poses[cand])
        pairs = self._tree.query(placed, predicate="intersects")  # (2, n_pairs)
        if pairs.shape[1]:
            touching = shapely.touches(self._obstacles[pairs[1]], placed[pairs[0]])
            hit[cand[pairs[0][~touching]]] = True
        return hit

    def _place(self, poses: np.ndarray) -> np.ndarray:
        """``(m,)`` object array of placed part polygons (all rings, holes included)."""
        m = len(poses)
        cos = np.cos(poses[:, 2])[:, None]
        sin = np.sin(poses[:, 2])[:, None]
        x, y = self._coords[:, 0][None], self._coords[:, 1][None]
        coords = np.empty((m, self._k, 2))
        coords[:, :, 0] = cos * x - sin * y + poses[:, 0][:, None]
        coords[:, :, 1] = sin * x + cos * y + poses[:, 1][:, None]
        n_rings = len(self._ring_starts)
        ring_offsets = np.empty(m * n_rings + 1, dtype=np.int64)
        ring_offsets[:-1] = (self._ring_starts[None] + self._k * np.arange(m)[:, None]).ravel()
        ring_offsets[-1] = self._k * m
        polygon_offsets = np.arange(m + 1, dtype=np.int64) * n_rings
        return shapely.from_ragged_array(
            self._type, coords.reshape(-1, 2), (ring_offsets, polygon_offsets)
        )


def poses_in_collision(
    part: Polygon, obstacles: Iterable[Polygon], poses: np.ndarray
) -> np.ndarray:
    """Exact collision test of many part poses.

    Parameters
    ----------
    part : shapely.Polygon
        The part in its own frame, meters.
    obstacles : sequence of shapely.Polygon
        Fixed obstacles, world frame, meters.
    poses : (m, 3) float
        Part poses ``(x, y, theta)``: meters, meters, radians (counter-clockwise), world frame.

    Returns
    -------
    (m,) bool
        True where the interior of the placed part meets an obstacle (touching is free).
    """
    part = _check_polygon(part, "part")
    obs = _check_obstacles(obstacles)
    arr = np.asarray(poses, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 3 or not np.isfinite(arr).all():
        raise ConfigError(f"poses must be a finite (m, 3) array; got shape {arr.shape}")
    return _Collider(part, obs).collides(arr)


# --------------------------------------------------------------------------------------------
# Bottleneck search


def _border_connected(mask: np.ndarray, start: tuple[int, int, int]) -> bool:
    """Whether ``start`` connects to the x/y border of ``mask`` (6-connected, theta periodic)."""
    labels, count = ndimage.label(mask, structure=_SIX)
    own = labels[start]
    if own == 0:
        return False
    comp = np.arange(count + 1)
    if mask.shape[2] > 1:
        a = labels[:, :, 0].ravel()
        b = labels[:, :, -1].ravel()
        sel = (a > 0) & (b > 0)
        if sel.any():
            links = sparse.coo_matrix(
                (np.ones(int(sel.sum()), dtype=np.int8), (a[sel], b[sel])),
                shape=(count + 1, count + 1),
            )
            _, comp = csgraph.connected_components(links, directed=False)
    border = np.concatenate(
        [labels[0].ravel(), labels[-1].ravel(), labels[:, 0].ravel(), labels[:, -1].ravel()]
    )
    border = border[border > 0]
    return bool(np.any(comp[border] == comp[own]))


def _border_path(mask: np.ndarray, start: tuple[int, int, int]) -> np.ndarray:
    """Fewest-step path in ``mask`` from ``start`` to the x/y border, ``(K, 3)`` int indices."""
    nx, ny, na = mask.shape
    ids = np.full(mask.shape, -1, dtype=np.int64)
    n = int(mask.sum())
    ids[mask] = np.arange(n)
    rows, cols = [], []
    for axis in range(3):
        lo = [slice(None)] * 3
        hi = [slice(None)] * 3
        lo[axis] = slice(None, -1)
        hi[axis] = slice(1, None)
        both = mask[tuple(lo)] & mask[tuple(hi)]
        rows.append(ids[tuple(lo)][both])
        cols.append(ids[tuple(hi)][both])
    if na > 2:
        both = mask[:, :, -1] & mask[:, :, 0]
        rows.append(ids[:, :, -1][both])
        cols.append(ids[:, :, 0][both])
    r = np.concatenate(rows)
    c = np.concatenate(cols)
    graph = sparse.csr_matrix((np.ones(len(r), dtype=np.int8), (r, c)), shape=(n, n))
    order, pred = csgraph.breadth_first_order(
        graph, int(ids[start]), directed=False, return_predecessors=True
    )
    ii, jj, kk = np.nonzero(mask)  # C order, same as ids
    on_border = (ii == 0) | (ii == nx - 1) | (jj == 0) | (jj == ny - 1)
    reached = order[on_border[order]]
    node = int(reached[0])  # BFS order: the nearest border node
    chain = [node]
    while pred[node] >= 0:
        node = int(pred[node])
        chain.append(node)
    chain.reverse()
    chain_arr = np.asarray(chain)
    return np.stack([ii[chain_arr], jj[chain_arr], kk[chain_arr]], axis=1)


# --------------------------------------------------------------------------------------------
# Public API


def grid_escape_energy(
    part: Polygon,
    obstacles: Iterable[Polygon],
    pose: np.ndarray | tuple[float, float, float],
    potential: Potential,
    *,
    resolution: float | None = None,
    angles: int = DEFAULT_ANGLES,
    margin: float | None = None,
    max_nodes: int = MAX_NODES,
) -> GridEscape:
    """Minimum escape energy of a part pose by bottleneck search over an SE(2) grid.

    The grid has ``x``, ``y`` steps of ``resolution`` over a square window centred on the
    obstacles' bounding-box centre that extends ``margin`` past their union bounds on every
    side (rounded outwards to whole cells), offset so that ``pose[:2]`` is a node, and
    ``angles`` periodic steps of ``theta`` starting at ``pose[2]``. Each node is exactly
    collision checked (interiors meet). Free nodes are joined along ``+-x, +-y, +-theta``; a
    free node on the window's x/y border counts as escaped, so a start on or beyond the border
    has escaped already (energy 0, no grid is built, ``nodes == 1``). The result
    is ``min over grid paths to an escaped node of max_node P(x, y) - P(pose)``, found exactly
    (for the grid graph) by bisection over the nodes' potential values, each step a
    connected-components labelling of the free nodes below a threshold.

    Parameters
    ----------
    part : shapely.Polygon
        The part in its own frame, meters, center of mass at the origin.
    obstacles : sequence of shapely.Polygon (or MultiPolygon)
        Fixed obstacles, world frame, meters.
    pose : (3,) float
        Start pose ``(x, y, theta)``: meters, meters, radians (counter-clockwise), world frame.
    potential : callable
        ``(..., 2)`` translations (meters, world frame) to ``(...)`` energies, e.g.
        ``dexnet.caging.potential.gravity()``.
    resolution : float, meters, optional
        Grid step in ``x`` and ``y``. Default: a quarter of the thinnest obstacle's width,
        estimated per obstacle as ``2 * area / perimeter`` (for a convex obstacle this lies
        between its inradius and its minimum width).
    angles : int
        Angle nodes over ``[0, 2 pi)``. Raised (up to :data:`MAX_ANGLES`, reported in
        ``notes``) so that one angle step moves no part point more than ``resolution``:
        ``angles >= 2 pi R / resolution`` with ``R`` the part's circumradius about its origin.
    margin : float, meters, optional
        How far the window extends past the obstacles' union bounds. Default
        ``R + 2 * resolution``, so a part on the border cannot touch any obstacle.
    max_nodes : int
        Refuse grids with more nodes than this (a guard against minutes-long calls).

    Returns
    -------
    GridEscape
        The energy (``math.inf`` when no grid path escapes), one optimal path and grid facts.

    Raises
    ------
    PolygonError
        The part or an obstacle is not a valid, finite, non-empty polygon with area.
    ConfigError
        Non-finite pose, bad ``resolution``/``angles``/``margin``, no obstacles, a potential that
        returns non-finite values or the wrong shape, or a grid above ``max_nodes``.
    PoseInCollisionError
        The start pose's part interior meets an obstacle.

    Notes
    -----
    The estimate is neither an upper nor a lower bound of the true value. Passages narrower
    than about one cell are missed, which *overestimates* the energy; a step between two free
    nodes is assumed free, so a part corner may cut through an obstacle corner by up to about
    one step's motion (``resolution``), which can *underestimate* it. Both errors are ``O(step)``
    when obstacles are at least a few cells thick, which the default resolution ensures.
    """
    t_start = time.perf_counter()
    part = _check_polygon(part, "part")
    obs = _check_obstacles(obstacles)
    q0 = _check_pose(pose)
    if isinstance(angles, bool) or not isinstance(angles, int | np.integer) or angles < 1:
        raise ConfigError(f"angles must be a positive integer; got {angles!r}")
    angles = int(angles)
    radius = _circumradius(part)
    notes: list[str] = []

    if resolution is None:
        widths = [2.0 * g.area / g.length for g in obs]
        res = min(widths) / 4.0
    else:
        res = _positive(resolution, "resolution")
    needed = math.ceil(2.0 * math.pi * radius / res)
    if angles < needed:
        raised = min(needed, MAX_ANGLES)
        notes.append(
            f"angles raised from {angles} to {raised} so one angle step moves part points "
            f"by at most {2 * math.pi * radius / raised:.3g} m (resolution {res:.3g} m)"
        )
        angles = raised
        if needed > MAX_ANGLES:
            notes.append(
                f"angles capped at {MAX_ANGLES}: one angle step still moves part points by "
                f"{2 * math.pi * radius / angles:.3g} m, more than the resolution {res:.3g} m"
            )
    if margin is None:
        pad = radius + 2.0 * res
    else:
        try:
            pad = float(margin)
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"margin must be a number of meters; got {margin!r}") from exc
        if not (math.isfinite(pad) and pad >= 0):
            raise ConfigError(f"margin must be finite and >= 0; got {margin!r}")

    # Window: a square around the obstacles, on a lattice through the start translation.
    minx, miny, maxx, maxy = shapely.total_bounds(np.array(obs, dtype=object))
    cx, cy = 0.5 * (minx + maxx), 0.5 * (miny + maxy)
    half = 0.5 * max(maxx - minx, maxy - miny) + pad
    i_lo = math.floor((cx - half - q0[0]) / res)
    i_hi = math.ceil((cx + half - q0[0]) / res)
    j_lo = math.floor((cy - half - q0[1]) / res)
    j_hi = math.ceil((cy + half - q0[1]) / res)
    outside = not (i_lo < 0 < i_hi and j_lo < 0 < j_hi)  # start on or beyond the border
    if outside:
        i_lo = i_hi = j_lo = j_hi = 0  # no search: the start itself has escaped
    xs = q0[0] + np.arange(i_lo, i_hi + 1) * res
    ys = q0[1] + np.arange(j_lo, j_hi + 1) * res
    step = 2.0 * math.pi / angles
    thetas = q0[2] + np.arange(1 if outside else angles) * step
    nx, ny = len(xs), len(ys)
    nodes = nx * ny * len(thetas)
    if nodes > max_nodes:
        raise ConfigError(
            f"the grid would have {nodes:,} nodes ({nx} x {ny} x {angles}) above max_nodes="
            f"{max_nodes:,}; pass a coarser resolution (now {res:.3g} m) or raise max_nodes"
        )
    start = (-i_lo, -j_lo, 0)  # xs[start[0]] == pose[0] exactly, likewise y and theta

    collider = _Collider(part, obs)
    if collider.collides(q0[None])[0]:
        placed = affinity.translate(
            affinity.rotate(part, q0[2], origin=(0.0, 0.0), use_radians=True),
            q0[0],
            q0[1],
        )
        culprits = [k for k, g in enumerate(obs) if g.intersects(placed) and not g.touches(placed)]
        raise PoseInCollisionError(
            f"start pose (x={float(q0[0])!r}, y={float(q0[1])!r}, theta={float(q0[2])!r}) puts "
            f"the part inside obstacle(s) {culprits}; an escape energy needs a collision-free "
            f"start (touching is allowed)"
        )

    xy = np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1)  # (nx, ny, 2)
    energy_grid = np.asarray(potential(xy), dtype=np.float64)
    if energy_grid.shape != (nx, ny):
        raise ConfigError(
            f"potential must map (..., 2) translations to (...) energies; got shape "
            f"{energy_grid.shape} for input {xy.shape}"
        )
    if not np.isfinite(energy_grid).all():
        raise ConfigError("potential returned non-finite energies on the grid")

    if outside:
        notes.append("the start lies on or beyond the window border: it has already escaped")
    free = np.empty((nx, ny, len(thetas)), dtype=bool)
    flat_xy = xy.reshape(-1, 2)
    for k, theta in enumerate(thetas):
        poses = np.column_stack([flat_xy, np.full(len(flat_xy), theta)])
        free[:, :, k] = ~collider.collides(poses).reshape(nx, ny)
    if not free[start]:  # same arithmetic as the check above; cannot happen
        raise PoseInCollisionError(f"start pose {tuple(q0.tolist())} collides on the grid")
    free_fraction = float(free.mean())

    def result(energy: float, path: np.ndarray) -> GridEscape:
        path = np.ascontiguousarray(path, dtype=np.float64).reshape(-1, 3)
        path.flags.writeable = False
        return GridEscape(
            energy=energy,
            path=path,
            resolution=res,
            angles=angles,
            nodes=nodes,
            free_fraction=free_fraction,
            seconds=time.perf_counter() - t_start,
            notes=tuple(notes),
        )

    e0 = energy_grid[start[:2]]
    if outside:
        return result(0.0, q0[None])
    if not _border_connected(free, start):
        return result(math.inf, np.empty((0, 3)))

    # Bottleneck value = the least node potential tau at which start and border connect
    # among free nodes with P <= tau; connectivity is monotone in tau, so bisect.
    levels = np.unique(energy_grid[free.any(axis=2) & (energy_grid >= e0)])
    lo, hi = 0, len(levels) - 1  # invariant: connected at levels[hi]
    while lo < hi:
        mid = (lo + hi) // 2
        if _border_connected(free & (energy_grid <= levels[mid])[:, :, None], start):
            hi = mid
        else:
            lo = mid + 1
    tau = levels[hi]
    idx = _border_path(free & (energy_grid <= tau)[:, :, None], start)
    dk = np.diff(idx[:, 2])
    dk = ((dk + 1) % angles) - 1 if angles > 2 else dk  # wrap-around steps are single steps
    path = np.column_stack(
        [xs[idx[:, 0]], ys[idx[:, 1]], q0[2] + step * np.concatenate([[0], np.cumsum(dk)])]
    )
    path[0] = q0
    return result(float(tau - e0), path)


def path_is_free(
    part: Polygon,
    obstacles: Iterable[Polygon],
    path: np.ndarray,
    *,
    max_step: float = DEFAULT_MAX_STEP,
) -> bool:
    """Whether a path of part poses is collision free, checked densely.

    Consecutive poses are joined by linear interpolation in ``(x, y, theta)`` exactly as given
    (no angle wrapping: ``0 -> 3 pi / 2`` turns three quarters counter-clockwise), sampled so no
    part point moves more than ``max_step`` between checks (a point at distance ``r`` from the
    part origin moves at most ``|d(x, y)| + r |d theta|``). Every sample, the given poses
    included, must be free (touching is free).

    Parameters
    ----------
    part : shapely.Polygon
        The part in its own frame, meters.
    obstacles : sequence of shapely.Polygon
        Fixed obstacles, world frame, meters.
    path : (K, 3) float
        Poses ``(x, y, theta)``: meters, meters, radians (counter-clockwise), world frame;
        ``K >= 1``.
    max_step : float, meters
        Largest motion of any part point between two checked samples.

    Returns
    -------
    bool
        True if no sample collides. Penetrations shallower than about ``max_step`` between
        samples can go unseen.
    """
    part = _check_polygon(part, "part")
    obs = _check_obstacles(obstacles)
    step = _positive(max_step, "max_step")
    arr = np.asarray(path, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 3 or len(arr) == 0:
        raise ConfigError(f"path must be a (K, 3) array of poses with K >= 1; got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ConfigError("path has non-finite poses")
    radius = _circumradius(part)
    delta = np.diff(arr, axis=0)
    motion = np.hypot(delta[:, 0], delta[:, 1]) + radius * np.abs(delta[:, 2])
    counts = np.maximum(np.ceil(motion / step).astype(np.int64), 1)
    # Segment s contributes samples arr[s] + (t / counts[s]) * delta[s], t = 0 .. counts[s] - 1.
    seg = np.repeat(np.arange(len(delta)), counts)
    offsets = np.arange(len(seg)) - np.repeat(np.cumsum(counts) - counts, counts)
    frac = offsets / np.repeat(counts, counts)
    samples = np.vstack([arr[seg] + frac[:, None] * delta[seg], arr[-1:]])
    return not bool(_Collider(part, obs).collides(samples).any())
