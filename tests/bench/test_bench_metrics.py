"""Benchmark statistics."""

from __future__ import annotations

import math

import pytest

import dexnet.metrics
from dexnet.bench import average_precision, summarize, wilson_interval
from dexnet.metrics import MetricInputError


def test_wilson_interval_known_values():
    low, high = wilson_interval(5, 10)
    assert low == pytest.approx(0.2366, abs=1e-4)
    assert high == pytest.approx(0.7634, abs=1e-4)
    assert wilson_interval(0, 10)[0] == 0.0
    assert wilson_interval(10, 10)[1] == pytest.approx(1.0)
    assert all(math.isnan(v) for v in wilson_interval(0, 0))


def test_wilson_interval_holds_the_rate_exactly_at_the_ends():
    # 0 of 3 once gave a lower end of 5.6e-17 > 0 = the rate (float residue)
    for n in range(1, 60):
        for k in range(n + 1):
            low, high = wilson_interval(k, n)
            assert 0.0 <= low <= k / n <= high <= 1.0, (k, n)
        assert wilson_interval(0, n)[0] == 0.0 and wilson_interval(n, n)[1] == 1.0


def test_average_precision_is_the_one_metrics_module_in_sklearn_order():
    # sklearn.metrics.average_precision_score([0, 0, 1, 1], [0.1, 0.4, 0.35, 0.8]) == 0.8333
    assert average_precision is dexnet.metrics.average_precision
    assert average_precision([0, 0, 1, 1], [0.1, 0.4, 0.35, 0.8]) == pytest.approx(0.83333, 1e-4)
    assert average_precision([1, 0], [0.5, 0.5]) == pytest.approx(0.5)
    assert math.isnan(average_precision([0], [0.3]))


def test_the_old_argument_order_raises():
    # before the metrics were merged, dexnet.bench took (scores, labels)
    with pytest.raises(MetricInputError, match="swapped"):
        average_precision([0.1, 0.4, 0.35, 0.8], [0, 0, 1, 1])


def _record(policy, q, analytic, physics, declined=False):
    return {"policy": policy, "q": q, "analytic_success": analytic, "physics_success": physics,
            "robust": analytic, "planning_time": 0.1, "declined": declined}  # fmt: skip


def test_summarize():
    records = [
        _record("a", 0.9, True, True),
        _record("a", 0.8, True, False),
        _record("a", 0.2, False, False),
        _record("a", None, False, False, declined=True),
        _record("b", None, False, True),
    ]
    a, b = summarize(records, ["a", "b"])
    assert a["trials"] == 4
    assert a["physics_success_rate"] == 0.25
    assert a["success_rate"] == 0.5
    assert a["precision"] == 0.5
    assert a["agreement"] == pytest.approx(2 / 3)  # declined plans are not compared
    assert a["ap"] == pytest.approx(1.0)
    assert math.isnan(b["ap"]) and math.isnan(b["precision"])
