import numpy as np
import pytest
from learn_helpers import write_bars

from dexnet.errors import DatasetError
from dexnet.learn import get_architecture
from dexnet.learn.data import ShardBatches, check_dataset, labels_of


def _batches(ds, rows, cache, buffer=1 << 20, batch=50):
    labels = labels_of(ds, rows, None)
    return ShardBatches(
        ds, rows, ("depth_images", "grasp_ids"), labels, batch, buffer, (1 << 30) if cache else 0
    )


def test_epoch_visits_every_row_once_in_full_batches(pj_dataset):
    rows = np.arange(3, 600, 2)
    loader = _batches(pj_dataset, rows, cache=False)
    batches = list(loader.epoch(np.random.default_rng(0)))
    seen = np.concatenate([b["grasp_ids"] for b in batches])
    assert sorted(seen.tolist()) == rows.tolist()
    assert all(len(b["grasp_ids"]) == 50 for b in batches[:-1])
    for b in batches:  # images and labels travel with their rows
        np.testing.assert_array_equal(b["labels"], pj_dataset.read("labels", b["grasp_ids"]))
        np.testing.assert_array_equal(
            b["depth_images"], pj_dataset.read("depth_images", b["grasp_ids"])
        )
    other = np.concatenate([b["grasp_ids"] for b in loader.epoch(np.random.default_rng(1))])
    assert not np.array_equal(other, seen)


def test_cached_and_streamed_reads_give_the_same_order(pj_dataset):
    rows = np.arange(600)
    streamed = _batches(pj_dataset, rows, cache=False)
    cached = _batches(pj_dataset, rows, cache=True)
    assert streamed._cache is None and cached._cache is not None
    for a, b in zip(
        streamed.epoch(np.random.default_rng(3)),
        cached.epoch(np.random.default_rng(3)),
        strict=True,
    ):
        np.testing.assert_array_equal(a["grasp_ids"], b["grasp_ids"])
    sequential = np.concatenate([b["grasp_ids"] for b in streamed.sequential(64)])
    np.testing.assert_array_equal(sequential, rows)


def test_balanced_sampling_reaches_parity(pj_dataset):
    loader = _batches(pj_dataset, np.arange(600), cache=True, buffer=1 << 30)
    labels = np.concatenate([b["labels"] for b in loader.epoch(np.random.default_rng(0), True)])
    counts = np.bincount(labels)
    assert counts[0] == counts[1] == np.bincount(pj_dataset.read("labels")).max()


def test_check_dataset_names_the_mismatch(pj_dataset, suction_dataset, tmp_path):
    with pytest.raises(DatasetError, match=r"rows are \(32, 32, 1\), gqcnn-4.0-pj takes \(96"):
        check_dataset(pj_dataset, get_architecture("gqcnn-4.0-pj"))
    with pytest.raises(DatasetError, match=r"parallel_jaw dataset cannot train gqcnn-3\.0"):
        check_dataset(pj_dataset, get_architecture("gqcnn-3.0"))
    with pytest.raises(DatasetError, match="suction dataset cannot train"):
        check_dataset(suction_dataset, get_architecture("gqcnn-4.0-pj-32"))
    check_dataset(suction_dataset, get_architecture("gqcnn-3.0"))
    big = write_bars(tmp_path / "big", n=20, size=96)
    check_dataset(big, get_architecture("fc-gqcnn-4.0-pj"))
    relabeled = labels_of(pj_dataset, np.arange(10), 0.005)
    np.testing.assert_array_equal(relabeled, pj_dataset.read("labels", np.arange(10)))
