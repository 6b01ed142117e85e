"""A ``torch.utils.data.Dataset`` over a memory-mapped dexnet training dataset.

Training here uses :class:`dexnet.learn.data.ShardBatches` (whole shuffled batches, no
per-row Python); this wrapper is for users who want a standard PyTorch ``DataLoader``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
from torch.utils.data import Dataset

from dexnet.data.dataset import TrainingDataset

__all__ = ["TorchTrainingDataset"]


class TorchTrainingDataset(Dataset):
    """Rows of a :class:`~dexnet.data.TrainingDataset` as dicts of tensors.

    Parameters
    ----------
    dataset : TrainingDataset or path
    fields : sequence of str, optional
        Fields to return (default: every field).
    indices : (n,) int, optional
        Rows of a split (e.g. from :meth:`TrainingDataset.split`); default all rows.
    """

    def __init__(self, dataset, fields: Sequence[str] | None = None, indices=None):
        self.dataset = dataset if isinstance(dataset, TrainingDataset) else TrainingDataset(dataset)
        self.fields = list(fields) if fields is not None else self.dataset.fields
        self.indices = np.arange(len(self.dataset)) if indices is None else np.asarray(indices)

    def __len__(self) -> int:
        return len(self.indices)

    def __getitem__(self, index: int) -> dict[str, torch.Tensor]:
        row = int(self.indices[index])
        return {
            name: torch.from_numpy(np.array(self.dataset.read(name, [row])[0]))
            for name in self.fields
        }
