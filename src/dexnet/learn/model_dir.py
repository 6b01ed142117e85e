"""The model directory format (DESIGN.md section 4) and :func:`load_model`.

Layout::

    <model>/config.json          format, architecture, training config, dataset fingerprint,
                                 split sizes, parameter count, versions, "complete"
    <model>/normalization.json   input statistics of the training split
    <model>/weights.safetensors  float32 tensors named after the layers (weights.pt accepted)
    <model>/curves.json, curves.png             training curves (written by training)
    <model>/report.md, *.png, metrics.json, per_object.csv     evaluation report
    <model>/checkpoints/epoch-NNNN.pt           resumable training state

JSON files are written atomically (temporary file + rename); weights are written to a
temporary name and renamed, so a reader never sees half a model.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import torch

import dexnet
from dexnet.data.dataset import write_json_atomic
from dexnet.learn.architectures import ArchitectureConfig, parameter_count
from dexnet.learn.model import GQCNN, ModelConfig, ModelError
from dexnet.learn.network import GQCNNNetwork
from dexnet.learn.normalization import Normalization

__all__ = ["MODEL_FORMAT", "load_model", "read_model_config", "save_model"]

MODEL_FORMAT = "dexnet-gqcnn-1"
WEIGHTS = "weights.safetensors"


def save_model(model: GQCNN, path: str | Path, metadata: dict | None = None) -> Path:
    """Write config.json, normalization.json and weights.safetensors into ``path``.

    Parameters
    ----------
    model : GQCNN
    path : path
        Model directory (created).
    metadata : dict, optional
        Extra config.json entries (training config, dataset, curves summary, ...); merged
        over ``model.metadata``.

    Returns
    -------
    Path of the directory.
    """
    from safetensors.torch import save_file

    root = Path(path)
    root.mkdir(parents=True, exist_ok=True)
    tensors = {k: v.detach().contiguous().clone() for k, v in model.network.state_dict().items()}
    tmp = root / (WEIGHTS + ".tmp")
    save_file(tensors, str(tmp), metadata={"format": MODEL_FORMAT})
    os.replace(tmp, root / WEIGHTS)
    write_json_atomic(
        root / "normalization.json", model.config.normalization.model_dump(mode="json")
    )
    info = {
        **model.metadata,
        **(metadata or {}),
        "format": MODEL_FORMAT,
        "architecture": model.config.architecture.model_dump(mode="json"),
        "parameters": parameter_count(model.config.architecture),
        "dexnet_version": dexnet.__version__,
        "torch_version": torch.__version__,
    }
    info.setdefault("complete", True)
    write_json_atomic(root / "config.json", info)
    model.metadata = info
    return root


def read_model_config(path: str | Path) -> dict:
    """The parsed config.json of a model directory.

    Raises
    ------
    ModelError
        Not a model directory, or an unknown format.
    """
    root = Path(path)
    file = root / "config.json"
    if not file.is_file():
        raise ModelError(f"{root}: no config.json; not a dexnet model directory")
    try:
        info = json.loads(file.read_text())
    except (OSError, ValueError) as exc:
        raise ModelError(f"{file}: unreadable ({exc})") from exc
    if info.get("format") != MODEL_FORMAT:
        raise ModelError(f"{file}: format {info.get('format')!r}, expected {MODEL_FORMAT!r}")
    return info


def load_model(path: str | Path) -> GQCNN:
    """Load a model directory.

    Parameters
    ----------
    path : path
        Directory written by :func:`save_model` or training (e.g. ``models/gqcnn-4.0-pj-32``).

    Returns
    -------
    GQCNN on the CPU, in evaluation mode.

    Raises
    ------
    ModelError
        Missing files, an incomplete training run, or weights that do not fit the
        architecture.
    """
    root = Path(path)
    info = read_model_config(root)
    if not info.get("complete", True):
        raise ModelError(f"{root}: training has not finished (resume it, or load a checkpoint)")
    try:
        architecture = ArchitectureConfig.model_validate(info["architecture"])
        normalization = Normalization.model_validate_json((root / "normalization.json").read_text())
    except (OSError, KeyError, ValueError) as exc:
        raise ModelError(f"{root}: invalid architecture or normalization.json ({exc})") from exc
    network = GQCNNNetwork(architecture)
    state = _read_weights(root)
    try:
        network.load_state_dict(state, strict=True)
    except RuntimeError as exc:
        raise ModelError(f"{root}: weights do not fit {architecture.name}: {exc}") from exc
    config = ModelConfig(architecture=architecture, normalization=normalization)
    model = GQCNN(config, network, metadata=info)
    model.path = root
    return model


def _read_weights(root: Path) -> dict[str, torch.Tensor]:
    if (root / WEIGHTS).is_file():
        from safetensors.torch import load_file

        return load_file(str(root / WEIGHTS))
    if (root / "weights.pt").is_file():
        return torch.load(root / "weights.pt", map_location="cpu", weights_only=True)
    raise ModelError(f"{root}: no {WEIGHTS} (or weights.pt)")
