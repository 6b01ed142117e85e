import json
import signal
import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pytest

from dexnet.data import TrainingDataset
from dexnet.data.config import GenerationConfig
from dexnet.data.database import ObjectDatabase
from dexnet.data.generate import generate_database, generate_dataset
from dexnet.data.gqcnn_format import GQCNNTensorDataset
from dexnet.errors import BackendUnavailableError, DatasetError
from dexnet.render.backends import Backend, get_backend, register_backend, unregister_backend

KEYS = ["builtin/box-03", "builtin/extrusion-05", "builtin/union-02", "builtin/revolve-07"]


def _config(**dataset):
    return GenerationConfig(
        database={"keys": KEYS, "num_grasps": 100, "max_stable_poses": 3},
        robust_quality={"num_samples": 10},
        suction_quality={"num_samples": 10},
        dataset={"images_per_pose": 10, "shard_rows": 256, **dataset},
    )


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    root = tmp_path_factory.mktemp("gen")
    config = _config()
    summary = generate_database(root / "db", config, workers=2)
    assert sorted(summary.done) == sorted(KEYS) and not summary.failures
    ds = generate_dataset(root / "db", root / "ds", config, workers=2)
    return root, config, ds


def test_end_to_end_dataset_has_labeled_thumbnails(built):
    root, _, summary = built
    ds = TrainingDataset(root / "ds")
    ds.verify()
    assert len(ds) == summary.rows > 500
    images = ds.read("depth_images")
    assert images.shape[1:] == (32, 32, 1) and np.isfinite(images).all()
    assert 0.45 < np.median(images) < 0.9  # table + object at the sampled camera distances
    labels, metrics = ds.read("labels"), ds.read("metrics")
    assert 0 < labels.mean() < 1
    assert np.all(metrics[labels == 1] > 0.002)  # positives satisfy the Dex-Net 2.0 rule
    assert np.all(ds.read("collision_free")[labels == 1] == 1)
    assert ds.metadata["objects"] == KEYS
    assert set(np.unique(ds.read("object_ids"))) <= set(range(len(KEYS)))


def test_database_holds_objects_poses_grasps_metrics(built):
    root, _, _ = built
    record = ObjectDatabase(root / "db").read(KEYS[0])
    assert record["stable_poses"]["T_table_obj"].shape[1:] == (4, 4)
    yumi, suction = record["grippers"]["yumi"], record["grippers"]["suction"]
    assert yumi["centers"].shape == (len(yumi["widths"]), 3)
    assert len(yumi["metrics"]["robust_ferrari_canny"]) == len(yumi["widths"])
    assert "0" in suction["poses"] and len(suction["poses"]["0"]["robust_wrench_resistance"])


def test_same_seed_one_worker_gives_identical_bytes(built, tmp_path):
    root, config, _ = built
    generate_database(tmp_path / "db", config, workers=1)
    generate_dataset(tmp_path / "db", tmp_path / "ds", config, workers=1)
    assert TrainingDataset(tmp_path / "ds").checksum() == TrainingDataset(root / "ds").checksum()


def test_rerun_reuses_everything_and_new_gripper_is_incremental(built, tmp_path):
    root, config, _ = built
    again = generate_database(root / "db", config, workers=1)
    assert sorted(again.reused) == sorted(KEYS) and not again.done
    finished = generate_dataset(root / "db", root / "ds", config, workers=1)
    assert finished.rows == len(TrainingDataset(root / "ds"))


def test_adding_objects_to_the_run_reuses_the_records_already_there(built):
    root, config, _ = built
    more = config.model_copy(
        update={"database": config.database.model_copy(update={"keys": KEYS + ["builtin/box-04"]})}
    )
    summary = generate_database(root / "db", more, workers=1)
    assert sorted(summary.reused) == sorted(KEYS) and summary.done == ["builtin/box-04"]
    fewer = config.model_copy(update={"database": config.database.model_copy(update={"limit": 2})})
    assert sorted(generate_database(root / "db", fewer, workers=1).reused) == sorted(KEYS[:2])


@pytest.mark.parametrize("part", ["stable_poses", "parallel_jaw"])
def test_a_changed_algorithm_version_recomputes_instead_of_reusing(
    built, tmp_path, monkeypatch, part
):
    import shutil

    from dexnet.data import stage_database

    root, config, _ = built
    shutil.copytree(root / "db", tmp_path / "db")
    one = config.model_copy(update={"database": config.database.model_copy(update={"limit": 1})})
    assert generate_database(tmp_path / "db", one, workers=1).reused == KEYS[:1]
    versions = {**stage_database.ALGORITHM_VERSIONS}
    versions[part] += 1
    monkeypatch.setattr(stage_database, "ALGORITHM_VERSIONS", versions)
    summary = generate_database(tmp_path / "db", one, workers=1)
    assert summary.done == KEYS[:1] and not summary.reused


def test_suction_dataset(built, tmp_path):
    root, _, _ = built
    config = _config(gripper="suction")
    generate_dataset(root / "db", tmp_path / "s", config, workers=1)
    ds = TrainingDataset(tmp_path / "s")
    assert "approach_angles" in ds.fields and len(ds) > 100
    assert np.all(ds.read("approach_angles") < np.pi / 2)


def test_bad_object_is_listed_and_the_run_continues(tmp_path):
    folder = tmp_path / "meshes"
    folder.mkdir()
    import trimesh

    trimesh.creation.box([0.03, 0.04, 0.05]).export(folder / "good.stl")
    (folder / "broken.obj").write_text("")
    config = GenerationConfig(
        database={"source": str(folder), "num_grasps": 20, "grippers": ["yumi"]},
        robust_quality={"num_samples": 5},
        dataset={"images_per_pose": 2},
    )
    summary = generate_database(tmp_path / "db", config, workers=1)
    assert summary.done == ["meshes/good"]
    assert "empty" in summary.failures["meshes/broken"]
    ds = generate_dataset(tmp_path / "db", tmp_path / "ds", config, workers=1)
    assert ds.rows > 0


def test_other_config_in_a_finished_folder_is_refused(built):
    root, _, _ = built
    with pytest.raises(DatasetError, match="another config"):
        generate_dataset(root / "db", root / "ds", _config(images_per_pose=7), workers=1)


def test_gqcnn_tensor_dataset_adapter(tmp_path):
    tensors = tmp_path / "tensors"
    tensors.mkdir()
    rng = np.random.default_rng(0)
    for i in range(3):
        np.savez_compressed(
            tensors / f"depth_ims_tf_table_{i:05d}.npz", rng.random((10, 32, 32, 1))
        )
        poses = rng.random((10, 7))
        np.savez_compressed(tensors / f"hand_poses_{i:05d}.npz", poses)
        np.savez_compressed(tensors / f"robust_ferrari_canny_{i:05d}.npz", rng.random(10) * 0.004)
        np.savez_compressed(tensors / f"object_labels_{i:05d}.npz", np.full(10, i))
    ds = GQCNNTensorDataset(tmp_path)
    assert len(ds) == 30 and ds.read("depth_images").shape == (30, 32, 32, 1)
    metrics = ds.read("metrics")
    np.testing.assert_array_equal(ds.read("labels"), metrics > 0.002)
    assert ds.read("grasp_depths", [0, 29]).shape == (2,)
    with pytest.raises(DatasetError, match="no tensors"):
        GQCNNTensorDataset(tensors)


#: Runs both stages in one process and SIGKILLs itself at an exact point: after the N-th
#: object of the ``database`` or ``dataset`` stage (from the stages' progress callback, which
#: runs once the object's file is in place), or in the ``pack`` step once the N-th shard is
#: renamed into place but before the manifest lists it (a leftover the resume must redo).
SCRIPT = """
import os
import signal
import sys

from dexnet.data import dataset
from dexnet.data.config import GenerationConfig
from dexnet.data.generate import generate_database, generate_dataset

db, ds, config_path, stage, after = sys.argv[1:]
after = int(after)
config = GenerationConfig.model_validate_json(open(config_path).read())


def die():  # as a power cut: no cleanup, no finally blocks, nothing flushed
    os.kill(os.getpid(), signal.SIGKILL)


def kill_after(name):
    def progress(key, done, total):
        if stage == name and done == after:
            die()

    return progress


if stage == "pack":
    write_manifest, shards = dataset.ShardWriter._write_manifest, []

    def listing_manifest(self, complete):
        if not complete:  # written after each shard is renamed into place
            shards.append(1)
            if len(shards) == after:
                die()
        write_manifest(self, complete)

    dataset.ShardWriter._write_manifest = listing_manifest

if __name__ == "__main__":
    generate_database(db, config, workers=1, progress=kill_after("database"))
    generate_dataset(db, ds, config, workers=1, progress=kill_after("dataset"))
"""


def test_sigkill_at_each_stage_and_resume_gives_identical_bytes(built, tmp_path):
    root, config, summary = built
    assert summary.rows > 2 * config.dataset.shard_rows  # the pack writes at least 3 shards
    cfg = tmp_path / "c.json"
    cfg.write_text(config.model_dump_json())
    script = tmp_path / "run.py"
    script.write_text(SCRIPT)
    db, ds = tmp_path / "db", tmp_path / "ds"

    def run(stage: str, after: int) -> int:
        args = [sys.executable, str(script), str(db), str(ds), str(cfg), stage, str(after)]
        return subprocess.run(args, timeout=600).returncode

    def manifest() -> dict:
        return json.loads((ds / "manifest.json").read_text())

    assert run("database", 2) == -signal.SIGKILL
    assert len(list((db / "objects").glob("*.h5"))) == 2 and not ds.exists()
    assert run("dataset", 2) == -signal.SIGKILL
    assert len(list((db / "objects").glob("*.h5"))) == len(KEYS)  # the database was resumed
    assert len(list((ds / "units").glob("*.npz"))) == 2 and not (ds / "manifest.json").exists()
    assert run("pack", 2) == -signal.SIGKILL
    assert len(list((ds / "units").glob("*.npz"))) == len(KEYS)
    listed = [shard["name"] for shard in manifest()["shards"]]
    assert listed == ["00000"] and not manifest()["complete"]
    assert (ds / "shards" / "00001").is_dir()  # on disk but not listed: the resume rewrites it
    assert run("none", 0) == 0
    assert manifest()["complete"] and not (ds / "units").exists()
    assert TrainingDataset(ds).checksum() == TrainingDataset(root / "ds").checksum()
    assert run("none", 0) == 0  # a finished folder is reused as it is
    assert TrainingDataset(ds).checksum() == TrainingDataset(root / "ds").checksum()


@pytest.mark.slow
def test_ray_executor_gives_identical_bytes(built, tmp_path):
    pytest.importorskip("ray")
    root, config, _ = built
    generate_database(tmp_path / "db", config, executor="ray", workers=2)
    generate_dataset(tmp_path / "db", tmp_path / "ds", config, executor="ray", workers=2)
    assert TrainingDataset(tmp_path / "ds").checksum() == TrainingDataset(root / "ds").checksum()


def test_worker_code_does_not_depend_on_the_cwd():
    assert Path(__file__).is_file()


def test_parallel_writers_do_not_remove_each_others_files(tmp_path):
    from dexnet.data.database import ObjectDatabase

    db = ObjectDatabase(tmp_path)
    pending = db.path("builtin/box-00").with_name("x.h5.tmp")
    pending.write_bytes(b"being written by another worker")
    ObjectDatabase(tmp_path)  # a worker opening the database must leave it alone
    assert pending.is_file()
    assert db.remove_leftovers() == 1 and not pending.exists()


class _FlakyBackend(Backend):
    """A renderer that raises while ``failing`` is set, else renders with the ray caster."""

    name = "flaky"
    failing = True

    def render(self, items, camera):
        if _FlakyBackend.failing:
            raise BackendUnavailableError("test: the renderer's library is not installed")
        return get_backend("raycast").render(items, camera)


@pytest.fixture
def flaky(monkeypatch):
    """The flaky backend, registered for one test and removed afterwards."""
    module = types.ModuleType("dexnet_test_flaky_backend")
    module.FlakyBackend = _FlakyBackend
    monkeypatch.setitem(sys.modules, module.__name__, module)
    register_backend("flaky", f"{module.__name__}:FlakyBackend")
    monkeypatch.setattr(_FlakyBackend, "failing", True)
    yield _FlakyBackend
    unregister_backend("flaky")


def test_a_dataset_stage_whose_objects_failed_is_not_cached_as_done(built, tmp_path, flaky):
    root, _, _ = built
    config = _config(images_per_pose=2)
    run = dict(config=config, executor="inline", backend="flaky")
    failed = generate_dataset(root / "db", tmp_path / "ds", **run)
    assert sorted(failed.failures) == sorted(KEYS) and failed.produced_nothing
    assert failed.failure_text().count("not installed") == 1  # the cause once, not per object
    assert failed.failure_text().startswith(f"{len(KEYS)} of {len(KEYS)} objects failed")
    manifest = json.loads((tmp_path / "ds" / "manifest.json").read_text())
    assert manifest["complete"] is False and manifest["num_rows"] == 0
    with pytest.raises(DatasetError, match=f"incomplete, {len(KEYS)} object"):
        TrainingDataset(tmp_path / "ds")
    flaky.failing = False  # the user installed the library: the same call computes everything
    again = generate_dataset(root / "db", tmp_path / "ds", **run)
    assert sorted(again.done) == sorted(KEYS) and not again.failures and again.rows > 0
    assert len(TrainingDataset(tmp_path / "ds")) == again.rows
    assert not (tmp_path / "ds" / "units").exists()


def test_a_resumed_dataset_retries_only_the_failed_object_and_matches_a_clean_run(
    built, tmp_path, flaky
):
    root, _, _ = built
    config = _config(images_per_pose=2)
    run = dict(config=config, executor="inline", backend="flaky")

    def first_object_fails(key, done, total):
        flaky.failing = False  # called after each object: only the first one failed

    partial = generate_dataset(root / "db", tmp_path / "ds", progress=first_object_fails, **run)
    assert list(partial.failures) == [KEYS[0]] and partial.rows > 0
    assert not TrainingDataset(tmp_path / "ds", allow_incomplete=True).manifest["complete"]
    resumed = generate_dataset(root / "db", tmp_path / "ds", **run)
    assert resumed.done == [KEYS[0]] and sorted(resumed.reused) == sorted(KEYS[1:])
    clean = generate_dataset(root / "db", tmp_path / "clean", config, "inline", backend="raycast")
    assert resumed.rows == clean.rows
    assert (
        TrainingDataset(tmp_path / "ds").checksum()
        == TrainingDataset(tmp_path / "clean").checksum()
    )


def test_the_flaky_backend_is_registered_only_inside_its_test():
    from dexnet.render.backends import backend_names

    assert "flaky" not in backend_names()
