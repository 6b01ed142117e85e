"""Bin-picking benchmark (Dex-Net 2.1 protocol, thesis 5.3): clear a heap with one policy.

Episode ``e`` drops ``num_objects`` held-out objects into the bin with physics
(``derive_rng(seed, "bench-bin", e)``) and fixes a camera; every policy starts from that same
settled heap (a world snapshot). An attempt renders the bin (noisy depth, mask = all
objects), plans, and executes in physics; a held object is removed and the heap settles
(escaped objects are re-dropped). The episode stops when the bin is empty, after
``max_failures_same_object`` failures in a row on one object (5, the thesis's rule [5.3]),
after ``max_consecutive_failures`` failures in a row, or after ``max_attempts``.

Every attempt records its outcome in the fixed vocabulary of
:data:`dexnet.sim.outcome.OUTCOMES` (missed, collision with an object / the bin / the table,
slipped during the lift, dropped in transport, no seal, seal broken, several objects, left
the bin, declined), with the body hit and the phase; the report counts them per policy
(``reasons.csv``) and :mod:`dexnet.bench.replay` re-runs one attempt to draw it.

Picks per hour charge each attempt its planning time plus a fixed ``motion_time_s``: the
thesis's own sensing-and-motion time per attempt, 7.2 s (derived in the field's description
from Table 5.2).

The full-state oracles (``oracle``, ``oracle-suction``, ``oracle-composite``) plan on the
true heap instead of the image (:func:`dexnet.bench.heap_oracle.plan_heap_oracle`: the best
collision-free robust grasp on the unpinned objects on top) and are executed like any other
plan. An attempt succeeds when the object is lifted and transported, as the thesis's bin
benchmark counts a grasp that moved the object to the receptacle [5.3]: jaws are not shaken
(``BinBenchConfig.sim``), unlike the tabletop's Dex-Net 2.0 criterion [4.4].
"""

from __future__ import annotations

import csv
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

from pydantic import Field

from dexnet.bench.judge import BenchPlan, judge_physics
from dexnet.bench.metrics import average_precision, wilson_interval
from dexnet.bench.policies import resolve_policies
from dexnet.bench.records import RecordLog
from dexnet.bench.report import outcome_table, reason_rows
from dexnet.bench.settings import BenchSettings, bench_sim
from dexnet.data.seeding import derive_rng
from dexnet.errors import DexnetError
from dexnet.render.config import CameraSamplingConfig
from dexnet.sim.config import SimConfig, TrialConfig
from dexnet.viz.bench import save_picks_curve

__all__ = [
    "BIN_COLUMNS",
    "REASON_COLUMNS",
    "BinBenchConfig",
    "BinResult",
    "push_step",
    "repeated_failures",
    "run_attempt",
    "run_bin",
    "start_episode",
]

EPISODES_FILE = "episodes.jsonl"
#: Columns of the bin benchmark's ``reasons.csv`` (one row per policy and outcome).
REASON_COLUMNS = ("policy", "outcome", "count", "attempts", "share")
#: Robot sensing and motion per attempt, s (see ``BinBenchConfig.motion_time_s``).
MOTION_TIME_S = 7.2
#: Columns of the bin benchmark's ``results.csv``.
BIN_COLUMNS = (
    "policy", "episodes", "attempts", "picks", "success_rate", "ci_low", "ci_high",
    "cleared", "picks_per_hour", "planning_time_s", "wall_time_s", "ap", "declined",
    "executed_success_rate",
)  # fmt: skip


class BinBenchConfig(BenchSettings):
    """Settings of a bin-picking run (all but ``episodes`` enter the fingerprint)."""

    count_field: ClassVar[str] = "episodes"

    episodes: int = Field(1, ge=0, description="Heaps to clear, per policy.")
    num_objects: int = Field(5, ge=1, description="Objects dropped into the bin.")
    max_attempts: int | None = Field(None, ge=1, description="Default 2 × num_objects + 10.")
    max_consecutive_failures: int = Field(10, ge=1, description="Stop after this many in a row.")
    max_failures_same_object: int | None = Field(
        5,
        ge=1,
        description="Stop after this many failed attempts in a row on one object, as the "
        "thesis's bin episodes end after 5 consecutive failed grasps on the same object "
        "[5.3]. The object is the planned target (the supervisors) or the first object the "
        "gripper touched (image policies). None: only max_consecutive_failures.",
    )
    motion_time_s: float = Field(
        MOTION_TIME_S,
        ge=0,
        description="Sensing and robot motion per attempt, s, charged on top of the measured "
        "planning time. From the thesis's own numbers: its picks per hour are the success "
        "rate times a fixed number of attempts per hour [5.3.2], and Table 5.2 (and 5.3) "
        "give, at every heap size, 3600 s × success / PPH = 8.14 s per attempt for every "
        "GQ-CNN policy (Dex-Net 2.1 ε = 0.9: 3600 × 0.94 / 416 = 8.13 s; Dex-Net 2.0: "
        "3600 × 0.92 / 407 = 8.14 s) and 7.17 s for the image-based force-closure baseline "
        "(3600 × 0.54 / 271), whose planning from edge detection is near instant. The "
        "0.97 s between them is the GQ-CNN's planning (0.7-0.9 s in Tables 4.3 and 4.4), so "
        "sensing and motion are 7.2 s and planning comes on top. Dex-Net 4.0 [8.4.5] counts "
        "slower attempts on another setup (two grippers, a PhoXi scanner): 310 picks per hour "
        "at 95 % are 3600 × 0.95 / 310 = 11.0 s per attempt, planning included.",
    )
    sim: SimConfig = Field(
        default_factory=lambda: bench_sim(trial=TrialConfig(jaw_shake=False)),
        description="The physics world. A bin attempt succeeds when the object is lifted and "
        "transported (to the receptacle) [5.3], for both grippers: no shake, which is the "
        "tabletop's Dex-Net 2.0 criterion [4.4] (``trial.jaw_shake``).",
    )
    camera: CameraSamplingConfig = Field(default_factory=CameraSamplingConfig.dexnet_2_1)
    oracle_objects: int = Field(
        3, ge=1, description="Objects from the top of the heap the oracle considers."
    )

    def attempt_limit(self) -> int:
        """The attempt limit of one episode."""
        return self.max_attempts or 2 * self.num_objects + 10


@dataclass
class BinResult:
    """Episode records (each with its attempts) and one summary row per policy."""

    records: list[dict]
    summary: list[dict]
    policies: list[str]
    notes: list[str] = field(default_factory=list)
    reused: int = 0


def _heap(config: BinBenchConfig, episode: int):
    from dexnet import objects, render
    from dexnet.objects.splits import sample_heldout
    from dexnet.sim import PhysicsWorld, drop_heap

    rng = derive_rng(config.seed, "bench-bin", episode)
    if config.objects:
        keys = list(config.objects)
        picks = rng.choice(len(keys), config.num_objects, replace=len(keys) < config.num_objects)
        chosen = [keys[int(i)] for i in picks]
    else:
        chosen = sample_heldout(config.source, config.num_objects, rng)
    if not chosen:
        raise DexnetError(f"no evaluation objects in source {config.source!r}")
    world = PhysicsWorld(config=config.sim, bin=True)
    object_config = config.objects_config()
    drop_heap([objects.load(key, object_config) for key in chosen], rng, world=world)
    camera = render.sample_cameras(rng, 1, config.camera)[0]
    return world, camera, world.snapshot()


@dataclass(frozen=True)
class Planned:
    """What planning one attempt produced.

    Attributes
    ----------
    plan : BenchPlan
    error : str
        Why the plan is declined ('' if it is not, or the policy declined by itself).
    target : str or None
        The object an oracle aimed at.
    action : GraspAction or None
        The policy's action (image policies).
    depth : (H, W) float32 or None
        The noisy depth image the policy saw, meters (image policies).
    mask : (H, W) bool or None
        Its object mask.
    observation : Observation or None
        What the policy planned on (image policies, when it could be built).
    """

    plan: BenchPlan
    error: str
    target: str | None = None
    action: object = None
    depth: object = None
    mask: object = None
    observation: object = None


def plan_attempt(world, camera, bp, rng, config: BinBenchConfig) -> Planned:
    """Plan one attempt on the heap as it is now (the plan's time excludes rendering).

    Parameters
    ----------
    world : PhysicsWorld
        The heap in the bin (world = table frame, z up, meters); not changed.
    camera : dexnet.render.Camera
        Its intrinsics and ``T_world_camera``; image policies see its noisy depth render.
    bp : BenchPolicy
        The policy; an oracle (``bp.oracle_kind``) plans on the true heap instead.
    rng : numpy.random.Generator
        Sensor noise and the policy's (or oracle's) sampling.
    config : BinBenchConfig
        ``backend``, ``noise``, ``oracle_samples`` and ``oracle_objects``.

    Returns
    -------
    Planned
        The plan (``pose`` is ``T_camera_grasp``, meters) and, for image policies, what they
        saw. A policy that raises a :class:`~dexnet.errors.DexnetError` gives a declined
        plan with the error's message.
    """
    from dexnet import render
    from dexnet.policy import Observation

    if bp.oracle_kind is not None:
        from dexnet.bench.heap_oracle import plan_heap_oracle

        pick = plan_heap_oracle(
            bp.oracle_kind, world, camera.T_world_camera, rng,
            config.oracle_samples, config.oracle_objects,
        )  # fmt: skip
        error = "oracle found no collision-free grasp" if pick.plan.declined else ""
        return Planned(pick.plan, error, pick.key)
    depth, labels = render.render(world.scene(), camera, backend=config.backend)
    noisy = render.add_noise(depth, rng, config.noise)
    mask = labels >= render.LABEL_FIRST_OBJECT
    start = time.perf_counter()
    observation = None
    try:
        observation = Observation.create(noisy, camera.intrinsics, mask, camera.T_world_camera)
        action = bp.policy.plan(observation, rng=rng)
        plan = BenchPlan.from_action(action, time.perf_counter() - start)
        return Planned(plan, "", None, action, noisy, mask, observation)
    except DexnetError as exc:
        seconds = time.perf_counter() - start
        plan = BenchPlan(bp.kind, None, None, declined=True, planning_time=seconds)
        return Planned(plan, str(exc), None, None, noisy, mask, observation)


def execute_attempt(world, camera, planned: Planned, rng) -> dict:
    """Execute a planned attempt, settle the heap, re-drop escaped objects; the record.

    The record's ``outcome`` is a :data:`~dexnet.sim.outcome.OUTCOMES` name; a failed
    attempt after which an object the gripper touched lies outside the bin is ``left_bin``
    (the trial's own outcome is kept in ``trial_outcome``).

    Parameters
    ----------
    world : PhysicsWorld
        The heap; changed in place (a held object removed, the heap settled, escaped
        objects re-dropped).
    camera : dexnet.render.Camera
        Its ``T_world_camera`` (4, 4) float64 maps the plan's camera-frame pose to the world.
    planned : Planned
        What :func:`plan_attempt` returned.
    rng : numpy.random.Generator
        Re-drop positions of escaped objects.

    Returns
    -------
    dict
        ``q``, ``declined``, ``planning_time`` (s), ``gripper``, ``success``, ``reason``,
        ``detail``, ``outcome``, ``trial_outcome``, ``phase``, ``collision_with``,
        ``collided``, ``escaped`` (keys), ``object`` (the held key), ``target``,
        ``touched`` (first key contacted), and ``q_raw`` for a calibrated composite.
    """
    from dexnet.sim import escaped, redrop_escaped

    plan = planned.plan
    record = {"q": plan.q, "declined": plan.declined, "planning_time": plan.planning_time,
              "gripper": plan.kind, "success": False, "reason": "declined",
              "detail": planned.error, "outcome": "declined", "trial_outcome": "declined",
              "phase": None, "collision_with": None, "collided": None, "escaped": [],
              "object": None, "target": planned.target, "touched": None}  # fmt: skip
    q_raw = getattr(planned.action, "q_raw", None)
    if q_raw is not None:  # a calibrated composite: q is the calibrated probability
        record["q_raw"] = float(q_raw)
    if plan.declined or plan.pose is None:
        return record
    outcome = judge_physics(world, plan, camera.T_world_camera)
    record.update(success=bool(outcome.success), reason=outcome.reason, detail=outcome.detail,
                  outcome=outcome.outcome, trial_outcome=outcome.outcome, phase=outcome.phase,
                  collision_with=outcome.collision_with,
                  collided=outcome.collided_key)  # fmt: skip
    if outcome.contacted_keys:
        record["touched"] = outcome.contacted_keys[0]
    if outcome.success and outcome.object_key_contacted is not None:
        record["object"] = outcome.object_key_contacted
        world.remove_object(outcome.object_key_contacted)
    world.settle()
    record["escaped"] = out = escaped(world)
    if not outcome.success and set(out) & set(outcome.contacted_keys):
        record["outcome"] = "left_bin"
    redrop_escaped(world, rng)
    return record


def run_attempt(
    world, camera, bp, config: BinBenchConfig, episode: int, attempt: int,
    pushes: list | None = None, before_execute: Callable[[Planned], None] | None = None,
) -> dict:  # fmt: skip
    """Plan and execute attempt ``attempt`` of an episode; a memory policy learns the outcome.

    ``before_execute(planned)``, if given, sees the plan on the heap as it is before the
    attempt changes it (probes that label plans use it; it must not touch the world).

    A policy with failure memory (:class:`dexnet.policy.MemoryPolicy`) is told what the
    robot observed, the bin's scale before and after (:func:`dexnet.sim.bin_scale`, its
    own generator), never the simulator's verdict; its record gets ``"memory"``: pixels
    masked per gripper at planning, the observed success and whether a failure was stored.
    When it asks for a push first (:meth:`~dexnet.policy.MemoryPolicy.wants_push`), the push
    is planned on a fresh image and executed (:func:`push_step`) and its record appended to
    ``pushes``; a push is not a grasp attempt (success rates count grasps), but picks per
    hour charge it the motion time and its planning.

    Parameters
    ----------
    world : PhysicsWorld
        The heap; changed in place by the attempt (and the push, if any).
    camera : dexnet.render.Camera
        The episode's fixed camera.
    bp : BenchPolicy
        The policy.
    config : BinBenchConfig
        Benchmark settings (seed, noise, backend, oracle settings).
    episode, attempt : int
        Indices that, with the seed and ``bp.name``, derive the attempt's generators
        (:func:`attempt_rng`).
    pushes : list, optional
        Receives the record of a push made before this attempt (:func:`push_step`).
    before_execute : callable, optional
        ``before_execute(planned)``, called with the :class:`Planned` before execution.

    Returns
    -------
    dict
        The record of :func:`execute_attempt`, plus ``memory`` for a memory policy.
    """
    from dexnet.sim import bin_scale, picked_by_scale

    remembers = callable(getattr(bp.policy, "record", None))
    if remembers and bp.policy.wants_push():
        pushed = push_step(world, camera, bp, config, episode, attempt)
        if pushes is not None:
            pushes.append(pushed)
    rng = attempt_rng(config, episode, bp.name, attempt)
    scale = derive_rng(config.seed, "bench-bin-scale", episode, bp.name, attempt)
    before = bin_scale(world, scale) if remembers else 0.0
    planned = plan_attempt(world, camera, bp, rng, config)
    if before_execute is not None:
        before_execute(planned)
    record = execute_attempt(world, camera, planned, rng)
    if remembers and planned.action is not None and not planned.plan.declined:
        picked = picked_by_scale(before, bin_scale(world, scale))
        stored = bp.policy.record(planned.observation, planned.action, picked)
        record["memory"] = {"masked": dict(bp.policy.last_masked), "observed_success": picked,
                            "stored": stored}  # fmt: skip
    return record


def push_step(world, camera, bp, config: BinBenchConfig, episode: int, attempt: int) -> dict:
    """Render, plan the memory policy's push and execute it (before grasp ``attempt``).

    The record: ``attempt``, ``planning_time``, the push (world frame) or None when no
    segment matched a failure, and what it did: objects touched, the largest planar
    displacement of an object, which objects moved more than 5 mm, any that escaped.

    Parameters
    ----------
    world : PhysicsWorld
        The heap; changed in place by the push (settled, escaped objects re-dropped).
    camera : dexnet.render.Camera
        The episode's fixed camera.
    bp : BenchPolicy
        A memory policy (``bp.policy.plan_push``).
    config : BinBenchConfig
        Seed, noise and backend.
    episode, attempt : int
        Indices that derive the push's generator (noise, re-drops).

    Returns
    -------
    dict
        ``attempt``, ``planning_time`` (s), ``push`` (``PushAction.to_dict()``: start and end
        of the fingertips, world frame, meters; or None), ``touched`` (keys), ``max_moved``
        (largest planar displacement, m), ``moved`` (keys moved > 5 mm), ``blocked`` (what
        stopped the descent, or None) and ``escaped`` (keys).
    """
    from dexnet import render
    from dexnet.policy import Observation
    from dexnet.sim import redrop_escaped
    from dexnet.sim.heap import escaped
    from dexnet.sim.push import execute_push

    rng = derive_rng(config.seed, "bench-bin-push", episode, bp.name, attempt)
    depth, labels = render.render(world.scene(), camera, backend=config.backend)
    noisy = render.add_noise(depth, rng, config.noise)
    mask = labels >= render.LABEL_FIRST_OBJECT
    start = time.perf_counter()
    observation = Observation.create(noisy, camera.intrinsics, mask, camera.T_world_camera)
    push = bp.policy.plan_push(observation)
    record = {"attempt": attempt, "planning_time": time.perf_counter() - start, "push": None,
              "touched": [], "max_moved": 0.0, "moved": [], "escaped": [],
              "blocked": None}  # fmt: skip
    if push is None:
        return record
    outcome = execute_push(world, push.start, push.end)
    record.update(push=push.to_dict(), touched=list(outcome.contacted_keys),
                  max_moved=max(outcome.moved.values(), default=0.0),
                  moved=sorted(k for k, m in outcome.moved.items() if m > 0.005),
                  blocked=outcome.blocked, escaped=escaped(world))  # fmt: skip
    redrop_escaped(world, rng)
    return record


def start_episode(bp) -> None:
    """Before an episode's first attempt: a memory policy forgets the last heap."""
    reset = getattr(bp.policy, "reset", None)
    if callable(reset):
        reset()


def attempt_rng(config: BinBenchConfig, episode: int, policy: str, attempt: int):
    """The generator of one attempt (planning, sensor noise, re-drops).

    Parameters
    ----------
    config : BinBenchConfig
        Its ``seed``.
    episode : int
        Episode index.
    policy : str
        Bench name of the policy.
    attempt : int
        Attempt index in the episode.

    Returns
    -------
    numpy.random.Generator
        ``derive_rng(config.seed, "bench-bin", episode, policy, attempt)``.
    """
    return derive_rng(config.seed, "bench-bin", episode, policy, attempt)


def build_heap(config: BinBenchConfig, episode: int):
    """``(world, camera, snapshot)`` of episode ``episode``'s settled heap.

    Parameters
    ----------
    config : BinBenchConfig
        Objects (``objects`` or held-out ones of ``source``), ``num_objects``, physics and
        camera settings, and the seed.
    episode : int
        Episode index; the heap and camera come from ``derive_rng(seed, "bench-bin",
        episode)``.

    Returns
    -------
    world : PhysicsWorld
        The settled heap in the bin.
    camera : dexnet.render.Camera
        The sampled camera (``T_world_camera``, world = table frame).
    snapshot
        ``world.snapshot()`` of the settled heap, for ``world.restore``.

    Raises
    ------
    DexnetError
        The source has no evaluation objects.
    """
    return _heap(config, episode)


def attempt_object(record: dict) -> str | None:
    """The object an attempt was on: its planned target, else the first object touched."""
    return record.get("target") or record.get("touched")


def _failed_on_one_object(last: list[dict], count: int) -> bool:
    """Whether ``last`` are ``count`` failed attempts on one and the same object."""
    if len(last) < count or any(r["success"] for r in last):
        return False
    keys = {attempt_object(r) for r in last}
    return len(keys) == 1 and None not in keys


def _episode(world, camera, bp, config: BinBenchConfig, episode: int) -> dict:
    start_objects = len(world.keys)
    attempts: list[dict] = []
    failures = 0
    same = config.max_failures_same_object
    stop = "attempt_limit"
    pushes: list[dict] = []
    start_episode(bp)
    while world.keys and len(attempts) < config.attempt_limit():
        start = time.perf_counter()
        record = run_attempt(world, camera, bp, config, episode, len(attempts), pushes)
        # what the attempt cost this machine: render, plan, execute, settle, re-drop
        record["wall_time"] = time.perf_counter() - start
        attempts.append(record)
        failures = 0 if record["success"] else failures + 1
        if failures >= config.max_consecutive_failures:
            stop = "failures"
            break
        if same is not None and _failed_on_one_object(attempts[-same:], same):
            stop = "same_object"
            break
    if not world.keys:
        stop = "cleared"
    record = {
        "fingerprint": config.fingerprint(bp.identity),
        "episode": episode,
        "policy": bp.name,
        "objects": start_objects,
        "remaining": len(world.keys),
        "stop": stop,
        "attempts": attempts,
    }
    if pushes:
        record["pushes"] = pushes
    return record


def repeated_failures(attempts: Sequence[dict]) -> int:
    """Failed attempts right after a failure on the same object with the same gripper.

    The count the failure memory [8.4.10] is meant to bring down (object as in
    :func:`attempt_object`; declined attempts break a run).
    """
    count, previous = 0, None
    for a in attempts:
        if a["success"] or a.get("declined"):
            previous = None
            continue
        key = (attempt_object(a), a.get("gripper"))
        if key[0] is not None and key == previous:
            count += 1
        previous = key
    return count


def summarize_bin(records: Sequence[dict], policies: Sequence[str], motion_time: float):
    """One row per policy (columns :data:`BIN_COLUMNS`).

    Parameters
    ----------
    records : sequence of dict
        Episode records (``policy``, ``objects``, ``remaining``, ``attempts``, optional
        ``pushes``) as :func:`run_bin` writes them.
    policies : sequence of str
        Bench names, in row order.
    motion_time : float
        Sensing and motion charged per attempt and per executed push, seconds.

    Returns
    -------
    list of dict
        Keys :data:`BIN_COLUMNS`; rates are fractions (NaN without attempts), times are
        seconds, ``picks_per_hour`` per hour of planning plus motion, ``ap`` the average
        precision of the executed attempts' q for pick success (Tables 5.2-5.3; NaN without
        q, with one q for all, or without both outcomes), ``declined`` the attempts where
        the policy declined or found no grasp (nothing executed; counted as failed attempts in
        ``success_rate``) and ``executed_success_rate`` picks per executed attempt.
    """
    rows = []
    for name in policies:
        eps = [r for r in records if r["policy"] == name]
        attempts = [a for r in eps for a in r["attempts"]]
        picks = sum(a["success"] for a in attempts)
        n, objects = len(attempts), sum(r["objects"] for r in eps)
        low, high = wilson_interval(picks, n)
        pushes = [p for r in eps for p in r.get("pushes", ())]
        planning = sum(a["planning_time"] for a in attempts)
        pushing = sum(p["planning_time"] + motion_time for p in pushes if p["push"] is not None)
        hours = (planning + motion_time * n + pushing) / 3600.0
        walls = [a["wall_time"] for a in attempts if a.get("wall_time") is not None]
        declined = sum(bool(a.get("declined")) for a in attempts)
        scored = [a for a in attempts if not a.get("declined") and a.get("q") is not None
                  and math.isfinite(a["q"])]  # fmt: skip
        # a constant q (image force closure: 1 for every executed pair) ranks nothing
        ranked = len({bool(a["success"]) for a in scored}) == 2 and len(
            {float(a["q"]) for a in scored}) > 1  # fmt: skip
        ap = (average_precision(labels=[bool(a["success"]) for a in scored],
                                scores=[float(a["q"]) for a in scored])
              if ranked else float("nan"))  # fmt: skip
        rows.append({
            "policy": name, "episodes": len(eps), "attempts": n, "picks": picks,
            "success_rate": picks / n if n else float("nan"), "ci_low": low, "ci_high": high,
            "cleared": (objects - sum(r["remaining"] for r in eps)) / objects if objects else
            float("nan"), "picks_per_hour": picks / hours if hours > 0 else float("nan"),
            "planning_time_s": planning / n if n else float("nan"),
            "wall_time_s": sum(walls) / len(walls) if walls else float("nan"), "ap": ap,
            "declined": declined, "executed_success_rate": picks / (n - declined)
            if n > declined else float("nan"),
        })  # fmt: skip
    return rows


def run_bin(
    out: str | Path,
    config: BinBenchConfig | None = None,
    policies: Sequence[str] | None = None,
    model_pj=None,
    model_suction=None,
    progress: Callable[[int, int], None] | None = None,
) -> BinResult:
    """Run (or resume) the bin-picking benchmark; write ``episodes.jsonl``, CSV, report, plot.

    Parameters
    ----------
    out : str or Path
        Report directory.
    config : BinBenchConfig, optional
    policies : sequence of str or BenchPolicy, optional
        Bench names (oracles plan on the true heap), or policies built by the caller (a
        variant under study: its ``identity`` must tell it apart). Default: every available.
    model_pj, model_suction : str, path or model, optional
    progress : callable, optional
        ``progress(done, total)`` after each (episode, policy).

    Returns
    -------
    BinResult
    """
    from dexnet.bench.policies import BenchPolicy

    config = config or BinBenchConfig()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if policies is None:
        bench, notes = resolve_policies(None, model_pj, model_suction)
    else:
        names = [p for p in policies if not isinstance(p, BenchPolicy)]
        bench, notes = resolve_policies(names, model_pj, model_suction)
        bench += [p for p in policies if isinstance(p, BenchPolicy)]
    records, done = [], 0
    with RecordLog(out / EPISODES_FILE, index_field="episode") as log:
        for e in range(config.episodes):
            heap = None
            for bp in bench:
                hit = log.get(config.fingerprint(bp.identity), e, bp.name)
                if hit is None:
                    heap = heap or _heap(config, e)
                    world, camera, snapshot = heap
                    world.restore(snapshot)
                    hit = log.add(_episode(world, camera, bp, config, e))
                records.append(hit)
                done += 1
                if progress is not None:
                    progress(done, config.episodes * len(bench))
    names = [bp.name for bp in bench]
    result = BinResult(records, summarize_bin(records, names, config.motion_time_s), names,
                       notes, log.reused)  # fmt: skip
    _write_bin_report(out, result, config)
    return result


def _write_bin_report(out: Path, result: BinResult, config: BinBenchConfig) -> None:
    with (out / "results.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(BIN_COLUMNS))
        writer.writeheader()
        for row in result.summary:
            writer.writerow(
                {k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()}
            )
    pct = lambda v: "–" if v != v else f"{100 * v:.1f}%"  # noqa: E731
    same = config.max_failures_same_object
    same_rule = "" if same is None else f"{same} consecutive failures on one object, "
    lines = [
        "# Bin-picking benchmark", "",
        f"{config.num_objects} objects per heap, {config.episodes} episode(s), stop after "
        f"{same_rule}{config.max_consecutive_failures} consecutive failures or "
        f"{config.attempt_limit()} attempts; picks per hour charge "
        f"{config.motion_time_s:g} s of motion per attempt plus planning time. Cost is this "
        "machine's wall time per attempt (render, plan, simulate the grasp, settle the heap). "
        "Repeated failures: failed attempts right after a failure on the same object with "
        "the same gripper. Pushes (memory policies) are not attempts; picks per hour charge "
        "each the motion time and its planning.",
        "",
        "AP: average precision of the executed attempts' q for a pick (thesis Tables "
        "5.2-5.3; the composites' q is their calibrated probability). – where it ranks "
        "nothing: no q, one q for all (image force closure), or all picks held or all "
        "failed. Unlike the tabletop's AP, declined attempts are not counted.",
        "",
        "Declined: attempts where the policy declined or found no grasp, nothing executed "
        "(a failed attempt in Success, left out of Success (executed)).",
        "",
        "| Policy | Attempts | Picks | Success | 95% CI | Declined | Success (executed) | AP "
        "| Cleared | Picks/h | Planning (s) | Cost (s/attempt) | Repeated failures | Pushes |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]  # fmt: skip
    for r in result.summary:
        mine = [e for e in result.records if e["policy"] == r["policy"]]
        repeats = sum(repeated_failures(e["attempts"]) for e in mine)
        pushes = sum(p["push"] is not None for e in mine for p in e.get("pushes", ()))
        lines.append(
            f"| {r['policy']} | {r['attempts']} | {r['picks']} | {pct(r['success_rate'])} | "
            f"[{pct(r['ci_low'])}, {pct(r['ci_high'])}] | {r['declined']} | "
            f"{pct(r['executed_success_rate'])} | {pct(r['ap'])} | {pct(r['cleared'])} | "
            f"{r['picks_per_hour']:.0f} | {r['planning_time_s']:.3f} | "
            f"{r['wall_time_s']:.1f} | {repeats} | {pushes} |"
        )
    rows = reason_rows(result.records, result.policies, nested=True)
    with (out / "reasons.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(REASON_COLUMNS))
        writer.writeheader()
        for row in rows:
            writer.writerow({**row, "share": f"{row['share']:.6g}"})
    lines += ["", "Outcomes of the attempts (count and % of the policy's attempts):", "",
              outcome_table(rows, result.policies)]  # fmt: skip
    lines += [""] + [f"- {n}" for n in result.notes] + ["", "![picks](picks_vs_attempts.png)"]
    (out / "report.md").write_text("\n".join(lines) + "\n")
    save_picks_curve(out, result.records, result.policies)
