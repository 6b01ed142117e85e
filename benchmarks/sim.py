"""Physics throughput: grasp trials per second (tabletop) and heap drops per second.

    python benchmarks/sim.py [--trials 20] [--heaps 5] [--decomposition auto|hull]

Tabletop trials restore one settled snapshot and execute grasps at jittered poses: a
parallel-jaw grasp across a 3 × 10 × 3 cm bar and a suction grasp within 8 mm of the top
center of a 5.7 cm cube (each trial includes settling afterwards). Heaps drop 5 and 10
random_urdfs objects into the bin; collision shapes are computed (or read from the cache)
before timing, and that one-off cost is printed separately.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import trimesh

import dexnet
from dexnet.objects import make_object
from dexnet.sim import (
    PhysicsWorld,
    SimConfig,
    collision_shape,
    drop_heap,
    execute_parallel_jaw,
    execute_suction,
)


def _rate(label: str, seconds: list[float], extra: str = "") -> None:
    mean = float(np.mean(seconds))
    print(f"{label:<34} {1.0 / mean:7.2f} /s   {1000 * mean:7.1f} ms each  {extra}")


def bench_jaw(trials: int, rng: np.random.Generator) -> None:
    bar = make_object(trimesh.creation.box([0.03, 0.10, 0.03]), key="bar")
    T = np.eye(4)
    T[:3, :3] = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]
    T[2, 3] = 0.015
    world = PhysicsWorld()
    world.place_object(bar, T)
    world.settle()
    state = world.snapshot()
    seconds, held, sim = [], 0, []
    for _ in range(trials):
        world.restore(state)
        grasp = np.eye(4)
        grasp[:3, :3] = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]
        grasp[:3, 3] = [rng.normal(0, 0.002), rng.uniform(-0.04, 0.04), 0.015]
        start = time.perf_counter()
        outcome = execute_parallel_jaw(world, grasp)
        seconds.append(time.perf_counter() - start)
        held += outcome.success
        sim.append(outcome.sim_time)
    _rate(
        "tabletop parallel-jaw trials",
        seconds,
        f"held {held}/{trials}, {np.mean(sim):.2f} s simulated per trial",
    )


def bench_suction(trials: int, rng: np.random.Generator) -> None:
    cube = dexnet.objects.load("builtin/box-00")
    world = PhysicsWorld()
    world.place_object(cube, dexnet.objects.stable_poses(cube)[0].T_table_obj)
    world.settle()
    state = world.snapshot()
    top = world.pose(cube.key)[:3, 3] + [0.0, 0.0, cube.extents[2] / 2]
    seconds, held, sim = [], 0, []
    for _ in range(trials):
        world.restore(state)
        point = top + [rng.uniform(-0.008, 0.008), rng.uniform(-0.008, 0.008), 0.0]
        start = time.perf_counter()
        outcome = execute_suction(world, point, np.array([0.0, 0.0, -1.0]))
        seconds.append(time.perf_counter() - start)
        held += outcome.success
        sim.append(outcome.sim_time)
    _rate(
        "tabletop suction trials",
        seconds,
        f"held {held}/{trials}, {np.mean(sim):.2f} s simulated per trial",
    )


def bench_heaps(sizes: list[int], heaps: int, config: SimConfig) -> None:
    keys = [f"pybullet/random_urdfs/{i:03d}" for i in range(max(sizes))]
    objects = [dexnet.objects.load(key) for key in keys]
    start = time.perf_counter()
    shapes = [collision_shape(o.mesh, config.decomposition) for o in objects]
    parts = sum(len(s.parts) for s in shapes)
    print(
        f"collision shapes ({config.decomposition.method}): {len(shapes)} objects, "
        f"{parts} parts, {time.perf_counter() - start:.1f} s (cached after the first run)"
    )
    for n in sizes:
        seconds, sim = [], []
        for seed in range(heaps):
            start = time.perf_counter()
            world, _ = drop_heap(objects[:n], np.random.default_rng(seed), config=config)
            seconds.append(time.perf_counter() - start)
            sim.append(world.sim_time)
        _rate(f"heap drops, {n} objects", seconds, f"{np.mean(sim):.2f} s simulated per heap")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--heaps", type=int, default=5)
    parser.add_argument("--decomposition", default="auto", choices=["auto", "hull", "coacd"])
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    bench_jaw(args.trials, rng)
    bench_suction(args.trials, rng)
    bench_heaps([5, 10], args.heaps, SimConfig(decomposition={"method": args.decomposition}))


if __name__ == "__main__":
    main()
