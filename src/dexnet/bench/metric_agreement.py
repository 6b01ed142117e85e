"""Which analytic grasp metric predicts the physics trial (thesis 3.6.3 and Table 7.4).

Protocol (thesis 7.5.6 for suction, 3.6.3 for parallel jaws): known objects in known stable
poses, grasps drawn uniformly from the grasp sampler (not filtered by quality, so both
outcomes occur), every grasp scored by each analytic metric and executed once by the
physics trial of :mod:`dexnet.sim`. Each metric is then judged as a classifier of the physics
outcome: average precision (AP), accuracy at the metric's natural threshold and at the best
threshold on the same data (in-sample, an upper bound), and Spearman's rank correlation ρ
with success; 95 % percentile bootstrap intervals over grasps for AP and ρ.

Scene ``s`` (``derive_rng(seed, "metric-agreement", gripper, s)``) is object
``objects[s % len(objects)]`` at one of its ``top_poses`` most probable stable poses, placed
on the table at the origin and settled; its ``grasps_per_pose`` grasps are a uniform draw
without replacement from the sampler's reachable candidates (suction: the cup housing clears
the table and the approach points down; parallel jaw: the open gripper clears the object and
the table), in the settled object frame. Grasp ``k`` of scene ``s`` is record
``s · grasps_per_pose + k`` of ``grasps.jsonl`` (:class:`dexnet.bench.records.RecordLog`),
so a rerun reuses what matches and a longer run extends a shorter one.

Metrics (larger = better for every score; natural thresholds in :data:`METRIC_SPECS`):

- suction: planarity-centroid (PC3D, 1/m, 0 for non-planar patches), spring stretch (SS,
  scored as ``1 / (1 + max stretch)``, so the seal limit of 10 % stretch is the threshold),
  wrench resistance (WR, nominal seal ∧ the ring resists gravity, 0/1) and robust wrench
  resistance (RWR, P(seal ∧ resist) under perturbation);
- parallel jaw: force closure (0/1), Ferrari-Canny ε, robust Ferrari-Canny (expected ε) and
  wrench resistance against gravity, plus robust wrench resistance (probability of partial
  closure, the highest-precision metric of thesis 3.6.3).
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar, Literal

import numpy as np
from pydantic import Field

from dexnet.bench.judge import FC_THRESHOLD, RWR_THRESHOLD
from dexnet.bench.records import RecordLog
from dexnet.bench.settings import BenchSettings
from dexnet.data.seeding import derive_rng
from dexnet.metrics import average_precision
from dexnet.sim.config import SimConfig
from dexnet.viz.bench import plot_binned_rates

__all__ = [
    "DEFAULT_OBJECTS",
    "METRIC_SPECS",
    "AgreementResult",
    "MetricAgreementConfig",
    "MetricSpec",
    "agreement_table",
    "run_metric_agreement",
    "spearman",
]

RECORDS_FILE = "grasps.jsonl"
#: Held-out objects of every source: the ten ``revolve`` built-ins, random_urdfs 800–804 and
#: the household models with flat faces (blocks, a prism, a mug).
DEFAULT_OBJECTS = (
    tuple(f"builtin/revolve-{i:02d}" for i in range(10))
    + tuple(f"pybullet/random_urdfs/{i}" for i in range(800, 805))
    + tuple(
        f"pybullet/{name}" for name in ("jenga", "domino", "toy-cube", "toy-prism", "lego", "mug")
    )
)


@dataclass(frozen=True)
class MetricSpec:
    """One analytic metric as a classifier of the physics outcome.

    Attributes
    ----------
    name : str
        Column of the records.
    label : str
        Name in the report.
    threshold : float
        Natural threshold: ``score >= threshold`` predicts success.
    threshold_note : str
        What the natural threshold means.
    thesis_ap, thesis_accuracy, thesis_rho : float or None
        Physical-robot figures of thesis Table 7.4 (suction), percent / ρ.
    """

    name: str
    label: str
    threshold: float
    threshold_note: str
    thesis_ap: float | None = None
    thesis_accuracy: float | None = None
    thesis_rho: float | None = None


def _ss_threshold() -> float:
    from dexnet.grippers import SuctionGripper

    return 1.0 / (1.0 + SuctionGripper().stretch_limit)


#: Metrics per gripper, in the thesis's order.
METRIC_SPECS: dict[str, tuple[MetricSpec, ...]] = {
    "suction": (
        MetricSpec("pc3d", "planarity-centroid (PC3D)", 1e-12, "> 0: planar patch", 71, 68, 0.36),
        MetricSpec(
            "spring_stretch",
            "spring stretch (SS)",
            float("nan"),
            "stretch ≤ seal limit",
            75,
            74,
            0.49,
        ),
        MetricSpec(
            "wrench_resistance",
            "wrench resistance (WR)",
            0.5,
            "seal and resists gravity",
            78,
            77,
            0.52,
        ),
        MetricSpec(
            "robust_wrench_resistance",
            "robust wrench resistance (RWR)",
            RWR_THRESHOLD,
            f"≥ {RWR_THRESHOLD} (benchmark judge)",
            80,
            75,
            0.62,
        ),
    ),
    "yumi": (
        MetricSpec("force_closure", "force closure", 0.5, "in force closure"),
        MetricSpec(
            "ferrari_canny", "Ferrari-Canny ε", FC_THRESHOLD, f"≥ {FC_THRESHOLD} (benchmark judge)"
        ),
        MetricSpec(
            "robust_ferrari_canny",
            "robust Ferrari-Canny",
            FC_THRESHOLD,
            f"≥ {FC_THRESHOLD} (benchmark judge)",
        ),
        MetricSpec("wrench_resistance", "wrench resistance", 1e-12, "> 0: resists gravity"),
        MetricSpec(
            "robust_wrench_resistance", "robust wrench resistance (P partial closure)", 0.5, "≥ 0.5"
        ),
    ),
}


class MetricAgreementConfig(BenchSettings):
    """Settings of a metric-agreement run (all but ``grasps`` enter the fingerprint)."""

    count_field: ClassVar[str] = "grasps"

    gripper: Literal["yumi", "suction"] = Field("suction", description="Gripper judged.")
    sim: SimConfig = Field(
        default_factory=SimConfig,
        description="The physics world. Every object weighs the 0.25 kg payload "
        "(physics.object_mass), the mass the cup's ring limits are set for and the suction "
        "metrics' default (SuctionQualityConfig.mass): the study ranks grasps where the "
        "cup's limits bind, not the benchmarks' lighter objects.",
    )
    grasps: int = Field(150, ge=0, description="Grasps to execute (the run's size).")
    objects: tuple[str, ...] | None = Field(
        DEFAULT_OBJECTS, description="Object keys (default: held-out built-ins and urdfs)."
    )
    grasps_per_pose: int = Field(10, ge=1, description="Grasps per (object, pose) scene.")
    top_poses: int = Field(3, ge=1, description="Stable poses drawn from the most probable.")
    candidates: int = Field(60, ge=1, description="Sampler candidates per scene.")
    sampler_friction: float = Field(
        2.0,
        gt=0,
        description="Friction coefficient of the antipodal sampler's cones (parallel jaw). "
        "Wider than the metrics' μ = 0.5 so that non-antipodal pairs that slip are drawn too "
        "(with μ = 0.5 every sampled grasp held in physics: one class only).",
    )

    def specs(self) -> tuple[MetricSpec, ...]:
        """The metrics of this gripper."""
        return METRIC_SPECS[self.gripper]


@dataclass
class AgreementResult:
    """Records and the per-metric table of a run."""

    records: list[dict]
    table: list[dict]
    reused: int = 0
    seconds: float = 0.0
    notes: list[str] = field(default_factory=list)


# --------------------------------------------------------------------------- scenes


def _setup_scene(config: MetricAgreementConfig, cache: dict, s: int):
    """World (settled), object, settled pose and rng of scene ``s``."""
    from dexnet import objects
    from dexnet.sim import PhysicsWorld

    keys = list(config.objects or DEFAULT_OBJECTS)
    key = keys[s % len(keys)]
    if key not in cache:
        obj = objects.load(key, config.objects_config())
        poses = sorted(objects.stable_poses(obj), key=lambda p: -p.probability)
        cache[key] = (obj, poses)
    obj, poses = cache[key]
    rng = derive_rng(config.seed, "metric-agreement", config.gripper, s)
    if poses:
        index = int(rng.integers(min(config.top_poses, len(poses))))
        T_table_obj = poses[index].T_table_obj.copy()
    else:
        index, T_table_obj = -1, np.eye(4)
        T_table_obj[2, 3] = -obj.mesh.bounds[0, 2]
    world = PhysicsWorld(config=config.sim)
    world.add_object(obj, key)
    world.place_object(key, T_table_obj)
    world.settle()
    return world, obj, key, index, world.pose(key), rng


def _suction_scene(obj, world, T_world_obj, rng, config) -> tuple[list, dict]:
    """Uniformly drawn reachable suction grasps and their metric values."""
    from dexnet.sampling import suction_grasps

    down = T_world_obj[:3, :3].T @ np.array([0.0, 0.0, -1.0])
    grasps = suction_grasps(obj, world.suction, config.candidates, rng=rng, T_table_obj=T_world_obj)
    grasps = [g for g in grasps if float(g.approach @ down) > 0]  # from above
    grasps = _draw(grasps, config.grasps_per_pose, rng)
    return grasps, suction_metric_values(obj, world.suction, grasps, down, rng)


def suction_metric_values(obj, cup, grasps: list, down: np.ndarray, rng) -> dict:
    """PC3D, spring stretch, wrench resistance and RWR of suction grasps (object frame).

    Parameters
    ----------
    obj : GraspableObject
    cup : SuctionGripper
    grasps : list of SuctionGrasp
        Object frame.
    down : (3,) float
        Gravity direction, object frame.
    rng : numpy.random.Generator
        Perturbations of RWR.

    Returns
    -------
    dict of str to (N,) float64
        Keyed by the names of :data:`METRIC_SPECS` ``["suction"]``; larger is better.
    """
    from dexnet import quality
    from dexnet.quality.suction import seal_grasps
    from dexnet.quality.wrench_resistance import GRAVITY

    if not grasps:
        return {}
    points = np.array([g.point for g in grasps])
    approaches = np.array([g.approach for g in grasps])
    seal = seal_grasps(obj, cup, points, approaches)
    wrench = np.r_[obj.mass * GRAVITY * np.asarray(down, dtype=np.float64), np.zeros(3)]
    resist = _ring_resist(seal, obj, wrench, cup)
    return {
        "pc3d": quality.planarity_centroid(obj, cup, grasps),
        "spring_stretch": 1.0 / (1.0 + seal.max_stretch),
        "wrench_resistance": (seal.sealed & resist).astype(np.float64),
        "robust_wrench_resistance": quality.robust_suction(
            obj, cup, grasps, rng=rng, down=down
        ).mean,
    }


def _ring_resist(seal, obj, wrench, cup) -> np.ndarray:
    from dexnet.quality.suction import resist_with_ring

    return resist_with_ring(seal.frame, seal.center, obj.center_of_mass, wrench, 0.5, cup).resisted


def _jaw_scene(obj, world, T_world_obj, rng, config) -> tuple[list, dict]:
    """Uniformly drawn collision-free antipodal grasps and their metric values."""
    from dexnet.grippers import GripperCollisionChecker
    from dexnet.sampling import AntipodalSamplerConfig, antipodal_grasps

    gripper = world.parallel_jaw
    down = T_world_obj[:3, :3].T @ np.array([0.0, 0.0, -1.0])
    sampler = AntipodalSamplerConfig(num_approach_angles=8)
    grasps = antipodal_grasps(
        obj, gripper, config.candidates, rng=rng, friction_coef=config.sampler_friction,
        config=sampler, T_table_obj=T_world_obj,
    )  # fmt: skip
    if grasps:
        frames = np.array([g.T_obj_grasp for g in grasps])
        checker = GripperCollisionChecker(gripper, obj.mesh)
        free = ~checker.collides(frames, gripper.max_width)
        free &= ~checker.table_collides(frames, T_world_obj, gripper.max_width)
        grasps = [g for g, ok in zip(grasps, free, strict=True) if ok]
    grasps = _draw(grasps, config.grasps_per_pose, rng)
    return grasps, jaw_metric_values(obj, gripper, grasps, down, rng)


def jaw_metric_values(obj, gripper, grasps: list, down: np.ndarray, rng) -> dict:
    """Force closure, Ferrari-Canny, robust Ferrari-Canny, (robust) wrench resistance.

    Parameters
    ----------
    obj : GraspableObject
    gripper : ParallelJawGripper
    grasps : list of ParallelJawGrasp
        Object frame.
    down : (3,) float
        Gravity direction, object frame.
    rng : numpy.random.Generator
        Perturbations of the robust metrics.

    Returns
    -------
    dict of str to (N,) float64
        Keyed by the names of :data:`METRIC_SPECS` ``["yumi"]``; larger is better.
    """
    from dexnet import quality
    from dexnet.quality.metrics import close_grasps, wrench_resistance_metric

    if not grasps:
        return {}
    centers = np.array([g.center for g in grasps])
    axes = np.array([g.axis for g in grasps])
    widths = np.array([g.width for g in grasps])
    closed = close_grasps(obj, gripper, centers, axes, widths, down=down)
    epsilon = quality.get_metric("ferrari_canny")(closed, gripper)
    robust = quality.robust
    return {
        "force_closure": (epsilon > 0).astype(np.float64),
        "ferrari_canny": epsilon,
        "robust_ferrari_canny": robust("ferrari_canny", obj, grasps, gripper, rng=rng).mean,
        "wrench_resistance": wrench_resistance_metric(closed, gripper),
        "robust_wrench_resistance": robust(
            _resisted, obj, grasps, gripper, rng=rng, down=down
        ).mean,
    }


def _resisted(closed, gripper) -> np.ndarray:
    """1.0 where the contacts resist gravity (its mean is the probability of partial closure)."""
    from dexnet.quality.metrics import wrench_resistance_metric

    return (wrench_resistance_metric(closed, gripper) > 0).astype(np.float64)


def _draw(grasps: list, k: int, rng: np.random.Generator) -> list:
    """``k`` grasps drawn uniformly without replacement (all when fewer), in draw order."""
    if len(grasps) <= k:
        return list(grasps)
    return [grasps[i] for i in rng.choice(len(grasps), size=k, replace=False)]


def _grasp_json(grasp, center_of_mass: np.ndarray) -> dict:
    """The grasp (object frame) and ``com_offset``: COM distance to its line, meters.

    The line is the approach (suction: the gravity moment the seal must carry) or the jaw
    axis (parallel jaw: the moment the finger contacts must carry).
    """
    from dexnet.grasps import SuctionGrasp

    if isinstance(grasp, SuctionGrasp):
        line, origin = grasp.approach, grasp.point
        out = {"point": np.round(grasp.point, 9).tolist(),
               "approach": np.round(grasp.approach, 9).tolist()}  # fmt: skip
    else:
        line, origin = grasp.axis, grasp.center
        out = {"T_obj_grasp": np.round(grasp.T_obj_grasp, 9).tolist(), "width": float(grasp.width)}
    offset = np.cross(np.asarray(center_of_mass) - origin, line / np.linalg.norm(line))
    return {**out, "com_offset": float(np.linalg.norm(offset))}


def _scene_records(config, cache, s, fingerprint, done: dict) -> list[dict]:
    """Records of scene ``s``; ``done`` maps k to a stored record (those are not re-run)."""
    from dexnet.sim import execute_grasp

    start = time.perf_counter()
    world, obj, key, pose_index, T_world_obj, rng = _setup_scene(config, cache, s)
    scene = _suction_scene if config.gripper == "suction" else _jaw_scene
    grasps, values = scene(obj, world, T_world_obj, rng, config)
    metric_time = (time.perf_counter() - start) / max(len(grasps), 1)
    K = config.grasps_per_pose
    base = {"fingerprint": fingerprint, "policy": config.gripper, "scene": s, "object": key,
            "stable_pose": pose_index, "scene_size": len(grasps)}  # fmt: skip
    if not grasps:
        return [{**base, "grasp": s * K, "empty": True}]
    snapshot = world.snapshot()
    records = []
    for k, grasp in enumerate(grasps):
        if k in done:
            records.append(done[k])
            continue
        world.restore(snapshot)
        t0 = time.perf_counter()
        outcome = execute_grasp(world, grasp, key)
        records.append({
            **base, "grasp": s * K + k, "empty": False,
            **{name: float(v[k]) for name, v in values.items()},
            "physics_success": bool(outcome.success), "reason": outcome.reason,
            "outcome": outcome.outcome, "detail": outcome.detail,
            "trial_seconds": time.perf_counter() - t0, "metric_seconds": metric_time,
            **_grasp_json(grasp, obj.center_of_mass),
        })  # fmt: skip
    return records


def collect_records(
    out: str | Path,
    config: MetricAgreementConfig,
    progress: Callable[[int, int], None] | None = None,
) -> tuple[list[dict], int]:
    """Run (or resume) the grasps of ``config`` into ``out/grasps.jsonl``.

    Parameters
    ----------
    out : str or Path
        Directory of the record log.
    config : MetricAgreementConfig
    progress : callable, optional
        ``progress(done, total)`` after each scene (grasps executed so far, ``config.grasps``).

    Returns
    -------
    records : list of dict
        The first ``config.grasps`` executed grasps (fewer if the scenes run out), in order.
    reused : int
        Records taken from the log.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    fingerprint = config.fingerprint(f"metric-agreement/{config.gripper}")
    K, cache, records = config.grasps_per_pose, {}, []
    max_scenes = 4 * (config.grasps // K + 1) + len(config.objects or DEFAULT_OBJECTS)
    with RecordLog(out / RECORDS_FILE, index_field="grasp") as log:
        s = 0
        while len(records) < config.grasps and s < max_scenes:
            first = log.get(fingerprint, s * K, config.gripper)
            done = {}
            if first is not None:
                done[0] = first
                for k in range(1, first["scene_size"]):
                    hit = log.get(fingerprint, s * K + k, config.gripper)
                    if hit is not None:
                        done[k] = hit
            if first is not None and first.get("empty"):
                scene = [first]
            elif first is not None and len(done) == first["scene_size"]:
                scene = [done[k] for k in range(first["scene_size"])]
            else:
                scene = _scene_records(config, cache, s, fingerprint, done)
                for r in scene:
                    if r.get("empty") or (r["grasp"] - s * K) not in done:
                        log.add(r)
            records.extend(r for r in scene if not r.get("empty"))
            s += 1
            if progress is not None:
                progress(min(len(records), config.grasps), config.grasps)
    return records[: config.grasps], log.reused


# --------------------------------------------------------------------------- statistics


def spearman(labels: np.ndarray, scores: np.ndarray) -> float:
    """Spearman's ρ of scores with 0/1 labels (ties: average ranks); NaN if one is constant.

    Parameters
    ----------
    labels : (n,) bool or float
        Outcomes (1 = physics success), cast to float64.
    scores : (n,) float
        Metric values, any units (only their ranks count).

    Returns
    -------
    float
        ρ in [-1, 1]; NaN for fewer than 2 rows or constant labels or scores.
    """
    from scipy.stats import spearmanr

    labels = np.asarray(labels, dtype=np.float64)
    scores = np.asarray(scores, dtype=np.float64)
    if len(labels) < 2 or np.ptp(labels) == 0 or np.ptp(scores) == 0:
        return float("nan")
    return float(spearmanr(scores, labels).statistic)


def best_threshold_accuracy(labels: np.ndarray, scores: np.ndarray) -> tuple[float, float]:
    """The highest accuracy of ``scores >= t`` over all thresholds t, and that t.

    Parameters
    ----------
    labels : (n,) bool
        Outcomes (truthy = success).
    scores : (n,) float
        Metric values (the metric's own units); thresholds tried are their unique values
        and +inf.

    Returns
    -------
    accuracy : float
    threshold : float
        The smallest score predicted positive (+inf: predict all failures).
    """
    y = np.asarray(labels, dtype=bool)
    s = np.asarray(scores, dtype=np.float64)
    candidates = np.r_[np.unique(s), np.inf]
    accuracy = np.array([np.mean((s >= t) == y) for t in candidates])
    i = int(np.argmax(accuracy))
    return float(accuracy[i]), float(candidates[i])


def _bootstrap(labels, scores, rng, num) -> tuple[list[float], list[float]]:
    n = len(labels)
    aps, rhos = [], []
    for _ in range(num):
        idx = rng.integers(n, size=n)
        y, s = labels[idx], scores[idx]
        if y.any():
            aps.append(average_precision(y, s))
        rhos.append(spearman(y, s))
    return aps, rhos


def _interval(values: list[float]) -> tuple[float, float]:
    v = np.asarray(values, dtype=np.float64)
    v = v[np.isfinite(v)]
    if len(v) == 0:
        return float("nan"), float("nan")
    return float(np.percentile(v, 2.5)), float(np.percentile(v, 97.5))


def agreement_table(
    records: list[dict],
    specs: tuple[MetricSpec, ...],
    bootstrap: int = 1000,
    seed: int = 0,
) -> list[dict]:
    """Per-metric AP, accuracies and Spearman ρ against ``physics_success``.

    Parameters
    ----------
    records : list of dict
        With ``physics_success`` and one value per ``spec.name``.
    specs : tuple of MetricSpec
    bootstrap : int
        Bootstrap resamples of the grasps for the 95 % intervals (0: none).
    seed : int
        Seed of the bootstrap.

    Returns
    -------
    list of dict
        One row per metric: metric, label, n, success_rate, ap, ap_low, ap_high,
        accuracy_natural, natural_threshold, accuracy_best, best_threshold, spearman,
        spearman_low, spearman_high, thesis_ap, thesis_accuracy, thesis_spearman.
    """
    labels = np.array([bool(r["physics_success"]) for r in records])
    rows = []
    for spec in specs:
        scores = np.array([r[spec.name] for r in records], dtype=np.float64)
        threshold = _ss_threshold() if spec.name == "spring_stretch" else spec.threshold
        best, best_t = best_threshold_accuracy(labels, scores) if len(labels) else (np.nan, np.nan)
        boot = _bootstrap(labels, scores, np.random.default_rng(seed), bootstrap)
        ap_ci, rho_ci = _interval(boot[0]), _interval(boot[1])
        rows.append({
            "metric": spec.name, "label": spec.label, "n": len(labels),
            "success_rate": float(labels.mean()) if len(labels) else float("nan"),
            "ap": average_precision(labels, scores), "ap_low": ap_ci[0], "ap_high": ap_ci[1],
            "accuracy_natural": float(np.mean((scores >= threshold) == labels))
            if len(labels) else float("nan"),
            "natural_threshold": threshold, "threshold_note": spec.threshold_note,
            "accuracy_best": best, "best_threshold": best_t,
            "spearman": spearman(labels, scores),
            "spearman_low": rho_ci[0], "spearman_high": rho_ci[1],
            "thesis_ap": spec.thesis_ap, "thesis_accuracy": spec.thesis_accuracy,
            "thesis_spearman": spec.thesis_rho,
        })  # fmt: skip
    return rows


# --------------------------------------------------------------------------- the run


def run_metric_agreement(
    out: str | Path,
    config: MetricAgreementConfig | None = None,
    progress: Callable[[int, int], None] | None = None,
    bootstrap: int = 1000,
    report: bool = True,
) -> AgreementResult:
    """Execute (or resume) the grasps, tabulate every metric and write the report directory.

    Parameters
    ----------
    out : str or Path
        Directory: ``grasps.jsonl`` (records), ``metrics.csv`` (the table), ``report.md`` and
        ``metric-vs-physics.png``.
    config : MetricAgreementConfig, optional
    progress : callable, optional
        ``progress(done, total)`` as grasps are executed.
    bootstrap : int
        Bootstrap resamples for the intervals.
    report : bool
        Write metrics.csv, report.md and the figure.

    Returns
    -------
    AgreementResult
    """
    config = config or MetricAgreementConfig()
    start = time.perf_counter()
    records, reused = collect_records(out, config, progress)
    table = agreement_table(records, config.specs(), bootstrap, config.seed)
    result = AgreementResult(records, table, reused, time.perf_counter() - start)
    if len(records) < config.grasps:
        result.notes.append(f"only {len(records)} of {config.grasps} grasps could be sampled")
    if report:
        write_agreement_report(Path(out), result, config)
    return result


# --------------------------------------------------------------------------- report

TABLE_COLUMNS = (
    "metric", "n", "success_rate", "ap", "ap_low", "ap_high", "accuracy_natural",
    "natural_threshold", "accuracy_best", "best_threshold", "spearman", "spearman_low",
    "spearman_high", "thesis_ap", "thesis_accuracy", "thesis_spearman",
)  # fmt: skip


def _num(value, digits: int = 2) -> str:
    if value is None or not np.isfinite(value):
        return "–"
    return f"{value:.{digits}f}"


def _pct(value) -> str:
    return "–" if value is None or not np.isfinite(value) else f"{100 * value:.0f}"


def _threshold_text(threshold: float) -> str:
    return "predict all failures" if threshold == np.inf else f"≥ {threshold:.4g}"


def format_agreement_table(table: list[dict]) -> str:
    """Markdown table of :func:`agreement_table` rows (percent for AP and accuracy)."""
    lines = [
        "| metric | AP % [95 % CI] | acc. % natural (threshold) | acc. % best (threshold) "
        "| Spearman ρ [95 % CI] | thesis AP / acc. / ρ |",
        "|---|---|---|---|---|---|",
    ]
    for r in table:
        thesis = (
            f"{r['thesis_ap']:.0f} / {r['thesis_accuracy']:.0f} / {r['thesis_spearman']:.2f}"
            if r["thesis_ap"] is not None
            else "–"
        )
        lines.append(
            f"| {r['label']} | {_pct(r['ap'])} [{_pct(r['ap_low'])}, {_pct(r['ap_high'])}] "
            f"| {_pct(r['accuracy_natural'])} ({r['threshold_note']}) "
            f"| {_pct(r['accuracy_best'])} ({_threshold_text(r['best_threshold'])}) "
            f"| {_num(r['spearman'])} [{_num(r['spearman_low'])}, {_num(r['spearman_high'])}] "
            f"| {thesis} |"
        )
    return "\n".join(lines)


def _bins(scores: np.ndarray, labels: np.ndarray, num_bins: int = 6):
    """(mean score, success rate, count) per bin: distinct values if few, else quantile bins."""
    values = np.unique(scores)
    if len(values) <= num_bins:
        which = np.searchsorted(values, scores)
    else:
        edges = np.unique(np.quantile(scores, np.linspace(0, 1, num_bins + 1)))
        which = np.clip(np.searchsorted(edges, scores, side="right") - 1, 0, len(edges) - 2)
    out = []
    for b in np.unique(which):
        m = which == b
        out.append((float(scores[m].mean()), float(labels[m].mean()), int(m.sum())))
    return out


def plot_agreement(path: Path, records: list[dict], specs: tuple[MetricSpec, ...]) -> None:
    """Metric value vs physics success rate in bins, one panel per metric (PNG).

    Parameters
    ----------
    path : Path
        PNG file to write.
    records : list of dict
        Grasp records with ``physics_success`` and a value under each ``spec.name``.
    specs : tuple of MetricSpec
        The metrics, one panel each (at most 6 quantile bins of the value, 95 % normal
        error bars on the rate, drawn by :func:`dexnet.viz.bench.plot_binned_rates`).
    """
    labels = np.array([bool(r["physics_success"]) for r in records], dtype=np.float64)
    panels = []
    for spec in specs:
        scores = np.array([r[spec.name] for r in records], dtype=np.float64)
        panels.append((spec.label, _bins(scores, labels) if len(scores) else []))
    plot_binned_rates(path, panels)


#: Bins of the COM offset table, meters.
OFFSET_EDGES = (0.0, 0.005, 0.010, 0.020, 0.040, np.inf)


def format_offset_table(records: list[dict], specs: tuple[MetricSpec, ...]) -> str:
    """Physics success and each metric's natural prediction by the grasp's COM offset.

    The offset is the distance from the object's center of mass to the approach line
    (suction) or the jaw axis (parallel jaw): the lever arm of gravity the grasp must carry.
    Cells give the fraction of grasps predicted (or found, for physics) successful.

    Parameters
    ----------
    records : list of dict
        Grasp records with ``com_offset`` (meters), ``physics_success`` and a value under
        each ``spec.name``.
    specs : tuple of MetricSpec
        The metrics (one column each, predicted at their natural threshold).

    Returns
    -------
    str
        A Markdown table, one row per non-empty bin of :data:`OFFSET_EDGES` (shown in mm).
    """
    offsets = np.array([r["com_offset"] for r in records], dtype=np.float64)
    labels = np.array([r["physics_success"] for r in records], dtype=np.float64)
    head = "| COM offset (mm) | n | physics | " + " | ".join(s.label for s in specs) + " |"
    lines = [head, "|" + "---|" * (3 + len(specs))]
    for lo, hi in itertools.pairwise(OFFSET_EDGES):
        m = (offsets >= lo) & (offsets < hi)
        if not m.any():
            continue
        cells = []
        for spec in specs:
            t = _ss_threshold() if spec.name == "spring_stretch" else spec.threshold
            scores = np.array([r[spec.name] for r in records], dtype=np.float64)[m]
            cells.append(_pct(float(np.mean(scores >= t))))
        span = f"{1000 * lo:.0f}–{1000 * hi:.0f}" if np.isfinite(hi) else f"≥ {1000 * lo:.0f}"
        lines.append(
            f"| {span} | {int(m.sum())} | {_pct(float(labels[m].mean()))} | "
            + " | ".join(cells)
            + " |"
        )
    return "\n".join(lines)


def format_seal_agreement(records: list[dict]) -> str:
    """Suction: how well the analytic seal (spring stretch ≤ limit) predicts the physics seal.

    The physics seal formed when the trial got past sealing (``held`` or ``seal_broke``).
    """
    sealed = np.array([r["reason"] in ("held", "seal_broke") for r in records])
    stretch = np.array([r["spring_stretch"] for r in records], dtype=np.float64)
    predicted = stretch >= _ss_threshold()
    held = np.array([r["physics_success"] for r in records], dtype=bool)
    both = int(np.sum(predicted & sealed))
    return (
        f"Seal formation: the physics seal formed on {int(sealed.sum())} of {len(records)} "
        f"grasps, the analytic spring seal predicts one on {int(predicted.sum())}; they agree "
        f"on {_pct(float(np.mean(predicted == sealed)))} % (both sealed: {both}). AP of spring "
        f"stretch for the physics seal: {_pct(average_precision(sealed, stretch))} % "
        f"(Spearman {_num(spearman(sealed, stretch))}). Of the physics seals, "
        f"{int(np.sum(sealed & ~held))} broke during lift, transport or shake."
    )


def write_agreement_report(out: Path, result: AgreementResult, config) -> None:
    """``metrics.csv`` (the table), ``report.md`` and ``metric-vs-physics.png`` in ``out``.

    Parameters
    ----------
    out : Path
        Existing report folder; the three files are overwritten.
    result : AgreementResult
        Its ``table``, ``records``, ``notes``, ``reused`` and ``seconds``.
    config : MetricAgreementConfig
        The run's settings (gripper, counts, mass in kg, seed, metric specs).
    """
    import csv
    from collections import Counter

    with (out / "metrics.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=TABLE_COLUMNS, extrasaction="ignore")
        writer.writeheader()
        for row in result.table:
            writer.writerow({k: ("" if row[k] is None else row[k]) for k in TABLE_COLUMNS})
    records = result.records
    objects = Counter(r["object"] for r in records)
    reasons = Counter(r["reason"] for r in records)
    trial = np.mean([r["trial_seconds"] for r in records]) if records else float("nan")
    metric = np.mean([r["metric_seconds"] for r in records]) if records else float("nan")
    success = np.mean([r["physics_success"] for r in records]) if records else float("nan")
    parts = [
        f"# Analytic metrics vs the physics trial: {config.gripper}",
        "",
        f"{len(records)} grasps on {len(objects)} held-out objects, up to "
        f"{config.grasps_per_pose} per (object, stable pose) from the {config.top_poses} most "
        f"probable poses; object mass {config.sim.physics.object_mass} kg; seed {config.seed}. "
        "Grasps are drawn uniformly from the sampler's reachable candidates (not filtered by "
        f"quality). Physics success rate {_pct(success)} %.",
        "",
        format_agreement_table(result.table),
        "",
        "AP: average precision of the metric ranking for physics success "
        "(`dexnet.metrics.average_precision`). Natural accuracy: `score >= threshold` with the "
        "metric's own threshold; best accuracy: the best threshold on these same grasps "
        "(in-sample, optimistic). ρ: Spearman rank correlation with the 0/1 outcome (ties "
        "averaged, `scipy.stats.spearmanr`). Intervals: 95 % percentile bootstrap over grasps "
        "(1000 resamples). Thesis figures: physical robot, Table 7.4 (suction only).",
        "",
        "Physics outcomes: " + ", ".join(f"{k} {v}" for k, v in reasons.most_common()),
        "",
        "Success (%) by the lever arm of gravity: physics, and each metric's prediction at its "
        "natural threshold:",
        "",
        format_offset_table(records, config.specs()) if records else "(no grasps)",
        "",
    ]
    if config.gripper == "suction" and records:
        parts += [format_seal_agreement(records), ""]
    parts += [
        f"Time: {len(records) * (trial + metric):.0f} s of recorded compute "
        f"({trial:.2f} s per physics trial, {metric:.2f} s of scene set-up and metrics per "
        f"grasp; first-use collision decompositions not included); this report took "
        f"{result.seconds:.0f} s with {result.reused} records reused.",
        "",
    ]
    if result.notes:
        parts += ["Notes:", ""] + [f"- {n}" for n in result.notes] + [""]
    parts += ["![metric vs physics](metric-vs-physics.png)", ""]
    (out / "report.md").write_text("\n".join(parts))
    plot_agreement(out / "metric-vs-physics.png", records, config.specs())
