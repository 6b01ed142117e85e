"""Suction grasp quality: seal, wrench resistance, robust wrench resistance, heuristics.

Seal formation and robust wrench resistance (RWR) follow thesis 7.2; the comparison metrics
of Table 7.2 are planarity-centroid (PC3D) and spring stretch (SS, ``SealBatch.max_stretch``).

Wrench resistance with the suction-ring model: the grasp map G is a 6×6 adjoint, invertible,
so the only contact wrench that exactly cancels a disturbance w is α* = −G⁻¹ w, and the grasp
resists w iff α* satisfies the ring constraints (thesis Prop. 1 with ε* = 0). The residual
of the constrained least-squares problem min ‖Gα + w‖² (a QP) is reported for grasps that
do not resist.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dexnet.config import SuctionQualityConfig
from dexnet.contacts.suction_ring import CONSTRAINT_NAMES, grasp_map, ring_constraints
from dexnet.contacts.suction_seal import SEAL_REASONS, SealBatch, seal_batch
from dexnet.geometry import so3_exp
from dexnet.geometry.mesh_rays import caster_for
from dexnet.grasps import SuctionGrasp
from dexnet.quality.robust import RobustResult
from dexnet.quality.wrench_resistance import GRAVITY

__all__ = [
    "SealResult",
    "SuctionResistance",
    "planarity_centroid",
    "resist_with_ring",
    "robust_suction",
    "seal_grasps",
    "suction_qp_residual",
    "suction_seal",
    "suction_wrench_resistance",
]

#: Slack tolerance (wrench units) on the ring constraints: round-off only.
RESIST_TOL = 1e-9
#: A patch is "sufficiently planar" for PC3D when its RMS distance to the fitted plane is
#: below this fraction of the cup radius.
PLANARITY_TOL = 0.02


@dataclass(frozen=True)
class SealResult:
    """Seal formation for one suction grasp; truthy when a seal forms.

    Attributes
    ----------
    sealed : bool
    reason : str
        Why the seal fails (or "seal formed").
    center : (3,) float64
        Contact origin on the surface, object frame.
    frame : (3, 3) float64
        Contact axes (columns t1, t2, approach).
    ring : (n, 3) float64
        Contact ring vertices.
    apex : (3,) float64
    stretch : (3,) float64
        Largest perimeter, cone and flexion spring stretch.
    """

    sealed: bool
    reason: str
    center: np.ndarray
    frame: np.ndarray
    ring: np.ndarray
    apex: np.ndarray
    stretch: np.ndarray

    def __bool__(self) -> bool:
        return self.sealed


@dataclass(frozen=True)
class SuctionResistance:
    """Whether the ring contact resists a wrench.

    Attributes
    ----------
    resisted : (N,) bool
    alpha : (N, 6) float64
        The unique contact wrench −G⁻¹ w that balances w (contact frame).
    slack : (N, 11) float64
        b − A α* per constraint (order of ``CONSTRAINT_NAMES``); negative = violated.
    """

    resisted: np.ndarray
    alpha: np.ndarray
    slack: np.ndarray

    def violated(self, i: int = 0) -> list[str]:
        """Names of the constraints grasp ``i`` violates."""
        return [CONSTRAINT_NAMES[j] for j in np.flatnonzero(self.slack[i] < -RESIST_TOL)]


def _standoff(obj, cup) -> float:
    return float(np.linalg.norm(obj.mesh.extents) + cup.height + cup.radius)


def seal_grasps(obj, cup, points: np.ndarray, approaches: np.ndarray) -> SealBatch:
    """Seal formation of many suction grasps (arrays, object frame) on ``obj``.

    Parameters
    ----------
    obj : GraspableObject
        Object whose mesh the cup seals against (rays start beyond its extent).
    cup : SuctionGripper
        Cup radius, height, vertex count and stretch limit (meters).
    points : (N, 3) float
        Target contact points, meters, object frame.
    approaches : (N, 3) float
        Directions the cup moves in (into the surface), object frame; normalized here.

    Returns
    -------
    SealBatch
        Per grasp: sealed, reason, contact center, frame, ring, apex and stretch.
    """
    return seal_batch(caster_for(obj), points, approaches, cup, _standoff(obj, cup), obj.watertight)


def suction_seal(obj, cup, grasp: SuctionGrasp) -> SealResult:
    """Seal formation of one suction grasp with the quasi-static spring model (7.2.1, 7.6).

    Parameters
    ----------
    obj : GraspableObject
    cup : SuctionGripper
    grasp : SuctionGrasp
        Target point and approach, object frame.

    Returns
    -------
    SealResult
        Truthy when a seal forms; ``.reason`` says why not otherwise.
    """
    batch = seal_grasps(obj, cup, grasp.point[None], grasp.approach[None])
    return SealResult(
        sealed=bool(batch.sealed[0]),
        reason=SEAL_REASONS[int(batch.reason[0])],
        center=batch.center[0],
        frame=batch.frame[0],
        ring=batch.ring[0],
        apex=batch.apex[0],
        stretch=batch.stretch[0],
    )


def resist_with_ring(
    frame: np.ndarray,
    center: np.ndarray,
    center_of_mass: np.ndarray,
    wrench: np.ndarray,
    friction_coef: np.ndarray | float,
    cup,
) -> SuctionResistance:
    """Wrench resistance of ring contacts (batched, exact: G is invertible).

    Parameters
    ----------
    frame : (N, 3, 3) float
        Contact axes as columns (t1, t2, approach), object frame.
    center : (N, 3) float
        Contact origins, meters, object frame.
    center_of_mass : (N, 3) or (3,) float
        Meters, object frame.
    wrench : (N, 6) or (6,) float
        Disturbing wrench about the COM (N, N·m), object frame.
    friction_coef : float or (N,) float
        Coulomb friction coefficient of the ring contact.
    cup : SuctionGripper
        Ring radius (meters), vacuum force (N) and material limit of the constraints.

    Returns
    -------
    SuctionResistance
    """
    frame = np.asarray(frame, dtype=np.float64).reshape(-1, 3, 3)
    N = len(frame)
    G = grasp_map(frame, np.asarray(center).reshape(-1, 3), np.broadcast_to(center_of_mass, (N, 3)))
    w = np.broadcast_to(np.asarray(wrench, dtype=np.float64), (N, 6))
    alpha = -np.linalg.solve(G, w[..., None])[..., 0]
    mu = np.broadcast_to(np.asarray(friction_coef, dtype=np.float64), (N,))
    A, b = ring_constraints(mu, cup.radius, cup.vacuum_force, cup.material_limit)
    slack = b - np.einsum("nkj,nj->nk", A, alpha)
    return SuctionResistance(resisted=(slack >= -RESIST_TOL).all(axis=1), alpha=alpha, slack=slack)


def suction_qp_residual(G: np.ndarray, wrench: np.ndarray, A: np.ndarray, b: np.ndarray):
    """Min ‖G α + w‖ subject to A α ≤ b, as a second-order cone program (Clarabel).

    Parameters
    ----------
    G : (6, 6) float
    wrench : (6,) float
    A : (11, 6) float
    b : (11,) float

    Returns
    -------
    residual : float
        ‖G α + w‖² at the optimum (0 when the wrench is resisted).
    alpha : (6,) float64
    """
    import clarabel
    from scipy import sparse

    # variables (α, t): minimize t with ‖G α + w‖ ≤ t and A α ≤ b
    rows_lin = np.hstack([A, np.zeros((len(A), 1))])
    rows_soc = np.vstack([np.r_[np.zeros(6), -1.0], np.hstack([-G, np.zeros((6, 1))])])
    M = sparse.csc_matrix(np.vstack([rows_lin, rows_soc]))
    h = np.concatenate([b, [0.0], np.asarray(wrench, dtype=np.float64)])
    q = np.r_[np.zeros(6), 1.0]
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = 1e-12
    cones = [clarabel.NonnegativeConeT(len(A)), clarabel.SecondOrderConeT(7)]
    solution = clarabel.DefaultSolver(sparse.csc_matrix((7, 7)), q, M, h, cones, settings).solve()
    alpha = np.asarray(solution.x[:6], dtype=np.float64)
    return float(np.sum((G @ alpha + wrench) ** 2)), alpha


def suction_wrench_resistance(
    obj, cup, grasp: SuctionGrasp, wrench: np.ndarray | None = None, friction_coef: float = 0.5
) -> tuple[SealResult, SuctionResistance]:
    """Seal and wrench resistance of one suction grasp (default wrench: gravity, -z).

    Parameters
    ----------
    obj : GraspableObject
        Supplies the mesh, mass (kg) and center of mass (object frame).
    cup : SuctionGripper
        Cup geometry and ring limits (radius m, vacuum force N, material limit).
    grasp : SuctionGrasp
        Target point (meters) and approach direction, object frame.
    wrench : (6,) float, optional
        Disturbing wrench (force N, torque N·m) about the center of mass, object frame.
        Default: gravity on the object along -z, ``(0, 0, -mass · 9.81, 0, 0, 0)``.
    friction_coef : float
        Coulomb friction coefficient of the ring contact.

    Returns
    -------
    seal : SealResult
    resistance : SuctionResistance
        Batch of one; ``resisted[0]`` is meaningful only when the seal forms.
    """
    seal = suction_seal(obj, cup, grasp)
    if wrench is None:
        wrench = np.r_[0.0, 0.0, -obj.mass * GRAVITY, 0.0, 0.0, 0.0]
    resistance = resist_with_ring(
        seal.frame[None], seal.center[None], obj.center_of_mass, wrench, friction_coef, cup
    )
    return seal, resistance


def robust_suction(
    obj,
    cup,
    grasps: list[SuctionGrasp],
    config: SuctionQualityConfig | None = None,
    rng: np.random.Generator | None = None,
    down: np.ndarray | None = None,
) -> RobustResult:
    """Robust wrench resistance: P(seal ∧ resists) under perturbations (thesis 7.2.3, 7.7.3).

    Parameters
    ----------
    obj : GraspableObject
    cup : SuctionGripper
    grasps : list of SuctionGrasp
        Object frame.
    config : SuctionQualityConfig, optional
    rng : numpy.random.Generator
    down : (3,) float, optional
        Gravity direction in the object frame (default -z).

    Returns
    -------
    RobustResult
        ``mean`` is the RWR; samples are 0/1.
    """
    config = config or SuctionQualityConfig()
    rng = rng if rng is not None else np.random.default_rng(0)
    N, S = len(grasps), config.num_samples
    if N == 0:
        return RobustResult(np.zeros(0), np.zeros(0), np.zeros((0, S)))
    points = np.repeat(np.array([g.point for g in grasps]), S, axis=0)
    approaches = np.repeat(np.array([g.approach for g in grasps]), S, axis=0)
    M = N * S
    points = points + config.point_sigma * rng.standard_normal((M, 3))
    approaches = np.einsum(
        "mij,mj->mi", so3_exp(config.approach_sigma * rng.standard_normal((M, 3))), approaches
    )
    # move the object by exp(ξ_o): equivalently move grasp and gravity by its inverse
    R_o = so3_exp(config.object_sigma_rotation * rng.standard_normal((M, 3)))
    t_o = config.object_sigma_translation * rng.standard_normal((M, 3))
    points = np.einsum("mji,mj->mi", R_o, points - t_o)
    approaches = np.einsum("mji,mj->mi", R_o, approaches)
    gravity_dir = np.array([0.0, 0.0, -1.0]) if down is None else np.asarray(down, dtype=float)
    gravity = np.einsum("mji,j->mi", R_o, gravity_dir / np.linalg.norm(gravity_dir))
    mass = obj.mass if config.mass is None else config.mass
    force = mass * GRAVITY * gravity + config.wrench_sigma * rng.standard_normal((M, 3))
    wrench = np.concatenate([force, np.zeros((M, 3))], axis=1)
    com = obj.center_of_mass + config.com_sigma * rng.standard_normal((M, 3))
    mu = np.clip(config.friction_coef + config.friction_sigma * rng.standard_normal(M), 0, 1)
    seal = seal_grasps(obj, cup, points, approaches)
    resist = resist_with_ring(seal.frame, seal.center, com, wrench, mu, cup)
    samples = (seal.sealed & resist.resisted).astype(np.float64).reshape(N, S)
    std_error = samples.std(axis=1, ddof=1) / np.sqrt(S) if S > 1 else np.zeros(N)
    return RobustResult(mean=samples.mean(axis=1), std_error=std_error, samples=samples)


def planarity_centroid(obj, cup, grasps: list[SuctionGrasp], samples: int = 64) -> np.ndarray:
    """Planarity-centroid heuristic (PC3D, thesis Table 7.2).

    The inverse distance from the contact to the object centroid for sufficiently planar
    patches, 0 otherwise.

    The patch is the surface under a disc of the cup radius (rays along the approach); it is
    planar when its RMS distance to the best-fit plane is below ``PLANARITY_TOL · radius``
    (a flat patch has RMS 0, also when round-off puts the fitted variance slightly below 0).
    A patch with any ray that misses the object (an edge, an open mesh's hole) is not planar.

    Parameters
    ----------
    obj : GraspableObject
        Supplies the mesh and its centroid (``mass_properties.center_of_mass``, object frame).
    cup : SuctionGripper
        ``radius`` (meters) sets the disc under which the patch is sampled.
    grasps : list of SuctionGrasp
        N grasps: target point (meters) and approach direction, object frame.
    samples : int
        Rays per patch (a golden-angle spiral over the disc).

    Returns
    -------
    (N,) float64
        1/m; 0 for non-planar patches or when the approach misses the object.
    """
    N = len(grasps)
    p = np.array([g.point for g in grasps]).reshape(N, 3)
    v = np.array([g.approach for g in grasps]).reshape(N, 3)
    golden = np.pi * (3 - np.sqrt(5))
    k = np.arange(samples)
    disc = (
        cup.radius
        * np.sqrt((k + 0.5) / samples)[:, None]
        * np.c_[np.cos(golden * k), np.sin(golden * k)]
    )
    from dexnet.contacts import tangent_frames

    t1, t2 = tangent_frames(v)
    standoff = _standoff(obj, cup)
    origins = (
        p[:, None]
        - standoff * v[:, None]
        + disc[None, :, 0, None] * t1[:, None]
        + disc[None, :, 1, None] * t2[:, None]
    )
    d, _, _ = caster_for(obj).first_hit(origins.reshape(-1, 3), np.repeat(v, samples, axis=0))
    d = d.reshape(N, samples)
    hit_all = np.isfinite(d).all(axis=1)
    pts = origins + np.where(np.isfinite(d), d, 0.0)[..., None] * v[:, None]
    centered = pts - pts.mean(axis=1, keepdims=True)
    covariance = np.einsum("nki,nkj->nij", centered, centered) / samples  # (N, 3, 3), m²
    # The smallest eigenvalue of this PSD matrix is the mean squared distance to the best-fit
    # plane. For a flat patch it is 0 up to round-off on either side (-1e-32 m² on a carton's
    # wall); clamp it, else sqrt gives NaN and NaN < tol made the flattest patches "not planar".
    # Points are finite (misses are set to 0 above and rejected by hit_all), so nothing else
    # can make it negative or NaN.
    rms = np.sqrt(np.maximum(np.linalg.eigvalsh(covariance)[:, 0], 0.0))
    planar = hit_all & (rms < PLANARITY_TOL * cup.radius)
    centroid = obj.mass_properties.center_of_mass
    distance = np.linalg.norm(pts.mean(axis=1) - centroid, axis=1)
    return np.where(planar, 1.0 / np.maximum(distance, 1e-6), 0.0)
