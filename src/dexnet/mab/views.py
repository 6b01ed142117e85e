"""Multi-view depth renders of one object for the shape embedding (thesis 3.3.2).

C = 50 perspective views toward the object's center: 5 azimuths (δθ = 2π/5) × 5 polar
angles × 2 radii (r = R and 2R, R the largest bounding-box extent), as the thesis's grid of
2π/5 increments on viewing spheres of radii R and 2R. The thesis's polar step of 2π/5 over a
full circle revisits views; we take the 5 polar angles (k + ½)·π/5, k = 0..4, which cover the
sphere from top to bottom once. Each view's field of view just holds the bounding sphere.

Pixels hold the object's nearness in [0, 1] (1: the bounding sphere's near side, 0: its far
side) and 0 on the background, the depth analogue of the thesis's renders on a white
background. Rendering is exact ray casting (Embree through :mod:`dexnet.geometry.mesh_rays`).
"""

from __future__ import annotations

import numpy as np

from dexnet.geometry.mesh_rays import caster_for

__all__ = ["NUM_VIEWS", "VIEW_SIZE", "render_views", "view_positions"]

#: Views per object (thesis: C = 50).
NUM_VIEWS = 50
#: Pixels per side of a view.
VIEW_SIZE = 48


def view_positions(R: float) -> np.ndarray:
    """(50, 3) float64 camera centers (m, object frame) for largest extent ``R``."""
    theta = 2.0 * np.pi * np.arange(5) / 5
    phi = (np.arange(5) + 0.5) * np.pi / 5
    directions = np.array(
        [[np.sin(p) * np.cos(t), np.sin(p) * np.sin(t), np.cos(p)] for p in phi for t in theta]
    )
    return np.concatenate([R * directions, 2.0 * R * directions])


def render_views(obj, size: int = VIEW_SIZE) -> np.ndarray:
    """(50, size, size) float32 nearness images of ``obj`` (module docstring).

    Parameters
    ----------
    obj : GraspableObject
        Mesh in meters; views look at the bounding-box center.
    size : int
        Pixels per side.
    """
    mesh = obj.mesh
    low, high = mesh.bounds
    center = 0.5 * (low + high)
    R = float((high - low).max())
    rho = 0.5 * float(np.linalg.norm(high - low))  # bounding-sphere radius
    positions = center + view_positions(R)
    images = np.zeros((len(positions), size, size), dtype=np.float32)
    caster = caster_for(obj)
    grid = np.linspace(-1.0, 1.0, size)
    gx, gy = np.meshgrid(grid, -grid, indexing="xy")
    for i, eye in enumerate(positions):
        forward = center - eye
        distance = float(np.linalg.norm(forward))
        forward /= distance
        helper = np.array([0.0, 0.0, 1.0]) if abs(forward[2]) < 0.9 else np.array([1.0, 0, 0])
        right = np.cross(forward, helper)
        right /= np.linalg.norm(right)
        up = np.cross(right, forward)
        half = np.tan(np.arcsin(min(rho / distance, 0.999)))  # half field of view, tangent
        rays = forward + half * (gx[..., None] * right + gy[..., None] * up)
        rays /= np.linalg.norm(rays, axis=-1, keepdims=True)
        rays = rays.reshape(-1, 3)
        hit, _, _ = caster.first_hit(np.broadcast_to(eye, rays.shape), rays)
        depth = hit * (rays @ forward)  # along the optical axis
        near = np.clip((distance + rho - depth) / (2.0 * rho), 0.0, 1.0)
        images[i] = np.where(np.isfinite(hit), near, 0.0).reshape(size, size)
    return images
