"""Failure memory: do not try a failed grasp again on an object that has not moved [8.4.10].

The thesis found most Dex-Net 4.0 failures on hard objects to be the same failed grasp tried
again and again, and fixed it with a memory: after a failure, the segment holding the grasp
is stored per gripper; on the next attempts, segments matching a stored failure are masked
out of that gripper's sampler. :class:`FailureMemory` is that store
(:mod:`dexnet.policy.segments` segments and re-identifies); :class:`MemoryPolicy` wraps any
image policy, a composite too (each member then samples on its own gripper's mask), and is
the only stateful policy: one instance per bin, :meth:`MemoryPolicy.reset` when a new heap
starts, :meth:`MemoryPolicy.record` after every executed attempt with what the robot
observed (:func:`dexnet.sim.heap.bin_scale` in the benchmark: the bin's weight dropped, or
not). A stored failure is forgotten when no segment matches it any more (the object moved
away or was taken), after ``forget_after`` later attempts, and whenever masking would leave
no candidate for any gripper (the whole bin failed once): then the memory is cleared and the
plan is made without it. After more than ``push_after`` observed failures in a row the
policy asks for a push of the segment matching the most failures
(:meth:`MemoryPolicy.wants_push`, :meth:`MemoryPolicy.plan_push`, :mod:`dexnet.policy.push`),
which the bench executes with the closed jaws (:func:`dexnet.sim.push.execute_push`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from dexnet.policy.base import NoGraspFoundError, Policy, ScoredCandidates
from dexnet.policy.composite import CompositePolicy
from dexnet.policy.config import MemoryConfig
from dexnet.policy.observation import Observation
from dexnet.policy.segments import SegmentFeatures, segment_at, segment_depth, segment_features

__all__ = ["FailureMemory", "MemoryPolicy", "RememberedFailure"]


@dataclass(frozen=True)
class RememberedFailure:
    """One failed attempt: the gripper kind, its segment's features, when it failed."""

    kind: str
    features: SegmentFeatures
    attempt: int


class FailureMemory:
    """Per-gripper store of failed segments (one per heap; :meth:`clear` between heaps).

    Parameters
    ----------
    config : MemoryConfig, optional
    """

    def __init__(self, config: MemoryConfig | None = None) -> None:
        self.config = config or MemoryConfig()
        self.failures: list[RememberedFailure] = []
        self.attempts = 0
        self.streak = 0  # observed failures in a row (any gripper, any object)
        self._segmented: tuple[Observation, NDArray[np.int32]] | None = None

    def clear(self) -> None:
        """Forget every failure."""
        self.failures = []

    def segments(self, observation: Observation) -> NDArray[np.int32]:
        """(H, W) int32 segment labels of an observation (0: not an object).

        The last observation's labels are kept: the image an attempt was planned on is
        segmented once, for its masks and again when its failure is recorded.
        """
        if self._segmented is None or self._segmented[0] is not observation:
            labels = segment_depth(
                observation.depth, observation.object_mask, self.config.segmentation
            )
            self._segmented = (observation, labels)
        return self._segmented[1]

    def exclusions(
        self, observation: Observation, labels: NDArray[np.int32] | None = None
    ) -> dict[str, NDArray[np.bool_]]:
        """Pixels each gripper kind must not grasp now: the segments matching its failures.

        Failures that match no segment (moved away, taken) or are older than
        ``forget_after`` attempts are dropped from the memory here.

        Parameters
        ----------
        observation : Observation
            The observation about to be planned on (depth, float32 meters, camera frame).
        labels : (H, W) int32, optional
            Its segment labels (0: not an object); default :meth:`segments`.

        Returns
        -------
        dict of str to (H, W) bool
            Per gripper kind (``"parallel_jaw"``, ``"suction"``) with a matching failure,
            the pixels of the matching segments; empty when nothing is remembered.
        """
        if not self.failures:
            return {}
        labels = self.segments(observation) if labels is None else labels
        out: dict[str, NDArray[np.bool_]] = {}
        for failure, label in self.matches(observation, labels):
            region = out.setdefault(failure.kind, np.zeros(labels.shape, dtype=bool))
            region |= labels == label
        return out

    def matches(
        self, observation: Observation, labels: NDArray[np.int32]
    ) -> list[tuple[RememberedFailure, int]]:
        """Each kept failure with the segment label it matches now; drops the others.

        A failure is kept when it is at most ``forget_after`` attempts old and some segment
        matches its features (:meth:`SegmentFeatures.matches`); of several matches, the
        segment whose centroid is nearest the failure's.

        Parameters
        ----------
        observation : Observation
            Supplies the depth image (float32 meters) for the segments' features.
        labels : (H, W) int32
            Segment labels of ``observation`` (0: not an object).

        Returns
        -------
        list of (RememberedFailure, int)
            Each kept failure with its matching segment label, in memory order.
        """
        features = segment_features(labels, observation.depth)
        config = self.config.segmentation
        kept, out = [], []
        for failure in self.failures:
            if self.attempts - failure.attempt > self.config.forget_after:
                continue
            candidates = [
                (np.linalg.norm(f.centroid - failure.features.centroid), label)
                for label, f in features.items()
                if failure.features.matches(f, config)
            ]
            if candidates:
                kept.append(failure)
                out.append((failure, min(candidates)[1]))
        self.failures = kept
        return out

    def wants_push(self) -> bool:
        """Whether the observed failures in a row exceed ``push_after`` [8.4.10]."""
        limit = self.config.push_after
        return limit is not None and self.streak > limit

    def plan_push(self, observation: Observation):
        """A push of the segment that matches the most remembered failures, or None.

        Counts as ending the failure run (:attr:`streak` = 0) whether or not a push is found,
        so the next attempt grasps.
        """
        from dexnet.policy.push import plan_push

        self.streak = 0
        labels = self.segments(observation)
        counts: dict[int, int] = {}
        for _, label in self.matches(observation, labels):
            counts[label] = counts.get(label, 0) + 1
        if not counts:
            return None
        target = max(sorted(counts), key=lambda label: counts[label])
        return plan_push(observation, labels, target, self.config.push)

    def record(self, observation: Observation, kind: str, center_px, success: bool) -> bool:
        """Count an executed attempt; remember it if it failed. True if a segment was stored.

        Parameters
        ----------
        observation : Observation
            What the attempt was planned on.
        kind : str
            ``"parallel_jaw"`` or ``"suction"``.
        center_px : (2,) float
            The grasp center ``(u, v)`` (suction: the contact).
        success : bool
            What the robot observed.

        Returns
        -------
        bool
            True if a failed attempt's segment was stored (False on success or when no
            segment lies within ``grasp_radius_px`` of the center).
        """
        self.attempts += 1
        self.streak = 0 if success else self.streak + 1
        if success:
            return False
        labels = self.segments(observation)
        label = segment_at(labels, center_px, self.config.grasp_radius_px)
        if label == 0:
            return False
        features = segment_features(np.where(labels == label, label, 0), observation.depth)
        self.failures.append(RememberedFailure(kind, features[label], self.attempts))
        return True


class MemoryPolicy(Policy):
    """An image policy that masks out the segments where each gripper failed before.

    Stateful (unlike every other policy): one instance per bin, not shared across threads.

    Parameters
    ----------
    inner : Policy
        The policy planning inside the masks; a :class:`CompositePolicy`'s members each
        sample on their own gripper's mask and the composite merges as usual.
    config : MemoryConfig, optional

    Attributes
    ----------
    memory : FailureMemory
    last_masked : dict of str to int
        Pixels masked per gripper kind at the last plan (empty if none), for reports.
    """

    name = "memory"

    def __init__(self, inner: Policy, config: MemoryConfig | None = None) -> None:
        super().__init__(inner.config)
        self.inner = inner
        self.memory = FailureMemory(config)
        self.last_masked: dict[str, int] = {}

    @property
    def gripper_names(self) -> dict[str, str]:
        """The inner policy's."""
        return self.inner.gripper_names

    def reset(self) -> None:
        """A new heap: forget every failure and the attempt count."""
        self.memory = FailureMemory(self.memory.config)
        self.last_masked = {}

    def record(self, observation: Observation, action, success: bool) -> bool:
        """After executing ``action`` (a GraspAction) planned on ``observation``.

        Parameters
        ----------
        observation : Observation
            What the attempt was planned on.
        action : GraspAction
            The executed action; its kind and center pixel (u, v) locate the segment.
        success : bool
            What the robot observed.

        Returns
        -------
        bool
            True if a failed segment was stored (:meth:`FailureMemory.record`).
        """
        return self.memory.record(observation, action.kind, action.center_px, success)

    def wants_push(self) -> bool:
        """Whether to push before the next grasp (:meth:`FailureMemory.wants_push`)."""
        return self.memory.wants_push()

    def plan_push(self, observation: Observation):
        """A :class:`dexnet.policy.push.PushAction`, or None (then grasp as usual)."""
        return self.memory.plan_push(observation)

    def evaluate(self, observation, rng, timing) -> list[ScoredCandidates]:
        """The inner policy's candidates, each gripper's sampled outside its failed segments.

        When masking leaves no candidate for any gripper the memory is cleared and the inner
        policy plans on the unmasked observation.

        Parameters
        ----------
        observation, rng, timing
            As for :meth:`Policy.evaluate <dexnet.policy.base.Policy.evaluate>`; the inner
            policy (or each composite member) gets ``observation`` with its gripper's failed
            segments removed from the mask, and adds its stage times to ``timing``.

        Returns
        -------
        list of ScoredCandidates
            The inner policy's entries.
        """
        exclusions = self.memory.exclusions(observation)
        self.last_masked = {k: int(v.sum()) for k, v in exclusions.items()}
        if not exclusions:
            return self._evaluate(observation, {}, rng, timing)
        try:
            out = self._evaluate(observation, exclusions, rng, timing)
        except NoGraspFoundError:
            out = []
        if not any(len(s.candidates) for s in out):  # every gripper masked out: start over
            self.memory.clear()
            self.last_masked = {}
            out = self._evaluate(observation, {}, rng, timing)
        return out

    def _evaluate(self, observation, exclusions, rng, timing) -> list[ScoredCandidates]:
        def observation_for(member: Policy) -> Observation | None:
            return _masked(observation, exclusions, member.gripper_names)

        if isinstance(self.inner, CompositePolicy):
            return self.inner.evaluate_members(observation_for, rng, timing, skip_empty=True)
        masked = observation_for(self.inner)
        return [] if masked is None else self.inner.evaluate(masked, rng, timing)

    def _actions(self, observation, scored, rng) -> list:
        """As the inner policy makes them (a composite's calibrated q, member names)."""
        return self.inner._actions(observation, scored, rng)


def _masked(observation: Observation, exclusions: dict, kinds) -> Observation | None:
    """``observation`` with the kinds' excluded pixels out of its mask; None if none is left."""
    excluded = None
    for kind in kinds:
        if kind in exclusions:
            excluded = exclusions[kind] if excluded is None else excluded | exclusions[kind]
    if excluded is None:
        return observation
    mask = observation.object_mask & ~excluded
    if not mask.any():
        return None
    return replace(observation, segmask=mask)
