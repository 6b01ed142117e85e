"""Kernel bandwidths by the CCBP log-likelihood on validation objects (thesis 3.5).

For each validation object the prior of its candidates from its M nearest database objects
(eqs. 3.4.2-3.4.3) is scored by the Beta-binomial likelihood of the candidates' observed
force-closure counts Z of N draws: log p(Z | α, β) = Σ_j log BetaBinomial(Z_j; N, α_j, β_j).
The inverse bandwidths are chosen on a grid relative to the data's own scales (each term's
median squared distance between candidate-neighbor pairs), as the thesis's grid search; the
grasp center and axis keep the thesis's 0 (3.5: C_g = diag(0, 0, ·, ·)).

The squared distances of each block are computed once per (object, neighbor) pair, so a grid
point costs one exponential per pair.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy.spatial.distance import cdist
from scipy.special import betaln, gammaln

from dexnet.mab.kernel import KernelBandwidths, _gradient_mask

__all__ = ["BandwidthFit", "beta_binomial_loglik", "select_bandwidths"]

#: Multiples of each term's median squared distance tried (0: the term is off).
GRID = (0.0, 0.25, 1.0, 4.0, 16.0, 64.0)
#: Gaussian-mask widths of the depthmap-gradient term tried (fraction of the half side).
SIGMAS = (0.33, 1.0)


def beta_binomial_loglik(successes, trials, alpha, beta) -> np.ndarray:
    """(K,) log BetaBinomial(Z; N, α, β)."""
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


def select_bandwidths(
    validation, database, index, psis, neighbors: int = 10, alpha0: float = 1.0, beta0: float = 1.0
) -> BandwidthFit:
    """Grid search of the inverse bandwidths (module docstring).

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
    """
    blocks = []  # per object: (Z, N, [(D_arm, {σ: D_grad}, d_shape², Z_i, N_i)])
    for candidates, near in _pairs(validation, database, index, psis, neighbors):
        arms_a = candidates.features.params[:, 6:8]
        grads_a = candidates.features.gradients.reshape(len(candidates), -1)
        entries = []
        for prior, shape2 in near:
            arm2 = cdist(arms_a, prior.features.params[:, 6:8], "sqeuclidean")
            grads_b = prior.features.gradients.reshape(len(prior), -1)
            by_sigma = {}
            for sigma in SIGMAS:
                size = candidates.features.depthmaps.shape[-1]
                w = np.sqrt(np.tile(_gradient_mask(size, 1.0, sigma).reshape(-1), 4))
                by_sigma[sigma] = cdist(grads_a * w, grads_b * w, "sqeuclidean")
            entries.append(
                (arm2, by_sigma, shape2, prior.successes.astype(np.float64), float(prior.draws))
            )
        blocks.append((candidates.successes.astype(np.float64), float(candidates.draws), entries))
    if not blocks:
        raise ValueError("bandwidth selection needs at least one validation object")

    def median(values):
        values = np.concatenate([np.ravel(v) for v in values])
        positive = values[values > 0]
        return float(np.median(positive)) if len(positive) else 1.0

    scales = {
        "moment_arm": median([e[0] for b in blocks for e in b[2]]),
        "shape": median([[e[2]] for b in blocks for e in b[2]]),
    }
    for sigma in SIGMAS:
        scales[f"gradient@{sigma}"] = median([e[1][sigma] for b in blocks for e in b[2]])
    table = []
    count = sum(len(b[0]) for b in blocks)
    for arm_m, grad_m, sigma, shape_m in itertools.product(GRID, GRID, SIGMAS, GRID):
        c_arm = arm_m / scales["moment_arm"]
        c_grad = grad_m / scales[f"gradient@{sigma}"]
        c_shape = shape_m / scales["shape"]
        total = 0.0
        for z, n, entries in blocks:
            alpha, beta = np.full(len(z), alpha0), np.full(len(z), beta0)
            for arm2, by_sigma, shape2, z_i, n_i in entries:
                kernel = np.exp(-0.5 * (c_arm * arm2 + c_grad * by_sigma[sigma] + c_shape * shape2))
                alpha += kernel @ z_i
                beta += kernel @ (n_i - z_i)
            total += float(beta_binomial_loglik(z, n, alpha, beta).sum())
        bw = KernelBandwidths(
            moment_arm=c_arm, gradient_peak=c_grad, gradient_sigma=sigma, shape=c_shape
        )
        table.append((bw, total / count))
    best = max(table, key=lambda row: row[1])[0]
    return BandwidthFit(best, table, scales)
