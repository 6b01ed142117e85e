"""Physics simulation: tabletop and bin scenes, grasp trials judged by physics (MuJoCo).

>>> world = dexnet.sim.PhysicsWorld()                         # table at z = 0
>>> world.place_object(obj, T_world_obj); world.settle()
>>> outcome = dexnet.sim.execute_parallel_jaw(world, T_world_grasp)  # GraspOutcome(success, ...)
>>> world, poses = dexnet.sim.drop_heap(objects, rng)         # heap in a bin [thesis 5.3.5]
>>> outcome = dexnet.sim.execute_suction(world, point, approach)     # world frame
>>> outcome = dexnet.sim.execute_grasp(world, grasp, key)     # a grasp in an object's frame
>>> dexnet.sim.redrop_escaped(world, rng)
>>> depth, mask = dexnet.render.render(world.scene(), camera)

Layers, bottom up (nothing imports a layer above it; ``tests/sim/test_imports.py`` checks):
configs, ids, tolerances, errors and outcomes; the world (:mod:`~dexnet.sim.world`, built by
:mod:`~dexnet.sim.mjspec`, settling by :mod:`~dexnet.sim.settle`); queries and motions on a
world (:mod:`~dexnet.sim.contact_queries`, :mod:`~dexnet.sim.hands`); the tasks that take a world
(:mod:`~dexnet.sim.trials`, :mod:`~dexnet.sim.jaw_trial`, :mod:`~dexnet.sim.suction_trial`,
:mod:`~dexnet.sim.execute`, :mod:`~dexnet.sim.heap`).

Engine: MuJoCo. Measured against pybullet 3.2.7 on the same task (a 1 kg, 3 cm bar squeezed
with 20 N per finger at μ 0.5, lifted 0.15 m, carried, shaken): MuJoCo with elliptic friction
cones holds it (0.26 mm/s creep) and runs a 3 s trial in ~0.1 s; pybullet lost it during the
lift with position- or velocity-controlled fingers, friction anchors and 50-200 solver
iterations. MuJoCo is also actively maintained, deterministic, and has multi-point convex
mesh contacts and readable constraint forces (for the suction seal). Non-convex objects are
decomposed with CoACD and cached on disk (:mod:`dexnet.sim.decompose`). Frames follow
DESIGN.md section 3. ``import dexnet.sim`` does not import MuJoCo; building a world does.
"""

from __future__ import annotations

from dexnet.sim.config import (
    BinConfig,
    DecompositionConfig,
    HeapConfig,
    PhysicsConfig,
    SettleConfig,
    SimConfig,
    TrialConfig,
)
from dexnet.sim.decompose import CollisionShape, collision_shape
from dexnet.sim.errors import PhysicsUnavailableError, SimulationError
from dexnet.sim.execute import execute_grasp
from dexnet.sim.heap import (
    bin_scale,
    drop_heap,
    drop_objects,
    escaped,
    picked_by_scale,
    redrop_escaped,
)
from dexnet.sim.jaw_trial import execute_parallel_jaw
from dexnet.sim.outcome import REASONS, GraspOutcome
from dexnet.sim.settle import SettleResult
from dexnet.sim.suction_trial import execute_suction
from dexnet.sim.world import PhysicsWorld, WorldState

__all__ = [
    "REASONS",
    "BinConfig",
    "CollisionShape",
    "DecompositionConfig",
    "GraspOutcome",
    "HeapConfig",
    "PhysicsConfig",
    "PhysicsUnavailableError",
    "PhysicsWorld",
    "SettleConfig",
    "SettleResult",
    "SimConfig",
    "SimulationError",
    "TrialConfig",
    "WorldState",
    "bin_scale",
    "collision_shape",
    "drop_heap",
    "drop_objects",
    "escaped",
    "execute_grasp",
    "execute_parallel_jaw",
    "execute_suction",
    "picked_by_scale",
    "redrop_escaped",
]
