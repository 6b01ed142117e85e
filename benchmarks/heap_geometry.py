"""Heap label geometry: pruned point-in-region tests and shared checkers, against brute force.

The heap judge and supervisor test, for every candidate grasp, whether any surface point of
any object lies between the jaws (``between_jaws_many``, ``pinches_neighbour``) or in the
cup lip's path (``cup_touches_neighbour``). The library prunes (candidate, object) pairs
whose bounding spheres cannot meet; the brute-force references here test every point of
every object, as the code did before. Both run side by side on one 20-object heap with
grasps scattered around the objects, must agree exactly, and the ratio of their times is
printed. It also times the jaw collision check with collision checkers built afresh (as per
heap state before :class:`~dexnet.bench.heap_oracle.CheckerCache`) against checkers reused
from an earlier state of the same heap.

    python benchmarks/heap_geometry.py [--objects 20] [--grasps 600] [--repeat 3]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.spatial.transform import Rotation

from dexnet.bench import heap_oracle as H
from dexnet.bench.bin import BinBenchConfig, build_heap
from dexnet.bench.heap_judge import HeapJudge


def jaw_box(gripper):
    """(half_y, z_low, z_high) of the closing-jaw box, as the library builds it."""
    finger = gripper.finger_boxes(gripper.max_width)[0]
    half_y = 0.5 * gripper.finger_width + H.PINCH_MARGIN
    return half_y, finger.center[2] - 0.5 * finger.size[2], finger.center[2] + 0.5 * finger.size[2]


def brute_between(judge: HeapJudge, T_world_grasp, widths) -> list[list[str]]:
    """Every object's every cloud point against every jaw box."""
    half_y, z_low, z_high = jaw_box(judge.world.parallel_jaw)
    half_x = 0.5 * np.asarray(widths)[:, None]
    T = np.linalg.inv(T_world_grasp)
    found = [[] for _ in range(len(T))]
    for key in judge.world.keys:
        local = np.einsum("pij,mj->pmi", T[:, :3, :3], judge.obstacles.cloud(key))
        local += T[:, None, :3, 3]
        box = (np.abs(local[..., 0]) < half_x) & (np.abs(local[..., 1]) < half_y)
        box &= (local[..., 2] > z_low) & (local[..., 2] < z_high)
        for p in np.flatnonzero(box.any(axis=1)):
            found[p].append(key)
    return found


def brute_pinch(obstacles, T_world_grasp, skip: str) -> np.ndarray:
    half_y, z_low, z_high = jaw_box(obstacles.parallel_jaw)
    half_x = 0.5 * obstacles.parallel_jaw.max_width
    T = np.linalg.inv(T_world_grasp)
    hit = np.zeros(len(T), dtype=bool)
    for key in obstacles._neighbour_keys(skip):
        local = np.einsum("nij,mj->nmi", T[:, :3, :3], obstacles.cloud(key)) + T[:, None, :3, 3]
        inside = (np.abs(local[..., 0]) < half_x) & (np.abs(local[..., 1]) < half_y)
        hit |= (inside & (local[..., 2] > z_low) & (local[..., 2] < z_high)).any(axis=1)
    return hit


def brute_cup(obstacles, points, approaches, skip: str) -> np.ndarray:
    cup = obstacles.suction
    radius = cup.radius + H.CUP_MARGIN
    hit = np.zeros(len(points), dtype=bool)
    for key in obstacles._neighbour_keys(skip):
        offset = obstacles.cloud(key)[None] - points[:, None]
        along = np.einsum("nmi,ni->nm", offset, approaches)
        radial = np.linalg.norm(offset - along[..., None] * approaches[:, None], axis=2)
        hit |= ((along > -cup.height) & (along < H.CUP_REACH) & (radial < radius)).any(axis=1)
    return hit


def timed(function, repeat: int):
    best, out = np.inf, None
    for _ in range(repeat):
        start = time.perf_counter()
        out = function()
        best = min(best, time.perf_counter() - start)
    return best, out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", type=int, default=20)
    parser.add_argument("--grasps", type=int, default=600)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    config = BinBenchConfig(episodes=1, num_objects=args.objects, source="mixed", seed=args.seed)
    world, camera, _ = build_heap(config, 0)
    judge = HeapJudge(world, camera.T_world_camera)
    obstacles = judge.obstacles
    rng = np.random.default_rng(args.seed)
    keys = list(world.keys)
    near_object = [world.pose(keys[i])[:3, 3] for i in rng.integers(0, len(keys), args.grasps)]
    T = np.tile(np.eye(4), (args.grasps, 1, 1))
    T[:, :3, :3] = Rotation.random(args.grasps, random_state=args.seed).as_matrix()
    T[:, :3, 3] = np.array(near_object) + rng.normal(0.0, 0.03, (args.grasps, 3))
    widths = rng.uniform(0.0, world.parallel_jaw.max_width, args.grasps)
    for key in keys:
        obstacles.cloud(key)  # the clouds are built once per state in both paths
    rows = []
    cases = [
        ("between_jaws_many", lambda: brute_between(judge, T, widths),
         lambda: judge.between_jaws_many(T, widths)),
        ("pinches_neighbour", lambda: brute_pinch(obstacles, T, keys[0]),
         lambda: obstacles.pinches_neighbour(T, keys[0])),
        ("cup_touches_neighbour", lambda: brute_cup(obstacles, T[:, :3, 3], T[:, :3, 2], keys[0]),
         lambda: obstacles.cup_touches_neighbour(T[:, :3, 3], T[:, :3, 2], keys[0])),
    ]  # fmt: skip
    for name, brute, pruned in cases:
        t_brute, want = timed(brute, args.repeat)
        t_pruned, got = timed(pruned, args.repeat)
        same = want == got if isinstance(want, list) else bool(np.array_equal(want, got))
        if not same:
            raise SystemExit(f"{name}: the pruned test disagrees with brute force")
        rows.append((name, t_brute, t_pruned))

    width = world.parallel_jaw.max_width

    def fresh():
        return H._Obstacles(world, world.parallel_jaw, world.suction).jaw_collides(T, width, "")

    shared = H.CheckerCache()
    H._Obstacles(world, world.parallel_jaw, world.suction, shared).jaw_collides(T, width, "")

    def reused():
        return H._Obstacles(world, world.parallel_jaw, world.suction, shared).jaw_collides(
            T, width, ""
        )

    t_fresh, want = timed(fresh, args.repeat)
    t_reused, got = timed(reused, args.repeat)
    if not np.array_equal(want, got):
        raise SystemExit("jaw_collides: reused checkers disagree with fresh ones")
    rows.append(("jaw_collides (checkers fresh vs reused)", t_fresh, t_reused))
    print(f"{args.objects} objects, {args.grasps} grasps, best of {args.repeat}; results equal")
    print(f"{'check':42s} {'before s':>9s} {'now s':>8s} {'speed-up':>9s}")
    for name, before, now in rows:
        print(f"{name:42s} {before:9.3f} {now:8.3f} {before / now:8.1f}×")


if __name__ == "__main__":
    main()
