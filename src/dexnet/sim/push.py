"""Linear pushes with the closed parallel jaws: perturb a heap where grasps keep failing.

After repeated failures the thesis's memory policy pushes an object to change the heap
[8.4.10, 29]. A push here is the jaw hand, fingers closed, pointing down (approach -z world),
with the fingers' broad side across the push direction. Start and end are where the
fingertips go (the jaw center is ``finger_radius`` above them): the hand is teleported
:data:`PUSH_CLEARANCE` above the start point, descends to the push height (stopping early at
the first penetration of an object or the bin, from where it pushes), moves in a straight
line to the end point at ``push_speed``, rises back and is parked; then the heap settles.
What the push did is measured, not assumed: the planar displacement of every object.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dexnet.sim.contact_queries import owner_name
from dexnet.sim.errors import SimulationError
from dexnet.sim.hands import smooth_path
from dexnet.sim.jaw_trial import place_jaws
from dexnet.sim.model_ids import PJ_PARTS
from dexnet.sim.trials import Trial
from dexnet.sim.world import PhysicsWorld

__all__ = ["PUSH_CLEARANCE", "PUSH_SPEED", "PushOutcome", "execute_push"]

#: The hand starts this far above the push's start point, m.
PUSH_CLEARANCE = 0.12
#: Mean speed of the descent and the push, m/s.
PUSH_SPEED = 0.1


@dataclass(frozen=True)
class PushOutcome:
    """What a push did.

    Attributes
    ----------
    contacted_keys : tuple of str
        Objects the hand touched, in order of first contact.
    moved : dict of str to float
        Planar (x, y) displacement of every object in the world, m.
    blocked : str or None
        What stopped the descent before the push height (then it pushed from there).
    height : float
        World z of the fingertips during the push, m.
    steps : int
        Simulation steps.
    """

    contacted_keys: tuple[str, ...]
    moved: dict[str, float]
    blocked: str | None
    height: float
    steps: int


def _push_rotation(direction: np.ndarray) -> np.ndarray:
    """Hand rotation: z down, x (closing axis) across the push, y = z × x along it."""
    z = np.array([0.0, 0.0, -1.0])
    x = np.array([-direction[1], direction[0], 0.0])
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


def execute_push(world: PhysicsWorld, start, end, speed: float = PUSH_SPEED) -> PushOutcome:
    """Push the fingertips from ``start`` to ``end`` (world (3,), m; one z) with closed jaws.

    Parameters
    ----------
    world : PhysicsWorld
        The scene; changed in place (objects pushed, hands parked, the world settled).
    start, end : (3,) float
        Where the closed fingertips start and stop, meters, world frame, at one height.
    speed : float
        Mean speed of the descent, push and rise, m/s.

    Returns
    -------
    PushOutcome
        Objects touched, their planar displacements (meters), what blocked the descent,
        the fingertips' world z during the push (meters) and the steps simulated.

    Raises
    ------
    SimulationError
        Start and end differ in height, or are less than 1 mm apart.
    """
    start, end = np.asarray(start, dtype=np.float64), np.asarray(end, dtype=np.float64)
    if start.shape != (3,) or end.shape != (3,) or abs(start[2] - end[2]) > 1e-9:
        raise SimulationError(f"a push runs level: start {start} and end {end} (3,) at one z")
    direction = end - start
    if np.linalg.norm(direction) < 1e-3:
        raise SimulationError("a push must be at least 1 mm long")
    direction /= np.linalg.norm(direction)
    gripper = world.parallel_jaw
    before = {k: world.pose(k)[:2, 3].copy() for k in world.keys}
    R = _push_rotation(direction)
    trial = Trial(world, world.ids.pj_hand, PJ_PARTS, gripper.name, R)
    tip = np.array([0.0, 0.0, gripper.finger_radius])  # the jaw center above the tips
    start, end = start + tip, end + tip
    top = start + [0.0, 0.0, PUSH_CLEARANCE]
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, top
    place_jaws(world, T, gripper.min_width)  # closed
    trial.position = top.copy()
    blocked = trial.follow(smooth_path(top, start, speed, world.timestep), trial.collision)
    level = trial.position.copy()
    target = np.array([end[0], end[1], level[2]])
    trial.follow(smooth_path(level, target, speed, world.timestep))
    trial.follow(smooth_path(trial.position, trial.position + [0, 0, PUSH_CLEARANCE], speed,
                             world.timestep))  # fmt: skip
    world._reset_hands()
    world.settle()
    moved = {k: float(np.linalg.norm(world.pose(k)[:2, 3] - xy)) for k, xy in before.items()
             if k in world.keys}  # fmt: skip
    keys = tuple(owner_name(world, i) for i in trial.contacted)
    return PushOutcome(keys, moved, blocked or None, float(level[2] - tip[2]), trial.steps)
