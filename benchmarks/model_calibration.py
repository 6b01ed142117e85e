"""Fit each GQ-CNN's q → P(physics success) on bin trials of training objects it never saw.

The composite policy picks the gripper whose best grasp is more likely to succeed [8.3.4];
the two networks' q are not on one scale, so it compares calibrated probabilities
(:mod:`dexnet.policy.calibration`). This script runs each single-gripper bench policy
(default ``dexnet-4.0-pj`` and ``dexnet-4.0-suction``) in the bin on heaps of
``--num-objects`` objects drawn from random_urdfs of the *training* split outside the heap
datasets' pool (``--skip-urdfs``: 000-759 by default, the pool of the shipped heap models),
so neither a held-out test object nor an object of the networks' training data is used. It
fits the isotonic calibration of every executed attempt's (q, success) and writes it beside
the policy's model as ``calibration.json``, with a reliability plot and a summary.

The single-object models (``gqcnn-pj``, ``gqcnn-suction``, the defaults of ``dexnet plan
--policy composite``) trained on every training object but the ones their evaluation held
out: ``--bench tabletop --pool-from-models`` fits them on tabletop trials of those objects
(``per_object.csv`` of both models).

    python benchmarks/model_calibration.py [--episodes 8] [--num-objects 15] [--out DIR]
        [--heldout docs/benchmarks/<date>/heaps/bin-20 ...]

``--heldout`` bench directories (held-out objects) are only *scored*: the expected
calibration error (ECE) of each policy's attempts there, raw and calibrated. Resumes: the
bin records of ``--out`` are reused (a calibration does not change a single-gripper
policy's records: it is monotone and not part of their identity).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from dexnet.bench.bin import BinBenchConfig, run_bin
from dexnet.bench.policies import resolve_policies
from dexnet.bench.records import load_records
from dexnet.data.seeding import derive_rng
from dexnet.metrics import calibration_bins
from dexnet.objects.splits import sample_loadable, training_keys
from dexnet.policy.calibration import CALIBRATION_FILE, Calibration, fit_calibration
from dexnet.rollouts.heap_dataset import PROCEDURAL_POOL_MAX, procedural_training_keys

DEFAULT_POLICIES = "dexnet-4.0-pj,dexnet-4.0-suction"


def unseen_training_pool(size: int, skip_urdfs: int, seed: int) -> list[str]:
    """``size`` training-split random_urdfs with index ≥ ``skip_urdfs`` that load."""
    keys = [
        k
        for k in training_keys("pybullet")
        if k.startswith("pybullet/random_urdfs/") and int(k.rsplit("/", 1)[1]) >= skip_urdfs
    ]
    return sorted(sample_loadable(keys, size, derive_rng(seed, "model-calibration-pool")))


def procedural_pool(size: int, seed: int) -> list[str]:
    """``size`` procedural objects of the training families, spread evenly over the families.

    Heap datasets draw procedural objects of index below ``PROCEDURAL_POOL_MAX`` only
    (``--procedural-pool``), so these come from the indices above it: unseen by every heap
    model. They add the built-in families' shapes (boxes, cylinders, blobs, extrusions,
    thin plates, unions) to a pool of random_urdfs, whose corners and seams make the cup fail
    more than on most objects.
    """
    in_heaps = set(procedural_training_keys(PROCEDURAL_POOL_MAX))
    keys = [k for k in training_keys("procedural") if k not in in_heaps]
    families = sorted({k.split("/")[1].split("-")[0] for k in keys})
    rng = derive_rng(seed, "model-calibration-procedural")
    out = []
    for i, family in enumerate(families):
        share = size // len(families) + (i < size % len(families))
        members = [k for k in keys if k.split("/")[1].split("-")[0] == family]
        out += sample_loadable(members, share, rng)
    return sorted(out)


def attempts_of(records: list[dict], policy: str) -> list[tuple[str, float, bool]]:
    """(gripper, raw q, success) of the executed attempts of ``policy``.

    Bin records hold a list of ``attempts``; a tabletop record is one attempt (success by
    physics).
    """
    out = []
    for record in records:
        if record["policy"] != policy:
            continue
        for a in record.get("attempts", [record]):
            q = a.get("q_raw", a.get("q"))
            success = a["success"] if "success" in a else a.get("physics_success")
            if not a.get("declined", False) and q is not None and success is not None:
                out.append((a["gripper"], float(q), bool(success)))
    return out


def validation_pool(paths: list[Path]) -> list[str]:
    """Objects every model held out for validation (its ``per_object.csv``), training split."""
    import csv

    from dexnet.objects.splits import training_keys

    training = set(training_keys("builtin")) | set(training_keys("pybullet"))
    names = None
    for path in paths:
        with open(path / "per_object.csv") as handle:
            mine = {row["name"] for row in csv.DictReader(handle)}
        names = mine if names is None else names & mine
    return sorted(n for n in names or () if n in training)


def reliability(calibration: Calibration | None, attempts) -> dict | None:
    """Reliability bins (10) of raw q (``calibration`` None) or of calibrated probabilities.

    :func:`~dexnet.metrics.calibration_bins` of the attempts; None without attempts.
    """
    if not attempts:
        return None
    grippers, q, success = zip(*attempts, strict=True)
    scores = q if calibration is None else [
        calibration.probability(g, qi) for g, qi in zip(grippers, q, strict=True)
    ]  # fmt: skip
    return calibration_bins(np.array(success), np.array(scores))


def ece(calibration: Calibration | None, attempts) -> float:
    """Expected calibration error of :func:`reliability` (NaN without attempts)."""
    bins = reliability(calibration, attempts)
    return float("nan") if bins is None else bins["expected_calibration_error"]


def model_path(bench_policy) -> Path:
    """The model directory of a single-gripper GQ-CNN bench policy."""
    quality = getattr(bench_policy.policy, "quality", None)
    path = getattr(getattr(quality, "model", None), "path", None)
    if path is None:
        raise SystemExit(f"{bench_policy.name}: not a single-gripper GQ-CNN policy with a model")
    return Path(path)


def plot(summary: list[dict], curves: dict[str, dict], path: Path) -> None:
    """Reliability diagrams: raw and calibrated, training-pool fit and held-out attempts."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(summary), figsize=(4.5 * len(summary), 4.2), squeeze=False)
    for ax, row in zip(axes[0], summary, strict=True):
        ax.plot([0, 1], [0, 1], color="0.7", lw=1)
        for label, bins in curves[row["policy"]].items():
            keep = bins["count"] > 0
            ax.plot(bins["mean_predicted"][keep], bins["fraction_positive"][keep], "o-",
                    label=f"{label} (ECE {bins['expected_calibration_error']:.3f})")  # fmt: skip
        ax.set(xlim=(0, 1), ylim=(0, 1), xlabel="predicted P(success)",
               ylabel="physics success rate", title=row["policy"])  # fmt: skip
        ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policies", default=DEFAULT_POLICIES, help="Comma-separated.")
    parser.add_argument("--episodes", type=int, default=8)
    parser.add_argument("--num-objects", type=int, default=15)
    parser.add_argument("--pool", type=int, default=40, help="Training objects to draw from.")
    parser.add_argument("--skip-urdfs", type=int, default=760,
                        help="random_urdfs below this index: the heap models' data.")  # fmt: skip
    parser.add_argument("--procedural", type=int, default=0,
                        help="Also this many procedural objects of the training families "
                        "(unseen by the heap models), spread over the families.")  # fmt: skip
    parser.add_argument("--bin-width", type=float, default=0.1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("bench-model-calibration"))
    parser.add_argument("--heldout", type=Path, nargs="*", default=[],
                        help="Bench directories of held-out objects, scored only.")  # fmt: skip
    parser.add_argument("--dry-run", action="store_true", help="Do not write calibration.json.")
    parser.add_argument("--bench", choices=("bin", "tabletop"), default="bin",
                        help="Fit on bin heaps or on tabletop trials.")  # fmt: skip
    parser.add_argument("--trials", type=int, default=300, help="Tabletop trials.")
    parser.add_argument("--pool-from-models", action="store_true",
                        help="Objects the models held out for validation "
                        "(per_object.csv): models trained on all training objects.")  # fmt: skip
    args = parser.parse_args()
    names = [n.strip() for n in args.policies.split(",") if n.strip()]
    bench, notes = resolve_policies(names)
    if notes:
        raise SystemExit("; ".join(notes))
    paths = {bp.name: model_path(bp) for bp in bench}
    if args.pool_from_models:
        pool = validation_pool(list(paths.values()))
        where = f"{len(pool)} training objects the models held out for validation"
    else:
        pool = unseen_training_pool(args.pool, args.skip_urdfs, args.seed)
        pool += procedural_pool(args.procedural, args.seed) if args.procedural else []
        where = "training objects outside the model's data"
    start = time.perf_counter()
    if args.bench == "tabletop":
        from dexnet.bench.tabletop import TabletopConfig, run_tabletop

        config = TabletopConfig(trials=args.trials, objects=tuple(pool), seed=args.seed)
        report = lambda d, t: print(f"  {d}/{t} trials", flush=True)  # noqa: E731
        result = run_tabletop(args.out, config, names, progress=report)
        what = f"--bench tabletop --trials {args.trials}"
    else:
        config = BinBenchConfig(
            episodes=args.episodes, num_objects=args.num_objects, objects=tuple(pool),
            seed=args.seed,
        )  # fmt: skip
        result = run_bin(args.out, config, names,
                         progress=lambda d, t: print(f"  {d}/{t} heaps", flush=True))  # fmt: skip
        what = f"--episodes {args.episodes} --num-objects {args.num_objects}"
    heldout = []
    for folder in args.heldout:
        file = folder / "episodes.jsonl"
        heldout += load_records(file if file.exists() else folder / "trials.jsonl")
    summary, curves = [], {}
    for name in names:
        fit_on = attempts_of(result.records, name)
        pool_flag = ("--pool-from-models" if args.pool_from_models
                     else f"--pool {args.pool} --skip-urdfs {args.skip_urdfs} "
                     f"--procedural {args.procedural}")  # fmt: skip
        source = (f"python benchmarks/model_calibration.py --policies {name} {what} "
                  f"{pool_flag} --seed {args.seed}: {len(fit_on)} {args.bench} attempts on "
                  f"{where}")  # fmt: skip
        calibration = fit_calibration(fit_on, source, bin_width=args.bin_width)
        test = attempts_of(heldout, name)
        row = {
            "policy": name,
            "model": paths[name].name,
            "attempts": len(fit_on),
            "success": float(np.mean([s for *_, s in fit_on])) if fit_on else float("nan"),
            "ece_fit_raw": ece(None, fit_on),
            "ece_fit_calibrated": ece(calibration, fit_on),
            "heldout_attempts": len(test),
            "ece_heldout_raw": ece(None, test),
            "ece_heldout_calibrated": ece(calibration, test),
            "curve": calibration.to_json()["curves"],
        }
        summary.append(row)

        curves[name] = {
            label: bins
            for label, bins in (
                ("fit, raw", reliability(None, fit_on)),
                ("fit, calibrated", reliability(calibration, fit_on)),
                ("held out, raw", reliability(None, test)),
                ("held out, calibrated", reliability(calibration, test)),
            )
            if bins is not None
        }
        if not args.dry_run:
            target = paths[name] / CALIBRATION_FILE
            target.write_text(json.dumps(calibration.to_json(), indent=1) + "\n")
            print(f"{name}: {len(fit_on)} attempts -> {target}")
    plot(summary, curves, args.out / "reliability.png")
    (args.out / "calibration_summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(f"{time.perf_counter() - start:.0f} s; pool {len(pool)} objects; "
          f"plot {args.out / 'reliability.png'}")  # fmt: skip
    print("| policy | model | fit attempts | success | ECE fit raw → cal | held-out attempts "
          "| ECE held-out raw → cal |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    for r in summary:
        print(f"| {r['policy']} | {r['model']} | {r['attempts']} | {r['success']:.2f} | "
              f"{r['ece_fit_raw']:.3f} → {r['ece_fit_calibrated']:.3f} | {r['heldout_attempts']}"
              f" | {r['ece_heldout_raw']:.3f} → {r['ece_heldout_calibrated']:.3f} |")  # fmt: skip


if __name__ == "__main__":
    main()
