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

from dexnet.bench.judge import FC_THRESHOLD, BenchPlan

__all__ = ["plan_oracle"]


def _no_grasp(kind: str, start: float) -> BenchPlan:
    return BenchPlan(kind, None, None, declined=True, planning_time=time.perf_counter() - start)


def plan_oracle(
    kind: str,
    obj,
    T_world_obj: np.ndarray,
    T_world_camera: np.ndarray,
    rng: np.random.Generator,
    parallel_jaw,
    suction,
    num_samples: int = 50,
) -> BenchPlan:
    """Plan with full state (see the module docstring).

    Parameters
    ----------
    kind : str
        ``"parallel_jaw"`` or ``"suction"``.
    obj : GraspableObject
    T_world_obj, T_world_camera : (4, 4) float
        True object pose on the table and the camera pose (world = table frame).
    rng : numpy.random.Generator
    parallel_jaw : ParallelJawGripper
    suction : SuctionGripper
    num_samples : int
        Grasp axes (suction: points) sampled on the mesh.

    Returns
    -------
    BenchPlan
        ``pose`` is ``T_camera_grasp``; declined when no collision-free grasp exists.
    """
    from dexnet import quality
    from dexnet.geometry import invert_transform
    from dexnet.grippers import GripperCollisionChecker
    from dexnet.sampling import AntipodalSamplerConfig, antipodal_grasps, suction_grasps

    start = time.perf_counter()
    T_camera_obj = invert_transform(T_world_camera) @ T_world_obj
    down = T_world_obj[:3, :3].T @ np.array([0.0, 0.0, -1.0])
    if kind == "suction":
        grasps = suction_grasps(obj, suction, num_samples, rng=rng, T_table_obj=T_world_obj)
        if not grasps:
            return _no_grasp(kind, start)
        # the cup comes from above: keep approaches pointing down into the object
        grasps = [g for g in grasps if float(T_world_obj[:3, :3] @ g.approach @ [0, 0, 1]) < 0]
        if not grasps:
            return _no_grasp(kind, start)
        result = quality.robust_suction(obj, suction, grasps, rng=rng, down=down)
        best = int(np.argmax(result.mean))
        g = grasps[best]
        T = _suction_frame(g.point, g.approach)
        q = float(result.mean[best])  # RWR is already P(seal and resist) [7.7.3]
        pose = T_camera_obj @ T
        return BenchPlan(kind, pose, q, None, False, time.perf_counter() - start)
    config = AntipodalSamplerConfig(num_approach_angles=8)
    grasps = antipodal_grasps(
        obj, parallel_jaw, num_samples, rng=rng, config=config, T_table_obj=T_world_obj
    )
    if not grasps:
        return _no_grasp(kind, start)
    frames = np.array([g.T_obj_grasp for g in grasps])
    checker = GripperCollisionChecker(parallel_jaw, obj.mesh)
    free = ~checker.collides(frames, parallel_jaw.max_width) & ~checker.table_collides(
        frames, T_world_obj, parallel_jaw.max_width
    )
    grasps = [g for g, ok in zip(grasps, free, strict=True) if ok]
    if not grasps:
        return _no_grasp(kind, start)
    result = quality.robust("ferrari_canny", obj, grasps, parallel_jaw, rng=rng)
    best = int(np.argmax(result.mean))
    q = float(np.mean(result.samples[best] > FC_THRESHOLD))
    pose = T_camera_obj @ grasps[best].T_obj_grasp
    return BenchPlan(kind, pose, q, float(grasps[best].width), False, time.perf_counter() - start)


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
