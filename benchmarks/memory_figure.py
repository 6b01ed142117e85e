"""Draw what the failure memory masks: one bin episode until a failure is remembered.

Runs ``dexnet-4.0-memory`` on one heap of training objects (the pool of
``benchmarks/memory_validation.py``) until an attempt fails, then plans the next attempt and
draws its depth image, the segments (:mod:`dexnet.policy.segments`), the pixels masked per
gripper and the grasp chosen instead.

    python benchmarks/memory_figure.py --num-objects 20 --out memory.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from dexnet.bench.bin import BinBenchConfig, build_heap, plan_attempt, run_attempt
from dexnet.bench.policies import resolve_policies
from dexnet.viz.plans import depth_colors, draw_grasps


def main() -> None:
    from memory_validation import validation_pool

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-objects", type=int, default=20)
    parser.add_argument("--episode", type=int, default=0)
    parser.add_argument("--max-attempts", type=int, default=15)
    parser.add_argument("--out", type=Path, default=Path("memory.png"))
    args = parser.parse_args()
    (bp,), _ = resolve_policies(["dexnet-4.0-memory"])
    config = BinBenchConfig(episodes=1, num_objects=args.num_objects,
                            objects=tuple(validation_pool(0)))  # fmt: skip
    world, camera, snapshot = build_heap(config, args.episode)
    world.restore(snapshot)
    bp.policy.reset()
    attempt = 0
    while attempt < args.max_attempts and not bp.policy.memory.failures:
        record = run_attempt(world, camera, bp, config, args.episode, attempt)
        print(f"attempt {attempt}: {record['gripper']} {record['outcome']}")
        attempt += 1
    if not bp.policy.memory.failures:
        raise SystemExit(f"no failure in {attempt} attempts: try another --episode")
    planned = plan_attempt(world, camera, bp, np.random.default_rng(0), config)
    observation = planned.observation
    labels = bp.policy.memory.segments(observation)
    exclusions = bp.policy.memory.exclusions(observation, labels)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    axes[0].imshow(depth_colors(observation.depth, observation.object_mask))
    axes[0].set_title(f"attempt {attempt}: the depth image")
    rng = np.random.default_rng(1)
    colors = rng.uniform(0.25, 1.0, (labels.max() + 1, 3))
    colors[0] = 0.0
    axes[1].imshow(colors[labels])
    axes[1].set_title(f"{labels.max()} segments")
    overlay = depth_colors(observation.depth, observation.object_mask).astype(float) / 255.0
    tint = {"parallel_jaw": np.array([1.0, 0.1, 0.1]), "suction": np.array([0.1, 0.3, 1.0])}
    for kind, mask in exclusions.items():
        overlay[mask] = 0.4 * overlay[mask] + 0.6 * tint[kind]
    axes[2].imshow(overlay)
    if planned.action is not None:
        draw_grasps(axes[2], planned.action, labels=False)
    kinds = ", ".join(f"{k.replace('_', ' ')} {'red' if k == 'parallel_jaw' else 'blue'}"
                      for k in exclusions)  # fmt: skip
    axes[2].set_title(f"masked ({kinds}) and the plan: {planned.plan.kind.replace('_', ' ')}")
    for ax in axes:
        ax.set_axis_off()
    fig.tight_layout()
    fig.savefig(args.out, dpi=90)
    print(f"figure → {args.out}")


if __name__ == "__main__":
    main()
