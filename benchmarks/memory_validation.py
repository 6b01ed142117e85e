r"""Choose the failure memory's settings on heaps of training objects (never the test heaps).

Runs ``dexnet-4.0`` and ``dexnet-4.0-memory`` variants (``--forget-after`` × ``--push-after``)
in the bin on ``--episodes`` heaps of ``--num-objects`` objects drawn from the training
split: the built-in training families and 40 random_urdfs ≥ 100 (the pool of
``benchmarks/model_calibration.py``). Prints success, cleared, picks per hour and repeated
failures per variant; the held-out test heaps (``dexnet bench bin --source mixed``) are run
only with the settings chosen here.

    python benchmarks/memory_validation.py --num-objects 25 --forget-after 8 --push-after 3,none \
        --out DIR
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from dexnet.bench.bin import BinBenchConfig, repeated_failures, run_bin
from dexnet.bench.policies import BenchPolicy, resolve_policies
from dexnet.data.seeding import derive_rng
from dexnet.objects.splits import sample_loadable, training_keys
from dexnet.policy import MemoryConfig, MemoryPolicy


def validation_pool(seed: int) -> list[str]:
    """The built-in training objects and 40 training random_urdfs ≥ 100 that load."""
    urdfs = [
        k
        for k in training_keys("pybullet")
        if k.startswith("pybullet/random_urdfs/") and int(k.rsplit("/", 1)[1]) >= 100
    ]
    picked = sample_loadable(urdfs, 40, derive_rng(seed, "model-calibration-pool"))
    return sorted(training_keys("builtin")) + sorted(picked)


def variants(
    forget_after: list[int], push_after: list[int | None], plain_too: bool = True
) -> list[BenchPolicy]:
    """``dexnet-4.0`` (unless not ``plain_too``) and a memory variant per pair of settings."""
    (plain,), notes = resolve_policies(["dexnet-4.0"])
    if notes:
        raise SystemExit("; ".join(notes))
    out = [plain] if plain_too else []
    for k, push in ((k, p) for k in forget_after for p in push_after):
        config = MemoryConfig(forget_after=k, push_after=push)
        name = f"dexnet-4.0-memory-f{k}-p{push if push is not None else 'none'}"
        identity = f"{name}|{plain.identity}|memory={config.model_dump_json()}"
        out.append(BenchPolicy(name, MemoryPolicy(plain.policy, config), None, identity))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-objects", type=int, default=25)
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--forget-after", default="3,8", help="Comma-separated variants.")
    parser.add_argument("--push-after", default="3,none",
                        help="Comma-separated variants ('none': never push).")  # fmt: skip
    parser.add_argument("--no-plain", action="store_true", help="Skip dexnet-4.0 itself.")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("bench-memory-validation"))
    args = parser.parse_args()
    forget = [int(k) for k in args.forget_after.split(",") if k.strip()]
    push = [None if k.strip() == "none" else int(k) for k in args.push_after.split(",")]
    bench = variants(forget, push, plain_too=not args.no_plain)
    config = BinBenchConfig(episodes=args.episodes, num_objects=args.num_objects,
                            objects=tuple(validation_pool(args.seed)), seed=args.seed)  # fmt: skip
    start = time.perf_counter()
    result = run_bin(args.out, config, bench,
                     progress=lambda d, t: print(f"  {d}/{t} heaps", flush=True))  # fmt: skip
    print(f"{time.perf_counter() - start:.0f} s; report: {args.out / 'report.md'}")
    for row in result.summary:
        repeats = sum(repeated_failures(r["attempts"]) for r in result.records
                      if r["policy"] == row["policy"])  # fmt: skip
        print(f"{row['policy']:26s} success {100 * row['success_rate']:5.1f} % "
              f"[{100 * row['ci_low']:.1f}, {100 * row['ci_high']:.1f}]  cleared "
              f"{100 * row['cleared']:5.1f} %  picks/h {row['picks_per_hour']:5.0f}  "
              f"attempts {row['attempts']}  repeated failures {repeats}")  # fmt: skip


if __name__ == "__main__":
    main()
