"""Whether the heap supervisor's jaw failures come from the shape the physics collides.

The physics collides each object's convex parts (CoACD), the supervisor analyses the mesh
(``benchmarks/collision_fidelity.py``: the parts stand up to ~3 mm proud of it). For every
parallel-jaw attempt of the supervisor in a bin run's records (failures, and as many
successes for contrast), this replays the heap to that attempt and scores the executed grasp
by its robust Ferrari-Canny q (fraction of perturbed samples above the label threshold) on the
mesh and on the triangle soup of the physics' parts. If failures were artefacts of the mesh
standing in for the parts, their q on the parts would drop.

    python benchmarks/heap_jaw_geometry.py --out docs/benchmarks/2026-12-17/heaps/bin-10-20heaps \
        --num-objects 10 --episodes 20 --source mixed [--successes 8]

Prints one row per attempt and the mean q of each group on both shapes.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

import numpy as np

from dexnet.bench.bin import BinBenchConfig
from dexnet.bench.oracle import FC_THRESHOLD
from dexnet.bench.replay import (
    attempt_rng,
    build_heap,
    execute_attempt,
    plan_attempt,
    resolve_policies,
)
from dexnet.geometry import invert_transform
from dexnet.grasps import ParallelJawGrasp
from dexnet.quality import robust

POLICY = "oracle-composite"


def _q(obj, grasp, gripper) -> float:
    result = robust("ferrari_canny", obj, [grasp], gripper, rng=np.random.default_rng(0))
    return float(np.mean(result.samples > FC_THRESHOLD))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True, help="Bin benchmark directory.")
    parser.add_argument("--num-objects", type=int, default=10)
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--source", default="mixed")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--successes", type=int, default=8, help="Successful jaw attempts.")
    args = parser.parse_args()
    config = BinBenchConfig(
        episodes=args.episodes, num_objects=args.num_objects, source=args.source, seed=args.seed
    )
    (bench_policy,), _ = resolve_policies([POLICY], None, None)
    records = [json.loads(line) for line in (args.out / "episodes.jsonl").open()]
    records = {r["episode"]: r for r in records if r["policy"] == POLICY}
    wanted: dict[int, list[int]] = {}
    successes = 0
    for episode, record in sorted(records.items()):
        for k, attempt in enumerate(record["attempts"]):
            if attempt["gripper"] != "parallel_jaw" or attempt["declined"]:
                continue
            if not attempt["success"] or successes < args.successes:
                successes += attempt["success"]
                wanted.setdefault(episode, []).append(k)
    rows = []
    print(
        f"{'episode':>7s} {'attempt':>7s} {'object':28s} {'q plan':>6s} {'q mesh':>6s} "
        f"{'q parts':>7s}  outcome"
    )
    for episode, attempts in sorted(wanted.items()):
        world, camera, snapshot = build_heap(config, episode)
        world.restore(snapshot)
        for k in range(max(attempts) + 1):
            rng = attempt_rng(config, episode, bench_policy.name, k)
            planned = plan_attempt(world, camera, bench_policy, rng, config)
            if k in attempts and planned.target is not None:
                key = planned.target
                obj, T = world.object(key), world.pose(key)
                T_obj_grasp = invert_transform(T) @ camera.T_world_camera @ planned.plan.pose
                grasp = ParallelJawGrasp(
                    T_obj_grasp[:3, 3], T_obj_grasp[:3, 0], world.parallel_jaw.max_width
                )
                parts = dataclasses.replace(obj, mesh=world.collision_shape(key).mesh)
                success = records[episode]["attempts"][k]["success"]
                row = (
                    episode,
                    k,
                    key,
                    planned.plan.q,
                    _q(obj, grasp, world.parallel_jaw),
                    _q(parts, grasp, world.parallel_jaw),
                    success,
                )
                rows.append(row)
                print(
                    f"{row[0]:7d} {row[1]:7d} {row[2]:28s} {row[3]:6.2f} {row[4]:6.2f} "
                    f"{row[5]:7.2f}  {'held' if success else 'failed'}",
                    flush=True,
                )
            execute_attempt(world, camera, planned, rng)
    for label, group in (
        ("failed", [r for r in rows if not r[6]]),
        ("held", [r for r in rows if r[6]]),
    ):
        if group:
            mesh, parts = np.mean([r[4] for r in group]), np.mean([r[5] for r in group])
            print(
                f"{label}: {len(group)} attempts, mean q on the mesh {mesh:.2f}, "
                f"on the parts {parts:.2f}"
            )


if __name__ == "__main__":
    main()
