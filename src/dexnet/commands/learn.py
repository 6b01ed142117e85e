"""``dexnet train`` and ``dexnet evaluate``: thin entry points over :mod:`dexnet.learn`.

torch is imported inside the commands, so ``dexnet --help`` stays fast.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from dexnet.commands.common import console, friendly_errors
from dexnet.errors import ConfigError, DexnetError

__all__ = ["evaluate_command", "train_command"]


def _overrides(pairs: list[str] | None) -> dict:
    """``["epochs=5", "noise=true"]`` → ``{"epochs": 5, "noise": True}`` (YAML values)."""
    import yaml

    result = {}
    for pair in pairs or []:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise ConfigError(f"--set expects key=value, got {pair!r}")
        result[key.strip()] = yaml.safe_load(value)
    return result


def _progress():
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    return Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[status]}"),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        console=console,
    )


def _metrics_table(title: str, metrics: dict) -> Table:
    table = Table(title=title)
    table.add_column("metric")
    table.add_column("value", justify="right")
    from dexnet.learn.evaluate import SUMMARY_METRICS

    for key in SUMMARY_METRICS:
        value = metrics.get(key)
        table.add_row(
            key.replace("_", " "), f"{value:.4f}" if isinstance(value, float) else str(value)
        )
    return table


@friendly_errors
def train_command(
    dataset: Annotated[Path, typer.Argument(help="Dataset folder from `dexnet generate dataset`.")],
    config: Annotated[
        Path | None,
        typer.Option("--config", "-c", help="YAML training config (top level or `training:`)."),
    ] = None,
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Model directory (default models/<arch>).")
    ] = None,
    architecture: Annotated[
        str | None, typer.Option("--architecture", "-a", help="e.g. gqcnn-4.0-pj-32.")
    ] = None,
    epochs: Annotated[int | None, typer.Option(help="Override the number of epochs.")] = None,
    seed: Annotated[int | None, typer.Option(help="Override the seed.")] = None,
    set_: Annotated[
        list[str] | None,
        typer.Option("--set", help="Override a config key, e.g. --set batch_size=64."),
    ] = None,
    resume: Annotated[
        bool, typer.Option(help="Continue from the newest checkpoint of the same run.")
    ] = True,
    report: Annotated[bool, typer.Option(help="Evaluate on the held-out split.")] = True,
) -> None:
    """Train a GQ-CNN on a dataset; checkpoints every epoch, resumes, writes a report.

    Example: dexnet train datasets/pj --config train.yaml --out models/pj-32
    """
    import dexnet.learn as learn

    overrides = _overrides(set_)
    for key, value in (("architecture", architecture), ("epochs", epochs), ("seed", seed)):
        if value is not None:
            overrides[key] = value
    cfg = learn.load_training_config(config, overrides)
    arch = cfg.resolved_architecture()
    out = out or Path("models") / arch.name
    console.print(
        f"training {arch.name} ({learn.parameter_count(arch):,} parameters) on {dataset} → {out}"
    )
    with _progress() as progress:
        epoch_task = progress.add_task("epochs", total=cfg.epochs, status="")
        step_task = progress.add_task("epoch", total=None, status="")
        in_epoch = [0]  # steps since the last epoch ended

        def on_event(event) -> None:
            if event.kind == "start":
                info = event.info
                resumed = ", resumed" if info.get("resumed") else ""
                progress.console.print(
                    f"{info['num_train']:,} training / {info['num_val']:,} "
                    f"held-out grasps ({cfg.split}-wise{resumed})"
                )
                progress.update(epoch_task, completed=event.epoch)
                progress.update(step_task, total=event.steps_per_epoch)
            elif event.kind == "step":
                in_epoch[0] += 1
                progress.update(
                    step_task,
                    completed=in_epoch[0],
                    description=f"epoch {event.epoch + 1}",
                    status=f"loss {event.loss:.3f} acc {event.accuracy:.3f} "
                    f"{event.samples_per_second:,.0f}/s lr {event.learning_rate:.4f}",
                )
            elif event.kind == "epoch":
                progress.update(
                    epoch_task,
                    completed=event.epoch + 1,
                    status=f"val loss {event.loss:.3f} acc {event.accuracy:.3f}",
                )
                progress.reset(step_task, total=event.steps_per_epoch)
                in_epoch[0] = 0
            elif event.kind == "evaluate":
                progress.update(step_task, description="evaluating", status="")

        model = learn.train(dataset, cfg, out, resume=resume, callback=on_event, report=report)
    evaluation = model.metadata.get("evaluation")
    if evaluation:
        console.print(_metrics_table(f"{arch.name}: held-out split", evaluation))
    _write_onnx(out, model)
    console.print(f"model → {out}" + (f" (report: {out / 'report.md'})" if report else ""))


def _write_onnx(out: Path, model) -> None:
    """``out/model.onnx``, which the ranking and CEM policies score with (no torch start-up).

    About 0.2-2 s; without the ``onnx`` package it is skipped with a note (planning then
    loads the torch model).
    """
    from dexnet.learn.export import export_model_dir

    try:
        path = export_model_dir(out, model)
    except DexnetError as error:
        console.print(f"[yellow]no model.onnx[/]: {error}; planning will load the torch model")
        return
    console.print(f"ONNX for torch-free planning → {path}")


@friendly_errors
def evaluate_command(
    model: Annotated[Path, typer.Argument(help="Model directory.")],
    dataset: Annotated[Path, typer.Argument(help="Dataset folder.")],
    split: Annotated[
        str,
        typer.Option(
            help="auto (held-out rows of the training dataset, else all), val, train or all."
        ),
    ] = "auto",
    out: Annotated[
        Path | None,
        typer.Option(
            "--out", "-o", help="Report folder (default MODEL/evaluation/<dataset>-<split>)."
        ),
    ] = None,
) -> None:
    """Evaluate a model on a dataset: metrics, ROC/PR, calibration, per object, report.

    Example: dexnet evaluate models/pj-32 datasets/pj
    """
    import dexnet.learn as learn
    from dexnet.data import TrainingDataset

    gqcnn = learn.load_model(model)
    data = TrainingDataset(dataset)
    rows, split = learn.held_out_indices(gqcnn, data, split)
    with _progress() as progress:
        task = progress.add_task("scoring", total=len(rows), status="")
        evaluation = learn.evaluate(
            gqcnn,
            data,
            rows,
            split=split,
            callback=lambda done, total: progress.update(task, completed=done),
        )
    folder = out or model / "evaluation" / f"{dataset.name}-{split}"
    path = learn.write_report(evaluation, folder)
    console.print(
        _metrics_table(f"{gqcnn.config.name} on {dataset.name} ({split})", evaluation.metrics)
    )
    console.print(f"report → {path}")
