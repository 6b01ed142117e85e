"""Picture of a training dataset: metric histogram by label, balance per object, thumbnails.

The markdown card is :func:`dexnet.data.card.dataset_card`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dexnet.data.dataset import TrainingDataset
from dexnet.errors import DatasetError

__all__ = ["save_card_figure"]


def save_card_figure(
    dataset: TrainingDataset, path: str | Path, samples: int = 32, seed: int = 0
) -> Path:
    """PNG: metric histogram by label, label balance per object, a grid of thumbnails.

    Parameters
    ----------
    dataset : TrainingDataset
        Needs the fields ``labels``, ``metrics``, ``object_ids`` and ``depth_images``.
    path : str or Path
        PNG to write.
    samples : int
        Rows drawn at random (without replacement); the first 16 of them, in row order,
        are shown as thumbnails (depth in meters, viridis).
    seed : int
        Seed of the row choice (``numpy.random.default_rng``).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    DatasetError
        If the dataset has no rows (there is nothing to draw).
    """
    if len(dataset) == 0:
        failures = dataset.metadata.get("failures") or {}
        if failures:
            key, error = next(iter(failures.items()))
            cause = f"{len(failures)} object(s) failed (first: {key}: {error})"
        else:
            cause = "no grasp of any object was visible in its images"
        raise DatasetError(f"{dataset.root}: the dataset has no rows ({cause}); nothing to draw")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = dataset.read("labels")
    metrics = dataset.read("metrics")
    objects = dataset.read("object_ids")
    rng = np.random.default_rng(seed)
    pick = np.sort(rng.choice(len(labels), size=min(samples, len(labels)), replace=False))
    images = dataset.read("depth_images", pick)[..., 0]
    fig = plt.figure(figsize=(12, 8))
    grid = fig.add_gridspec(3, 8)
    ax = fig.add_subplot(grid[0, :4])
    bins = np.linspace(metrics.min(), metrics.max() + 1e-12, 40)
    for value, color in ((0, "tab:red"), (1, "tab:green")):
        ax.hist(metrics[labels == value], bins=bins, alpha=0.7, color=color, label=f"label {value}")
    ax.set(xlabel="robust metric", ylabel="rows", yscale="log")
    ax.legend()
    ax = fig.add_subplot(grid[0, 4:])
    unique = np.unique(objects)
    ax.bar(range(len(unique)), [labels[objects == o].mean() for o in unique], color="tab:blue")
    ax.set(xlabel="object id", ylabel="positive fraction")
    for k, index in enumerate(pick[:16]):
        a = fig.add_subplot(grid[1 + k // 8, k % 8])
        a.imshow(images[k], cmap="viridis")
        a.set_title(
            f"{'+' if labels[index] else '-'} {metrics[index]:.3g}",
            fontsize=8,
            color="tab:green" if labels[index] else "tab:red",
        )
        a.axis("off")
    fig.suptitle(f"{len(labels)} rows, {labels.mean():.1%} positive")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path
