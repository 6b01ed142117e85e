"""Suction grasp trials: approach until the cup touches, seal, attach, lift, transport.

The cup approaches the target point along the approach direction from ``approach_distance``
back. ``TrialConfig.suction_judge`` decides what happens from first touch on:

``"physics"`` (:mod:`dexnet.sim.suction_physics`)
    The simulated lip's contacts decide the seal, the vacuum acts as a force, and the object
    stays attached as long as the lip keeps touching it: independent of the analytic models
    that label the training data.
``"analytic"`` (below)
    The judge of the labels, kept for comparison.

The analytic judge: the simulator decides what the cup touches first;
:func:`dexnet.quality.suction_seal` decides geometrically whether a seal forms on that
object (thesis 7.2.1). A seal becomes a
weld between cup and object whose wrench is checked every step against the suction-ring
limits (thesis 7.2.2, :func:`dexnet.contacts.suction_ring.ring_constraints` with the cup's
``vacuum_force`` V and ``material_limit`` κ, and the object's μ); when a limit stays violated
for :data:`~dexnet.sim.tolerances.SUCTION_BREAK_STEPS` steps the seal breaks. As in the
Dex-Net 3.0 trials the object is lifted and transported, not shaken
(``TrialConfig.suction_shake``).
"""

from __future__ import annotations

import numpy as np

from dexnet.contacts.suction_ring import CONSTRAINT_NAMES, ring_constraints
from dexnet.geometry import invert_transform, rotation_to_quaternion
from dexnet.grasps import SuctionGrasp
from dexnet.sim import tolerances as tol
from dexnet.sim.contact_queries import owner_name
from dexnet.sim.errors import SimulationError
from dexnet.sim.hands import hand_pose
from dexnet.sim.outcome import GraspOutcome
from dexnet.sim.suction_physics import execute_physics, use_judge
from dexnet.sim.trials import approach_with_cup
from dexnet.sim.world import PhysicsWorld

__all__ = ["cup_frame", "execute_suction", "weld_wrench"]


def cup_frame(point: np.ndarray, approach: np.ndarray) -> np.ndarray:
    """(4, 4) ``T_world_cup``: origin at ``point``, z along ``approach`` (both world frame).

    x is the world x axis (or y when the approach is near x) made orthogonal to z.

    Parameters
    ----------
    point : (3,) float
        Target contact point, meters, world frame.
    approach : (3,) float
        Direction the cup moves in (into the surface), world frame; any nonzero length.

    Returns
    -------
    (4, 4) float64
        Rigid ``T_world_cup``, meters.

    Raises
    ------
    SimulationError
        ``approach`` is zero or not finite.
    """
    z = np.asarray(approach, dtype=np.float64)
    norm = np.linalg.norm(z)
    if not np.isfinite(norm) or norm < 1e-9:
        raise SimulationError(f"suction approach must be a nonzero vector, got {approach}")
    z = z / norm
    ref = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = ref - (ref @ z) * z
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    T[:3, 3] = point
    return T


def execute_suction(world: PhysicsWorld, point: np.ndarray, approach: np.ndarray) -> GraspOutcome:
    """Execute a suction grasp with the world's cup and judge it physically.

    Parameters
    ----------
    world : PhysicsWorld
    point : (3,) float
        Target contact point, meters, world frame.
    approach : (3,) float
        Direction the cup moves in (into the surface), world frame.

    Returns
    -------
    GraspOutcome
    """
    point = np.asarray(point, dtype=np.float64).reshape(3)
    T = cup_frame(point, approach)
    if world.config.trial.suction_judge == "physics":
        return execute_physics(world, T)
    use_judge(world, physics=False)
    return _execute_analytic(world, T)


def _execute_analytic(world: PhysicsWorld, T: np.ndarray) -> GraspOutcome:
    """The analytic judge: seal by :func:`quality.suction_seal`, a weld with ring limits."""
    from dexnet.quality import suction_seal

    cup, cfg = world.suction, world.config.trial
    point, v = T[:3, 3], T[:3, 2]
    trial, index = approach_with_cup(world, T)
    if isinstance(index, GraspOutcome):
        return index
    key = owner_name(world, index)
    T_obj_world = invert_transform(world.pose(key))
    grasp = SuctionGrasp(T_obj_world[:3, :3] @ point + T_obj_world[:3, 3], T_obj_world[:3, :3] @ v)
    seal = suction_seal(world.object(key), cup, grasp)
    if not seal:
        return trial.finish(False, "no_seal", f"on {key}: {seal.reason}", index)

    _attach(world, index, seal.center)
    trial.mark_heights()
    T_hand_obj = trial.relative_pose(index)
    A, b = ring_constraints(
        world.friction_coef(key), cup.radius, cup.vacuum_force, cup.material_limit
    )
    strikes = [0]

    def seal_holds():
        alpha = _contact_wrench(world, index, seal.center, seal.frame)
        violated = A @ alpha - b > tol.SUCTION_BREAK_SLACK
        strikes[0] = strikes[0] + 1 if violated.any() else 0
        if strikes[0] < tol.SUCTION_BREAK_STEPS:
            return None
        world.data.eq_active[world.ids.objects[index].weld] = 0
        names = ", ".join(CONSTRAINT_NAMES[i] for i in np.flatnonzero(violated))
        return f"violated {names}"

    failure = trial.carry(per_step=seal_holds, shake=cfg.suction_shake)
    slip = float(np.linalg.norm(trial.relative_pose(index)[:3, 3] - T_hand_obj[:3, 3]))
    if failure:
        phase, detail = failure
        return trial.finish(False, "seal_broke", f"{detail} during {phase}", index, slip)
    lifted = trial.lifted()
    if lifted - {index}:
        names = ", ".join(owner_name(world, i) for i in sorted(lifted))
        return trial.finish(False, "multiple_objects", f"lifted {names}", index, slip)
    if index not in lifted:
        return trial.finish(False, "dropped", "not lifted clear (caught on something)", index, slip)
    done = "lift, transport and shake" if cfg.suction_shake else "lift and transport"
    return trial.finish(True, "held", f"held after {done}", index, slip)


def _attach(world: PhysicsWorld, index: int, anchor_obj: np.ndarray) -> None:
    """Weld the cup to object ``index`` at its current relative pose.

    ``anchor_obj`` (3,) is the seal center in the object frame, where the weld acts.
    """
    key = owner_name(world, index)
    T_hand_obj = invert_transform(hand_pose(world.data, world.ids.suction_hand)) @ world.pose(key)
    weld = world.ids.objects[index].weld
    data = world.model.eq_data[weld]
    data[0:3] = anchor_obj  # the weld point in the object (body2) frame
    data[3:6] = T_hand_obj[:3, :3] @ anchor_obj + T_hand_obj[:3, 3]  # ... and in the hand frame
    data[6:10] = rotation_to_quaternion(T_hand_obj[:3, :3])
    data[10] = 1.0
    world.data.eq_active[weld] = 1
    world._set_cup_collisions(False)  # the weld now carries the whole cup wrench


def weld_wrench(world: PhysicsWorld, index: int) -> tuple[np.ndarray, np.ndarray]:
    """Force and torque the suction weld applies to object ``index`` now.

    Parameters
    ----------
    world : PhysicsWorld
        Its constraint forces of the last step.
    index : int
        Object index (owner code ≥ 0) whose weld is read.

    Returns
    -------
    force : (3,) float64
        Newtons, world frame.
    torque : (3,) float64
        N·m about the object frame origin, world frame. Both zero when the weld is not
        active.
    """
    mj, model, data = world._mujoco, world.model, world.data
    ids = world.ids.objects[index]
    rows = np.flatnonzero(
        (data.efc_type[: data.nefc] == mj.mjtConstraint.mjCNSTR_EQUALITY)
        & (data.efc_id[: data.nefc] == ids.weld)
    )
    if rows.size == 0:
        return np.zeros(3), np.zeros(3)
    forces = np.zeros(data.nefc)
    forces[rows] = data.efc_force[rows]
    generalized = np.zeros(model.nv)
    mj.mj_mulJacTVec(model, data, generalized, forces)
    force = generalized[ids.dof : ids.dof + 3]
    torque_local = generalized[ids.dof + 3 : ids.dof + 6]  # free-joint rotation dofs: body axes
    R = world.pose(owner_name(world, index))[:3, :3]
    return force.copy(), R @ torque_local


def _contact_wrench(world, index, center_obj, frame_obj) -> np.ndarray:
    """(6,) wrench the cup applies, about the seal center, in the contact frame (7.2.2)."""
    force, torque_origin = weld_wrench(world, index)
    T = world.pose(owner_name(world, index))
    center = T[:3, :3] @ center_obj + T[:3, 3]
    torque = torque_origin + np.cross(T[:3, 3] - center, force)
    R = T[:3, :3] @ frame_obj
    return np.concatenate([R.T @ force, R.T @ torque])
