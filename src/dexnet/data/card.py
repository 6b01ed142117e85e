"""Dataset card (markdown): counts per object and pose, label balance, metric summaries.

Its figure is :func:`dexnet.viz.datasets.save_card_figure`.
"""

from __future__ import annotations

import numpy as np

from dexnet.data.dataset import TrainingDataset

__all__ = ["dataset_card"]


def dataset_card(dataset: TrainingDataset) -> str:
    """A markdown summary of a dataset."""
    labels = dataset.read("labels")
    objects = dataset.read("object_ids")
    poses = dataset.read("pose_ids")
    metrics = dataset.read("metrics")
    keys = dataset.metadata.get("objects", [])
    n = len(labels)
    lines = [
        f"# Dataset {dataset.root}",
        "",
        f"- rows: {n} in {len(dataset.shards)} shards of {dataset.manifest['shard_rows']}",
        f"- gripper: {dataset.metadata.get('gripper', '?')}, seed {dataset.metadata.get('seed')}",
        f"- positive: {int(labels.sum())} ({labels.mean() if n else 0:.1%})",
        f"- images: {len(np.unique(dataset.read('image_ids')))}, "
        f"objects: {len(np.unique(objects))}",
        f"- metric: mean {metrics.mean() if n else 0:.4g}, "
        f"median {np.median(metrics) if n else 0:.4g}",
        f"- checksum: {dataset.checksum()}",
    ]
    failures = dataset.metadata.get("failures", {})
    if failures:
        lines += ["", "## Objects that failed", ""] + [f"- `{k}`: {v}" for k, v in failures.items()]
    lines += ["", "| object | pose | rows | positive |", "|---|---|---|---|"]
    for o in np.unique(objects):
        for p in np.unique(poses[objects == o]):
            sel = (objects == o) & (poses == p)
            name = keys[o] if o < len(keys) else str(o)
            lines.append(f"| {name} | {p} | {int(sel.sum())} | {labels[sel].mean():.1%} |")
    return "\n".join(lines) + "\n"
