"""``dexnet demo``: the whole pipeline on the bundled data, in a few minutes, into one report.

Stages (each in its own folder of ``--out``, each resumable where the library stage is):

1. ``database/``: a few built-in training objects → stable poses → parallel-jaw and suction
   grasps → robust metrics (:func:`dexnet.data.generate.generate_database`);
2. ``dataset/``: rendered parallel-jaw training data
   (:func:`~dexnet.data.generate.generate_dataset`);
3. ``model/``: a brief GQ-CNN training run, with its object-wise held-out accuracy
   (:func:`dexnet.learn.train`; only to show the pipeline, the shipped models plan below);
4. ``plans/``: CEM with the shipped parallel-jaw and suction GQ-CNNs on rendered scenes of
   held-out objects, as PNGs with the grasps drawn;
5. ``bench-tabletop/``, ``bench-bin/``: short benchmarks (:mod:`dexnet.bench`);
6. ``report.md``: tables and images of all of it.

Same ``--seed``, same numbers (stage times aside). ``--quick`` shrinks every stage (for tests).
A stage that produced nothing (or a dataset with failed objects) stops the demo with the cause,
once; running the same command again retries what failed and reuses what finished.
``--fresh`` discards the stages of an earlier run in ``--out`` first.
"""

from __future__ import annotations

import json
import shutil
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

import typer

from dexnet.commands.common import console, friendly_errors
from dexnet.errors import ConfigError, DatasetError

__all__ = ["DEMO_SIZES", "DemoSizes", "demo_command", "run_demo"]


@dataclass(frozen=True)
class DemoSizes:
    """How big each stage of the demo is."""

    objects: tuple[str, ...]
    num_grasps: int
    images_per_pose: int
    epochs: int
    plan_scenes: int
    trials: int
    tabletop_policies: tuple[str, ...]
    bin_objects: int
    bin_max_attempts: int | None
    bin_policies: tuple[str, ...]


#: Training objects of the demo database (built-ins of six families, none held out).
DEMO_OBJECTS = (
    "builtin/box-00", "builtin/box-01", "builtin/cylinder-00", "builtin/extrusion-00",
    "builtin/extrusion-01", "builtin/union-00", "builtin/union-01", "builtin/thin-00",
)  # fmt: skip

#: ``full`` (the README's main job) and ``quick`` (tests).
DEMO_SIZES = {
    "full": DemoSizes(
        objects=DEMO_OBJECTS, num_grasps=100, images_per_pose=20, epochs=2, plan_scenes=4,
        trials=10, tabletop_policies=("random", "igq", "planarity-centroid", "gqcnn-pj",
                                      "gqcnn-suction", "composite-gqcnn", "oracle"),
        bin_objects=5, bin_max_attempts=None, bin_policies=("igq", "gqcnn-pj", "oracle"),
    ),
    "quick": DemoSizes(
        objects=DEMO_OBJECTS[:4], num_grasps=40, images_per_pose=4, epochs=1, plan_scenes=1,
        trials=2, tabletop_policies=("random", "gqcnn-pj", "oracle"),
        bin_objects=2, bin_max_attempts=2, bin_policies=("igq", "oracle"),
    ),
}  # fmt: skip

#: Architecture of the briefly trained GQ-CNN (that of the shipped parallel-jaw model).
DEMO_ARCHITECTURE = "fc-gqcnn-4.0-pj-32-wide-sub"

#: What a demo run writes into ``--out`` (what ``--fresh`` removes; nothing else is touched).
STAGE_OUTPUTS = ("database", "dataset", "model", "plans", "bench-tabletop", "bench-bin",
                 "report.md")  # fmt: skip


def _progress():
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    return Progress(
        TextColumn("  {task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[status]}"),
        TimeElapsedColumn(),
        console=console,
        transient=False,
    )


def _stage(number: int, title: str) -> None:
    console.rule(f"[bold]Stage {number}/6 · {title}", align="left")


def _generation_config(sizes: DemoSizes, seed: int):
    from dexnet.data.config import GenerationConfig

    return GenerationConfig.model_validate({
        "seed": seed,
        "database": {"keys": list(sizes.objects), "grippers": ["yumi", "suction"],
                     "num_grasps": sizes.num_grasps, "max_stable_poses": 5},
        "dataset": {"gripper": "yumi", "images_per_pose": sizes.images_per_pose},
    })  # fmt: skip


def _generate(stage: str, func, *, stop_on_any_failure: bool, **kwargs):
    """Run a generation stage with a progress bar; stop the demo if the stage is unusable.

    A database missing some objects still feeds the dataset stage (a warning says why they
    are missing); a database with no object, or a dataset with any failed object (left
    incomplete, training cannot use it), stops the demo naming each distinct cause once.
    """
    with _progress() as bar:
        task = bar.add_task("objects", total=None, status="")

        def progress(key, done, total):
            bar.update(task, completed=done, total=total, status=key)

        summary = func(progress=progress, **kwargs)
    failed = f", {len(summary.failures)} failed" if summary.failures else ""
    console.print(f"  {len(summary.done)} computed, {len(summary.reused)} reused{failed}")
    if summary.failures and (stop_on_any_failure or summary.produced_nothing):
        raise DatasetError(
            f"the {stage} stage did not finish: {summary.failure_text()}. Fix the cause and run "
            "the same command again: it retries the failed objects and reuses the rest"
        )
    if summary.failures:
        console.print(f"  [yellow]warning:[/] {summary.failure_text()}", highlight=False)
    return summary


def _discard_previous_run(out: Path) -> None:
    """Remove the stage outputs of an earlier demo run in ``out`` (``--fresh``)."""
    for name in STAGE_OUTPUTS:
        path = out / name
        if path.is_dir():
            shutil.rmtree(path)
        elif path.exists():
            path.unlink()


def _database_table(db_root: Path) -> list[dict]:
    """One row per object: stable poses, grasps per gripper and the robust fraction."""
    import numpy as np

    from dexnet.data.database import ObjectDatabase

    rows = []
    for key, record in ObjectDatabase(db_root).records():
        row = {"object": key, "poses": len(record["stable_poses"]["probabilities"])}
        for name, group in record["grippers"].items():
            attrs = group["@attrs"]
            metric = group["metrics"].get(attrs["label_metric"])
            row[f"{name}_grasps"] = len(group["metrics"][next(iter(group["metrics"]))])
            if metric is not None:
                row[f"{name}_robust"] = float(np.mean(metric > attrs["label_threshold"]))
        rows.append(row)
    return rows


def _train(dataset: Path, model_dir: Path, sizes: DemoSizes, seed: int) -> dict:
    """Train (or resume, or reuse a finished run) and return the held-out metrics."""
    import dexnet.learn as learn
    from dexnet.data import TrainingDataset

    data = TrainingDataset(dataset)
    config_path = model_dir / "config.json"
    finished = config_path.is_file() and learn.read_model_config(model_dir).get("complete")
    if finished:
        trained_on = learn.read_model_config(model_dir)["dataset"]["checksum"]
        if trained_on != data.checksum():
            raise ConfigError(
                f"{model_dir} holds a model trained on another dataset; use another --out "
                "(e.g. the --quick and full demos need separate folders)"
            )
        console.print(f"  reused the finished model in {model_dir}")
    else:
        config = learn.TrainingConfig(
            architecture=DEMO_ARCHITECTURE, epochs=sizes.epochs, seed=seed
        )
        with _progress() as bar:
            task = bar.add_task("training", total=None, status="")

            def on_event(event) -> None:
                if event.kind == "start":
                    total = event.steps_per_epoch * config.epochs
                    bar.update(task, total=total, completed=event.step)
                elif event.kind == "step":
                    bar.update(task, completed=event.step,
                               status=f"epoch {event.epoch + 1} loss {event.loss:.3f}")  # fmt: skip
                elif event.kind == "evaluate":
                    bar.update(task, status="evaluating on held-out objects")

            learn.train(data, config, model_dir, resume=True, callback=on_event, report=True)
    metrics = json.loads((model_dir / "metrics.json").read_text())["metrics"]
    console.print(
        f"  held-out objects: accuracy {metrics['accuracy']:.3f}, "
        f"AP {metrics['average_precision']:.3f} on {metrics['num_samples']} grasps"
    )
    return metrics


def _plan_scenes(out: Path, sizes: DemoSizes, seed: int, backend: str) -> list[dict]:
    """CEM with the shipped models on rendered held-out scenes; one PNG per plan."""
    from dexnet.bench import TabletopConfig, judge_analytic, resolve_policies
    from dexnet.bench.judge import BenchPlan
    from dexnet.bench.tabletop import render_trial
    from dexnet.data.seeding import derive_rng
    from dexnet.viz.plans import save_zoomed_plan

    out.mkdir(parents=True, exist_ok=True)
    policies, notes = resolve_policies(["gqcnn-pj", "gqcnn-suction"])
    for note in notes:
        console.print(f"  [yellow]note:[/] {note}", highlight=False)
    config = TabletopConfig(seed=seed, backend=backend)
    rows = []
    with _progress() as bar:
        task = bar.add_task("scenes", total=sizes.plan_scenes * len(policies), status="")
        for t in range(sizes.plan_scenes):
            world, obj, T_world_obj, camera, observation, info = render_trial(config, t)
            for bp in policies:
                bar.update(task, status=f"{info['object']} · {bp.name}")
                row = {"scene": t, "object": info["object"], "policy": bp.name, "png": None,
                       "q": None, "robust_quality": None, "analytic_success": False}  # fmt: skip
                if observation is not None:
                    start = time.perf_counter()
                    action = bp.policy.plan(observation, rng=derive_rng(seed, "demo-plan", t))
                    row["planning_time"] = time.perf_counter() - start
                    png = out / f"scene-{t}-{bp.name}.png"
                    title = f"{info['object']}: {bp.name}, q = {action.q:.2f}"
                    save_zoomed_plan(observation, action, png, title)
                    verdict = judge_analytic(
                        BenchPlan.from_action(action, 0.0), obj, T_world_obj,
                        camera.T_world_camera, derive_rng(seed, "demo-judge", t, bp.name),
                        world.parallel_jaw, world.suction,
                    )  # fmt: skip
                    row.update(png=png.name, q=float(action.q), gripper=action.gripper,
                               robust_quality=verdict.quality,
                               analytic_success=verdict.success)  # fmt: skip
                rows.append(row)
                bar.advance(task)
    return rows


def _benchmarks(out: Path, sizes: DemoSizes, seed: int, backend: str):
    from dexnet.bench import TabletopConfig, run_tabletop
    from dexnet.bench.bin import BinBenchConfig, run_bin

    config = TabletopConfig(seed=seed, trials=sizes.trials, backend=backend)
    with _progress() as bar:
        task = bar.add_task("tabletop trials", total=sizes.trials, status="")
        tabletop = run_tabletop(
            out / "bench-tabletop", config, list(sizes.tabletop_policies),
            progress=lambda done, total: bar.update(task, completed=done),
        )  # fmt: skip
    bin_config = BinBenchConfig(seed=seed, episodes=1, num_objects=sizes.bin_objects,
                                max_attempts=sizes.bin_max_attempts, backend=backend)  # fmt: skip
    with _progress() as bar:
        task = bar.add_task("bin episodes", total=None, status="")
        heap = run_bin(
            out / "bench-bin", bin_config, list(sizes.bin_policies),
            progress=lambda done, total: bar.update(task, completed=done, total=total),
        )  # fmt: skip
    for note in tabletop.notes + heap.notes:
        console.print(f"  [yellow]note:[/] {note}", highlight=False)
    return tabletop, heap


def run_demo(out: Path, seed: int = 0, quick: bool = False, workers: int | None = None,
             backend: str = "auto", fresh: bool = False) -> Path:  # fmt: skip
    """Run every stage of the demo into ``out`` (see the module docstring); returns report.md.

    ``fresh`` first removes the stage outputs of an earlier run in ``out``. Raises
    :class:`~dexnet.errors.DatasetError` when objects of the database or dataset stage failed.
    """
    from dexnet.commands.demo_report import write_demo_report
    from dexnet.data.dataset import TrainingDataset
    from dexnet.data.generate import generate_database, generate_dataset

    sizes = DEMO_SIZES["quick" if quick else "full"]
    out = Path(out)
    if fresh:
        _discard_previous_run(out)
    out.mkdir(parents=True, exist_ok=True)
    config = _generation_config(sizes, seed)
    executor = "inline" if workers == 1 else "local"
    times: dict[str, float] = {}
    clock = time.perf_counter()

    def lap(name: str) -> None:
        nonlocal clock
        now = time.perf_counter()
        times[name], clock = now - clock, now

    _stage(1, f"database: {len(sizes.objects)} built-in objects, parallel jaw and suction")
    _generate("database", generate_database, root=out / "database", config=config,
              executor=executor, workers=workers, stop_on_any_failure=False)  # fmt: skip
    database = _database_table(out / "database")
    lap("database")
    _stage(2, "dataset: rendered parallel-jaw grasps")
    _generate("dataset", generate_dataset, db_root=out / "database", out_root=out / "dataset",
              config=config, executor=executor, workers=workers, backend=backend,
              stop_on_any_failure=True)  # fmt: skip
    from dexnet.data.card import dataset_card

    card = dataset_card(TrainingDataset(out / "dataset"))
    console.print("  " + card.splitlines()[2].lstrip("- "), highlight=False)
    lap("dataset")
    _stage(3, f"training: {DEMO_ARCHITECTURE}, {sizes.epochs} epoch(s)")
    metrics = _train(out / "dataset", out / "model", sizes, seed)
    lap("training")
    _stage(4, "planning: CEM with the shipped GQ-CNNs on held-out scenes")
    plans = _plan_scenes(out / "plans", sizes, seed, backend)
    lap("planning")
    _stage(5, "benchmarks: tabletop and bin picking in MuJoCo")
    tabletop, heap = _benchmarks(out, sizes, seed, backend)
    lap("benchmarks")
    _stage(6, "report")
    report = write_demo_report(
        out, sizes=sizes, seed=seed, database=database, card=card, metrics=metrics,
        plans=plans, tabletop=tabletop, heap=heap, times=times, architecture=DEMO_ARCHITECTURE,
    )  # fmt: skip
    console.print(f"report: {report}  ({sum(times.values()):.0f} s)", highlight=False)
    return report


@friendly_errors
def demo_command(
    out: Annotated[Path, typer.Option("--out", "-o", help="Report folder.")] = Path("reports/demo"),
    seed: Annotated[int, typer.Option(help="Global seed (same seed, same numbers).")] = 0,
    quick: Annotated[bool, typer.Option(help="Tiny stages (about a minute), for tests.")] = False,
    workers: Annotated[
        int | None, typer.Option(help="Generation worker processes (default: all cores).")
    ] = None,
    backend: Annotated[
        str,
        typer.Option(
            help="Renderer: auto (EGL, OSMesa, then ray casting), egl, osmesa, opengl or raycast."
        ),
    ] = "auto",
    fresh: Annotated[
        bool, typer.Option(help="Discard the stages of an earlier run in --out and start over.")
    ] = False,
) -> None:
    """Run the whole pipeline on the bundled data and write OUT/report.md.

    Database, dataset, a brief training, planning on rendered scenes, short tabletop and bin
    benchmarks, and a report linking all of it (a few minutes on 2 cores; resumes, and retries
    what failed; --fresh starts over).

    Example: dexnet demo --out reports/demo
    """
    run_demo(out, seed=seed, quick=quick, workers=workers, backend=backend, fresh=fresh)
