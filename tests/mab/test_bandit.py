"""CCBP beliefs, priors, Thompson sampling and the bandit loop, against closed forms."""

import numpy as np
import pytest
from scipy import integrate, stats

from dexnet.mab import (
    BetaBelief,
    CorrelatedBandit,
    lower_confidence_bound,
    prior_from_data,
    run_bandit,
)


def _fixed_rewards(successes: list[int]):
    """A pull function that hands out a fixed 0/1 sequence per arm, and counts."""
    streams = {arm: list(seq) for arm, seq in enumerate(successes)}

    def pull(arm):
        return streams[arm].pop(0) if streams[arm] else 0

    return pull


def test_independent_arms_are_beta_bernoulli_counts():
    rng = np.random.default_rng(0)
    bandit = CorrelatedBandit(BetaBelief.uniform(4, 1.0, 1.0), kernel=np.eye(4))
    plain = CorrelatedBandit(BetaBelief.uniform(4, 1.0, 1.0))
    counts = np.zeros((4, 2))
    for _ in range(300):
        arm, reward = int(rng.integers(4)), int(rng.random() < 0.3)
        bandit.update(arm, reward)
        plain.update(arm, reward)
        counts[arm, 1 - reward] += 1
    np.testing.assert_array_equal(bandit.belief.alpha, 1.0 + counts[:, 0])
    np.testing.assert_array_equal(bandit.belief.beta, 1.0 + counts[:, 1])
    np.testing.assert_array_equal(plain.belief.alpha, bandit.belief.alpha)
    np.testing.assert_array_equal(plain.belief.beta, bandit.belief.beta)


def test_identical_arms_share_every_count():
    bandit = CorrelatedBandit(BetaBelief.uniform(5, 2.0, 3.0), kernel=np.ones((5, 5)))
    rewards = [1, 0, 1, 1, 0, 0, 1]
    for i, r in enumerate(rewards):
        bandit.update(i % 5, r)
    np.testing.assert_array_equal(bandit.belief.alpha, 2.0 + sum(rewards))
    np.testing.assert_array_equal(bandit.belief.beta, 3.0 + len(rewards) - sum(rewards))


def test_correlated_update_adds_kernel_weighted_fractions():
    kernel = np.array([[1.0, 0.5, 0.0], [0.5, 1.0, 0.2], [0.0, 0.2, 1.0]])
    bandit = CorrelatedBandit(BetaBelief.uniform(3), kernel)
    bandit.update(1, 1)
    bandit.update(2, 0)
    np.testing.assert_allclose(bandit.belief.alpha, [1.5, 2.0, 1.2])
    np.testing.assert_allclose(bandit.belief.beta, [1.0, 1.2, 2.0])


def test_prior_sums_match_the_equations_on_a_hand_made_database():
    """Eqs. 3.4.2-3.4.3 by explicit loops over a 3-candidate, 4-grasp database."""
    kernel = np.array([[1.0, 0.2, 0.0, 0.5], [0.0, 0.0, 0.0, 0.0], [0.3, 0.3, 0.3, 0.3]])
    Z, N = np.array([10.0, 0.0, 4.0, 7.0]), 10.0
    belief = prior_from_data(kernel, Z, N, alpha0=1.0, beta0=2.0)
    for j in range(3):
        alpha = 1.0 + sum(kernel[j, i] * Z[i] for i in range(4))
        beta = 2.0 + sum(kernel[j, i] * (N - Z[i]) for i in range(4))
        assert belief.alpha[j] == pytest.approx(alpha)
        assert belief.beta[j] == pytest.approx(beta)
    with pytest.raises(ValueError, match="0 ≤ Z ≤ N"):
        prior_from_data(kernel, np.array([11.0, 0, 0, 0]), N)


def test_thompson_sampling_picks_each_arm_with_its_probability_of_being_best():
    """Two fixed beliefs: P(select arm 0) = P(θ₀ > θ₁) = ∫ f₀(x) F₁(x) dx."""
    a, b = stats.beta(3, 5), stats.beta(4, 4)
    p0, _ = integrate.quad(lambda x: a.pdf(x) * b.cdf(x), 0, 1)
    bandit = CorrelatedBandit(BetaBelief(np.array([3.0, 4.0]), np.array([5.0, 4.0])))
    rng = np.random.default_rng(1)
    n = 20000
    share = np.mean([bandit.select("thompson", rng) == 0 for _ in range(n)])
    assert abs(share - p0) < 4 * np.sqrt(p0 * (1 - p0) / n)
    assert 0.2 < p0 < 0.4  # the two arms are far enough apart to tell a wrong rule


def test_lower_confidence_bound_is_the_beta_quantile():
    belief = BetaBelief(np.array([1.0, 5.0, 20.0]), np.array([1.0, 2.0, 3.0]))
    expected = stats.beta.ppf(0.25, belief.alpha, belief.beta)
    np.testing.assert_allclose(lower_confidence_bound(belief, 0.75), expected, rtol=1e-10)


def test_thompson_sampling_finds_the_best_arm_and_pulls_it_most():
    true = np.array([0.2, 0.5, 0.8, 0.45, 0.6])
    rewards = np.random.default_rng(2).random((5, 2000)) < true[:, None]
    pull = _fixed_rewards(rewards.astype(int).tolist())
    bandit = CorrelatedBandit(BetaBelief.uniform(5))
    trace = run_bandit(bandit, pull, 600, np.random.default_rng(3), "thompson")
    assert trace.best[-1] == 2
    assert np.bincount(trace.pulled, minlength=5).argmax() == 2
    assert (trace.pulled == 2).mean() > 0.5
    uniform = run_bandit(
        CorrelatedBandit(BetaBelief.uniform(5)), pull, 600, np.random.default_rng(3), "uniform"
    )
    assert np.bincount(uniform.pulled, minlength=5).min() > 80


def test_bad_inputs_are_clear_errors():
    with pytest.raises(ValueError, match="must be \\(3, 3\\)"):
        CorrelatedBandit(BetaBelief.uniform(3), np.eye(2))
    with pytest.raises(ValueError, match="itself must be 1"):
        CorrelatedBandit(BetaBelief.uniform(2), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="unknown selection rule"):
        CorrelatedBandit(BetaBelief.uniform(2)).select("greedy", np.random.default_rng(0))


def test_recording_a_few_iterations_reports_the_same_best_arms():
    true = np.array([0.3, 0.7, 0.5])
    rewards = (np.random.default_rng(4).random((3, 500)) < true[:, None]).astype(int).tolist()
    full = run_bandit(
        CorrelatedBandit(BetaBelief.uniform(3)),
        _fixed_rewards(rewards),
        200,
        np.random.default_rng(5),
    )
    some = run_bandit(
        CorrelatedBandit(BetaBelief.uniform(3)),
        _fixed_rewards(rewards),
        200,
        np.random.default_rng(5),
        record=[1, 10, 200],
    )
    np.testing.assert_array_equal(some.pulled, full.pulled)
    np.testing.assert_array_equal(some.recorded, [1, 10, 200])
    np.testing.assert_array_equal(some.best, full.best[[0, 9, 199]])
    with pytest.raises(ValueError, match="recorded iterations"):
        run_bandit(
            CorrelatedBandit(BetaBelief.uniform(3)),
            _fixed_rewards(rewards),
            5,
            np.random.default_rng(5),
            record=[6],
        )
