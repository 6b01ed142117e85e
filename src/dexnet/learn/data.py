"""Batches from a memory-mapped :class:`~dexnet.data.TrainingDataset`, and dataset checks.

Reading: the rows of a split are grouped by shard. Each epoch visits the shards in a random
order, gathers consecutive shards into a chunk of about ``buffer_rows`` rows (one sorted
fancy-index read per shard and field, no per-row Python), shuffles the chunk in memory and
cuts it into batches; rows left over at the end of a chunk open the next one, so every batch
but the epoch's last is full. A split that fits in ``cache_bytes`` is read once and kept in
memory; the batch order is the same either way. Order is a pure function of the generator
handed to :meth:`ShardBatches.epoch`.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
from numpy.typing import NDArray

from dexnet.errors import DatasetError
from dexnet.learn.architectures import ArchitectureConfig

__all__ = ["ShardBatches", "check_dataset", "dataset_gripper", "labels_of"]


def dataset_gripper(dataset) -> str:
    """'suction' if the dataset has approach angles, else 'parallel_jaw'."""
    return "suction" if "approach_angles" in dataset.schema else "parallel_jaw"


def check_dataset(dataset, architecture: ArchitectureConfig, label_threshold=None) -> None:
    """Check that a dataset's fields fit an architecture, before any training.

    Parameters
    ----------
    dataset : TrainingDataset
        Only its schema and root are read.
    architecture : ArchitectureConfig
        The network to train or evaluate: gripper, input size, pose inputs.
    label_threshold : float, optional
        If given, labels will be ``metrics > label_threshold``, so the dataset needs a
        ``metrics`` field instead of ``labels``.

    Raises
    ------
    DatasetError
        A missing field, thumbnails of another size, or a dataset of the other gripper.
    """
    where = f"{dataset.root}"
    gripper = dataset_gripper(dataset)
    if gripper != architecture.gripper:
        raise DatasetError(
            f"{where}: a {gripper} dataset cannot train {architecture.name} "
            f"({architecture.gripper}); choose a {gripper} architecture"
        )
    label_field = "metrics" if label_threshold is not None else "labels"
    needed = ("depth_images", *architecture.pose_inputs, label_field)
    missing = [name for name in needed if name not in dataset.schema]
    if missing:
        raise DatasetError(
            f"{where}: lacks fields {missing} needed by {architecture.name} "
            f"(fields: {', '.join(dataset.schema)})"
        )
    shape = tuple(dataset.schema["depth_images"].shape)
    size = architecture.input_size
    if shape not in ((size, size, 1), (size, size)):
        raise DatasetError(
            f"{where}: depth_images rows are {shape}, {architecture.name} takes "
            f"({size}, {size}, 1); choose an architecture for {shape[0]}×{shape[1]} thumbnails "
            f"or regenerate the dataset with {size}-pixel thumbnails"
        )
    for name in architecture.pose_inputs:
        if tuple(dataset.schema[name].shape) != ():
            raise DatasetError(
                f"{where}: field {name!r} must hold one value per row, "
                f"got rows of shape {dataset.schema[name].shape}"
            )


def labels_of(dataset, indices: NDArray, label_threshold: float | None) -> NDArray[np.int64]:
    """(n,) int64 labels of ``indices``: the stored labels or ``metrics > threshold``.

    Parameters
    ----------
    dataset : TrainingDataset
    indices : (n,) int
        Rows to label, in the order wanted.
    label_threshold : float or None
        None reads the ``labels`` field; a number relabels as ``metrics > label_threshold``
        (strictly greater; the metric's own units). On a heap dataset (metadata ``heap``)
        only rows the heap judge's other checks passed can be positive: the jaws' rows that
        are ``collision_free`` with a finite metric (a single contacted target), so the
        judge's own threshold reproduces the stored labels exactly.

    Returns
    -------
    (n,) int64
        0 or 1 per row of ``indices``.

    Raises
    ------
    DatasetError
        If a stored label is neither 0 nor 1, or a heap dataset of the cup is relabelled: its
        rows do not store whether the lip sealed, so a threshold cannot tell a weak seal
        from none.
    """
    if label_threshold is None:
        labels = dataset.read("labels", indices).astype(np.int64)
    elif (dataset.metadata or {}).get("heap"):
        if "collision_free" not in dataset.schema:
            raise DatasetError(
                f"{dataset.root}: a heap dataset of the cup cannot be relabelled by a "
                "threshold (its rows do not store whether the lip sealed); train on its labels"
            )
        metrics = dataset.read("metrics", indices)
        eligible = dataset.read("collision_free", indices).astype(bool) & np.isfinite(metrics)
        labels = (eligible & (metrics > label_threshold)).astype(np.int64)
    else:
        labels = (dataset.read("metrics", indices) > label_threshold).astype(np.int64)
    bad = (labels != 0) & (labels != 1)
    if bad.any():
        raise DatasetError(
            f"{dataset.root}: labels must be 0 or 1, found {np.unique(labels[bad])[:5].tolist()}"
        )
    return labels


class ShardBatches:
    """Shuffled (or sequential) batches of a split, read shard-chunk by shard-chunk.

    Parameters
    ----------
    dataset : TrainingDataset
    indices : (n,) int
        Rows of the split (any order; sorted internally).
    fields : tuple of str
        Fields to read; a batch is a dict ``field -> (b, *row_shape)`` array plus
        ``"labels"`` (int64) from ``labels``.
    labels : (n,) int64
        Label of each row of ``indices`` (same order).
    batch_size : int
    buffer_bytes : int
        Approximate bytes shuffled together.
    cache_bytes : int
        Keep the split in memory when it is at most this large.
    """

    def __init__(self, dataset, indices, fields, labels, batch_size, buffer_bytes, cache_bytes):
        order = np.argsort(indices, kind="stable")
        self.indices = np.asarray(indices, dtype=np.int64)[order]
        self.labels = np.asarray(labels, dtype=np.int64)[order]
        self.dataset, self.fields, self.batch_size = dataset, tuple(fields), int(batch_size)
        row_bytes = sum(
            np.dtype(dataset.schema[f].dtype).itemsize * int(np.prod(dataset.schema[f].shape))
            for f in self.fields
        )
        self.buffer_rows = max(self.batch_size, buffer_bytes // max(row_bytes, 1))
        offsets = np.cumsum([0] + [shard["rows"] for shard in dataset.shards])
        shard = np.searchsorted(offsets, self.indices, side="right") - 1
        bounds = np.flatnonzero(np.diff(shard)) + 1
        starts = np.concatenate([[0], bounds]) if len(shard) else np.zeros(0, np.int64)
        ends = np.concatenate([bounds, [len(shard)]]) if len(shard) else np.zeros(0, np.int64)
        self._ranges = list(zip(starts.tolist(), ends.tolist(), strict=True))
        self._cache = None
        if row_bytes * len(self.indices) <= cache_bytes:
            self._cache = {f: dataset.read(f, self.indices) for f in self.fields}

    def __len__(self) -> int:
        return len(self.indices)

    def _read(self, positions: NDArray) -> dict[str, NDArray]:
        """Rows at sorted ``positions`` of the split (one read per field)."""
        if self._cache is not None:
            return {f: self._cache[f][positions] for f in self.fields}
        rows = self.indices[positions]
        return {f: self.dataset.read(f, rows) for f in self.fields}

    def _batch(self, data: dict, labels: NDArray, take: NDArray) -> dict[str, NDArray]:
        batch = {f: values[take] for f, values in data.items()}
        batch["labels"] = labels[take]
        return batch

    def epoch(self, rng: np.random.Generator, balance: bool = False) -> Iterator[dict]:
        """Shuffled batches; ``balance`` oversamples the minority class per chunk.

        Parameters
        ----------
        rng : numpy.random.Generator
            Decides the shard order and the shuffle of each chunk (the whole batch order).
        balance : bool
            Repeat randomly chosen rows of the minority label in each chunk until both
            labels are equally frequent (no effect on a chunk holding one label only).

        Yields
        ------
        dict of str to array
            ``field -> (b, *row_shape)`` rows of each field plus ``"labels"`` (b,) int64;
            ``b = batch_size`` except for the epoch's last batch, which holds the rest.
        """
        carry_data: dict | None = None
        carry_labels = np.zeros(0, np.int64)
        order = rng.permutation(len(self._ranges))
        group: list[tuple[int, int]] = []
        rows = 0
        for k, shard in enumerate(order):
            group.append(self._ranges[shard])
            rows += group[-1][1] - group[-1][0]
            if rows < self.buffer_rows and k < len(order) - 1:
                continue
            positions = np.concatenate([np.arange(a, b) for a, b in group])
            group, rows = [], 0
            data, labels = self._read(positions), self.labels[positions]
            if carry_data is not None:
                data = {f: np.concatenate([carry_data[f], data[f]]) for f in self.fields}
                labels = np.concatenate([carry_labels, labels])
            perm = _balanced(rng, labels) if balance else rng.permutation(len(labels))
            full = len(perm) - len(perm) % self.batch_size
            for start in range(0, full, self.batch_size):
                yield self._batch(data, labels, perm[start : start + self.batch_size])
            rest = perm[full:]
            carry_data = {f: values[rest] for f, values in data.items()}
            carry_labels = labels[rest]
        if carry_data is not None and len(carry_labels):
            yield {**carry_data, "labels": carry_labels}

    def sequential(self, batch_size: int | None = None) -> Iterator[dict]:
        """Batches in dataset order (for validation and evaluation)."""
        size = batch_size or self.batch_size
        for start in range(0, len(self.indices), size):
            positions = np.arange(start, min(start + size, len(self.indices)))
            batch = self._read(positions)
            batch["labels"] = self.labels[positions]
            yield batch


def _balanced(rng: np.random.Generator, labels: NDArray) -> NDArray[np.int64]:
    """A permutation with the minority class repeated (sampled) up to the majority's count."""
    positive, negative = np.flatnonzero(labels == 1), np.flatnonzero(labels == 0)
    if len(positive) == 0 or len(negative) == 0:
        return rng.permutation(len(labels))
    small, large = sorted((positive, negative), key=len)
    extra = rng.choice(small, size=len(large) - len(small), replace=True)
    return rng.permutation(np.concatenate([large, small, extra]))
