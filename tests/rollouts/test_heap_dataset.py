"""Heap datasets: supervisor rollouts with full-state labels, reproducible and resumable."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest

from dexnet.data import TrainingDataset, executors
from dexnet.errors import DatasetError, InvalidMeshError
from dexnet.objects.splits import HELDOUT_BUILTIN_FAMILIES, _is_heldout
from dexnet.rollouts.heap_dataset import (
    HEAP_IMAGE_STRIDE,
    PROCEDURAL_POOL_MAX,
    HeapDatasetConfig,
    generate_heap_dataset,
    heap_episode,
    load_heap_objects,
    pool_keys,
    prepare_heap_objects,
    procedural_training_keys,
    sample_training_heap,
    training_pool,
)

TINY = HeapDatasetConfig(
    episodes=2, num_objects=2, max_steps=2, jaw_candidates=8, suction_candidates=8,
    supervisor_samples=8, backend="raycast", shard_rows=7,
)  # fmt: skip


def test_heaps_draw_training_objects_only_from_both_sources():
    keys = sample_training_heap(200, np.random.default_rng(0))
    assert not any(_is_heldout(k) for k in keys)
    assert any(k.startswith("builtin/") for k in keys)
    assert any(k.startswith("pybullet/random_urdfs/") for k in keys)
    builtin, urdfs = training_pool()
    assert not any(_is_heldout(k) for k in builtin)
    assert all(int(k.rsplit("/", 1)[1]) < 800 for k in urdfs)


def test_a_smaller_urdf_pool_keeps_the_first_urdfs_and_every_builtin():
    builtin, urdfs = training_pool(urdf_pool=25)
    assert builtin == training_pool()[0]
    assert urdfs == training_pool()[1][:25]
    keys = sample_training_heap(200, np.random.default_rng(0), urdf_pool=25)
    assert {k for k in keys if k.startswith("pybullet/")} <= set(urdfs)


def test_a_procedural_pool_adds_a_third_group_of_training_families_only():
    keys = procedural_training_keys(3)
    families = {k.split("/")[1].split("-")[0] for k in keys}
    assert families == {"blob", "box", "cylinder", "extrusion", "thin", "union"}
    assert len(keys) == 3 * len(families)
    assert all(int(k.rsplit("-", 1)[1]) < 3 for k in keys)
    every = procedural_training_keys(PROCEDURAL_POOL_MAX)
    assert len(every) == PROCEDURAL_POOL_MAX * len(families)
    assert not {k.split("/")[1].split("-")[0] for k in every} & set(HELDOUT_BUILTIN_FAMILIES)
    assert training_pool(procedural_pool=3) == (*training_pool(), keys)
    drawn = sample_training_heap(300, np.random.default_rng(0), procedural_pool=3)
    share = np.mean([k.startswith("procedural/") for k in drawn])
    assert 0.25 < share < 0.42  # one group of three
    assert {k for k in drawn if k.startswith("procedural/")} <= set(keys)
    with pytest.raises(ValueError, match="procedural_pool"):
        procedural_training_keys(PROCEDURAL_POOL_MAX + 1)


def test_a_procedural_pool_keeps_the_object_indices_and_fingerprint_of_older_datasets(
    tmp_path, monkeypatch
):
    from dexnet.data.config import fingerprint

    plain, procedural = HeapDatasetConfig(), HeapDatasetConfig(procedural_pool=2)
    assert pool_keys(procedural)[: len(pool_keys(plain))] == pool_keys(plain)
    assert pool_keys(procedural)[len(pool_keys(plain)) :] == procedural_training_keys(2)
    # folders made before the field existed: the digest of the dump without it
    old_dump = plain.model_dump(mode="json")
    old_dump.pop("procedural_pool")
    before = hashlib.sha256(json.dumps([old_dump], sort_keys=True).encode()).hexdigest()[:16]
    assert fingerprint(plain, omit_defaults=("procedural_pool",)) == before
    assert fingerprint(procedural, omit_defaults=("procedural_pool",)) != before
    # the stamp generate_heap_dataset writes: a folder made before the field still resumes
    old = HeapDatasetConfig(episodes=48, num_objects=20, urdf_pool=760, backend="raycast")
    dump = old.model_copy(update={"episodes": 1}).model_dump(mode="json")
    dump.pop("procedural_pool")
    digest = hashlib.sha256(json.dumps([dump], sort_keys=True).encode()).hexdigest()[:16]
    stamp = {"units": f"{digest}-v2"}
    (tmp_path / "config.json").write_text(json.dumps(stamp))
    monkeypatch.setattr(executors, "get_executor", _no_executor)
    with pytest.raises(_Stop):  # past the stamp check, where the episodes would start
        generate_heap_dataset(tmp_path, old, executor="inline")
    with pytest.raises(ValueError, match="objects='test'"):
        HeapDatasetConfig(objects="test", procedural_pool=1)


class _Stop(Exception):
    pass


def _no_executor(*args, **kwargs):
    raise _Stop


def test_a_procedural_pool_enters_the_heaps_and_the_card(tmp_path):
    from dexnet.rollouts.heap_dataset import write_heap_card

    config = TINY.model_copy(update={"procedural_pool": 1, "num_objects": 6})
    loaded = load_heap_objects(config, np.random.default_rng(0))
    assert {o.key for o in loaded if o.key.startswith("procedural/")} <= set(
        procedural_training_keys(1)
    )
    assert any(o.key.startswith("procedural/") for o in loaded)
    (tmp_path / "states").mkdir()
    empty = {"rows": 0, "positive_rate": 0.0, "supervisor_rows": 0,
             "supervisor_positive_rate": None}  # fmt: skip
    write_heap_card(tmp_path, config, {"parallel_jaw": empty, "suction": empty})
    assert "procedural 0-0 of each training family" in (tmp_path / "card.md").read_text()


def test_a_mesh_that_fails_to_load_is_replaced_by_the_next_draw(monkeypatch):
    from dexnet import objects

    keys = sample_training_heap(12, np.random.default_rng(3), urdf_pool=4)
    broken = keys[1]
    assert keys.count(broken) < 12 - 5
    real_load = objects.load

    def load(key, config=None):
        if key == broken:
            raise InvalidMeshError(f"{key}: NaN vertices")
        return real_load(key, config)

    monkeypatch.setattr(objects, "load", load)
    config = HeapDatasetConfig(num_objects=5, urdf_pool=4)
    loaded = load_heap_objects(config, np.random.default_rng(3))
    assert [o.key for o in loaded] == [k for k in keys if k != broken][:5]


@pytest.fixture(scope="module")
def episode():
    return heap_episode(TINY, 0)


def test_an_episode_labels_both_grippers_and_records_each_step(episode):
    pj, su, states = episode
    assert 1 <= len(states) <= TINY.step_limit()
    assert len(pj["labels"]) > 0 and len(su["labels"]) > 0
    assert pj["depth_images"].shape[1:] == (32, 32, 1)
    for rows in (pj, su):
        assert set(np.unique(rows["labels"])) <= {0, 1}
        with_target = rows["object_ids"] >= 0
        assert np.isfinite(rows["metrics"][with_target]).all()
        assert np.isnan(rows["metrics"][~with_target]).all()  # no single object: no metric
    first = states[0]
    assert set(first["keys"]) == set(first["poses"]) and first["action"] in ("supervisor", "random")
    counted = sum(n for s in states for n in s["reasons"]["parallel_jaw"].values())
    assert counted == len(pj["labels"])  # every row's label reason is counted once
    # the image ids tie rows to the recorded steps
    assert set(pj["image_ids"]) <= {s["image_id"] for s in states}


def test_an_episode_is_a_function_of_config_and_index(episode):
    again = heap_episode(TINY, 0)
    for a, b in zip(episode[:2], again[:2], strict=True):
        for name in a:
            np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    assert json.dumps(episode[2]) == json.dumps(again[2])


@pytest.mark.slow
def test_generation_resumes_and_gives_the_same_bytes_on_two_workers(tmp_path):
    first = generate_heap_dataset(tmp_path / "a", TINY, executor="inline")
    assert not first["failed"]
    sums = {g: TrainingDataset(tmp_path / "a" / g).checksum() for g in ("parallel_jaw", "suction")}
    (tmp_path / "a" / "units" / "episode-00001.npz").unlink()  # as if killed mid-run
    generate_heap_dataset(tmp_path / "a", TINY, executor="inline")
    generate_heap_dataset(tmp_path / "b", TINY, executor="local", workers=2)
    for gripper, checksum in sums.items():
        assert TrainingDataset(tmp_path / "a" / gripper).checksum() == checksum
        assert TrainingDataset(tmp_path / "b" / gripper).checksum() == checksum
        assert TrainingDataset(tmp_path / "a" / gripper).metadata["heap"] is True
    assert len(list((tmp_path / "a" / "states").glob("*.json"))) == 2
    card = json.loads((tmp_path / "a" / "card.json").read_text())
    for gripper in ("parallel_jaw", "suction"):
        labels = TrainingDataset(tmp_path / "a" / gripper).read("labels")
        assert card[gripper]["rows"] == len(labels) == sum(card[gripper]["reasons"].values())
        assert card[gripper]["positive_rate"] == pytest.approx(labels.mean())
        assert card[gripper]["reasons"]["ok"] == labels.sum()  # a positive is an "ok" label
        mixed = TrainingDataset(tmp_path / "a" / gripper).read("grasp_ids") == -1
        assert card[gripper]["supervisor_rows"] == mixed.sum()
    assert sum(r["attempts"] for r in card["executed"].values()) == card["steps"]
    assert "| gripper | rows | positive | supervisor" in (tmp_path / "a" / "card.md").read_text()
    with pytest.raises(DatasetError, match="another config"):
        generate_heap_dataset(tmp_path / "a", TINY.model_copy(update={"epsilon": 0.5}), "inline")
    stamp = tmp_path / "a" / "config.json"
    saved = stamp.read_text()
    old = json.loads(saved)
    stamp.write_text(json.dumps({**old, "units": old["units"].rsplit("-v", 1)[0]}))
    with pytest.raises(DatasetError, match="labelling version"):  # made by older code
        generate_heap_dataset(tmp_path / "a", TINY, "inline")
    stamp.write_text(saved)
    # fewer episodes of the same settings reuse the units: the first episode's rows, no rerun
    (tmp_path / "a" / "units" / "episode-00001.npz").unlink()
    one = generate_heap_dataset(tmp_path / "a", TINY.model_copy(update={"episodes": 1}), "inline")
    assert not (tmp_path / "a" / "units" / "episode-00001.npz").exists()
    first_rows = int(np.sum(TrainingDataset(tmp_path / "b" / "suction").read("image_ids") < 1000))
    assert one["suction"]["rows"] == first_rows
    assert len(list((tmp_path / "a" / "states").glob("*.json"))) == 1


def test_preparing_decomposes_training_objects_and_reports_failures_per_object():
    summary = prepare_heap_objects("inline", limit=2)
    assert summary == {"decomposed": 2, "failed": {}}


def _tiny_dataset(root, heap: bool):
    from dexnet.data.dataset import ShardWriter
    from dexnet.data.schema import schema_for

    schema = schema_for("suction", 32)
    n = 12
    rows = {k: np.zeros((n, *s.shape), s.dtype) for k, s in schema.items()}
    rows["image_ids"] = np.array([e * HEAP_IMAGE_STRIDE + s for e in range(4) for s in range(3)])
    rows["object_ids"] = np.array([-1, 0, 1] * 4)  # -1: no object contacted
    writer = ShardWriter(root, schema, 5, {"heap": heap, "kind": "suction"})
    writer.append(rows)
    writer.close(complete=True)
    return TrainingDataset(root)


def test_a_heap_relabel_by_threshold_keeps_the_judges_other_checks(episode, tmp_path):
    from dexnet.bench.judge import FC_THRESHOLD
    from dexnet.data.dataset import ShardWriter
    from dexnet.data.schema import schema_for
    from dexnet.learn.data import labels_of

    datasets = {}
    for gripper, rows in zip(("parallel_jaw", "suction"), episode[:2], strict=False):
        writer = ShardWriter(tmp_path / gripper, schema_for(gripper, 32), 50,
                             {"heap": True, "kind": gripper})  # fmt: skip
        writer.append(rows)
        writer.close(complete=True)
        datasets[gripper] = TrainingDataset(tmp_path / gripper)
    jaw = datasets["parallel_jaw"]
    every = np.arange(len(jaw))
    stored = jaw.read("labels").astype(np.int64)
    # the judge's own threshold gives back its labels
    np.testing.assert_array_equal(labels_of(jaw, every, FC_THRESHOLD), stored)
    loose = labels_of(jaw, every, -1.0)  # every metric passes: only the other checks remain
    free, metrics = jaw.read("collision_free").astype(bool), jaw.read("metrics")
    np.testing.assert_array_equal(loose, (free & np.isfinite(metrics)).astype(np.int64))
    assert (loose >= stored).all() and loose.sum() > stored.sum()
    assert not loose[~free].any()  # a colliding approach never becomes a positive
    with pytest.raises(DatasetError, match="cannot be relabelled"):
        labels_of(datasets["suction"], np.arange(3), 0.1)


def test_a_heap_wise_split_keeps_each_rollout_on_one_side(tmp_path):
    dataset = _tiny_dataset(tmp_path / "heap", heap=True)
    train, val = dataset.split("heap", val_fraction=0.5, seed=0)
    episodes = dataset.read("image_ids") // HEAP_IMAGE_STRIDE
    assert len(train) == len(val) == 6
    assert not set(episodes[train]) & set(episodes[val])
    with pytest.raises(DatasetError, match="needs a heap dataset"):
        _tiny_dataset(tmp_path / "single", heap=False).split("heap")
