"""Data on disk: training datasets (sharded, memory-mapped), schemas, generation stages."""

from __future__ import annotations

from dexnet.data.dataset import FieldSpec, ShardWriter, TrainingDataset
from dexnet.data.schema import PARALLEL_JAW_FIELDS, SUCTION_FIELDS, schema_for

__all__ = [
    "PARALLEL_JAW_FIELDS",
    "SUCTION_FIELDS",
    "FieldSpec",
    "ShardWriter",
    "TrainingDataset",
    "schema_for",
]
