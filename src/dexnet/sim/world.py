"""The physics world: a table (z = 0), an optional bin, objects and two kinematic grippers.

The world is the base layer of :mod:`dexnet.sim`: it holds the MuJoCo model and state and
knows nothing of tasks. Grasp trials (:mod:`~dexnet.sim.jaw_trial`,
:mod:`~dexnet.sim.suction_trial`, :mod:`~dexnet.sim.execute`) and heaps
(:mod:`~dexnet.sim.heap`) are functions that take a world.

World frame: z up, table plane z = 0 (DESIGN.md section 3). Each object's body frame is its
object frame, so ``T_world_obj`` maps ``GraspableObject.mesh`` coordinates into the world.
Objects added but not in the world are parked (far away, no collisions, no gravity). The
engine is MuJoCo (why: :mod:`dexnet.sim`); a world recompiles only when objects are added,
keeping its state.

>>> world = PhysicsWorld()
>>> key = world.add_object(obj)
>>> world.place_object(key, T_world_obj); world.settle()
>>> outcome = dexnet.sim.execute_parallel_jaw(world, T_world_grasp)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from dexnet.errors import UnknownNameError
from dexnet.geometry import is_rigid_transform, quaternion_to_rotation, rotation_to_quaternion
from dexnet.grippers import ParallelJawGripper, SuctionGripper
from dexnet.objects import GraspableObject
from dexnet.sim import mjspec, model_ids
from dexnet.sim import tolerances as tol
from dexnet.sim.config import BinConfig, SimConfig
from dexnet.sim.decompose import CollisionShape, collision_shape
from dexnet.sim.errors import SimulationError
from dexnet.sim.hands import teleport
from dexnet.sim.settle import SettleResult, at_rest

__all__ = ["PhysicsWorld", "WorldState"]


@dataclass(frozen=True)
class WorldState:
    """A snapshot for :meth:`PhysicsWorld.restore` (valid while no object is added)."""

    physics: np.ndarray
    in_world: tuple[bool, ...]


@dataclass(eq=False)
class _Entry:
    key: str
    obj: GraspableObject
    index: int
    mass: float
    friction_coef: float
    shape: CollisionShape
    in_world: bool = False


class PhysicsWorld:
    """A MuJoCo scene for grasp trials and heaps; deterministic and headless.

    Parameters
    ----------
    config : SimConfig, optional
        Physics, decomposition, settling, heap and trial settings (thesis defaults).
    bin : BinConfig or bool, optional
        Bin walls on the table (``True``: :class:`BinConfig` defaults, the geometry of
        ``dexnet.render.scene.bin_walls()``); None or False: no bin.
    parallel_jaw : ParallelJawGripper, optional
        Defaults to the YuMi.
    suction : SuctionGripper, optional
        Defaults to the Dex-Net 3.0 cup.
    """

    def __init__(
        self,
        config: SimConfig | None = None,
        *,
        bin: BinConfig | bool | None = None,
        parallel_jaw: ParallelJawGripper | None = None,
        suction: SuctionGripper | None = None,
    ):
        self.config = config or SimConfig()
        self.bin = BinConfig() if bin is True else (bin or None)
        self.parallel_jaw = parallel_jaw or ParallelJawGripper.yumi()
        self.suction = suction or SuctionGripper()
        self._mujoco = mjspec.import_mujoco()
        physics = self.config.physics
        self._spec = mjspec.new_spec(physics)
        mjspec.add_table(self._spec, physics)
        if self.bin is not None:
            mjspec.add_bin(self._spec, self.bin, physics)
        mjspec.add_parallel_jaw(self._spec, self.parallel_jaw, physics)
        mjspec.add_suction(self._spec, self.suction, physics)
        self._entries: dict[str, _Entry] = {}
        self.model = self._spec.compile()
        self.data = self._mujoco.MjData(self.model)
        self.ids = model_ids.resolve(self._mujoco, self.model, 0)
        self._reset_hands()
        self._mujoco.mj_forward(self.model, self.data)

    # ------------------------------------------------------------------ objects
    def add_object(
        self,
        obj: GraspableObject,
        key: str | None = None,
        *,
        mass: float | None = None,
        friction_coef: float | None = None,
    ) -> str:
        """Add ``obj`` (parked, not yet in the world) and return its key.

        Parameters
        ----------
        obj : GraspableObject
            Mesh and mass properties in the object frame.
        key : str, optional
            Defaults to ``obj.key``; must be new to this world.
        mass : float, optional
            Kilograms; the inertia is scaled to match. Defaults to
            ``PhysicsConfig.object_mass`` (0.25 kg), or ``obj.mass`` when that is None.
        friction_coef : float, optional
            μ of this object's contacts with the grippers and the table (default
            ``PhysicsConfig.friction_coef``); between two objects the larger μ applies.
        """
        key = self._add_to_spec(obj, key, mass, friction_coef)
        self._recompile()
        return key

    def add_objects(self, objects: Sequence[GraspableObject]) -> list[str]:
        """Add several objects with one recompile; repeated keys get ``#1``, ``#2``, ..."""
        keys = []
        for obj in objects:
            key, n = obj.key, 0
            while key in self._entries:
                n += 1
                key = f"{obj.key}#{n}"
            keys.append(self._add_to_spec(obj, key, None, None))
        self._recompile()
        return keys

    def place_object(self, key: str | GraspableObject, T_world_obj: np.ndarray) -> str:
        """Put an object (added first if it is a new GraspableObject) at rest at a pose.

        Parameters
        ----------
        key : str or GraspableObject
        T_world_obj : (4, 4) float
            Object frame in the world.

        Returns
        -------
        str
            The object's key.
        """
        if isinstance(key, GraspableObject):
            key = key.key if key.key in self._entries else self.add_object(key)
        entry = self._entry(key)
        T = np.asarray(T_world_obj, dtype=np.float64)
        if T.shape != (4, 4) or not bool(is_rigid_transform(T)):
            raise SimulationError(f"{key}: T_world_obj must be a (4, 4) rigid transform, got {T}")
        entry.in_world = True
        self._set_pose(entry, T)
        return key

    def remove_object(self, key: str) -> None:
        """Take an object out of the world (parked; ``place_object`` brings it back)."""
        entry = self._entry(key)
        entry.in_world = False
        self._set_pose(entry, _park_pose(entry.index))

    @property
    def keys(self) -> list[str]:
        """Keys of the objects in the world, in the order they were added."""
        return [k for k, e in self._entries.items() if e.in_world]

    @property
    def added_keys(self) -> list[str]:
        """Keys of every object added (in the world or parked); index = owner code."""
        return list(self._entries)

    def object(self, key: str) -> GraspableObject:
        """The GraspableObject added under ``key``."""
        return self._entry(key).obj

    def collision_shape(self, key: str) -> CollisionShape:
        """Convex parts used for ``key`` and why (hull or CoACD)."""
        return self._entry(key).shape

    def object_mass(self, key: str) -> float:
        """The object's mass in the physics world, kg."""
        return self._entry(key).mass

    def friction_coef(self, key: str) -> float:
        """μ of the object's contacts."""
        return self._entry(key).friction_coef

    def pose(self, key: str) -> np.ndarray:
        """(4, 4) float64 ``T_world_obj`` of one object."""
        ids = self.ids.objects[self._entry(key).index]
        q = self.data.qpos[ids.qpos : ids.qpos + 7]
        T = np.eye(4)
        T[:3, :3] = quaternion_to_rotation(q[3:])
        T[:3, 3] = q[:3]
        return T

    def poses(self) -> dict[str, np.ndarray]:
        """``{key: (4, 4) T_world_obj}`` of the objects in the world (for rendering)."""
        return {key: self.pose(key) for key in self.keys}

    # ------------------------------------------------------------------ stepping
    @property
    def sim_time(self) -> float:
        """Simulated seconds since the world was created."""
        return float(self.data.time)

    @property
    def timestep(self) -> float:
        """Seconds per step."""
        return float(self.model.opt.timestep)

    def step(self, n: int = 1) -> None:
        """Advance ``n`` steps.

        Raises
        ------
        SimulationError
            The state became NaN (the engine diverged).
        """
        mj_step, model, data = self._mujoco.mj_step, self.model, self.data
        for _ in range(n):
            mj_step(model, data)
        if not np.isfinite(data.qpos).all():
            raise SimulationError(f"simulation diverged at t = {data.time:.3f} s (NaN state)")

    def settle(self, max_time: float | None = None) -> SettleResult:
        """Step until no object moves more than ``SettleConfig`` allows within a window.

        Poses are compared a window apart (:func:`dexnet.sim.settle.at_rest`, which says why).

        Parameters
        ----------
        max_time : float, optional
            Bound on simulated seconds (default ``SettleConfig.max_time``).
        """
        cfg = self.config.settle
        window = max(1, round(cfg.window / self.timestep))
        windows = max(1, int(np.ceil((max_time or cfg.max_time) / cfg.window)))
        before = self.pose_array()
        for i in range(1, windows + 1):
            self.step(window)
            after = self.pose_array()
            if at_rest(before, after, cfg):
                return SettleResult(True, i * window, i * window * self.timestep)
            before = after
        return SettleResult(False, windows * window, windows * window * self.timestep)

    def pose_array(self) -> np.ndarray:
        """(n, 7) float64 position (m) and quaternion (w, x, y, z) of each object in the world."""
        rows = [self.ids.objects[e.index].qpos for e in self._entries.values() if e.in_world]
        if not rows:
            return np.zeros((0, 7))
        return self.data.qpos[np.array(rows)[:, None] + np.arange(7)].copy()

    # ------------------------------------------------------------------ snapshots
    def snapshot(self) -> WorldState:
        """The full simulation state (objects, grippers, time, solver warm start)."""
        sig = self._mujoco.mjtState.mjSTATE_INTEGRATION
        state = np.empty(self._mujoco.mj_stateSize(self.model, sig))
        self._mujoco.mj_getState(self.model, self.data, state, sig)
        return WorldState(state, tuple(e.in_world for e in self._entries.values()))

    def restore(self, state: WorldState) -> None:
        """Return exactly to a snapshot taken since the last ``add_object``.

        Raises
        ------
        SimulationError
            Objects were added after the snapshot.
        """
        if len(state.in_world) != len(self._entries):
            raise SimulationError(
                f"snapshot has {len(state.in_world)} objects, the world {len(self._entries)}: "
                "take snapshots after adding every object"
            )
        sig = self._mujoco.mjtState.mjSTATE_INTEGRATION
        self._mujoco.mj_setState(self.model, self.data, state.physics, sig)
        for entry, flag in zip(self._entries.values(), state.in_world, strict=True):
            entry.in_world = flag
            self._apply_flags(entry)
        self._set_cup_collisions(True)
        self._mujoco.mj_forward(self.model, self.data)

    # ------------------------------------------------------------------ rendering
    def bin_mesh(self):
        """The bin walls as a trimesh (``render.scene.bin_walls``), or None without a bin."""
        return None if self.bin is None else mjspec.bin_mesh(self.bin)

    def scene(self):
        """A ``dexnet.render.Scene`` of the objects at their current poses, with the bin."""
        from dexnet.render.scene import Scene, SceneObject

        objects = tuple(
            SceneObject(self.object(k).mesh, T, name=k) for k, T in self.poses().items()
        )
        return Scene(objects=objects, table=True, bin=self.bin_mesh())

    # ------------------------------------------------------------------ internals
    def _add_to_spec(self, obj, key, mass, friction_coef) -> str:
        key = obj.key if key is None else key
        if key in self._entries:
            raise SimulationError(f"object {key!r} is already in this world; pass another key")
        if mass is None:
            mass = self.config.physics.object_mass
        mass = obj.mass if mass is None else float(mass)
        if not mass > 0:
            raise SimulationError(f"{key}: mass must be positive, got {mass}")
        mu = self.config.physics.friction_coef if friction_coef is None else float(friction_coef)
        com = obj.mass_properties.center_of_mass
        shape = collision_shape(obj.mesh, self.config.decomposition)
        index = len(self._entries)
        inertia = obj.mass_properties.inertia * (mass / obj.mass)
        parts = mjspec.add_object(
            self._spec,
            index,
            shape.parts,
            mass,
            com,
            inertia,
            mu,
            self.config.physics,
            _park(index),
        )
        if parts == 0:
            raise SimulationError(f"{key}: no convex part has volume; the mesh is flat")
        self._entries[key] = _Entry(key, obj, index, mass, mu, shape)
        return key

    def _recompile(self) -> None:
        self.model, self.data = self._spec.recompile(self.model, self.data)
        self.ids = model_ids.resolve(self._mujoco, self.model, len(self._entries))
        for entry in self._entries.values():  # runtime model edits do not survive a compile
            self._apply_flags(entry)

    def _entry(self, key: str) -> _Entry:
        try:
            return self._entries[key]
        except KeyError:
            known = ", ".join(self._entries) or "none"
            raise UnknownNameError(f"no object {key!r} in this world (objects: {known})") from None

    def _set_pose(self, entry: _Entry, T: np.ndarray) -> None:
        ids = self.ids.objects[entry.index]
        self.data.qpos[ids.qpos : ids.qpos + 3] = T[:3, 3]
        self.data.qpos[ids.qpos + 3 : ids.qpos + 7] = rotation_to_quaternion(T[:3, :3])
        self.data.qvel[ids.dof : ids.dof + 6] = 0.0
        self._apply_flags(entry)

    def _apply_flags(self, entry: _Entry) -> None:
        """Model fields that follow ``in_world``: collisions and gravity compensation."""
        ids = self.ids.objects[entry.index]
        on = 1 if entry.in_world else 0
        self.model.geom_contype[ids.geoms] = on
        self.model.geom_conaffinity[ids.geoms] = on
        self.model.body_gravcomp[ids.body] = 0.0 if entry.in_world else 1.0

    def _set_cup_collisions(self, on: bool) -> None:
        self.model.geom_contype[self.ids.cup_geom] = int(on)
        self.model.geom_conaffinity[self.ids.cup_geom] = int(on)

    def _reset_hands(self) -> None:
        """Park both hands, open the jaws, detach suction (between trials)."""
        ids = self.ids
        teleport(self.data, ids.pj_hand, _park_pose(-1))
        teleport(self.data, ids.suction_hand, _park_pose(-2))
        self.data.qpos[list(ids.pj_joints)] = 0.0
        self.data.qvel[list(ids.pj_finger_dofs)] = 0.0
        self.data.ctrl[list(ids.pj_servos)] = 0.0
        for body in ids.objects:
            self.data.eq_active[body.weld] = 0
        self._set_cup_collisions(True)


def _park(index: int) -> np.ndarray:
    """Parking position of object ``index`` (hands use -1 and -2), meters."""
    return np.array([tol.PARK_SPACING * (index + 3), 0.0, tol.PARK_HEIGHT])


def _park_pose(index: int) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = _park(index)
    return T
