"""Validation heaps in physics: bin runs on training-split objects that no heap model saw.

Model choice must not look at the held-out test objects. This runs bench policies (single
grippers or composites) in the bin on heaps drawn from the objects of
``benchmarks/model_calibration.py``'s pool: random_urdfs from ``--skip-urdfs`` to 799 and
``--procedural`` procedural objects of index 1000 and up, all training split and outside
every heap dataset. Use a seed other than the calibration's (0), so the heaps are not the
ones the calibration maps were fitted on. With the defaults (``--pool 40``) the urdfs are
all 40 of 760-799 at every seed, the calibration's objects; the seed changes the heaps and
the procedural objects.

    python benchmarks/heap_validation.py --out DIR [--policies dexnet-4.0-pj,dexnet-4.0]
        [--seed 7] [--episodes 8] [--num-objects 15] [--procedural 24]
    DEXNET_MODELS=OTHER python benchmarks/heap_validation.py --out DIR2 ...   # a candidate

Writes the bin benchmark's folder (records, results.csv, report.md) and prints the summary.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from dexnet.bench.bin import BinBenchConfig, run_bin
from model_calibration import procedural_pool, unseen_training_pool


def main() -> None:
    """Run the policies on the validation heaps and print one line per policy."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--policies", default="dexnet-4.0-pj,dexnet-4.0", help="Comma-separated.")
    parser.add_argument("--seed", type=int, default=7, help="Not the calibration's 0.")
    parser.add_argument("--episodes", type=int, default=8)
    parser.add_argument("--num-objects", type=int, default=15)
    parser.add_argument("--pool", type=int, default=40, help="random_urdfs drawn.")
    parser.add_argument("--skip-urdfs", type=int, default=760)
    parser.add_argument("--procedural", type=int, default=24)
    args = parser.parse_args()
    pool = unseen_training_pool(args.pool, args.skip_urdfs, args.seed)
    pool += procedural_pool(args.procedural, args.seed) if args.procedural else []
    config = BinBenchConfig(episodes=args.episodes, num_objects=args.num_objects,
                            objects=tuple(pool), seed=args.seed)  # fmt: skip
    names = [n.strip() for n in args.policies.split(",") if n.strip()]
    result = run_bin(args.out, config, names,
                     progress=lambda d, t: print(f"  {d}/{t}", flush=True))  # fmt: skip
    for r in result.summary:
        print(f"{r['policy']}: {r['picks']}/{r['attempts']} = {100 * r['success_rate']:.1f} % "
              f"[{100 * r['ci_low']:.1f}, {100 * r['ci_high']:.1f}], declined {r['declined']}, "
              f"cleared {100 * r['cleared']:.1f} %")  # fmt: skip


if __name__ == "__main__":
    main()
