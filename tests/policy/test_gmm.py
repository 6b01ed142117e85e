"""The GMM used by CEM: EM fit and sampling."""

from __future__ import annotations

import numpy as np

from dexnet.policy import fit_gmm


def test_two_clusters_are_recovered():
    rng = np.random.default_rng(0)
    x = np.concatenate([rng.normal([0, 0], 0.1, (100, 2)), rng.normal([5, 5], 0.1, (100, 2))])
    gmm = fit_gmm(x, 2, np.random.default_rng(1), regularization=1e-4)
    order = np.argsort(gmm.means[:, 0])
    np.testing.assert_allclose(gmm.means[order], [[0, 0], [5, 5]], atol=0.05)
    np.testing.assert_allclose(gmm.weights, 0.5, atol=0.01)
    samples = gmm.sample(1000, np.random.default_rng(2))
    assert samples.shape == (1000, 2) and abs(np.mean(samples[:, 0] > 2.5) - 0.5) < 0.06


def test_degenerate_elites_do_not_break_the_fit():
    x = np.ones((3, 5))  # identical elites: one component, regularized covariance
    gmm = fit_gmm(x, 3, np.random.default_rng(0), regularization=0.01)
    assert len(gmm.weights) == 1
    np.testing.assert_allclose(gmm.covariances[0], 0.01 * np.eye(5), atol=1e-12)
    assert np.all(np.isfinite(gmm.sample(10, np.random.default_rng(0))))


def test_fit_is_deterministic():
    x = np.random.default_rng(0).normal(size=(25, 5))
    a = fit_gmm(x, 3, np.random.default_rng(7))
    b = fit_gmm(x, 3, np.random.default_rng(7))
    np.testing.assert_array_equal(a.means, b.means)


def test_distinct_rows_counts_like_numpy_unique():
    from dexnet.policy.gmm import distinct_rows

    rng = np.random.default_rng(0)
    for n in range(0, 30):
        x = rng.integers(0, 3, (n, 3)).astype(float)  # many repeated rows
        x[: n // 4, 0] = -0.0 if n % 2 else 0.0
        assert distinct_rows(x) == len(np.unique(x, axis=0))
        y = rng.normal(size=(n, 5))
        assert distinct_rows(y) == len(np.unique(y, axis=0))
