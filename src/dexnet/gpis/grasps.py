"""Planar parallel-jaw grasps on sampled SDFs: contacts, 2D force closure, P_F (thesis [94]).

A planar grasp is a center c (2,) m, an axis angle θ (rad; axis v = (cos θ, sin θ)) and an
opening w (m): the jaws start at c ∓ (w/2) v and close along ±v. On each sampled SDF the
line between them is sampled every ``step`` cells; jaw 1 stops at the first sample with
f ≤ 0 from its end, jaw 2 at the first from the other end, each contact refined by linear
interpolation of f between the last outside and first inside sample. A jaw that starts
inside the object (it is wider than the opening) or a line that never enters it gives no
grasp. Normals are the normalized SDF gradient (central differences on the grid, bilinear
at the contact), outward.

Two soft point contacts in the plane are in force closure with friction μ iff the line
between them lies in both friction cones (Nguyen): the angle between the contact line and
each inward normal is at most atan μ. P_F over S shape samples is their mean, with the
binomial standard error √(P(1 − P)/S).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dexnet.errors import GeometryError
from dexnet.gpis.grid import SdfGrid
from dexnet.grasps import InvalidGraspError

__all__ = [
    "GPISGraspArms",
    "PlanarGrasps",
    "antipodal_planar_grasps",
    "force_closure_2d",
    "grasp_probability",
]


@dataclass(frozen=True)
class PlanarGrasps:
    """G planar parallel-jaw grasps: centers (G, 2) m, angles (G,) rad, opening (m).

    Raises
    ------
    InvalidGraspError
        If the numbers of centers and angles differ or the opening is not positive.
    """

    centers: np.ndarray
    angles: np.ndarray
    width: float

    def __post_init__(self):
        c = np.asarray(self.centers, dtype=np.float64).reshape(-1, 2)
        a = np.asarray(self.angles, dtype=np.float64).reshape(-1)
        if len(c) != len(a):
            raise InvalidGraspError(f"{len(c)} centers but {len(a)} angles")
        if not self.width > 0:
            raise InvalidGraspError(f"the opening must be positive, got {self.width}")
        object.__setattr__(self, "centers", c)
        object.__setattr__(self, "angles", a)

    def __len__(self) -> int:
        return len(self.centers)

    @property
    def axes(self) -> np.ndarray:
        """(G, 2) unit axes."""
        return np.stack([np.cos(self.angles), np.sin(self.angles)], axis=1)

    def endpoints(self) -> tuple[np.ndarray, np.ndarray]:
        """The jaws' start points, (G, 2) each."""
        half = 0.5 * self.width * self.axes
        return self.centers - half, self.centers + half


def force_closure_2d(samples, grid: SdfGrid, grasps: PlanarGrasps, friction: float = 0.5, step=0.5):
    """(S, G) bool: each grasp in force closure on each sampled SDF (module docstring).

    Parameters
    ----------
    samples : (S, M²) float
        SDFs on ``grid``, m.
    grid : SdfGrid
    grasps : PlanarGrasps
    friction : float
        μ.
    step : float
        Line sampling step, in cells.
    """
    samples = np.atleast_2d(np.asarray(samples, dtype=np.float64))
    S, G = len(samples), len(grasps)
    start, stop = grasps.endpoints()
    L = max(int(np.ceil(grasps.width / (step * grid.cell))) + 1, 3)
    t = np.linspace(0.0, 1.0, L)
    line = start[:, None, :] + t[None, :, None] * (stop - start)[:, None, :]  # (G, L, 2)
    f = grid.interpolate(samples, line.reshape(-1, 2)).reshape(S, G, L)
    inside = f <= 0
    any_inside = inside.any(axis=2)
    first = np.argmax(inside, axis=2)  # jaw 1: first inside sample from the start
    last = L - 1 - np.argmax(inside[:, :, ::-1], axis=2)  # jaw 2: first from the stop
    valid = any_inside & (first > 0) & (last < L - 1)
    first_c, last_c = np.clip(first, 1, L - 1), np.clip(last, 0, L - 2)

    def crossing(outside, inner):
        fo = np.take_along_axis(f, outside[..., None], 2)[..., 0]
        fi = np.take_along_axis(f, inner[..., None], 2)[..., 0]
        s = np.clip(fo / np.where(fo - fi > 0, fo - fi, 1.0), 0.0, 1.0)
        tt = t[outside] + s * (t[inner] - t[outside])
        return start[None] + tt[..., None] * (stop - start)[None]  # (S, G, 2)

    p1 = crossing(first_c - 1, first_c)
    p2 = crossing(last_c + 1, last_c)
    gradient = grid.gradients(samples)  # (S, M², 2)
    n1 = np.stack([grid.interpolate(gradient[..., k], p1) for k in range(2)], axis=-1)
    n2 = np.stack([grid.interpolate(gradient[..., k], p2) for k in range(2)], axis=-1)
    d = p2 - p1
    length = np.linalg.norm(d, axis=-1)
    d = d / np.maximum(length, 1e-12)[..., None]
    cos_cone = np.cos(np.arctan(friction))

    def in_cone(force, normal):  # force along the inward normal −n within the cone
        norm = np.linalg.norm(normal, axis=-1)
        cos = -np.sum(force * normal, axis=-1) / np.maximum(norm, 1e-12)
        return (norm > 1e-12) & (cos >= cos_cone - 1e-12)

    closed = in_cone(d, n1) & in_cone(-d, n2)
    return valid & (length > 1e-9) & closed


def grasp_probability(samples, grid: SdfGrid, grasps: PlanarGrasps, friction: float = 0.5):
    """P_F over the S shape samples and its binomial standard error.

    Parameters
    ----------
    samples : (S, M²) float
        SDFs on ``grid``, meters.
    grid : SdfGrid
        The grid the samples live on.
    grasps : PlanarGrasps
        G grasps, meters and radians, in the grid's frame.
    friction : float
        Coulomb friction coefficient μ (dimensionless).

    Returns
    -------
    probability : (G,) float64
        Fraction of samples on which each grasp is in force closure.
    standard_error : (G,) float64
        ``√(P (1 − P) / S)``.
    """
    fc = force_closure_2d(samples, grid, grasps, friction)
    p = fc.mean(axis=0)
    return p, np.sqrt(p * (1 - p) / fc.shape[0])


class GPISGraspArms:
    """Bandit arms: a pull of grasp j is force closure on the next GPIS shape sample.

    Shapes are drawn in blocks of ``block`` from the posterior and every grasp is evaluated
    on each, so grasp j's t-th pull is its force closure on shape t: pulls of one arm are
    independent Bernoulli(P_F) draws, and different arms see the same shapes (common random
    numbers). Drop-in for :class:`~dexnet.mab.rewards.ForceClosureArms` in
    :func:`~dexnet.mab.bandit.run_bandit`.
    """

    def __init__(self, gpis, grid: SdfGrid, grasps: PlanarGrasps, rng, friction=0.5, block=64):
        self.gpis, self.grid, self.grasps = gpis, grid, grasps
        self.rng, self.friction, self.block = rng, float(friction), int(block)
        self._outcomes = np.zeros((0, len(grasps)), dtype=bool)
        self._pulls = np.zeros(len(grasps), dtype=np.int64)
        self._points = grid.points()

    def __len__(self) -> int:
        return len(self.grasps)

    def pull(self, arm: int) -> int:
        """One reward draw of grasp ``arm``: 1 if in force closure on its next shape sample."""
        t = self._pulls[arm]
        while t >= len(self._outcomes):
            shapes = self.gpis.sample(self._points, self.block, self.rng)
            more = force_closure_2d(shapes, self.grid, self.grasps, self.friction)
            self._outcomes = np.concatenate([self._outcomes, more])
        self._pulls[arm] += 1
        return int(self._outcomes[t, arm])


def antipodal_planar_grasps(
    gpis, grid: SdfGrid, count: int, width: float, rng, friction: float = 0.5, tries: int = 20
) -> PlanarGrasps:
    """Up to ``count`` planar grasps antipodal on the GPIS's mean shape (the 2D sampler).

    A first contact is drawn on the mean SDF's zero level set (sign changes between grid
    neighbours, linearly interpolated); the closing direction is its inward normal turned by
    a uniform angle within the friction cone; the second contact is where that line leaves
    the mean shape, within the opening. Kept: pairs whose grasp is in force closure on the
    mean and that fit in ``width``, at most one per first contact.

    Parameters
    ----------
    gpis : GPIS
        The shape distribution; only its posterior mean and its gradient are used.
    grid : SdfGrid
        Where the mean's zero level set is searched, meters, in the GPIS's frame.
    count : int
        Largest number of grasps returned.
    width : float
        Opening of every grasp, meters.
    rng : numpy.random.Generator
        Draws the first contacts and the turns within the friction cone.
    friction : float
        Coulomb friction coefficient μ (dimensionless); sets the cone half-angle atan μ.
    tries : int
        First contacts drawn per wanted grasp: ``min(count * tries, boundary points)`` are
        drawn from the boundary points, with replacement.

    Returns
    -------
    PlanarGrasps
        Up to ``count`` grasps in force closure on the mean shape, in the grid's frame.

    Raises
    ------
    GeometryError
        If the mean SDF does not change sign on the grid (no surface to grasp).
    """
    M = grid.size
    mean = gpis.mean(grid.points()).reshape(M, M)
    xy = grid.points().reshape(M, M, 2)
    crossings = []
    for a, b, fa, fb in (
        (xy[:, :-1], xy[:, 1:], mean[:, :-1], mean[:, 1:]),
        (xy[:-1], xy[1:], mean[:-1], mean[1:]),
    ):
        change = (fa > 0) != (fb > 0)
        t = (fa / np.where(fa - fb != 0, fa - fb, 1.0))[change]
        crossings.append(a[change] + t[:, None] * (b[change] - a[change]))
    boundary = np.concatenate(crossings)
    if len(boundary) == 0:
        raise GeometryError(
            "the GPIS mean has no zero level set on this grid (mean SDF in "
            f"[{mean.min():.3g}, {mean.max():.3g}] m on {M} × {M} cells of {grid.cell:g} m)"
        )
    first = boundary[rng.choice(len(boundary), size=min(len(boundary), count * tries))]
    normal = gpis.gradient(first)
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-12)
    turn = rng.uniform(-np.arctan(friction), np.arctan(friction), len(first))
    inward = -normal
    c, s = np.cos(turn), np.sin(turn)
    d = np.stack([c * inward[:, 0] - s * inward[:, 1], s * inward[:, 0] + c * inward[:, 1]], 1)
    steps = np.arange(1, int(np.ceil(width / (0.5 * grid.cell))) + 1) * 0.5 * grid.cell
    line = first[:, None] + steps[None, :, None] * d[:, None]  # (n, L, 2)
    values = grid.interpolate(mean.reshape(1, -1), line.reshape(-1, 2)).reshape(len(first), -1)
    outside = (values > 0) & grid.inside(line)
    leaves = outside.any(axis=1) & ~outside[:, 0]
    exit_step = steps[np.argmax(outside, axis=1)]
    span = exit_step + grid.cell  # the opening must clear both contacts
    keep = leaves & (span < width)
    centers = first[keep] + 0.5 * exit_step[keep, None] * d[keep]
    angles = np.arctan2(d[keep, 1], d[keep, 0])
    candidates = PlanarGrasps(centers, angles, width)
    closed = force_closure_2d(mean.reshape(1, -1), grid, candidates, friction)[0]
    chosen = np.flatnonzero(closed)[:count]
    return PlanarGrasps(centers[chosen], angles[chosen], width)
