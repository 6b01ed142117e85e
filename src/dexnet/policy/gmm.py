"""Gaussian mixture models for the cross-entropy method: fit by EM, sample (numpy only).

CEM fits a handful of components to a few dozen elite grasps [Alg. 2], so the fit is small
and runs in well under a millisecond; what matters is that it is deterministic for a given
generator and never produces a singular covariance (``regularization`` is added to every
covariance diagonal, as scikit-learn's ``reg_covar`` that the original code used).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["GaussianMixture", "distinct_rows", "fit_gmm"]


@dataclass(frozen=True)
class GaussianMixture:
    """A mixture of K Gaussians in D dimensions.

    Attributes
    ----------
    weights : (K,) float64
        Mixing weights, summing to 1.
    means : (K, D) float64
    covariances : (K, D, D) float64
        Symmetric positive definite.
    """

    weights: NDArray[np.float64]
    means: NDArray[np.float64]
    covariances: NDArray[np.float64]

    def sample(self, n: int, rng: np.random.Generator) -> NDArray[np.float64]:
        """(n, D) samples: a component by weight, then its Gaussian.

        Parameters
        ----------
        n : int
            Number of samples.
        rng : numpy.random.Generator
            Draws the components and the standard normals.

        Returns
        -------
        (n, D) float64
            Samples in the units of the fitted points.
        """
        component = rng.choice(len(self.weights), size=n, p=self.weights)
        chol = np.linalg.cholesky(self.covariances)
        z = rng.standard_normal((n, self.means.shape[1]))
        return self.means[component] + np.einsum("nij,nj->ni", chol[component], z)

    def log_densities(self, x: NDArray) -> NDArray[np.float64]:
        """(n, K) log of weight × density of each component at (n, D) points."""
        d = x.shape[1]
        chol = np.linalg.cholesky(self.covariances)
        diff = x[:, None, :] - self.means[None]
        solved = np.linalg.solve(chol[None], diff[..., None])[..., 0]
        maha = np.sum(solved**2, axis=-1)
        log_det = 2.0 * np.sum(np.log(np.diagonal(chol, axis1=1, axis2=2)), axis=-1)
        return np.log(self.weights)[None] - 0.5 * (maha + log_det[None] + d * np.log(2 * np.pi))


def distinct_rows(x: NDArray) -> int:
    """Number of distinct rows of a finite (n, D) array: ``len(np.unique(x, axis=0))``.

    np.unique imports numpy.ma on its first call (about 40 ms of a plan's start-up); sorting
    the rows and comparing neighbours gives the same count.
    """
    x = np.asarray(x)
    if len(x) < 2:
        return len(x)
    rows = x[np.lexsort(x.T[::-1])]
    return 1 + int(np.any(rows[1:] != rows[:-1], axis=1).sum())


def fit_gmm(
    x: NDArray,
    num_components: int,
    rng: np.random.Generator,
    regularization: float = 0.01,
    iterations: int = 30,
) -> GaussianMixture:
    """Fit a GMM to (n, D) points by expectation-maximization.

    Means start at distinct points drawn with k-means++ weighting; the number of
    components is capped at the number of distinct points.

    Parameters
    ----------
    x : (n, D) float
        Points, n >= 1.
    num_components : int
        K (reduced to the number of distinct points if fewer).
    rng : numpy.random.Generator
        For the initialization.
    regularization : float
        Added to every covariance diagonal (units of x squared).
    iterations : int
        EM steps.

    Returns
    -------
    GaussianMixture
        K components in D dimensions, in the units of ``x``.
    """
    x = np.asarray(x, dtype=np.float64)
    n, d = x.shape
    k = max(1, min(num_components, distinct_rows(x)))
    means = [x[rng.integers(n)]]
    for _ in range(1, k):
        gap = np.min(np.sum((x[:, None] - np.array(means)[None]) ** 2, axis=-1), axis=1)
        means.append(x[rng.choice(n, p=gap / gap.sum())] if gap.sum() > 0 else x[0])
    eye = np.eye(d) * regularization
    spread = np.cov(x.T).reshape(d, d) if n > 1 else np.zeros((d, d))
    gmm = GaussianMixture(
        np.full(k, 1.0 / k), np.array(means), np.repeat((spread + eye)[None], k, axis=0)
    )
    for _ in range(iterations):
        log_p = gmm.log_densities(x)
        log_p -= log_p.max(axis=1, keepdims=True)
        resp = np.exp(log_p)
        resp /= resp.sum(axis=1, keepdims=True)
        mass = resp.sum(axis=0) + 1e-12
        means = (resp.T @ x) / mass[:, None]
        diff = x[:, None, :] - means[None]
        cov = np.einsum("nk,nki,nkj->kij", resp, diff, diff) / mass[:, None, None] + eye
        gmm = GaussianMixture(mass / mass.sum(), means, cov)
    return gmm
