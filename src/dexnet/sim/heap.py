"""Heaps for bin picking (Dex-Net 2.1, thesis 5.1.1 and 5.3.5).

Objects are released one by one from a fixed height above a uniformly random point of
``xy_range``² with a uniformly random orientation, ``drop_interval`` apart, and the world then
runs until everything rests. An object that ends outside the workspace is re-dropped: with a
bin, outside the bin's inner rectangle; without one, farther than W from the world z axis.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence

import numpy as np

from dexnet.geometry import make_transform, random_rotation
from dexnet.objects import GraspableObject
from dexnet.sim import tolerances as tol
from dexnet.sim.config import SimConfig
from dexnet.sim.contact_queries import contacts
from dexnet.sim.world import PhysicsWorld

__all__ = [
    "BIN_SCALE_SIGMA",
    "BIN_SCALE_THRESHOLD",
    "bin_scale",
    "drop_heap",
    "drop_objects",
    "escaped",
    "picked_by_scale",
    "redrop_escaped",
]

#: Noise of the bin's scale, kg (σ of a reading; a 0.5 g load cell).
BIN_SCALE_SIGMA = 0.0005
#: A pick is observed when the bin got lighter by more than this, kg (4 σ).
BIN_SCALE_THRESHOLD = 0.002

log = logging.getLogger(__name__)

_MAX_RAISES = 10  # a release pose is raised at most this many lift steps


def drop_objects(world: PhysicsWorld, keys: Sequence[str], rng: np.random.Generator) -> None:
    """Release ``keys`` one by one at random poses ``drop_interval`` apart, then settle.

    Each object is placed at ``drop_height`` (raised by ``lift_step`` while it overlaps
    something, at most 10 placements) above a uniform point of ``xy_range``² with a uniform
    rotation (settings: ``world.config.heap``).

    Parameters
    ----------
    world : PhysicsWorld
        The world; the objects must already be added to it. Changed in place.
    keys : sequence of str
        Object keys, released in this order.
    rng : numpy.random.Generator
        Release positions (x, y, meters, world frame) and orientations.
    """
    cfg = world.config.heap
    interval = round(cfg.drop_interval / world.timestep)
    for key in keys:
        x, y = rng.uniform(*cfg.xy_range, size=2)
        rotation = random_rotation(rng)
        height = cfg.drop_height
        for _ in range(_MAX_RAISES):
            world.place_object(key, make_transform(rotation, [x, y, height]))
            if not _overlaps(world, key):
                break
            height += cfg.lift_step
        world.step(interval)
    world.settle()


def escaped(world: PhysicsWorld) -> list[str]:
    """Keys of objects outside the workspace (bin interior, or radius W without a bin)."""
    out = []
    for key, T in world.poses().items():
        x, y = T[0, 3], T[1, 3]
        if world.bin is not None:
            (lx, ly), (cx, cy) = world.bin.inner_size, world.bin.center
            outside = abs(x - cx) > 0.5 * lx or abs(y - cy) > 0.5 * ly
        else:
            outside = np.hypot(x, y) > world.config.heap.workspace_radius
        if outside:
            out.append(key)
    return out


def bin_scale(world: PhysicsWorld, rng: np.random.Generator | None = None) -> float:
    """What a scale under the bin reads: the mass of the objects inside it, kg.

    With ``rng``, the reading has Gaussian noise of σ :data:`BIN_SCALE_SIGMA`. This is the
    failure detector a robot has without the simulator's ground truth [8.4.10].

    Parameters
    ----------
    world : PhysicsWorld
        Its objects in the world that have not :func:`escaped`.
    rng : numpy.random.Generator, optional
        Noise of the reading (None: exact).

    Returns
    -------
    float
        Total mass, kilograms.
    """
    out = set(escaped(world))
    total = sum(world.object_mass(k) for k in world.keys if k not in out)
    if rng is not None:
        total += float(rng.normal(0.0, BIN_SCALE_SIGMA))
    return float(total)


def picked_by_scale(before: float, after: float) -> bool:
    """Whether two :func:`bin_scale` readings show an object taken out of the bin.

    Parameters
    ----------
    before, after : float
        Scale readings before and after an attempt, kilograms.

    Returns
    -------
    bool
        The bin got lighter by more than :data:`BIN_SCALE_THRESHOLD`.
    """
    return before - after > BIN_SCALE_THRESHOLD


def redrop_escaped(world: PhysicsWorld, rng: np.random.Generator) -> list[str]:
    """Re-drop escaped objects (up to ``max_redrops`` rounds); remove any still outside.

    Parameters
    ----------
    world : PhysicsWorld
        Changed in place (``world.config.heap`` gives ``max_redrops`` and the drop).
    rng : numpy.random.Generator
        Release poses of the re-drops (:func:`drop_objects`).

    Returns
    -------
    list of str
        Keys that were re-dropped (each once even if dropped in several rounds).
    """
    dropped: list[str] = []
    for _ in range(world.config.heap.max_redrops):
        out = escaped(world)
        if not out:
            return dropped
        drop_objects(world, out, rng)
        dropped += [k for k in out if k not in dropped]
    for key in escaped(world):
        log.info("%s left the workspace %d times; removed", key, world.config.heap.max_redrops)
        world.remove_object(key)
    return dropped


def drop_heap(
    objects: Sequence[GraspableObject],
    rng: np.random.Generator,
    bin: bool = True,
    config: SimConfig | None = None,
    world: PhysicsWorld | None = None,
) -> tuple[PhysicsWorld, dict[str, np.ndarray]]:
    """Drop ``objects`` into a (new) world and let them settle (thesis 5.3.5).

    Parameters
    ----------
    objects : sequence of GraspableObject
        Added under their keys (repeated keys get ``#1``, ``#2`` suffixes).
    rng : numpy.random.Generator
        Release positions and orientations.
    bin : bool
        Build the world with the default bin (ignored when ``world`` is given).
    config : SimConfig, optional
    world : PhysicsWorld, optional
        Drop into this world instead of a new one.

    Returns
    -------
    world : PhysicsWorld
    poses : dict of str to (4, 4) float64
        ``T_world_obj`` of every object in the world after settling.
    """
    world = world or PhysicsWorld(config, bin=bin)
    keys = world.add_objects(objects)
    drop_objects(world, keys, rng)
    redrop_escaped(world, rng)
    return world, world.poses()


def _overlaps(world: PhysicsWorld, key: str) -> bool:
    """Whether ``key`` penetrates anything at its current pose."""
    world._mujoco.mj_forward(world.model, world.data)
    index = world._entry(key).index
    return any(
        depth > tol.COLLISION_DEPTH
        for (a, b), depth in zip(*contacts(world), strict=True)
        if index in (a, b)
    )
