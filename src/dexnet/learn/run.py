"""A prepared training run: checked dataset, split, normalization, network, loaders.

:func:`prepare_run` does every check that can fail on bad input (field shapes, gripper,
empty splits, one class only, NaN inputs) before the first optimizer step, so
:func:`dexnet.learn.train` fails fast with a :class:`~dexnet.errors.DatasetError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch

from dexnet.data.dataset import TrainingDataset
from dexnet.data.seeding import derive_seed
from dexnet.errors import DatasetError
from dexnet.learn.augment import add_training_noise, random_flips
from dexnet.learn.checkpoints import run_fingerprint
from dexnet.learn.config import TrainingConfig
from dexnet.learn.data import ShardBatches, check_dataset, labels_of
from dexnet.learn.model import GQCNN, ModelError
from dexnet.learn.model_dir import load_model
from dexnet.learn.network import GQCNNNetwork
from dexnet.learn.normalization import Normalization, check_finite, compute_normalization

__all__ = ["TrainingRun", "batch_tensors", "prepare_run"]


@dataclass
class TrainingRun:
    """Everything a training loop needs, prepared and checked before it starts."""

    config: TrainingConfig
    dataset: TrainingDataset
    network: GQCNNNetwork
    normalization: Normalization
    train_batches: ShardBatches
    val_batches: ShardBatches
    optimizer: torch.optim.Optimizer
    class_weights: torch.Tensor | None
    fingerprint: str
    metadata: dict
    steps_per_epoch: int
    decay_steps: int


def _split(dataset, config: TrainingConfig):
    train_idx, val_idx = dataset.split(config.split, config.val_fraction, config.seed)
    for name, rows in (("training", train_idx), ("validation", val_idx)):
        if len(rows) == 0:
            raise DatasetError(
                f"{dataset.root}: the {config.split}-wise split leaves the "
                f"{name} split empty (val_fraction {config.val_fraction})"
            )
    return train_idx, val_idx


def _base_model(config: TrainingConfig, architecture) -> GQCNN | None:
    if config.init_model is None:
        return None
    base = load_model(config.init_model)
    if base.config.architecture != architecture:
        raise ModelError(
            f"{config.init_model}: architecture {base.config.name} differs from "
            f"the training architecture {architecture.name}"
        )
    return base


def prepare_run(
    dataset, config: TrainingConfig, normalization: Normalization | None
) -> TrainingRun:
    """Check the dataset, split it, normalize, and build network, optimizer and loaders.

    Parameters
    ----------
    dataset : TrainingDataset
    config : TrainingConfig
    normalization : Normalization or None
        Statistics saved by an interrupted run (skips recomputing them); None computes them
        from the training split (or takes the fine-tuning base model's).

    Raises
    ------
    DatasetError
        Fields that do not fit, an empty split, a single class, non-finite inputs, a test
        dataset of held-out objects.
    ModelError
        A fine-tuning base model of another architecture.
    """
    architecture = config.resolved_architecture()
    if dataset.metadata.get("held_out_objects"):
        raise DatasetError(
            f"{dataset.root}: a test dataset of held-out objects (objects='test'); "
            "training on it would leak the test split: evaluate on it instead"
        )
    check_dataset(dataset, architecture, config.label_threshold)
    train_idx, val_idx = _split(dataset, config)
    train_labels = labels_of(dataset, train_idx, config.label_threshold)
    val_labels = labels_of(dataset, val_idx, config.label_threshold)
    counts = np.bincount(train_labels, minlength=2)
    if counts.min() == 0:
        raise DatasetError(
            f"{dataset.root}: the training split holds only label "
            f"{int(np.argmax(counts))} ({counts.max()} rows); nothing to learn"
        )
    pose_inputs = architecture.pose_inputs
    base = _base_model(config, architecture)
    if normalization is not None:  # resuming: statistics (and NaN checks) done at the start
        pass
    elif base is not None:  # fine-tuning keeps the inputs the conv layers were trained on
        normalization = base.config.normalization
        check_finite(dataset, train_idx, ("depth_images", *pose_inputs))
    else:
        subtract = architecture.image_input == "depth_sub"
        normalization = compute_normalization(dataset, train_idx, pose_inputs, subtract)
    if normalization.pose_inputs != pose_inputs:
        raise ModelError(
            f"normalization covers {normalization.pose_inputs}, the architecture "
            f"takes {pose_inputs}"
        )
    if normalization.subtract_grasp_depth != (architecture.image_input == "depth_sub"):
        raise ModelError(
            f"the normalization {'subtracts' if normalization.subtract_grasp_depth else 'keeps'}"
            f" the gripper depth, architecture {architecture.name} has image input "
            f"{architecture.image_input!r} (fine-tune from a model with the same input)"
        )
    check_finite(dataset, val_idx, ("depth_images", *pose_inputs))
    generator = torch.Generator().manual_seed(derive_seed(config.seed, "init") % (1 << 63))
    network = GQCNNNetwork(architecture, generator)
    if base is not None:
        network.load_state_dict(base.network.state_dict())
    if config.freeze_conv:
        for parameter in network.conv_parameters():
            parameter.requires_grad_(False)
    optimizer = torch.optim.SGD(
        [p for p in network.parameters() if p.requires_grad],
        lr=config.learning_rate,
        momentum=config.momentum,
        weight_decay=config.weight_decay,
    )
    fields = ("depth_images", *pose_inputs)
    loaders = [
        ShardBatches(
            dataset,
            idx,
            fields,
            labels,
            config.batch_size,
            config.shuffle_buffer_bytes,
            config.cache_bytes,
        )
        for idx, labels in ((train_idx, train_labels), (val_idx, val_labels))
    ]
    weights = None
    if config.class_balance == "weights":
        weights = torch.tensor(len(train_labels) / (2.0 * counts), dtype=torch.float32)
    steps_per_epoch = math.ceil(len(train_idx) / config.batch_size)
    checksum = dataset.checksum()
    metadata = {
        "training": config.model_dump(mode="json"),
        "dataset": {
            "path": str(dataset.root),
            "checksum": checksum,
            "num_rows": len(dataset),
            "num_train": len(train_idx),
            "num_val": len(val_idx),
            "train_positive_fraction": float(counts[1] / counts.sum()),
        },
    }
    return TrainingRun(
        config,
        dataset,
        network,
        normalization,
        loaders[0],
        loaders[1],
        optimizer,
        weights,
        run_fingerprint(config, checksum),
        metadata,
        steps_per_epoch,
        max(1, round(config.lr_decay_epochs * steps_per_epoch)),
    )


def batch_tensors(batch: dict, run: TrainingRun, rng: np.random.Generator | None):
    """Network inputs of a batch from :class:`~dexnet.learn.data.ShardBatches`.

    Parameters
    ----------
    batch : dict
        ``depth_images`` (B, S, S, 1) float32 m, pose fields (B,), ``labels`` (B,).
    run : TrainingRun
    rng : numpy.random.Generator or None
        Augmentation generator (flips, then noise); None: no augmentation (validation).

    Returns
    -------
    images : (B, 1, S, S) float32 tensor, normalized, channels-last
    poses : (B, P) float32 tensor, normalized
    labels : (B,) int64 tensor
    """
    config = run.config
    size = run.network.architecture.input_size
    images = batch["depth_images"].reshape(-1, size, size)
    depths = batch["grasp_depths"].astype(np.float32)
    if rng is not None:
        images = random_flips(images, rng, config.flip_set())
        if config.use_noise():
            images, depths = add_training_noise(
                images, depths, rng, config.noise_model, config.noise_rate
            )
    columns = [depths] + [
        batch[name].astype(np.float32) for name in run.network.architecture.pose_inputs[1:]
    ]
    poses = run.normalization.poses(np.stack(columns, axis=1))
    x = run.normalization.images(images, depths)[:, None]
    x = torch.from_numpy(np.ascontiguousarray(x))
    return (
        x.contiguous(memory_format=torch.channels_last),
        torch.from_numpy(poses),
        torch.from_numpy(batch["labels"].astype(np.int64)),
    )
