"""Binary classification metrics (dexnet.metrics) against brute-force definitions."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from dexnet.metrics import (
    MetricInputError,
    average_precision,
    binary_metrics,
    calibration_bins,
    precision_recall_curve,
    roc_auc,
)


def brute_force_ap(y, s):
    """Mean over positives of the precision among all items scored ≥ that positive's score.

    Tied items enter the ranking together (the documented tie rule), so a positive tied with a
    negative sees both. Written one positive at a time, without sorting or curves.
    """
    precisions = []
    for i in np.flatnonzero(y == 1):
        ranked_at_least = s >= s[i]
        precisions.append(np.sum(ranked_at_least & (y == 1)) / np.sum(ranked_at_least))
    return float(np.mean(precisions))


def threshold_sweep_ap(y, s):
    """Σ (R_n - R_{n-1}) P_n over distinct thresholds, one threshold at a time."""
    total, previous = 0.0, 0.0
    for t in np.unique(s)[::-1]:
        predicted = s >= t
        tp = np.sum(predicted & (y == 1))
        recall, precision = tp / y.sum(), tp / predicted.sum()
        total += (recall - previous) * precision
        previous = recall
    return total


def naive_auc(y, s):
    """Probability that a random positive outscores a random negative (ties count half)."""
    pos, neg = s[y == 1], s[y == 0]
    return np.mean([(p > n) + 0.5 * (p == n) for p in pos for n in neg])


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("decimals", [1, 6], ids=["many-ties", "few-ties"])
def test_ap_and_auc_match_brute_force_definitions(seed, decimals):
    rng = np.random.default_rng(seed)
    y = rng.integers(0, 2, 120)
    s = np.round(np.clip(0.3 * y + rng.normal(0.35, 0.2, 120), 0, 1), decimals)
    assert average_precision(y, s) == pytest.approx(brute_force_ap(y, s), abs=1e-12)
    assert average_precision(y, s) == pytest.approx(threshold_sweep_ap(y, s), abs=1e-12)
    assert roc_auc(y, s) == pytest.approx(naive_auc(y, s), abs=1e-12)


def test_known_values():
    # sklearn.metrics.average_precision_score([0, 0, 1, 1], [0.1, 0.4, 0.35, 0.8]) == 0.8333
    y = np.array([0, 0, 1, 1])
    s = np.array([0.1, 0.4, 0.35, 0.8])
    assert roc_auc(y, s) == 0.75
    assert average_precision(y, s) == pytest.approx(0.5 * 1 + 0.5 * 2 / 3)
    _, recall, thresholds = precision_recall_curve(y, s)
    assert thresholds.tolist() == [0.8, 0.4, 0.35, 0.1]
    assert recall.tolist() == [0.5, 0.5, 1.0, 1.0]
    m = binary_metrics(y, s)
    assert (m["tp"], m["fp"], m["tn"], m["fn"]) == (1, 0, 2, 1)
    assert m["accuracy"] == 0.75 and m["balanced_accuracy"] == 0.75 and m["precision"] == 1.0


def test_a_positive_tied_with_a_negative_gets_the_precision_of_the_tie_group():
    assert average_precision([1, 0], [0.5, 0.5]) == 0.5
    assert average_precision([1, 0, 1], [0.9, 0.5, 0.5]) == pytest.approx((1 + 2 / 3) / 2)


def test_labels_may_be_bools_or_float_zeros_and_ones_and_passed_by_keyword():
    s = [0.1, 0.4, 0.35, 0.8]
    expected = average_precision([0, 0, 1, 1], s)
    assert average_precision([False, False, True, True], s) == expected
    assert average_precision(np.array([0.0, 0.0, 1.0, 1.0]), s) == expected
    assert average_precision(scores=s, labels=[0, 0, 1, 1]) == expected


@pytest.mark.parametrize(
    "metric", [average_precision, roc_auc, binary_metrics, calibration_bins, precision_recall_curve]
)
def test_swapped_arguments_raise_instead_of_passing_silently(metric):
    labels, scores = [0, 0, 1, 1], [0.1, 0.4, 0.35, 0.8]
    with pytest.raises(MetricInputError, match=r"labels must be 0/1.*swapped"):
        metric(scores, labels)


@pytest.mark.parametrize(
    ("labels", "scores", "message"),
    [
        ([0, 2, 1], [0.1, 0.2, 0.3], "labels must be 0/1"),
        ([0, np.nan, 1], [0.1, 0.2, 0.3], "labels must be 0/1"),
        (["yes", "no"], [0.1, 0.2], "labels must be 0/1"),
        ([0, 1, 1], [0.1, np.nan, 0.3], "scores must be finite"),
        ([0, 1], [0.1, 0.2, 0.3], "differ in length"),
    ],
)
def test_invalid_inputs_name_the_problem(labels, scores, message):
    with pytest.raises(MetricInputError, match=message):
        average_precision(labels, scores)


def test_undefined_values_are_nan_not_zero():
    m = binary_metrics(np.zeros(5), np.full(5, 0.2))
    assert np.isnan(m["recall"]) and np.isnan(m["average_precision"]) and np.isnan(m["roc_auc"])
    assert np.isnan(m["precision"]) and m["accuracy"] == 1.0 and m["balanced_accuracy"] == 1.0
    assert np.isnan(average_precision([], []))


def test_calibration_bins():
    y = np.array([0, 1, 1, 1, 0, 0])
    s = np.array([0.05, 0.95, 0.92, 1.0, 0.55, 0.45])
    cal = calibration_bins(y, s)
    assert cal["count"].tolist() == [1, 0, 0, 0, 1, 1, 0, 0, 0, 3]
    assert cal["fraction_positive"][9] == 1.0 and np.isnan(cal["fraction_positive"][1])
    expected = (0.05 + 0.55 + 0.45 + (1 - (0.95 + 0.92 + 1.0) / 3) * 3) / 6
    assert cal["expected_calibration_error"] == pytest.approx(expected)


def test_importing_the_metrics_does_not_import_torch():
    code = "import sys, dexnet.metrics; assert 'torch' not in sys.modules, 'torch imported'"
    subprocess.run([sys.executable, "-c", code], check=True)
