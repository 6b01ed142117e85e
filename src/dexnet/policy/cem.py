"""Cross-entropy method policy [Alg. 2, 7.4.2, 8.3.4].

1. ``n`` initial grasps: antipodal pairs at one friction coefficient μ (no ramp), or
   uniform suction points; scored by Q.
2. ``m`` times: the top ``γ`` fraction of the last scored set are the elites; a GMM with
   ``k`` components is fit to their feature vectors and ``c`` grasps are drawn from it
   and scored.
3. The result is the best grasp of every scored set (Algorithm 2 returns the argmax over
   the scored grasps; keeping all rounds means the answer never gets worse with m).

Feature vectors (standardized per fit, so pixels, angles and meters weigh alike):
parallel jaw ``(u, v, cos 2θ, sin 2θ, depth)`` (the doubled angle makes θ and θ + π, the
same grasp, one point); suction ``(u, v)``, the approach taken from the point-cloud normal
at the drawn pixel (as the initial set). Drawn grasps are kept when their center lies in
the mask and the image margin; parallel-jaw depths are clipped to the sampler's depth
range below the center surface and dropped if deeper than the jaw-tip limit or in collision
with the point cloud (:mod:`dexnet.policy.collisions`).
"""

from __future__ import annotations

import math
import time

import numpy as np
from numpy.typing import NDArray

from dexnet.policy.base import ScoredCandidates
from dexnet.policy.candidates import PARALLEL_JAW, ParallelJawCandidates, opening_pixels
from dexnet.policy.collisions import clear_indices, collision_free
from dexnet.policy.config import CEMConfig, PolicyConfig
from dexnet.policy.gmm import fit_gmm
from dexnet.policy.image_samplers import center_depths, depth_limits, suction_at, suction_region
from dexnet.policy.observation import Observation
from dexnet.policy.ranking import RankingPolicy
from dexnet.policy.scoring import GraspQualityFunction
from dexnet.render.image_grasps import ImageGraspBatch

__all__ = ["CEMPolicy"]

#: Smallest feature standard deviation used in standardization: pixels, angle terms, meters.
_FEATURE_FLOOR = {PARALLEL_JAW: np.array([1.0, 1.0, 0.05, 0.05, 0.001]), "suction": np.ones(2)}


class CEMPolicy(RankingPolicy):
    """Cross-entropy method on a quality function (see the module docstring).

    Parameters
    ----------
    quality : GraspQualityFunction
    cem : CEMConfig, optional
        m, n, c, k, γ, μ [Alg. 2].
    gripper, sampler, config
        As for :class:`~dexnet.policy.ranking.RankingPolicy`.
    """

    name = "cem"

    def __init__(
        self,
        quality: GraspQualityFunction,
        cem: CEMConfig | None = None,
        gripper=None,
        sampler=None,
        config: PolicyConfig | None = None,
    ):
        super().__init__(quality, gripper, sampler, config)
        self.cem = cem or CEMConfig()

    def _initial(self, observation: Observation, rng: np.random.Generator):
        n = self.cem.num_initial
        if self.kind != PARALLEL_JAW:
            pool = self.sample(observation, rng, num_grasps=n)
            if len(pool) > n:
                pool = pool.subset(np.sort(rng.choice(len(pool), n, replace=False)))
            return pool
        # a pair gives several depths in a row: draw a larger set, keep n clear ones at
        # random (checking collisions in that random order until n are found)
        pool = self.sample(
            observation, rng, friction_coef=self.cem.friction_coef, check_collisions=False
        )
        order = rng.permutation(len(pool))
        clear = clear_indices(observation, pool.subset(order), self.gripper, self.sampler, n)
        return pool.subset(np.sort(order[clear]))

    def evaluate(self, observation, rng, timing) -> list[ScoredCandidates]:
        """Every scored set of every round, with their q.

        Parameters
        ----------
        observation, rng, timing
            As for :meth:`Policy.evaluate <dexnet.policy.base.Policy.evaluate>`; adds
            ``"sample"``, ``"fit"`` and ``"score"`` (seconds) to ``timing``.

        Returns
        -------
        list of ScoredCandidates
            One entry: the initial set and every resampled set, concatenated in round order,
            with their q (M,) float64.
        """
        start = time.perf_counter()
        current = self._initial(observation, rng)
        timing["sample"] = time.perf_counter() - start
        start = time.perf_counter()
        q = self.quality.score(observation, current)
        score_time = time.perf_counter() - start
        batches, scores = [current], [q]
        fit_time = 0.0
        for _ in range(self.cem.num_iterations):
            if len(current) == 0:
                break
            start = time.perf_counter()
            elites = np.argsort(-q, kind="stable")[
                : max(1, math.ceil(self.cem.elite_fraction * len(current)))
            ]
            current = self._resample(observation, current.subset(elites), rng)
            fit_time += time.perf_counter() - start
            if len(current) == 0:
                break
            start = time.perf_counter()
            q = self.quality.score(observation, current)
            score_time += time.perf_counter() - start
            batches.append(current)
            scores.append(q)
        timing["fit"] = fit_time
        timing["score"] = score_time
        merged = type(batches[0]).concatenate(batches)
        return [ScoredCandidates(merged, np.concatenate(scores))]

    def _features(self, candidates) -> NDArray[np.float64]:
        g = candidates.grasps
        if self.kind == PARALLEL_JAW:
            return np.column_stack(
                [g.centers, np.cos(2 * g.angles), np.sin(2 * g.angles), g.depths]
            )
        return g.centers.copy()

    def _resample(self, observation: Observation, elites, rng: np.random.Generator):
        x = self._features(elites)
        mean = x.mean(axis=0)
        scale = np.maximum(x.std(axis=0), _FEATURE_FLOOR[self.kind])
        gmm = fit_gmm(
            (x - mean) / scale, self.cem.num_components, rng, self.cem.covariance_regularization
        )
        wanted = self.cem.num_resampled
        drawn = gmm.sample(wanted * self.cem.oversample, rng) * scale + mean
        if self.kind == PARALLEL_JAW:
            return self._decode_parallel_jaw(observation, drawn, wanted)
        pixels = np.floor(drawn + 0.5).astype(np.intp)
        height, width = observation.shape
        inside = (pixels[:, 0] >= 0) & (pixels[:, 0] < width)
        inside &= (pixels[:, 1] >= 0) & (pixels[:, 1] < height)
        pixels = pixels[inside]
        pixels = pixels[suction_region(observation, self.sampler)[pixels[:, 1], pixels[:, 0]]]
        found = suction_at(observation, self.sampler, pixels)
        return found.subset(np.arange(min(wanted, len(found))))

    def _decode_parallel_jaw(self, observation: Observation, drawn: NDArray, wanted: int):
        centers = drawn[:, :2]
        angles = 0.5 * np.arctan2(drawn[:, 3], drawn[:, 2])
        height, width = observation.shape
        margin = self.sampler.min_dist_from_boundary
        ok = observation.in_mask(centers)
        ok &= (centers[:, 0] >= margin) & (centers[:, 0] <= width - 1 - margin)
        ok &= (centers[:, 1] >= margin) & (centers[:, 1] <= height - 1 - margin)
        centers, angles, depths = centers[ok], angles[ok], drawn[ok, 4]
        z0 = center_depths(observation, self.sampler, centers)
        depths = np.clip(
            depths, z0 + self.sampler.min_depth_offset, z0 + self.sampler.max_depth_offset
        )
        opening = self.gripper.max_width
        fits = depths <= depth_limits(observation, opening, self.sampler, centers, angles, z0)
        centers, angles, depths = centers[fits], angles[fits], depths[fits]
        widths = opening_pixels(angles, depths, opening, observation.intrinsics)
        drawn = ParallelJawCandidates(ImageGraspBatch(centers, angles, depths, widths), opening)
        return collision_free(observation, drawn, self.gripper, self.sampler, wanted)
