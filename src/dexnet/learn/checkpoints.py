"""Training checkpoints: one file per finished epoch, enough to resume bit for bit.

A checkpoint holds the network and optimizer state (momentum buffers), the epoch and global
step, the curves so far, the normalization and the run fingerprint. Shuffling and
augmentation generators are derived from (seed, stream, epoch) (DESIGN.md section 3), so
they need no saved state; the torch RNG state is stored anyway for code that draws from it.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from pathlib import Path

import torch

from dexnet.learn.model import ModelError

__all__ = ["latest_checkpoint", "load_checkpoint", "run_fingerprint", "save_checkpoint"]

#: Config fields that do not change the trained weights (a resumed run may change them).
NON_RESULT_FIELDS = (
    "epochs",
    "eval_batch_size",
    "cache_bytes",
    "log_every",
    "keep_checkpoints",
    "remove_checkpoints",
)

_NAME = re.compile(r"epoch-(\d{4,})\.pt$")


def run_fingerprint(config, dataset_checksum: str) -> str:
    """Digest of what determines the weights: config (less NON_RESULT_FIELDS) and dataset.

    Parameters
    ----------
    config : TrainingConfig
        The run's settings; fields in :data:`NON_RESULT_FIELDS` are left out, so a resumed
        run may change them.
    dataset_checksum : str
        :meth:`~dexnet.data.TrainingDataset.checksum` of the training dataset.

    Returns
    -------
    str
        64 hex digits (SHA-256).
    """
    data = config.model_dump(mode="json", exclude=set(NON_RESULT_FIELDS))
    payload = json.dumps({"config": data, "dataset": dataset_checksum}, sort_keys=True)
    return hashlib.sha256(payload.encode()).hexdigest()


def _folder(out_dir: Path) -> Path:
    return Path(out_dir) / "checkpoints"


def latest_checkpoint(out_dir: str | Path) -> Path | None:
    """The checkpoint of the highest epoch in ``out_dir/checkpoints``, or None."""
    folder = _folder(Path(out_dir))
    if not folder.is_dir():
        return None
    found = sorted((int(m.group(1)), p) for p in folder.iterdir() if (m := _NAME.search(p.name)))
    return found[-1][1] if found else None


def save_checkpoint(out_dir: str | Path, state: dict, keep: int) -> Path:
    """Write ``checkpoints/epoch-NNNN.pt`` atomically and drop all but the ``keep`` newest.

    Parameters
    ----------
    out_dir : path
        The run's output directory; ``checkpoints/`` is created in it.
    state : dict
        What :func:`torch.save` writes; ``state["epoch"]`` (int, epochs finished) names the
        file.
    keep : int
        Number of newest checkpoints to keep, >= 1 (with 0 every checkpoint is kept).

    Returns
    -------
    Path
        The written checkpoint.
    """
    folder = _folder(Path(out_dir))
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"epoch-{state['epoch']:04d}.pt"
    tmp = path.with_name(path.name + ".tmp")
    torch.save(state, tmp)
    os.replace(tmp, path)
    found = sorted((int(m.group(1)), p) for p in folder.iterdir() if (m := _NAME.search(p.name)))
    for _, old in found[:-keep]:
        old.unlink(missing_ok=True)
    return path


def load_checkpoint(path: str | Path, fingerprint: str) -> dict:
    """Load a checkpoint and check that it belongs to the same run.

    Parameters
    ----------
    path : path
        A file written by :func:`save_checkpoint`; loaded on the CPU with
        ``weights_only=True``.
    fingerprint : str
        :func:`run_fingerprint` of the run that wants to resume.

    Returns
    -------
    dict
        The saved state.

    Raises
    ------
    ModelError
        Unreadable file, or a run with other settings or another dataset.
    """
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except (OSError, RuntimeError, ValueError) as exc:
        raise ModelError(f"{path}: unreadable checkpoint ({exc})") from exc
    if state.get("fingerprint") != fingerprint:
        raise ModelError(
            f"{path}: a checkpoint of a run with other settings or another dataset; choose "
            "another output directory, or start over without resuming"
        )
    return state
