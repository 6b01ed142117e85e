"""Binary classification metrics, re-exported from :mod:`dexnet.metrics` (their one home).

Kept so ``from dexnet.learn.metrics import binary_metrics`` keeps working; new code should
import :mod:`dexnet.metrics`, which does not import torch (this package does).
"""

from __future__ import annotations

from dexnet.metrics import (
    MetricInputError,
    average_precision,
    binary_metrics,
    calibration_bins,
    precision_recall_curve,
    roc_auc,
    roc_curve,
)

__all__ = [
    "MetricInputError",
    "average_precision",
    "binary_metrics",
    "calibration_bins",
    "precision_recall_curve",
    "roc_auc",
    "roc_curve",
]
