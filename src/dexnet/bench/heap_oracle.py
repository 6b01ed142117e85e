"""Full-state oracle for a heap in a bin: the best robust grasp on the objects on top.

Like :func:`dexnet.bench.oracle.plan_oracle` (whose candidate functions it filters further)
it sees the true meshes and poses. It takes the ``max_objects`` objects whose highest point
is highest (the ones on top), samples grasps on each, keeps those whose gripper clears
everything in the bin (approximately: the parallel-jaw collision boxes, or the suction
housing, checked against the grasped object, every other object's mesh at its pose, the bin
walls and the table plane), scores the survivors with the robust metric of the analytic
judge, and picks the best over all objects.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from dexnet.bench.judge import BenchPlan
from dexnet.bench.oracle import jaw_candidates, suction_candidates
from dexnet.geometry import invert_transform

__all__ = ["HeapPick", "plan_heap_oracle", "top_objects"]


@dataclass(frozen=True)
class HeapPick:
    """The oracle's plan and the object it chose (None when it declined)."""

    plan: BenchPlan
    key: str | None


def top_objects(world, max_objects: int) -> list[str]:
    """Keys of the ``max_objects`` objects whose highest vertex is highest (world z), top first."""
    heights = []
    for key in world.keys:
        T = world.pose(key)
        vertices = np.asarray(world.object(key).mesh.vertices, dtype=np.float64)
        heights.append(float((vertices @ T[:3, :3].T + T[:3, 3])[:, 2].max()))
    order = np.argsort(-np.asarray(heights), kind="stable")
    return [world.keys[int(i)] for i in order[:max_objects]]


class _Obstacles:
    """Everything in the bin (meshes at their world poses, the bin walls), checkers cached."""

    def __init__(self, world, parallel_jaw, suction):
        self.parallel_jaw, self.suction = parallel_jaw, suction
        self.items = [(world.object(k).mesh, world.pose(k)) for k in world.keys]
        self.keys = list(world.keys)
        walls = world.bin_mesh()
        if walls is not None:
            self.items.append((walls, np.eye(4)))
            self.keys.append(None)
        self._jaw: dict[int, object] = {}
        self._cup: dict[int, object] = {}

    def jaw_collides(self, T_world_grasp: np.ndarray, width: float, skip: str) -> np.ndarray:
        """(N,) bool: the swept jaw boxes at (N, 4, 4) world poses touch another obstacle."""
        from dexnet.grippers import GripperCollisionChecker

        hit = np.zeros(len(T_world_grasp), dtype=bool)
        for i, ((mesh, T_world_mesh), key) in enumerate(zip(self.items, self.keys, strict=True)):
            if key == skip or hit.all():
                continue
            if i not in self._jaw:
                self._jaw[i] = GripperCollisionChecker(self.parallel_jaw, mesh)
            todo = ~hit
            T_mesh_grasp = invert_transform(T_world_mesh) @ T_world_grasp[todo]
            hit[todo] = self._jaw[i].collides(T_mesh_grasp, width)
        return hit

    def housing_collides(self, apexes: np.ndarray, approaches: np.ndarray, skip: str):
        """(N,) bool: the swept suction housing (world apexes, approaches) touches another."""
        from dexnet.grippers.suction_collision import SuctionCollisionChecker

        hit = np.zeros(len(apexes), dtype=bool)
        for i, ((mesh, T_world_mesh), key) in enumerate(zip(self.items, self.keys, strict=True)):
            if key == skip or hit.all():
                continue
            if i not in self._cup:
                self._cup[i] = SuctionCollisionChecker(self.suction, mesh)
            T = invert_transform(T_world_mesh)
            todo = ~hit
            points = apexes[todo] @ T[:3, :3].T + T[:3, 3]
            hit[todo] = self._cup[i].collides(points, approaches[todo] @ T[:3, :3].T)
        return hit


def _jaw_candidates(obj, T_world_obj, obstacles, key, rng, num_samples):
    """:func:`jaw_candidates` that also clear the rest of the heap, world-frame poses."""

    def blocked(frames):
        return obstacles.jaw_collides(T_world_obj @ frames, obstacles.parallel_jaw.max_width, key)

    found = jaw_candidates(obj, T_world_obj, obstacles.parallel_jaw, rng, num_samples, blocked)
    return [(m, q, T_world_obj @ T, w) for m, q, T, w in found]


def _suction_candidates(obj, T_world_obj, obstacles, key, rng, num_samples):
    """:func:`suction_candidates` whose housing clears the heap, world-frame poses."""
    cup = obstacles.suction
    R, t = T_world_obj[:3, :3], T_world_obj[:3, 3]

    def blocked(grasps):
        approaches = np.array([g.approach / np.linalg.norm(g.approach) for g in grasps]) @ R.T
        apexes = np.array([g.point for g in grasps]) @ R.T + t - cup.height * approaches
        return obstacles.housing_collides(apexes, approaches, key)

    found = suction_candidates(obj, T_world_obj, cup, rng, num_samples, blocked)
    return [(m, q, T_world_obj @ T, w) for m, q, T, w in found]


def plan_heap_oracle(
    kind: str,
    world,
    T_world_camera: np.ndarray,
    rng: np.random.Generator,
    num_samples: int = 50,
    max_objects: int = 3,
) -> HeapPick:
    """Plan with full state in a heap (see the module docstring).

    Parameters
    ----------
    kind : str
        ``"parallel_jaw"`` or ``"suction"``.
    world : dexnet.sim.PhysicsWorld
        The settled heap (objects in the world, the bin).
    T_world_camera : (4, 4) float
        Camera pose (world = table frame, z up).
    rng : numpy.random.Generator
    num_samples : int
        Grasp axes (suction: points) sampled per object.
    max_objects : int
        How many objects from the top of the heap are considered.

    Returns
    -------
    HeapPick
        ``plan.pose`` is ``T_camera_grasp``; declined when no collision-free grasp exists.
    """
    start = time.perf_counter()
    obstacles = _Obstacles(world, world.parallel_jaw, world.suction)
    candidates = _suction_candidates if kind == "suction" else _jaw_candidates
    best = None
    for key in top_objects(world, max_objects):
        for item in candidates(world.object(key), world.pose(key), obstacles, key, rng,
                               num_samples):  # fmt: skip
            if best is None or item[0] > best[0][0]:
                best = (item, key)
    if best is None:
        plan = BenchPlan(kind, None, None, declined=True)
        return HeapPick(_timed(plan, start), None)
    (_, q, T_world_grasp, width), key = best
    pose = invert_transform(T_world_camera) @ T_world_grasp
    return HeapPick(_timed(BenchPlan(kind, pose, q, width), start), key)


def _timed(plan: BenchPlan, start: float) -> BenchPlan:
    from dataclasses import replace

    return replace(plan, planning_time=time.perf_counter() - start)
