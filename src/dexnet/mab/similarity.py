"""Object similarity by a multi-view CNN embedding (thesis 3.3.2), trained on our own renders.

The thesis passes C = 50 renders through AlexNet (ImageNet weights, fine-tuned on SHREC
classes), max-pools fc7 over the views and reduces it to 100 dimensions by PCA; the distance
between two objects is the Euclidean distance of those vectors, searched with a KD-tree.
No ImageNet weights can be downloaded here, so :class:`MultiViewCNN` is a small CNN trained
from scratch on :func:`~dexnet.mab.views.render_views` images of prior-database objects with
two signals: a view-contrastive loss (the max-pooled embeddings of two disjoint random view
subsets of one object must match each other and no other object in the batch, NT-Xent) that
needs no labels, and the family of the procedural objects (8 classes) as a classification
loss where it is known. The embedding is the max over the views of the penultimate layer
(the thesis's fc7), reduced by PCA (:class:`ShapeIndex`).

Shapes: views (N, V, H, W) float32 in [0, 1] (uint8 / 255 accepted); embeddings (N, D).
This module imports torch; ``import dexnet.mab`` does not.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from pydantic import Field
from torch import nn

from dexnet.config import DexnetModel
from dexnet.errors import ConfigError

__all__ = [
    "MultiViewCNN",
    "ShapeIndex",
    "SimilarityTrainConfig",
    "embed_views",
    "retrieval_metrics",
    "train_mvcnn",
]


class SimilarityTrainConfig(DexnetModel):
    """Training of the multi-view CNN."""

    steps: int = Field(1500, ge=1, description="Optimizer steps.")
    batch_objects: int = Field(32, ge=2, description="Objects per batch (contrastive negatives).")
    views_per_subset: int = Field(8, ge=1, description="Views in each of the two subsets.")
    learning_rate: float = Field(1e-3, gt=0)
    weight_decay: float = Field(1e-4, ge=0)
    temperature: float = Field(0.1, gt=0, description="NT-Xent temperature.")
    class_weight: float = Field(1.0, ge=0, description="Weight of the family loss.")
    feature_dim: int = Field(256, ge=8, description="Penultimate ('fc7') width.")
    seed: int = Field(0)


class MultiViewCNN(nn.Module):
    """Per-view CNN, max-pooled over views; heads for families and the contrastive loss.

    Parameters
    ----------
    num_classes : int
        Families of the labelled training objects.
    feature_dim : int
        Width of the pooled embedding.
    """

    def __init__(self, num_classes: int, feature_dim: int = 256):
        super().__init__()

        def block(cin, cout, k, stride):
            return [
                nn.Conv2d(cin, cout, k, stride, k // 2, bias=False),
                nn.BatchNorm2d(cout),
                nn.ReLU(inplace=True),
            ]

        self.encoder = nn.Sequential(
            *block(1, 32, 5, 2),
            *block(32, 64, 3, 2),
            *block(64, 128, 3, 2),
            *block(128, 128, 3, 2),
            nn.AdaptiveAvgPool2d(1),
            nn.Flatten(),
            nn.Linear(128, feature_dim),
            nn.ReLU(inplace=True),
        )
        self.classifier = nn.Linear(feature_dim, num_classes)
        self.projection = nn.Sequential(
            nn.Linear(feature_dim, feature_dim), nn.ReLU(inplace=True), nn.Linear(feature_dim, 128)
        )

    def pooled(self, views: torch.Tensor) -> torch.Tensor:
        """(B, V, H, W) views → (B, feature_dim) max over the views of the per-view features."""
        B, V, H, W = views.shape
        features = self.encoder(views.reshape(B * V, 1, H, W))
        return features.reshape(B, V, -1).amax(dim=1)


def _as_float(views) -> torch.Tensor:
    array = np.asarray(views)
    if array.dtype == np.uint8:
        return torch.from_numpy(array).float().div_(255.0)
    return torch.from_numpy(np.ascontiguousarray(array, dtype=np.float32))


def _nt_xent(a: torch.Tensor, b: torch.Tensor, temperature: float) -> torch.Tensor:
    """Symmetric InfoNCE of matching rows of ``a`` and ``b`` (B, d) against the batch."""
    a, b = nn.functional.normalize(a, dim=1), nn.functional.normalize(b, dim=1)
    logits = a @ b.T / temperature
    target = torch.arange(len(a))
    return 0.5 * (
        nn.functional.cross_entropy(logits, target) + nn.functional.cross_entropy(logits.T, target)
    )


def train_mvcnn(
    views, labels, num_classes: int, config: SimilarityTrainConfig | None = None, progress=None
) -> MultiViewCNN:
    """Train the multi-view CNN (module docstring).

    Parameters
    ----------
    views : (N, V, H, W) uint8 or float32
        Renders of the training objects.
    labels : (N,) int
        Family index, or -1 where unknown (contrastive loss only).
    num_classes : int
    config : SimilarityTrainConfig, optional
    progress : callable, optional
        ``progress(step, total, loss)``.

    Returns
    -------
    MultiViewCNN
        The trained model, in eval mode.

    Raises
    ------
    ConfigError
        If the objects have fewer than ``2 * config.views_per_subset`` views.
    """
    config = config or SimilarityTrainConfig()
    torch.manual_seed(config.seed)
    rng = np.random.default_rng(config.seed)
    labels = torch.as_tensor(np.asarray(labels), dtype=torch.long)
    N, V = views.shape[:2]
    if 2 * config.views_per_subset > V:
        raise ConfigError(
            f"two subsets of {config.views_per_subset} views need {V} ≥ "
            f"{2 * config.views_per_subset} views per object"
        )
    model = MultiViewCNN(num_classes, config.feature_dim)
    optimizer = torch.optim.AdamW(
        model.parameters(), config.learning_rate, weight_decay=config.weight_decay
    )
    schedule = torch.optim.lr_scheduler.OneCycleLR(optimizer, config.learning_rate, config.steps)
    model.train()
    batch = min(config.batch_objects, N)
    for step in range(config.steps):
        objects = rng.choice(N, batch, replace=False)
        order = np.argsort(rng.random((batch, V)), axis=1)
        k = config.views_per_subset
        first = np.take_along_axis(views[objects], order[:, :k, None, None], axis=1)
        second = np.take_along_axis(views[objects], order[:, k : 2 * k, None, None], axis=1)
        pooled = model.pooled(torch.cat([_as_float(first), _as_float(second)]))
        a, b = pooled[:batch], pooled[batch:]
        loss = _nt_xent(model.projection(a), model.projection(b), config.temperature)
        known = labels[objects] >= 0
        if config.class_weight > 0 and bool(known.any()):
            logits = model.classifier(pooled)
            target = labels[objects].repeat(2)
            mask = target >= 0
            loss = loss + config.class_weight * nn.functional.cross_entropy(
                logits[mask], target[mask]
            )
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        schedule.step()
        if progress is not None:
            progress(step + 1, config.steps, float(loss.detach()))
    model.eval()
    return model


@torch.no_grad()
def embed_views(model: MultiViewCNN, views, batch: int = 16) -> np.ndarray:
    """Max-pooled embeddings of every object's views.

    Parameters
    ----------
    model : MultiViewCNN
        Trained model (switched to eval mode here).
    views : (N, V, H, W) uint8 or float32
        Renders of N objects: uint8 nearness × 255 (divided by 255 here) or float32 in [0, 1].
    batch : int
        Objects per forward pass.

    Returns
    -------
    (N, feature_dim) float32
        Per object, the max over its views of the penultimate-layer features.
    """
    model.eval()
    out = [
        model.pooled(_as_float(views[i : i + batch])).numpy() for i in range(0, len(views), batch)
    ]
    return np.concatenate(out) if out else np.zeros((0, model.classifier.in_features), np.float32)


@dataclass(frozen=True)
class ShapeIndex:
    """PCA-reduced embeddings ψ of prior objects with a KD-tree (thesis 3.3.2).

    Attributes
    ----------
    keys : list of str
    vectors : (N, d) float64
        ψ of each key.
    mean : (D,) float64
    components : (d, D) float64
        PCA basis (rows).
    """

    keys: list
    vectors: np.ndarray
    mean: np.ndarray
    components: np.ndarray

    @classmethod
    def fit(cls, keys, embeddings: np.ndarray, dims: int = 100) -> ShapeIndex:
        """PCA of ``embeddings`` to ``dims`` (thesis: 100) and the index of ``keys``.

        Parameters
        ----------
        keys : sequence of str
            N object keys, one per row of ``embeddings``.
        embeddings : (N, D) float
            Pooled MV-CNN embeddings.
        dims : int
            d, the PCA dimensions kept (fewer if N or D is smaller).

        Returns
        -------
        ShapeIndex
            ``vectors`` (N, d) float64: the centred embeddings projected on the basis.
        """
        X = np.asarray(embeddings, dtype=np.float64)
        mean = X.mean(axis=0)
        _, _, vt = np.linalg.svd(X - mean, full_matrices=False)
        components = vt[: min(dims, len(vt))]
        return cls(list(keys), (X - mean) @ components.T, mean, components)

    def project(self, embeddings: np.ndarray) -> np.ndarray:
        """(n, d) ψ of new embeddings (n, D)."""
        return (np.asarray(embeddings, dtype=np.float64) - self.mean) @ self.components.T

    def row_of(self) -> dict[str, int]:
        """Key → its row of ``vectors`` (built once)."""
        rows = self.__dict__.get("_rows")
        if rows is None:
            rows = {key: i for i, key in enumerate(self.keys)}
            object.__setattr__(self, "_rows", rows)
        return rows

    def nearest(self, psi: np.ndarray, count: int, exclude=()) -> list[tuple[str, float]]:
        """The ``count`` nearest prior objects to ψ, nearest first (KD-tree, Euclidean).

        Parameters
        ----------
        psi : (d,) float
            Query embedding in this index's PCA space.
        count : int
            Neighbors wanted (fewer when the index holds fewer).
        exclude : iterable of str
            Keys never returned (e.g. the query object itself).

        Returns
        -------
        list of (str, float)
            ``(key, distance)`` pairs, distance in ψ space (dimensionless).
        """
        from scipy.spatial import cKDTree

        tree = self.__dict__.get("_tree")
        if tree is None:
            tree = cKDTree(self.vectors)
            object.__setattr__(self, "_tree", tree)
        skip = set(exclude)
        k = min(len(self.keys), count + len(skip))
        distances, index = tree.query(np.asarray(psi, dtype=np.float64), k=k)
        pairs = [
            (self.keys[int(i)], float(d))
            for d, i in zip(np.atleast_1d(distances), np.atleast_1d(index), strict=True)
        ]
        return [p for p in pairs if p[0] not in skip][:count]

    def save(self, path) -> None:
        """Write to an ``.npz`` file."""
        np.savez(
            path,
            keys=np.array(self.keys),
            vectors=self.vectors,
            mean=self.mean,
            components=self.components,
        )

    @classmethod
    def load(cls, path) -> ShapeIndex:
        """Read a :meth:`save` file."""
        with np.load(path) as data:
            return cls(
                [str(k) for k in data["keys"]], data["vectors"], data["mean"], data["components"]
            )


def retrieval_metrics(vectors: np.ndarray, labels) -> dict[str, float]:
    """SHREC-style retrieval scores of every object against all others (thesis Fig. 3.4).

    For each query (leave-one-out over the set), rank the others by Euclidean distance and with
    C the size of the query's class (others of it: C − 1): **nearest neighbor** (the first is
    of the class), **first tier** (recall in the first C − 1), **second tier** (recall in the
    first 2(C − 1)), **E-measure** (F-measure of the first 32) and normalized **DCG** (gain 1 for
    a same-class result, discounted by log₂ rank, ranks from 1, over the ideal ordering).
    Averaged over queries whose class has another member.

    Parameters
    ----------
    vectors : (N, d) float
    labels : (N,) hashable
    """
    X = np.asarray(vectors, dtype=np.float64)
    labels = np.asarray(labels)
    distances = np.linalg.norm(X[:, None] - X[None], axis=2)
    np.fill_diagonal(distances, np.inf)
    scores = {
        "nearest_neighbor": [],
        "first_tier": [],
        "second_tier": [],
        "e_measure": [],
        "dcg": [],
    }
    for q in range(len(X)):
        relevant = labels == labels[q]
        relevant[q] = False
        count = int(relevant.sum())
        if count == 0:
            continue
        ranked = relevant[np.argsort(distances[q], kind="stable")][: len(X) - 1]
        scores["nearest_neighbor"].append(float(ranked[0]))
        scores["first_tier"].append(ranked[:count].sum() / count)
        scores["second_tier"].append(ranked[: 2 * count].sum() / count)
        found = ranked[:32].sum()
        precision, recall = found / 32, found / count
        scores["e_measure"].append(
            0.0 if found == 0 else 2 * precision * recall / (precision + recall)
        )
        ranks = np.arange(1, len(ranked) + 1)
        discount = 1.0 / np.log2(np.maximum(ranks, 2))  # DCG_1 = G_1, then G_i / log2 i
        scores["dcg"].append(float((ranked * discount).sum() / discount[:count].sum()))
    return {name: float(np.mean(values)) for name, values in scores.items()}
