import numpy as np
import pytest

from dexnet.learn.metrics import (
    average_precision,
    binary_metrics,
    calibration_bins,
    precision_recall_curve,
    roc_auc,
)


def naive_auc(y, s):
    """Probability that a random positive outscores a random negative (ties count half)."""
    pos, neg = s[y == 1], s[y == 0]
    return np.mean([(p > n) + 0.5 * (p == n) for p in pos for n in neg])


def naive_ap(y, s):
    """Σ (R_n - R_{n-1}) P_n over distinct thresholds, one threshold at a time."""
    total, previous = 0.0, 0.0
    for t in np.unique(s)[::-1]:
        predicted = s >= t
        tp = np.sum(predicted & (y == 1))
        recall, precision = tp / y.sum(), tp / predicted.sum()
        total += (recall - previous) * precision
        previous = recall
    return total


@pytest.mark.parametrize("seed", range(4))
def test_auc_and_ap_match_naive_references_with_ties(seed):
    rng = np.random.default_rng(seed)
    y = rng.integers(0, 2, 150)
    s = np.round(np.clip(0.3 * y + rng.normal(0.35, 0.2, 150), 0, 1), 1)  # many ties
    assert roc_auc(y, s) == pytest.approx(naive_auc(y, s), abs=1e-12)
    assert average_precision(y, s) == pytest.approx(naive_ap(y, s), abs=1e-12)


def test_known_values():
    y = np.array([0, 0, 1, 1])
    s = np.array([0.1, 0.4, 0.35, 0.8])
    assert roc_auc(y, s) == 0.75
    assert average_precision(y, s) == pytest.approx(0.5 * 1 + 0.5 * 2 / 3)  # sklearn: 0.8333
    _, recall, thresholds = precision_recall_curve(y, s)
    assert thresholds.tolist() == [0.8, 0.4, 0.35, 0.1]
    assert recall.tolist() == [0.5, 0.5, 1.0, 1.0]
    m = binary_metrics(y, s)
    assert (m["tp"], m["fp"], m["tn"], m["fn"]) == (1, 0, 2, 1)
    assert m["accuracy"] == 0.75 and m["balanced_accuracy"] == 0.75 and m["precision"] == 1.0


def test_undefined_values_are_nan_not_zero():
    m = binary_metrics(np.zeros(5), np.full(5, 0.2))
    assert np.isnan(m["recall"]) and np.isnan(m["average_precision"]) and np.isnan(m["roc_auc"])
    assert np.isnan(m["precision"]) and m["accuracy"] == 1.0 and m["balanced_accuracy"] == 1.0


def test_calibration_bins():
    y = np.array([0, 1, 1, 1, 0, 0])
    s = np.array([0.05, 0.95, 0.92, 1.0, 0.55, 0.45])
    cal = calibration_bins(y, s)
    assert cal["count"].tolist() == [1, 0, 0, 0, 1, 1, 0, 0, 0, 3]
    assert cal["fraction_positive"][9] == 1.0 and np.isnan(cal["fraction_positive"][1])
    expected = (0.05 + 0.55 + 0.45 + (1 - (0.95 + 0.92 + 1.0) / 3) * 3) / 6
    assert cal["expected_calibration_error"] == pytest.approx(expected)
