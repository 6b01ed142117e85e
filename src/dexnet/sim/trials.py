"""What every grasp trial shares: moving a hand, noticing collisions, carrying, reporting.

A trial runs in phases (approach, close or attach, lift, transport, shake, hold) and stops at
the first failure. Afterwards the hands are parked, a held object is removed from the world
(it reached the receptacle, ``TrialConfig.remove_held``) and the world settles.

A trial can be watched (:func:`observing`): the observer is called with the world and an
event name at the end of the first motion (``"approach"``: at the grasp pose, or where the
approach stopped), before lifting (``"closed"``: jaws closed or seal formed), at the end of
each carry phase (``"lift"``, ``"transport"``, ``"shake"``, ``"hold"``) and when the trial
ends, before the hands are parked (``"end"``). Replays draw physics frames this way
(:mod:`dexnet.sim.frames`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar

import numpy as np

from dexnet.geometry import invert_transform
from dexnet.sim import tolerances as tol
from dexnet.sim.contact_queries import contacts, owner_name, touching
from dexnet.sim.hands import drive, euler_zyx, hand_pose, shake_path, smooth_path, teleport
from dexnet.sim.model_ids import BIN, CUP, HOUSING, STATIC, SUCTION_PARTS, TABLE, HandIds
from dexnet.sim.outcome import GraspOutcome
from dexnet.sim.world import PhysicsWorld

__all__ = ["Trial", "approach_with_cup", "observing"]

#: ``observer(world, event)`` of the trials run in this context (see the module docstring).
_OBSERVER: ContextVar[Callable[[PhysicsWorld, str], None] | None] = ContextVar(
    "trial_observer", default=None
)


@contextmanager
def observing(observer: Callable[[PhysicsWorld, str], None]) -> Iterator[None]:
    """Call ``observer(world, event)`` at the events of every trial run inside the block."""
    token = _OBSERVER.set(observer)
    try:
        yield
    finally:
        _OBSERVER.reset(token)


class Trial:
    """Book-keeping of one trial with one hand.

    Parameters
    ----------
    world : PhysicsWorld
    hand : HandIds
        The hand that moves.
    parts : tuple of int
        Owner codes of the hand's geoms (e.g. palm and fingers).
    gripper : str
        Name reported in the outcome.
    R_world_hand : (3, 3) float
        Fixed hand orientation for the whole trial.
    """

    def __init__(self, world: PhysicsWorld, hand: HandIds, parts, gripper: str, R_world_hand):
        self.world, self.hand, self.parts, self.gripper = world, hand, tuple(parts), gripper
        self.angles = euler_zyx(R_world_hand)
        self.contacted: list[int] = []
        self.steps = 0
        self.position = np.zeros(3)
        self.start_wall = time.perf_counter()
        self.start_z: dict[int, float] = {}
        self.phase: str | None = None  # the carry phase under way, None before lifting
        self._moved = False  # the first follow (the approach) has ended
        self._observer = _OBSERVER.get()

    def notify(self, event: str) -> None:
        """Tell the observer of :func:`observing` (if any) that ``event`` happened."""
        if self._observer is not None:
            self._observer(self.world, event)

    # ----------------------------------------------------------------- motion
    def move(self, position: np.ndarray) -> None:
        """Advance one step with the hand moving from its position to ``position`` (3,) m."""
        position = np.asarray(position, dtype=np.float64)
        velocity = (position - self.position) / self.world.timestep
        # servo at the current point moving at the path velocity: at the end of the step
        # the hand is at ``position`` (targeting ``position`` itself would lead by a step)
        drive(self.world.data, self.hand, self.position, velocity, self.angles)
        self.world.step()
        self.position = position
        self.steps += 1
        self.record_contacts()

    def follow(self, path: np.ndarray, stop: Callable[[], object] | None = None):
        """Move through ``path`` (n, 3); return the first truthy ``stop()`` value, or None.

        The end of the trial's first ``follow`` (the approach) is the observer's
        ``"approach"`` event.

        Parameters
        ----------
        path : (n, 3) float
            Hand positions, one per physics step, meters, world frame (the orientation
            stays ``R_world_hand``).
        stop : callable, optional
            Called after every step; a truthy return ends the motion early.

        Returns
        -------
        object or None
            The first truthy ``stop()`` value, or None when the path was completed.
        """
        found = None
        for position in path:
            self.move(position)
            if stop is not None:
                found = stop()
                if found:
                    break
        if not self._moved:
            self._moved = True
            self.notify("approach")
        return found

    def record_contacts(self) -> None:
        """Note objects the hand touches, in order of first contact."""
        owners, _ = contacts(self.world)
        if len(owners) == 0:
            return
        mine = np.isin(owners, self.parts)
        for row in np.flatnonzero(mine.any(axis=1)):
            other = owners[row, 1] if mine[row, 0] else owners[row, 0]
            if other >= 0 and other not in self.contacted:
                self.contacted.append(int(other))

    def collision(self, depth: float = tol.COLLISION_DEPTH, parts=None) -> str | None:
        """Name of what a hand part penetrates deeper than ``depth``, or None.

        Parameters
        ----------
        depth : float
            Least penetration that counts, meters.
        parts : iterable of int, optional
            Owner codes of the hand parts to check (default: all of the trial's parts);
            contacts with the trial's other parts are ignored either way.

        Returns
        -------
        str or None
            :func:`~dexnet.sim.contact_queries.owner_name` of the first body penetrated
            (an object key, "table", "bin", ...).
        """
        owners, depths = contacts(self.world)
        parts = self.parts if parts is None else tuple(parts)
        for (a, b), d in zip(owners, depths, strict=True):
            if d <= depth:
                continue
            if a in parts and b not in self.parts:
                return owner_name(self.world, int(b))
            if b in parts and a not in self.parts:
                return owner_name(self.world, int(a))
        return None

    # ----------------------------------------------------------------- carrying
    def mark_heights(self) -> None:
        """Remember every object's height before lifting."""
        self.start_z = {
            e: self.world.pose(owner_name(self.world, e))[2, 3] for e in self._in_world()
        }

    def lifted(self) -> set[int]:
        """Objects that rose at least ``min_lift_fraction × lift_height`` since marked."""
        cfg = self.world.config.trial
        need = cfg.min_lift_fraction * cfg.lift_height
        return {
            e
            for e, z in self.start_z.items()
            if self.world.pose(owner_name(self.world, e))[2, 3] - z >= need
        }

    def carry(self, per_step=None, held: Callable[[], bool] | None = None, shake: bool = True):
        """Lift, transport, shake and hold; return ``(phase, detail)`` of a failure or None.

        Lengths, speeds and times come from ``world.config.trial`` (meters, m/s, Hz, s).

        Parameters
        ----------
        per_step : callable, optional
            ``per_step()`` runs every step and returns a failure detail (str) or None
            (suction seal).
        held : callable, optional
            ``held() -> bool``, checked at the end of each phase (jaws).
        shake : bool
            False skips the shake phase.

        Returns
        -------
        (str, str) or None
            ``(phase, detail)`` of the first failure (phase: "lift", "transport", "shake"
            or "hold"), or None when every phase passed.
        """
        cfg, dt = self.world.config.trial, self.world.timestep
        start = self.position.copy()
        top = start + [0.0, 0.0, cfg.lift_height]
        direction = np.array([*cfg.transport_direction, 0.0])
        end = top + cfg.transport_distance * direction / np.linalg.norm(direction)
        phases = (
            ("lift", smooth_path(start, top, cfg.lift_speed, dt)),
            ("transport", smooth_path(top, end, cfg.transport_speed, dt)),
            (
                "shake",
                shake_path(end, cfg.shake_amplitude, cfg.shake_frequency, cfg.shake_cycles, dt),
            ),
            ("hold", np.repeat(end[None], round(cfg.hold_time / dt), axis=0)),
        )
        self.notify("closed")
        for name, path in phases:
            if name == "shake" and not shake:
                continue
            self.phase = name
            failure = self.follow(path, per_step)
            if failure:
                return name, failure
            if held is not None and not held():
                return name, f"lost during {name}"
            self.notify(name)
        return None

    def relative_pose(self, index: int) -> np.ndarray:
        """(4, 4) ``T_hand_obj`` of object ``index`` now."""
        T_world_obj = self.world.pose(owner_name(self.world, index))
        return invert_transform(hand_pose(self.world.data, self.hand)) @ T_world_obj

    # ----------------------------------------------------------------- ending
    def finish(
        self,
        success: bool,
        reason: str,
        detail: str,
        index: int | None = None,
        slip: float = 0.0,
    ) -> GraspOutcome:
        """Clean up (park hands, remove a held object, settle) and build the outcome.

        A collision's body (kind and key) is the deepest penetration of a hand part now.

        Parameters
        ----------
        success : bool
            The trial's verdict.
        reason : str
            A :data:`~dexnet.sim.outcome.REASONS` key.
        detail : str
            Human-readable specifics (a collision's body is read from it when nothing
            penetrates).
        index : int, optional
            Owner code of the grasped or contacted object (the lift height is measured on
            it; removed from the world on success when ``remove_held``).
        slip : float
            Displacement of the object relative to the hand over the trial, meters.

        Returns
        -------
        GraspOutcome
            With ``sim_time`` in simulated seconds and ``wall_time`` in wall seconds.
        """
        world = self.world
        self.notify("end")
        hit_kind, hit_key = self._collided() if reason == "collision" else (None, None)
        if reason == "collision" and hit_kind is None:  # touching, not penetrating: the detail
            hit_kind = next((k for k in ("bin", "table") if f"the {k}" in detail), "object")
        lifted = 0.0
        if index is not None and index in self.start_z:
            lifted = world.pose(owner_name(world, index))[2, 3] - self.start_z[index]
        sim_time = self.steps * world.timestep
        if success and world.config.trial.remove_held:
            world.remove_object(owner_name(world, index))
        world._reset_hands()
        if world.config.trial.settle_after:
            world.settle()
        keys = tuple(owner_name(world, i) for i in self.contacted)
        first = owner_name(world, index) if index is not None else (keys[0] if keys else None)
        return GraspOutcome(
            success=success,
            reason=reason,
            detail=detail,
            gripper=self.gripper,
            object_key_contacted=first,
            contacted_keys=keys,
            lifted_height=float(lifted),
            slip=float(slip),
            sim_time=sim_time,
            wall_time=time.perf_counter() - self.start_wall,
            steps=self.steps,
            phase=self.phase,
            collision_with=hit_kind,
            collided_key=hit_key,
        )

    def _collided(self) -> tuple[str | None, str | None]:
        """Kind (object, bin, table) and object key of what a hand part penetrates deepest."""
        owners, depths = contacts(self.world)
        best, code = -np.inf, None
        for (a, b), d in zip(owners.tolist(), depths.tolist(), strict=True):
            mine_a, mine_b = a in self.parts, b in self.parts
            if mine_a != mine_b and d > best:
                best, code = d, (b if mine_a else a)
        if code is None:
            return None, None
        if code >= 0:
            return "object", owner_name(self.world, code)
        return {BIN: "bin", TABLE: "table"}.get(code), None

    def touches_static(self, index: int) -> bool:
        """Whether object ``index`` rests on the table or the bin."""
        return bool(touching(self.world, [index])[index] & set(STATIC))

    def _in_world(self) -> list[int]:
        return [self.world._entry(k).index for k in self.world.keys]


def approach_with_cup(
    world: PhysicsWorld, T_world_cup: np.ndarray
) -> tuple[Trial, int | GraspOutcome]:
    """Move the suction hand from its pre-grasp pose along the approach until the cup touches.

    Shared by both suction judges. The hand starts ``approach_distance`` back from the target
    and stops at the first contact of the cup; the housing hitting anything, or the cup
    hitting the table or bin, ends the trial as a collision.

    Parameters
    ----------
    world : PhysicsWorld
    T_world_cup : (4, 4) float
        Cup frame at the target: origin on the target point, z along the approach, world.

    Returns
    -------
    trial : Trial
        The running trial, positioned where the cup touched.
    result : int or GraspOutcome
        Object index the cup touched, or the finished failed outcome.
    """
    cup, cfg = world.suction, world.config.trial
    point, v = T_world_cup[:3, 3], T_world_cup[:3, 2]
    trial = Trial(world, world.ids.suction_hand, SUCTION_PARTS, cup.name, T_world_cup[:3, :3])
    pre = point - cup.approach_distance * v
    T_pre = T_world_cup.copy()
    T_pre[:3, 3] = pre
    teleport(world.data, world.ids.suction_hand, T_pre)
    world._mujoco.mj_forward(world.model, world.data)
    trial.position = pre
    hit = trial.collision()
    if hit:
        return trial, trial.finish(False, "collision", f"the pre-grasp pose overlaps the {hit}")

    def touch():
        hit = trial.collision(parts=(HOUSING,))
        if hit:
            return ("collision", f"the approach hit the {hit} with the housing")
        found = touching(world, [CUP])[CUP]
        if found & set(STATIC):
            return ("collision", f"the cup hit the {owner_name(world, min(found & set(STATIC)))}")
        objects = sorted(o for o in found if o >= 0)
        return ("touch", objects[0]) if objects else None

    end = point + cfg.suction_overshoot * v
    event = trial.follow(smooth_path(pre, end, cfg.approach_speed, world.timestep), touch)
    if event is None:
        return trial, trial.finish(False, "no_contact", "the cup touched nothing")
    if event[0] == "collision":
        return trial, trial.finish(False, "collision", event[1])
    return trial, event[1]
