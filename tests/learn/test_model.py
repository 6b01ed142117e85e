import json

import numpy as np
import pytest
from learn_helpers import bar_thumbnails, random_model

from dexnet.errors import DatasetError, DepthImageError
from dexnet.learn import (
    ModelError,
    Normalization,
    compute_normalization,
    export_onnx,
    load_model,
    save_model,
)


def test_predict_shapes_batching_and_determinism():
    model = random_model("gqcnn-4.0-pj-32")
    images, _, _ = bar_thumbnails(np.random.default_rng(0), 70)
    depths = np.full(70, 0.68, np.float32)
    q = model.predict(images[..., None], depths)
    assert q.shape == (70,) and q.dtype == np.float64 and ((q >= 0) & (q <= 1)).all()
    np.testing.assert_allclose(model.predict(images, depths, batch_size=16), q, atol=1e-6)
    np.testing.assert_array_equal(model.predict(images, depths), model.predict(images, depths))


def test_predict_rejects_bad_inputs():
    pj, suction = random_model("gqcnn-4.0-pj-32"), random_model("gqcnn-4.0-suction-32")
    images = np.full((3, 32, 32), 0.7, np.float32)
    with pytest.raises(DepthImageError, match=r"\(N, 32, 32, 1\).*got \(3, 96, 96\)"):
        pj.predict(np.zeros((3, 96, 96), np.float32), np.zeros(3))
    bad = images.copy()
    bad[1, 4, 4] = np.nan
    with pytest.raises(DepthImageError, match="1 thumbnails contain NaN"):
        pj.predict(bad, np.zeros(3))
    with pytest.raises(ModelError, match="2 values for 3 images"):
        pj.predict(images, np.zeros(2))
    with pytest.raises(ModelError, match="suction model: pass approach_angles"):
        suction.predict(images, np.zeros(3))
    with pytest.raises(ModelError, match="parallel-jaw model"):
        pj.predict(images, np.zeros(3), np.zeros(3))
    assert suction.predict(images, np.full(3, 0.68), np.zeros(3)).shape == (3,)


def test_normalization_round_trip_and_statistics(pj_dataset, tmp_path):
    rows = np.arange(0, 600, 3)
    norm = compute_normalization(pj_dataset, rows, ("grasp_depths",))
    images = pj_dataset.read("depth_images", rows).astype(np.float64)
    depths = pj_dataset.read("grasp_depths", rows).astype(np.float64)
    assert np.isclose(norm.image_mean, images.mean(), rtol=1e-9)
    assert np.isclose(norm.image_std, images.std(), rtol=1e-6)
    assert np.allclose([norm.pose_mean[0], norm.pose_std[0]], [depths.mean(), depths.std()])
    restored = Normalization.model_validate_json(norm.model_dump_json())
    assert restored == norm
    normalized = restored.images(images.astype(np.float32))
    assert abs(normalized.mean()) < 1e-4 and abs(normalized.std() - 1) < 1e-4
    back = normalized * np.float32(norm.image_std) + np.float32(norm.image_mean)
    np.testing.assert_allclose(back, images, atol=1e-6)
    constant = Normalization(
        image_mean=0,
        image_std=1,
        pose_mean=(0.5, 0.0),
        pose_std=(0.1, 1.0),
        pose_inputs=("grasp_depths", "approach_angles"),
    )
    np.testing.assert_allclose(constant.poses(np.array([[0.6, 0.2]])), [[1.0, 0.2]], rtol=1e-6)


def test_depth_sub_normalization_is_of_image_minus_gripper_depth(pj_dataset):
    rows = np.arange(0, 600, 3)
    norm = compute_normalization(pj_dataset, rows, ("grasp_depths",), subtract_grasp_depth=True)
    images = pj_dataset.read("depth_images", rows)[..., 0].astype(np.float64)
    depths = pj_dataset.read("grasp_depths", rows).astype(np.float64)
    relative = images - depths[:, None, None]
    assert norm.subtract_grasp_depth
    assert np.isclose(norm.image_mean, relative.mean(), rtol=1e-6)
    assert np.isclose(norm.image_std, relative.std(), rtol=1e-6)
    normalized = norm.images(images, depths)
    assert abs(normalized.mean()) < 1e-3 and abs(normalized.std() - 1) < 1e-3
    with pytest.raises(ValueError, match="gripper depth"):
        norm.images(images)
    # the model config refuses a normalization that does not match the image input
    from dexnet.learn import ModelConfig, get_architecture

    with pytest.raises(ValueError, match="image input"):
        ModelConfig(architecture=get_architecture("gqcnn-4.0-pj-32"), normalization=norm)
    model = random_model("gqcnn-4.0-pj-32-sub")
    thumbs = images[:8].astype(np.float32)
    shifted = model.predict(thumbs + 0.05, depths[:8] + 0.05)
    # moving surface and gripper together only changes the pose-stream input
    assert not np.allclose(shifted, model.predict(thumbs, depths[:8]))
    model.network.pc1.weight.data.zero_()
    np.testing.assert_allclose(
        model.predict(thumbs + 0.05, depths[:8] + 0.05),
        model.predict(thumbs, depths[:8]),
        atol=1e-6,
    )


def test_normalization_of_a_constant_input_and_nan_rows(tmp_path):
    from learn_helpers import write_bars

    ds = write_bars(tmp_path / "nan", n=200, nan_rows=3, gripper="suction")
    with pytest.raises(DatasetError, match=r"'depth_images' holds NaN .* in 3 rows"):
        compute_normalization(ds, np.arange(200), ("grasp_depths", "approach_angles"))
    norm = compute_normalization(ds, np.arange(3, 200), ("grasp_depths", "image_ids"))
    assert norm.pose_std[1] > 1  # image_ids vary; a constant field would give std 1
    norm = compute_normalization(ds, np.arange(3, 200), ("approach_image_angles",))
    assert norm.pose_std == (1.0,) and norm.pose_mean == (0.0,)


def test_save_load_round_trip(tmp_path):
    model = random_model("gqcnn-4.0-suction-32", seed=5)
    save_model(model, tmp_path / "m", {"note": "test"})
    loaded = load_model(tmp_path / "m")
    assert loaded.config == model.config and loaded.metadata["note"] == "test"
    assert loaded.config.crop_size == 96 and loaded.config.pose_inputs[1] == "approach_angles"
    images, _, _ = bar_thumbnails(np.random.default_rng(1), 20)
    args = (images, np.full(20, 0.68), np.linspace(0, 0.5, 20))
    np.testing.assert_array_equal(loaded.predict(*args), model.predict(*args))
    assert sorted(p.name for p in (tmp_path / "m").iterdir()) == [
        "config.json",
        "normalization.json",
        "weights.safetensors",
    ]


def test_load_errors(tmp_path):
    with pytest.raises(ModelError, match=r"no config\.json"):
        load_model(tmp_path)
    model = random_model("gqcnn-4.0-pj-32")
    save_model(model, tmp_path / "m")
    config = json.loads((tmp_path / "m" / "config.json").read_text())
    (tmp_path / "m" / "config.json").write_text(json.dumps({**config, "complete": False}))
    with pytest.raises(ModelError, match="training has not finished"):
        load_model(tmp_path / "m")
    arch = {**config["architecture"], "fc_size": 64}
    (tmp_path / "m" / "config.json").write_text(json.dumps({**config, "architecture": arch}))
    with pytest.raises(ModelError, match="weights do not fit"):
        load_model(tmp_path / "m")


@pytest.mark.parametrize(
    "name",
    [
        "gqcnn-4.0-pj-32",
        "gqcnn-4.0-suction-32",
        "gqcnn-4.0-pj-32-sub",
        "fc-gqcnn-4.0-pj-32-wide-sub",
    ],
)
def test_onnx_export_parity(tmp_path, name):
    ort = pytest.importorskip("onnxruntime")
    pytest.importorskip("onnx")
    model = random_model(name, seed=7)
    path = export_onnx(model, tmp_path / "model.onnx")
    images, _, _ = bar_thumbnails(np.random.default_rng(2), 37)
    poses = np.stack([np.full(37, 0.68), np.linspace(0, 0.5, 37)], 1)[
        :, : model.config.architecture.pose_size
    ]
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    (onnx_q,) = session.run(
        None, {"depth_images": images[..., None], "poses": poses.astype(np.float32)}
    )
    angles = poses[:, 1] if model.config.gripper == "suction" else None
    np.testing.assert_allclose(onnx_q, model.predict(images, poses[:, 0], angles), atol=1e-5)
