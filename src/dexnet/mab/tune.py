"""Choose the prior's strength by running the bandit on validation objects (not test objects).

The CCBP likelihood (:mod:`dexnet.mab.fit`) scores how well a prior predicts the validation
counts, not how fast the bandit it seeds converges: the likelihood prefers thousands of
confident pseudo-counts per arm, which 2,000 pulls never overturn. So for each candidate
cap on the prior's pseudo-counts (:data:`CAPS`, with the bandwidths the likelihood picks at
that cap, and wider multiples of them: :data:`SCALES`) and each update rule (the thesis's
correlated updates among the candidates, or independent arms) the Dex-Net 1.0 bandit runs on
every validation object, and the setting with the best :func:`log_area` wins.

Rewards here are Bernoulli draws of each validation candidate's labelled P_F (Z / N of
its 500 force-closure draws): one force-closure draw under the perturbations *is* a
Bernoulli(P_F) variable, so this is the study's reward process up to the labels' own error,
at a thousandth of the cost. The test study draws real force closure.
"""

from __future__ import annotations

import numpy as np

from dexnet.errors import ConfigError
from dexnet.mab.bandit import CorrelatedBandit, run_bandit
from dexnet.mab.study import normalized_quality, record_iterations

__all__ = ["CAPS", "SCALES", "UPDATES", "log_area", "simulated_curve"]

#: Prior pseudo-counts per arm at most, tried (inf: the thesis's uncapped prior).
CAPS = (3.0, 10.0, 30.0, 100.0, 300.0, float("inf"))
#: Update rules tried: CCBP updates with the fitted kernel, or independent arms.
UPDATES = ("correlated", "independent")
#: Multiples of the likelihood's inverse bandwidths tried (< 1: wider kernels, smoother
#: priors with more support on every arm; thesis 3.5: "a conservative setting of similarity
#: kernel bandwidth is important for convergence").
SCALES = (0.1, 0.3, 1.0)


def log_area(iterations: np.ndarray, curve: np.ndarray) -> float:
    """Mean of ``curve`` over log iterations from the first recorded to the last.

    Every decade of the budget weighs the same: a grasp found after 10 pulls matters as
    much as one after 1,000, as on Fig. 3.5's log axis.

    Parameters
    ----------
    iterations : (R,) int or float
        Recorded iterations, strictly increasing, ≥ 1.
    curve : (R,) float
        The value (e.g. normalized P_F) after each of them.

    Returns
    -------
    float
        ``∫ curve d(log t) / (log t_R − log t_1)``, by the trapezoidal rule.

    Raises
    ------
    ConfigError
        If there are fewer than two iterations or they do not increase.
    """
    x = np.log(np.asarray(iterations, dtype=np.float64))
    y = np.asarray(curve, dtype=np.float64)
    if len(x) < 2 or np.any(np.diff(x) <= 0):
        raise ConfigError(
            "log_area needs at least two increasing iterations ≥ 1, got "
            f"{np.asarray(iterations).reshape(-1)[:6].tolist()}"
        )
    return float(np.trapezoid(y, x) / (x[-1] - x[0]))


def simulated_curve(
    truths, beliefs, kernels, iterations: int, trials: int, recorded: int, q: float, seed: int
) -> tuple[np.ndarray, np.ndarray]:
    """Mean normalized P_F of the Dex-Net 1.0 bandit over objects and trials, simulated.

    Parameters
    ----------
    truths : list of (K,) float
        Each object's candidates' P_F.
    beliefs : list of BetaBelief
        Their priors.
    kernels : list of (K, K) float or None
        Their correlated-update kernels (None: independent arms).
    iterations, trials, recorded, q, seed
        T, trials per object, recorded iterations (log-spaced), the lower bound's q, seed.

    Returns
    -------
    iterations : (R,) int64
        The recorded iterations.
    curve : (1 + R,) float
        Before any pull, then after each recorded iteration.
    """
    record = record_iterations(iterations, recorded)
    curves = []
    for number, (truth, belief, kernel) in enumerate(zip(truths, beliefs, kernels, strict=True)):
        truth = np.asarray(truth, dtype=np.float64)
        for trial in range(trials):
            rewards = np.random.default_rng([seed, number, trial, 1])
            select = np.random.default_rng([seed, number, trial, 2])

            def pull(arm: int, rewards=rewards, truth=truth) -> int:
                return int(rewards.random() < truth[arm])

            bandit = CorrelatedBandit(belief, kernel)
            trace = run_bandit(bandit, pull, iterations, select, "thompson", q, record)
            arms = np.concatenate([[trace.prior_best], trace.best])
            curves.append(normalized_quality(truth, arms))
    return record, np.mean(curves, axis=0)
