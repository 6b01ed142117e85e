"""Grasp-level metrics: close the jaws of a batch of grasps on an object, then score contacts.

A metric here maps a batch of closed grasps to one number each; :func:`evaluate` computes it
for nominal grasps and :mod:`dexnet.quality.robust` for perturbed ones. Metrics are found by
name in :data:`METRICS` (``ferrari_canny``, ``force_closure``, ``wrench_resistance``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from dexnet.contacts import ContactModel, wrench_basis
from dexnet.errors import UnknownNameError
from dexnet.geometry.mesh_rays import caster_for
from dexnet.grippers.closing import close_jaws
from dexnet.quality.ferrari_canny import epsilon_from_wrenches
from dexnet.quality.wrench_resistance import gravity_wrench, resist_wrench

__all__ = ["METRICS", "ClosedGrasps", "close_grasps", "evaluate", "get_metric"]


@dataclass(frozen=True)
class ClosedGrasps:
    """A batch of grasps after closing the jaws, with the physical parameters to score them.

    Attributes
    ----------
    points, normals, directions : (B, 2, 3) float64
        Contact points (meters), outward unit surface normals and unit closing directions,
        one row per jaw, object frame (NaN where not found).
    found : (B,) bool
        Both jaws touched the object (without starting inside it).
    center_of_mass : (B, 3) float64
        Meters, object frame.
    friction_coef : (B,) float64
        Coulomb friction coefficient.
    mass : float
        Object mass, kg (for gravity).
    down : (B, 3) float64
        Unit gravity direction, object frame.
    """

    points: np.ndarray
    normals: np.ndarray
    directions: np.ndarray
    found: np.ndarray
    center_of_mass: np.ndarray
    friction_coef: np.ndarray
    mass: float
    down: np.ndarray


Metric = Callable[[ClosedGrasps, object], np.ndarray]


def _contact_model(gripper, closed: ClosedGrasps):
    """Wrench bases of closed grasps, with a placeholder contact where none was found.

    Those grasps have ``found`` False, so they score 0 whatever the placeholder gives.
    """
    missing = ~closed.found
    points, normals = closed.points.copy(), closed.normals.copy()
    points[missing] = 0.0
    normals[missing] = -closed.directions[missing]
    return wrench_basis(
        points,
        normals,
        closed.center_of_mass,
        closed.friction_coef,
        closed.directions,
        ContactModel(finger_radius=gripper.finger_radius),
    )


def ferrari_canny_metric(closed: ClosedGrasps, gripper) -> np.ndarray:
    """Ferrari-Canny epsilon; 0 where the jaws found no contacts.

    Parameters
    ----------
    closed : ClosedGrasps
        B grasps after closing the jaws (contacts, normals, directions in the object frame).
    gripper : ParallelJawGripper
        Supplies ``finger_radius`` (meters) for the soft-finger contact model.

    Returns
    -------
    (B,) float64
        epsilon ≥ 0 in wrench units (torques × torque_scaling 1000); 0 where ``found`` is
        False or a finger pushes outside its friction cone.
    """
    wrenches, valid = _contact_model(gripper, closed)
    merged = wrenches.reshape(len(wrenches), -1, 6)
    return epsilon_from_wrenches(merged, valid & closed.found)


def force_closure_metric(closed: ClosedGrasps, gripper) -> np.ndarray:
    """1.0 where the grasp is in force closure, else 0.0 (its mean is P_F, thesis 3.2).

    Parameters
    ----------
    closed : ClosedGrasps
        B grasps after closing the jaws (object frame).
    gripper : ParallelJawGripper
        Supplies ``finger_radius`` (meters).

    Returns
    -------
    (B,) float64
        1.0 where the Ferrari-Canny epsilon is > 0, else 0.0.
    """
    return (ferrari_canny_metric(closed, gripper) > 0).astype(np.float64)


def wrench_resistance_metric(closed: ClosedGrasps, gripper) -> np.ndarray:
    """Resistance to gravity on the object (original wrench_resistance); 0 if not resisted.

    Parameters
    ----------
    closed : ClosedGrasps
        B grasps after closing the jaws; ``mass`` (kg) and ``down`` (object frame) give the
        gravity wrench about each grasp's center of mass.
    gripper : ParallelJawGripper
        Supplies ``finger_radius`` (meters) and ``force_limit`` (newtons per finger).

    Returns
    -------
    (B,) float64
        Wrench resistance (1/N); 0 where not resisted, no contacts were found or a finger
        pushes outside its friction cone.
    """
    wrenches, valid = _contact_model(gripper, closed)
    B, k, m, _ = wrenches.shape
    groups = np.repeat(np.arange(k), m)
    out = np.zeros(B)
    for i in np.flatnonzero(valid & closed.found):
        w = gravity_wrench(closed.mass, closed.down[i])
        out[i] = resist_wrench(wrenches[i].reshape(-1, 6), w, groups, gripper.force_limit).quality
    return out


METRICS: dict[str, Metric] = {
    "ferrari_canny": ferrari_canny_metric,
    "force_closure": force_closure_metric,
    "wrench_resistance": wrench_resistance_metric,
}


def get_metric(name: str) -> Metric:
    """Metric function by name.

    Raises
    ------
    UnknownNameError
        Lists the known names.
    """
    try:
        return METRICS[name]
    except KeyError:
        raise UnknownNameError(
            f"unknown grasp metric {name!r}; known: {', '.join(sorted(METRICS))}"
        ) from None


def close_grasps(
    obj,
    gripper,
    centers: np.ndarray,
    axes: np.ndarray,
    widths: np.ndarray,
    center_of_mass: np.ndarray | None = None,
    friction_coef: np.ndarray | float = 0.5,
    down: np.ndarray | None = None,
) -> ClosedGrasps:
    """Close a batch of grasps (object frame) on ``obj`` with ``gripper``.

    Parameters
    ----------
    obj : GraspableObject
    gripper : ParallelJawGripper
    centers, axes : (B, 3) float
    widths : (B,) float
        Opening widths, meters (≤ gripper.max_width).
    center_of_mass : (B, 3) or (3,) float, optional
        Default: the object's.
    friction_coef : float or (B,) float
    down : (B, 3) or (3,) float, optional
        Gravity direction, object frame; default -z.

    Returns
    -------
    ClosedGrasps
    """
    result = close_jaws(
        caster_for(obj),
        centers,
        axes,
        widths,
        gripper.min_width,
        gripper.finger_model,
        gripper.finger_radius,
    )
    B = len(result.found)
    com = obj.center_of_mass if center_of_mass is None else center_of_mass
    down = np.array([0.0, 0.0, -1.0]) if down is None else down
    return ClosedGrasps(
        points=result.points,
        normals=result.normals,
        directions=result.directions,
        found=result.found,
        center_of_mass=np.broadcast_to(np.asarray(com, dtype=np.float64), (B, 3)),
        friction_coef=np.broadcast_to(np.asarray(friction_coef, dtype=np.float64), (B,)),
        mass=obj.mass,
        down=np.broadcast_to(np.asarray(down, dtype=np.float64), (B, 3)),
    )


def evaluate(metric: str | Metric, obj, grasps, gripper, friction_coef: float = 0.5) -> np.ndarray:
    """Nominal metric values of grasps on ``obj`` (no perturbation).

    Parameters
    ----------
    metric : str or callable
        Name in :data:`METRICS` or a metric function.
    obj : GraspableObject
    grasps : sequence of ParallelJawGrasp
    gripper : ParallelJawGripper
    friction_coef : float

    Returns
    -------
    (N,) float64
    """
    func = get_metric(metric) if isinstance(metric, str) else metric
    for g in grasps:
        gripper.check_grasp(g)
    centers = np.array([g.center for g in grasps]).reshape(-1, 3)
    axes = np.array([g.axis for g in grasps]).reshape(-1, 3)
    widths = np.array([g.width for g in grasps])
    closed = close_grasps(obj, gripper, centers, axes, widths, friction_coef=friction_coef)
    return func(closed, gripper)
