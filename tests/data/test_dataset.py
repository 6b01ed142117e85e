import json

import numpy as np
import pytest

from dexnet.data import FieldSpec, ShardWriter, TrainingDataset, schema_for
from dexnet.errors import DatasetError

SCHEMA = {
    "x": FieldSpec("float32", (2, 2)),
    "object_ids": FieldSpec("int32", ()),
    "pose_ids": FieldSpec("int32", ()),
    "image_ids": FieldSpec("int64", ()),
}


def _rows(start, n):
    i = np.arange(start, start + n)
    return {
        "x": np.broadcast_to(i[:, None, None], (n, 2, 2)).astype(np.float32),
        "object_ids": (i // 10).astype(np.int32),
        "pose_ids": (i % 3).astype(np.int32),
        "image_ids": (i // 4).astype(np.int64),
    }


def _write(root, total=95, block=7, shard_rows=20, meta=None):
    w = ShardWriter(root, SCHEMA, shard_rows, meta or {"fingerprint": "a"})
    start = w.rows_written
    for s in range(start, total, block):
        w.append(_rows(s, min(block, total - s)))
    w.close()
    return TrainingDataset(root)


def test_equal_shards_and_round_trip(tmp_path):
    ds = _write(tmp_path / "d")
    assert [s["rows"] for s in ds.shards] == [20, 20, 20, 20, 15]
    np.testing.assert_array_equal(ds.read("x")[:, 0, 0], np.arange(95))
    idx = np.array([94, 0, 40, 41, 19])
    np.testing.assert_array_equal(ds.read("x", idx)[:, 1, 1], idx)
    ds.verify()
    assert isinstance(ds.iter_shards("x").__next__(), np.memmap)


def test_same_rows_same_checksum(tmp_path):
    assert _write(tmp_path / "a").checksum() == _write(tmp_path / "b").checksum()
    other = _write(tmp_path / "c", total=94)
    assert other.checksum() != _write(tmp_path / "e").checksum()


def test_resume_after_interruption_gives_identical_dataset(tmp_path):
    root = tmp_path / "r"
    w = ShardWriter(root, SCHEMA, 20, {"fingerprint": "a"})
    for s in range(0, 50, 7):
        w.append(_rows(s, 7))  # 56 rows buffered, 2 shards written; then "killed"
    (root / "shards" / "00002.tmp").mkdir()  # a half-written shard left behind
    with pytest.raises(DatasetError, match="has not finished"):
        TrainingDataset(root)
    assert TrainingDataset(root, allow_incomplete=True).__len__() == 40
    resumed = _write(root)
    assert resumed.checksum() == _write(tmp_path / "fresh").checksum()


def test_corrupt_shard_and_mismatched_manifest(tmp_path):
    ds = _write(tmp_path / "d")
    path = tmp_path / "d" / "shards" / "00001" / "x.npy"
    data = bytearray(path.read_bytes())
    data[-1] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(DatasetError, match=r"00001/x.npy: checksum mismatch"):
        ds.verify()
    manifest = json.loads((tmp_path / "d" / "manifest.json").read_text())
    manifest["shards"][0]["rows"] = 21
    (tmp_path / "d" / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(DatasetError, match="the manifest says"):
        TrainingDataset(tmp_path / "d")
    with pytest.raises(DatasetError, match="not a dexnet dataset"):
        TrainingDataset(tmp_path)


def test_other_settings_are_refused_on_resume(tmp_path):
    _write(tmp_path / "d")
    with pytest.raises(DatasetError, match="already complete"):
        ShardWriter(tmp_path / "d", SCHEMA, 20, {"fingerprint": "a"})
    with pytest.raises(DatasetError, match="other settings"):
        ShardWriter(tmp_path / "d", SCHEMA, 20, {"fingerprint": "b"})


def test_bad_rows_are_refused(tmp_path):
    w = ShardWriter(tmp_path / "d", SCHEMA, 20, {})
    rows = _rows(0, 3)
    rows["x"] = rows["x"][:, :1]
    with pytest.raises(DatasetError, match="rows of shape"):
        w.append(rows)
    with pytest.raises(DatasetError, match="lack fields"):
        w.append({"x": _rows(0, 3)["x"]})


@pytest.mark.parametrize("by", ["image", "pose", "object"])
def test_splits_keep_groups_on_one_side(tmp_path, by):
    ds = _write(tmp_path / "d")
    train, val = ds.split(by, 0.25, seed=1)
    assert len(train) + len(val) == len(ds) and len(np.intersect1d(train, val)) == 0
    key = {
        "image": ds.read("image_ids"),
        "object": ds.read("object_ids"),
        "pose": ds.read("object_ids") * 100_000 + ds.read("pose_ids"),
    }[by]
    assert not set(key[train]) & set(key[val])


def test_schemas():
    pj, suction = schema_for("parallel_jaw"), schema_for("suction", 96)
    assert pj["depth_images"].shape == (32, 32, 1) and "grasp_angles" in pj
    assert suction["depth_images"].shape == (96, 96, 1) and "approach_angles" in suction


def test_disk_full_keeps_complete_shards_and_resumes(tmp_path, monkeypatch):
    import errno

    real_save = np.save
    calls = {"n": 0}

    def failing_save(handle, array):
        calls["n"] += 1
        if calls["n"] == 6:  # the second shard's second field
            raise OSError(errno.ENOSPC, "No space left on device")
        return real_save(handle, array)

    monkeypatch.setattr(np, "save", failing_save)
    w = ShardWriter(tmp_path / "d", SCHEMA, 20, {"fingerprint": "a"})
    with pytest.raises(DatasetError, match=r"No space left on device.*resumes from there"):
        for s in range(0, 60, 10):
            w.append(_rows(s, 10))
    assert not list((tmp_path / "d" / "shards").glob("*.tmp"))  # nothing half-written left
    monkeypatch.setattr(np, "save", real_save)
    assert _write(tmp_path / "d", total=95, block=7).checksum() == _write(tmp_path / "e").checksum()
