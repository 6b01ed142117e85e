"""Read the original gqcnn ``TensorDataset`` layout (public Dex-Net 2.0 / 4.0 datasets).

Layout: ``<dir>/tensors/<field>_NNNNN.npz`` (each holding one array under ``arr_0``), plus
optional ``config.json``. Field names differ between releases; this adapter maps them onto
the dexnet schema names so the same training code reads both:

=================  ==========================================================
dexnet             gqcnn fields (first one present wins)
=================  ==========================================================
depth_images       depth_ims_tf_table, tf_depth_ims
grasp_depths       hand_poses[:, 2], grasps[:, 2]
grasp_angles       hand_poses[:, 3], grasps[:, 3]
metrics            robust_ferrari_canny, grasp_metrics, robust_suction_wrench_resistance
object_ids         object_labels
pose_ids           pose_labels
image_ids          image_labels
labels             metrics > threshold (0.002 for Ferrari-Canny, 0.5 otherwise)
=================  ==========================================================
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from dexnet.errors import DatasetError

__all__ = ["GQCNNTensorDataset"]

_ALIASES = {
    "depth_images": ("depth_ims_tf_table", "tf_depth_ims"),
    "metrics": ("robust_ferrari_canny", "grasp_metrics", "robust_suction_wrench_resistance"),
    "object_ids": ("object_labels",),
    "pose_ids": ("pose_labels",),
    "image_ids": ("image_labels",),
}
_POSE_COLUMNS = {"grasp_depths": 2, "grasp_angles": 3}


class GQCNNTensorDataset:
    """A gqcnn TensorDataset folder with the :class:`~dexnet.data.TrainingDataset` read API.

    Parameters
    ----------
    root : str or Path
        Folder holding ``tensors/``.
    threshold : float, optional
        Label threshold on the metric (default: 0.002 for robust Ferrari-Canny, else 0.5).

    Raises
    ------
    DatasetError
        No ``tensors/`` folder, no depth images, or files whose row counts disagree.
    """

    def __init__(self, root: str | Path, threshold: float | None = None):
        self.root = Path(root)
        folder = self.root / "tensors"
        if not folder.is_dir():
            raise DatasetError(f"{self.root}: no tensors/ folder; not a gqcnn TensorDataset")
        files: dict[str, list[tuple[int, Path]]] = {}
        for path in folder.glob("*.npz"):
            match = re.fullmatch(r"(.+)_(\d+)", path.stem)
            if match:
                files.setdefault(match.group(1), []).append((int(match.group(2)), path))
        self._files = {name: [p for _, p in sorted(parts)] for name, parts in files.items()}
        self._sources = {}
        for ours, names in _ALIASES.items():
            found = next((n for n in names if n in self._files), None)
            if found:
                self._sources[ours] = found
        if "depth_images" not in self._sources:
            raise DatasetError(
                f"{folder}: no depth image tensors ({', '.join(_ALIASES['depth_images'])})"
            )
        pose_field = next((n for n in ("hand_poses", "grasps") if n in self._files), None)
        self._pose_field = pose_field
        metric = self._sources.get("metrics", "")
        self.threshold = (
            threshold if threshold is not None else (0.002 if "ferrari" in metric else 0.5)
        )
        self._counts = [
            self._load(self._sources["depth_images"], i).shape[0]
            for i in range(len(self._files[self._sources["depth_images"]]))
        ]
        for name in self._files:
            if len(self._files[name]) != len(self._counts):
                raise DatasetError(
                    f"{folder}: field {name!r} has {len(self._files[name])} files, "
                    f"depth images have {len(self._counts)}"
                )
        self._offsets = np.cumsum([0, *self._counts])
        self.metadata = {"format": "gqcnn", "threshold": self.threshold}

    def _load(self, name: str, index: int) -> np.ndarray:
        with np.load(self._files[name][index]) as data:
            return data[data.files[0]]

    def __len__(self) -> int:
        return int(self._offsets[-1])

    @property
    def fields(self) -> list[str]:
        """Dexnet field names available."""
        names = [*self._sources, "labels"] if "metrics" in self._sources else [*self._sources]
        if self._pose_field:
            names += list(_POSE_COLUMNS)
        return names

    def _full(self, name: str) -> np.ndarray:
        if name == "labels":
            return (self._full("metrics") > self.threshold).astype(np.uint8)
        if name in _POSE_COLUMNS and self._pose_field:
            parts = [
                self._load(self._pose_field, i)[:, _POSE_COLUMNS[name]]
                for i in range(len(self._counts))
            ]
            return np.concatenate(parts).astype(np.float32)
        if name not in self._sources:
            raise DatasetError(
                f"no field {name!r} in {self.root}; fields: {', '.join(self.fields)}"
            )
        parts = [self._load(self._sources[name], i) for i in range(len(self._counts))]
        out = np.concatenate(parts)
        if name == "depth_images" and out.ndim == 3:
            out = out[..., None]
        return out

    def read(self, name: str, indices=None) -> np.ndarray:
        """Rows of one field (dexnet name), all or at ``indices``.

        Parameters
        ----------
        name : str
            Dexnet field name (one of :attr:`fields`); mapped onto the gqcnn field as in the
            module table. ``labels`` is computed as ``metrics > threshold``.
        indices : (n,) int array, optional
            Global row indices (numpy fancy indexing, so negative ones count from the end);
            None reads every row.

        Returns
        -------
        (n, ...) ndarray
            The stored dtype and per-row shape (``depth_images``: (n, H, W, 1), meters;
            ``grasp_depths``: float32 meters along the optical axis; ``grasp_angles``:
            float32 radians; ``labels``: uint8).

        Raises
        ------
        DatasetError
            The field is not in this dataset.
        """
        values = self._full(name)
        return values if indices is None else values[np.asarray(indices)]
