"""Dex-Net 1.0: robust grasp planning as a correlated multi-armed bandit (thesis chapter 3).

K antipodal candidates on an object are the arms; a pull draws force closure under pose and
friction uncertainty (:mod:`~dexnet.mab.rewards`); grasps are compared by their parameters and
contact depthmaps (:mod:`~dexnet.mab.features`) through a squared-exponential kernel
(:mod:`~dexnet.mab.kernel`); the Beta beliefs start from labelled grasps of similar objects
and are updated by Continuous Correlated Beta Processes (:mod:`~dexnet.mab.bandit`).
``import dexnet.mab`` never imports torch.
"""

from __future__ import annotations

from dexnet.mab.bandit import (
    SELECTIONS,
    BanditTrace,
    BetaBelief,
    CorrelatedBandit,
    lower_confidence_bound,
    prior_from_data,
    run_bandit,
)
from dexnet.mab.features import GraspFeatures, contact_depthmaps, grasp_features
from dexnet.mab.kernel import KernelBandwidths, grasp_kernel, scaled_features
from dexnet.mab.rewards import ForceClosureArms, uncertainty_config

__all__ = [
    "SELECTIONS",
    "BanditTrace",
    "BetaBelief",
    "CorrelatedBandit",
    "ForceClosureArms",
    "GraspFeatures",
    "KernelBandwidths",
    "contact_depthmaps",
    "grasp_features",
    "grasp_kernel",
    "lower_confidence_bound",
    "prior_from_data",
    "run_bandit",
    "scaled_features",
    "uncertainty_config",
]
