"""Heap datasets: supervisor rollouts in the bin, labelled candidates of both grippers.

Dex-Net 2.1 and 4.0 learn from heaps (thesis 5.2, 8.3). Episode ``e`` drops ``num_objects``
training objects into the bin (``derive_rng(seed, "heap-dataset", e)``: builtin families
and random_urdfs 000-799, and with ``procedural_pool`` procedural objects of the training
families, each group drawn alike, never a held-out object; a *test* dataset,
``objects='test'``, draws the held-out groups instead and training refuses it) and fixes a
camera (the bin benchmark's camera model). Each step

1. renders the heap with sensor noise (the benchmark's noise) and its object mask;
2. samples candidates *from the image*, as the policies do: antipodal pairs of depth edges
   for the parallel jaws and mask points with plane-fit approaches for the cup
   (:mod:`dexnet.policy.image_samplers`), and adds the supervisor's grasps (its executed one and
   the best-scored of its search, ``supervisor_mixing`` per gripper) that approach along
   the optical axis (jaws) or face the camera (cup): "mixing" (8.2.4);
3. labels every candidate with full state (:class:`~dexnet.bench.heap_judge.HeapJudge`: one
   object contacted, collision-free in the heap, seal, robust quality above the gripper's
   threshold: the gripper-agnostic reward of 8.3.1);
4. cuts grasp-aligned thumbnails of the noisy image (the single-object datasets' schema);
5. executes, in physics, the supervisor's plan (:func:`~dexnet.bench.heap_oracle.
   plan_heap_oracle`, composite) or, with probability ``epsilon`` (noise injection, 5.2), a
   candidate drawn uniformly; a held object leaves the bin and the heap settles.

Rows go to two datasets, ``OUT/parallel_jaw/`` and ``OUT/suction/``
(:class:`~dexnet.data.TrainingDataset`), in episode, step and candidate order;
``OUT/states/<episode>.json`` keeps each step's heap (object keys and poses, the camera,
the action and its outcome) so any label can be recomputed. Episodes are independent
units (``OUT/units/``, atomic), so a killed run resumes and the bytes do not depend on the
executor or the worker count.
"""

from __future__ import annotations

import json
import os
import shutil
from functools import lru_cache, partial
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from dexnet.config import DexnetModel
from dexnet.data.dataset import HEAP_IMAGE_STRIDE
from dexnet.render.config import CameraSamplingConfig, NoiseConfig, ThumbnailConfig

__all__ = [
    "HeapDatasetConfig",
    "generate_heap_dataset",
    "heap_episode",
    "heap_groups",
    "load_heap_objects",
    "prepare_heap_objects",
    "procedural_training_keys",
    "sample_training_heap",
    "training_pool",
    "write_heap_card",
]

GRIPPERS = ("parallel_jaw", "suction")
#: The supervisor's jaw grasp joins the candidates when its approach is within this angle
#: of the optical axis (the image grasps are 4-DOF, approaching along it), rad.
MIXING_MAX_TILT = np.deg2rad(10.0)


def _bench_noise() -> NoiseConfig:
    from dexnet.bench.settings import bench_noise

    return bench_noise()


#: Bump when the heap world, supervisor or judge changes the labels of the same config, so
#: that a dataset folder is never resumed with rows of two kinds. 2: random_urdfs collided as
#: their convex solids instead of CoACD parts (2026-12-18).
LABELS_VERSION = 2
#: Procedural objects of index below this may enter heap datasets (``procedural_pool``); the
#: rest of each family (indices 1000-1499) stay unseen by every heap model.
PROCEDURAL_POOL_MAX = 1000
#: Config fields added after datasets were made with them absent: dropped from the
#: fingerprint at their default, so those folders keep theirs and still resume.
_LATER_FIELDS = ("procedural_pool",)


class HeapDatasetConfig(DexnetModel):
    """Settings of a heap dataset.

    All enter the fingerprint; ``procedural_pool`` only when set, so folders made before it
    existed keep theirs.
    """

    episodes: int = Field(10, ge=1, description="Heaps rolled out.")
    num_objects: int = Field(10, ge=1, description="Objects dropped per heap.")
    epsilon: float = Field(
        0.1, ge=0, le=1, description="Noise injection: P(a random candidate is executed) [5.2]."
    )
    max_steps: int | None = Field(
        None, ge=1, lt=HEAP_IMAGE_STRIDE, description="Default 2 × num_objects + 5."
    )
    jaw_candidates: int = Field(
        300, ge=0, description="Image antipodal candidates per step (more amortize the supervisor)."
    )
    suction_candidates: int = Field(300, ge=0, description="Image suction candidates per step.")
    supervisor_samples: int = Field(30, ge=1, description="Grasp axes the supervisor samples.")
    supervisor_mixing: int = Field(
        30, ge=0,
        description="Per step and gripper, the supervisor's best-scored candidates that join "
        "the image candidates, besides its executed grasp (8.2.4 mixes supervisor actions "
        "into the candidates; image candidates alone are ~2 % positive for the cup).",
    )  # fmt: skip
    objects: Literal["training", "test"] = Field(
        "training",
        description="'training': builtin families and random_urdfs 000-799 (and the "
        "procedural group, if any) drawn alike; "
        "'test': the held-out groups (revolve built-ins, random_urdfs 800-999, household "
        "models) drawn alike, for test datasets only, never for training.",
    )
    urdf_pool: int | None = Field(
        None, ge=1, le=800,
        description="Draw random_urdfs from 000 to urdf_pool - 1 only (None: all 800); the "
        "builtin families are always whole. A smaller pool needs fewer decompositions "
        "(`dexnet generate heap-prepare --urdf-pool N`).",
    )  # fmt: skip
    procedural_pool: int = Field(
        0, ge=0, le=PROCEDURAL_POOL_MAX,
        description="Also draw procedural objects: a third group, the first N of each training "
        "family (blob, box, cylinder, extrusion, thin, union; 0: none). Many distinct shapes "
        "of every family, where the built-ins hold 10 each; indices from "
        f"{PROCEDURAL_POOL_MAX} on stay unseen, for calibration. The group takes a third "
        "of the draws whatever N is (the built-ins then a third, not a half).",
    )  # fmt: skip
    camera: CameraSamplingConfig = Field(default_factory=CameraSamplingConfig.dexnet_2_1)
    noise: NoiseConfig = Field(
        default_factory=lambda: _bench_noise(),
        description="Sensor noise of the observations: the bin benchmark's (1 mm, no α).",
    )
    thumbnail: ThumbnailConfig = Field(default_factory=ThumbnailConfig)
    shard_rows: int = Field(10000, ge=1)
    backend: str = Field("auto", description="Render backend.")
    seed: int = 0

    @model_validator(mode="after")
    def _test_sets_draw_held_out_objects_only(self):
        if self.objects == "test" and self.procedural_pool:
            raise ValueError("procedural_pool draws training objects: not for objects='test'")
        return self

    def step_limit(self) -> int:
        """Steps per episode at most."""
        return min(self.max_steps or 2 * self.num_objects + 5, HEAP_IMAGE_STRIDE - 1)


def training_pool(urdf_pool: int | None = None, procedural_pool: int = 0) -> tuple[list[str], ...]:
    """The training objects heaps draw from, by group: (builtin, random_urdfs[, procedural]).

    Parameters
    ----------
    urdf_pool : int, optional
        Keep the random_urdfs below this number only (None: 000-799).
    procedural_pool : int
        > 0 adds a third group, :func:`procedural_training_keys` of this many per family.

    Returns
    -------
    tuple of list of str
        The groups' object keys, sorted within each group.
    """
    from dexnet.objects.splits import training_keys

    urdfs = [k for k in training_keys("pybullet") if k.startswith("pybullet/random_urdfs/")]
    if urdf_pool is not None:
        urdfs = [k for k in urdfs if int(k.rsplit("/", 1)[1]) < urdf_pool]
    groups = (training_keys("builtin"), urdfs)
    if procedural_pool:
        groups += (procedural_training_keys(procedural_pool),)
    return groups


def procedural_training_keys(per_family: int) -> list[str]:
    """The first ``per_family`` procedural objects of every training family, sorted.

    ``procedural/<family>-<index>`` with index < ``per_family`` ≤ :data:`PROCEDURAL_POOL_MAX`;
    held-out families (``revolve``, ``prism``) never appear.
    """
    from dexnet.errors import ConfigError

    if not 0 <= per_family <= PROCEDURAL_POOL_MAX:
        raise ConfigError(f"procedural_pool must be 0-{PROCEDURAL_POOL_MAX}, got {per_family}")
    return list(_procedural_keys(per_family))


@lru_cache(maxsize=8)
def _procedural_keys(per_family: int) -> tuple[str, ...]:
    """The keys of :func:`procedural_training_keys`, computed once per count.

    Every heap step indexes the pool; uncached this took 15 ms a call for 6,000 keys.
    """
    from dexnet.objects.splits import training_keys

    return tuple(k for k in training_keys("procedural") if int(k.rsplit("-", 1)[1]) < per_family)


def sample_training_heap(
    count: int, rng: np.random.Generator, urdf_pool: int | None = None, procedural_pool: int = 0
) -> list[str]:
    """``count`` training keys: each object draws a group of :func:`training_pool`, then a key.

    Parameters
    ----------
    count : int
        Keys to draw (with replacement).
    rng : numpy.random.Generator
        Draws the group, then the key, of each object.
    urdf_pool : int, optional
        Keep random_urdfs below this number only (None: all of 000-799).
    procedural_pool : int
        Also a group of the first this many procedural objects of each training family.

    Returns
    -------
    list of str
        Object keys (``builtin/...``, ``pybullet/random_urdfs/NNN`` or ``procedural/...``).
    """
    groups = list(training_pool(urdf_pool, procedural_pool))
    return [_draw_key(groups, rng) for _ in range(count)]


def _draw_key(groups: list[list[str]], rng: np.random.Generator) -> str:
    """A group uniformly, then a key of it uniformly."""
    group = groups[int(rng.integers(len(groups)))]
    return group[int(rng.integers(len(group)))]


#: Draws of a heap's objects before giving up when the pool's meshes fail to load.
MAX_HEAP_DRAWS = 10


def heap_groups(config: HeapDatasetConfig) -> list[list[str]]:
    """The object groups a heap of ``config`` draws from (a group, then a key, per object)."""
    if config.objects == "test":
        from dexnet.objects.splits import heldout_groups

        return [keys for keys in heldout_groups().values() if keys]
    return list(training_pool(config.urdf_pool, config.procedural_pool))


def load_heap_objects(config: HeapDatasetConfig, rng: np.random.Generator) -> list:
    """The ``num_objects`` objects of a heap, drawing again for any mesh that fails to load.

    A few pool meshes are broken (random_urdfs/168 has NaN vertices): the draw that lands
    on one is replaced by the next draw from the same generator, so the heap stays a
    function of the seed.

    Parameters
    ----------
    config : HeapDatasetConfig
        ``num_objects``, and the pool (``objects``, ``urdf_pool``, ``procedural_pool``;
        :func:`heap_groups`).
    rng : numpy.random.Generator
        Draws a group, then a key of it, per object.

    Returns
    -------
    list of GraspableObject
        ``config.num_objects`` objects, loaded with the benchmark's object settings (meters,
        object frame); keys may repeat.

    Raises
    ------
    InvalidMeshError
        When ``MAX_HEAP_DRAWS`` draws in a row fail for one object.
    """
    from dexnet import objects
    from dexnet.bench.settings import bench_objects
    from dexnet.errors import InvalidMeshError

    groups = heap_groups(config)
    loaded = []
    while len(loaded) < config.num_objects:
        for attempt in range(MAX_HEAP_DRAWS):
            key = _draw_key(groups, rng)
            try:
                loaded.append(objects.load(key, bench_objects()))
                break
            except InvalidMeshError:
                if attempt == MAX_HEAP_DRAWS - 1:
                    raise
    return loaded


def heap_episode(config: HeapDatasetConfig, episode: int) -> tuple[dict, dict, list]:
    """Roll out one episode: (parallel-jaw rows, suction rows, per-step states).

    Parameters
    ----------
    config : HeapDatasetConfig
        Settings of the dataset.
    episode : int
        Episode index; the heap, camera and every step derive their generators from
        ``(config.seed, "heap-dataset", episode[, step])``.

    Returns
    -------
    parallel_jaw_rows, suction_rows : dict of str to ndarray
        Field name to (n, ...) array with the dtype and per-row shape of
        :func:`~dexnet.data.schema.schema_for` (``config.thumbnail.size``); n may be 0.
    states : list of dict
        Per executed step: ``step``, ``image_id``, ``keys``, ``poses`` (key to 4×4
        ``T_world_obj`` as nested lists, meters, world = table frame), ``T_world_camera``
        (4×4 nested list), ``action`` ("supervisor" or "random"), ``gripper``,
        ``reasons`` (label reason counts per gripper), ``success`` and ``outcome``.
    """
    from dexnet import render
    from dexnet.bench.bin import Planned, execute_attempt
    from dexnet.bench.heap_oracle import CheckerCache
    from dexnet.bench.settings import bench_sim
    from dexnet.data.seeding import derive_rng
    from dexnet.sim import PhysicsWorld, drop_heap
    from dexnet.sim.config import TrialConfig

    rng = derive_rng(config.seed, "heap-dataset", episode)
    world = PhysicsWorld(config=bench_sim(trial=TrialConfig(jaw_shake=False)), bin=True)
    drop_heap(load_heap_objects(config, rng), rng, world=world)
    camera = render.sample_cameras(rng, 1, config.camera)[0]
    rows = {g: [] for g in GRIPPERS}
    states = []
    checkers = CheckerCache()  # the meshes' collision checkers, for every state
    for step in range(config.step_limit()):
        if not world.keys:
            break
        srng = derive_rng(config.seed, "heap-dataset", episode, step)
        step_rows, plans, supervisor, image_id, reasons = _label_step(
            world, camera, config, srng, episode, step, checkers
        )
        for g in GRIPPERS:
            if step_rows[g] is not None:
                rows[g].append(step_rows[g])
        explore = srng.random() < config.epsilon and bool(plans)
        chosen = plans[int(srng.integers(len(plans)))] if explore else supervisor.plan
        state = {
            "step": step,
            "image_id": image_id,
            "keys": list(world.keys),
            "poses": {k: world.pose(k).tolist() for k in world.keys},
            "T_world_camera": camera.T_world_camera.tolist(),
            "action": "random" if explore else "supervisor",
            "gripper": chosen.kind,
            "reasons": reasons,
        }
        record = execute_attempt(world, camera, Planned(chosen, "", supervisor.key), srng)
        state.update(success=bool(record["success"]), outcome=record["outcome"])
        states.append(state)
        if chosen.declined:
            break  # the supervisor sees nothing to grasp and no candidate was drawn
    return (
        _concat(rows["parallel_jaw"], "parallel_jaw", config),
        _concat(rows["suction"], "suction", config),
        states,
    )


def _label_step(world, camera, config, rng, episode, step, checkers=None):
    """Render, sample, label and cut the thumbnails of one step.

    ``checkers``: a :class:`~dexnet.bench.heap_oracle.CheckerCache` shared by the
    supervisor, the judge and the episode's states (the labels do not depend on it).
    """
    from dexnet import render
    from dexnet.bench.heap_judge import HeapJudge
    from dexnet.bench.heap_oracle import plan_heap_oracle
    from dexnet.bench.judge import BenchPlan
    from dexnet.policy import Observation
    from dexnet.policy.candidates import grasp_poses
    from dexnet.policy.config import AntipodalSamplerConfig, SuctionSamplerConfig
    from dexnet.policy.image_samplers import antipodal_candidates, suction_candidates

    depth, labels = render.render(world.scene(), camera, backend=config.backend)
    noisy = render.add_noise(depth, rng, config.noise)
    mask = labels >= render.LABEL_FIRST_OBJECT
    intr = camera.intrinsics
    image_id = episode * HEAP_IMAGE_STRIDE + step
    scored = []
    supervisor = plan_heap_oracle(
        "composite", world, camera.T_world_camera, rng, config.supervisor_samples,
        collect=scored, checkers=checkers,
    )  # fmt: skip
    batches, plans = {}, []
    g = world.parallel_jaw
    if mask.any():
        observation = Observation.create(noisy, intr, mask, camera.T_world_camera)
        if config.jaw_candidates:
            jaws = antipodal_candidates(
                observation, g.max_width, AntipodalSamplerConfig(), rng,
                num_grasps=config.jaw_candidates, gripper=g,
            )  # fmt: skip
            batches["parallel_jaw"] = jaws
            poses = grasp_poses(jaws, intr)
            plans += [BenchPlan("parallel_jaw", T, None, g.max_width) for T in poses]
        if config.suction_candidates:
            cups = suction_candidates(
                observation, SuctionSamplerConfig(), rng, num_grasps=config.suction_candidates
            )
            batches["suction"] = cups
            plans += [BenchPlan("suction", T, None) for T in grasp_poses(cups, intr)]
    mixed = _mixing(supervisor.plan, scored, intr, noisy.shape, config, g.max_width)
    judge = HeapJudge(world, camera.T_world_camera, checkers)
    every = plans + [p for p, _ in mixed]
    verdicts = judge.judge_many(every, rng)
    reasons = {kind: {} for kind in GRIPPERS}
    for plan, verdict in zip(every, verdicts, strict=True):
        counts = reasons[plan.kind]
        counts[verdict.reason] = counts.get(verdict.reason, 0) + 1
    step_rows = {}
    for gripper in GRIPPERS:
        index = [i for i, p in enumerate(every) if p.kind == gripper]
        extra = [b for p, b in mixed if p.kind == gripper]
        batch = batches.get(gripper)
        step_rows[gripper] = _rows(
            gripper, noisy, batch, extra, [verdicts[i] for i in index], world, config, image_id
        )
    return step_rows, plans, supervisor, image_id, reasons


def _mixing(supervisor, scored, intrinsics, shape, config, opening: float):
    """The supervisor's grasps as image candidates [(BenchPlan, candidates)] (8.2.4).

    Its executed plan first, then per gripper the ``supervisor_mixing`` best-scored
    candidates of its search (``scored``: ``(gripper, key, metric, T_camera_grasp, width)``),
    each kept when it is an image grasp: a jaw grasp approaching within ``MIXING_MAX_TILT``
    of the optical axis, a cup facing the camera, the center inside the image.
    """
    from dexnet.bench.judge import BenchPlan

    plans = []
    if not supervisor.declined and supervisor.pose is not None:
        plans.append(supervisor)
    for gripper in GRIPPERS:
        mine = [c for c in scored if c[0] == gripper]
        order = sorted(range(len(mine)), key=lambda i: -mine[i][2])[: config.supervisor_mixing]
        for i in order:
            _, _, _, T, width = mine[i]
            if plans and plans[0].kind == gripper and np.array_equal(T, plans[0].pose):
                continue  # the executed grasp, already first
            plans.append(BenchPlan(gripper, T, None, width if gripper == "parallel_jaw" else None))
    out = []
    for plan in plans:
        candidates = _image_candidate(plan, intrinsics, shape, config, opening)
        if candidates is not None:
            out.append((plan, candidates))
    return out


def _image_candidate(plan, intrinsics, shape, config, opening: float):
    """``plan`` as a one-grasp candidate batch of the image, or None if it is not one."""
    from dexnet.policy.candidates import ParallelJawCandidates, SuctionCandidates
    from dexnet.render.image_grasps import in_image, project_grasps, project_suction_grasps

    T = np.asarray(plan.pose)
    margin = 0.5 * config.thumbnail.crop_size
    if plan.kind == "suction":
        batch = project_suction_grasps(T[None, :3, 3], T[None, :3, 2], np.eye(4), intrinsics)
        ok = batch.approach_angles[0] < 0.5 * np.pi
        candidates = SuctionCandidates(batch)
    else:
        if np.arccos(np.clip(T[2, 2], -1.0, 1.0)) > MIXING_MAX_TILT:
            return None
        width = plan.width_m or opening
        batch = project_grasps(None, np.eye(4), intrinsics, centers=T[None, :3, 3],
                               axes=T[None, :3, 0], widths=np.array([width]))  # fmt: skip
        ok = True
        candidates = ParallelJawCandidates(batch, opening)
    if not (ok and in_image(batch.centers, shape, margin)[0]):
        return None
    return candidates


def _rows(gripper, depth, batch, extra, verdicts, world, config, image_id):
    """One step's rows of one gripper (None when it has none)."""
    from dexnet.data.schema import schema_for
    from dexnet.render.thumbnails import grasp_thumbnails, suction_thumbnails

    parts = ([batch] if batch is not None and len(batch) else []) + list(extra)
    if not parts:
        return None
    grasps = type(parts[0]).concatenate(parts).grasps  # the candidates' own concatenation
    if gripper == "parallel_jaw":
        thumbs = grasp_thumbnails(depth, grasps, config.thumbnail)
    else:
        thumbs = suction_thumbnails(depth, grasps, config.thumbnail)
    n = len(verdicts)
    sampled = n - len(extra)
    pool = _pool_index(config)
    rows = {
        "depth_images": thumbs[..., None],
        "grasp_depths": grasps.depths,
        "grasp_centers": grasps.centers,
        "labels": np.array([v.success for v in verdicts], dtype=np.uint8),
        "metrics": np.array([v.quality for v in verdicts], dtype=np.float32),
        "object_ids": np.array(
            [pool[v.target.split("#")[0]] if v.target else -1 for v in verdicts]
        ),
        "pose_ids": np.zeros(n),
        "image_ids": np.full(n, image_id),
        "grasp_ids": np.array(list(range(sampled)) + [-1] * len(extra)),  # -1: the supervisor's
    }
    if gripper == "parallel_jaw":
        rows.update(
            grasp_angles=grasps.angles,
            grasp_widths=grasps.widths,
            collision_free=np.array([v.reason != "collision" for v in verdicts], dtype=np.uint8),
        )
    else:
        rows.update(approach_angles=grasps.approach_angles, approach_image_angles=grasps.angles)
    schema = schema_for(gripper, config.thumbnail.size)
    return {k: np.asarray(v).astype(schema[k].dtype) for k, v in rows.items()}


def pool_keys(config: HeapDatasetConfig) -> list[str]:
    """metadata['objects'] of a heap dataset: every key its heaps may hold, in group order.

    The whole training pool (builtin then random_urdfs 000-799, whatever ``urdf_pool``; then
    the procedural group if any), or the held-out groups for ``objects='test'``;
    ``object_ids`` index this list, so the indices of datasets without procedural objects
    are unchanged.
    """
    if config.objects == "test":
        return [k for keys in heap_groups(config) for k in keys]
    return [k for group in training_pool(None, config.procedural_pool) for k in group]


def _pool_index(config: HeapDatasetConfig) -> dict[str, int]:
    """Key → its index in :func:`pool_keys`."""
    return {k: i for i, k in enumerate(pool_keys(config))}


def _concat(blocks, gripper, config):
    from dexnet.data.schema import schema_for

    schema = schema_for(gripper, config.thumbnail.size)
    if not blocks:
        return {k: np.zeros((0, *s.shape), s.dtype) for k, s in schema.items()}
    return {k: np.concatenate([b[k] for b in blocks]).astype(s.dtype) for k, s in schema.items()}


def _episode_task(episode: int, out: str, config_json: str) -> int:
    """Roll out one episode into ``OUT/units/`` (atomic; skipped when done)."""
    config = HeapDatasetConfig.model_validate_json(config_json)
    path = Path(out) / "units" / f"episode-{episode:05d}.npz"
    if path.is_file():
        return -1
    pj, su, states = heap_episode(config, episode)
    tmp = path.with_name(path.name + ".tmp.npz")
    arrays = {f"parallel_jaw/{k}": v for k, v in pj.items()}
    arrays.update({f"suction/{k}": v for k, v in su.items()})
    np.savez(tmp, states=np.array(json.dumps(states)), **arrays)
    os.replace(tmp, path)
    return len(pj["labels"]) + len(su["labels"])


def generate_heap_dataset(
    out: str | Path,
    config: HeapDatasetConfig | None = None,
    executor: str = "local",
    workers: int | None = None,
    progress=None,
) -> dict:
    """Roll out every episode (resuming), then pack both grippers' datasets.

    Parameters
    ----------
    out : str or Path
        Output folder (created); ``OUT/parallel_jaw/``, ``OUT/suction/``, ``OUT/states/``,
        ``OUT/units/``, ``config.json`` and the card (module docstring).
    config : HeapDatasetConfig, optional
        Settings (default: ``HeapDatasetConfig()``).
    executor : str
        Executor name for the episodes (:func:`~dexnet.data.executors.get_executor`).
    workers : int, optional
        Worker count of the executor (None: the CPU count).
    progress : callable, optional
        Called as ``progress(done, total)`` after each finished episode.

    Returns
    -------
    dict
        ``failed`` (episode → error), per gripper ``rows``, ``positive_rate``,
        ``supervisor_rows`` and ``supervisor_positive_rate`` (None without supervisor rows),
        and ``card`` (:func:`write_heap_card`).

    Raises
    ------
    DatasetError
        ``out`` holds a heap dataset of another config or labelling version.
    """
    import dexnet
    from dexnet.data.config import fingerprint
    from dexnet.data.dataset import ShardWriter, TrainingDataset
    from dexnet.data.executors import TaskFailure, get_executor
    from dexnet.data.schema import schema_for
    from dexnet.errors import DatasetError

    config = config or HeapDatasetConfig()
    out = Path(out).resolve()
    (out / "units").mkdir(parents=True, exist_ok=True)
    fp = fingerprint(config, omit_defaults=_LATER_FIELDS)
    # an episode does not depend on how many there are: a run with more (or fewer) episodes
    # reuses the units of the same settings, so a dataset grows without redoing them
    one = config.model_copy(update={"episodes": 1})
    units_fp = f"{fingerprint(one, omit_defaults=_LATER_FIELDS)}-v{LABELS_VERSION}"
    stamp = out / "config.json"
    if stamp.is_file() and json.loads(stamp.read_text()).get("units") != units_fp:
        raise DatasetError(
            f"{out} holds a heap dataset made with another config or labelling version "
            f"(this one: v{LABELS_VERSION}); use a new folder"
        )
    stamp.write_text(
        json.dumps({"fingerprint": fp, "units": units_fp, "config": config.model_dump(mode="json")})
    )
    for leftover in (out / "units").glob("*.tmp.npz"):
        leftover.unlink()
    task = partial(_episode_task, out=str(out), config_json=config.model_dump_json())
    failed = {}
    pool = get_executor(executor, workers)
    try:
        for done, (episode, result) in enumerate(pool.map(task, range(config.episodes)), 1):
            if isinstance(result, TaskFailure):
                failed[int(episode)] = result.error
            if progress is not None:
                progress(done, config.episodes)
    finally:
        pool.close()
    summary = {"failed": failed}
    if (out / "states").exists():  # written again from the units, as the datasets are
        shutil.rmtree(out / "states")
    (out / "states").mkdir()
    schemas = {g: schema_for(g, config.thumbnail.size) for g in GRIPPERS}
    writers = {}
    for gripper in GRIPPERS:
        if (out / gripper).exists():  # packed again from the units: they are the record
            shutil.rmtree(out / gripper)
        metadata = {
            "fingerprint": fp, "labels_version": LABELS_VERSION, "kind": gripper,
            "gripper": gripper, "seed": config.seed,
            "config": config.model_dump(mode="json"), "dexnet": dexnet.__version__,
            "heap": True, "failures": {str(k): v for k, v in failed.items()},
            "objects": pool_keys(config), "held_out_objects": config.objects == "test",
        }  # fmt: skip
        writers[gripper] = ShardWriter(out / gripper, schemas[gripper], config.shard_rows, metadata)
    for episode in range(config.episodes):
        if episode in failed:
            continue
        name = f"episode-{episode:05d}"
        with np.load(out / "units" / f"{name}.npz") as unit:
            (out / "states" / f"{name}.json").write_text(str(unit["states"]))
            for gripper, writer in writers.items():
                rows = {k: unit[f"{gripper}/{k}"] for k in schemas[gripper]}
                if len(rows["labels"]):
                    writer.append(rows)
    for gripper, writer in writers.items():
        writer.close(complete=not failed)
        dataset = TrainingDataset(out / gripper, allow_incomplete=bool(failed))
        labels = dataset.read("labels") if len(dataset) else np.zeros(0)
        mixed = dataset.read("grasp_ids") == -1 if len(dataset) else np.zeros(0, bool)
        summary[gripper] = {
            "rows": len(dataset),
            "positive_rate": float(np.mean(labels)) if len(labels) else float("nan"),
            "supervisor_rows": int(mixed.sum()),
            "supervisor_positive_rate": float(np.mean(labels[mixed])) if mixed.any() else None,
        }
    summary["card"] = write_heap_card(out, config, summary)
    return summary


def write_heap_card(out: Path, config: HeapDatasetConfig, summary: dict) -> dict:
    """Write ``OUT/card.md`` and ``card.json``; return the card.

    Rows, positive rates and label reasons per gripper, and the executed actions with their
    physics outcomes, from the packed datasets and the states.

    Parameters
    ----------
    out : Path
        Heap dataset folder; its ``states/episode-*.json`` are read.
    config : HeapDatasetConfig
        The dataset's settings (quoted in the card).
    summary : dict
        Per gripper the packed datasets' ``rows``, ``positive_rate``, ``supervisor_rows``
        and ``supervisor_positive_rate`` (as :func:`generate_heap_dataset` builds them).

    Returns
    -------
    dict
        ``epsilon``, ``episodes``, ``steps``, ``objects``, per gripper the summary plus
        ``reasons`` (label reason → count), and ``executed`` ("<action> <gripper>" →
        ``attempts`` and ``held``).
    """
    from dexnet.bench.heap_judge import HEAP_REASONS

    steps = []
    for path in sorted((out / "states").glob("episode-*.json")):
        steps += json.loads(path.read_text())
    card = {"epsilon": config.epsilon, "episodes": config.episodes, "steps": len(steps),
            "objects": config.objects}  # fmt: skip
    for gripper in GRIPPERS:
        counts = {r: 0 for r in HEAP_REASONS}
        for step in steps:
            for reason, n in step.get("reasons", {}).get(gripper, {}).items():
                counts[reason] = counts.get(reason, 0) + n
        card[gripper] = {**summary[gripper], "reasons": counts}
    executed = {}
    for step in steps:
        key = (step["action"], step["gripper"])
        row = executed.setdefault(f"{key[0]} {key[1]}", {"attempts": 0, "held": 0})
        row["attempts"] += 1
        row["held"] += int(step["success"])
    card["executed"] = executed
    (out / "card.json").write_text(json.dumps(card, indent=1))
    pool = ""
    if config.objects != "test" and (config.urdf_pool is not None or config.procedural_pool):
        last = 799 if config.urdf_pool is None else config.urdf_pool - 1
        if config.procedural_pool:
            pool = (f" (built-ins, random_urdfs 000-{last:03d}, procedural "
                    f"0-{config.procedural_pool - 1} of each training family)")  # fmt: skip
        else:  # the wording of the cards made before the procedural group
            pool = f" (built-ins and random_urdfs 000-{last:03d})"
    lines = [
        "# Heap dataset", "",
        f"{config.episodes} heaps of {config.num_objects} "
        f"{'held-out' if config.objects == 'test' else 'training'} objects{pool}, ε = "
        f"{config.epsilon:g} (P(a random candidate is executed)), {len(steps)} steps; "
        f"{config.jaw_candidates} + {config.suction_candidates} image candidates per step, "
        f"the supervisor's executed grasp and up to {config.supervisor_mixing} of its "
        "best-scored per gripper (mixing, 8.2.4), where they are image grasps; full-state "
        "labels (`dexnet.bench.heap_judge`).", "",
        "| gripper | rows | positive | supervisor's rows (positive) | "
        + " | ".join(HEAP_REASONS) + " |",
        "|---|---|---|---|" + "---|" * len(HEAP_REASONS),
    ]  # fmt: skip
    for gripper in GRIPPERS:
        row = card[gripper]
        total = max(sum(row["reasons"].values()), 1)
        shares = " | ".join(f"{100 * row['reasons'][r] / total:.1f} %" for r in HEAP_REASONS)
        rate = row.get("supervisor_positive_rate")
        mixed = (
            f"{row.get('supervisor_rows', 0)} ({'–' if rate is None else f'{100 * rate:.1f} %'})"
        )
        lines.append(
            f"| {gripper} | {row['rows']} | {100 * row['positive_rate']:.1f} % | {mixed} | "
            f"{shares} |"
        )
    lines += ["", "| executed | attempts | held |", "|---|---|---|"]
    for name, row in sorted(executed.items()):
        lines.append(f"| {name} | {row['attempts']} | {row['held']} |")
    (out / "card.md").write_text("\n".join(lines) + "\n")
    return card


def _prepare_one(key: str) -> int:
    """Decompose one training object as the heap world will (cached on disk); its part count."""
    from dexnet import objects
    from dexnet.bench.settings import bench_objects, bench_sim
    from dexnet.sim.decompose import collision_shape

    obj = objects.load(key, bench_objects())
    return len(collision_shape(obj.mesh, bench_sim().decomposition).parts)


def prepare_heap_objects(
    executor: str = "local",
    workers: int | None = None,
    progress=None,
    urdf_pool: int | None = None,
    limit: int | None = None,
    procedural_pool: int = 0,
) -> dict:
    """Decompose every training object of the heaps once (CoACD, cached on disk).

    A heap world decomposes each new object into the convex parts the physics collides
    (~15 s an object); done once here, rollouts never wait for it.

    Parameters
    ----------
    executor : str
        Executor name (:func:`~dexnet.data.executors.get_executor`).
    workers : int, optional
        Worker count of the executor (None: the CPU count).
    progress : callable, optional
        Called as ``progress(done, total)`` after each object.
    urdf_pool : int, optional
        As in :class:`HeapDatasetConfig` (None: random_urdfs 000-799).
    limit : int, optional
        Keep the first objects only (builtins first); None: all.
    procedural_pool : int
        As in :class:`HeapDatasetConfig` (0: no procedural objects).

    Returns
    -------
    dict
        ``decomposed`` (count) and ``failed`` (key → error).
    """
    from dexnet.data.executors import TaskFailure, get_executor

    keys = [k for group in training_pool(urdf_pool, procedural_pool) for k in group][:limit]
    failed, done = {}, 0
    pool = get_executor(executor, workers)
    try:
        for n, (key, result) in enumerate(pool.map(_prepare_one, keys), 1):
            if isinstance(result, TaskFailure):
                failed[key] = result.error
            else:
                done += 1
            if progress is not None:
                progress(n, len(keys))
    finally:
        pool.close()
    return {"decomposed": done, "failed": failed}
