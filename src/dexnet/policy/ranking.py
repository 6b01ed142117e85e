"""Sampling policies: uniform random and ranking (sample candidates, score, take the best).

Both draw candidates with the gripper's sampler (:mod:`dexnet.policy.image_samplers`): antipodal
edge pairs for a parallel-jaw gripper [Alg. 1], masked surface points for suction. The
ranking policy is the Dex-Net 2.0 planner ``argmax_{u ∈ C(y)} Q(u, y)`` [4.3]; with a
heuristic quality it is also the IGQ, image force closure and planarity-centroid baselines.
"""

from __future__ import annotations

import time

import numpy as np

from dexnet.errors import ConfigError
from dexnet.grippers import ParallelJawGripper, SuctionGripper
from dexnet.policy.base import Policy, ScoredCandidates
from dexnet.policy.candidates import PARALLEL_JAW, SUCTION
from dexnet.policy.collisions import clear_indices
from dexnet.policy.config import AntipodalSamplerConfig, PolicyConfig, SuctionSamplerConfig
from dexnet.policy.image_samplers import antipodal_candidates, suction_candidates
from dexnet.policy.observation import Observation
from dexnet.policy.scoring import GraspQualityFunction

__all__ = ["RandomPolicy", "RankingPolicy", "SamplingPolicy"]

#: The ranking policy keeps this many collision-free candidates per action it returns.
_KEPT_PER_ACTION = 10


class SamplingPolicy(Policy):
    """A policy that draws candidates for one gripper kind.

    Parameters
    ----------
    kind : {"parallel_jaw", "suction"}
    gripper : ParallelJawGripper or SuctionGripper, optional
        Default: the YuMi jaws (opening 0.05 m) or the Dex-Net 3.0 cup.
    sampler : AntipodalSamplerConfig or SuctionSamplerConfig, optional
        Default: thesis values.
    config : PolicyConfig, optional
    """

    def __init__(self, kind: str, gripper=None, sampler=None, config: PolicyConfig | None = None):
        super().__init__(config)
        if kind not in (PARALLEL_JAW, SUCTION):
            raise ConfigError(f"gripper kind must be 'parallel_jaw' or 'suction', got {kind!r}")
        self.kind = kind
        if kind == PARALLEL_JAW:
            self.gripper = gripper or ParallelJawGripper.yumi()
            self.sampler = sampler or AntipodalSamplerConfig()
            expected = (ParallelJawGripper, AntipodalSamplerConfig)
        else:
            self.gripper = gripper or SuctionGripper()
            self.sampler = sampler or SuctionSamplerConfig()
            expected = (SuctionGripper, SuctionSamplerConfig)
        if not isinstance(self.gripper, expected[0]) or not isinstance(self.sampler, expected[1]):
            raise ConfigError(
                f"a {kind} policy needs a {expected[0].__name__} and a {expected[1].__name__}, "
                f"got {type(self.gripper).__name__} and {type(self.sampler).__name__}"
            )

    @property
    def gripper_names(self) -> dict[str, str]:
        """``{kind: gripper.name}``."""
        return {self.kind: self.gripper.name}

    def sample(
        self,
        observation: Observation,
        rng: np.random.Generator,
        check_collisions: bool = True,
        **options,
    ):
        """Candidates from the gripper's sampler (options go to the sampler function).

        Parallel-jaw candidates whose gripper would hit the point cloud are dropped
        (``sampler.collision_clearance``) unless ``check_collisions`` is False.

        Parameters
        ----------
        observation : Observation
            Prepared depth image ((H, W) float32 meters, camera frame), intrinsics and mask.
        rng : numpy.random.Generator
            Sampling randomness.
        check_collisions : bool
            Parallel jaw only: drop candidates whose open gripper would hit the point cloud.
        **options
            Keyword arguments of
            :func:`~dexnet.policy.image_samplers.antipodal_candidates` (``num_grasps``,
            ``friction_coef``, ``depth_offsets``) or
            :func:`~dexnet.policy.image_samplers.suction_candidates` (``num_grasps``).

        Returns
        -------
        ParallelJawCandidates or SuctionCandidates
            Center pixels (u, v), angles (radians), depths (meters); random order, may be
            empty.
        """
        if self.kind == PARALLEL_JAW:
            gripper = self.gripper if check_collisions else None
            return antipodal_candidates(
                observation, self.gripper.max_width, self.sampler, rng, gripper=gripper,
                **options,
            )  # fmt: skip
        return suction_candidates(observation, self.sampler, rng, **options)


class RandomPolicy(SamplingPolicy):
    """Uniform random choice among the sampled candidates (q is None) [4.4.3 "Random"]."""

    name = "random"

    def evaluate(self, observation, rng, timing) -> list[ScoredCandidates]:
        """Sampled candidates, unscored.

        Parameters
        ----------
        observation, rng, timing
            As for :meth:`Policy.evaluate <dexnet.policy.base.Policy.evaluate>`; adds
            ``"sample"`` (seconds) to ``timing``.

        Returns
        -------
        list of ScoredCandidates
            One entry with ``q`` None (the base class then orders them at random).
        """
        start = time.perf_counter()
        candidates = self.sample(observation, rng)
        timing["sample"] = time.perf_counter() - start
        return [ScoredCandidates(candidates, None)]


class RankingPolicy(SamplingPolicy):
    """Sample candidates, score all with a quality function, return the best.

    Parameters
    ----------
    quality : GraspQualityFunction
        Decides the gripper kind (``quality.gripper``).
    gripper, sampler, config
        As for :class:`SamplingPolicy`.
    """

    name = "ranking"

    def __init__(
        self,
        quality: GraspQualityFunction,
        gripper=None,
        sampler=None,
        config: PolicyConfig | None = None,
    ):
        if not isinstance(quality, GraspQualityFunction):
            raise ConfigError(
                f"quality must implement score(observation, candidates) and name "
                f"its gripper; got {type(quality).__name__}"
            )
        super().__init__(quality.gripper, gripper, sampler, config)
        self.quality = quality

    def evaluate(self, observation, rng, timing) -> list[ScoredCandidates]:
        """Sampled candidates with their q.

        Parallel jaw: the collision check is the constraint of the argmax [4.3], so it runs
        after scoring, best q first, until ``_KEPT_PER_ACTION * top_k`` candidates are clear
        (those are returned); checking all the samples first would cost more than scoring.

        Parameters
        ----------
        observation, rng, timing
            As for :meth:`Policy.evaluate <dexnet.policy.base.Policy.evaluate>`; adds
            ``"sample"``, ``"score"`` and (parallel jaw) ``"collisions"`` (seconds) to
            ``timing``.

        Returns
        -------
        list of ScoredCandidates
            One entry with the quality function's q (N,) float64; parallel jaw: the clear
            candidates, best q first.
        """
        deferred = self.kind == PARALLEL_JAW
        start = time.perf_counter()
        candidates = self.sample(observation, rng, check_collisions=not deferred)
        timing["sample"] = time.perf_counter() - start
        start = time.perf_counter()
        q = self.quality.score(observation, candidates)
        timing["score"] = time.perf_counter() - start
        if deferred:
            start = time.perf_counter()
            order = np.argsort(-q, kind="stable")
            wanted = _KEPT_PER_ACTION * self.config.top_k
            clear = clear_indices(
                observation, candidates.subset(order), self.gripper, self.sampler, wanted
            )
            candidates, q = candidates.subset(order[clear]), q[order[clear]]
            timing["collisions"] = time.perf_counter() - start
        return [ScoredCandidates(candidates, q)]
