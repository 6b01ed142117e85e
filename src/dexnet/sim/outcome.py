"""The result of one simulated grasp trial."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["REASONS", "GraspOutcome"]

#: Every value :attr:`GraspOutcome.reason` takes, with its meaning.
REASONS = {
    "held": "the object was lifted, transported and shaken and is still held",
    "collision": "the gripper hit something before reaching the grasp pose (or starts in it)",
    "missed": "the jaws closed without holding an object between both fingers",
    "no_contact": "the suction cup reached past the target without touching anything",
    "no_seal": "the cup touched an object but no seal forms there (suction_seal)",
    "multiple_objects": "more than one object is held",
    "dropped": "the object slipped out of the jaws (detail names the phase)",
    "seal_broke": "the suction wrench left the ring limits (detail names the constraint)",
}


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

    def __post_init__(self) -> None:
        if self.reason not in REASONS:
            raise ValueError(f"unknown reason {self.reason!r}; known: {', '.join(REASONS)}")
