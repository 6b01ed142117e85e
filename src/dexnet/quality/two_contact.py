"""Force closure of two soft-finger contacts, mostly without a hull: Nguyen's line-in-cones test.

When the line joining two contacts lies strictly inside both friction cones the grasp is in
force closure (Nguyen 1988; thesis 2.3 cites the force-closure literature [108]): squeezing
along the line gives internal force, the cones' interiors give every force and every torque
perpendicular to the line, and the contacts' torsion gives the torque about it. For the
discretized cones of :func:`dexnet.contacts.wrench_basis` (l-facet pyramids) "inside" is
inside the pyramid. The condition is sufficient, not necessary: with the soft fingers' pure
torsion columns the hull test of :func:`dexnet.quality.force_closure` also closes a thin band
of grasps whose line is inside the continuous cone but just outside a pyramid (a tangential
internal force's torque cancelled by the two torsions; ~2 % of random near-antipodal pairs).
A line outside a continuous cone voids the grasp in both (the finger slips).

:func:`antipodal_force_closure` is the ``force_closure`` metric computed that way: the line
test decides every grasp it can (O(l) numpy work) and the hull decides the band (≈ 0.5 ms a
Qhull), so the values equal the hull metric's (tests compare them on thousands of random
contact pairs and on perturbed grasps of real meshes) at ~1/20 of the cost.

It needs both contacts on one line with the closing directions (the parallel jaw's
``"point"`` finger model, where each jaw's contact lies on the grasp axis).
"""

from __future__ import annotations

import numpy as np

from dexnet.contacts import DEFAULT_CONTACT_MODEL, ContactModel, tangent_frames

__all__ = ["antipodal_force_closure", "force_closure_two_contacts"]

#: Margin (in tan of the cone angle) below which the line counts as on a cone's face: the
#: hull test's boundary tolerance, 1e-9 in wrench depth, is of this order.
_STRICT = 1e-9


def _inside_pyramid(direction, inward, mu, num_facets, convention) -> np.ndarray:
    """(B,) bool: unit ``direction`` (B, 3) strictly inside the l-facet pyramid at ``inward``."""
    along = np.einsum("bi,bi->b", direction, inward)
    t1, t2 = tangent_frames(inward, convention)
    with np.errstate(divide="ignore", invalid="ignore"):
        x = np.einsum("bi,bi->b", direction, t1) / along
        y = np.einsum("bi,bi->b", direction, t2) / along
    # the pyramid's cross-section at unit depth: the regular l-gon with vertices at angles
    # θ_j = 2πj / l on the circle of radius μ; edge j's outward normal is at θ_j + π / l
    theta = 2.0 * np.pi * (np.arange(num_facets) + 0.5) / num_facets
    reach = x[:, None] * np.cos(theta) + y[:, None] * np.sin(theta)  # (B, l)
    apothem = mu * np.cos(np.pi / num_facets)
    inside = (reach < apothem[:, None] - _STRICT).all(axis=1)
    return (along > 0) & inside & (mu > 0)


def force_closure_two_contacts(
    points: np.ndarray,
    normals: np.ndarray,
    friction_coef: np.ndarray | float = 0.5,
    closing_directions: np.ndarray | None = None,
    contact_model: ContactModel | None = None,
) -> np.ndarray:
    """(B,) bool force closure of B two-contact soft-finger grasps.

    Parameters
    ----------
    points : (B, 2, 3) float
        Contact points, meters, object frame (the two must differ).
    normals : (B, 2, 3) float
        Outward unit surface normals.
    friction_coef : float or (B,) float
        Coulomb μ.
    closing_directions : (B, 2, 3) float, optional
        Direction each finger pushes; as :func:`dexnet.contacts.wrench_basis`, a finger
        pushing outside its (continuous) friction cone voids the grasp. Default: none.
    contact_model : ContactModel, optional
        Its friction pyramid (``num_cone_facets``, ``tangent_convention``) is used; two
        contacts' torsion and torque scaling do not change whether they close.

    Returns
    -------
    (B,) bool
    """
    model = DEFAULT_CONTACT_MODEL if contact_model is None else contact_model
    points = np.asarray(points, dtype=np.float64)
    B = len(points)
    inward = -np.asarray(normals, dtype=np.float64)
    inward = inward / np.linalg.norm(inward, axis=-1, keepdims=True)
    mu = np.broadcast_to(np.asarray(friction_coef, dtype=np.float64), (B,))
    line = points[:, 1] - points[:, 0]
    length = np.linalg.norm(line, axis=1)
    u = line / np.maximum(length, 1e-12)[:, None]
    closed = length > 1e-9
    edges, convention = model.num_cone_facets, model.tangent_convention
    closed &= _inside_pyramid(u, inward[:, 0], mu, edges, convention)
    closed &= _inside_pyramid(-u, inward[:, 1], mu, edges, convention)
    if closing_directions is not None:
        d = np.asarray(closing_directions, dtype=np.float64)
        d = d / np.linalg.norm(d, axis=-1, keepdims=True)
        along = np.sum(d * inward, axis=-1)
        tangential = np.linalg.norm(d - along[..., None] * inward, axis=-1)
        closed &= ~(mu[:, None] * np.maximum(along, 0.0) < tangential).any(axis=1)
        closed &= (along > 0).all(axis=1)
    return closed


def antipodal_force_closure(closed, gripper) -> np.ndarray:
    """Force-closure metric of closed jaws (:class:`~dexnet.quality.ClosedGrasps`), 1.0 or 0.0.

    The same values as the ``force_closure`` metric for the ``"point"`` finger model, by
    :func:`force_closure_two_contacts`; other finger models fall back to the hull test.

    Parameters
    ----------
    closed : ClosedGrasps
        B grasps after closing the jaws: ``points`` (B, 2, 3) float64 meters, ``normals``
        (outward unit) and ``directions`` (B, 2, 3) float64, all object frame.
    gripper : ParallelJawGripper
        Its ``finger_model`` picks the line test (``"point"``) or the hull test;
        ``finger_radius`` (meters) sets the soft-finger torsion for the hull test.

    Returns
    -------
    (B,) float64
        1.0 where the grasp is in force closure, 0.0 otherwise or where no contacts were found.
    """
    if getattr(gripper, "finger_model", "point") != "point":
        from dexnet.quality.metrics import get_metric

        return get_metric("force_closure")(closed, gripper)
    from dexnet.quality.ferrari_canny import force_closure

    found = np.flatnonzero(closed.found)
    result = np.zeros(len(closed.found))
    if len(found) == 0:
        return result
    points, normals = closed.points[found], closed.normals[found]
    mu, directions = closed.friction_coef[found], closed.directions[found]
    sure = force_closure_two_contacts(points, normals, mu, directions)
    band = ~sure & _line_in_continuous_cones(points, normals, mu, directions)
    result[found[sure]] = 1.0
    if band.any():
        com = closed.center_of_mass[found[band]]
        model = ContactModel(finger_radius=gripper.finger_radius)
        hull = force_closure(points[band], normals[band], com, mu[band], directions[band], model)
        result[found[band]] = np.asarray(hull, dtype=np.float64)
    return result


def _line_in_continuous_cones(points, normals, mu, directions) -> np.ndarray:
    """(B,) bool: the closing directions within the continuous cones (not slipping)."""
    inward = -normals / np.linalg.norm(normals, axis=-1, keepdims=True)
    d = directions / np.linalg.norm(directions, axis=-1, keepdims=True)
    along = np.sum(d * inward, axis=-1)
    tangential = np.linalg.norm(d - along[..., None] * inward, axis=-1)
    return ((mu[:, None] * np.maximum(along, 0.0) >= tangential) & (along > 0)).all(axis=1)
