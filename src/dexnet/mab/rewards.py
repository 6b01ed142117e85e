"""Bandit arms: candidate grasps whose reward is force closure under one perturbation draw.

The reward of pulling arm j (thesis 3.1.1, 3.5) is F(x̂, û_j) ∈ {0, 1}: force closure of grasp
j after one draw of the object pose, gripper pose and friction perturbations of
:func:`dexnet.quality.robust` (the same machinery as the training labels, with the
uncertainty of :func:`uncertainty_config`; force closure by
:func:`dexnet.quality.two_contact.antipodal_force_closure`, the hull metric's values at a
fraction of its cost). Draws are i.i.d., so we close them in batches (every arm
whose stream ran out, :meth:`ForceClosureArms.pull`) and hand them out one at a time: the
sequence a bandit sees is as i.i.d. as drawing singly, and a pull costs a list lookup.

The true P_F of each arm, the bandit's yardstick, is estimated once from ``truth_samples``
independent draws (thesis 3.2.2: N = 500) and never shown to the bandit.
"""

from __future__ import annotations

import numpy as np

from dexnet.config import RobustQualityConfig
from dexnet.errors import ConfigError
from dexnet.quality import robust
from dexnet.quality.two_contact import antipodal_force_closure

__all__ = ["ForceClosureArms", "uncertainty_config"]


def uncertainty_config(
    sigma_translation: float = 0.005,
    sigma_rotation: float = 0.1,
    sigma_friction: float = 0.1,
    friction_coef: float = 0.5,
    num_samples: int = 1,
) -> RobustQualityConfig:
    """The isotropic uncertainty of the Dex-Net 1.0 experiments (thesis 3.5).

    Object and gripper translation σ_t (m), object and gripper rotation σ_r (rad), friction σ_γ
    about the nominal γ = 0.5 (3.1); the center of mass is not perturbed (chapter 3 does not).

    Parameters
    ----------
    sigma_translation : float
        σ_t of the object and gripper translations, meters [3.5: 0.005].
    sigma_rotation : float
        σ_r of the object and gripper rotations, radians [3.5: 0.1].
    sigma_friction : float
        σ_γ of the friction coefficient (dimensionless) [3.5: 0.1].
    friction_coef : float
        Nominal Coulomb friction coefficient γ (dimensionless) [3.1: 0.5].
    num_samples : int
        Perturbation draws per grasp.

    Returns
    -------
    RobustQualityConfig
        Force-closure metric with these perturbations.
    """
    return RobustQualityConfig(
        metric="force_closure",
        num_samples=num_samples,
        friction_coef=friction_coef,
        friction_sigma=sigma_friction,
        grasp_sigma_translation=sigma_translation,
        grasp_sigma_rotation=sigma_rotation,
        object_sigma_translation=sigma_translation,
        object_sigma_rotation=sigma_rotation,
        com_sigma=0.0,
    )


class ForceClosureArms:
    """K candidate grasps on one object as Bernoulli arms.

    Parameters
    ----------
    obj : GraspableObject
    grasps : sequence of ParallelJawGrasp
        The K candidates, object frame.
    gripper : ParallelJawGripper
    rng : numpy.random.Generator
        Source of every reward draw (the same state gives the same rewards).
    uncertainty : RobustQualityConfig, optional
        Perturbation σs (default :func:`uncertainty_config`); ``num_samples`` is ignored.
    block : int
        Draws closed at once per arm when its stream runs out.

    Raises
    ------
    ConfigError
        If ``block`` is below 1 or there is no grasp.
    """

    def __init__(self, obj, grasps, gripper, rng, uncertainty=None, block: int = 32):
        if block < 1:
            raise ConfigError(f"block must be at least 1, got {block}")
        self.obj, self.grasps, self.gripper = obj, list(grasps), gripper
        if not self.grasps:
            raise ConfigError("a bandit needs at least one candidate grasp")
        self.rng = rng
        self.uncertainty = uncertainty or uncertainty_config()
        self.block = block
        self._streams: list[list[int]] = [[] for _ in self.grasps]
        self.pulls = np.zeros(len(self.grasps), dtype=np.int64)
        self._refills = np.zeros(len(self.grasps), dtype=np.int64)

    def __len__(self) -> int:
        return len(self.grasps)

    def draw(self, arms: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
        """``count`` fresh force-closure draws of each arm.

        Parameters
        ----------
        arms : (A,) int
            Arm (grasp) indices, in [0, K).
        count : int
            Perturbation draws per arm.
        rng : numpy.random.Generator
            Source of the perturbations.

        Returns
        -------
        (A, count) uint8
            1 where the perturbed grasp is in force closure, else 0.
        """
        config = self.uncertainty.model_copy(update={"num_samples": int(count)})
        grasps = [self.grasps[int(a)] for a in arms]
        result = robust(antipodal_force_closure, self.obj, grasps, self.gripper, config, rng)
        return (result.samples > 0).astype(np.uint8)

    def pull(self, arm: int) -> int:
        """One reward of ``arm`` (0 or 1).

        When its stream is empty, every arm with an empty stream is refilled in one batch
        (at the first pull: all of them), each with ``block`` draws doubled for every refill
        it had before (capped at 1024), so a much-pulled arm costs few batches.
        """
        stream = self._streams[arm]
        if not stream:
            empty = np.array([a for a, s in enumerate(self._streams) if not s])
            sizes = np.minimum(self.block * 2 ** np.minimum(self._refills[empty], 10), 1024)
            for size in np.unique(sizes):
                group = empty[sizes == size]
                draws = self.draw(group, int(size), self.rng)
                for a, row in zip(group, draws, strict=True):
                    self._streams[a].extend(row.tolist()[::-1])
            self._refills[empty] += 1
        self.pulls[arm] += 1
        return stream.pop()

    def true_probability(self, truth_samples: int, rng: np.random.Generator) -> np.ndarray:
        """P_F of every arm from ``truth_samples`` draws independent of the pulls.

        Parameters
        ----------
        truth_samples : int
            Draws per arm (thesis 3.2.2: 500).
        rng : numpy.random.Generator
            A generator other than the pulls' (``self.rng``), so the truth is independent.

        Returns
        -------
        (K,) float64
            Fraction of draws in force closure, in [0, 1].
        """
        return self.draw(np.arange(len(self)), truth_samples, rng).mean(axis=1)
