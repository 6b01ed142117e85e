"""Parallel-jaw grasp trials: approach, close with a force limit, lift, transport, shake.

The hand frame is the grasp frame (DESIGN.md section 3: x closing axis, z approach, origin at
the jaw center). The gripper starts ``approach_distance`` back along -z from the grasp pose,
with the jaws open to the grasp width, and moves straight to the grasp pose; any penetration
deeper than :data:`~dexnet.sim.tolerances.COLLISION_DEPTH` on the way is a collision (thesis
5.1.1: "the gripper does not collide with the table or object along a linear approach"). The
fingers then close with a constant force (``force_limit`` each, thesis 5.1.1) and the hand
lifts straight up. Held means both fingers touched the object within the last
:data:`~dexnet.sim.tolerances.GRIP_LOST_STEPS` steps at the end of each phase.
"""

from __future__ import annotations

import numpy as np

from dexnet.geometry import is_rigid_transform
from dexnet.grasps import InvalidGraspError
from dexnet.sim import tolerances as tol
from dexnet.sim.contact_queries import owner_name, touching
from dexnet.sim.errors import SimulationError
from dexnet.sim.hands import smooth_path, teleport
from dexnet.sim.model_ids import FINGER_L, FINGER_R, PJ_PARTS
from dexnet.sim.outcome import GraspOutcome
from dexnet.sim.trials import Trial
from dexnet.sim.world import PhysicsWorld

__all__ = ["execute_parallel_jaw", "place_jaws"]


def execute_parallel_jaw(
    world: PhysicsWorld, T_world_grasp: np.ndarray, width: float | None = None
) -> GraspOutcome:
    """Execute a parallel-jaw grasp with the world's gripper and judge it physically.

    Parameters
    ----------
    world : PhysicsWorld
    T_world_grasp : (4, 4) float
        Grasp frame in the world: origin at the jaw center, x the closing axis, z the
        approach direction.
    width : float, optional
        Opening before closing, meters; defaults to the gripper's ``max_width``.

    Returns
    -------
    GraspOutcome

    Raises
    ------
    InvalidGraspError
        ``width`` is outside the gripper's range.
    SimulationError
        ``T_world_grasp`` is not a (4, 4) rigid transform.
    """
    gripper, cfg = world.parallel_jaw, world.config.trial
    width = gripper.max_width if width is None else float(width)
    if not gripper.min_width <= width <= gripper.max_width * (1 + 1e-9):
        raise InvalidGraspError(
            f"opening {width:.4g} m is outside the {gripper.name} range "
            f"[{gripper.min_width:.4g}, {gripper.max_width:.4g}] m"
        )
    T = _checked_pose(T_world_grasp)
    trial = Trial(world, world.ids.pj_hand, PJ_PARTS, gripper.name, T[:3, :3])
    approach = T[:3, 2]
    pre = T[:3, 3] - gripper.approach_distance * approach
    T_pre = T.copy()
    T_pre[:3, 3] = pre
    place_jaws(world, T_pre, width)
    trial.position = pre
    hit = trial.collision()
    if hit:
        return trial.finish(False, "collision", f"the pre-grasp pose overlaps the {hit}")
    hit = trial.follow(
        smooth_path(pre, T[:3, 3], cfg.approach_speed, world.timestep), trial.collision
    )
    if hit:
        return trial.finish(False, "collision", f"the approach hit the {hit}")

    _close(world, trial, gripper)
    touched = touching(world, [FINGER_L, FINGER_R])
    left = {o for o in touched[FINGER_L] if o >= 0}
    right = {o for o in touched[FINGER_R] if o >= 0}
    both = [o for o in trial.contacted if o in left and o in right]
    both += sorted((left & right) - set(both))
    if not both:
        reason = "multiple_objects" if left and right else "missed"
        return trial.finish(False, reason, _miss_detail(world, left, right))
    target = both[0]
    T_hand_obj = trial.relative_pose(target)
    trial.mark_heights()

    last_grip = [trial.steps]  # last step on which both fingers touched the target

    def track() -> None:
        now = touching(world, [FINGER_L, FINGER_R])
        if target in now[FINGER_L] and target in now[FINGER_R]:
            last_grip[0] = trial.steps

    def held() -> bool:
        # soft contacts chatter: a firmly held object loses one finger contact for a step
        # now and then (0.6 mm slip over a whole trial, measured), so a single-step test
        # would call it dropped
        return trial.steps - last_grip[0] <= tol.GRIP_LOST_STEPS

    shake = world.config.trial.jaw_shake
    failure = trial.carry(per_step=track, held=held, shake=shake)
    slip = float(np.linalg.norm(trial.relative_pose(target)[:3, 3] - T_hand_obj[:3, 3]))
    if failure:
        return trial.finish(False, "dropped", failure[1], target, slip)
    lifted = trial.lifted()
    if lifted - {target}:
        names = ", ".join(owner_name(world, i) for i in sorted(lifted))
        return trial.finish(False, "multiple_objects", f"lifted {names}", target, slip)
    if target not in lifted or trial.touches_static(target):
        return trial.finish(False, "dropped", "not lifted clear of the table", target, slip)
    done = "lift, transport and shake" if shake else "lift and transport"
    return trial.finish(True, "held", f"held after {done}", target, slip)


def place_jaws(world: PhysicsWorld, T_world_hand: np.ndarray, width: float) -> None:
    """Put the jaw hand at rest at ``T_world_hand`` (4, 4), its fingers ``width`` apart (m).

    Parameters
    ----------
    world : PhysicsWorld
        Its jaw hand's joints and servos are set, then a forward pass updates positions
        and contacts (no time passes).
    T_world_hand : (4, 4) float
        Hand (= parallel-jaw grasp) frame in the world, meters: x closing axis, z approach.
    width : float
        Opening between the fingers, meters (each finger's joint goes to
        ``(max_width - width) / 2``).
    """
    travel = 0.5 * (world.parallel_jaw.max_width - width)  # each finger's joint value
    teleport(world.data, world.ids.pj_hand, T_world_hand)
    for qpos, dof in zip(world.ids.pj_joints, world.ids.pj_finger_dofs, strict=True):
        world.data.qpos[qpos] = travel
        world.data.qvel[dof] = 0.0
    world.data.ctrl[list(world.ids.pj_servos)] = travel
    world._mujoco.mj_forward(world.model, world.data)


def _close(world: PhysicsWorld, trial: Trial, gripper) -> None:
    """Drive both fingers with the full force limit until they stop (bounded time)."""
    travel = 0.5 * (gripper.max_width - gripper.min_width)
    world.data.ctrl[list(world.ids.pj_servos)] = (
        travel + gripper.force_limit / tol.FINGER_SERVO_GAIN
    )
    dofs = list(world.ids.pj_finger_dofs)
    min_steps = int(np.ceil(tol.FINGER_MIN_CLOSE_TIME / world.timestep))
    max_steps = int(np.ceil(world.config.trial.close_time / world.timestep))
    calm = 0
    for i in range(max_steps):
        trial.move(trial.position)
        speed = np.abs(world.data.qvel[dofs]).max()
        calm = calm + 1 if speed < tol.FINGER_REST_SPEED else 0
        if i >= min_steps and calm >= tol.FINGER_REST_STEPS:
            return


def _miss_detail(world: PhysicsWorld, left: set[int], right: set[int]) -> str:
    if not left and not right:
        return "the jaws closed on nothing"
    names = {
        side: ", ".join(owner_name(world, i) for i in sorted(s)) or "nothing"
        for side, s in (("left", left), ("right", right))
    }
    return f"left finger touches {names['left']}, right finger {names['right']}"


def _checked_pose(T) -> np.ndarray:
    T = np.asarray(T, dtype=np.float64)
    if T.shape != (4, 4) or not bool(is_rigid_transform(T)):
        raise SimulationError(f"T_world_grasp must be a (4, 4) rigid transform, got {T}")
    return T
