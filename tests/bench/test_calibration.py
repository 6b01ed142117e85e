"""Supervisor calibration: an isotonic fit of physics success on q, per gripper."""

from __future__ import annotations

import json

import numpy as np
import pytest

from dexnet.bench.calibration import Calibration, fit_calibration, load_calibration


def test_fit_is_the_pooled_monotone_success_rate():
    # suction: rates 0/2 at q 0.2, 1/2 at 0.4, 0/2 at 0.6 (a violation), 2/2 at 0.8
    attempts = [
        ("suction", q, s)
        for q, s in [(0.2, 0), (0.2, 0), (0.4, 1), (0.4, 0), (0.6, 0), (0.6, 0), (0.8, 1), (0.8, 1)]
    ]
    attempts += [("parallel_jaw", 0.3, True), ("parallel_jaw", 0.7, True)]  # fmt: skip
    cal = fit_calibration(attempts, "test")
    qs, ps = cal.curves["suction"]
    np.testing.assert_allclose(qs, [0.2, 0.4, 0.6, 0.8])
    # pool adjacent violators: 0.4 and 0.6 pool to 1/4
    np.testing.assert_allclose(ps, [0.0, 0.25, 0.25, 1.0])
    assert cal.counts == {"parallel_jaw": 2, "suction": 8}
    assert cal.probability("suction", 0.1) == 0.0  # below the first fitted q: the first
    assert cal.probability("suction", 0.5) == 0.25  # a step: the fitted q at or below
    assert cal.probability("suction", 0.95) == 1.0
    assert cal.probability("parallel_jaw", 0.5) == 1.0
    assert cal.probability("other", 0.37) == 0.37  # no curve: q itself


def test_round_trip_and_bad_files(tmp_path):
    cal = fit_calibration([("suction", 0.1, False), ("suction", 0.9, True)], "src")
    path = tmp_path / "cal.json"
    path.write_text(json.dumps(cal.to_json()))
    back = load_calibration(path)
    assert back.source == "src" and back.counts == {"suction": 2}
    assert back.probability("suction", 0.9) == 1.0 and back.probability("suction", 0.5) == 0.0
    bad = {"curves": {"suction": {"q": [0.1, 0.9], "p": [0.8, 0.2]}}}
    path.write_text(json.dumps(bad))
    with pytest.raises(ValueError, match="not a monotone step function"):
        load_calibration(path)
    path.write_text("{")
    with pytest.raises(ValueError, match="cannot read the supervisor calibration"):
        load_calibration(path)
    with pytest.raises(ValueError, match="without a finite q"):
        fit_calibration([("suction", None, True)])


def test_shipped_calibration_loads_and_is_monotone():
    cal = load_calibration()
    assert isinstance(cal, Calibration)
    for _, ps in cal.curves.values():
        assert np.all(np.diff(ps) >= 0) and np.all((0 <= ps) & (ps <= 1))
