"""Kernel bandwidths by the CCBP log-likelihood on validation objects (thesis 3.5).

For each validation object the prior of its candidates from its M nearest database objects
(eqs. 3.4.2-3.4.3) is scored by the Beta-binomial likelihood of the candidates' observed
force-closure counts Z of N draws: log p(Z | α, β) = Σ_j log BetaBinomial(Z_j; N, α_j, β_j).
The inverse bandwidths are multiples (:data:`GRID`) of each term's data scale (its median
squared distance between candidate-neighbor pairs); the grasp center and axis keep the
thesis's 0 (3.5: C_g = diag(0, 0, ·, ·)). The search is by coordinates (each term over its
grid with the others fixed, repeated until no term moves) from the constant kernel, not the
full product: five terms of six values would cost 15,552 evaluations.

A prior of thousands of pseudo-counts per arm (10 neighbors × 250 grasps × N draws) is never
overturned by 2,000 pulls. ``prior_cap`` bounds each arm's prior pseudo-counts (α + β − α₀ −
β₀) by scaling them down, keeping the prior mean: the likelihood then rewards bandwidths whose
prior means are right rather than confident. The cap itself is chosen by running the bandit
on the validation objects (:mod:`dexnet.mab.tune`).

The squared distances of each block are computed once per (object, neighbor) pair, so a grid
point costs one exponential per pair.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.distance import cdist
from scipy.special import betaln, gammaln

from dexnet.errors import ConfigError
from dexnet.mab.kernel import KernelBandwidths, _gradient_mask

__all__ = [
    "BandwidthFit",
    "beta_binomial_loglik",
    "cap_counts",
    "distance_blocks",
    "select_bandwidths",
]

#: Multiples of each term's median squared distance tried (0: the term is off).
GRID = (0.0, 0.25, 1.0, 4.0, 16.0, 64.0)
#: Gaussian-mask widths of the depthmap-gradient term tried (fraction of the half side).
SIGMAS = (0.33, 1.0)
#: The kernel's terms searched (KernelBandwidths fields; "gradient" also tries SIGMAS).
TERMS = ("moment_arm", "gradient", "shape", "tilt")
#: Sweeps of the coordinate search at most.
MAX_SWEEPS = 4


def beta_binomial_loglik(successes, trials, alpha, beta) -> np.ndarray:
    """Log Beta-binomial probability of each arm's observed successes.

    Parameters
    ----------
    successes : (K,) float
        Z: successes observed per arm (need not be integer: the formula uses gamma functions).
    trials : (K,) float or float
        N: draws behind each Z.
    alpha, beta : (K,) float or float
        Parameters (> 0) of each arm's Beta prior.

    Returns
    -------
    (K,) float64
        ``log BetaBinomial(Z; N, α, β)``, natural log.
    """
    z = np.asarray(successes, dtype=np.float64)
    n = np.broadcast_to(np.asarray(trials, dtype=np.float64), z.shape)
    choose = gammaln(n + 1) - gammaln(z + 1) - gammaln(n - z + 1)
    return choose + betaln(z + alpha, n - z + beta) - betaln(alpha, beta)


@dataclass(frozen=True)
class BandwidthFit:
    """The chosen bandwidths and every grid point's validation log-likelihood."""

    best: KernelBandwidths
    table: list  # (KernelBandwidths, mean log-likelihood per candidate)
    scales: dict  # term → median squared distance


def _pairs(validation, database, index, psis, neighbors):
    """Per validation object: its candidates and its neighbors' (labelled grasps, d_shape²)."""
    for candidates, psi in zip(validation, psis, strict=True):
        found = index.nearest(psi, neighbors, exclude=(candidates.key,))
        near = []
        for key, distance in found:
            near.append((database.load(key), distance**2))
        yield candidates, near


def cap_counts(alpha, beta, alpha0: float, beta0: float, cap: float):
    """Scale each arm's prior pseudo-counts (α − α₀ + β − β₀) down to at most ``cap``.

    The pseudo-counts above the base prior are multiplied by ``min(1, cap / total)``, so the
    prior mean of the added counts is kept.

    Parameters
    ----------
    alpha, beta : (K,) float
        Beta parameters of each arm's prior.
    alpha0, beta0 : float
        The base prior the pseudo-counts were added to.
    cap : float
        Largest total pseudo-count per arm (> 0; inf leaves the prior unchanged).

    Returns
    -------
    alpha, beta : (K,) float64
        The capped Beta parameters.

    Raises
    ------
    ConfigError
        If ``cap`` is not positive.
    """
    alpha, beta = np.asarray(alpha, dtype=np.float64), np.asarray(beta, dtype=np.float64)
    if not cap > 0:
        raise ConfigError(f"the prior cap must be positive, got {cap}")
    a, b = alpha - alpha0, beta - beta0
    total = a + b
    scale = np.minimum(1.0, cap / np.maximum(total, 1e-300))
    return alpha0 + a * scale, beta0 + b * scale


def distance_blocks(validation, database, index, psis, neighbors: int, tilt_window: int = 5):
    """Squared feature distances of every validation object to its neighbors, for the search.

    Parameters
    ----------
    validation : list of LabelledGrasps
        Validation objects' candidates with their counts.
    database : PriorDatabase
        Where the neighbors' labelled grasps are read.
    index : ShapeIndex
        Embeddings of the database objects.
    psis : (V, d) float
        The validation objects' embeddings in ``index``'s space.
    neighbors : int
        M: database objects per validation object (the object itself is excluded).
    tilt_window : int
        Central window of the tilt term, pixels.

    Returns
    -------
    list of tuple
        Per validation object ``(Z, N, entries)``: Z (K,) float64 successes, N float draws,
        and per neighbor ``({term: D²}, Z_i, N_i)`` with D² (K, K_i) float64 squared
        distances per term (``"moment_arm"`` in m², ``"shape"``, ``"tilt"`` and
        ``"gradient@σ"`` for each σ of :data:`SIGMAS`).
    """
    blocks = []
    for candidates, near in _pairs(validation, database, index, psis, neighbors):
        arms_a = candidates.features.params[:, 6:8]
        grads_a = candidates.features.gradients.reshape(len(candidates), -1)
        tilts_a = candidates.features.tilts(tilt_window)
        size = candidates.features.depthmaps.shape[-1]
        entries = []
        for prior, shape2 in near:
            f = prior.features
            grads_b = f.gradients.reshape(len(prior), -1)
            d2 = {
                "moment_arm": cdist(arms_a, f.params[:, 6:8], "sqeuclidean"),
                "shape": np.full((len(candidates), len(prior)), shape2),
                "tilt": cdist(tilts_a, f.tilts(tilt_window), "sqeuclidean"),
            }
            for sigma in SIGMAS:
                w = np.sqrt(np.tile(_gradient_mask(size, 1.0, sigma).reshape(-1), 4))
                d2[f"gradient@{sigma}"] = cdist(grads_a * w, grads_b * w, "sqeuclidean")
            entries.append((d2, prior.successes.astype(np.float64), float(prior.draws)))
        blocks.append((candidates.successes.astype(np.float64), float(candidates.draws), entries))
    return blocks


def select_bandwidths(
    validation,
    database,
    index,
    psis,
    neighbors: int = 10,
    alpha0: float = 1.0,
    beta0: float = 1.0,
    prior_cap: float = np.inf,
    tilt_window: int = 5,
    blocks: list | None = None,
) -> BandwidthFit:
    """Coordinate search of the inverse bandwidths (module docstring).

    Parameters
    ----------
    validation : list of LabelledGrasps
        Validation objects' candidates with their counts.
    database : PriorDatabase
    index : ShapeIndex
    psis : (V, d) float
        The validation objects' embeddings.
    neighbors : int
        M.
    alpha0, beta0 : float
    prior_cap : float
        Pseudo-counts per arm at most (:func:`cap_counts`; inf: the thesis's uncapped prior).
    tilt_window : int
        Central window of the tilt term, pixels.
    blocks : list, optional
        :func:`distance_blocks` of these arguments, computed once for several caps.

    Returns
    -------
    BandwidthFit

    Raises
    ------
    ConfigError
        If there is no validation object.
    """
    if blocks is None:
        blocks = distance_blocks(validation, database, index, psis, neighbors, tilt_window)
    if not blocks:
        raise ConfigError("bandwidth selection needs at least one validation object")

    def median(name):
        values = np.concatenate([np.ravel(e[0][name]) for b in blocks for e in b[2]])
        positive = values[values > 0]
        return float(np.median(positive)) if len(positive) else 1.0

    names = ["moment_arm", "shape", "tilt"] + [f"gradient@{s}" for s in SIGMAS]
    scales = {name: median(name) for name in names}
    count = sum(len(b[0]) for b in blocks)
    cache: dict = {}

    def bandwidths(point) -> KernelBandwidths:
        arm, grad, sigma, shape, tilt = point
        return KernelBandwidths(
            moment_arm=arm / scales["moment_arm"],
            gradient_peak=grad / scales[f"gradient@{sigma}"],
            gradient_sigma=sigma,
            shape=shape / scales["shape"],
            tilt=tilt / scales["tilt"],
            tilt_window=tilt_window,
        )

    def score(point) -> float:
        if point in cache:
            return cache[point]
        arm, grad, sigma, shape, tilt = point
        total = 0.0
        for z, n, entries in blocks:
            alpha, beta = np.full(len(z), alpha0), np.full(len(z), beta0)
            for d2, z_i, n_i in entries:
                exponent = arm / scales["moment_arm"] * d2["moment_arm"]
                if grad:
                    exponent = (
                        exponent + grad / scales[f"gradient@{sigma}"] * d2[f"gradient@{sigma}"]
                    )
                if shape:
                    exponent = exponent + shape / scales["shape"] * d2["shape"]
                if tilt:
                    exponent = exponent + tilt / scales["tilt"] * d2["tilt"]
                kernel = np.exp(-0.5 * exponent)
                alpha += kernel @ z_i
                beta += kernel @ (n_i - z_i)
            if np.isfinite(prior_cap):
                alpha, beta = cap_counts(alpha, beta, alpha0, beta0, prior_cap)
            total += float(beta_binomial_loglik(z, n, alpha, beta).sum())
        cache[point] = total / count
        return cache[point]

    # (moment_arm, gradient, sigma, shape, tilt) multiples; start: the constant kernel
    point = (0.0, 0.0, SIGMAS[0], 0.0, 0.0)
    for _ in range(MAX_SWEEPS):
        start = point
        for term in TERMS:
            if term == "gradient":
                options = [(g, s) for g in GRID for s in SIGMAS]
                trials = [(point[0], g, s, point[3], point[4]) for g, s in options]
            else:
                slot = {"moment_arm": 0, "shape": 3, "tilt": 4}[term]
                trials = [point[:slot] + (v,) + point[slot + 1 :] for v in GRID]
            point = max(trials, key=score)  # ties: the first (smaller) value
        if point == start:
            break
    table = [(bandwidths(p), ll) for p, ll in cache.items()]
    return BandwidthFit(bandwidths(point), table, scales)
