"""Antipodal parallel-jaw grasp sampling on meshes (thesis 3.2.2; original AntipodalGraspSampler).

One candidate per surface sample, all candidates of a round at once:

1. a point c1 uniform by area on the surface, with its outward face normal n1;
2. an axis v uniform over the friction cone's disc around the inward normal:
   v ∝ -n1 + r (cos φ t1 + sin φ t2), r = μ √u, φ uniform, so angle(v, -n1) ≤ atan μ;
3. jaw 2 of the fully open gripper starts at c1 + (max_width - margin) v, so the whole
   opening fits c1 with ``contact_margin`` to spare, and closes along -v; the first surface
   it meets is c2. If that surface is left rather than entered, jaw 2 started inside the
   object (too wide along v) and the candidate is rejected;
4. the grasp (center (c1 + c2) / 2, axis v, width max_width) closes its jaws again
   (:func:`dexnet.grippers.closing.close_jaws`, the gripper's finger model) and is kept only if
   both jaws touch, the contacts are ``min_contact_distance``..max_width apart (and at least
   the gripper's min_width), and each jaw's closing direction lies in its contact's friction
   cone: angle(±v, n_in) ≤ atan μ (antipodal).

Candidates are then thinned greedily on the original grasp distance
(:mod:`dexnet.sampling.selection`): no two kept grasps are closer than ``dedupe_distance``;
by default candidates are taken farthest first, so the kept ones spread over the surface.
Rounds of growing size are drawn until ``n`` grasps are found or the bounds are reached;
fewer are returned, with a logged warning, for objects that cannot yield ``n``.
"""

from __future__ import annotations

import logging

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from dexnet.config import DexnetModel
from dexnet.errors import ConfigError
from dexnet.geometry.mesh_rays import caster_for
from dexnet.grasps import ParallelJawGrasp, grasp_frames, reference_approach
from dexnet.grippers.closing import close_jaws
from dexnet.grippers.collision import GripperCollisionChecker
from dexnet.sampling.selection import GraspSelector, SelectionOrder
from dexnet.sampling.surface import sample_surface

__all__ = [
    "AntipodalCandidates",
    "AntipodalSamplerConfig",
    "antipodal_candidates",
    "antipodal_grasps",
    "sample_friction_cone",
]

log = logging.getLogger(__name__)


class AntipodalSamplerConfig(DexnetModel):
    """Parameters of antipodal grasp sampling on meshes. Lengths in meters."""

    friction_coef: float = Field(
        0.5, gt=0, description="μ of the sampling cone and antipodality test [3.2.2, 4.1; "
        "orig sampling_friction_coef].",
    )  # fmt: skip
    candidates_per_grasp: int = Field(
        10, ge=1, description="Surface samples per wanted grasp in the first round. Orig "
        "generates 5× the target; ours are cheaper, so we oversample more for a better spread.",
    )  # fmt: skip
    round_growth: float = Field(
        2.0, ge=1, description="Each further round draws this many times more samples "
        "(orig doubles grasp_gen_mult every iteration).",
    )  # fmt: skip
    max_rounds: int = Field(
        4, ge=1, description="Most sampling rounds (orig max_iter 3; one more, since a round "
        "here costs milliseconds).",
    )  # fmt: skip
    max_candidates: int = Field(
        200_000, ge=1, description="Bound on surface samples over all rounds (never loop "
        "forever on an object that yields few grasps).",
    )  # fmt: skip
    contact_margin: float = Field(
        0.001, gt=0, description="Jaw 2 starts this much short of max_width from c1, so "
        "both contacts fit inside the opening.",
    )  # fmt: skip
    min_contact_distance: float = Field(
        0.0025, ge=0, description="Smallest contact separation kept (orig min_contact_dist); "
        "the gripper's min_width applies too.",
    )  # fmt: skip
    dedupe_distance: float = Field(
        0.0025, ge=0, description="Kept grasps are at least this far apart in grasp distance "
        "(orig grasp_dist_thresh): 2.5 mm of center, or 4.5° of axis at the default weight.",
    )  # fmt: skip
    axis_weight: float = Field(
        0.05, ge=0, description="Meters of grasp distance for perpendicular axes (orig alpha "
        "of ParallelJawPtGrasp3D.distance).",
    )  # fmt: skip
    selection: SelectionOrder = Field(
        "farthest_point", description="'farthest_point': spread the kept grasps over the "
        "candidates (favours their extremes, e.g. axes near the cone's edge); 'random_order': "
        "the original's pruning in sampling order (kept grasps stay uniform over antipodal "
        "pairs, thesis 4.1).",
    )  # fmt: skip
    num_approach_angles: int = Field(
        0, ge=0, description="K > 0: try approach angles 2πk/K and keep the collision-free "
        "ones (gripper vs object, and table if given); 0: angle 0, no collision check.",
    )  # fmt: skip


class AntipodalCandidates(BaseModel):
    """Antipodal candidates of one round (only the accepted ones).

    Attributes
    ----------
    centers : (k, 3) float64
        Jaw centers, meters, object frame.
    axes : (k, 3) float64
        Unit grasp axes (from jaw 1 towards jaw 2), object frame.
    contacts : (k, 2, 3) float64
        Contacts of jaw 1 and jaw 2 with the jaws opened to the gripper's max width.
    normals : (k, 2, 3) float64
        Outward surface normals at the contacts.
    num_samples : int
        Surface samples drawn to find them.
    """

    model_config = ConfigDict(frozen=True, arbitrary_types_allowed=True)
    centers: np.ndarray
    axes: np.ndarray
    contacts: np.ndarray
    normals: np.ndarray
    num_samples: int


def sample_friction_cone(
    inward_normals: np.ndarray, friction_coef: float, rng: np.random.Generator
) -> np.ndarray:
    """Directions uniform over the disc of each contact's friction cone.

    Parameters
    ----------
    inward_normals : (m, 3) float
        Unit inward normals.
    friction_coef : float
        μ; the cone's half angle is atan μ.
    rng : numpy.random.Generator

    Returns
    -------
    (m, 3) float64
        Unit vectors ``normalize(n_in + r (cos φ t1 + sin φ t2))`` with r = μ √u, u and φ
        uniform on [0, 1) and [0, 2π): uniform over the cone's cross-section at unit depth.
    """
    n = np.asarray(inward_normals, dtype=np.float64).reshape(-1, 3)
    t1 = reference_approach(n)
    t2 = np.cross(n, t1)
    r = friction_coef * np.sqrt(rng.random(len(n)))[:, None]
    phi = 2.0 * np.pi * rng.random(len(n))[:, None]
    v = n + r * (np.cos(phi) * t1 + np.sin(phi) * t2)
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def antipodal_candidates(
    obj,
    gripper,
    num_samples: int,
    rng: np.random.Generator,
    config: AntipodalSamplerConfig | None = None,
) -> AntipodalCandidates:
    """One vectorized round of antipodal candidate search (steps 1-4 of the module docstring).

    Parameters
    ----------
    obj : GraspableObject
        Object with ``.mesh`` in the object frame.
    gripper : ParallelJawGripper
    num_samples : int
        Surface points to draw, one candidate each.
    rng : numpy.random.Generator
    config : AntipodalSamplerConfig, optional

    Returns
    -------
    AntipodalCandidates
        The candidates that passed every test.
    """
    config = config or AntipodalSamplerConfig()
    caster = caster_for(obj)
    mu, width = config.friction_coef, gripper.max_width
    c1, n1, _ = sample_surface(obj.mesh, num_samples, rng)
    v = sample_friction_cone(-n1, mu, rng)
    # jaw 2 closes from the far end of the opening back towards c1
    reach = width - config.contact_margin
    distance, _, n2 = caster.first_hit(c1 + reach * v, -v, reach)
    entering = np.einsum("ij,ij->i", np.nan_to_num(n2), v) > 0  # outward n2 faces the jaw
    ok = np.isfinite(distance) & entering
    c2 = c1[ok] + (reach - distance[ok])[:, None] * v[ok]
    v = v[ok]
    closed = close_jaws(caster, 0.5 * (c1[ok] + c2), v, np.full(len(v), width),
                        gripper.min_width, gripper.finger_model, gripper.finger_radius)  # fmt: skip
    points, normals = closed.points, closed.normals
    separation = np.linalg.norm(points[:, 1] - points[:, 0], axis=1)
    min_separation = max(config.min_contact_distance, gripper.min_width)
    cos_cone = 1.0 / np.sqrt(1.0 + mu**2)
    # jaw 1 pushes along +v into n1_in = -n1; jaw 2 along -v into n2_in = -n2
    in_cone_1 = -np.einsum("ij,ij->i", np.nan_to_num(normals[:, 0]), v) >= cos_cone
    in_cone_2 = np.einsum("ij,ij->i", np.nan_to_num(normals[:, 1]), v) >= cos_cone
    keep = closed.found & (separation >= min_separation) & (separation <= width)
    keep &= in_cone_1 & in_cone_2
    centers = 0.5 * (c1[ok] + c2)
    return AntipodalCandidates(centers=centers[keep], axes=v[keep], contacts=points[keep],
                               normals=normals[keep], num_samples=num_samples)  # fmt: skip


class _ApproachAngles:
    """Collision-free approach angles of pool candidates, computed in batches and cached."""

    def __init__(self, checker: GripperCollisionChecker, num_angles: int, T_table_obj):
        self.checker = checker
        self.angles = 2.0 * np.pi * np.arange(num_angles) / num_angles
        self.T_table_obj = T_table_obj
        self.free: dict[int, np.ndarray] = {}  # pool index → (K,) bool

    def check(self, indices: list[int], centers: np.ndarray, axes: np.ndarray) -> None:
        """Check every angle of the not yet checked candidates among ``indices`` at once."""
        todo = [i for i in indices if i not in self.free]
        if not todo:
            return
        K = len(self.angles)
        frames = grasp_frames(np.repeat(centers[todo], K, axis=0),
                              np.repeat(axes[todo], K, axis=0),
                              np.tile(self.angles, len(todo)))  # fmt: skip
        width = self.checker.gripper.max_width
        free = ~self.checker.collides(frames, width)
        if self.T_table_obj is not None:
            free &= ~self.checker.table_collides(frames, self.T_table_obj, width)
        for i, row in zip(todo, free.reshape(len(todo), K), strict=True):
            self.free[i] = row

    def select(self, selector: GraspSelector, n: int, centers, axes, batch: int = 16):
        """Accept proposals with at least one free angle until ``n`` are accepted."""
        while len(selector.accepted) < n:
            upcoming = selector.peek(batch)
            if not upcoming:
                break
            self.check(upcoming, centers, axes)
            for i in upcoming:
                selector.propose()
                if self.free[i].any():
                    selector.accept()  # distances change: peek again
                    break
                selector.reject()
        return list(selector.accepted)


def antipodal_grasps(
    obj,
    gripper,
    n: int = 100,
    *,
    rng: np.random.Generator,
    friction_coef: float | None = None,
    config: AntipodalSamplerConfig | None = None,
    T_table_obj: np.ndarray | None = None,
) -> list[ParallelJawGrasp]:
    """Sample up to ``n`` distinct, spread-out antipodal grasps on an object.

    Parameters
    ----------
    obj : GraspableObject
        Object with ``.mesh`` (watertight for reliable results), meters, object frame.
    gripper : ParallelJawGripper
        Sets the opening (every grasp gets ``width = gripper.max_width``), the finger model,
        and the collision boxes when approach angles are checked.
    n : int
        Number of distinct grasp axes (center, axis) wanted.
    rng : numpy.random.Generator
        Source of all randomness: the same generator state gives the same grasps.
    friction_coef : float, optional
        Overrides ``config.friction_coef``.
    config : AntipodalSamplerConfig, optional
        Sampling parameters (defaults: thesis / original values).
    T_table_obj : (4, 4) float, optional
        Object pose on the table (table plane z = 0); with ``num_approach_angles > 0`` the
        gripper must also stay above the table.

    Returns
    -------
    list of ParallelJawGrasp
        Object frame. With ``num_approach_angles == 0``: up to ``n`` grasps at approach angle
        0. With K > 0 approach angles: up to ``n`` axes that have at least one collision-free
        angle, each returned once per collision-free angle (grouped), so up to ``n·K`` grasps.

    Raises
    ------
    ConfigError
        ``n`` is negative, ``T_table_obj`` is given without approach angles to check, or
        ``contact_margin`` is not below the gripper's opening.
    """
    config = config or AntipodalSamplerConfig()
    if friction_coef is not None:
        config = AntipodalSamplerConfig(**{**config.model_dump(), "friction_coef": friction_coef})
    if n < 0:
        raise ConfigError(f"number of grasps must be non-negative, got n={n}")
    num_angles = config.num_approach_angles
    if T_table_obj is not None and num_angles == 0:
        raise ConfigError("T_table_obj is only used to check approach angles; "
                          "set config.num_approach_angles > 0")  # fmt: skip
    if config.contact_margin >= gripper.max_width:
        raise ConfigError(f"contact_margin ({config.contact_margin}) must be below the "
                          f"{gripper.name} gripper's max_width ({gripper.max_width})")  # fmt: skip
    if n == 0:
        return []
    approach = None
    if num_angles:
        checker = GripperCollisionChecker(gripper, obj.mesh)
        approach = _ApproachAngles(checker, num_angles, T_table_obj)
    rounds: list[AntipodalCandidates] = []
    drawn, size = 0, config.candidates_per_grasp * n
    selected: list[int] = []
    for _ in range(config.max_rounds):
        size = min(int(size), config.max_candidates - drawn)
        if size <= 0:
            break
        rounds.append(antipodal_candidates(obj, gripper, size, rng, config))
        drawn += size
        centers = np.concatenate([r.centers for r in rounds])
        axes = np.concatenate([r.axes for r in rounds])
        selector = GraspSelector(centers, axes, config.dedupe_distance, config.axis_weight, rng,
                                 config.selection)  # fmt: skip
        if approach is None:
            selected = selector.select(n)
        else:
            selected = approach.select(selector, n, centers, axes)
        if len(selected) >= n:
            break
        size *= config.round_growth
    if len(selected) < n:
        log.warning("%s: found %d of %d antipodal grasps from %d surface samples",
                    getattr(obj, "key", "object"), len(selected), n, drawn)  # fmt: skip
    width = gripper.max_width
    if approach is None:
        return [ParallelJawGrasp(centers[i], axes[i], width) for i in selected]
    return [ParallelJawGrasp(centers[i], axes[i], width, float(a))
            for i in selected for a in approach.angles[approach.free[i]]]  # fmt: skip
