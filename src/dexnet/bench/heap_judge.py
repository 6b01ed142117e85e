"""Full-state labels of any grasp in a heap: the gripper-agnostic reward (thesis 8.3.1).

A grasp (a :class:`~dexnet.bench.judge.BenchPlan`, e.g. sampled from the point cloud) is a
success when, with the true meshes and poses of everything in the bin,

1. it contacts exactly one object: for the jaws, the objects with surface inside the space
   the closing fingers sweep at the planned opening (none: ``missed``; more:
   ``several_objects``); for the cup, the first object its approach line meets (searched
   from 5 cm behind the planned point: the cup moves until it touches, and a point from a
   noisy image lies off the surface; none: ``missed``), the contact moved there, with no
   other object in the lip's path (``several_objects``);
2. its approach is collision-free in the heap (``collision``): the swept jaw boxes or cup
   housing against every other object's mesh, the bin walls, the table and every object's
   convex parts (the shapes the physics collides; the target's included), as the
   supervisor's candidates (:mod:`dexnet.bench.heap_oracle`);
3. the cup seals (``no_seal``: the analytic seal model on the mesh, and the lip reaching
   round the target's convex parts within the press, where the physics seals), and
4. its robust quality on that object exceeds the gripper's threshold (``low_quality``): mean
   robust Ferrari-Canny above :data:`~dexnet.bench.judge.FC_THRESHOLD`, robust wrench
   resistance above :data:`~dexnet.bench.judge.RWR_THRESHOLD` (the training labels').

The checks run in that order and the first that fails is the reason. This is an analytic
label, like the training datasets' (the physics judge stays independent of it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dexnet.bench.heap_oracle import PINCH_MARGIN, CheckerCache, _Obstacles
from dexnet.bench.judge import BenchPlan
from dexnet.geometry import invert_transform

__all__ = ["HEAP_REASONS", "HeapJudge", "HeapVerdict"]

#: A cup's contact is searched along its approach from this far behind the planned point, m.
SUCTION_BACKOFF = 0.05
#: The reasons a heap grasp fails, in the order they are checked ("ok": a success).
HEAP_REASONS = ("ok", "missed", "several_objects", "collision", "no_seal", "low_quality")


@dataclass(frozen=True)
class HeapVerdict:
    """One grasp's full-state label.

    Attributes
    ----------
    success : bool
        Every check passed: the label.
    reason : str
        One of :data:`HEAP_REASONS`.
    target : str or None
        The one object contacted (None when missed or several).
    quality : float
        The target's robust metric (NaN when there is no single target).
    robust : bool
        That metric above the threshold, collisions and seal aside.
    """

    success: bool
    reason: str
    target: str | None
    quality: float
    robust: bool


class HeapJudge:
    """Labels grasps in one heap state (the obstacles are built once per state).

    Parameters
    ----------
    world : dexnet.sim.PhysicsWorld
        The settled heap; not changed.
    T_world_camera : (4, 4) float
        The camera the plans' poses are in (world = table frame, z up).
    checkers : dexnet.bench.heap_oracle.CheckerCache, optional
        Collision checkers shared with the supervisor and the episode's other states
        (the labels do not depend on it).
    """

    def __init__(self, world, T_world_camera: np.ndarray, checkers: CheckerCache | None = None):
        self.world = world
        self.T_world_camera = np.asarray(T_world_camera, dtype=np.float64)
        self.obstacles = _Obstacles(world, world.parallel_jaw, world.suction, checkers)

    def judge(self, plan: BenchPlan, rng: np.random.Generator) -> HeapVerdict:
        """The label of one plan (declined or pose-less plans: ``missed``).

        Parameters
        ----------
        plan : BenchPlan
            ``pose`` is ``T_camera_grasp`` (4, 4) float, meters, in the camera of
            ``T_world_camera``; ``kind`` picks the gripper; ``width_m`` the jaw opening.
        rng : numpy.random.Generator
            The robust metric's Monte-Carlo perturbations.

        Returns
        -------
        HeapVerdict
        """
        return self.judge_many([plan], rng)[0]

    def judge_many(self, plans, rng: np.random.Generator) -> list[HeapVerdict]:
        """Labels of many plans, the geometry vectorized over plans, the metrics per object.

        The robust metric of every plan on one object (and gripper) is one call of
        :func:`dexnet.quality.robust` / :func:`dexnet.quality.robust_suction`, in plan order,
        so the labels are a deterministic function of the plans and ``rng``'s state.

        Parameters
        ----------
        plans : iterable of BenchPlan
            As for :meth:`judge` (poses ``T_camera_grasp``, meters), of either gripper.
        rng : numpy.random.Generator
            The robust metrics' Monte-Carlo perturbations.

        Returns
        -------
        list of HeapVerdict
            One per plan, in plan order.
        """
        plans = list(plans)
        verdicts: list[HeapVerdict | None] = [None] * len(plans)
        frames, jaws, cups = {}, [], []
        for n, plan in enumerate(plans):
            if plan.declined or plan.pose is None:
                verdicts[n] = HeapVerdict(False, "missed", None, float("nan"), False)
                continue
            frames[n] = self.T_world_camera @ np.asarray(plan.pose, dtype=np.float64)
            (cups if plan.kind == "suction" else jaws).append(n)
        targets = {}  # plan index → (key or None, reason before the metric or None, width)
        if jaws:
            self._jaw_geometry(jaws, plans, frames, targets)
        if cups:
            self._suction_geometry(cups, frames, targets)
        pending = {}  # (key, kind) → [(index, reason, T_obj_grasp, width)], plan order
        for n in sorted(targets):
            key, reason, width = targets[n]
            if key is None:
                verdicts[n] = HeapVerdict(False, reason, None, float("nan"), False)
                continue
            T_obj_grasp = invert_transform(self.world.pose(key)) @ frames[n]
            pending.setdefault((key, plans[n].kind), []).append((n, reason, T_obj_grasp, width))
        for (key, kind), items in pending.items():
            for (n, reason, _, _), (success, why, value, robust) in zip(
                items, self._metrics(key, kind, items, rng), strict=True
            ):
                if reason is not None:
                    verdicts[n] = HeapVerdict(False, reason, key, value, robust)
                else:
                    verdicts[n] = HeapVerdict(success, why, key, value, robust)
        return verdicts

    def _width(self, plan) -> float:
        g = self.world.parallel_jaw
        width = g.max_width if plan.width_m is None else float(plan.width_m)
        return min(max(width, g.min_width), g.max_width)

    def _jaw_geometry(self, jaws, plans, frames, targets) -> None:
        """Targets of jaw plans: one object between the fingers, then the heap's collisions."""
        widths = np.array([self._width(plans[n]) for n in jaws])
        inside = self.between_jaws_many(np.array([frames[n] for n in jaws]), widths)
        groups = {}
        for n, keys, width in zip(jaws, inside, widths, strict=True):
            if not keys:
                targets[n] = (None, "missed", width)
            elif len(keys) > 1:
                targets[n] = (None, "several_objects", width)
            else:
                groups.setdefault((keys[0], float(width)), []).append(n)
        for (key, width), members in groups.items():
            T = np.array([frames[n] for n in members])
            hit = self.obstacles.jaw_collides(T, width, key)
            for n, h in zip(members, hit, strict=True):
                targets[n] = (key, "collision" if h else None, width)

    def _suction_geometry(self, cups, frames, targets) -> None:
        """Targets of cup plans; moves each frame to its contact.

        The cup travels along its approach until it meets a surface, so the contact is where
        the approach line (from :data:`SUCTION_BACKOFF` behind the planned point) first
        meets an object, not the planned point itself (a point from a noisy image lies mm
        off the surface). Each plan's world frame is moved to that contact.
        """
        cup = self.world.suction
        T = np.array([frames[n] for n in cups])
        approaches = T[:, :3, 2] / np.linalg.norm(T[:, :3, 2], axis=1, keepdims=True)
        starts = T[:, :3, 3] - SUCTION_BACKOFF * approaches
        keys, distances = self.first_hits(starts, approaches)
        groups = {}
        for i, (n, key) in enumerate(zip(cups, keys, strict=True)):
            if key is None:
                targets[n] = (None, "missed", None)
                continue
            frames[n][:3, 3] = starts[i] + distances[i] * approaches[i]
            groups.setdefault(key, []).append(i)
        obstacles = self.obstacles
        for key, rows in groups.items():
            points = np.array([frames[cups[i]][:3, 3] for i in rows])
            along = approaches[rows]
            touches = obstacles.cup_touches_neighbour(points, along, key)
            housing = obstacles.housing_collides(points - cup.height * along, along, key)
            lip = obstacles.lip_misses_parts(points, along, key)
            for i, t, h, m in zip(rows, touches, housing, lip, strict=True):
                if t:
                    targets[cups[i]] = (None, "several_objects", None)
                else:
                    reason = "collision" if h else ("no_seal" if m else None)
                    targets[cups[i]] = (key, reason, None)

    def _metrics(self, key, kind, items, rng):
        """Per item (success, reason, value, robust) on object ``key``: judge_analytic's rules."""
        from dexnet import quality
        from dexnet.bench.judge import FC_THRESHOLD, RWR_THRESHOLD
        from dexnet.bench.settings import BENCH_SUCTION_QUALITY
        from dexnet.grasps import ParallelJawGrasp, SuctionGrasp
        from dexnet.grippers import GripperCollisionChecker

        world = self.world
        obj, T_world_obj = world.object(key), world.pose(key)
        down = T_world_obj[:3, :3].T @ np.array([0.0, 0.0, -1.0])
        frames = [T for _, _, T, _ in items]
        if kind == "suction":
            grasps = [SuctionGrasp(T[:3, 3], T[:3, 2] / np.linalg.norm(T[:3, 2])) for T in frames]
            values = quality.robust_suction(
                obj, world.suction, grasps, BENCH_SUCTION_QUALITY, rng=rng, down=down
            ).mean
            out = []
            for grasp, value in zip(grasps, values, strict=True):
                robust = bool(value > RWR_THRESHOLD)
                if not quality.suction_seal(obj, world.suction, grasp).sealed:
                    out.append((False, "no_seal", float(value), robust))
                else:
                    out.append((robust, "ok" if robust else "low_quality", float(value), robust))
            return out
        g = world.parallel_jaw
        grasps = [ParallelJawGrasp.from_frame(T, w) for (_, _, T, w) in items]
        values = quality.robust("ferrari_canny", obj, grasps, g, rng=rng).mean
        checker = GripperCollisionChecker(g, obj.mesh)
        widths = np.array([w for _, _, _, w in items])
        frames = np.array([grasp.T_obj_grasp for grasp in grasps])
        hits = np.zeros(len(items), dtype=bool)
        for width in np.unique(widths):  # one query per opening (image candidates share one)
            rows = widths == width
            hits[rows] = checker.collides(frames[rows], width)
            hits[rows] |= checker.table_collides(frames[rows], T_world_obj, width)
        out = []
        for value, hit in zip(values, hits, strict=True):
            robust = bool(value > FC_THRESHOLD)
            if hit:
                out.append((False, "collision", float(value), robust))
            else:
                out.append((robust, "ok" if robust else "low_quality", float(value), robust))
        return out

    def between_jaws(self, T_world_grasp: np.ndarray, width: float) -> list[str]:
        """Keys of the objects with surface points between fingers open at ``width``.

        The box spans the opening along the closing axis x, the finger width plus
        :data:`~dexnet.bench.heap_oracle.PINCH_MARGIN` each side along y, the finger length
        along z (the supervisor's pinch region, at this opening).

        Parameters
        ----------
        T_world_grasp : (4, 4) float64
            Grasp frame in the world (x closing axis, z approach; meters).
        width : float
            Jaw opening, meters.

        Returns
        -------
        list of str
            Keys in the world's object order.
        """
        return self.between_jaws_many(np.asarray(T_world_grasp)[None], np.array([width]))[0]

    def between_jaws_many(self, T_world_grasp: np.ndarray, widths: np.ndarray) -> list[list[str]]:
        """:meth:`between_jaws` of (P, 4, 4) world grasp frames at (P,) openings.

        Parameters
        ----------
        T_world_grasp : (P, 4, 4) float64
            Grasp frames in the world (x closing axis, z approach; meters).
        widths : (P,) float
            Jaw openings, meters.

        Returns
        -------
        list of list of str
            Per grasp, the keys of the objects with a surface sample point in its pinch box.
        """
        g = self.world.parallel_jaw
        finger = g.finger_boxes(g.max_width)[0]  # the z extent does not depend on the opening
        half_x = 0.5 * np.asarray(widths, dtype=np.float64)[:, None]
        half_y = 0.5 * g.finger_width + PINCH_MARGIN
        z_low = finger.center[2] - 0.5 * finger.size[2]
        z_high = finger.center[2] + 0.5 * finger.size[2]
        T_all = np.linalg.inv(T_world_grasp)  # (P, 4, 4)
        reach = float(np.sqrt(half_x.max(initial=0.0) ** 2 + half_y**2 + max(z_low**2, z_high**2)))
        found: list[list[str]] = [[] for _ in range(len(T_all))]
        for key in self.world.keys:
            near = np.flatnonzero(self.obstacles.near(key, T_world_grasp[:, :3, 3], reach))
            if not len(near):
                continue
            T = T_all[near]
            local = np.einsum("pij,mj->pmi", T[:, :3, :3], self.obstacles.cloud(key))
            local += T[:, None, :3, 3]
            hx = half_x[near]
            box = (np.abs(local[..., 0]) < hx) & (np.abs(local[..., 1]) < half_y)
            box &= (local[..., 2] > z_low) & (local[..., 2] < z_high)
            for p in near[box.any(axis=1)]:
                found[p].append(key)
        return found

    def first_hit(self, origin: np.ndarray, direction: np.ndarray, with_distance: bool = False):
        """The object whose mesh the ray (world frame, unit direction) meets first, or None.

        Parameters
        ----------
        origin : (3,) float
            Ray origin, world frame, meters.
        direction : (3,) float
            Unit ray direction, world frame.
        with_distance : bool
            Also return the distance along the ray.

        Returns
        -------
        str or None, or (str or None, float)
            The key; with ``with_distance`` also the distance in meters (inf if no hit).
        """
        keys, distances = self.first_hits(np.asarray(origin)[None], np.asarray(direction)[None])
        return (keys[0], float(distances[0])) if with_distance else keys[0]

    def first_hits(self, origins: np.ndarray, directions: np.ndarray):
        """Per ray (N, 3 world origins and unit directions): the first object met, distance.

        Parameters
        ----------
        origins : (N, 3) float
            Ray origins, world frame, meters (any shape reshaped to (N, 3)).
        directions : (N, 3) float
            Unit ray directions, world frame (not normalized here: the distance is in
            units of their length).

        Returns
        -------
        keys : list of (str or None)
            Per ray, the first object's mesh met at a non-negative distance, or None.
        distances : (N,) float64
            Distance along each ray to that hit, meters; inf where there is none.
        """
        origins = np.asarray(origins, dtype=np.float64).reshape(-1, 3)
        directions = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
        best = np.full(len(origins), np.inf)
        keys: list[str | None] = [None] * len(origins)
        for key in self.world.keys:
            T = invert_transform(self.world.pose(key))
            o = origins @ T[:3, :3].T + T[:3, 3]
            d = directions @ T[:3, :3].T
            hits, rays, _ = self.world.object(key).mesh.ray.intersects_location(
                o, d, multiple_hits=False
            )
            t = np.einsum("ij,ij->i", hits - o[rays], d[rays]) if len(rays) else np.zeros(0)
            for r, distance in zip(rays, t, strict=True):
                if 0 <= distance < best[r]:
                    best[r], keys[r] = distance, key
        return keys, best
