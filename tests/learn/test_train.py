import json

import numpy as np
import pytest
from learn_helpers import write_bars

from dexnet.errors import DatasetError
from dexnet.learn import ModelError, TrainingConfig, load_model, train


def _weights(out):
    return (out / "weights.safetensors").read_bytes()


@pytest.mark.parametrize("architecture", ["gqcnn-4.0-pj-32", "gqcnn-4.0-pj-32-sub"])
def test_overfits_a_tiny_dataset(tmp_path, architecture):
    ds = write_bars(tmp_path / "tiny", n=160, num_objects=16, seed=3)
    config = TrainingConfig(
        architecture=architecture,
        epochs=25,
        batch_size=16,
        symmetries="none",
        val_fraction=0.1,
        lr_decay_epochs=5,
    )
    model = train(ds, config, tmp_path / "model", report=False)
    sub = architecture.endswith("-sub")
    assert model.config.normalization.subtract_grasp_depth == sub
    train_rows, _ = ds.split("object", 0.1, 0)
    q = model.predict(ds.read("depth_images", train_rows), ds.read("grasp_depths", train_rows))
    accuracy = np.mean((q > 0.5) == ds.read("labels", train_rows))
    assert accuracy >= 0.97


def test_learns_and_generalizes_to_held_out_objects(trained_pj):
    _, out = trained_pj
    info = json.loads((out / "config.json").read_text())
    assert info["complete"] and info["dataset"]["num_val"] > 0
    assert info["evaluation"]["accuracy"] > 0.85 and info["evaluation"]["average_precision"] > 0.8
    # every metric the CLI's summary table shows is stored
    assert info["evaluation"]["num_samples"] == info["dataset"]["num_val"]
    assert 0 < info["evaluation"]["precision"] <= 1 and 0 < info["evaluation"]["recall"] <= 1
    curves = json.loads((out / "curves.json").read_text())
    assert len(curves["val"]) == 6 and curves["train"][0]["learning_rate"] == 0.01
    assert curves["train"][-1]["learning_rate"] < 0.01  # staircase decay every 0.5 epoch
    assert curves["val"][-1]["loss"] < curves["val"][0]["loss"]
    assert sorted(p.name for p in (out / "checkpoints").iterdir()) == [
        "epoch-0005.pt",
        "epoch-0006.pt",
    ]


def test_same_seed_same_weight_bytes_and_resume_is_exact(tmp_path, pj_dataset, quick_config):
    config = quick_config.model_copy(
        update={"noise": True, "class_balance": "weights", "epochs": 3}
    )
    train(pj_dataset, config, tmp_path / "a", report=False)
    train(pj_dataset, config, tmp_path / "b", report=False)
    assert _weights(tmp_path / "a") == _weights(tmp_path / "b")

    class Interrupted(Exception):
        pass

    def stop_after_first_epoch(event):
        if event.kind == "epoch" and event.epoch == 0:
            raise Interrupted

    with pytest.raises(Interrupted):
        train(pj_dataset, config, tmp_path / "c", report=False, callback=stop_after_first_epoch)
    with pytest.raises(ModelError, match="training has not finished"):
        load_model(tmp_path / "c")
    events = []
    train(
        pj_dataset,
        config.model_copy(update={"cache_bytes": 0}),
        tmp_path / "c",
        report=False,
        callback=events.append,
    )
    assert events[0].kind == "start" and events[0].info["resumed"] and events[0].epoch == 1
    assert _weights(tmp_path / "c") == _weights(tmp_path / "a")
    other = train(pj_dataset, config.model_copy(update={"seed": 1}), tmp_path / "d", report=False)
    assert _weights(tmp_path / "d") != _weights(tmp_path / "a") and other is not None


def test_output_directory_protection(tmp_path, pj_dataset, quick_config):
    config = quick_config.model_copy(update={"epochs": 1})
    train(pj_dataset, config, tmp_path / "m", report=False)
    with pytest.raises(ModelError, match="already holds a trained model"):
        train(pj_dataset, config, tmp_path / "m", report=False)
    (tmp_path / "m" / "config.json").unlink()  # leaves checkpoints of that run
    with pytest.raises(ModelError, match="other settings"):
        train(pj_dataset, config.model_copy(update={"learning_rate": 0.02}), tmp_path / "m")
    changed = config.model_copy(update={"learning_rate": 0.02, "remove_checkpoints": True})
    train(pj_dataset, changed, tmp_path / "m", resume=False, report=False)
    assert not (tmp_path / "m" / "checkpoints").exists()
    assert load_model(tmp_path / "m").metadata["training"]["learning_rate"] == 0.02


def test_bad_inputs_fail_before_training(tmp_path, pj_dataset, quick_config):
    out = tmp_path / "never"
    with pytest.raises(DatasetError, match=r"\(32, 32, 1\), gqcnn-4.0-pj takes \(96, 96, 1\)"):
        train(pj_dataset, quick_config.model_copy(update={"architecture": "gqcnn-4.0-pj"}), out)
    nan = write_bars(tmp_path / "nan", n=200, nan_rows=150)
    with pytest.raises(DatasetError, match="holds NaN or infinite values"):
        train(nan, quick_config, out)
    single = write_bars(tmp_path / "single", n=100, num_objects=1)
    with pytest.raises(DatasetError, match="needs at least 2 groups"):
        train(single, quick_config, out)
    with pytest.raises(DatasetError, match="holds only label 0"):
        train(pj_dataset, quick_config.model_copy(update={"label_threshold": 1.0}), out)
    test_heaps = write_bars(tmp_path / "test", n=200, metadata={"held_out_objects": True})
    with pytest.raises(DatasetError, match="would leak the test split"):
        train(test_heaps, quick_config, out)
    assert not out.exists()


def test_fine_tuning_with_frozen_convolutions(tmp_path, trained_pj, suction_dataset, pj_dataset):
    base, base_dir = trained_pj
    config = TrainingConfig(
        epochs=1, batch_size=32, init_model=base_dir, freeze_conv=True, learning_rate=0.05
    )
    tuned = train(pj_dataset, config, tmp_path / "tuned", report=False)
    for name, value in tuned.network.state_dict().items():
        same = np.array_equal(value.numpy(), base.network.state_dict()[name].numpy())
        assert same == name.startswith("convs."), name
    assert tuned.config.normalization == base.config.normalization
    with pytest.raises(ModelError, match="differs from the training architecture"):
        train(
            suction_dataset,
            config.model_copy(update={"architecture": "gqcnn-4.0-suction-32"}),
            tmp_path / "x",
        )


def test_suction_training_with_noise_and_balanced_sampling(tmp_path, suction_dataset):
    config = TrainingConfig(
        architecture="gqcnn-4.0-suction-32",
        epochs=3,
        batch_size=32,
        noise=True,
        class_balance="sampling",
    )
    model = train(suction_dataset, config, tmp_path / "s", report=False)
    assert model.config.normalization.pose_inputs == ("grasp_depths", "approach_angles")
    assert model.metadata["final_validation"]["accuracy"] > 0.7


@pytest.mark.slow
def test_gqcnn_2_trains_with_online_noise(tmp_path, pj_dataset):
    """The 18 M-parameter 2.0 network end to end (LRN, noise, 72 MB of weights)."""
    config = TrainingConfig(architecture="gqcnn-2.0", epochs=1, batch_size=64)
    model = train(pj_dataset, config, tmp_path / "v2", report=True)
    assert model.metadata["training"]["architecture"] == "gqcnn-2.0"
    assert (tmp_path / "v2" / "weights.safetensors").stat().st_size > 72e6
    loaded = load_model(tmp_path / "v2")
    assert loaded.config.normalization.num_rows == loaded.metadata["dataset"]["num_train"] == 450
