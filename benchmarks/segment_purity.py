"""How well the memory's segments follow objects: purity against the renderer's labels.

Drops heaps of training objects (the pool of ``benchmarks/memory_validation.py``; never
held-out objects), renders each with the bin benchmark's camera and sensor noise, segments it
with :func:`dexnet.policy.segments.segment_depth` (default ``SegmentationConfig``) and
compares with the true object labels. Prints per heap: segments, purity (share of mask
pixels whose segment's majority object is their own), objects split over several segments
(each part ≥ 20 % of the object) and segments merging several objects (each ≥ 10 %).

    python benchmarks/segment_purity.py [--num-objects 20] [--heaps 3]
"""

from __future__ import annotations

import argparse

import numpy as np

from dexnet import render
from dexnet.bench.bin import BinBenchConfig, build_heap
from dexnet.policy import Observation
from dexnet.policy.segments import segment_depth


def scores(segments: np.ndarray, truth: np.ndarray, mask: np.ndarray) -> tuple[float, int, int]:
    """(purity, objects split, segments merged) of ``segments`` against ``truth`` labels."""
    pure = total = merged = 0
    for k in range(1, int(segments.max()) + 1):
        counts = np.bincount(truth[segments == k])
        pure, total = pure + counts.max(), total + counts.sum()
        merged += int((counts > 0.1 * counts.sum()).sum() > 1)
    split = 0
    for obj in np.unique(truth[mask]):
        parts = segments[truth == obj]
        counts = np.bincount(parts[parts > 0]) if (parts > 0).any() else np.zeros(1)
        split += int((counts > 0.2 * (truth == obj).sum()).sum() > 1)
    return pure / max(total, 1), split, merged


def main() -> None:
    from memory_validation import validation_pool

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-objects", type=int, default=20)
    parser.add_argument("--heaps", type=int, default=3)
    args = parser.parse_args()
    config = BinBenchConfig(episodes=args.heaps, num_objects=args.num_objects,
                            objects=tuple(validation_pool(0)))  # fmt: skip
    purities = []
    for episode in range(args.heaps):
        world, camera, _ = build_heap(config, episode)
        depth, labels = render.render(world.scene(), camera, backend=config.backend)
        noisy = render.add_noise(depth, np.random.default_rng(episode), config.noise)
        mask = labels >= render.LABEL_FIRST_OBJECT
        observation = Observation.create(noisy, camera.intrinsics, mask, camera.T_world_camera)
        segments = segment_depth(observation.depth, observation.object_mask)
        purity, split, merged = scores(segments, labels, mask)
        purities.append(purity)
        print(f"heap {episode}: {len(np.unique(labels[mask]))} visible objects, "
              f"{segments.max()} segments, purity {purity:.3f}, {split} objects split, "
              f"{merged} segments merged")  # fmt: skip
    print(f"purity {min(purities):.3f}-{max(purities):.3f} over {args.heaps} heaps")


if __name__ == "__main__":
    main()
