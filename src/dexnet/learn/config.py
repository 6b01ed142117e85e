"""Training configuration; defaults are the thesis values (section noted per field).

Load from YAML with :func:`load_training_config` (a file holding these keys at the top level
or under a ``training:`` section). The architecture is a registry name or a full
:class:`~dexnet.learn.architectures.ArchitectureConfig` mapping.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import Field, model_validator

from dexnet.config import DexnetModel, _read_yaml, _validate
from dexnet.learn.architectures import ArchitectureConfig, get_architecture
from dexnet.render.config import NoiseConfig

__all__ = ["TrainingConfig", "load_training_config"]


class TrainingConfig(DexnetModel):
    """How a GQ-CNN is trained: data split, optimizer, schedule, augmentation, runtime."""

    architecture: str | ArchitectureConfig = Field(
        "gqcnn-4.0-pj-32", description="Registry name or a full architecture mapping."
    )
    seed: int = Field(0, ge=0, description="Initialization, split, shuffling, augmentation.")
    epochs: int = Field(50, ge=1, description="Passes over the training split [8.3.3: 50].")
    batch_size: int = Field(128, ge=1, description="Training batch [4.4.3: 128; orig 4.0: 64].")
    learning_rate: float = Field(0.01, gt=0, description="Base learning rate [4.4.3, 8.3.3].")
    momentum: float = Field(0.9, ge=0, lt=1, description="SGD momentum [4.4.3, 8.3.3].")
    weight_decay: float = Field(
        5e-4, ge=0, description="L2 regularization λ (loss + λ/2 Σ w²), all parameters [8.3.3]."
    )
    lr_decay_rate: float = Field(0.95, gt=0, le=1, description="Staircase factor [8.3.3].")
    lr_decay_epochs: float = Field(
        0.5, gt=0, description="Epochs between learning-rate decays [8.3.3: 0.5]."
    )
    split: Literal["object", "pose", "image", "heap"] = Field(
        "object",
        description="Held-out groups. The thesis reports image-wise splits [4.4.2, 8.3.3]; "
        "object-wise is the default because it measures generalization to new objects; "
        "'heap' holds out whole rollouts of a heap dataset.",
    )
    val_fraction: float = Field(0.2, gt=0, lt=1, description="Held-out fraction [4.4.2: 20%].")
    symmetries: Literal["auto", "all", "mirror", "none"] = Field(
        "auto",
        description="Augmentation by centered flips: 'all' = identity, left-right, up-down "
        "and 180° rotation [4.2.3, 8.3.3]; 'mirror' = identity and left-right only; "
        "'auto' = 'all' for parallel jaw, 'mirror' for suction (an up-down flip would "
        "reverse the projected approach direction, which runs along +v).",
    )
    noise: bool | None = Field(
        None,
        description="Online depth noise; None = the architecture's thesis default "
        "(2.0/3.0 on [4.2.3], 4.0 off [8.3.3]).",
    )
    noise_model: NoiseConfig = Field(
        NoiseConfig(),
        description="α ~ Gamma on image and gripper depth of every sample, and correlated ε "
        "(grid_spacing in thumbnail pixels, orig gaussian_process_scaling_factor 4).",
    )
    noise_rate: float = Field(
        0.5, ge=0, le=1, description="Fraction of samples receiving ε [orig gp rate 0.5]."
    )
    class_balance: Literal["none", "weights", "sampling"] = Field(
        "none",
        description="'weights': cross-entropy weighted by inverse class frequency; "
        "'sampling': the minority class is oversampled to parity within each shuffle chunk.",
    )
    label_threshold: float | None = Field(
        None,
        description="Relabel as metrics > threshold; None = the dataset's labels. On a heap "
        "dataset of the jaws only collision-free rows with one target can be positive; the "
        "cup's heap datasets cannot be relabelled.",
    )
    init_model: Path | None = Field(None, description="Model directory to fine-tune from.")
    freeze_conv: bool = Field(
        False, description="Train only the fully connected layers (fine-tuning, thesis 5.2.2)."
    )
    eval_batch_size: int = Field(1024, ge=1, description="Batch for validation passes.")
    num_threads: int = Field(2, ge=1, description="torch intra-op threads (2-core machines).")
    shuffle_buffer_bytes: int = Field(
        512 << 20, ge=1 << 20, description="Rows shuffled together when reading shard chunks."
    )
    cache_bytes: int = Field(
        2 << 30, ge=0, description="Keep a split in memory if it fits (else read per epoch)."
    )
    log_every: int = Field(50, ge=1, description="Steps per training-curve point.")
    keep_checkpoints: int = Field(2, ge=1, description="Most recent epoch checkpoints kept.")
    remove_checkpoints: bool = Field(
        False, description="Delete checkpoints/ once the model directory is complete (shipping)."
    )

    @model_validator(mode="after")
    def _check(self) -> TrainingConfig:
        if self.freeze_conv and self.init_model is None:
            raise ValueError(
                "freeze_conv=True needs init_model (the model whose conv layers are kept)"
            )
        if isinstance(self.architecture, str):
            get_architecture(self.architecture)  # unknown names fail here, listing known ones
        return self

    def resolved_architecture(self) -> ArchitectureConfig:
        """The architecture config (registry lookup for a name)."""
        if isinstance(self.architecture, ArchitectureConfig):
            return self.architecture
        return get_architecture(self.architecture)

    def use_noise(self) -> bool:
        """Whether online noise is applied (explicit setting or the architecture default)."""
        return self.resolved_architecture().online_noise if self.noise is None else self.noise

    def flip_set(self) -> str:
        """'all', 'mirror' or 'none' after resolving 'auto' by gripper."""
        from dexnet.render.thumbnail_flips import flip_set_for

        return flip_set_for(self.resolved_architecture().gripper, self.symmetries)


def load_training_config(path: str | Path | None, overrides: dict | None = None) -> TrainingConfig:
    """A training config from YAML (top level or a ``training:`` section), with overrides.

    Parameters
    ----------
    path : path or None
        YAML file; None gives the defaults.
    overrides : dict, optional
        Top-level keys replaced after loading, e.g. ``{"epochs": 5}``.

    Raises
    ------
    ConfigError
        Missing file, invalid YAML, unknown keys or invalid values (all named).
    """
    data: dict = {}
    if path is not None:
        data = _read_yaml(Path(path))
        if isinstance(data.get("training"), dict):  # a combined file, or a training: section
            data = data["training"]
    data = {**data, **(overrides or {})}
    return _validate(TrainingConfig, data, str(path) if path else "training config")
