"""Grasp features for similarity (thesis 3.3.1, 3.4.1): grasp parameters and contact depthmaps.

For a parallel-jaw grasp u = (p, v) on an object with center of mass z, closed on the mesh at
contacts c₁, c₂:

- φ₁ = (p, v, ‖ρ₁‖, ‖ρ₂‖): center (m), axis, and moment-arm norms ρᵢ = cᵢ − z (m), object
  frame. v and −v are one grasp; we orient v so that its largest-magnitude component is
  positive, and c₁ is the contact on the −v side, so the two contacts have a fixed order.
- φ₂ = (∇d₁, ∇d₂): at each contact an m × m depthmap of the surface, orthogonally projected
  onto a square grid of side ``width`` centred at cᵢ, along the direction the jaw closes (+v
  at c₁, −v at c₂: ``projection="axis"``, the thesis's Fig. 3.2 "rendered along the grasp
  axis" and the original code's contact direction) or along aᵢ = z − cᵢ toward the center of
  mass (``"center_of_mass"``, the thesis's text in 3.3.1). Along the axis, the gradient at
  the window's center is the tangent of the angle between the surface normal and the jaw's
  closing direction, the quantity force closure turns on; toward the center of mass it is
  not (the axis does not enter the map). The grid's in-plane axes are the directions of
  largest and smallest variation of the depth (eigenvectors of the structure tensor of a
  first, finer map, weighted within the window's inscribed circle; Fig. 3.2: "oriented by
  the directions of maximum variation in the depthmap") and each axis's sign makes depth
  grow along it, so the map is invariant to rotations about the projection direction (force
  closure depends only on cᵢ and its normal). The thesis orients by the weighted covariance
  of the 3D points [149]; on a patch sampled on a grid that covariance is isotropic in the
  plane but for the mean slope (a cylinder's top would not orient at all), the structure
  tensor orients by curvature as well. The feature is the map's x and y gradients (depth /
  m, dimensionless), as the thesis.

Depth is measured along the projection direction from the contact (positive: into the
object); a grid ray that misses the object takes the largest depth the window saw.

:meth:`GraspFeatures.tilts` summarizes φ₂ without its in-plane orientation: the sorted
gradient magnitudes of each map's central window, the contacts ordered by their steepest
pixel, so that neither the structure tensor's axes nor the contacts' order (which swaps for
near-symmetric axes) enter a distance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dexnet.errors import ConfigError, GeometryError
from dexnet.geometry.mesh_rays import caster_for
from dexnet.quality import close_grasps

__all__ = ["PROJECTIONS", "GraspFeatures", "contact_depthmaps", "grasp_features"]

#: Depthmap pixels per side (thesis: m × m, m not given).
PATCH_SIZE = 11
#: Depthmap side, m: the diameter of the finger pad (2 × the 0.01 m pad radius).
PATCH_WIDTH = 0.02
#: Pixels per side of the first, finer map that orients the window.
_ORIENTATION_SIZE = 15
#: Rays start this far in front of the contact (outside the local surface), m.
_RAY_BACKOFF = 0.02
#: Directions a contact's depthmap is projected along (module docstring).
PROJECTIONS = ("axis", "center_of_mass")


@dataclass(frozen=True)
class GraspFeatures:
    """Features of K grasps on one object.

    Attributes
    ----------
    params : (K, 8) float64
        φ₁: center (3, m), oriented axis (3), ‖ρ₁‖, ‖ρ₂‖ (m), object frame.
    depthmaps : (K, 2, m, m) float
        Per contact (c₁, c₂), its m × m depthmap, m (rows follow the minor axis).
    found : (K,) bool
        Both jaws met the object at the nominal pose (otherwise the row is zeros).
    width : float
        Side of the depthmaps' window, m.
    """

    params: np.ndarray
    depthmaps: np.ndarray
    found: np.ndarray
    width: float = PATCH_WIDTH

    def __len__(self) -> int:
        return len(self.params)

    @property
    def gradients(self) -> np.ndarray:
        """(K, 2, 2, m, m) float64 φ₂: per contact, the x and y gradients of its depthmap."""
        maps = np.asarray(self.depthmaps, dtype=np.float64)
        step = self.width / (maps.shape[-1] - 1)
        gy, gx = np.gradient(maps, step, axis=(2, 3))
        return np.stack([gx, gy], axis=2)

    def tilts(self, window: int = 5) -> np.ndarray:
        """(K, 2 window²) float64: the central window's gradient magnitudes, per contact sorted.

        Contacts are ordered by their largest magnitude (smaller first), so the row is
        invariant to rotating a map about its projection direction and to swapping c₁, c₂.
        Along the grasp axis a magnitude is the tangent of the surface's tilt from the axis.

        Raises
        ------
        ConfigError
            If ``window`` is not in 1..m or its parity differs from m's.
        """
        m = self.depthmaps.shape[-1]
        if not 1 <= window <= m or window % 2 != m % 2:
            raise ConfigError(
                f"tilt window must be 1..{m} pixels with the parity of {m}, got {window}"
            )
        lo = (m - window) // 2
        g = self.gradients[..., lo : lo + window, lo : lo + window]  # (K, 2, 2, w, w)
        magnitude = np.hypot(g[:, :, 0], g[:, :, 1]).reshape(len(self), 2, -1)
        magnitude = np.sort(magnitude, axis=2)
        order = np.argsort(magnitude[:, :, -1], axis=1, kind="stable")
        return np.take_along_axis(magnitude, order[:, :, None], axis=1).reshape(len(self), -1)

    def subset(self, index) -> GraspFeatures:
        """The features of the grasps ``index`` (a mask or indices)."""
        return GraspFeatures(
            self.params[index], self.depthmaps[index], self.found[index], self.width
        )


def grasp_features(
    obj,
    grasps,
    gripper,
    size: int = PATCH_SIZE,
    width: float = PATCH_WIDTH,
    projection: str = "axis",
) -> GraspFeatures:
    """φ₁ and φ₂ of parallel-jaw grasps on ``obj`` (see the module docstring).

    Parameters
    ----------
    obj : GraspableObject
    grasps : sequence of ParallelJawGrasp
        Object frame.
    gripper : ParallelJawGripper
        Closes the jaws to find the contacts.
    size : int
        Depthmap pixels per side.
    width : float
        Depthmap side, m.
    projection : str
        One of :data:`PROJECTIONS`: project each depthmap along the jaw's closing direction
        (``"axis"``) or toward the center of mass.

    Returns
    -------
    GraspFeatures
        K rows in the order of ``grasps``; rows whose jaws missed are zeros.

    Raises
    ------
    ConfigError
        If ``projection`` is not one of :data:`PROJECTIONS`.
    """
    if projection not in PROJECTIONS:
        raise ConfigError(f"unknown depthmap projection {projection!r}; expected {PROJECTIONS}")
    grasps = list(grasps)
    K = len(grasps)
    if K == 0:
        return GraspFeatures(
            np.zeros((0, 8)), np.zeros((0, 2, size, size)), np.zeros(0, bool), width
        )
    centers = np.array([g.center for g in grasps], dtype=np.float64)
    axes = np.array([g.axis for g in grasps], dtype=np.float64)
    flip = axes[np.arange(K), np.abs(axes).argmax(axis=1)] < 0
    axes[flip] *= -1
    widths = np.array([g.width for g in grasps], dtype=np.float64)
    closed = close_grasps(obj, gripper, centers, axes, widths)
    found = np.asarray(closed.found, dtype=bool)
    points = np.where(found[:, None, None], closed.points, 0.0)  # (K, 2, 3)
    # close_grasps' first contact closes along +axis, i.e. sits on the -axis side
    first_on_minus = np.einsum("kj,kj->k", points[:, 1] - points[:, 0], axes) >= 0
    points = np.where(first_on_minus[:, None, None], points, points[:, ::-1])
    com = np.asarray(obj.center_of_mass, dtype=np.float64)
    arms = np.linalg.norm(points - com, axis=2)
    params = np.concatenate([centers, axes, arms], axis=1)
    params[~found] = 0.0
    # c₁ (on the -v side) is closed on along +v, c₂ along -v
    directions = np.stack([axes, -axes], axis=1).reshape(-1, 3) if projection == "axis" else None
    maps = contact_depthmaps(obj, points.reshape(-1, 3), size, width, directions)
    maps = maps.reshape(K, 2, size, size)
    maps[~found] = 0.0
    return GraspFeatures(params=params, depthmaps=maps, found=found, width=width)


def contact_depthmaps(
    obj,
    contacts: np.ndarray,
    size: int = PATCH_SIZE,
    width: float = PATCH_WIDTH,
    directions: np.ndarray | None = None,
) -> np.ndarray:
    """(B, m, m) float64 depthmaps (m) at surface points, rotation-invariant about their direction.

    Parameters
    ----------
    obj : GraspableObject
    contacts : (B, 3) float
        Points on the surface, m, object frame.
    size, width
        Pixels per side and side length (m) of the window.
    directions : (B, 3) float, optional
        Projection directions into the surface, object frame (normalized here); default
        toward the center of mass, aᵢ = z − cᵢ.

    Raises
    ------
    GeometryError
        If ``directions`` does not have the shape of ``contacts``.
    """
    contacts = np.asarray(contacts, dtype=np.float64).reshape(-1, 3)
    B = len(contacts)
    if directions is None:
        toward = np.asarray(obj.center_of_mass, dtype=np.float64) - contacts
    else:
        toward = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
        if toward.shape != contacts.shape:
            raise GeometryError(
                f"directions must be ({B}, 3) like the contacts, got {toward.shape}"
            )
    norm = np.linalg.norm(toward, axis=1, keepdims=True)
    toward = np.where(norm > 1e-9, toward / np.maximum(norm, 1e-12), [0.0, 0.0, 1.0])
    u, w = _perpendicular_pair(toward)
    caster = caster_for(obj)
    fine = np.linspace(-0.5 * width, 0.5 * width, _ORIENTATION_SIZE)
    su, sw = np.meshgrid(fine, fine, indexing="xy")  # (m, m): rows follow w, columns u
    depth = _cast(caster, contacts, toward, u, w, su, sw)
    u, w = _principal_axes(contacts, toward, u, w, depth, su, sw, width)
    grid = np.linspace(-0.5 * width, 0.5 * width, size)
    su, sw = np.meshgrid(grid, grid, indexing="xy")
    depth = _cast(caster, contacts, toward, u, w, su, sw)
    return _fill_misses(depth).reshape(B, size, size)


def _perpendicular_pair(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors (B, 3) completing each row of ``a`` to an orthonormal frame."""
    helper = np.where(np.abs(a[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    u = np.cross(a, helper)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    return u, np.cross(a, u)


def _cast(caster, contacts, toward, u, w, su, sw):
    """Depths (B, m²) along ``toward`` on the (u, w) grid, m; NaN for misses."""
    B, n = len(contacts), su.size
    offsets = su.reshape(1, n, 1) * u[:, None] + sw.reshape(1, n, 1) * w[:, None]
    origins = contacts[:, None] + offsets - _RAY_BACKOFF * toward[:, None]
    directions = np.broadcast_to(toward[:, None], (B, n, 3))
    distance, _, _ = caster.first_hit(origins.reshape(-1, 3), directions.reshape(-1, 3))
    distance = distance.reshape(B, n)
    return np.where(np.isfinite(distance), distance - _RAY_BACKOFF, np.nan)


def _principal_axes(contacts, toward, u, w, depth, su, sw, width):
    """In-plane axes along the depthmap's largest variation, signed so depth grows along them.

    The variation is the structure tensor Σ w ∇d ∇dᵀ of the first map (cast on the arbitrary
    frame u, w), with weights falling linearly to 0 at the inscribed circle of the window, so
    that the window the axes come from does not turn with the grid.
    """
    B, m = len(contacts), su.shape[0]
    ok = np.isfinite(depth)
    d = _fill_misses(depth).reshape(B, m, m)
    step = width / (m - 1)
    gw, gu = np.gradient(d, step, axis=(1, 2))  # rows follow w, columns u
    radius = np.hypot(su, sw).reshape(1, -1)
    weights = np.where(ok, np.clip(0.5 * width - radius, 0.0, None), 0.0)  # (B, m²)
    gu, gw = gu.reshape(B, -1), gw.reshape(B, -1)
    tensor = np.stack(
        [
            np.stack([(weights * gu * gu).sum(1), (weights * gu * gw).sum(1)], -1),
            np.stack([(weights * gu * gw).sum(1), (weights * gw * gw).sum(1)], -1),
        ],
        axis=1,
    )
    _, vectors = np.linalg.eigh(tensor)
    major = vectors[:, 0, 1:2] * u + vectors[:, 1, 1:2] * w
    minor = np.cross(toward, major)
    centred = np.where(ok, d.reshape(B, -1), 0.0)
    centred = centred - (weights * centred).sum(1, keepdims=True) / np.maximum(
        weights.sum(1, keepdims=True), 1e-12
    )
    offsets = su.reshape(1, -1, 1) * u[:, None] + sw.reshape(1, -1, 1) * w[:, None]
    for axis in (major, minor):
        coordinate = np.einsum("bni,bi->bn", offsets, axis)
        sign = np.where((weights * centred * coordinate).sum(axis=1) < 0, -1.0, 1.0)
        axis *= sign[:, None]
    return major, minor


def _fill_misses(depth: np.ndarray) -> np.ndarray:
    """Replace NaN (missed rays) by the largest depth of the same window (0 if all missed)."""
    far = np.nanmax(np.where(np.isfinite(depth), depth, -np.inf), axis=1, keepdims=True)
    far = np.where(np.isfinite(far), far, 0.0)
    return np.where(np.isfinite(depth), depth, far)
