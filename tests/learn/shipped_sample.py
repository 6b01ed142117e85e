"""The held-out sample of ``data/shipped_model_sample.npz`` as a dataset, and its evaluation.

The sample is made by ``benchmarks/shipped_model_sample.py``: rows of datasets generated as
the shipped models' training sets were (``configs/shipped-*.yaml``) but of held-out objects
only. Thumbnails are stored as uint16 in ``depth_unit`` meters.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

SAMPLE = Path(__file__).resolve().parent / "data" / "shipped_model_sample.npz"
#: Sample prefix of each gripper.
PREFIX = {"parallel_jaw": "pj", "suction": "suction"}


def load_sample(gripper: str, path: Path = SAMPLE) -> dict[str, np.ndarray]:
    """Network inputs and labels of one gripper's rows.

    Returns
    -------
    dict
        ``depth_images`` (N, 32, 32, 1) float32 m, ``grasp_depths`` (N,) float32 m,
        ``labels`` (N,) uint8, ``metrics`` (N,) float32, ``object_ids`` (N,) int32, and for
        suction ``approach_angles`` (N,) float32 rad; ``object_keys`` (K,) str.
    """
    prefix = PREFIX[gripper] + "_"
    with np.load(path) as data:
        unit = float(data["depth_unit"])
        out = {k[len(prefix) :]: data[k] for k in data.files if k.startswith(prefix)}
    out["depth_images"] = (out["depth_images"].astype(np.float64) * unit).astype(np.float32)[
        ..., None
    ]
    return out


def write_sample_dataset(gripper: str, root: Path, path: Path = SAMPLE):
    """The sample as a :class:`~dexnet.data.TrainingDataset` in ``root`` (one shard)."""
    from dexnet.data import TrainingDataset
    from dexnet.data.dataset import ShardWriter
    from dexnet.data.schema import schema_for

    rows = load_sample(gripper, path)
    keys = [str(k) for k in rows.pop("object_keys")]
    schema = {name: spec for name, spec in schema_for(gripper).items() if name in rows}
    metadata = {"fingerprint": "shipped-model-sample", "objects": keys, "gripper": gripper}
    writer = ShardWriter(root, schema, len(rows["labels"]), metadata)
    writer.append(rows)
    writer.close()
    return TrainingDataset(root)


def evaluate_role(role: str, path: Path, work: Path):
    """:func:`dexnet.learn.evaluate` of the shipped model of ``role`` on its gripper's rows."""
    import dexnet.learn as learn
    from dexnet.shipped_models import ROLE_GRIPPERS, default_model_path

    gripper = ROLE_GRIPPERS[role]
    root = Path(work) / gripper
    dataset = write_sample_dataset(gripper, root, path) if not root.exists() else None
    if dataset is None:
        from dexnet.data import TrainingDataset

        dataset = TrainingDataset(root)
    return learn.evaluate(learn.load_model(default_model_path(role)), dataset, stored_labels=True)
