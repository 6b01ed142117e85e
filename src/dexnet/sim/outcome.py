"""The result of one simulated grasp trial, and the fixed vocabulary of attempt outcomes.

A trial reports a *reason* (:data:`REASONS`, what the trial code saw) with a free-text
detail. Benchmarks count *outcomes* (:data:`OUTCOMES`), a fixed vocabulary that every reason
maps onto (:attr:`GraspOutcome.outcome`), splitting collisions by the kind of body hit and
drops by the phase they happened in. The bin benchmark adds the two outcomes no trial can
know: ``declined`` (nothing was executed) and ``left_bin``.
"""

from __future__ import annotations

from dataclasses import dataclass

from dexnet.errors import ConfigError

__all__ = ["BODY_KINDS", "OUTCOMES", "REASONS", "GraspOutcome", "outcome_of"]

#: Every value :attr:`GraspOutcome.reason` takes, with its meaning.
REASONS = {
    "held": "the object was lifted, transported and shaken and is still held",
    "collision": "the gripper hit something before reaching the grasp pose (or starts in it)",
    "missed": "the jaws closed without holding an object between both fingers",
    "no_contact": "the suction cup reached past the target without touching anything",
    "no_seal": "the cup's lip touched an object but does not rest on it all around",
    "multiple_objects": "more than one object is held",
    "dropped": "the object slipped out of the jaws (detail names the phase)",
    "seal_broke": "air leaked in: the lip lost contact with the object while the vacuum held it",
}

#: Kinds of body a gripper can collide with (:attr:`GraspOutcome.collision_with`).
BODY_KINDS = ("object", "bin", "table")

#: The fixed vocabulary of attempt outcomes, in report order, with one-line descriptions.
OUTCOMES = {
    "held": "success: lifted, transported (tabletop jaws: and shaken) and still held",
    "declined": "the policy declined or found no grasp; nothing was executed",
    "collision_object": "the approach hit an object in the heap (neighbour or the target)",
    "collision_bin": "the approach hit the bin walls",
    "collision_table": "the approach hit the table (the bin floor)",
    "missed": "the jaws closed on nothing, or the cup touched nothing",
    "multiple_objects": "the jaws closed on, or the gripper lifted, more than one object",
    "not_lifted": "grasped but not lifted clear (caught on or still resting on something)",
    "slipped_lift": "the object slipped out of the jaws during the lift",
    "dropped_transport": "the object fell out of the jaws during transport, shake or hold",
    "no_seal": "the cup touched an object but its lip did not seal all around",
    "seal_broken": "the seal formed, then the lip lost contact and the object fell",
    "left_bin": "the attempt failed and the object it grasped or pushed ended outside the bin",
}

_LIFT_PHASES = ("lift",)


def outcome_of(
    reason: str, detail: str = "", phase: str | None = None, collision_with: str | None = None
) -> str:
    """The :data:`OUTCOMES` name of a trial result.

    Parameters
    ----------
    reason : str
        A :data:`REASONS` key, or ``"declined"``.
    detail : str
        The trial's detail; ``"not lifted clear"`` marks a grasp that rose too little.
    phase : str, optional
        The carry phase a failure happened in (``"lift"``, ``"transport"``, ``"shake"``,
        ``"hold"``), None before lifting.
    collision_with : str, optional
        One of :data:`BODY_KINDS` for a collision; None counts as ``"object"``.

    Returns
    -------
    str
        An :data:`OUTCOMES` key.

    Raises
    ------
    ConfigError
        ``reason`` is neither a :data:`REASONS` key nor ``"declined"``.
    """
    if reason == "declined":
        return "declined"
    if reason == "collision":
        return f"collision_{collision_with or 'object'}"
    if reason in ("missed", "no_contact"):
        return "missed"
    if reason == "seal_broke":
        return "seal_broken"
    if reason == "dropped":
        if detail.startswith("not lifted clear"):
            return "not_lifted"
        return "slipped_lift" if phase in _LIFT_PHASES or phase is None else "dropped_transport"
    if reason in OUTCOMES:  # held, no_seal, multiple_objects
        return reason
    raise ConfigError(f"unknown reason {reason!r}; known: {', '.join(REASONS)}, declined")


@dataclass(frozen=True)
class GraspOutcome:
    """What happened when a grasp was executed in a :class:`dexnet.sim.PhysicsWorld`.

    Attributes
    ----------
    success : bool
        Exactly one object held after lift, transport and shake, lifted at least
        ``min_lift_fraction × lift_height``.
    reason : str
        One of :data:`REASONS`.
    detail : str
        Human-readable specifics (what was hit, which phase, which seal constraint).
    gripper : str
        The gripper's name ("yumi", "suction", ...).
    object_key_contacted : str or None
        The first object the gripper touched (the one grasped if any), None if none.
    contacted_keys : tuple of str
        Every object the gripper touched, in order of first contact.
    lifted_height : float
        Rise of the grasped object's origin from the grasp to the end of the trial, meters.
    slip : float
        Displacement of the object relative to the gripper from grasp to end, meters.
    sim_time : float
        Simulated seconds of the trial (settling afterwards excluded).
    wall_time : float
        Wall-clock seconds of the trial including settling afterwards.
    steps : int
        Physics steps of the trial.
    phase : str or None
        The carry phase (``"lift"``, ``"transport"``, ``"shake"``, ``"hold"``) the trial was
        in when it ended; None when it ended before lifting.
    collision_with : str or None
        For a collision, the kind of body the gripper penetrated deepest (one of
        :data:`BODY_KINDS`); None otherwise.
    collided_key : str or None
        For a collision with an object, its key.

    Raises
    ------
    ConfigError
        ``reason`` is not a :data:`REASONS` key, or ``collision_with`` not a
        :data:`BODY_KINDS` entry.
    """

    success: bool
    reason: str
    detail: str
    gripper: str
    object_key_contacted: str | None = None
    contacted_keys: tuple[str, ...] = ()
    lifted_height: float = 0.0
    slip: float = 0.0
    sim_time: float = 0.0
    wall_time: float = 0.0
    steps: int = 0
    phase: str | None = None
    collision_with: str | None = None
    collided_key: str | None = None

    def __post_init__(self) -> None:
        if self.reason not in REASONS:
            raise ConfigError(f"unknown reason {self.reason!r}; known: {', '.join(REASONS)}")
        if self.collision_with is not None and self.collision_with not in BODY_KINDS:
            raise ConfigError(
                f"unknown body kind {self.collision_with!r}; known: {', '.join(BODY_KINDS)}"
            )

    @property
    def outcome(self) -> str:
        """The :data:`OUTCOMES` name of this result (see :func:`outcome_of`)."""
        return outcome_of(self.reason, self.detail, self.phase, self.collision_with)
