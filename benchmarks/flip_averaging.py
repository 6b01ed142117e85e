"""Does averaging a GQ-CNN over its grasp's symmetries rank grasps better? Offline, side by side.

    python benchmarks/flip_averaging.py MODEL DATASET [MODEL DATASET ...] [--split all]

A parallel-jaw grasp is the same grasp after a half turn of its thumbnail about the grasp
center (the jaws swap), and training augments with the centered flips of
:data:`dexnet.render.thumbnail_flips.SYMMETRIES` (``all`` for jaws, ``mirror`` for the cup). The
network is not exactly invariant, so its q for one grasp depends on which of the
equivalent thumbnails it is shown. This script scores each dataset row under every element
of the model's flip set and reports, for the plain q, the mean over the half turn (jaws) and
the mean over the whole set:

- accuracy, AP and ROC AUC over all rows;
- top-1 precision per image: of each image's rows, is the one with the highest score a
  positive? (the closest offline analogue of a policy's pick);
- the mean |q(identity) - q(element)| per element.

Rows: ``--split all`` (default; use it on a test heap dataset made with
``dexnet generate heap-dataset --objects test``) or ``val`` (the model's held-out rows).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from dexnet.metrics import average_precision, binary_metrics, roc_auc
from dexnet.render.thumbnail_flips import SYMMETRIES, flip_set_for, flip_thumbnails


def top1_precision(scores: np.ndarray, labels: np.ndarray, image_ids: np.ndarray) -> float:
    """Fraction of images whose highest-scoring row is a positive (ties: the first row)."""
    order = np.lexsort((-scores, image_ids))  # by image, then descending score
    ids = image_ids[order]
    first = np.r_[True, ids[1:] != ids[:-1]]
    return float(labels[order][first].mean())


def score_all(model, dataset, rows: np.ndarray, elements) -> np.ndarray:
    """(len(elements), n) q of every row under every flip element."""
    gripper = model.config.architecture.gripper
    out = np.empty((len(elements), len(rows)))
    for start in range(0, len(rows), 4096):
        chunk = rows[start : start + 4096]
        images = dataset.read("depth_images", chunk)
        depths = dataset.read("grasp_depths", chunk)
        angles = dataset.read("approach_angles", chunk) if gripper == "suction" else None
        for e, (fu, fv) in enumerate(elements):
            out[e, start : start + len(chunk)] = model.predict(
                np.ascontiguousarray(flip_thumbnails(images, fu, fv)), depths, angles
            )
    return out


def main() -> None:
    """Print, per (model, dataset) pair, the metrics of plain and symmetrized q as JSON."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("pairs", nargs="+", type=Path, help="MODEL DATASET [MODEL DATASET ...]")
    parser.add_argument("--split", default="all", choices=("all", "val"))
    parser.add_argument("--out", type=Path, help="Also write the results to this JSON file.")
    args = parser.parse_args()
    if len(args.pairs) % 2:
        raise SystemExit("give MODEL DATASET pairs")
    from dexnet.data import TrainingDataset
    from dexnet.learn import load_model
    from dexnet.learn.data import labels_of
    from dexnet.learn.evaluate import held_out_indices

    results = []
    for model_path, dataset_path in zip(args.pairs[::2], args.pairs[1::2], strict=True):
        model = load_model(model_path)
        dataset = TrainingDataset(dataset_path)
        gripper = model.config.architecture.gripper
        rows = held_out_indices(model, dataset, args.split)[0]
        rows = np.sort(rows)
        labels = labels_of(dataset, rows, None)
        image_ids = dataset.read("image_ids", rows).astype(np.int64)
        training = (model.metadata or {}).get("training") or {}
        elements = SYMMETRIES[flip_set_for(gripper, training.get("symmetries") or "auto")]
        q = score_all(model, dataset, rows, elements)
        variants = {"plain": q[0], f"mean of {len(elements)} flips": q.mean(axis=0)}
        if gripper == "parallel_jaw":  # elements[3] is both flips: the half turn
            variants["mean over the half turn"] = 0.5 * (q[0] + q[3])
        result = {
            "model": str(model_path),
            "dataset": str(dataset_path),
            "rows": len(rows),
            "positive": float(labels.mean()),
            "images": len(np.unique(image_ids)),
            "mean |dq| per element": [float(np.abs(q[0] - qe).mean()) for qe in q],
        }
        for name, s in variants.items():
            m = binary_metrics(labels, s)
            result[name] = {
                "accuracy": m["accuracy"],
                "ap": average_precision(labels, s),
                "roc_auc": roc_auc(labels, s),
                "top1_precision": top1_precision(s, labels, image_ids),
            }
        results.append(result)
        print(json.dumps(result, indent=1), flush=True)
    if args.out:
        args.out.write_text(json.dumps(results, indent=1) + "\n")


if __name__ == "__main__":
    main()
