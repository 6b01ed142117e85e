"""Fixtures for the learning tests: small synthetic datasets, a quick training config."""

from __future__ import annotations

import pytest
from learn_helpers import write_bars

from dexnet.learn import TrainingConfig


@pytest.fixture(scope="session")
def pj_dataset(tmp_path_factory):
    """600 parallel-jaw rows of 32×32 bars, 8 objects, shards of 128 rows."""
    return write_bars(tmp_path_factory.mktemp("pj") / "dataset", n=600)


@pytest.fixture(scope="session")
def suction_dataset(tmp_path_factory):
    return write_bars(tmp_path_factory.mktemp("suction") / "dataset", n=600, gripper="suction")


@pytest.fixture
def quick_config() -> TrainingConfig:
    """Two short epochs; small shuffle buffer so several shard chunks are exercised."""
    return TrainingConfig(epochs=2, batch_size=32, shuffle_buffer_bytes=1 << 20, log_every=5)


@pytest.fixture(scope="session")
def trained_pj(tmp_path_factory, pj_dataset):
    """A 4.0-size model trained for 6 short epochs on the parallel-jaw bars (with report)."""
    from dexnet.learn import train

    out = tmp_path_factory.mktemp("trained") / "model"
    config = TrainingConfig(epochs=6, batch_size=32, log_every=5)
    return train(pj_dataset, config, out), out
