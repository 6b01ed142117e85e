"""Judging a planned grasp on the true object: analytically (robust quality) and in physics.

Analytic success (the Dex-Net 2.0/3.0 benchmark labels):

- parallel jaw: the approach of the gripper is collision-free (object and table) and the
  robust Ferrari-Canny quality exceeds ``fc_threshold`` (0.002);
- suction: a seal forms and the robust wrench resistance exceeds ``rwr_threshold`` (0.5).

Physics success: :class:`dexnet.sim.PhysicsWorld` executes the grasp (approach, close or
seal, lift, transport, shake) and the object is still held.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dexnet.bench.settings import BENCH_SUCTION_QUALITY
from dexnet.geometry import invert_transform

__all__ = ["AnalyticVerdict", "BenchPlan", "judge_analytic", "judge_physics"]

#: Robust Ferrari-Canny above this is an analytic parallel-jaw success [thesis 4.4].
FC_THRESHOLD = 0.002
#: Robust wrench resistance above this is an analytic suction success [thesis 7.7.4].
RWR_THRESHOLD = 0.5


@dataclass(frozen=True)
class BenchPlan:
    """A grasp chosen by a benchmarked policy (a policy's GraspAction or the oracle's pick).

    Attributes
    ----------
    kind : str
        ``"parallel_jaw"`` or ``"suction"``.
    pose : (4, 4) float64 or None
        ``T_camera_grasp`` (DESIGN.md section 3); None when nothing was planned.
    q : float or None
        Predicted success probability (None: the policy gives none).
    width_m : float or None
        Jaw opening, meters (parallel jaw).
    declined : bool
        The policy declined (or found no grasp): counted as a failure.
    planning_time : float
        Wall seconds of planning.
    """

    kind: str
    pose: np.ndarray | None
    q: float | None
    width_m: float | None = None
    declined: bool = False
    planning_time: float = 0.0

    @classmethod
    def from_action(cls, action, planning_time: float) -> BenchPlan:
        """Wrap a :class:`dexnet.policy.GraspAction`.

        Parameters
        ----------
        action : dexnet.policy.GraspAction
            Its ``kind``, ``pose`` (``T_camera_grasp`` (4, 4), meters; copied as float64),
            ``q``, ``width_m`` (meters) and ``declined``.
        planning_time : float
            Wall seconds of planning.

        Returns
        -------
        BenchPlan
        """
        return cls(
            kind=action.kind,
            pose=np.asarray(action.pose, dtype=np.float64),
            q=None if action.q is None else float(action.q),
            width_m=action.width_m,
            declined=bool(action.declined),
            planning_time=planning_time,
        )


@dataclass(frozen=True)
class AnalyticVerdict:
    """Analytic judgement of one grasp on the true mesh.

    Attributes
    ----------
    success : bool
        Collision-free (seal for suction) and robust quality above threshold.
    robust : bool
        Robust quality above threshold, ignoring collisions (the "robust grasp rate").
    quality : float
        Robust Ferrari-Canny (parallel jaw) or robust wrench resistance (suction).
    reason : str
        ``"ok"``, ``"collision"``, ``"no_seal"`` or ``"low_quality"``.
    """

    success: bool
    robust: bool
    quality: float
    reason: str


def grasp_in_object(plan: BenchPlan, T_world_camera: np.ndarray, T_world_obj: np.ndarray):
    """``T_obj_grasp`` of a plan (camera frame) for an object at ``T_world_obj``.

    Parameters
    ----------
    plan : BenchPlan
        With a ``pose`` (``T_camera_grasp`` (4, 4) float64, meters).
    T_world_camera : (4, 4) float64
        Camera pose in the world (world = table frame, z up), meters.
    T_world_obj : (4, 4) float64
        Object pose in the world, meters.

    Returns
    -------
    (4, 4) float64
        ``T_obj_grasp = inv(T_world_obj) @ T_world_camera @ T_camera_grasp``, meters.
    """
    return invert_transform(T_world_obj) @ T_world_camera @ plan.pose


def judge_analytic(
    plan: BenchPlan,
    obj,
    T_world_obj: np.ndarray,
    T_world_camera: np.ndarray,
    rng: np.random.Generator,
    parallel_jaw,
    suction,
    checker=None,
) -> AnalyticVerdict:
    """Judge a plan on the true mesh at its true pose (see the module docstring).

    Parameters
    ----------
    plan : BenchPlan
        Not declined, with a pose.
    obj : GraspableObject
    T_world_obj, T_world_camera : (4, 4) float
        True object pose and camera pose (world = table frame, z up).
    rng : numpy.random.Generator
        Perturbations of the robust quality.
    parallel_jaw : ParallelJawGripper
    suction : SuctionGripper
    checker : GripperCollisionChecker, optional
        Of ``parallel_jaw`` against ``obj.mesh`` (built when not given).

    Returns
    -------
    AnalyticVerdict
    """
    from dexnet import quality
    from dexnet.grasps import ParallelJawGrasp, SuctionGrasp
    from dexnet.grippers import GripperCollisionChecker

    T = grasp_in_object(plan, T_world_camera, T_world_obj)
    down = T_world_obj[:3, :3].T @ np.array([0.0, 0.0, -1.0])
    if plan.kind == "suction":
        grasp = SuctionGrasp(T[:3, 3], T[:3, 2] / np.linalg.norm(T[:3, 2]))
        result = quality.robust_suction(
            obj, suction, [grasp], BENCH_SUCTION_QUALITY, rng=rng, down=down
        )
        value = float(result.mean[0])
        robust = value > RWR_THRESHOLD
        if not quality.suction_seal(obj, suction, grasp).sealed:
            return AnalyticVerdict(False, robust, value, "no_seal")
        return AnalyticVerdict(robust, robust, value, "ok" if robust else "low_quality")
    width = parallel_jaw.max_width if plan.width_m is None else float(plan.width_m)
    width = min(max(width, parallel_jaw.min_width), parallel_jaw.max_width)
    grasp = ParallelJawGrasp.from_frame(T, width)
    value = float(quality.robust("ferrari_canny", obj, [grasp], parallel_jaw, rng=rng).mean[0])
    robust = value > FC_THRESHOLD
    checker = checker or GripperCollisionChecker(parallel_jaw, obj.mesh)
    T_exec = grasp.T_obj_grasp
    hit = bool(checker.collides(T_exec, width)[0]) or bool(
        checker.table_collides(T_exec, T_world_obj, width)[0]
    )
    if hit:
        return AnalyticVerdict(False, robust, value, "collision")
    return AnalyticVerdict(robust, robust, value, "ok" if robust else "low_quality")


def judge_physics(world, plan: BenchPlan, T_world_camera: np.ndarray):
    """Execute a plan in ``world`` (world frame) and return the :class:`GraspOutcome`.

    Parameters
    ----------
    world : dexnet.sim.PhysicsWorld
        The scene; changed in place by the trial (the caller settles or restores it).
    plan : BenchPlan
        With a ``pose`` (``T_camera_grasp`` (4, 4) float64, meters); a jaw opening
        ``width_m`` (meters; None: the maximum) is clipped to the gripper's range.
    T_world_camera : (4, 4) float64
        Camera pose in the world (world = table frame, z up), meters.

    Returns
    -------
    dexnet.sim.GraspOutcome
        Suction: the cup at the grasp origin along its z axis; parallel jaw: the jaws at
        ``T_world_grasp = T_world_camera @ T_camera_grasp``.
    """
    from dexnet.sim import execute_parallel_jaw, execute_suction

    T_world_grasp = T_world_camera @ plan.pose
    if plan.kind == "suction":
        approach = T_world_grasp[:3, 2] / np.linalg.norm(T_world_grasp[:3, 2])
        return execute_suction(world, T_world_grasp[:3, 3], approach)
    gripper = world.parallel_jaw
    width = gripper.max_width if plan.width_m is None else float(plan.width_m)
    width = min(max(width, gripper.min_width), gripper.max_width)
    return execute_parallel_jaw(world, T_world_grasp, width)
