"""Binary classification metrics on numpy arrays: true labels (0/1) and predicted scores.

The one home of these metrics for every layer: the benchmark (:mod:`dexnet.bench`, no torch)
and the GQ-CNN evaluation (:mod:`dexnet.learn`, which re-exports this module as
``dexnet.learn.metrics``). Every function takes ``(labels, scores)`` in scikit-learn's order
(``y_true, y_score``), and either may be passed by keyword.

Definitions follow scikit-learn so numbers compare with the literature: average precision is
``Σ_n (R_n - R_{n-1}) P_n`` over the distinct score thresholds (no interpolation); ROC AUC is
the trapezoidal area under (FPR, TPR) including (0, 0); balanced accuracy is the mean of the
true positive and true negative rates. Ties in scores are one threshold: tied items enter the
ranking together, so a positive tied with a negative gets the precision of the whole tie group.
A quantity that is undefined for the data (precision with no predicted positives, AP without
positives, ...) is NaN, never a silent 0.

Inputs are checked so that swapped arguments cannot pass silently: ``labels`` must hold only
0 and 1 (or booleans) and ``scores`` must be finite; anything else raises
:class:`MetricInputError` naming the offending values.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dexnet.errors import DexnetError

__all__ = [
    "MetricInputError",
    "average_precision",
    "binary_metrics",
    "calibration_bins",
    "precision_recall_curve",
    "roc_auc",
    "roc_curve",
]


class MetricInputError(DexnetError, ValueError):
    """Labels that are not 0/1, non-finite scores, or labels and scores of different lengths."""


def _inputs(labels: ArrayLike, scores: ArrayLike) -> tuple[NDArray, NDArray]:
    """Validated ``(labels, scores)`` as ``(N,) int64`` 0/1 and ``(N,) float64``.

    Raises
    ------
    MetricInputError
        If a label is not 0/1 (bools and 0.0/1.0 floats are fine), a score is NaN or infinite,
        or the lengths differ. Labels that look like scores usually mean the two arguments
        were swapped; the message says so.
    """
    raw = np.asarray(labels).reshape(-1)
    if raw.dtype != bool:
        try:
            numeric = raw.astype(np.float64)
        except (TypeError, ValueError) as error:
            raise MetricInputError(
                f"labels must be 0/1 or booleans, got dtype {raw.dtype}"
            ) from error
        bad = ~np.isin(numeric, (0.0, 1.0))
        if bad.any():
            examples = ", ".join(f"{v:g}" for v in numeric[bad][:3])
            raise MetricInputError(
                f"labels must be 0/1 or booleans, got {int(bad.sum())} other value(s) "
                f"(e.g. {examples}); the order is (labels, scores), as in scikit-learn — "
                "were the arguments swapped?"
            )
    y = raw.astype(np.int64)
    s = np.asarray(scores, dtype=np.float64).reshape(-1)
    if y.shape != s.shape:
        raise MetricInputError(f"labels ({y.shape}) and scores ({s.shape}) differ in length")
    if not np.isfinite(s).all():
        raise MetricInputError(
            f"scores must be finite, got {int((~np.isfinite(s)).sum())} NaN or infinite value(s)"
        )
    return y, s


def _threshold_counts(y: NDArray, s: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """Cumulative (tp, fp) at each distinct score, descending, and those thresholds."""
    order = np.argsort(-s, kind="mergesort")
    y, s = y[order], s[order]
    last = np.r_[np.flatnonzero(np.diff(s)), len(s) - 1] if len(s) else np.zeros(0, np.int64)
    tp = np.cumsum(y)[last]
    fp = (last + 1) - tp
    return tp.astype(np.float64), fp.astype(np.float64), s[last]


def roc_curve(labels: ArrayLike, scores: ArrayLike) -> tuple[NDArray, NDArray, NDArray]:
    """False and true positive rates at each threshold.

    Parameters
    ----------
    labels : (N,) bool or int, 0/1
        True classes.
    scores : (N,) float
        Predicted scores; larger means more likely positive.

    Returns
    -------
    fpr, tpr : (k + 1,) float64
        Starting at (0, 0); NaN if a class is absent.
    thresholds : (k + 1,) float64
        Scores ≥ threshold are positive; the first is +inf.
    """
    y, s = _inputs(labels, scores)
    tp, fp, thresholds = _threshold_counts(y, s)
    positives, negatives = y.sum(), len(y) - y.sum()
    tpr = np.r_[0.0, tp] / positives if positives else np.full(len(tp) + 1, np.nan)
    fpr = np.r_[0.0, fp] / negatives if negatives else np.full(len(fp) + 1, np.nan)
    return fpr, tpr, np.r_[np.inf, thresholds]


def roc_auc(labels: ArrayLike, scores: ArrayLike) -> float:
    """Area under the ROC curve (NaN if a class is absent), by the trapezoidal rule.

    Parameters
    ----------
    labels : (N,) bool or int, 0/1
        True classes.
    scores : (N,) float
        Predicted scores; larger means more likely positive.

    Returns
    -------
    float
        AUC in [0, 1]; NaN if only one class is present.

    Raises
    ------
    MetricInputError
        If a label is not 0/1, a score is not finite, or the lengths differ.
    """
    fpr, tpr, _ = roc_curve(labels, scores)
    if np.isnan(fpr).any() or np.isnan(tpr).any():
        return float("nan")
    return float(np.sum(np.diff(fpr) * (tpr[1:] + tpr[:-1]) / 2))


def precision_recall_curve(
    labels: ArrayLike, scores: ArrayLike
) -> tuple[NDArray, NDArray, NDArray]:
    """Precision and recall at each threshold, in order of decreasing threshold.

    Parameters
    ----------
    labels : (N,) bool or int, 0/1
        True classes.
    scores : (N,) float
        Predicted scores; larger means more likely positive.

    Returns
    -------
    precision, recall : (k,) float64
        Recall is NaN without positives.
    thresholds : (k,) float64
        The distinct scores, descending.
    """
    y, s = _inputs(labels, scores)
    tp, fp, thresholds = _threshold_counts(y, s)
    positives = y.sum()
    precision = tp / np.maximum(tp + fp, 1)
    recall = tp / positives if positives else np.full(len(tp), np.nan)
    return precision, recall, thresholds


def average_precision(labels: ArrayLike, scores: ArrayLike) -> float:
    """Average precision ``Σ (R_n - R_{n-1}) P_n`` (scikit-learn's ``average_precision_score``).

    Equivalently, the mean over positives of the precision among all items scored at least as
    high as that positive (tied items enter together).

    Parameters
    ----------
    labels : (N,) bool or int, 0/1
        True classes; anything but 0/1 raises :class:`MetricInputError`.
    scores : (N,) float
        Predicted scores; larger means more likely positive.

    Returns
    -------
    float
        In (0, 1]; NaN without positives (including ``N == 0``).
    """
    precision, recall, _ = precision_recall_curve(labels, scores)
    if len(recall) == 0 or np.isnan(recall).any():
        return float("nan")
    return float(np.sum(np.diff(np.r_[0.0, recall]) * precision))


def calibration_bins(labels: ArrayLike, scores: ArrayLike, num_bins: int = 10) -> dict:
    """Reliability diagram data: equal-width probability bins.

    Parameters
    ----------
    labels : (N,) bool or int, 0/1
        True classes.
    scores : (N,) float
        Predicted probabilities in [0, 1].
    num_bins : int
        Number of equal-width bins on [0, 1].

    Returns
    -------
    dict
        ``edges`` (num_bins + 1,), ``mean_predicted``, ``fraction_positive`` (NaN in empty
        bins) and ``count`` (num_bins,), and ``expected_calibration_error`` (count-weighted
        mean of |fraction_positive - mean_predicted|).
    """
    y, s = _inputs(labels, scores)
    edges = np.linspace(0.0, 1.0, num_bins + 1)
    which = np.clip(np.digitize(s, edges[1:-1], right=False), 0, num_bins - 1)
    count = np.bincount(which, minlength=num_bins).astype(np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean_predicted = np.bincount(which, weights=s, minlength=num_bins) / count
        fraction = np.bincount(which, weights=y, minlength=num_bins) / count
    gap = np.abs(fraction - mean_predicted)
    ece = float(np.nansum(gap * count) / max(count.sum(), 1))
    return {
        "edges": edges,
        "mean_predicted": mean_predicted,
        "fraction_positive": fraction,
        "count": count.astype(np.int64),
        "expected_calibration_error": ece,
    }


def _ratio(numerator: float, denominator: float) -> float:
    return float(numerator / denominator) if denominator else float("nan")


def _mean_defined(*values: float) -> float:
    """Mean of the values that are not NaN (NaN if none is)."""
    defined = [v for v in values if not np.isnan(v)]
    return float(np.mean(defined)) if defined else float("nan")


def binary_metrics(labels: ArrayLike, scores: ArrayLike, threshold: float = 0.5) -> dict:
    """Scalar metrics at ``threshold`` plus threshold-free AP and ROC AUC.

    Parameters
    ----------
    labels : (N,) bool or int, 0/1
        True classes.
    scores : (N,) float
        Predicted probabilities; ``scores >= threshold`` is a positive prediction.
    threshold : float
        Decision threshold.

    Returns
    -------
    dict
        num_samples, positive_fraction, accuracy, balanced_accuracy, precision, recall, f1,
        true_negative_rate, average_precision, roc_auc, tp, fp, tn, fn, log_loss.
    """
    y, s = _inputs(labels, scores)
    predicted = s >= threshold
    tp = int(np.sum(predicted & (y == 1)))
    fp = int(np.sum(predicted & (y == 0)))
    tn = int(np.sum(~predicted & (y == 0)))
    fn = int(np.sum(~predicted & (y == 1)))
    recall, tnr = _ratio(tp, tp + fn), _ratio(tn, tn + fp)
    precision = _ratio(tp, tp + fp)
    clipped = np.clip(s, 1e-7, 1 - 1e-7)
    log_loss = (
        float(-np.mean(y * np.log(clipped) + (1 - y) * np.log(1 - clipped)))
        if len(y)
        else float("nan")
    )
    return {
        "num_samples": len(y),
        "positive_fraction": _ratio(y.sum(), len(y)),
        "accuracy": _ratio(tp + tn, len(y)),
        "balanced_accuracy": _mean_defined(recall, tnr),
        "precision": precision,
        "recall": recall,
        "true_negative_rate": tnr,
        "f1": _ratio(2 * tp, 2 * tp + fp + fn),
        "average_precision": average_precision(y, s),
        "roc_auc": roc_auc(y, s),
        "log_loss": log_loss,
        "tp": tp,
        "fp": fp,
        "tn": tn,
        "fn": fn,
    }
