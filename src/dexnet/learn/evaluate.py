"""Evaluate a GQ-CNN on dataset rows: overall metrics, curves, calibration, per object.

The held-out rows of a model's own training dataset are recomputed from the split settings
stored in its config.json (:func:`held_out_indices`), so ``dexnet evaluate MODEL DATASET``
measures exactly the object-wise (or pose-/image-wise) validation split of training.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from dexnet.errors import ConfigError, DatasetError
from dexnet.learn.data import check_dataset, labels_of
from dexnet.learn.metrics import (
    binary_metrics,
    calibration_bins,
    precision_recall_curve,
    roc_curve,
)
from dexnet.learn.model import GQCNN

__all__ = ["SUMMARY_METRICS", "Evaluation", "evaluate", "held_out_indices", "json_safe"]

#: The metrics a trained model stores in its config.json and the CLI's summary table shows.
SUMMARY_METRICS = (
    "accuracy",
    "balanced_accuracy",
    "precision",
    "recall",
    "average_precision",
    "roc_auc",
    "num_samples",
    "positive_fraction",
)

#: Rows scored per dataset read during evaluation.
EVAL_CHUNK_ROWS = 8192


@dataclass
class Evaluation:
    """Results of :func:`evaluate`.

    Attributes
    ----------
    metrics : dict
        :func:`~dexnet.learn.metrics.binary_metrics` at threshold 0.5.
    labels : (n,) int64
    scores : (n,) float64
        Predicted probability of success.
    object_ids : (n,) int64 or None
    per_object : list of dict
        One entry per object: object_id, name, num_samples, positive_fraction, accuracy,
        balanced_accuracy, average_precision, mean_score; sorted by accuracy, worst first.
    calibration : dict
        :func:`~dexnet.learn.metrics.calibration_bins`.
    model : str
        Architecture name.
    dataset : str
        Dataset path.
    split : str
        Which rows ('val', 'train', 'all', or 'custom').
    """

    metrics: dict
    labels: NDArray[np.int64]
    scores: NDArray[np.float64]
    object_ids: NDArray[np.int64] | None
    per_object: list[dict]
    calibration: dict
    model: str = ""
    dataset: str = ""
    split: str = "custom"
    extra: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        """JSON-ready summary (metrics, calibration, per-object table; no raw arrays)."""
        calibration = {
            k: np.asarray(v).tolist() if not np.isscalar(v) else v
            for k, v in self.calibration.items()
        }
        return {
            "model": self.model,
            "dataset": self.dataset,
            "split": self.split,
            "metrics": json_safe(self.metrics),
            "calibration": json_safe(calibration),
            "per_object": [json_safe(row) for row in self.per_object],
            **self.extra,
        }

    def roc(self):
        """(fpr, tpr, thresholds), see :func:`~dexnet.learn.metrics.roc_curve`."""
        return roc_curve(self.labels, self.scores)

    def precision_recall(self):
        """(precision, recall, thresholds)."""
        return precision_recall_curve(self.labels, self.scores)


def json_safe(value):
    """NaN → None and numpy scalars → Python, recursively (valid JSON)."""
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def held_out_indices(model: GQCNN, dataset, split: str = "auto") -> tuple[NDArray, str]:
    """Rows of ``dataset`` to evaluate ``model`` on.

    Parameters
    ----------
    model : GQCNN
        With training metadata (config.json) when ``split`` is 'val' or 'train'.
    dataset : TrainingDataset
    split : {"auto", "val", "train", "all"}
        'auto': the validation split if ``dataset`` is the model's training dataset (same
        checksum), else every row.

    Raises
    ------
    DatasetError
        'val'/'train' requested for a dataset the model was not trained on.
    """
    info = model.metadata.get("dataset", {})
    same = info.get("checksum") == dataset.checksum()
    if split == "auto":
        split = "val" if same else "all"
    if split == "all":
        return np.arange(len(dataset)), "all"
    if split not in ("val", "train"):
        raise DatasetError(f"split must be 'auto', 'val', 'train' or 'all', got {split!r}")
    if not same:
        raise DatasetError(
            f"{dataset.root}: not the dataset this model was trained on (checksums differ); "
            "its train/val split is unknown here, use split 'all'"
        )
    from dexnet.learn.config import TrainingConfig

    training = model.metadata.get("training", {})
    defaults = TrainingConfig.model_fields  # a model saved without them used the defaults
    train, val = dataset.split(
        training.get("split", defaults["split"].default),
        training.get("val_fraction", defaults["val_fraction"].default),
        training.get("seed", defaults["seed"].default),
    )
    return (val if split == "val" else train), split


def evaluate(
    model: GQCNN,
    dataset,
    indices: NDArray | None = None,
    label_threshold: float | None = None,
    callback: Callable[[int, int], None] | None = None,
    split: str = "custom",
    stored_labels: bool = False,
) -> Evaluation:
    """Score dataset rows with ``model`` and compute every metric.

    Parameters
    ----------
    model : GQCNN
    dataset : TrainingDataset
    indices : (n,) int, optional
        Rows (default: all).
    label_threshold : float, optional
        Labels as ``metrics > threshold`` instead of the stored labels (default: the
        model's training setting, else the stored labels).
    callback : callable, optional
        ``callback(done_rows, total_rows)`` after each chunk.
    split : str
        Name recorded in the result.
    stored_labels : bool
        Score against the dataset's stored labels, whatever threshold the model trained on
        (``label_threshold`` must then be None): models trained on other labels are
        compared on the same ones.

    Raises
    ------
    DatasetError
        Fields that do not fit the model, or no rows.
    ConfigError
        ``stored_labels`` with a ``label_threshold``.
    """
    if stored_labels and label_threshold is not None:
        raise ConfigError("stored_labels takes the dataset's labels: give no label_threshold")
    if label_threshold is None and not stored_labels:
        label_threshold = model.metadata.get("training", {}).get("label_threshold")
    architecture = model.config.architecture
    check_dataset(dataset, architecture, label_threshold)
    rows = np.sort(np.arange(len(dataset)) if indices is None else np.asarray(indices))
    if len(rows) == 0:
        raise DatasetError(f"{dataset.root}: no rows to evaluate")
    scores = np.empty(len(rows))
    for start in range(0, len(rows), EVAL_CHUNK_ROWS):
        chunk = rows[start : start + EVAL_CHUNK_ROWS]
        images = dataset.read("depth_images", chunk)
        depths = dataset.read("grasp_depths", chunk)
        angles = (
            dataset.read("approach_angles", chunk) if architecture.gripper == "suction" else None
        )
        scores[start : start + len(chunk)] = model.predict(images, depths, angles)
        if callback is not None:
            callback(start + len(chunk), len(rows))
    labels = labels_of(dataset, rows, label_threshold)
    object_ids = (
        dataset.read("object_ids", rows).astype(np.int64)
        if "object_ids" in dataset.schema
        else None
    )
    names = dataset.metadata.get("objects", [])
    return Evaluation(
        metrics=binary_metrics(labels, scores),
        labels=labels,
        scores=scores,
        object_ids=object_ids,
        per_object=_per_object(labels, scores, object_ids, names),
        calibration=calibration_bins(labels, scores),
        model=architecture.name,
        dataset=str(dataset.root),
        split=split,
    )


def _object_name(names, object_id: int) -> str:
    if 0 <= object_id < len(names):
        entry = names[object_id]
        return entry.get("key", str(entry)) if isinstance(entry, dict) else str(entry)
    return f"object {object_id}"


def _per_object(labels, scores, object_ids, names) -> list[dict]:
    if object_ids is None:
        return []
    rows = []
    for object_id in np.unique(object_ids):
        mask = object_ids == object_id
        m = binary_metrics(labels[mask], scores[mask])
        rows.append(
            {
                "object_id": int(object_id),
                "name": _object_name(names, int(object_id)),
                "num_samples": int(mask.sum()),
                "positive_fraction": m["positive_fraction"],
                "accuracy": m["accuracy"],
                "balanced_accuracy": m["balanced_accuracy"],
                "average_precision": m["average_precision"],
                "mean_score": float(scores[mask].mean()),
            }
        )
    return sorted(rows, key=lambda r: (r["accuracy"], r["object_id"]))
