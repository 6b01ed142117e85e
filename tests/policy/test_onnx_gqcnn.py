"""The torch-free GQ-CNN evaluator: parity with torch on the shipped models, freshness, no torch.

The shipped per-grasp models carry a model.onnx; the ranking and CEM policies score with it
through onnxruntime, and must agree with the torch model they were exported from.
"""

from __future__ import annotations

import json
import logging
import shutil
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from policy_helpers import FIXTURES

import dexnet.policy as P
from dexnet.errors import DepthImageError, ModelError
from dexnet.onnx_gqcnn import ONNX_FILE, OnnxGQCNN, load_onnx_model
from dexnet.shipped_models import DEFAULT_MODELS, models_dir

pytest.importorskip("onnxruntime")

PER_GRASP = [DEFAULT_MODELS["parallel_jaw"], DEFAULT_MODELS["suction"]]
#: Largest |q_onnx - q_torch| allowed (the brief of the ONNX path).
PARITY = 1e-5


def _shipped(name: str):
    path = models_dir() / name
    if not (path / "config.json").is_file():
        pytest.skip(f"shipped model {name} not installed")
    return path


def _torch_model(path):
    learn = pytest.importorskip("dexnet.learn")
    return learn.load_model(path)


@pytest.mark.parametrize("name", PER_GRASP)
def test_shipped_onnx_files_are_fresh(name):
    model = load_onnx_model(_shipped(name))
    assert isinstance(model, OnnxGQCNN), f"{name}/{ONNX_FILE} is missing or stale"


@pytest.mark.parametrize("name", PER_GRASP)
def test_onnx_agrees_with_torch_on_random_thumbnails(name):
    path = _shipped(name)
    onnx_model, torch_model = load_onnx_model(path), _torch_model(path)
    rng = np.random.default_rng(3)
    size = onnx_model.config.input_size
    n = 400
    # a table at 0.7 m, a bar of random width and height across the middle (the jaws close
    # along the middle row), random boxes and noise; the gripper depth near the bar's top
    images = np.full((n, size, size, 1), 0.7, np.float32)
    tops = 0.7 - rng.uniform(0.01, 0.1, n)
    for k in range(n):
        half = rng.integers(1, size // 3)
        images[k, :, size // 2 - half : size // 2 + half] = tops[k]
        r0, c0 = rng.integers(0, size - 4, 2)
        images[k, r0 : r0 + rng.integers(2, 8), c0 : c0 + rng.integers(2, 8)] -= rng.uniform(
            0, 0.05
        )
    images += rng.normal(0, 0.002, images.shape).astype(np.float32)
    depths = (tops + rng.uniform(-0.01, 0.04, n)).astype(np.float32)
    angles = None
    if onnx_model.config.gripper == "suction":
        angles = rng.uniform(0.0, 0.8, n).astype(np.float32)
    q_onnx = onnx_model.predict(images, depths, angles)
    q_torch = torch_model.predict(images, depths, angles)
    assert q_onnx.dtype == np.float64 and q_onnx.shape == (n,)
    # the inputs reach both classes, so the comparison covers the whole output range
    assert (q_torch < 0.1).any() and (q_torch > 0.6).any()
    np.testing.assert_allclose(q_onnx, q_torch, rtol=0, atol=PARITY)
    # the (N, S, S) form and small batches give the same values
    np.testing.assert_array_equal(onnx_model.predict(images[..., 0], depths, angles), q_onnx)
    np.testing.assert_allclose(
        onnx_model.predict(images, depths, angles, batch_size=7), q_onnx, rtol=0, atol=1e-7
    )


def _observation(box_scene):
    folder = FIXTURES / "depth/single_object/primesense"
    if not (folder / "depth_0.npy").is_file():
        return box_scene.observation()
    from dexnet.geometry import CameraIntrinsics
    from dexnet.render.image_files import read_image

    return P.Observation.create(
        read_image(folder / "depth_0.npy"),
        CameraIntrinsics.load(FIXTURES / "calib/primesense.intr"),
        read_image(folder / "segmask_0.png"),
    )


@pytest.mark.parametrize("name", PER_GRASP)
def test_onnx_agrees_with_torch_on_the_planners_thumbnails(name, box_scene):
    """Thumbnails of sampled candidates of a real (or rendered) image, as the policies see."""
    path = _shipped(name)
    onnx_model, torch_model = load_onnx_model(path), _torch_model(path)
    observation = _observation(box_scene)
    kind = onnx_model.config.gripper
    policy = P.load("random", kind=kind, sampler={"num_grasps": 400})
    candidates = policy.sample(observation, np.random.default_rng(0), check_collisions=False)
    assert len(candidates) > 50
    quality = P.GQCNNQuality(onnx_model)
    images = quality.thumbnails(observation, candidates)
    depths = candidates.grasps.depths.astype(np.float32)
    angles = candidates.grasps.approach_angles.astype(np.float32) if kind == "suction" else None
    q_onnx = onnx_model.predict(images, depths, angles)
    q_torch = torch_model.predict(images, depths, angles)
    np.testing.assert_allclose(q_onnx, q_torch, rtol=0, atol=PARITY)
    np.testing.assert_array_equal(quality.score(observation, candidates), np.clip(q_onnx, 0, 1))


def test_inputs_are_checked_like_the_torch_model():
    model = load_onnx_model(_shipped(DEFAULT_MODELS["suction"]))
    images = np.full((3, 32, 32, 1), 0.7, np.float32)
    with pytest.raises(DepthImageError, match=r"\(N, 32, 32, 1\)"):
        model.predict(images[:, :16], np.full(3, 0.7))
    with pytest.raises(ModelError, match="approach_angles"):
        model.predict(images, np.full(3, 0.7))
    with pytest.raises(ModelError, match="3 images"):
        model.predict(images, np.full(2, 0.7), np.zeros(3))
    images[1, 3, 3] = np.nan
    with pytest.raises(DepthImageError, match="1 thumbnails"):
        model.predict(images, np.full(3, 0.7), np.zeros(3))
    pj = load_onnx_model(_shipped(DEFAULT_MODELS["parallel_jaw"]))
    with pytest.raises(ModelError, match="no approach_angles"):
        pj.predict(np.full((1, 32, 32), 0.7), [0.7], [0.1])


def _copy(name, tmp_path):
    target = tmp_path / name
    shutil.copytree(_shipped(name), target, ignore=shutil.ignore_patterns("*.png", "*.csv"))
    return target


def test_a_stale_onnx_file_is_ignored_with_one_note(tmp_path, caplog):
    folder = _copy(DEFAULT_MODELS["parallel_jaw"], tmp_path)
    norm = json.loads((folder / "normalization.json").read_text())
    norm["image_mean"] += 0.001  # what the graph has baked in is now out of date
    (folder / "normalization.json").write_text(json.dumps(norm))
    with caplog.at_level(logging.WARNING, logger="dexnet.onnx_gqcnn"):
        assert load_onnx_model(folder) is None
    notes = [r.getMessage() for r in caplog.records]
    assert len(notes) == 1 and "stale" in notes[0] and "\n" not in notes[0]
    assert "python -m dexnet.learn.export" in notes[0]
    pytest.importorskip("dexnet.learn")
    policy = P.load("cem", folder)
    assert type(policy.quality.model).__name__ == "GQCNN"  # fell back to torch


def test_changed_weights_make_the_file_stale(tmp_path):
    folder = _copy(DEFAULT_MODELS["suction"], tmp_path)
    weights = bytearray((folder / "weights.safetensors").read_bytes())
    weights[-1] ^= 1  # one bit of the last float
    (folder / "weights.safetensors").write_bytes(bytes(weights))
    assert load_onnx_model(folder) is None


def test_without_onnxruntime_or_file_the_torch_model_is_used(tmp_path, monkeypatch):
    folder = _copy(DEFAULT_MODELS["parallel_jaw"], tmp_path)
    monkeypatch.setitem(sys.modules, "onnxruntime", None)  # import fails
    assert load_onnx_model(folder) is None
    monkeypatch.delitem(sys.modules, "onnxruntime")
    assert isinstance(load_onnx_model(folder), OnnxGQCNN)
    (folder / ONNX_FILE).unlink()
    assert load_onnx_model(folder) is None


def test_per_grasp_policies_use_onnx_and_the_dense_policy_torch():
    path = _shipped(DEFAULT_MODELS["parallel_jaw"])
    for name in ("ranking", "cem"):
        assert isinstance(P.load(name, path).quality.model, OnnxGQCNN)
    composite = P.load("composite", [path, _shipped(DEFAULT_MODELS["suction"])])
    assert all(isinstance(m.quality.model, OnnxGQCNN) for m in composite.policies)
    pytest.importorskip("dexnet.learn")
    dense = P.load("fc", _shipped(DEFAULT_MODELS["dense"]))
    assert type(dense.quality.model).__name__ == "GQCNN"


def test_a_cem_plan_on_the_shipped_model_does_not_import_torch(box_scene, tmp_path):
    _shipped(DEFAULT_MODELS["parallel_jaw"])
    np.save(tmp_path / "depth.npy", box_scene.depth)
    np.save(tmp_path / "mask.npy", box_scene.mask)
    box_scene.camera.intrinsics.save(tmp_path / "cam.intr")
    script = textwrap.dedent(
        f"""
        import sys
        import numpy as np
        import dexnet.policy as P
        from dexnet.geometry import CameraIntrinsics

        folder = {str(tmp_path)!r}
        observation = P.Observation.create(
            np.load(folder + "/depth.npy"),
            CameraIntrinsics.load(folder + "/cam.intr"),
            np.load(folder + "/mask.npy"),
        )
        policy = P.load("cem")
        action = policy.plan(observation)
        assert type(policy.quality.model).__name__ == "OnnxGQCNN", policy.quality.model
        assert 0.0 <= action.q <= 1.0
        heavy = ("torch", "onnx", "scipy.spatial", "numpy.ma")  # start-up costs
        heavy = sorted(m for m in heavy if m in sys.modules)
        print("heavy:", heavy)
        """
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "heavy: []" in done.stdout, done.stdout
