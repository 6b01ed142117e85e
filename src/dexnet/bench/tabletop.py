"""Single-object tabletop benchmark (Dex-Net 2.0 / 3.0 evaluation protocol, thesis 4.4, 7.7).

Trial ``t`` draws, from ``derive_rng(seed, "bench", t)``: a held-out object, a stable pose
(by its probability), a planar pose and a camera. The object is placed in a
:class:`dexnet.sim.PhysicsWorld` and settled; that settled pose is the truth rendered (with
sensor noise and the object's segmentation mask) and judged against. Every policy plans on
the same observation (generator ``derive_rng(seed, "bench", t, policy)``), and its grasp is
judged analytically and in physics from the same world snapshot (:mod:`dexnet.bench.judge`).

Records go to ``trials.jsonl`` as they are made. A record is reused by a rerun when its
``fingerprint`` (run settings + the policy's identity, not the trial count) matches, so an
interrupted or extended run resumes where it stopped.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

import numpy as np
from pydantic import Field

from dexnet.bench.judge import BenchPlan, judge_analytic, judge_physics
from dexnet.bench.oracle import plan_oracle
from dexnet.bench.policies import BenchPolicy, resolve_policies
from dexnet.bench.records import RecordLog
from dexnet.bench.settings import BenchSettings, bench_noise
from dexnet.data.seeding import derive_rng
from dexnet.errors import DexnetError
from dexnet.render.config import CameraSamplingConfig, PlanarPoseConfig

__all__ = [
    "TabletopConfig",
    "TabletopResult",
    "bench_noise",
    "render_trial",
    "run_tabletop",
]

TRIALS_FILE = "trials.jsonl"


class TabletopConfig(BenchSettings):
    """Settings of a tabletop benchmark run (all but ``trials`` enter the fingerprint)."""

    count_field: ClassVar[str] = "trials"

    seed: int = Field(
        0, ge=0, description="Global seed; trial t uses derive_rng(seed, 'bench', t)."
    )
    trials: int = Field(10, ge=0, description="Number of trials (scenes).")
    camera: CameraSamplingConfig = Field(default_factory=CameraSamplingConfig)
    planar: PlanarPoseConfig = Field(default_factory=PlanarPoseConfig)


@dataclass
class TabletopResult:
    """Records of the requested trials and policies, and the per-policy summary.

    ``summary`` rows hold :data:`~dexnet.bench.SUMMARY_COLUMNS` (the columns of results.csv)
    and the policy's ``"gripper"`` (``BenchPolicy.gripper``) for the report's table.
    """

    records: list[dict]
    summary: list[dict]
    policies: list[str]
    notes: list[str] = field(default_factory=list)
    reused: int = 0


class _Scene:
    """Objects and stable poses loaded once per run."""

    def __init__(self, config: TabletopConfig):
        from dexnet.objects.splits import heldout_keys

        keys = list(config.objects) if config.objects else heldout_keys(config.source)
        if not keys:
            raise DexnetError(f"no evaluation objects in source {config.source!r}")
        self.keys = keys
        self.object_config = config.objects_config()
        self._cache: dict[str, tuple] = {}

    def object(self, key: str):
        if key not in self._cache:
            from dexnet import objects

            obj = objects.load(key, self.object_config)
            self._cache[key] = (obj, objects.stable_poses(obj))
        return self._cache[key]


def _make_trial(config: TabletopConfig, scene: _Scene, t: int):
    """World, settled pose, camera and observation of trial ``t``."""
    from dexnet import render
    from dexnet.policy import Observation
    from dexnet.sim import PhysicsWorld

    rng = derive_rng(config.seed, "bench", t)
    key = scene.keys[int(rng.integers(len(scene.keys)))]
    obj, poses = scene.object(key)
    if poses:
        p = np.array([s.probability for s in poses], dtype=np.float64)
        index = int(rng.choice(len(poses), p=p / p.sum()))
        T_table_obj = poses[index].T_table_obj
    else:  # no stable pose computed: rest on its lowest point and let physics settle it
        index, T_table_obj = -1, np.eye(4)
        T_table_obj[2, 3] = -obj.mesh.bounds[0, 2]
    x, y, theta = render.sample_planar_poses(rng, 1, config.planar)[0]
    camera = render.sample_cameras(rng, 1, config.camera)[0]
    world = PhysicsWorld(config=config.sim)
    world.add_object(obj, key)
    world.place_object(key, render.planar_pose(x, y, theta) @ T_table_obj)
    world.settle()
    T_world_obj = world.pose(key)
    depth, labels = render.render(world.scene(), camera, backend=config.backend)
    noisy = render.add_noise(depth, rng, config.noise)
    mask = labels == render.LABEL_FIRST_OBJECT
    observation = None
    try:
        observation = Observation.create(noisy, camera.intrinsics, mask, camera.T_world_camera)
    except DexnetError:
        pass  # e.g. the object is out of view: every policy declines
    info = {"object": key, "stable_pose": index, "planar": [float(x), float(y), float(theta)]}
    return world, obj, T_world_obj, camera, observation, info


def render_trial(config: TabletopConfig, t: int):
    """The scene of trial ``t``, as every policy of a run sees it.

    Parameters
    ----------
    config : TabletopConfig
        Objects, planar pose, camera, noise, physics and render settings, and the seed.
    t : int
        Trial index; the object, its stable pose, planar pose, camera and noise come from
        ``derive_rng(config.seed, "bench", t)``.

    Returns
    -------
    world : dexnet.sim.PhysicsWorld
        With the object settled on the table.
    obj : GraspableObject
    T_world_obj : (4, 4) float64
        Settled pose (world = table frame, z up), meters.
    camera : dexnet.render.Camera
        ``camera.T_world_camera`` (4, 4) float64, ``camera.intrinsics``.
    observation : dexnet.policy.Observation or None
        Noisy depth (float32 meters) and mask (None when the object is out of view).
    info : dict
        ``object`` key, ``stable_pose`` index (-1: none computed), ``planar`` pose
        (x, y in meters, θ in radians, world frame).
    """
    return _make_trial(config, _Scene(config), t)


def _plan(bp: BenchPolicy, observation, obj, T_world_obj, camera, rng, config, world):
    """A :class:`BenchPlan` and an error message ('' if none)."""
    start = time.perf_counter()
    if bp.oracle_kind is not None:
        plan = plan_oracle(
            bp.oracle_kind, obj, T_world_obj, camera.T_world_camera, rng,
            world.parallel_jaw, world.suction, config.oracle_samples,
        )  # fmt: skip
        return plan, "" if not plan.declined else "oracle found no collision-free grasp"
    if observation is None:
        return BenchPlan(bp.kind, None, None, declined=True), "no observation"
    try:
        action = bp.policy.plan(observation, rng=rng)
    except DexnetError as error:
        kind = bp.kind
        return BenchPlan(
            kind, None, None, declined=True, planning_time=time.perf_counter() - start
        ), str(error)
    return BenchPlan.from_action(action, time.perf_counter() - start), ""


def _run_policy(bp, config, t, world, snapshot, obj, T_world_obj, camera, observation, info):
    plan, error = _plan(
        bp, observation, obj, T_world_obj, camera,
        derive_rng(config.seed, "bench", t, bp.name), config, world,
    )  # fmt: skip
    record = {
        "fingerprint": config.fingerprint(bp.identity),
        "trial": t,
        "policy": bp.name,
        **info,
        "gripper": plan.kind,
        "q": plan.q,
        "declined": plan.declined,
        "planning_time": plan.planning_time,
        "analytic_success": False,
        "robust": False,
        "analytic_quality": None,
        "analytic_reason": "declined",
        "physics_success": False,
        "reason": "declined",
        "outcome": "declined",
        "detail": error,
        "pose": None if plan.pose is None else np.round(plan.pose, 9).tolist(),
    }
    if plan.declined or plan.pose is None:
        return record
    verdict = judge_analytic(
        plan, obj, T_world_obj, camera.T_world_camera,
        derive_rng(config.seed, "bench", t, bp.name, "judge"), world.parallel_jaw, world.suction,
    )  # fmt: skip
    world.restore(snapshot)
    outcome = judge_physics(world, plan, camera.T_world_camera)
    record.update(
        analytic_success=verdict.success,
        robust=verdict.robust,
        analytic_quality=verdict.quality,
        analytic_reason=verdict.reason,
        physics_success=bool(outcome.success),
        reason=outcome.reason,
        outcome=outcome.outcome,
        detail=outcome.detail,
    )
    return record


def run_tabletop(
    out: str | Path,
    config: TabletopConfig | None = None,
    policies: Sequence[str] | None = None,
    model_pj=None,
    model_suction=None,
    progress: Callable[[int, int], None] | None = None,
    report: bool = True,
) -> TabletopResult:
    """Run (or resume) the tabletop benchmark and write its report directory.

    Parameters
    ----------
    out : str or Path
        Report directory: ``trials.jsonl``, ``results.csv``, ``report.md``, PNG plots.
    config : TabletopConfig, optional
    policies : sequence of str, optional
        Bench names (:data:`dexnet.bench.BENCH_POLICIES`); default every available one.
    model_pj, model_suction : str, path or model, optional
        GQ-CNN models; policies that need a missing model are skipped with a note.
    progress : callable, optional
        Called as ``progress(done, total)`` after each trial.
    report : bool
        Write ``results.csv``, ``report.md`` and plots (``trials.jsonl`` is always written).

    Returns
    -------
    TabletopResult
    """
    from dexnet.bench.metrics import summarize

    config = config or TabletopConfig()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    bench, notes = resolve_policies(policies, model_pj, model_suction)
    scene = _Scene(config)
    records = []
    with RecordLog(out / TRIALS_FILE, index_field="trial") as log:
        for t in range(config.trials):
            todo = []
            for bp in bench:
                hit = log.get(config.fingerprint(bp.identity), t, bp.name)
                if hit is not None:
                    records.append(hit)
                else:
                    todo.append(bp)
            if todo:
                world, obj, T_world_obj, camera, observation, info = _make_trial(config, scene, t)
                snapshot = world.snapshot()
                for bp in todo:
                    world.restore(snapshot)
                    args = (world, snapshot, obj, T_world_obj, camera, observation, info)
                    records.append(log.add(_run_policy(bp, config, t, *args)))
            if progress is not None:
                progress(t + 1, config.trials)
    names = [bp.name for bp in bench]
    records.sort(key=lambda r: (r["trial"], names.index(r["policy"])))
    summary = summarize(records, names)
    for row, bp in zip(summary, bench, strict=True):
        row["gripper"] = bp.gripper  # for the report's table; results.csv keeps SUMMARY_COLUMNS
    result = TabletopResult(records, summary, names, notes, log.reused)
    if report:
        from dexnet.bench.report import write_report

        write_report(out, result, title="Tabletop benchmark", config=config)
    return result
