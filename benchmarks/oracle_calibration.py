"""Fit the heap supervisor's q → P(physics success) per gripper on heaps of TRAINING objects.

Runs the single-gripper supervisors (``oracle``: parallel jaw, ``oracle-suction``) on heaps of
``--num-objects`` objects drawn from a fixed pool of training objects (the built-in training
families and random_urdfs 000-799, half and half; never a held-out object), collects every
executed attempt's (gripper, q, success) and writes the isotonic fit
(:mod:`dexnet.bench.calibration`) to ``src/dexnet/bench/oracle_calibration.json``, which the
composite supervisor uses to choose the gripper. Single-gripper choices do not depend on the
calibration (it is monotone in q), so the fit does not feed back into its own data.

    python benchmarks/oracle_calibration.py [--episodes 6] [--num-objects 10] [--out DIR]

Resumes: the bin records of ``--out`` are reused.
"""

from __future__ import annotations

import argparse
import itertools
import json
import time
from pathlib import Path

import numpy as np

from dexnet.bench.bin import BinBenchConfig, run_bin
from dexnet.bench.calibration import DEFAULT_CALIBRATION, fit_calibration
from dexnet.data.seeding import derive_rng
from dexnet.objects.splits import sample_loadable, training_keys


def training_pool(size: int, seed: int) -> list[str]:
    """``size`` training keys, half built-ins of every training family, half random_urdfs."""
    rng = derive_rng(seed, "oracle-calibration-pool")
    builtin = training_keys("builtin")
    urdfs = [k for k in training_keys("pybullet") if k.startswith("pybullet/random_urdfs/")]
    half = size // 2

    return sorted(sample_loadable(builtin, half, rng) + sample_loadable(urdfs, size - half, rng))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=6)
    parser.add_argument("--num-objects", type=int, default=10)
    parser.add_argument("--pool", type=int, default=40, help="Training objects to draw from.")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("bench-oracle-calibration"))
    parser.add_argument("--write", type=Path, default=DEFAULT_CALIBRATION)
    args = parser.parse_args()
    pool = training_pool(args.pool, args.seed)
    config = BinBenchConfig(
        episodes=args.episodes, num_objects=args.num_objects, objects=tuple(pool), seed=args.seed
    )
    start = time.perf_counter()
    result = run_bin(args.out, config, ["oracle", "oracle-suction"],
                     progress=lambda d, t: print(f"  {d}/{t} heaps", flush=True))  # fmt: skip
    attempts = [(a["gripper"], a["q"], a["success"]) for r in result.records
                for a in r["attempts"] if not a["declined"] and a["q"] is not None]  # fmt: skip
    source = (f"python benchmarks/oracle_calibration.py --episodes {args.episodes} "
              f"--num-objects {args.num_objects} --pool {args.pool} --seed {args.seed}: "
              f"{len(attempts)} supervisor attempts on heaps of training objects")  # fmt: skip
    calibration = fit_calibration(attempts, source)
    args.write.write_text(json.dumps(calibration.to_json(), indent=1) + "\n")
    print(f"{len(attempts)} attempts in {time.perf_counter() - start:.0f} s -> {args.write}")
    for gripper in calibration.curves:
        rows = [(q, s) for g, q, s in attempts if g == gripper]
        print(f"\n{gripper}: {len(rows)} attempts, success {np.mean([s for _, s in rows]):.2f}")
        print(f"{'q bin':>12s} {'attempts':>9s} {'success':>8s} {'calibrated p':>13s}")
        edges = np.linspace(0, 1, 6)
        for lo, hi in itertools.pairwise(edges):
            inside = [s for q, s in rows if lo <= q < hi or (hi == 1 and q == 1)]
            if inside:
                mid = calibration.probability(gripper, 0.5 * (lo + hi))
                print(f"  [{lo:.1f}, {hi:.1f}) {len(inside):9d} {np.mean(inside):8.2f} {mid:13.2f}")


if __name__ == "__main__":
    main()
