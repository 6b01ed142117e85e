"""The shape index of a prior database: views rendered, the MV-CNN trained, objects embedded.

Files next to the database (``ROOT``)::

    ROOT/views.npy          (N, 50, 48, 48) uint8 renders of the database objects (memmap)
    ROOT/views_done.npy     (N,) bool: which rows are rendered (an interrupted run resumes)
    ROOT/views_keys.json    the N keys, in the database's draw order
    ROOT/views_failed.json  keys that did not load (blank renders), with the reason
    ROOT/mvcnn.pt           the trained multi-view CNN (state dict and its settings)
    ROOT/shape_index.npz    ψ of every object (PCA of the pooled embedding), the PCA basis

Family labels for the classification loss are the procedural objects' families; other
objects (random_urdfs) train the contrastive loss only.
"""

from __future__ import annotations

import json
from functools import partial
from pathlib import Path

import numpy as np

from dexnet.mab.views import NUM_VIEWS, VIEW_SIZE, render_views

__all__ = ["FAMILIES", "family_label", "load_model", "render_all", "train_and_index", "views_of"]

#: Class labels of the classification loss: the built-in / procedural families.
FAMILIES = ("blob", "box", "cylinder", "extrusion", "prism", "revolve", "thin", "union")
#: Objects rendered per task.
_CHUNK = 50


def family_label(key: str) -> int:
    """Index of the key's family in :data:`FAMILIES`, -1 for objects without one."""
    source, _, name = key.partition("/")
    if source in ("builtin", "procedural"):
        family = name.split("-")[0]
        if family in FAMILIES:
            return FAMILIES.index(family)
    return -1


def views_of(key: str, objects_config=None) -> np.ndarray:
    """Renders of one object (normalized as the databases do).

    Parameters
    ----------
    key : str
        Object key.
    objects_config : ObjectConfig, optional
        Normalization of the object; None uses the prior databases' default
        (``PriorDatabaseConfig().objects``).

    Returns
    -------
    (50, 48, 48) uint8
        :func:`~dexnet.mab.views.render_views` nearness images × 255, rounded (0: background).

    Raises
    ------
    DexnetError
        If the object does not load (unknown key, broken mesh).
    """
    import dexnet.objects
    from dexnet.mab.database import PriorDatabaseConfig

    config = objects_config or PriorDatabaseConfig().objects
    views = render_views(dexnet.objects.load(key, config))
    return np.round(views * 255.0).astype(np.uint8)


def _render_chunk(keys: tuple[str, ...], objects_json: str) -> tuple[np.ndarray, dict]:
    """Renders of ``keys``; an object that does not load is blank and named with its reason."""
    from dexnet.config import ObjectConfig
    from dexnet.errors import DexnetError

    config = ObjectConfig.model_validate_json(objects_json)
    views, failed = [], {}
    for key in keys:
        try:
            views.append(views_of(key, config))
        except DexnetError as exc:  # e.g. random_urdfs/168, an empty mesh
            failed[key] = f"{type(exc).__name__}: {exc}"
            views.append(np.zeros((NUM_VIEWS, VIEW_SIZE, VIEW_SIZE), dtype=np.uint8))
    return np.stack(views), failed


def render_all(
    root: str | Path,
    keys: list[str],
    objects_config,
    executor: str = "local",
    workers: int | None = None,
    progress=None,
) -> np.ndarray:
    """Render every key into ``root/views.npy`` (resuming), and return it as a memmap.

    Parameters
    ----------
    root : str or Path
        Output directory (see the module docstring).
    keys : list of str
        Objects to render, in row order.
    objects_config : ObjectConfig
        Normalization of every object.
    executor : str
        :func:`dexnet.data.executors.get_executor` name: ``"inline"``, ``"local"`` or
        ``"ray"``.
    workers : int, optional
        Worker count for the executor; None: the CPU count.
    progress : callable, optional
        ``progress(done, total)`` after each chunk of objects.

    Returns
    -------
    (N, 50, 48, 48) uint8 numpy.memmap
        Renders of ``keys``; rows of objects that did not load are zeros (listed in
        ``views_failed.json``).

    Raises
    ------
    DexnetError
        ``root`` holds renders of other keys, or a rendering task failed.
    """
    from dexnet.data.executors import TaskFailure, get_executor
    from dexnet.errors import DexnetError

    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    keys_path, views_path, done_path = (
        root / "views_keys.json",
        root / "views.npy",
        root / "views_done.npy",
    )
    shape = (len(keys), NUM_VIEWS, VIEW_SIZE, VIEW_SIZE)
    if keys_path.is_file():
        if json.loads(keys_path.read_text()) != list(keys):
            raise DexnetError(f"{root} holds renders of other objects; use a new directory")
        views = np.lib.format.open_memmap(views_path, mode="r+")
        done = np.load(done_path)
    else:
        views = np.lib.format.open_memmap(views_path, mode="w+", dtype=np.uint8, shape=shape)
        done = np.zeros(len(keys), dtype=bool)
        np.save(done_path, done)
        keys_path.write_text(json.dumps(list(keys)))
    todo = np.flatnonzero(~done)
    chunks = [tuple(int(i) for i in todo[s : s + _CHUNK]) for s in range(0, len(todo), _CHUNK)]
    pool = get_executor(executor, workers)
    task = partial(_render_chunk, objects_json=objects_config.model_dump_json())
    by_keys = {tuple(keys[i] for i in chunk): chunk for chunk in chunks}
    failed_path = root / "views_failed.json"
    failed = json.loads(failed_path.read_text()) if failed_path.is_file() else {}
    try:
        for names, result in pool.map(task, list(by_keys)):
            if isinstance(result, TaskFailure):
                raise DexnetError(f"rendering {names[0]}...: {result.error}")
            images, bad = result
            if bad:
                failed.update(bad)
                failed_path.write_text(json.dumps(dict(sorted(failed.items())), indent=1))
            rows = list(by_keys[names])
            views[rows] = images
            views.flush()
            done[rows] = True
            np.save(done_path, done)
            if progress is not None:
                progress(int(done.sum()), len(keys))
    finally:
        pool.close()
    return views


def train_and_index(
    root: str | Path, keys: list[str], views, train_objects: int = 3000, config=None, progress=None
):
    """Train the MV-CNN on the first ``train_objects`` rows, embed every row, fit the index.

    Parameters
    ----------
    root : str or Path
        Where ``mvcnn.pt`` and ``shape_index.npz`` are written.
    keys : list of str
        The rows of ``views``.
    views : (N, 50, H, W) uint8
    train_objects : int
    config : SimilarityTrainConfig, optional
    progress : callable, optional
        ``progress(step, total, loss)`` during training.

    Returns
    -------
    (ShapeIndex, MultiViewCNN)
    """
    import torch

    from dexnet.mab.similarity import ShapeIndex, SimilarityTrainConfig, embed_views, train_mvcnn

    config = config or SimilarityTrainConfig()
    root = Path(root)
    rows = np.arange(min(train_objects, len(keys)))
    labels = np.array([family_label(keys[i]) for i in rows])
    model = train_mvcnn(np.asarray(views[rows]), labels, len(FAMILIES), config, progress)
    torch.save(
        {"state": model.state_dict(), "config": config.model_dump(), "num_classes": len(FAMILIES)},
        root / "mvcnn.pt",
    )
    embeddings = np.concatenate(
        [embed_views(model, np.asarray(views[s : s + 256])) for s in range(0, len(keys), 256)]
    )
    index = ShapeIndex.fit(keys, embeddings)
    index.save(root / "shape_index.npz")
    return index, model


def load_model(root: str | Path):
    """The MV-CNN saved by :func:`train_and_index`."""
    import torch

    from dexnet.mab.similarity import MultiViewCNN

    saved = torch.load(Path(root) / "mvcnn.pt", weights_only=True)
    model = MultiViewCNN(saved["num_classes"], saved["config"]["feature_dim"])
    model.load_state_dict(saved["state"])
    model.eval()
    return model
