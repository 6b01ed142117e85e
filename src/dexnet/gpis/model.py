"""A 2D Gaussian process implicit surface: a distribution over signed distance functions.

GP regression (thesis A.0.1, eqs. A.0.1-A.0.2) on noisy signed-distance observations y_i at
points x_i ∈ ℝ² (meters; > 0 outside the object, < 0 inside), with a constant prior mean m
and the squared-exponential kernel k(x, x') = C exp(−‖x − x'‖² / 2ℓ²). C and ℓ are set by
maximum marginal likelihood (scikit-learn's ``GaussianProcessRegressor``, L-BFGS with
restarts); per-point measurement variances enter as its ``alpha`` (the diagonal added to K).

The posterior mean and variance come from scikit-learn; the mean's gradient (surface
normals, [35]) is ∇μ(x*) = Σ_i a_i ∇k(x*, x_i) = −Σ_i a_i k(x*, x_i)(x* − x_i)/ℓ², with
a = (K + Σ)⁻¹ (y − m) the fitted dual coefficients. Samples of the SDF on a grid draw from
the joint posterior (its covariance's Cholesky factor, once per grid).

Frames: whatever 2D frame the points are given in (for :meth:`GPIS.from_depth`, the table
plane seen from the camera: x along image columns, y along rows, meters).
"""

from __future__ import annotations

import numpy as np
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel

from dexnet.errors import ConfigError, GeometryError

__all__ = ["GPIS"]


class GPIS:
    """Gaussian process implicit surface from signed-distance observations.

    Parameters
    ----------
    points : (n, 2) float
        Observation locations, m.
    sdf : (n,) float
        Observed signed distances, m (> 0 outside).
    noise : float or (n,) float
        Measurement variance of each observation, m² (≥ 0; a 1e-14 floor keeps K invertible).
    mean : float, optional
        The constant prior mean m, m; default −max |sdf| / 4 (negative: unobserved space
        leans to "object", as A.0.2's missing measurements).
    scale, bandwidth : float, optional
        Fixed C (m²) and ℓ (m); default: by maximum likelihood, started at the data's
        variance and at 1/10 of the points' extent.
    restarts : int
        Extra random starts of the likelihood optimizer (seeded by ``seed``).
    fit_points : int
        With more observations, C and ℓ are fitted on a seeded random subset of this many
        (the likelihood's cost grows as n³), then the GP is conditioned on all of them.

    Raises
    ------
    GeometryError
        If ``points`` is not (n, 2) with n ≥ 1, ``sdf`` not (n,), or a value is not finite.
    ConfigError
        If a measurement variance is negative or not finite.
    """

    def __init__(
        self,
        points,
        sdf,
        noise=1e-8,
        mean: float | None = None,
        scale: float | None = None,
        bandwidth: float | None = None,
        restarts: int = 1,
        seed: int = 0,
        fit_points: int = 400,
    ):
        X = np.asarray(points, dtype=np.float64)
        y = np.asarray(sdf, dtype=np.float64)
        if X.ndim != 2 or X.shape[1] != 2 or len(X) != len(y) or len(X) == 0:
            raise GeometryError(f"points must be (n, 2) and sdf (n,), got {X.shape} and {y.shape}")
        if not (np.isfinite(X).all() and np.isfinite(y).all()):
            bad = int(((~np.isfinite(X)).any(axis=1) | ~np.isfinite(y)).sum())
            raise GeometryError(
                f"points and sdf must be finite (drop missing measurements first); {bad} of "
                f"{len(X)} observations are not"
            )
        noise = np.broadcast_to(np.asarray(noise, dtype=np.float64), y.shape).copy()
        if (noise < 0).any() or not np.isfinite(noise).all():
            bad = np.flatnonzero((noise < 0) | ~np.isfinite(noise))
            raise ConfigError(
                f"measurement variances must be finite and ≥ 0 (m²); {len(bad)} of "
                f"{len(noise)} are not (e.g. {noise[bad[0]]:g})"
            )
        self.points, self.sdf, self.noise = X, y, np.maximum(noise, 1e-14)
        self.prior_mean = float(-np.abs(y).max() / 4 if mean is None else mean)
        extent = float(np.ptp(X, axis=0).max()) or 1.0
        c0 = float(scale if scale is not None else max(np.var(y - self.prior_mean), 1e-8))
        l0 = float(bandwidth if bandwidth is not None else extent / 10)
        fixed = scale is not None and bandwidth is not None
        kernel = ConstantKernel(c0, "fixed" if scale is not None else (1e-10, 1e2)) * RBF(
            l0, "fixed" if bandwidth is not None else (extent / 500, extent * 2)
        )
        if not fixed and len(X) > fit_points:  # hyperparameters on a subset, then all points
            rows = np.sort(np.random.default_rng(seed).choice(len(X), fit_points, replace=False))
            subset = GaussianProcessRegressor(
                kernel,
                alpha=self.noise[rows],
                n_restarts_optimizer=restarts,
                random_state=seed,
            ).fit(X[rows], y[rows] - self.prior_mean)
            kernel = subset.kernel_.clone_with_theta(subset.kernel_.theta)
            kernel.k1.constant_value_bounds = "fixed"
            kernel.k2.length_scale_bounds = "fixed"
            fixed = True
        self._gp = GaussianProcessRegressor(
            kernel,
            alpha=self.noise,
            optimizer=None if fixed else "fmin_l_bfgs_b",
            n_restarts_optimizer=0 if fixed else restarts,
            normalize_y=False,
            random_state=seed,
        )
        self._gp.fit(X, y - self.prior_mean)
        self.scale = float(self._gp.kernel_.k1.constant_value)
        self.bandwidth = float(self._gp.kernel_.k2.length_scale)
        self._sampler = None  # (grid bytes, mean, Cholesky factor) of the last sampled grid

    @property
    def log_marginal_likelihood(self) -> float:
        """The log marginal likelihood log p(y | C, ℓ) at the fitted hyperparameters."""
        return float(self._gp.log_marginal_likelihood_value_)

    def _queries(self, x) -> np.ndarray:
        q = np.asarray(x, dtype=np.float64)
        if q.ndim != 2 or q.shape[1] != 2:
            raise GeometryError(f"query points must be (m, 2), got {q.shape}")
        return q

    def mean(self, x) -> np.ndarray:
        """(m,) posterior mean SDF at (m, 2) points, m."""
        return self._gp.predict(self._queries(x)) + self.prior_mean

    def variance(self, x) -> np.ndarray:
        """(m,) posterior variance at (m, 2) points, m² (→ C far from the data)."""
        _, std = self._gp.predict(self._queries(x), return_std=True)
        return std**2

    def gradient(self, x) -> np.ndarray:
        """(m, 2) gradient of the posterior mean at (m, 2) points (outward normals' direction)."""
        q = self._queries(x)
        diff = q[:, None, :] - self.points[None, :, :]  # (m, n, 2)
        k = self.scale * np.exp(-0.5 * np.sum(diff**2, axis=2) / self.bandwidth**2)
        a = np.asarray(self._gp.alpha_).reshape(-1)
        return -np.einsum("mn,mnd,n->md", k, diff, a) / self.bandwidth**2

    def sample(self, grid, count: int, rng: np.random.Generator) -> np.ndarray:
        """SDF samples from the joint posterior at grid points.

        One Cholesky factor of the (m, m) posterior covariance (with a jitter from 1e-10 C,
        kept for the next call on the same grid), then ``count`` standard-normal draws from
        ``rng``: same generator state, same bytes.

        Parameters
        ----------
        grid : (m, 2) float
            Query points, meters, in the frame of the observations (e.g.
            :meth:`SdfGrid.points`).
        count : int
            Number of samples S.
        rng : numpy.random.Generator
            Source of the standard-normal draws.

        Returns
        -------
        (count, m) float64
            Sampled signed distances, meters (> 0 outside).

        Raises
        ------
        GeometryError
            If ``grid`` is not (m, 2).
        """
        q = self._queries(grid)
        key = q.tobytes()
        if self._sampler is None or self._sampler[0] != key:
            mu, cov = self._gp.predict(q, return_cov=True)
            jitter = 1e-10 * self.scale
            for _ in range(6):
                try:
                    factor = np.linalg.cholesky(cov + jitter * np.eye(len(q)))
                    break
                except np.linalg.LinAlgError:
                    jitter *= 100.0
            else:  # pragma: no cover - a covariance this bad is a bug upstream
                raise np.linalg.LinAlgError("posterior covariance is not positive definite")
            self._sampler = (key, mu + self.prior_mean, factor)
        _, mu, factor = self._sampler
        z = rng.standard_normal((count, len(q)))
        return mu[None, :] + z @ factor.T
