"""GQ-CNN training: SGD with momentum, staircase decay, L2, cross-entropy [4.2.3, 8.3.3].

``train(dataset_dir, config, out_dir)`` checks the dataset against the architecture (field
shapes, gripper, NaN inputs, empty splits) before any optimization, splits it (object-wise
by default), computes the input normalization from the training split, trains, writes a
checkpoint after every epoch, and writes the model directory (:mod:`dexnet.learn.model_dir`)
with curves and, by default, an evaluation report on the held-out split.

Determinism: the same config, seed, dataset and thread count give the same weight bytes.
Initialization uses a torch generator seeded from (seed, "init"); each epoch's shuffling and
augmentation use numpy generators derived from (seed, stream, epoch); torch runs with
``use_deterministic_algorithms``. A run interrupted after any epoch and resumed from its
checkpoint therefore ends with exactly the weights of an uninterrupted run.

Progress is reported through ``callback(TrainingEvent)``; nothing is printed here.
"""

from __future__ import annotations

import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

from dexnet.data.dataset import TrainingDataset, write_json_atomic
from dexnet.data.seeding import derive_rng
from dexnet.learn.checkpoints import (
    latest_checkpoint,
    load_checkpoint,
    run_fingerprint,
    save_checkpoint,
)
from dexnet.learn.config import TrainingConfig
from dexnet.learn.evaluate import SUMMARY_METRICS, evaluate, json_safe
from dexnet.learn.model import GQCNN, ModelConfig, ModelError
from dexnet.learn.model_dir import MODEL_FORMAT, read_model_config, save_model
from dexnet.learn.normalization import Normalization
from dexnet.learn.report import plot_curves, write_report
from dexnet.learn.run import TrainingRun, batch_tensors, prepare_run

__all__ = ["TrainingEvent", "train"]


@dataclass
class TrainingEvent:
    """One progress report.

    Attributes
    ----------
    kind : {"start", "step", "epoch", "evaluate", "done"}
    epoch : int
        Current epoch, 0-based ("epoch": the epoch just finished).
    epochs : int
    step : int
        Optimizer steps so far.
    steps_per_epoch : int
    loss, accuracy : float
        Training batch loss / accuracy ("step"); validation values ("epoch").
    samples_per_second : float
        Training throughput over the last logging window.
    learning_rate : float
    info : dict
        Extra values (split sizes on "start", validation metrics on "epoch").
    """

    kind: str
    epoch: int = 0
    epochs: int = 0
    step: int = 0
    steps_per_epoch: int = 0
    loss: float = float("nan")
    accuracy: float = float("nan")
    samples_per_second: float = float("nan")
    learning_rate: float = float("nan")
    info: dict = field(default_factory=dict)


def _emit(callback, event: TrainingEvent) -> None:
    if callback is not None:
        callback(event)


def _validate(run: TrainingRun) -> dict:
    """Unweighted validation loss, accuracy and balanced accuracy."""
    run.network.eval()
    loss_sum, correct, n = 0.0, 0, 0
    hits, totals = np.zeros(2), np.zeros(2)
    with torch.inference_mode():
        for batch in run.val_batches.sequential(run.config.eval_batch_size):
            x, p, y = batch_tensors(batch, run, None)
            logits = run.network(x, p)
            loss_sum += float(F.cross_entropy(logits, y, reduction="sum"))
            right = (logits.argmax(1) == y).numpy()
            labels = y.numpy()
            correct += int(right.sum())
            n += len(labels)
            for c in (0, 1):
                hits[c] += right[labels == c].sum()
                totals[c] += (labels == c).sum()
    run.network.train()
    rates = [hits[c] / totals[c] for c in (0, 1) if totals[c]]
    return {
        "loss": loss_sum / n,
        "accuracy": correct / n,
        "balanced_accuracy": float(np.mean(rates)),
    }


def _resume_state(out: Path, fingerprint: str, resume: bool) -> dict | None:
    """Refuse a finished model; return the checkpoint to resume from, if any."""
    if (out / "config.json").is_file() and read_model_config(out).get("complete"):
        raise ModelError(
            f"{out}: already holds a trained model; choose another output directory or delete it"
        )
    path = latest_checkpoint(out)
    if path is None:
        return None
    if not resume:
        for old in (out / "checkpoints").glob("epoch-*.pt"):
            old.unlink()
        return None
    return load_checkpoint(path, fingerprint)


def _train_epoch(run: TrainingRun, epoch: int, step: int, curves: dict, callback) -> int:
    config = run.config
    shuffle = derive_rng(config.seed, "shuffle", epoch)
    augment = derive_rng(config.seed, "augment", epoch)
    window = {"loss": 0.0, "correct": 0, "n": 0, "steps": 0, "time": time.perf_counter()}
    balance = config.class_balance == "sampling"
    for batch in run.train_batches.epoch(shuffle, balance):
        lr = config.learning_rate * config.lr_decay_rate ** (step // run.decay_steps)
        for group in run.optimizer.param_groups:
            group["lr"] = lr
        x, p, y = batch_tensors(batch, run, augment)
        logits = run.network(x, p)
        loss = F.cross_entropy(logits, y, weight=run.class_weights)
        run.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        run.optimizer.step()
        step += 1
        loss_value = float(loss.detach())
        correct = int((logits.detach().argmax(1) == y).sum())
        window["loss"] += loss_value * len(y)
        window["correct"] += correct
        window["n"] += len(y)
        window["steps"] += 1
        rate = window["n"] / max(time.perf_counter() - window["time"], 1e-9)
        _emit(
            callback,
            TrainingEvent(
                "step",
                epoch,
                config.epochs,
                step,
                run.steps_per_epoch,
                loss_value,
                correct / len(y),
                rate,
                lr,
            ),
        )
        if window["steps"] == config.log_every:
            curves["train"].append(
                {
                    "step": step,
                    "epoch": step / run.steps_per_epoch,
                    "learning_rate": lr,
                    "loss": window["loss"] / window["n"],
                    "accuracy": window["correct"] / window["n"],
                    "samples_per_second": rate,
                }
            )
            window = {"loss": 0.0, "correct": 0, "n": 0, "steps": 0, "time": time.perf_counter()}
    return step


def train(
    dataset_dir: str | Path | TrainingDataset,
    config: TrainingConfig | None = None,
    out_dir: str | Path = "model",
    resume: bool = True,
    callback: Callable[[TrainingEvent], None] | None = None,
    report: bool = True,
) -> GQCNN:
    """Train a GQ-CNN and write its model directory.

    Parameters
    ----------
    dataset_dir : path or TrainingDataset
        A dataset written by ``dexnet generate dataset`` (:class:`~dexnet.data.ShardWriter`).
    config : TrainingConfig, optional
        Thesis defaults when omitted.
    out_dir : path
        Model directory (created). Checkpoints go to ``out_dir/checkpoints``.
    resume : bool
        Continue from the newest checkpoint of the same run (False: start over).
    callback : callable, optional
        Receives :class:`TrainingEvent` s ("start", every "step", every "epoch",
        "evaluate", "done").
    report : bool
        Evaluate on the held-out split and write report.md + plots into ``out_dir``.

    Returns
    -------
    GQCNN
        The final model (also written to ``out_dir``).

    Raises
    ------
    DatasetError
        Fields that do not fit the architecture, NaN inputs, empty splits, one class only.
    ModelError
        ``out_dir`` holds a finished model or a checkpoint of another run.
    """
    config = config or TrainingConfig()
    dataset = (
        dataset_dir if isinstance(dataset_dir, TrainingDataset) else TrainingDataset(dataset_dir)
    )
    torch.set_num_threads(config.num_threads)
    out = Path(out_dir)
    state = _resume_state(out, run_fingerprint(config, dataset.checksum()), resume)
    saved = None if state is None else Normalization.model_validate(state["normalization"])
    run = prepare_run(dataset, config, saved)
    out.mkdir(parents=True, exist_ok=True)
    curves: dict = {"train": [], "val": []}
    start_epoch, step = 0, 0
    if state is not None:
        run.network.load_state_dict(state["model"])
        run.optimizer.load_state_dict(state["optimizer"])
        start_epoch, step, curves = state["epoch"], state["step"], state["curves"]
    model = GQCNN(
        ModelConfig(architecture=run.network.architecture, normalization=run.normalization),
        run.network,
        run.metadata,
    )
    write_json_atomic(out / "config.json", {**run.metadata, "format": MODEL_FORMAT,
                                            "complete": False})  # fmt: skip
    info = {k: run.metadata["dataset"][k] for k in ("num_train", "num_val")}
    _emit(
        callback,
        TrainingEvent(
            "start",
            start_epoch,
            config.epochs,
            step,
            run.steps_per_epoch,
            info={**info, "resumed": state is not None},
        ),
    )
    deterministic = torch.are_deterministic_algorithms_enabled()
    torch.use_deterministic_algorithms(True)
    try:
        run.network.train()
        for epoch in range(start_epoch, config.epochs):
            step = _train_epoch(run, epoch, step, curves, callback)
            val = _validate(run)
            curves["val"].append({"epoch": epoch + 1, "step": step, **val})
            save_checkpoint(out, _checkpoint(run, epoch + 1, step, curves), config.keep_checkpoints)
            event = TrainingEvent("epoch", epoch, config.epochs, step, run.steps_per_epoch,
                                  val["loss"], val["accuracy"], info=val)  # fmt: skip
            _emit(callback, event)
    finally:
        torch.use_deterministic_algorithms(deterministic)
    _finish(model, run, out, curves, report, callback, step)
    return model


def _checkpoint(run: TrainingRun, epoch: int, step: int, curves: dict) -> dict:
    """Everything needed to continue after ``epoch`` epochs (see :mod:`.checkpoints`)."""
    return {
        "epoch": epoch,
        "step": step,
        "model": run.network.state_dict(),
        "optimizer": run.optimizer.state_dict(),
        "curves": curves,
        "fingerprint": run.fingerprint,
        "torch_rng": torch.get_rng_state(),
        "normalization": run.normalization.model_dump(mode="json"),
    }


def _finish(model: GQCNN, run: TrainingRun, out: Path, curves: dict, report: bool, callback,
            step: int) -> None:  # fmt: skip
    """Write curves, the final model (complete) and, optionally, the evaluation report."""
    config = run.config
    run.network.eval()
    write_json_atomic(out / "curves.json", curves)
    evaluation = None
    if report:
        _emit(callback, TrainingEvent("evaluate", config.epochs - 1, config.epochs, step))
        rows = run.val_batches.indices
        evaluation = evaluate(model, run.dataset, rows, config.label_threshold, split="val")
    final = {"final_validation": curves["val"][-1] if curves["val"] else None}
    if evaluation is not None:
        final["evaluation"] = json_safe({k: evaluation.metrics[k] for k in SUMMARY_METRICS})
    save_model(model, out, {**final, "complete": True})
    if evaluation is not None:
        write_report(evaluation, out, curves)
    else:
        plot_curves(curves, out / "curves.png")
    if config.remove_checkpoints:
        shutil.rmtree(out / "checkpoints", ignore_errors=True)
    _emit(callback, TrainingEvent("done", config.epochs - 1, config.epochs, step))
