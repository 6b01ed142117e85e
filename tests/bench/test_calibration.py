"""Supervisor calibration: an isotonic fit of physics success on q, per gripper."""

from __future__ import annotations

import json

import numpy as np
import pytest

from dexnet.bench.calibration import Calibration, fit_calibration, load_calibration


def test_fit_is_the_pooled_monotone_smoothed_rate_of_each_q_bin():
    # suction: 0/2 at q 0.05, 1/2 at 0.25, 0/2 at 0.45 (a violation), 2/2 at 0.85 and 1.0
    pairs = [(0.05, 0), (0.05, 0), (0.25, 1), (0.25, 0), (0.45, 0), (0.42, 0), (0.85, 1), (1.0, 1)]
    attempts = [("suction", q, s) for q, s in pairs]
    attempts += [("parallel_jaw", 0.3, True), ("parallel_jaw", 0.7, True)]
    cal = fit_calibration(attempts, "test", bin_width=0.2)
    qs, ps = cal.curves["suction"]
    np.testing.assert_allclose(qs, [0.0, 0.2, 0.4, 0.8])  # q = 1 joins the last bin
    # (wins + 1) / (n + 2) = 1/4, 2/4, 1/4, 3/4; 0.5 and 0.25 pool to 0.375
    np.testing.assert_allclose(ps, [0.25, 0.375, 0.375, 0.75])
    assert cal.counts == {"parallel_jaw": 2, "suction": 8}
    assert cal.probability("suction", 0.1) == 0.25
    assert cal.probability("suction", 0.7) == 0.375  # a step: the occupied bin at or below
    assert cal.probability("suction", 0.95) == 0.75  # two lucky attempts do not claim 1.0
    np.testing.assert_allclose(cal.curves["parallel_jaw"][1], [2 / 3, 2 / 3])
    assert cal.probability("other", 0.37) == 0.37  # no curve: q itself
    with pytest.raises(ValueError, match="bin_width"):
        fit_calibration(attempts, bin_width=0.0)


def test_round_trip_and_bad_files(tmp_path):
    cal = fit_calibration([("suction", 0.1, False), ("suction", 0.9, True)], "src")
    path = tmp_path / "cal.json"
    path.write_text(json.dumps(cal.to_json()))
    back = load_calibration(path)
    assert back.source == "src" and back.counts == {"suction": 2}
    assert back.probability("suction", 0.9) == pytest.approx(2 / 3, abs=1e-6)
    assert back.probability("suction", 0.5) == pytest.approx(1 / 3, abs=1e-6)
    bad = {"curves": {"suction": {"q": [0.1, 0.9], "p": [0.8, 0.2]}}}
    path.write_text(json.dumps(bad))
    with pytest.raises(ValueError, match="not a monotone step function"):
        load_calibration(path)
    path.write_text("{")
    with pytest.raises(ValueError, match="cannot read the calibration"):
        load_calibration(path)
    with pytest.raises(ValueError, match="without a finite q"):
        fit_calibration([("suction", None, True)])


def test_shipped_calibration_loads_and_is_monotone():
    cal = load_calibration()
    assert isinstance(cal, Calibration)
    for _, ps in cal.curves.values():
        assert np.all(np.diff(ps) >= 0) and np.all((0 <= ps) & (ps <= 1))
