"""The prior cap and the validation bandit runs that choose it."""

import numpy as np
import pytest

from dexnet.mab.bandit import BetaBelief
from dexnet.mab.fit import cap_counts
from dexnet.mab.kernel import KernelBandwidths
from dexnet.mab.tune import log_area, simulated_curve


def test_cap_keeps_the_prior_mean_and_bounds_its_pseudo_counts():
    alpha, beta = np.array([1.0, 301.0, 2.0, 51.0]), np.array([1.0, 101.0, 4.0, 1.0])
    a, b = cap_counts(alpha, beta, 1.0, 1.0, 40.0)
    for i in (1, 3):  # over the cap: scaled to 40 pseudo-counts, same mean of the data part
        assert a[i] + b[i] - 2 == pytest.approx(40.0)
        assert (a[i] - 1) / 40 == pytest.approx((alpha[i] - 1) / (alpha[i] + beta[i] - 2))
    np.testing.assert_array_equal(a[[0, 2]], alpha[[0, 2]])  # under the cap: unchanged
    np.testing.assert_array_equal(b[[0, 2]], beta[[0, 2]])
    a, b = cap_counts(alpha, beta, 1.0, 1.0, np.inf)
    np.testing.assert_array_equal(a, alpha)
    with pytest.raises(ValueError, match="positive"):
        cap_counts(alpha, beta, 1.0, 1.0, 0.0)


def test_log_area_weighs_every_decade_alike():
    its = np.array([1, 10, 100, 1000])
    assert log_area(its, np.full(4, 0.7)) == pytest.approx(0.7)
    assert log_area(its, np.array([0.0, 1.0, 1.0, 1.0])) == pytest.approx(1 - 0.5 / 3)
    with pytest.raises(ValueError, match="increasing"):
        log_area(np.array([1, 1]), np.ones(2))


def test_simulated_bandit_finds_a_lone_good_arm_and_a_knowing_prior_starts_there():
    """20 arms at P_F 0.05 and one at 0.9: Thompson sampling from Beta(1, 1) finds it within
    a few hundred pulls; a prior that knows it reports it before any pull."""
    truth = np.full(21, 0.05)
    truth[13] = 0.9
    flat = BetaBelief.uniform(21)
    its, curve = simulated_curve([truth], [flat], [None], 400, 8, 12, 0.75, seed=0)
    assert its[-1] == 400 and len(curve) == 1 + len(its)
    assert curve[-1] == pytest.approx(1.0)
    assert curve[0] < 0.2  # before any pull: an arbitrary arm
    knowing = BetaBelief(np.where(truth > 0.5, 30.0, 1.0), np.where(truth > 0.5, 3.0, 20.0))
    _, informed = simulated_curve([truth], [knowing], [None], 400, 8, 12, 0.75, seed=0)
    assert informed[0] == 1.0 and log_area(its, informed[1:]) > log_area(its, curve[1:])
    same = simulated_curve([truth], [flat], [None], 400, 8, 12, 0.75, seed=0)[1]
    np.testing.assert_array_equal(same, curve)


def test_scaled_bandwidths_scale_every_inverse_bandwidth():
    bw = KernelBandwidths(moment_arm=2.0, gradient_peak=3.0, shape=4.0, tilt=5.0)
    ten = bw.scaled(10.0)
    assert (ten.moment_arm, ten.gradient_peak, ten.shape, ten.tilt) == (20.0, 30.0, 40.0, 50.0)
    assert ten.gradient_sigma == bw.gradient_sigma and ten.tilt_window == bw.tilt_window
    with pytest.raises(ValueError):
        bw.scaled(0.0)
