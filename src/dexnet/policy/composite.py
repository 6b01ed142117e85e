"""Composite policy: plan with each gripper's policy, execute the best q [8.3, 8.3.4].

``π(y) = argmax(max_{u_s} Q_s(y, u_s), max_{u_p} Q_p(y, u_p))``: each member policy (CEM
per gripper in Dex-Net 4.0) plans independently and the actions are merged by q. With the
heuristic members (IGQ and planarity-centroid, whose q both decay with the distance to the
mask centroid) this is the "Heuristic (Composite)" baseline of 8.4.4: the grasp closer to
the centroid wins.

The members' q are not on one scale (each network learns its own gripper's labels), so with
``calibrations`` the merge compares calibrated probabilities of physics success instead
(:mod:`dexnet.policy.calibration`): each member still ranks its own candidates by its q (a
calibration is monotone), and each action's q becomes its member's calibrated probability,
with the member's own value kept as ``q_raw``. The confidence threshold then applies to the
calibrated probability.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

from dexnet.errors import ConfigError
from dexnet.policy.base import NoGraspFoundError, Policy, ScoredCandidates
from dexnet.policy.calibration import Calibration
from dexnet.policy.config import PolicyConfig

__all__ = ["CompositePolicy"]


class CompositePolicy(Policy):
    """Best action over several policies (usually one per gripper).

    Parameters
    ----------
    policies : sequence of Policy
        Scored policies (q not None); each plans with its own settings and the generator
        passed to :meth:`plan`, in order.
    config : PolicyConfig, optional
        Top-k and threshold of the merged result.
    calibrations : sequence of Calibration, optional
        One per member, in order: each maps its member's q to P(success) for the member's
        gripper kinds. All members or none: one scale cannot be half calibrated.

    Raises
    ------
    ConfigError
        No member, a member that is not a Policy, or calibrations that do not match the
        members one to one.
    """

    name = "composite"

    def __init__(
        self,
        policies: Sequence[Policy],
        config: PolicyConfig | None = None,
        calibrations: Sequence[Calibration] | None = None,
    ) -> None:
        super().__init__(config)
        self.policies = tuple(policies)
        if not self.policies or not all(isinstance(p, Policy) for p in self.policies):
            raise ConfigError("a composite policy needs at least one member Policy")
        if calibrations is not None:
            calibrations = tuple(calibrations)
            if len(calibrations) != len(self.policies) or not all(
                isinstance(c, Calibration) for c in calibrations
            ):
                raise ConfigError(
                    f"a calibrated composite needs one Calibration per member "
                    f"({len(self.policies)}), got {len(calibrations)}"
                )
            for member, calibration in zip(self.policies, calibrations, strict=True):
                missing = set(member.gripper_names) - set(calibration.curves)
                if missing:
                    raise ConfigError(
                        f"the calibration of member {member.name!r} has no curve for "
                        f"{', '.join(sorted(missing))} (it has {', '.join(calibration.curves)})"
                    )
        self.calibrations = calibrations
        names: dict[str, str] = {}
        for member in self.policies:
            names.update(member.gripper_names)
        self._gripper_names = names

    @property
    def gripper_names(self) -> dict[str, str]:
        """Union of the members' gripper names."""
        return self._gripper_names

    def evaluate(self, observation, rng, timing) -> list[ScoredCandidates]:
        """Every member's scored candidates (stage times prefixed with the member name).

        Parameters
        ----------
        observation, rng, timing
            As for :meth:`Policy.evaluate <dexnet.policy.base.Policy.evaluate>`; every member
            plans on ``observation`` with ``rng``, in order, and its stage times go into
            ``timing`` as ``"<member name>.<stage>"``.

        Returns
        -------
        list of ScoredCandidates
            The members' entries, in member order.

        Raises
        ------
        ConfigError
            A member does not score its candidates (q is None).
        NoGraspFoundError
            A member finds no candidate.
        """
        return self.evaluate_members(lambda member: observation, rng, timing)

    def evaluate_members(
        self, observation_for, rng, timing, skip_empty: bool = False
    ) -> list[ScoredCandidates]:
        """Each member's candidates on its own observation, ``observation_for(member)``.

        A member whose observation is None is left out; with ``skip_empty`` so is one that
        finds no candidate (:class:`NoGraspFoundError`) instead of failing the plan (the
        failure memory masks members out one gripper at a time).

        Parameters
        ----------
        observation_for : callable
            ``observation_for(member) -> Observation or None``: the observation each member
            policy plans on (None leaves the member out).
        rng : numpy.random.Generator
            Shared by the members, used in member order.
        timing : dict of str to float
            Stage times in seconds, updated in place as ``"<member name>.<stage>"``.
        skip_empty : bool
            Leave out members that raise :class:`NoGraspFoundError` instead of re-raising.

        Returns
        -------
        list of ScoredCandidates
            The entries of the members that planned, in member order.

        Raises
        ------
        ConfigError
            A member does not score its candidates (q is None).
        NoGraspFoundError
            A member finds no candidate and ``skip_empty`` is False.
        """
        out = []
        for member in self.policies:
            observation = observation_for(member)
            if observation is None:
                continue
            member_timing: dict[str, float] = {}
            try:
                out += member.evaluate(observation, rng, member_timing)
            except NoGraspFoundError:
                if not skip_empty:
                    raise
            for stage, seconds in member_timing.items():
                timing[f"{member.name}.{stage}"] = seconds
        if any(s.q is None for s in out):
            raise ConfigError("composite members must score their candidates (not 'random')")
        return out

    def _actions(self, observation, scored, rng) -> list:
        """Members' actions keep their own policy name (who planned it), calibrated q."""
        actions = super()._actions(observation, scored, rng)
        kind = scored.candidates.kind
        index = next((i for i, p in enumerate(self.policies) if kind in p.gripper_names), None)
        owner = self.name if index is None else self.policies[index].name
        if self.calibrations is None or index is None:
            return [replace(a, policy=owner) for a in actions]
        calibration = self.calibrations[index]
        return [
            replace(a, policy=owner, q=calibration.probability(kind, a.q), q_raw=a.q)
            for a in actions
        ]
