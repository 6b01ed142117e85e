"""Full-state oracles: the best robust grasp on the true mesh in its true pose.

The oracle sees what no policy sees: the object's mesh and pose. It samples antipodal
(parallel jaw) or suction grasps on the mesh, keeps the collision-free ones (gripper vs
object and table; for suction, the cup housing above the table), scores them with the
robust metric of the benchmark's analytic judge and picks the best. Its q is the fraction
of perturbed samples that pass the analytic threshold (an estimate of P(success)).
"""

from __future__ import annotations

import time

import numpy as np

from dexnet.bench.judge import FC_THRESHOLD, RWR_THRESHOLD, BenchPlan
from dexnet.bench.settings import BENCH_SUCTION_QUALITY
from dexnet.errors import ConfigError

__all__ = [
    "POSITIVE_THRESHOLD",
    "best_candidate",
    "jaw_candidates",
    "plan_oracle",
    "suction_candidates",
]

#: Metric above which the training labels call a grasp of each gripper a success.
POSITIVE_THRESHOLD = {"parallel_jaw": FC_THRESHOLD, "suction": RWR_THRESHOLD}


def _no_grasp(kind: str, start: float) -> BenchPlan:
    return BenchPlan(kind, None, None, declined=True, planning_time=time.perf_counter() - start)


def jaw_candidates(obj, T_world_obj, gripper, rng, num_samples, blocked=None) -> list[tuple]:
    """Collision-free antipodal grasps on the true mesh, scored by the analytic judge's metric.

    Parameters
    ----------
    obj : GraspableObject
    T_world_obj : (4, 4) float
        True object pose (world = table frame, z up).
    gripper : ParallelJawGripper
    rng : numpy.random.Generator
    num_samples : int
        Grasp axes sampled on the mesh.
    blocked : callable, optional
        ``blocked(T_obj_grasp (N, 4, 4)) -> (N,) bool``: other obstacles (a heap's objects).

    Returns
    -------
    list of (mean robust FC, q, T_obj_grasp (4, 4), width m)
        q is the fraction of perturbed samples above the threshold; sampling order.
    """
    from dexnet import quality
    from dexnet.grippers import GripperCollisionChecker
    from dexnet.sampling import AntipodalSamplerConfig, antipodal_grasps

    config = AntipodalSamplerConfig(num_approach_angles=8)
    grasps = antipodal_grasps(
        obj, gripper, num_samples, rng=rng, config=config, T_table_obj=T_world_obj
    )
    if not grasps:
        return []
    frames = np.array([g.T_obj_grasp for g in grasps])
    checker = GripperCollisionChecker(gripper, obj.mesh)
    free = ~checker.collides(frames, gripper.max_width)
    free &= ~checker.table_collides(frames, T_world_obj, gripper.max_width)
    if blocked is not None and free.any():
        free[free] = ~blocked(frames[free])
    grasps = [g for g, ok in zip(grasps, free, strict=True) if ok]
    if not grasps:
        return []
    result = quality.robust("ferrari_canny", obj, grasps, gripper, rng=rng)
    return [
        (float(result.mean[i]), float(np.mean(result.samples[i] > FC_THRESHOLD)),
         g.T_obj_grasp, float(g.width))
        for i, g in enumerate(grasps)
    ]  # fmt: skip


def suction_candidates(obj, T_world_obj, suction, rng, num_samples, blocked=None) -> list[tuple]:
    """Suction grasps from above on the true mesh, scored by robust wrench resistance.

    Parameters as :func:`jaw_candidates`; ``blocked(grasps) -> (N,) bool`` receives the
    :class:`SuctionGrasp` list (object frame).

    Returns
    -------
    list of (RWR, q = RWR, T_obj_grasp (4, 4) with z = approach, None)
    """
    from dexnet import quality
    from dexnet.sampling import suction_grasps

    grasps = suction_grasps(obj, suction, num_samples, rng=rng, T_table_obj=T_world_obj)
    # the cup comes from above: keep approaches pointing down into the object
    grasps = [g for g in grasps if float(T_world_obj[:3, :3] @ g.approach @ [0, 0, 1]) < 0]
    if grasps and blocked is not None:
        grasps = [g for g, hit in zip(grasps, blocked(grasps), strict=True) if not hit]
    if not grasps:
        return []
    down = T_world_obj[:3, :3].T @ np.array([0.0, 0.0, -1.0])
    result = quality.robust_suction(obj, suction, grasps, BENCH_SUCTION_QUALITY, rng=rng, down=down)
    # RWR is already P(seal and resist) [7.7.3]
    return [
        (float(result.mean[i]), float(result.mean[i]), _suction_frame(g.point, g.approach), None)
        for i, g in enumerate(grasps)
    ]


def best_candidate(candidates: list[tuple], gripper: str):
    """``(positive, q, T_grasp, width)`` of the best of one gripper's candidates, or None.

    Best by the candidates' metric (mean robust Ferrari-Canny, or robust wrench
    resistance); positive when that metric exceeds the gripper's :data:`POSITIVE_THRESHOLD`.

    Parameters
    ----------
    candidates : list of (metric, q, T_grasp, width)
        As :func:`jaw_candidates` or :func:`suction_candidates` return them: ``T_grasp``
        (4, 4) float64 in whatever frame the caller used (object frame there, world frame
        in :mod:`dexnet.bench.heap_oracle`), ``width`` in meters or None for suction.
    gripper : str
        ``"parallel_jaw"`` or ``"suction"``: the key of :data:`POSITIVE_THRESHOLD`.

    Returns
    -------
    tuple or None
        ``(positive: bool, q: float, T_grasp, width)`` of the highest metric (first on
        ties); None for no candidates.
    """
    if not candidates:
        return None
    metric, q, T_grasp, width = candidates[int(np.argmax([c[0] for c in candidates]))]
    return metric > POSITIVE_THRESHOLD[gripper], q, T_grasp, width


def plan_oracle(
    kind: str,
    obj,
    T_world_obj: np.ndarray,
    T_world_camera: np.ndarray,
    rng: np.random.Generator,
    parallel_jaw,
    suction,
    num_samples: int = 50,
    calibration=None,
) -> BenchPlan:
    """Plan with full state (see the module docstring).

    Parameters
    ----------
    kind : str
        ``"parallel_jaw"``, ``"suction"`` or ``"composite"``: the better of the two best
        grasps, a positive one (the judge's label: mean robust Ferrari-Canny above
        ``FC_THRESHOLD``, robust wrench resistance above ``RWR_THRESHOLD``) before the other,
        then by q calibrated to physics per gripper (q estimates P(success) under the
        analytic model: the fraction of perturbed samples above the threshold, and robust
        wrench resistance).
    obj : GraspableObject
    T_world_obj, T_world_camera : (4, 4) float
        True object pose on the table and the camera pose (world = table frame).
    rng : numpy.random.Generator
    parallel_jaw : ParallelJawGripper
    suction : SuctionGripper
    num_samples : int
        Grasp axes (suction: points) sampled on the mesh.
    calibration : dexnet.bench.calibration.Calibration, optional
        q → P(success) per gripper, which the composite oracle compares (default: the
        shipped one; :mod:`dexnet.bench.calibration`).

    Returns
    -------
    BenchPlan
        ``pose`` is ``T_camera_grasp``; declined when no collision-free grasp exists. Its q
        is the uncalibrated q.

    Raises
    ------
    ConfigError
        ``kind`` is not ``"parallel_jaw"``, ``"suction"`` or ``"composite"``.
    """
    from dexnet.geometry import invert_transform

    if kind not in ("parallel_jaw", "suction", "composite"):
        raise ConfigError(f"unknown oracle kind {kind!r}")
    start = time.perf_counter()
    if calibration is None and kind == "composite":
        from dexnet.bench.calibration import default_calibration

        calibration = default_calibration()
    best = None  # ((positive, p, q), gripper, T_obj_grasp, width)
    for gripper in ("parallel_jaw", "suction") if kind == "composite" else (kind,):
        if gripper == "suction":
            candidates = suction_candidates(obj, T_world_obj, suction, rng, num_samples)
        else:
            candidates = jaw_candidates(obj, T_world_obj, parallel_jaw, rng, num_samples)
        found = best_candidate(candidates, gripper)
        if found is None:
            continue
        positive, q, T_obj_grasp, width = found
        p = calibration.probability(gripper, q) if calibration is not None else q
        rank = (positive, p, q)
        if best is None or rank > best[0]:
            best = (rank, gripper, T_obj_grasp, width)
    if best is None:
        return _no_grasp("parallel_jaw" if kind == "composite" else kind, start)
    (_, _, q), gripper, T_obj_grasp, width = best
    pose = invert_transform(T_world_camera) @ T_world_obj @ T_obj_grasp
    return BenchPlan(gripper, pose, q, width, False, time.perf_counter() - start)


def _suction_frame(point: np.ndarray, approach: np.ndarray) -> np.ndarray:
    """A 4×4 frame with origin ``point`` and z = ``approach`` (x, y arbitrary but fixed)."""
    z = np.asarray(approach, dtype=np.float64)
    z = z / np.linalg.norm(z)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, np.cross(z, x), z, point
    return T
