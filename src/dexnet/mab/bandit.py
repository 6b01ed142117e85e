"""Correlated Beta-Bernoulli bandits: priors from prior data, CCBP updates, Thompson sampling.

The belief on arm ℓ's success probability θ_ℓ is Beta(α_ℓ, β_ℓ) (thesis 3.4). With a kernel
k between arms (a Continuous Correlated Beta Process [48]), a reward R_j of arm j adds
fractional counts to every arm (eqs. 3.4.4-3.4.5):

    α_ℓ ← α_ℓ + k(ℓ, j) R_j,    β_ℓ ← β_ℓ + k(ℓ, j) (1 − R_j);

with k the identity the arms are independent (plain Beta-Bernoulli). Prior data of labelled
grasps (Z successes in N draws each) enter the same way before the first pull (3.4.2-3.4.3).
The arm reported after iteration t is the one with the highest lower confidence bound: the
(1 − q) quantile of its Beta belief (q = 75 % of the belief above it, 3.5).

All arrays are float64 of length K (arms) unless stated.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import betaincinv

from dexnet.errors import ConfigError, DatasetError, GeometryError

__all__ = [
    "SELECTIONS",
    "BanditTrace",
    "BetaBelief",
    "CorrelatedBandit",
    "lower_confidence_bound",
    "prior_from_data",
    "run_bandit",
]

#: Arm-selection rules by name: "thompson" (sample each belief, take the best) or "uniform".
SELECTIONS = ("thompson", "uniform")


@dataclass
class BetaBelief:
    """Beta(α, β) beliefs on K success probabilities (mutable: the bandit updates them)."""

    alpha: np.ndarray
    beta: np.ndarray

    @classmethod
    def uniform(cls, K: int, alpha0: float = 1.0, beta0: float = 1.0) -> BetaBelief:
        """K independent Beta(α₀, β₀) (thesis 3.5: α₀ = β₀ = 1).

        Parameters
        ----------
        K : int
            Number of arms.
        alpha0, beta0 : float
            Prior pseudo-counts of successes and failures (> 0 for a proper Beta).

        Returns
        -------
        BetaBelief
            ``alpha`` and ``beta`` of shape (K,) float64, filled with α₀ and β₀.
        """
        return cls(np.full(K, float(alpha0)), np.full(K, float(beta0)))

    def __len__(self) -> int:
        return len(self.alpha)

    @property
    def mean(self) -> np.ndarray:
        """(K,) posterior means α / (α + β)."""
        return self.alpha / (self.alpha + self.beta)

    def copy(self) -> BetaBelief:
        """An independent copy (the bandit updates its own)."""
        return BetaBelief(self.alpha.copy(), self.beta.copy())


def prior_from_data(
    kernel: np.ndarray,
    successes: np.ndarray,
    trials: np.ndarray | float,
    alpha0: float = 1.0,
    beta0: float = 1.0,
) -> BetaBelief:
    """Beta priors of K candidates from D labelled prior grasps (thesis eqs. 3.4.2-3.4.3).

    Parameters
    ----------
    kernel : (K, D) float
        k(P_j, P_i) between each candidate and each prior grasp (of the nearest objects).
    successes : (D,) float
        Z_i: force-closure successes observed for prior grasp i.
    trials : (D,) float or float
        N: draws behind each Z_i (thesis: 500).
    alpha0, beta0 : float
        The Beta prior before any data.

    Returns
    -------
    BetaBelief
        (K,) float64 ``alpha = α₀ + kernel @ Z`` and ``beta = β₀ + kernel @ (N − Z)``.

    Raises
    ------
    GeometryError
        If ``kernel`` is not (K, D) with D the length of ``successes``.
    DatasetError
        If some prior grasp has Z < 0 or Z > N.
    """
    kernel = np.asarray(kernel, dtype=np.float64)
    successes = np.asarray(successes, dtype=np.float64)
    failures = np.broadcast_to(np.asarray(trials, dtype=np.float64), successes.shape) - successes
    if kernel.ndim != 2 or kernel.shape[1] != len(successes):
        raise GeometryError(
            f"kernel must be (K, D) with D = {len(successes)} prior grasps, got {kernel.shape}"
        )
    if (failures < 0).any() or (successes < 0).any():
        bad = int(np.flatnonzero((failures < 0) | (successes < 0))[0])
        raise DatasetError(
            f"prior data needs 0 ≤ Z ≤ N for every grasp; grasp {bad} has "
            f"Z = {successes[bad]:g}, N = {successes[bad] + failures[bad]:g}"
        )
    return BetaBelief(alpha0 + kernel @ successes, beta0 + kernel @ failures)


def lower_confidence_bound(belief: BetaBelief, q: float = 0.75) -> np.ndarray:
    """The θ below which 1 − q of each Beta belief lies (q of it lies above).

    Parameters
    ----------
    belief : BetaBelief
        K Beta beliefs.
    q : float
        Confidence in (0, 1): the fraction of each belief above the bound (thesis 3.5: 0.75).

    Returns
    -------
    (K,) float64
        Lower bounds on the success probabilities, in [0, 1].

    Raises
    ------
    ConfigError
        If ``q`` is not in (0, 1).
    """
    if not 0.0 < q < 1.0:
        raise ConfigError(f"confidence q must be in (0, 1), got {q}")
    return betaincinv(belief.alpha, belief.beta, 1.0 - q)


class CorrelatedBandit:
    """A K-armed Beta-Bernoulli bandit whose rewards update correlated arms (CCBP).

    Parameters
    ----------
    belief : BetaBelief
        The prior (copied; uniform Beta(1, 1) or :func:`prior_from_data`).
    kernel : (K, K) float, optional
        k between the arms, 1 on the diagonal; None: independent arms.

    Raises
    ------
    GeometryError
        If ``kernel`` is not (K, K) or its diagonal is not 1.
    """

    def __init__(self, belief: BetaBelief, kernel: np.ndarray | None = None):
        self.belief = belief.copy()
        K = len(belief)
        if kernel is not None:
            kernel = np.asarray(kernel, dtype=np.float64)
            if kernel.shape != (K, K):
                raise GeometryError(f"kernel must be ({K}, {K}) for {K} arms, got {kernel.shape}")
            if not np.allclose(np.diag(kernel), 1.0):
                diagonal = np.diag(kernel)
                raise GeometryError(
                    "an arm's kernel with itself must be 1 (its own reward counts); the "
                    f"diagonal lies in [{diagonal.min():g}, {diagonal.max():g}]"
                )
            # columns are what a pull of arm j adds to every arm: contiguous rows of k.T
            kernel = np.ascontiguousarray(kernel.T)
        self._columns = kernel

    def __len__(self) -> int:
        return len(self.belief)

    def select(self, rule: str, rng: np.random.Generator) -> int:
        """The arm to pull next: Thompson sampling, or uniform allocation.

        Parameters
        ----------
        rule : str
            One of :data:`SELECTIONS`: ``"thompson"`` (the argmax of one draw from every
            belief) or ``"uniform"`` (an arm uniformly at random).
        rng : numpy.random.Generator
            Source of the draw.

        Returns
        -------
        int
            Arm index in [0, K).

        Raises
        ------
        ConfigError
            If ``rule`` is not one of :data:`SELECTIONS`.
        """
        if rule == "thompson":
            return int(np.argmax(rng.beta(self.belief.alpha, self.belief.beta)))
        if rule == "uniform":
            return int(rng.integers(len(self)))
        raise ConfigError(f"unknown selection rule {rule!r}; expected one of {SELECTIONS}")

    def update(self, arm: int, reward: int) -> None:
        """Add reward ``reward`` ∈ {0, 1} of ``arm`` to every arm, weighted by the kernel.

        Parameters
        ----------
        arm : int
            Index of the pulled arm, in [0, K).
        reward : int
            1 (success: adds ``k(ℓ, arm)`` to every α_ℓ) or 0 (failure: to every β_ℓ);
            any truthy value counts as a success.
        """
        if self._columns is None:
            if reward:
                self.belief.alpha[arm] += 1.0
            else:
                self.belief.beta[arm] += 1.0
            return
        target = self.belief.alpha if reward else self.belief.beta
        target += self._columns[arm]

    def best(self, q: float = 0.75) -> int:
        """The arm with the highest lower confidence bound (ties: the lowest index)."""
        return int(np.argmax(lower_confidence_bound(self.belief, q)))


@dataclass(frozen=True)
class BanditTrace:
    """What a bandit did over T iterations.

    Attributes
    ----------
    pulled : (T,) int64
        The arm pulled on each iteration.
    rewards : (T,) uint8
        Its reward.
    best : (R,) int64
        The arm with the highest lower confidence bound after the update of each recorded
        iteration.
    recorded : (R,) int64
        Those iterations (1-based: after ``recorded[i]`` pulls).
    prior_best : int
        The best arm before the first pull (from the prior alone).
    """

    pulled: np.ndarray
    rewards: np.ndarray
    best: np.ndarray
    recorded: np.ndarray
    prior_best: int


def run_bandit(
    bandit: CorrelatedBandit,
    pull,
    iterations: int,
    rng: np.random.Generator,
    rule: str = "thompson",
    q: float = 0.75,
    record=None,
) -> BanditTrace:
    """Pull ``iterations`` times (thesis 3.4, the Dex-Net 1.0 algorithm's loop).

    Parameters
    ----------
    bandit : CorrelatedBandit
        Updated in place.
    pull : callable
        ``pull(arm) -> 0 or 1``: one reward draw (e.g. :meth:`ForceClosureArms.pull`).
    iterations : int
        T.
    rng : numpy.random.Generator
        Drives the selection (the rewards have their own generator).
    rule : str
        One of :data:`SELECTIONS`.
    q : float
        Lower-confidence level for the reported best arm.
    record : sequence of int, optional
        Iterations (1 to ``iterations``) after which to find the best arm (its lower bounds
        cost more than the rest of an iteration); default every one.

    Returns
    -------
    BanditTrace

    Raises
    ------
    ConfigError
        If ``iterations`` is negative or a recorded iteration lies outside [1, iterations].
    """
    if iterations < 0:
        raise ConfigError(f"iterations must be non-negative, got {iterations}")
    if record is None:
        recorded = np.arange(1, iterations + 1)
    else:
        recorded = np.unique(np.asarray(record, dtype=np.int64))
        if len(recorded) and (recorded[0] < 1 or recorded[-1] > iterations):
            raise ConfigError(
                f"recorded iterations must lie in [1, {iterations}], got "
                f"{recorded[0]} to {recorded[-1]}"
            )
    marks = np.zeros(iterations + 1, dtype=bool)
    marks[recorded] = True
    pulled = np.zeros(iterations, dtype=np.int64)
    rewards = np.zeros(iterations, dtype=np.uint8)
    best = []
    prior_best = bandit.best(q)
    for t in range(iterations):
        arm = bandit.select(rule, rng)
        reward = int(pull(arm))
        bandit.update(arm, reward)
        pulled[t], rewards[t] = arm, reward
        if marks[t + 1]:
            best.append(bandit.best(q))
    return BanditTrace(pulled, rewards, np.array(best, dtype=np.int64), recorded, prior_best)
