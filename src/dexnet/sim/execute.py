"""Run a grasp given as a ``ParallelJawGrasp`` or ``SuctionGrasp`` in an object's frame.

The two trials take world-frame arguments (:func:`~dexnet.sim.execute_parallel_jaw`: a grasp
pose and width; :func:`~dexnet.sim.execute_suction`: a point and an approach); this module
maps a grasp from an object frame into the world and picks the trial by the grasp's type.
"""

from __future__ import annotations

import numpy as np

from dexnet.grasps import ParallelJawGrasp, SuctionGrasp
from dexnet.sim.errors import SimulationError
from dexnet.sim.jaw_trial import execute_parallel_jaw
from dexnet.sim.outcome import GraspOutcome
from dexnet.sim.suction_trial import execute_suction
from dexnet.sim.world import PhysicsWorld

__all__ = ["execute_grasp"]


def execute_grasp(
    world: PhysicsWorld, grasp: ParallelJawGrasp | SuctionGrasp, key: str | None = None
) -> GraspOutcome:
    """Run a grasp trial with the gripper that matches the grasp's type.

    Parameters
    ----------
    world : PhysicsWorld
    grasp : ParallelJawGrasp or SuctionGrasp
        In ``key``'s object frame at its current pose, or in the world frame when ``key`` is
        None.
    key : str, optional
        Object whose frame the grasp is given in.

    Returns
    -------
    GraspOutcome

    Raises
    ------
    SimulationError
        ``grasp`` is neither kind of grasp.
    """
    T = np.eye(4) if key is None else world.pose(key)
    if isinstance(grasp, ParallelJawGrasp):
        return execute_parallel_jaw(world, T @ grasp.T_obj_grasp, grasp.width)
    if isinstance(grasp, SuctionGrasp):
        point = T[:3, :3] @ grasp.point + T[:3, 3]
        return execute_suction(world, point, T[:3, :3] @ grasp.approach)
    raise SimulationError(
        f"cannot execute a {type(grasp).__name__}; expected a ParallelJawGrasp or SuctionGrasp"
    )
