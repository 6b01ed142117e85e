"""dexnet.learn.metrics is the one metrics module, dexnet.metrics, re-exported."""

from __future__ import annotations

import dexnet.metrics
from dexnet.learn import metrics as learn_metrics


def test_learn_metrics_re_exports_the_one_metrics_module():
    # the definitions and their tests live in dexnet.metrics / tests/test_metrics.py
    for name in learn_metrics.__all__:
        assert getattr(learn_metrics, name) is getattr(dexnet.metrics, name), name


def test_learn_metrics_takes_labels_first():
    assert learn_metrics.average_precision([0, 0, 1, 1], [0.1, 0.4, 0.35, 0.8]) > 0.83
