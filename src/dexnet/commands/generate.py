"""``dexnet generate ...`` and ``dexnet dataset ...``: build databases and datasets."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from dexnet.commands.common import ConfigOption, console, err_console, friendly_errors

generate_app = typer.Typer(
    help="Generate object databases and training datasets.", no_args_is_help=True
)
dataset_app = typer.Typer(help="Inspect training datasets.", no_args_is_help=True)

ExecutorOption = Annotated[str, typer.Option(help="'local' (processes), 'inline' or 'ray'.")]
WorkersOption = Annotated[int | None, typer.Option(help="Worker processes (default: all cores).")]
AddressOption = Annotated[
    str | None, typer.Option(help="Ray cluster address (with --executor ray).")
]


def _config(path: Path | None):
    from dexnet.config import load_config
    from dexnet.data.config import GenerationConfig

    return load_config(path, GenerationConfig, section="generation")


def _run_with_progress(label: str, func, **kwargs):
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    columns = (
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[key]}"),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
    )
    with Progress(*columns, console=err_console) as bar:
        task = bar.add_task(label, total=None, key="")

        def progress(key, done, total):
            bar.update(task, completed=done, total=total, key=key)

        return func(progress=progress, **kwargs)


def _counting(func):
    """``func`` whose ``progress(done, total)`` feeds :func:`_run_with_progress`'s bar."""

    def run(progress, **kwargs):
        return func(progress=lambda done, total: progress("", done, total), **kwargs)

    return run


def _report(summary, what: str, failures_are_fatal: bool) -> None:
    """Print the counts; failures once per distinct cause; exit 1 when the stage is unusable.

    A database with some failed objects is usable (the dataset stage takes the objects it
    has); one with none, or a dataset with any failed object (left incomplete), is not.
    """
    console.print(
        f"{what}: {len(summary.done)} computed, {len(summary.reused)} reused, "
        f"{len(summary.failures)} failed" + (f", {summary.rows} rows" if summary.rows else "")
    )
    if not summary.failures:
        return
    retry = "run the same command again to retry the failed objects (the rest is reused)"
    if failures_are_fatal or summary.produced_nothing:
        state = "incomplete" if what == "dataset" else "empty"
        err_console.print(
            f"[bold red]error:[/] {what} {state}: {summary.failure_text()}; fix the cause and "
            f"{retry}",
            highlight=False,
        )
        raise typer.Exit(1)
    err_console.print(f"[yellow]warning:[/] {summary.failure_text()}; {retry}", highlight=False)


@generate_app.command("database")
@friendly_errors
def generate_database_command(
    database: Annotated[Path, typer.Argument(help="Database folder (created or completed).")],
    config: ConfigOption = None,
    executor: ExecutorOption = "local",
    workers: WorkersOption = None,
    address: AddressOption = None,
) -> None:
    """Objects → stable poses → grasps → robust metrics (resumable, incremental).

    Example: dexnet generate database db/ --config configs/dexnet2.yaml --workers 2
    """
    from dexnet.data.generate import generate_database

    summary = _run_with_progress(
        "database",
        generate_database,
        root=database,
        config=_config(config),
        executor=executor,
        workers=workers,
        address=address,
    )
    _report(summary, "database", failures_are_fatal=False)


@generate_app.command("dataset")
@friendly_errors
def generate_dataset_command(
    database: Annotated[Path, typer.Argument(help="Database from `dexnet generate database`.")],
    dataset: Annotated[Path, typer.Argument(help="Dataset folder (created; resumes).")],
    config: ConfigOption = None,
    executor: ExecutorOption = "local",
    workers: WorkersOption = None,
    address: AddressOption = None,
) -> None:
    """Database → rendered images → grasp thumbnails + labels, in checksummed shards.

    Example: dexnet generate dataset db/ dataset/ --config configs/dexnet2.yaml
    """
    from dexnet.data.generate import generate_dataset

    summary = _run_with_progress(
        "dataset",
        generate_dataset,
        db_root=database,
        out_root=dataset,
        config=_config(config),
        executor=executor,
        workers=workers,
        address=address,
    )
    _report(summary, "dataset", failures_are_fatal=True)


@generate_app.command("heap-dataset")
@friendly_errors
def generate_heap_dataset_command(
    out: Annotated[Path, typer.Argument(help="Output folder (created; resumes).")],
    episodes: Annotated[int, typer.Option(help="Heaps rolled out.", min=1)] = 10,
    num_objects: Annotated[int, typer.Option(help="Objects per heap.", min=1)] = 10,
    epsilon: Annotated[float, typer.Option(help="P(a random candidate is executed).")] = 0.1,
    jaw_candidates: Annotated[int, typer.Option(help="Image jaw candidates per step.")] = 300,
    suction_candidates: Annotated[int, typer.Option(help="Image cup candidates per step.")] = 300,
    supervisor_mixing: Annotated[
        int, typer.Option(help="Supervisor candidates per gripper added each step.")
    ] = 30,
    objects: Annotated[
        str, typer.Option(help="'training', or 'test' (held-out objects: a test set).")
    ] = "training",
    urdf_pool: Annotated[
        int | None, typer.Option(help="Draw random_urdfs below this number only (all: 800).")
    ] = None,
    procedural_pool: Annotated[
        int,
        typer.Option(help="Also draw the first N procedural objects of each training family."),
    ] = 0,
    backend: Annotated[str, typer.Option(help="Render backend.")] = "auto",
    seed: Annotated[int, typer.Option(help="Global seed.")] = 0,
    executor: ExecutorOption = "local",
    workers: WorkersOption = None,
) -> None:
    """Supervisor rollouts in the bin: labelled image candidates of both grippers (Dex-Net 4.0).

    Writes OUT/parallel_jaw/ and OUT/suction/ (training datasets, checksummed shards) and
    OUT/states/ (each step's heap, so any label can be recomputed).

    Example: dexnet generate heap-dataset heaps/ --episodes 20 --epsilon 0.1
    """
    from dexnet.rollouts.heap_dataset import HeapDatasetConfig, generate_heap_dataset

    config = HeapDatasetConfig(
        episodes=episodes, num_objects=num_objects, epsilon=epsilon,
        jaw_candidates=jaw_candidates, suction_candidates=suction_candidates,
        supervisor_mixing=supervisor_mixing, objects=objects, urdf_pool=urdf_pool,
        procedural_pool=procedural_pool, backend=backend, seed=seed,
    )  # fmt: skip
    summary = _run_with_progress(
        "episodes",
        _counting(generate_heap_dataset),
        out=out,
        config=config,
        executor=executor,
        workers=workers,
    )
    for gripper in ("parallel_jaw", "suction"):
        row = summary[gripper]
        console.print(
            f"{out / gripper}: {row['rows']} rows, {100 * row['positive_rate']:.1f} % positive"
        )
    for episode, error in summary["failed"].items():
        err_console.print(f"[red]episode {episode} failed[/]: {error}")
    if summary["failed"]:
        raise typer.Exit(1)


@generate_app.command("heap-prepare")
@friendly_errors
def generate_heap_prepare_command(
    urdf_pool: Annotated[
        int | None, typer.Option(help="random_urdfs below this number only (all: 800).")
    ] = None,
    procedural_pool: Annotated[
        int,
        typer.Option(help="Also decompose the first N procedural objects of each training family."),
    ] = 0,
    limit: Annotated[int | None, typer.Option(help="Only the first LIMIT objects.")] = None,
    executor: ExecutorOption = "local",
    workers: WorkersOption = None,
) -> None:
    """Decompose the heaps' training objects into convex parts once (cached; resumes).

    The 860 of the default pool, plus 6 × N with --procedural-pool N.

    A heap world decomposes each new object (~15 s each with CoACD); run this once per
    machine so that `dexnet generate heap-dataset` never waits for it.

    Example: dexnet generate heap-prepare --workers 2
    """
    from dexnet.rollouts.heap_dataset import prepare_heap_objects

    summary = _run_with_progress(
        "objects",
        _counting(prepare_heap_objects),
        executor=executor,
        workers=workers,
        urdf_pool=urdf_pool,
        limit=limit,
        procedural_pool=procedural_pool,
    )
    console.print(f"{summary['decomposed']} objects decomposed (cached)")
    for key, error in summary["failed"].items():
        err_console.print(f"[yellow]failed[/] {key}: {error}")


@dataset_app.command("info")
@friendly_errors
def dataset_info_command(
    dataset: Annotated[Path, typer.Argument(help="Dataset folder.")],
    png: Annotated[
        Path | None, typer.Option(help="Card figure (default: <dataset>/card.png).")
    ] = None,
    verify: Annotated[bool, typer.Option(help="Check every shard checksum.")] = True,
) -> None:
    """Print a dataset card (counts, label balance, metrics) and save a figure of it.

    Example: dexnet dataset info dataset/
    """
    from dexnet.data.card import dataset_card
    from dexnet.data.dataset import TrainingDataset
    from dexnet.viz.datasets import save_card_figure

    ds = TrainingDataset(dataset)
    if verify:
        ds.verify()
    console.print(dataset_card(ds), markup=False, highlight=False)
    path = save_card_figure(ds, png or Path(dataset) / "card.png")  # refuses an empty dataset
    console.print(f"wrote {path}")
