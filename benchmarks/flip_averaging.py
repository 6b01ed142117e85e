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
``--split-of OWNER`` scores every pair on OWNER's held-out rows of the dataset, so models
trained on other data are compared on the same validation rows (OWNER must have been
trained on that dataset).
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


class FlippedModel:
    """A GQ-CNN that sees every thumbnail after one centered flip (else the model itself)."""

    def __init__(self, model, flip_u: bool, flip_v: bool) -> None:
        self.model, self.flip_u, self.flip_v = model, flip_u, flip_v

    def __getattr__(self, name):  # config, metadata, ...: the model's
        return getattr(self.model, name)

    def predict(self, images, depths, angles=None):
        """The model's q of the flipped thumbnails."""
        view = np.ascontiguousarray(flip_thumbnails(images, self.flip_u, self.flip_v))
        return self.model.predict(view, depths, angles)


def score_all(model, dataset, rows: np.ndarray, elements) -> tuple[np.ndarray, np.ndarray]:
    """(len(elements), n) q of every row under every flip element, and the (n,) stored labels.

    Each element is one pass of :func:`dexnet.learn.evaluate.evaluate` (rows sorted).
    """
    from dexnet.learn.evaluate import evaluate

    # the dataset's stored labels, whatever threshold the model trained on, so that models
    # are compared on the same labels
    runs = [evaluate(FlippedModel(model, fu, fv), dataset, rows, stored_labels=True)
            for fu, fv in elements]  # fmt: skip
    return np.stack([run.scores for run in runs]), runs[0].labels


def main() -> None:
    """Print, per (model, dataset) pair, the metrics of plain and symmetrized q as JSON."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("pairs", nargs="+", type=Path, help="MODEL DATASET [MODEL DATASET ...]")
    parser.add_argument("--split", default="all", choices=("all", "val"))
    parser.add_argument("--split-of", type=Path, default=None,
                        help="Score on this model's held-out rows of each dataset.")  # fmt: skip
    parser.add_argument("--out", type=Path, help="Also write the results to this JSON file.")
    args = parser.parse_args()
    if args.split_of is not None and args.split != "all":
        raise SystemExit("--split-of gives the rows: leave --split at its default")
    if len(args.pairs) % 2:
        raise SystemExit("give MODEL DATASET pairs")
    from dexnet.data import TrainingDataset
    from dexnet.learn import load_model
    from dexnet.learn.evaluate import held_out_indices

    results = []
    for model_path, dataset_path in zip(args.pairs[::2], args.pairs[1::2], strict=True):
        model = load_model(model_path)
        dataset = TrainingDataset(dataset_path)
        gripper = model.config.architecture.gripper
        owner = model if args.split_of is None else load_model(args.split_of)
        rows = held_out_indices(owner, dataset, "val" if args.split_of else args.split)[0]
        rows = np.sort(rows)
        image_ids = dataset.read("image_ids", rows).astype(np.int64)
        training = (model.metadata or {}).get("training") or {}
        elements = SYMMETRIES[flip_set_for(gripper, training.get("symmetries") or "auto")]
        q, labels = score_all(model, dataset, rows, elements)
        variants = {"plain": q[0], f"mean of {len(elements)} flips": q.mean(axis=0)}
        if gripper == "parallel_jaw":  # elements[3] is both flips: the half turn
            variants["mean over the half turn"] = 0.5 * (q[0] + q[3])
        result = {
            "model": str(model_path),
            "dataset": str(dataset_path),
            "rows_of": str(args.split_of) if args.split_of else args.split,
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
