"""Binary classification metrics on numpy arrays (labels 0/1, predicted probabilities).

Definitions follow scikit-learn so numbers compare with the literature: average precision is
``Σ_n (R_n - R_{n-1}) P_n`` over the distinct score thresholds (no interpolation); ROC AUC is
the trapezoidal area under (FPR, TPR) including (0, 0); balanced accuracy is the mean of the
true positive and true negative rates. Ties in scores are one threshold. A quantity that is
undefined for the data (precision with no predicted positives, AP without positives, ...) is
NaN, never a silent 0.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "average_precision",
    "binary_metrics",
    "calibration_bins",
    "precision_recall_curve",
    "roc_auc",
    "roc_curve",
]


def _inputs(labels: ArrayLike, scores: ArrayLike) -> tuple[NDArray, NDArray]:
    y = np.asarray(labels).reshape(-1).astype(np.int64)
    s = np.asarray(scores, dtype=np.float64).reshape(-1)
    if y.shape != s.shape:
        raise ValueError(f"labels ({y.shape}) and scores ({s.shape}) differ in length")
    return y, s


def _threshold_counts(y: NDArray, s: NDArray):
    """Cumulative (tp, fp) at each distinct score, descending, and those thresholds."""
    order = np.argsort(-s, kind="mergesort")
    y, s = y[order], s[order]
    last = np.r_[np.flatnonzero(np.diff(s)), len(s) - 1] if len(s) else np.zeros(0, np.int64)
    tp = np.cumsum(y)[last]
    fp = (last + 1) - tp
    return tp.astype(np.float64), fp.astype(np.float64), s[last]


def roc_curve(labels: ArrayLike, scores: ArrayLike):
    """False and true positive rates at each threshold.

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
    """Area under the ROC curve (NaN if a class is absent)."""
    fpr, tpr, _ = roc_curve(labels, scores)
    if np.isnan(fpr).any() or np.isnan(tpr).any():
        return float("nan")
    return float(np.sum(np.diff(fpr) * (tpr[1:] + tpr[:-1]) / 2))


def precision_recall_curve(labels: ArrayLike, scores: ArrayLike):
    """Precision and recall at each threshold, in order of decreasing threshold.

    Returns
    -------
    precision, recall : (k,) float64
    thresholds : (k,) float64
    """
    y, s = _inputs(labels, scores)
    tp, fp, thresholds = _threshold_counts(y, s)
    positives = y.sum()
    precision = tp / np.maximum(tp + fp, 1)
    recall = tp / positives if positives else np.full(len(tp), np.nan)
    return precision, recall, thresholds


def average_precision(labels: ArrayLike, scores: ArrayLike) -> float:
    """``Σ (R_n - R_{n-1}) P_n`` (NaN without positives)."""
    precision, recall, _ = precision_recall_curve(labels, scores)
    if len(recall) == 0 or np.isnan(recall).any():
        return float("nan")
    return float(np.sum(np.diff(np.r_[0.0, recall]) * precision))


def calibration_bins(labels: ArrayLike, scores: ArrayLike, num_bins: int = 10) -> dict:
    """Reliability diagram data: equal-width probability bins.

    Returns
    -------
    dict with ``edges`` (num_bins + 1,), ``mean_predicted``, ``fraction_positive`` (NaN in
    empty bins) and ``count`` (num_bins,), and ``expected_calibration_error`` (count-weighted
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

    Returns
    -------
    dict: num_samples, positive_fraction, accuracy, balanced_accuracy, precision, recall,
    f1, true_negative_rate, average_precision, roc_auc, tp, fp, tn, fn, log_loss.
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
