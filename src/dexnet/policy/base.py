"""The policy interface, ``plan(observation) -> GraspAction``, and what all policies share.

A policy scores a set of candidates (:meth:`Policy.evaluate`); the base class turns the
scores into actions: the best ``top_k`` (greedy suppression of near-duplicates), their
``T_camera_grasp`` poses, the timing, and the decision to decline when the best q is
below ``confidence_threshold``. Policies hold configuration and models only, never
per-call state, so one instance may serve many threads; randomness comes from the
generator passed to :meth:`Policy.plan` (or a fresh one seeded with ``config.seed``, so
the same observation gives the same plan).
"""

from __future__ import annotations

import math
import time
from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dexnet.errors import DexnetError
from dexnet.policy.action import GraspAction
from dexnet.policy.candidates import ParallelJawCandidates, SuctionCandidates, grasp_poses
from dexnet.policy.config import PolicyConfig
from dexnet.policy.observation import Observation

__all__ = ["NoGraspFoundError", "Policy", "ScoredCandidates", "select_top_k"]

#: Top-k keeps two grasps with nearby centers if their axes differ by more than this (rad).
_DISTINCT_ANGLE = math.radians(15.0)


def measured_support(observation: Observation, action) -> dict:
    """Does a planned grasp stand on measured depth? (see :attr:`GraspAction.support`).

    Parameters
    ----------
    observation : Observation
        The observation the grasp was planned on (its ``missing`` and ``object_mask``).
    action : GraspAction
        The planned grasp. Suction: the cup's footprint is the disc of radius
        ``fx · normal_radius / depth`` pixels around ``center_px`` (u, v). Parallel jaw: both
        contacts, searched as :func:`dexnet.policy.collisions.contacts_supported` does with
        the default antipodal sampler settings and the action's ``width_m`` (meters).

    Returns
    -------
    dict
        ``"measured"`` (bool): suction, every footprint pixel is on the object mask and was
        measured; parallel jaw, :func:`~dexnet.policy.collisions.contacts_supported` passes
        (both contacts on measured depth of one mask component, no hollow between them).
        ``"image_missing"`` (float): the image's fraction of missing pixels. Suction also has
        ``"footprint_missing"`` (float): the fraction of footprint pixels off the mask or
        missing.
    """
    missing = observation.missing
    fraction = float(missing.mean()) if missing is not None else 0.0
    if action.kind == "suction":
        from dexnet.policy.config import SuctionSamplerConfig

        radius = observation.intrinsics.fx * SuctionSamplerConfig().normal_radius / action.depth
        u, v = action.center_px
        r = int(np.ceil(radius))
        rows, cols = np.mgrid[-r : r + 1, -r : r + 1]
        disc = rows**2 + cols**2 <= radius**2
        rr = np.clip(np.round(v + rows[disc]).astype(int), 0, observation.shape[0] - 1)
        cc = np.clip(np.round(u + cols[disc]).astype(int), 0, observation.shape[1] - 1)
        bad = ~observation.object_mask[rr, cc]
        if missing is not None:
            bad |= missing[rr, cc]
        return {
            "measured": bool(not bad.any()),
            "footprint_missing": float(bad.mean()),
            "image_missing": fraction,
        }
    from dexnet.policy.candidates import ParallelJawCandidates
    from dexnet.policy.collisions import contacts_supported
    from dexnet.policy.config import AntipodalSamplerConfig

    candidates = ParallelJawCandidates(action.grasp, action.width_m or 0.0)
    ok = contacts_supported(observation, candidates, AntipodalSamplerConfig())
    return {"measured": bool(ok[0]), "image_missing": fraction}


class NoGraspFoundError(DexnetError, RuntimeError):
    """The sampler found no candidate (no depth edges, empty or unreachable mask, ...)."""


@dataclass(frozen=True)
class ScoredCandidates:
    """Candidates of one gripper with their quality (None: unscored, random order)."""

    candidates: ParallelJawCandidates | SuctionCandidates
    q: NDArray[np.float64] | None


def select_top_k(
    centers: NDArray, angles: NDArray, order: NDArray, k: int, min_distance: float
) -> list[int]:
    """Greedy non-maximum suppression: the first ``k`` indices of ``order`` kept.

    An index is dropped when a kept one lies within ``min_distance`` pixels with an axis
    angle (mod π) within 15°.

    Parameters
    ----------
    centers : (N, 2) float
        Candidate center pixels (u, v), image pixels.
    angles : (N,) float
        In-plane axis angles from +u towards +v, radians (compared mod π).
    order : (N,) int
        Candidate indices, best first (the order in which they are considered).
    k : int
        Largest number of indices to keep.
    min_distance : float
        Pixels; candidates closer than this to a kept one with a similar axis are dropped.

    Returns
    -------
    list of int
        At most ``k`` indices into ``centers``, in the order of ``order``.
    """
    kept: list[int] = []
    for i in order:
        if len(kept) == k:
            break
        if kept:
            near = np.linalg.norm(centers[kept] - centers[i], axis=-1) < min_distance
            turn = np.abs((angles[kept] - angles[i] + 0.5 * np.pi) % np.pi - 0.5 * np.pi)
            if np.any(near & (turn < _DISTINCT_ANGLE)):
                continue
        kept.append(int(i))
    return kept


class Policy(ABC):
    """A grasp planning policy.

    Parameters
    ----------
    config : PolicyConfig, optional
        Top-k, confidence threshold, seed.
    """

    #: Registry name (set by :func:`dexnet.policy.load`).
    name: str = "policy"

    def __init__(self, config: PolicyConfig | None = None) -> None:
        self.config = config or PolicyConfig()

    @property
    @abstractmethod
    def gripper_names(self) -> dict[str, str]:
        """Gripper name per candidate kind this policy plans for."""

    @abstractmethod
    def evaluate(
        self, observation: Observation, rng: np.random.Generator, timing: dict[str, float]
    ) -> list[ScoredCandidates]:
        """Candidates with their q, one entry per gripper kind; adds stage times (s).

        Every policy implements this; subclasses document only what they add.

        Parameters
        ----------
        observation : Observation
            Prepared depth image (float32 meters, camera frame), intrinsics, optional
            segmask (H, W) bool and camera pose.
        rng : numpy.random.Generator
            Source of all sampling randomness of this plan.
        timing : dict of str to float
            Stage times in seconds; the policy adds its stages (e.g. ``"sample"``,
            ``"score"``) in place.

        Returns
        -------
        list of ScoredCandidates
            One entry per gripper kind; ``q`` (N,) float64 quality in [0, 1] (a predicted
            probability of success or a heuristic ranked the same way), or None when
            unscored.
        """

    def plan(
        self,
        observation: Observation,
        intrinsics=None,
        segmask=None,
        *,
        rng: np.random.Generator | None = None,
    ) -> GraspAction:
        """Plan a grasp.

        Parameters
        ----------
        observation : Observation
            From :meth:`Observation.create`; or a depth image, then with ``intrinsics``
            (and optionally ``segmask``), the DESIGN.md shorthand
            ``plan(depth, intrinsics, segmask)``.
        intrinsics : CameraIntrinsics, optional
            Only with a raw depth image.
        segmask : (H, W) array, optional
            Only with a raw depth image.
        rng : numpy.random.Generator, optional
            Default: a new generator seeded with ``config.seed``.

        Returns
        -------
        GraspAction
            The best action, with ``top_k`` alternatives; ``declined`` when its q is below
            ``config.confidence_threshold``.

        Raises
        ------
        NoGraspFoundError
            If no candidate exists (e.g. no depth edges on the mask).
        """
        if not isinstance(observation, Observation):
            if intrinsics is None:
                raise TypeError(
                    f"plan() takes a dexnet.policy.Observation (or a depth image with "
                    f"intrinsics), got {type(observation).__name__}; build one with "
                    "Observation.create(depth, intrinsics, segmask)"
                )
            observation = Observation.create(observation, intrinsics, segmask)
        elif intrinsics is not None or segmask is not None:
            raise TypeError("pass intrinsics and segmask to Observation.create, not to plan()")
        start = time.perf_counter()
        rng = rng if rng is not None else np.random.default_rng(self.config.seed)
        timing = {"preprocess": observation.preprocess_seconds}
        actions = self.rank(observation, rng, timing)
        timing["total"] = time.perf_counter() - start + observation.preprocess_seconds
        best = actions[0]
        threshold = self.config.confidence_threshold
        declined = threshold > 0 and (best.q is None or best.q < threshold)
        return GraspAction(
            best.grasp,
            best.pose,
            best.q,
            best.gripper,
            self.name,
            best.width_m,
            declined,
            timing,
            tuple(actions),
            best.q_raw,
            measured_support(observation, best),
        )

    def no_grasp_reason(self) -> str:
        """Why a plan can find no candidate, in this policy's own terms (for the error)."""
        return (
            "no antipodal pair on the object's depth edges whose open gripper clears the point "
            "cloud (sampler collision_clearance), or no suction point (check the segmask and "
            "the depth image)"
        )

    def rank(
        self, observation: Observation, rng: np.random.Generator, timing: dict[str, float]
    ) -> list[GraspAction]:
        """The best ``top_k`` actions, best first (q descending; random if unscored).

        Parameters
        ----------
        observation : Observation
            Prepared depth observation (see :meth:`evaluate`).
        rng : numpy.random.Generator
            Sampling randomness; also orders unscored candidates.
        timing : dict of str to float
            Stage times in seconds, updated in place by :meth:`evaluate`.

        Returns
        -------
        list of GraspAction
            At most ``config.top_k`` actions after near-duplicate suppression
            (:func:`select_top_k` with ``config.min_distance_px``), each with its
            ``T_camera_grasp`` pose (OpenCV camera frame, meters).

        Raises
        ------
        NoGraspFoundError
            If no gripper kind has a candidate.
        """
        actions = []
        for scored in self.evaluate(observation, rng, timing):
            actions += self._actions(observation, scored, rng)
        if not actions:
            raise NoGraspFoundError(
                f"policy {self.name!r} found no grasp candidate: {self.no_grasp_reason()}"
            )
        actions.sort(key=lambda a: -np.inf if a.q is None else -a.q)
        return actions[: self.config.top_k]

    def _actions(self, observation: Observation, scored: ScoredCandidates, rng) -> list:
        candidates = scored.candidates
        if len(candidates) == 0:
            return []
        if scored.q is None:
            order = rng.permutation(len(candidates))
        else:
            order = np.argsort(-scored.q, kind="stable")
        g = candidates.grasps
        kept = select_top_k(
            g.centers, g.angles, order, self.config.top_k, self.config.min_distance_px
        )
        chosen = candidates.subset(np.array(kept))
        poses = grasp_poses(chosen, observation.intrinsics)
        kind = candidates.kind
        gripper = self.gripper_names[kind]
        width = candidates.opening if isinstance(candidates, ParallelJawCandidates) else None
        return [
            GraspAction(
                chosen.grasps[i] if kind == "parallel_jaw" else _suction_item(chosen, i),
                poses[i],
                None if scored.q is None else float(scored.q[k]),
                gripper,
                self.name,
                width,
            )
            for i, k in enumerate(kept)
        ]


def _suction_item(candidates: SuctionCandidates, i: int):
    return candidates.subset(np.array([i])).grasps
