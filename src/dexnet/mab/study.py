"""The Dex-Net 1.0 bandit study (thesis 3.5, Fig. 3.5): convergence of robust grasp planning.

For each test object: K antipodal candidates whose true P_F comes from ``truth_draws``
force-closure draws (:func:`~dexnet.mab.database.label_object`); per trial, every method
pulls arms for T iterations and after selected iterations reports the arm with the highest
75 % lower confidence bound; its true P_F over the best candidate's is the *normalized P_F*.
Methods (:data:`METHODS`):

- ``uniform``: uniform allocation, independent Beta(1, 1) arms [79, 178];
- ``thompson``: Thompson sampling without priors, independent arms [94];
- ``dexnet-<name>``: the Dex-Net 1.0 algorithm with prior database ``<name>``: Beta priors
  from the labelled grasps of the M most similar database objects (eqs. 3.4.2-3.4.3, the
  kernel of :mod:`~dexnet.mab.kernel` with the shape term), correlated updates among the
  candidates (3.4.4-3.4.5), Thompson sampling.

Every method of one trial sees the same reward stream (common random numbers: a pull of
arm j returns the same draws in the same order whichever method pulls it), so differences
between methods are not reward luck. Seeds derive from (seed, object, trial).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydantic import Field

from dexnet.config import DexnetModel
from dexnet.errors import DatasetError
from dexnet.mab.bandit import BetaBelief, CorrelatedBandit, prior_from_data, run_bandit
from dexnet.mab.kernel import KernelBandwidths, grasp_kernel

__all__ = [
    "BanditStudyConfig",
    "ObjectPrior",
    "normalized_quality",
    "object_prior",
    "record_iterations",
]


class BanditStudyConfig(DexnetModel):
    """The study's settings (thesis 3.5 defaults)."""

    candidates: int = Field(250, ge=2, description="K candidate grasps [3.5: 250].")
    truth_draws: int = Field(500, ge=1, description="Draws behind each true P_F [3.2.2: 500].")
    iterations: int = Field(2000, ge=1, description="T [3.5: 2,000].")
    trials: int = Field(25, ge=1, description="Trials per object [3.5: 25].")
    neighbors: int = Field(10, ge=1, description="M nearest prior objects [3.5: 10].")
    alpha0: float = Field(1.0, gt=0, description="α₀ [3.5: 1].")
    beta0: float = Field(1.0, gt=0, description="β₀ [3.5: 1].")
    confidence: float = Field(0.75, gt=0, lt=1, description="q of the lower bound [3.5: 75 %].")
    recorded: int = Field(60, ge=2, description="Iterations recorded, log-spaced from 1 to T.")
    validation_trials: int = Field(
        5, ge=1, description="Simulated trials per validation object choosing the prior's cap."
    )
    baselines: bool = Field(True, description="Also run uniform allocation and Thompson sampling.")
    bandwidth_scale: float = Field(
        1.0, gt=0, description="Sensitivity (Fig. 3.8): the chosen inverse bandwidths × this."
    )
    uncertainty_scale: float = Field(
        1.0,
        gt=0,
        description="Sensitivity (Fig. 3.8): the test objects' σ_t, σ_r, σ_γ × this [½, 2].",
    )
    seed: int = Field(0)


def record_iterations(iterations: int, count: int) -> np.ndarray:
    """Log-spaced iterations from 1 to ``iterations`` (both included).

    Parameters
    ----------
    iterations : int
        T, the last iteration (≥ 1).
    count : int
        Points of the geometric grid before rounding; duplicates after rounding are merged.

    Returns
    -------
    (≤ count,) int64
        Distinct, increasing iterations in [1, T].
    """
    grid = np.unique(np.round(np.geomspace(1, iterations, count)).astype(np.int64))
    return grid[(grid >= 1) & (grid <= iterations)]


@dataclass(frozen=True)
class ObjectPrior:
    """A test object's prior from a database: the Beta beliefs and who they came from."""

    belief: BetaBelief
    neighbors: list  # (key, distance) nearest first


def object_prior(
    candidates,
    psi,
    database,
    index,
    bandwidths: KernelBandwidths,
    neighbors: int,
    alpha0: float = 1.0,
    beta0: float = 1.0,
    prior_cap: float = np.inf,
) -> ObjectPrior:
    """Beta priors of the candidates from the ``neighbors`` nearest database objects.

    Parameters
    ----------
    candidates : LabelledGrasps
        The test object's candidates (their labels are not used).
    psi : (d,) float
        The test object's shape embedding in ``index``'s space.
    database : PriorDatabase
    index : ShapeIndex
        Embeddings of the database's objects.
    bandwidths : KernelBandwidths
    neighbors : int
        M.
    alpha0, beta0 : float
    prior_cap : float
        Pseudo-counts per arm at most (:func:`~dexnet.mab.fit.cap_counts`; inf: uncapped).
    """
    from dexnet.mab.fit import cap_counts

    found = index.nearest(psi, neighbors, exclude=(candidates.key,))
    rows = index.row_of()
    K = len(candidates)
    alpha, beta = np.full(K, float(alpha0)), np.full(K, float(beta0))
    for key, _ in found:
        prior = database.load(key)
        kernel = grasp_kernel(
            candidates.features,
            prior.features,
            bandwidths,
            psi,
            index.vectors[rows[key]],
        )
        belief = prior_from_data(kernel, prior.successes, prior.draws, 0.0, 0.0)
        alpha += belief.alpha
        beta += belief.beta
    if np.isfinite(prior_cap):
        alpha, beta = cap_counts(alpha, beta, alpha0, beta0, prior_cap)
    return ObjectPrior(BetaBelief(alpha, beta), found)


def normalized_quality(true_probability: np.ndarray, arms: np.ndarray) -> np.ndarray:
    """P_F of the reported arms over the best candidate's (thesis Fig. 3.5's y axis).

    Parameters
    ----------
    true_probability : (K,) float
        True P_F of every candidate.
    arms : (R,) int
        Reported arm after each recorded iteration.

    Returns
    -------
    (R,) float64
        ``true_probability[arms] / max(true_probability)``, in [0, 1].

    Raises
    ------
    DatasetError
        If no candidate has a positive P_F.
    """
    best = float(np.max(true_probability))
    if best <= 0:
        raise DatasetError(
            f"no candidate has a positive P_F (largest {best:g} of {len(true_probability)}): "
            "the object cannot be normalized"
        )
    return true_probability[np.asarray(arms)] / best


def run_methods(
    candidates,
    obj,
    gripper,
    uncertainty,
    priors: dict,
    self_kernel: np.ndarray,
    config: BanditStudyConfig,
    trial: int,
) -> dict[str, np.ndarray]:
    """One trial of every method on one object: normalized P_F at the recorded iterations.

    Parameters
    ----------
    candidates : LabelledGrasps
        Candidates with their true P_F (``probability``).
    obj, gripper, uncertainty
        What the rewards are drawn on (:class:`~dexnet.mab.rewards.ForceClosureArms`).
    priors : dict
        ``dexnet-<name>`` → :class:`ObjectPrior`; ``uniform`` and ``thompson`` run when
        ``config.baselines``.
    self_kernel : (K, K) float or None
        The candidates' kernel for the correlated updates (None: independent arms).
    config : BanditStudyConfig
    trial : int

    Returns
    -------
    dict
        method → (1 + R,) normalized P_F: before any pull (the prior's choice), then after each
        of :func:`record_iterations`.
    """
    from dexnet.data.seeding import derive_rng
    from dexnet.mab.rewards import ForceClosureArms

    grasps = candidates.grasps()
    truth = candidates.probability
    record = record_iterations(config.iterations, config.recorded)
    K = len(grasps)
    methods = {}
    if config.baselines:
        uniform = BetaBelief.uniform(K, config.alpha0, config.beta0)
        methods["uniform"] = (uniform, None, "uniform")
        methods["thompson"] = (uniform, None, "thompson")
    for name, prior in priors.items():
        methods[name] = (prior.belief, self_kernel, "thompson")
    draws = ForceClosureArms(
        obj,
        grasps,
        gripper,
        derive_rng(config.seed, "bandit-rewards", candidates.key, trial),
        uncertainty,
    )
    # common random numbers: every method replays one stream per arm, drawn on demand
    streams: list[list[int]] = [[] for _ in range(K)]

    def replay():
        position = np.zeros(K, dtype=np.int64)

        def pull(arm: int) -> int:
            if position[arm] == len(streams[arm]):
                streams[arm].append(int(draws.pull(arm)))
            position[arm] += 1
            return streams[arm][position[arm] - 1]

        return pull

    results = {}
    for name, (belief, kernel, rule) in methods.items():
        bandit = CorrelatedBandit(belief, kernel)
        rng = derive_rng(config.seed, "bandit-select", candidates.key, trial, name)
        trace = run_bandit(
            bandit, replay(), config.iterations, rng, rule, config.confidence, record
        )
        arms = np.concatenate([[trace.prior_best], trace.best])
        results[name] = normalized_quality(truth, arms)
    return results
