"""Full-state supervisor for a heap in a bin: the best robust grasp on the objects on top.

Like :func:`dexnet.bench.oracle.plan_oracle` (whose candidate functions it filters further)
it sees the true meshes and poses (thesis 5.2, 8.3). It takes the ``max_objects`` objects
whose highest point is highest (the ones on top), samples grasps on each for one gripper or
for both (``kind="composite"``), keeps those whose gripper clears everything in the bin
(approximately: the parallel-jaw collision boxes, or the suction housing, checked against the
grasped object, every other object's mesh at its pose, the bin walls and the table plane;
the jaws and the housing also against every object's convex parts, the shape the physics
collides; no other object inside the space the closing jaws sweep, which the jaws would
pinch, or in the cup's path, which the lip would meet first; and a cup whose lip reaches
round the target's parts within its press, where the physics seals),
and scores the survivors with the robust metric of the analytic judge. A candidate is
*positive* when the training labels would call it a success (parallel jaw: mean robust
Ferrari-Canny above ``FC_THRESHOLD``; suction: robust wrench resistance above
``RWR_THRESHOLD``), and its q estimates P(success) (the fraction of perturbed samples above
the threshold; robust wrench resistance for suction).

When none of the top objects has a positive grasp and is unpinned, the supervisor goes on
down the heap one object at a time (up to ``search_objects``) rather than settle for a weak
grasp.

The supervisor ranks candidates by (positive and on an unpinned object, positive, p, q),
where p is q calibrated to physics per gripper (:mod:`dexnet.bench.calibration`, fitted on
heaps of training objects; the two q are not on one scale): an object something rests on
(:func:`pinned_objects`) is taken only when no unpinned object has a positive grasp (lifting
it drags its load along, or the load knocks it off), and the composite supervisor picks the
gripper by p among positives, as the Dex-Net 4.0 policy picks the gripper by predicted
quality [8.3.4]. For one gripper p is monotone in q and changes nothing. The plan's q is the
uncalibrated q, so that the calibration can be refitted from benchmark records. Suction
evaluates ``SUCTION_SAMPLE_FACTOR`` times as many candidates as the jaws: its robust metric
is cheap, and random points on curved objects rarely seal.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from dexnet.bench.judge import BenchPlan
from dexnet.bench.oracle import best_candidate, jaw_candidates, suction_candidates
from dexnet.errors import ConfigError
from dexnet.geometry import invert_transform

__all__ = [
    "KINDS",
    "SUCTION_SAMPLE_FACTOR",
    "CheckerCache",
    "HeapPick",
    "pinned_objects",
    "plan_heap_oracle",
    "top_objects",
]


#: The supervisor's grippers: one, or both with the gripper chosen by q.
KINDS = ("parallel_jaw", "suction", "composite")
#: Suction candidates per object, as a multiple of the jaw's ``num_samples``.
SUCTION_SAMPLE_FACTOR = 4
#: A contact whose normal is within ~60° of vertical carries weight (cos 60°).
_VERTICAL = 0.5


@dataclass(frozen=True)
class HeapPick:
    """The oracle's plan and the object it chose (None when it declined)."""

    plan: BenchPlan
    key: str | None


def top_objects(world, max_objects: int) -> list[str]:
    """Keys of the ``max_objects`` objects whose highest vertex is highest (world z), top first.

    Parameters
    ----------
    world : dexnet.sim.PhysicsWorld
        The heap (world = table frame, z up); not changed.
    max_objects : int
        How many keys to return at most.

    Returns
    -------
    list of str
        Keys sorted by their mesh's highest world z, highest first (ties: world order).
    """
    heights = []
    for key in world.keys:
        T = world.pose(key)
        vertices = np.asarray(world.object(key).mesh.vertices, dtype=np.float64)
        heights.append(float((vertices @ T[:3, :3].T + T[:3, 3])[:, 2].max()))
    order = np.argsort(-np.asarray(heights), kind="stable")
    return [world.keys[int(i)] for i in order[:max_objects]]


def pinned_objects(world) -> set[str]:
    """Keys of objects another object rests on (touches from above), in the world as it is.

    A contact between two objects whose normal is within 60° of vertical puts the upper one
    on the lower one; the lower one is pinned. MuJoCo's contact normal points from the first
    geom to the second.
    """
    data = world.data
    owner = world.ids.geom_owner
    pinned: set[str] = set()
    for i in range(data.ncon):
        contact = data.contact[i]
        a, b = (int(owner[g]) for g in contact.geom)
        if a < 0 or b < 0 or a == b:
            continue
        nz = float(contact.frame[2])
        if abs(nz) < _VERTICAL:
            continue
        lower = a if nz > 0 else b  # the normal points up from geom 1: geom 1 is below
        pinned.add(world.added_keys[lower])
    return pinned & set(world.keys)


#: Surface points per object for :meth:`_Obstacles.pinches_neighbour`.
PINCH_SAMPLES = 2000
#: Clearance beyond the finger width, each side, for the pinch test, m.
PINCH_MARGIN = 0.002
#: The lip's reach beyond the ring radius (its 1.2 mm spheres, and 1 mm), m.
CUP_MARGIN = 0.0022
#: How far past the target point the cup's lip goes (the 2 mm press and 1 mm), m.
CUP_REACH = 0.003


class CheckerCache:
    """Collision checkers of meshes, kept across the heap states of one episode.

    A checker (an FCL BVH of one mesh, in the mesh's frame) depends only on its mesh and
    gripper, not on the mesh's pose, so consecutive states of a heap, and the supervisor and
    the judge of one state, can share them. Keyed by the mesh object (its id, the mesh
    held so the id stays its own); use one cache per world, whose grippers do not change.
    """

    def __init__(self) -> None:
        self.jaw: dict[int, tuple[object, object]] = {}
        self.cup: dict[int, tuple[object, object]] = {}


class _Obstacles:
    """Everything in the bin (meshes at their world poses, the bin walls), checkers cached."""

    def __init__(self, world, parallel_jaw, suction, checkers: CheckerCache | None = None):
        self.parallel_jaw, self.suction = parallel_jaw, suction
        self.checkers = checkers if checkers is not None else CheckerCache()
        # (mesh, T_world_mesh, owner key or None for the bin walls, is the physics' parts):
        # every object's mesh, the walls, and every object's convex parts as one triangle
        # soup, which the physics collides and which stand up to ~3 mm outside a non-convex
        # mesh where their hulls bridge a concavity
        self.items = [(world.object(k).mesh, world.pose(k), k, False) for k in world.keys]
        self._meshes = {k: (mesh, T) for mesh, T, k, _ in self.items}
        walls = world.bin_mesh()
        if walls is not None:
            self.items.append((walls, np.eye(4), None, False))
        self.parts = {k: (world.collision_shape(k).mesh, world.pose(k)) for k in world.keys}
        self.items += [(mesh, T, k, True) for k, (mesh, T) in self.parts.items()]
        self.press = world.config.trial.suction_press
        self.lip_elements = world.config.physics.suction_cup.lip_elements
        self._clouds: dict[str, np.ndarray] = {}  # world points of each object
        self._spheres: dict[str, tuple[np.ndarray, float]] = {}  # their bounding spheres

    def _collides(self, n: int, skip: str, checkers: dict, make, query) -> np.ndarray:
        """(n,) bool: ``query(checker, T_mesh_world, todo)`` hits any item.

        The ``skip`` object's mesh is left out (its own checks are the sampler's), its
        convex parts are not. ``make(mesh)`` builds a mesh's checker, cached by mesh
        (:class:`CheckerCache`).
        """
        hit = np.zeros(n, dtype=bool)
        for mesh, T_world_mesh, key, is_parts in self.items:
            if hit.all():
                break
            if key == skip and not is_parts:
                continue
            entry = checkers.get(id(mesh))
            if entry is None or entry[0] is not mesh:
                entry = checkers[id(mesh)] = (mesh, make(mesh))
            todo = ~hit
            hit[todo] = query(entry[1], invert_transform(T_world_mesh), todo)
        return hit

    def jaw_collides(self, T_world_grasp: np.ndarray, width: float, skip: str) -> np.ndarray:
        """(N,) bool: the swept jaw boxes at (N, 4, 4) world poses touch an obstacle.

        Every other object's mesh and the bin walls, and every object's convex parts
        (``CollisionShape.mesh``), the target's (``skip``) included: the physics collides the
        parts (a finger lowered into a notch the mesh has and the parts do not).
        """
        from dexnet.grippers import GripperCollisionChecker

        def make(mesh):
            return GripperCollisionChecker(self.parallel_jaw, mesh)

        def query(checker, T_mesh_world, todo):
            return checker.collides(T_mesh_world @ T_world_grasp[todo], width)

        return self._collides(len(T_world_grasp), skip, self.checkers.jaw, make, query)

    def pinches_neighbour(self, T_world_grasp: np.ndarray, skip: str) -> np.ndarray:
        """(N,) bool: another object reaches into the space the closing jaws sweep.

        That space is the box between the open fingers (``max_width`` along the closing
        axis x, the finger width plus :data:`PINCH_MARGIN` each side along y, the finger
        length along z): a neighbour there is squeezed together with the target, or stops
        a finger short of it. The open-gripper check of :meth:`jaw_collides` cannot see it.
        Objects are tested by :data:`PINCH_SAMPLES` surface points (fixed seed).
        """
        g = self.parallel_jaw
        finger = g.finger_boxes(g.max_width)[0]
        half_x, half_y = 0.5 * g.max_width, 0.5 * g.finger_width + PINCH_MARGIN
        z_low = finger.center[2] - 0.5 * finger.size[2]
        z_high = finger.center[2] + 0.5 * finger.size[2]
        T_grasp_world = np.linalg.inv(T_world_grasp)  # (N, 4, 4)
        reach = float(np.sqrt(half_x**2 + half_y**2 + max(z_low**2, z_high**2)))
        hit = np.zeros(len(T_world_grasp), dtype=bool)
        for key in self._neighbour_keys(skip):
            near = self.near(key, T_world_grasp[:, :3, 3], reach)
            if not near.any():
                continue
            T = T_grasp_world[near]
            local = np.einsum("nij,mj->nmi", T[:, :3, :3], self.cloud(key))
            local += T[:, None, :3, 3]
            inside = (np.abs(local[..., 0]) < half_x) & (np.abs(local[..., 1]) < half_y)
            inside &= (local[..., 2] > z_low) & (local[..., 2] < z_high)
            hit[near] |= inside.any(axis=1)
        return hit

    def cup_touches_neighbour(
        self, points: np.ndarray, approaches: np.ndarray, skip: str
    ) -> np.ndarray:
        """(N,) bool: another object reaches into the space the cup's lip passes through.

        That space is the cylinder of the lip's outer radius (ring radius plus
        :data:`CUP_MARGIN`) on the approach line, from the cup apex (``height`` back from
        the target point, where the housing check starts) to :data:`CUP_REACH` past the
        target point (the press). The housing check cannot see it: a neighbour leaning over
        the target there meets the lip first. ``points``, ``approaches``: (N, 3) world.
        """
        cup = self.suction
        radius = cup.radius + CUP_MARGIN
        reach = float(np.hypot(max(cup.height, CUP_REACH), radius))
        points = np.asarray(points, dtype=np.float64)
        approaches = np.asarray(approaches, dtype=np.float64)
        hit = np.zeros(len(points), dtype=bool)
        for key in self._neighbour_keys(skip):
            near = self.near(key, points, reach)
            if not near.any():
                continue
            a = approaches[near]
            offset = self.cloud(key)[None, :, :] - points[near][:, None, :]  # (n, M, 3)
            along = np.einsum("nmi,ni->nm", offset, a)
            radial = np.linalg.norm(offset - along[..., None] * a[:, None, :], axis=2)
            inside = (along > -cup.height) & (along < CUP_REACH) & (radial < radius)
            hit[near] |= inside.any(axis=1)
        return hit

    def _neighbour_keys(self, skip: str):
        """Every object key but ``skip``, in heap order."""
        for _, _, key, is_parts in self.items:
            if key is None or key == skip or is_parts:
                continue
            yield key

    def near(self, key: str, origins: np.ndarray, reach: float) -> np.ndarray:
        """(N,) bool: a point of ``key``'s :meth:`cloud` may lie within ``reach`` (m) of an origin.

        Exact pruning for the point-in-region tests: a region that lies within ``reach`` of
        its origin can hold a cloud point only when the origin is within ``reach`` plus the
        cloud's bounding-sphere radius of the sphere's center (1 µm slack for rounding).
        """
        if key not in self._spheres:
            cloud = self.cloud(key)
            center = 0.5 * (cloud.min(axis=0) + cloud.max(axis=0))
            self._spheres[key] = (center, float(np.linalg.norm(cloud - center, axis=1).max()))
        center, radius = self._spheres[key]
        distance = np.linalg.norm(np.asarray(origins, dtype=np.float64) - center, axis=-1)
        return distance <= reach + radius + 1e-6

    def cloud(self, key: str) -> np.ndarray:
        """(M, 3) world points of object ``key``, computed once.

        :data:`PINCH_SAMPLES` surface samples (fixed seed), the mesh vertices and the
        vertices of the convex parts the physics collides.
        """
        import trimesh

        if key not in self._clouds:
            mesh, T_world_mesh = self._meshes[key]
            points, _ = trimesh.sample.sample_surface(mesh, PINCH_SAMPLES, seed=0)
            points = np.vstack([points, mesh.vertices, self.parts[key][0].vertices])
            self._clouds[key] = points @ T_world_mesh[:3, :3].T + T_world_mesh[:3, 3]
        return self._clouds[key]

    def housing_collides(self, apexes: np.ndarray, approaches: np.ndarray, skip: str):
        """(N,) bool: the swept suction housing (world apexes, approaches) touches an obstacle.

        The same obstacles as :meth:`jaw_collides`: the target's parts included.
        """
        from dexnet.grippers.suction_collision import SuctionCollisionChecker

        def make(mesh):
            return SuctionCollisionChecker(self.suction, mesh)

        def query(checker, T_mesh_world, todo):
            R, t = T_mesh_world[:3, :3], T_mesh_world[:3, 3]
            return checker.collides(apexes[todo] @ R.T + t, approaches[todo] @ R.T)

        return self._collides(len(apexes), skip, self.checkers.cup, make, query)

    def lip_misses_parts(self, points: np.ndarray, approaches: np.ndarray, key: str):
        """(N,) bool: the cup's lip cannot reach round the target's convex parts.

        The physics seals on the parts, not on the mesh the analytic seal model sees, and
        where the parts bridge a curved or concave wall (thin-walled bowls: up to 3.5 mm)
        they stand between the lip and the mesh. Each of the ``lip_elements`` points of
        the ring (the cup radius about the target point, across the approach) is cast
        along the approach onto the parts; the lip reaches round when every ray hits and
        the hits lie within the press (``trial.suction_press``) of each other.
        ``points``, ``approaches``: (N, 3) world, approaches unit.
        """
        mesh, T_world_mesh = self.parts[key]
        T = invert_transform(T_world_mesh)
        local_points = points @ T[:3, :3].T + T[:3, 3]
        local_approaches = approaches @ T[:3, :3].T
        m = self.lip_elements
        angles = 2.0 * np.pi * np.arange(m) / m
        # the ring's basis and trimesh's ray query are those the version-7 records were made
        # with; tangent_frames and MeshRayCaster would move some rings by round-off and, at a
        # 2 mm line, change some choices (measured: 1 of 10 episodes): swap them with the
        # next ORACLE_VERSION
        x_axis, y_axis = np.array([[1.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]])
        helper = np.where(np.abs(local_approaches[:, :1]) < 0.9, x_axis, y_axis)
        u = np.cross(local_approaches, helper)
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        v = np.cross(local_approaches, u)
        cos, sin = np.cos(angles)[None, :, None], np.sin(angles)[None, :, None]
        ring = local_points[:, None, :] + self.suction.radius * (
            cos * u[:, None, :] + sin * v[:, None, :]
        )  # (N, m, 3)
        origins = (ring - self.suction.height * local_approaches[:, None, :]).reshape(-1, 3)
        directions = np.repeat(local_approaches, m, axis=0)
        hits, index, _ = mesh.ray.intersects_location(origins, directions, multiple_hits=False)
        reach = np.full(len(origins), np.nan)
        reach[index] = np.einsum("ij,ij->i", hits - origins[index], directions[index])
        reach = reach.reshape(-1, m)
        found = np.isfinite(reach).all(axis=1)
        spread = np.where(found, np.nanmax(reach, axis=1) - np.nanmin(reach, axis=1), np.inf)
        return ~(spread <= self.press)


def _jaw_candidates(obj, T_world_obj, obstacles, key, rng, num_samples):
    """:func:`jaw_candidates` that also clear the rest of the heap, world-frame poses."""

    def blocked(frames):
        T_world_grasp = T_world_obj @ frames
        hit = obstacles.jaw_collides(T_world_grasp, obstacles.parallel_jaw.max_width, key)
        if not hit.all():
            hit[~hit] = obstacles.pinches_neighbour(T_world_grasp[~hit], key)
        return hit

    found = jaw_candidates(obj, T_world_obj, obstacles.parallel_jaw, rng, num_samples, blocked)
    return [(m, q, T_world_obj @ T, w) for m, q, T, w in found]


def _suction_candidates(obj, T_world_obj, obstacles, key, rng, num_samples):
    """:func:`suction_candidates` whose housing clears the heap, world-frame poses."""
    cup = obstacles.suction
    R, t = T_world_obj[:3, :3], T_world_obj[:3, 3]

    def blocked(grasps):
        approaches = np.array([g.approach / np.linalg.norm(g.approach) for g in grasps]) @ R.T
        targets = np.array([g.point for g in grasps]) @ R.T + t
        hit = obstacles.housing_collides(targets - cup.height * approaches, approaches, key)
        if not hit.all():
            hit[~hit] = obstacles.cup_touches_neighbour(targets[~hit], approaches[~hit], key)
        if not hit.all():
            hit[~hit] = obstacles.lip_misses_parts(targets[~hit], approaches[~hit], key)
        return hit

    found = suction_candidates(obj, T_world_obj, cup, rng, num_samples, blocked)
    return [(m, q, T_world_obj @ T, w) for m, q, T, w in found]


def plan_heap_oracle(
    kind: str,
    world,
    T_world_camera: np.ndarray,
    rng: np.random.Generator,
    num_samples: int = 50,
    max_objects: int = 3,
    calibration=None,
    search_objects: int = 10,
    collect: list | None = None,
    checkers: CheckerCache | None = None,
) -> HeapPick:
    """Plan with full state in a heap (see the module docstring).

    Parameters
    ----------
    kind : str
        ``"parallel_jaw"``, ``"suction"`` or ``"composite"`` (both, chosen by q).
    world : dexnet.sim.PhysicsWorld
        The settled heap (objects in the world, the bin).
    T_world_camera : (4, 4) float
        Camera pose (world = table frame, z up).
    rng : numpy.random.Generator
    num_samples : int
        Grasp axes sampled per object (suction: ``SUCTION_SAMPLE_FACTOR`` × as many points).
    max_objects : int
        How many objects from the top of the heap are considered.
    calibration : dexnet.bench.calibration.Calibration, optional
        q → P(success) per gripper (default: the shipped one).
    search_objects : int
        When none of the ``max_objects`` top objects has a positive grasp and is unpinned,
        the next objects down the heap are tried one by one, up to this many in all.
    collect : list, optional
        Receives every collision-free candidate the search scored, as ``(gripper, key,
        metric, T_camera_grasp, width)`` (the heap datasets' supervisor mixing, 8.2.4);
        the plan does not depend on it.
    checkers : CheckerCache, optional
        Collision checkers to reuse and fill (one per episode); the plan does not depend
        on it.

    Returns
    -------
    HeapPick
        ``plan.pose`` is ``T_camera_grasp``; declined when no collision-free grasp exists.

    Raises
    ------
    ConfigError
        ``kind`` is not one of :data:`KINDS`.
    """
    if kind not in KINDS:
        raise ConfigError(f"unknown supervisor kind {kind!r}; expected one of {KINDS}")
    start = time.perf_counter()
    obstacles = _Obstacles(world, world.parallel_jaw, world.suction, checkers)
    kinds = ("parallel_jaw", "suction") if kind == "composite" else (kind,)
    pinned = pinned_objects(world)
    if calibration is None:
        from dexnet.bench.calibration import default_calibration

        calibration = default_calibration()
    best = None  # (rank, q, gripper, T_world_grasp, width, key)
    order = top_objects(world, max(max_objects, search_objects))
    T_camera_world = invert_transform(T_world_camera)
    for n, key in enumerate(order):
        if n >= max_objects and best is not None and best[0][0]:
            break  # a positive grasp on an unpinned object among those tried
        for gripper in kinds:
            scored = _scored_candidates(gripper, world.object(key), world.pose(key), obstacles,
                                        key, rng, num_samples)  # fmt: skip
            if collect is not None:
                collect += [(gripper, key, m, T_camera_world @ T, w) for m, _, T, w in scored]
            found = best_candidate(scored, gripper)
            if found is None:
                continue
            positive, q, T_world_grasp, width = found
            p = calibration.probability(gripper, q)
            rank = (positive and key not in pinned, positive, p, q)
            if best is None or rank > best[0]:
                best = (rank, q, gripper, T_world_grasp, width, key)
    if best is None:
        plan = BenchPlan(kinds[0], None, None, declined=True)
        return HeapPick(_timed(plan, start), None)
    _, q, gripper, T_world_grasp, width, key = best
    pose = T_camera_world @ T_world_grasp
    return HeapPick(_timed(BenchPlan(gripper, pose, q, width), start), key)


def _scored_candidates(gripper, obj, T_world_obj, obstacles, key, rng, num_samples):
    """The scored candidates of one gripper on one object that clear the heap (world frame)."""
    if gripper == "suction":
        return _suction_candidates(obj, T_world_obj, obstacles, key, rng,
                                   SUCTION_SAMPLE_FACTOR * num_samples)  # fmt: skip
    return _jaw_candidates(obj, T_world_obj, obstacles, key, rng, num_samples)


def _timed(plan: BenchPlan, start: float) -> BenchPlan:
    from dataclasses import replace

    return replace(plan, planning_time=time.perf_counter() - start)
