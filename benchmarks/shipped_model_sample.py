"""Regenerate the held-out sample that pins the shipped models' accuracy and AP.

    python benchmarks/shipped_model_sample.py [--work DIR] [--workers 2]

Generates a parallel-jaw and a suction dataset exactly as ``configs/shipped-pj.yaml`` and
``configs/shipped-suction.yaml`` do, but of held-out objects only (``dexnet.objects.splits``:
random_urdfs 800-999 and the ``revolve`` family, never in the shipped models' training
set), draws a fixed stratified sample of rows from each and writes it to
``tests/learn/data/shipped_model_sample.npz`` (< 1 MB: thumbnails as uint16 in 0.1 mm).
Then it evaluates every shipped model on the sample and prints the accuracy and AP to pin
in ``tests/learn/test_shipped_models.py`` (``PINNED``); the test recomputes them with
:func:`dexnet.learn.evaluate`. About 2 minutes on 2 cores.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "tests" / "learn" / "data" / "shipped_model_sample.npz"
#: Held-out objects: every 10th of random_urdfs 800-999 and every other revolve solid.
KEYS = [f"pybullet/random_urdfs/{i:03d}" for i in range(800, 1000, 10)] + [
    f"builtin/revolve-{i:02d}" for i in range(0, 10, 2)
]
#: Rows drawn per gripper: positives and negatives (positives are rare, 4 % for suction,
#: so both classes are drawn to make AP and balanced accuracy meaningful on few rows).
POSITIVES, NEGATIVES = 100, 200
#: Thumbnail depth quantum of the artifact, m.
DEPTH_UNIT = 1e-4
SEED = 0


def _config(name: str):
    from dexnet.config import load_config
    from dexnet.data.config import GenerationConfig

    config = load_config(ROOT / "configs" / name, GenerationConfig)
    training = set(config.database.keys)
    if training & set(KEYS):
        raise SystemExit(f"{sorted(training & set(KEYS))} are training objects of {name}")
    database = config.database.model_copy(update={"keys": KEYS})
    return config.model_copy(update={"database": database})


def _sample(dataset_root: Path, rng: np.random.Generator, fields: list[str]) -> dict:
    from dexnet.data import TrainingDataset

    ds = TrainingDataset(dataset_root)
    labels = ds.read("labels")
    pos, neg = np.flatnonzero(labels == 1), np.flatnonzero(labels == 0)
    rows = np.sort(
        np.concatenate(
            [
                rng.choice(pos, min(POSITIVES, len(pos)), replace=False),
                rng.choice(neg, min(NEGATIVES, len(neg)), replace=False),
            ]
        )
    )
    out = {name: ds.read(name, rows) for name in fields}
    depth = np.rint(out.pop("depth_images")[..., 0] / DEPTH_UNIT)
    if depth.min() < 0 or depth.max() > np.iinfo(np.uint16).max:
        raise SystemExit("thumbnail depth outside the uint16 range")
    out["depth_images"] = depth.astype(np.uint16)
    out["object_keys"] = np.array(ds.metadata["objects"])  # what object_ids index
    print(
        f"{dataset_root.name}: {len(ds)} rows of {len(ds.metadata['objects'])} objects, "
        f"positive fraction {labels.mean():.4f}; sample {len(rows)} rows"
    )
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--work", type=Path, default=None, help="keep the datasets here")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    from dexnet.data.generate import generate_database, generate_dataset

    work = args.work or Path(tempfile.mkdtemp(prefix="dexnet-heldout-"))
    rng = np.random.default_rng(SEED)
    arrays = {}
    common = ["depth_images", "grasp_depths", "labels", "metrics", "object_ids"]
    for kind, name, extra in (
        ("pj", "shipped-pj.yaml", []),
        ("suction", "shipped-suction.yaml", ["approach_angles"]),
    ):
        config = _config(name)
        db = generate_database(work / f"db-{kind}", config, workers=args.workers)
        if db.failures:
            print(f"{kind}: objects that failed: {db.failures}", file=sys.stderr)
        generate_dataset(work / f"db-{kind}", work / f"ds-{kind}", config, workers=args.workers)
        sample = _sample(work / f"ds-{kind}", rng, common + extra)
        arrays.update({f"{kind}_{field}": value for field, value in sample.items()})
    OUT.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(OUT, depth_unit=np.float64(DEPTH_UNIT), **arrays)
    print(f"wrote {OUT} ({OUT.stat().st_size / 1e3:.0f} kB); datasets in {work}")
    sys.path.insert(0, str(ROOT / "tests" / "learn"))
    from shipped_sample import evaluate_role

    from dexnet.shipped_models import DEFAULT_MODELS

    print("PINNED = {  # role: (tp, fp, tn, fn, average_precision, log_loss)")
    for role in sorted(DEFAULT_MODELS):
        m = evaluate_role(role, OUT, work / "eval").metrics
        values = (m["tp"], m["fp"], m["tn"], m["fn"], m["average_precision"], m["log_loss"])
        print(f'    "{role}": ({", ".join(map(repr, values))}),')
    print("}")


if __name__ == "__main__":
    main()
