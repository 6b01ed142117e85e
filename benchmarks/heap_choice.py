"""Where a heap composite loses, offline: per image each network's pick and the gripper choice.

Run on a heap dataset's labelled image candidates, with a per-object table.

    python benchmarks/heap_choice.py heaps-test/ [--jaw MODEL] [--cup MODEL] [--objects 15]
        [--out FILE]

For every image of the dataset (one heap state), each network scores that gripper's image
candidates (the supervisor's mixed-in rows are left out: a policy never sees them) and its
top-scored candidate is the gripper's pick, as a ranking policy on the datasets' sampler.
The composite takes the gripper whose pick has the higher calibrated probability
(``calibration.json`` beside each model; raw q unless both have one), as ``dexnet-4.0`` does
[8.3.4]; a tie goes to the jaws, the composite's first member. Labels are the dataset's
stored full-state labels, whatever threshold a model was trained on.
Printed, over the images both grippers have candidates in:

- the full-state label of each gripper's pick (top-1 precision) and of the composite's;
- the composite's cup share, and the label of the better of the two picks (a perfect
  choice between them) and of any candidate (a perfect ranker);
- per object (the most frequent ``--objects`` contacted objects): rows, positive rate and AP
  per gripper, which says which gripper can take it and whether the network knows.

Defaults: the shipped ``dexnet-4.0-pj`` and ``dexnet-4.0-suction``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from dexnet.metrics import average_precision

GRIPPERS = ("parallel_jaw", "suction")


def image_picks(scores, probabilities, labels, image_ids) -> dict[int, tuple]:
    """Image id → (raw q, probability, label) of its top-scored row, and any positive label.

    Parameters
    ----------
    scores, probabilities, labels, image_ids : (n,) arrays
        Per row: raw q, calibrated probability, 0/1 label, image id.

    Returns
    -------
    dict
        ``image_id → (q, p, label, any_positive)`` (ties: the first row).
    """
    order = np.lexsort((-scores, image_ids))
    ids = image_ids[order]
    first = np.r_[True, ids[1:] != ids[:-1]]
    any_positive = {int(i): bool(v) for i, v in zip(*_group_max(image_ids, labels), strict=True)}
    return {
        int(image_ids[k]): (float(scores[k]), float(probabilities[k]), int(labels[k]),
                            any_positive[int(image_ids[k])])
        for k in order[first]
    }  # fmt: skip


def _group_max(keys, values):
    unique, inverse = np.unique(keys, return_inverse=True)
    best = np.zeros(len(unique), dtype=values.dtype)
    np.maximum.at(best, inverse, values)
    return unique, best


def composite_choice(jaw: dict, cup: dict) -> dict:
    """Label rates of the two picks, the composite's choice and the perfect ones.

    Parameters
    ----------
    jaw, cup : dict
        :func:`image_picks` of each gripper.

    Returns
    -------
    dict
        ``images`` (in both), ``jaw``, ``cup``, ``composite`` (top-1 label rates),
        ``cup_share`` (of the composite's picks), ``best_of_two`` and ``any_candidate``.
    """
    common = sorted(set(jaw) & set(cup))
    j = np.array([jaw[i] for i in common], dtype=float).reshape(-1, 4)
    c = np.array([cup[i] for i in common], dtype=float).reshape(-1, 4)
    take_cup = c[:, 1] > j[:, 1]
    return {
        "images": len(common),
        "jaw": float(j[:, 2].mean()),
        "cup": float(c[:, 2].mean()),
        "composite": float(np.where(take_cup, c[:, 2], j[:, 2]).mean()),
        "cup_share": float(take_cup.mean()),
        "best_of_two": float(np.maximum(j[:, 2], c[:, 2]).mean()),
        "any_candidate": float(np.maximum(j[:, 3], c[:, 3]).mean()),
    }


def main() -> None:
    """Print the choice table and the per-object table; optionally write them as JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("heaps", type=Path, help="Heap dataset folder (parallel_jaw/, suction/).")
    parser.add_argument("--jaw", type=Path, default=None, help="Jaw model (default: shipped).")
    parser.add_argument("--cup", type=Path, default=None, help="Cup model (default: shipped).")
    parser.add_argument("--objects", type=int, default=15, help="Objects in the table.")
    parser.add_argument("--out", type=Path, default=None, help="Also write JSON here.")
    args = parser.parse_args()
    from dexnet.data import TrainingDataset
    from dexnet.learn import load_model
    from dexnet.learn.evaluate import evaluate
    from dexnet.policy.calibration import model_calibration
    from dexnet.shipped_models import default_model_path

    paths = {"parallel_jaw": args.jaw or default_model_path("heap_parallel_jaw"),
             "suction": args.cup or default_model_path("heap_suction")}  # fmt: skip
    calibrations = {g: model_calibration(paths[g]) for g in GRIPPERS}
    if None in calibrations.values():  # the composite calibrates all members or none
        calibrations = dict.fromkeys(GRIPPERS)
    picks, per_object = {}, {}
    for gripper in GRIPPERS:
        dataset = TrainingDataset(args.heaps / gripper)
        rows = np.flatnonzero(dataset.read("grasp_ids") != -1)
        # the stored full-state labels, whatever threshold the model trained on
        run = evaluate(load_model(paths[gripper]), dataset, rows, stored_labels=True)
        stored = run.labels.astype(np.int64)
        calibration = calibrations[gripper]
        p = (np.array([calibration.probability(gripper, float(q)) for q in run.scores])
             if calibration is not None else run.scores)  # fmt: skip
        image_ids = dataset.read("image_ids", rows).astype(np.int64)
        picks[gripper] = image_picks(run.scores, p, stored, image_ids)
        keys = dataset.metadata["objects"]
        object_ids = dataset.read("object_ids", rows)
        for oid in np.unique(object_ids[object_ids >= 0]):
            mine = object_ids == oid
            labels = stored[mine]
            ap = (
                average_precision(labels, run.scores[mine])
                if 0 < labels.sum() < len(labels)
                else None
            )
            per_object.setdefault(keys[oid], {})[gripper] = {
                "rows": int(mine.sum()), "positive": float(labels.mean()), "ap": ap}  # fmt: skip
    choice = composite_choice(picks["parallel_jaw"], picks["suction"])
    print(f"models: {paths['parallel_jaw']}, {paths['suction']}; {choice['images']} images\n")
    print(
        "| top-1 label of | jaw | cup | composite (cup share) | better of the two | any candidate |"
    )
    print("|---|---|---|---|---|---|")
    print(f"| {args.heaps} | {choice['jaw']:.3f} | {choice['cup']:.3f} | {choice['composite']:.3f} "
          f"({100 * choice['cup_share']:.0f} %) | {choice['best_of_two']:.3f} | "
          f"{choice['any_candidate']:.3f} |\n")  # fmt: skip
    total = {k: sum(v.get(g, {}).get("rows", 0) for g in GRIPPERS) for k, v in per_object.items()}
    top = sorted(total, key=lambda k: -total[k])[: args.objects]
    print("| object | jaw rows | jaw positive | jaw AP | cup rows | cup positive | cup AP |")
    print("|---|---|---|---|---|---|---|")
    for key in top:
        cells = []
        for gripper in GRIPPERS:
            row = per_object[key].get(gripper)
            ap = "–" if row is None or row["ap"] is None else f"{row['ap']:.2f}"
            cells += (["0", "–", "–"] if row is None else
                      [str(row["rows"]), f"{100 * row['positive']:.0f} %", ap])  # fmt: skip
        print(f"| {key} | " + " | ".join(cells) + " |")
    if args.out:
        models = {g: str(p) for g, p in paths.items()}
        result = {"models": models, "choice": choice, "objects": per_object}
        args.out.write_text(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
