"""Heap-dataset throughput: labelled rows per second of supervisor rollouts (issue 17).

Rolls out one episode with few and with many image candidates per step and prints rows per
second for each, side by side: the supervisor's plan costs the same per step, so more
candidates amortize it. A first pass warms the convex-decomposition cache (CoACD, ~15 s per
new object, once per machine), which is reported apart.

    python benchmarks/heap_dataset.py [--objects 4] [--steps 3] [--episode 3]
"""

from __future__ import annotations

import argparse
import time

from dexnet.rollouts.heap_dataset import HeapDatasetConfig, heap_episode


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", type=int, default=4)
    parser.add_argument("--steps", type=int, default=3)
    parser.add_argument("--episode", type=int, default=3)
    parser.add_argument("--backend", default="auto")
    args = parser.parse_args()
    base = HeapDatasetConfig(
        episodes=1, num_objects=args.objects, max_steps=args.steps, backend=args.backend
    )
    start = time.perf_counter()
    heap_episode(base.model_copy(update={"jaw_candidates": 1, "suction_candidates": 1}),
                 args.episode)  # fmt: skip
    print(f"warm-up episode (decompositions of new objects included): "
          f"{time.perf_counter() - start:.1f} s")  # fmt: skip
    rates = {}
    for count in (25, 100, 300):
        config = base.model_copy(update={"jaw_candidates": count, "suction_candidates": count})
        start = time.perf_counter()
        pj, su, states = heap_episode(config, args.episode)
        seconds = time.perf_counter() - start
        rows = len(pj["labels"]) + len(su["labels"])
        rates[count] = rows / seconds
        print(
            f"{count:4d} + {count:<4d} candidates/step: {rows:5d} rows in {seconds:6.1f} s "
            f"({len(states)} steps) = {rates[count]:6.1f} rows/s; positive: jaws "
            f"{pj['labels'].mean():.2f}, cup {su['labels'].mean():.2f}"
        )
    print(f"ratio 300 vs 25 candidates: {rates[300] / rates[25]:.2f}x rows/s (one process)")


if __name__ == "__main__":
    main()
