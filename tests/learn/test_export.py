"""model.onnx in a model directory: digests of its source, parity, written by ``dexnet train``."""

import sys

import numpy as np
import pytest
import typer
from learn_helpers import bar_thumbnails, random_model
from typer.testing import CliRunner

from dexnet.commands.learn import train_command
from dexnet.errors import DexnetError
from dexnet.learn import load_model, save_model
from dexnet.learn.export import export_model_dir, main

ort = pytest.importorskip("onnxruntime")
pytest.importorskip("onnx")

from dexnet.onnx_gqcnn import (  # noqa: E402  (after the skips)
    NORMALIZATION_KEY,
    ONNX_FILE,
    WEIGHTS_KEY,
    OnnxGQCNN,
    load_onnx_model,
    source_digests,
)


@pytest.mark.parametrize("name", ["gqcnn-4.0-suction-32", "fc-gqcnn-4.0-pj-32-wide-sub"])
def test_export_model_dir_records_the_source_digests(tmp_path, name):
    model = random_model(name, seed=4)
    save_model(model, tmp_path / "m")
    path = export_model_dir(tmp_path / "m")
    assert path == tmp_path / "m" / ONNX_FILE
    meta = ort.InferenceSession(str(path)).get_modelmeta().custom_metadata_map
    digests = source_digests(tmp_path / "m")
    assert meta[WEIGHTS_KEY] == digests[WEIGHTS_KEY] and len(digests[WEIGHTS_KEY]) == 64
    assert meta[NORMALIZATION_KEY] == digests[NORMALIZATION_KEY]
    onnx_model = load_onnx_model(tmp_path / "m")
    assert isinstance(onnx_model, OnnxGQCNN)
    assert onnx_model.config.name == name and onnx_model.config.gripper == model.config.gripper
    images, _, _ = bar_thumbnails(np.random.default_rng(1), 50)
    depths = np.linspace(0.66, 0.70, 50)
    angles = np.linspace(0, 0.6, 50) if model.config.gripper == "suction" else None
    np.testing.assert_allclose(
        onnx_model.predict(images, depths, angles),
        load_model(tmp_path / "m").predict(images, depths, angles),
        rtol=0,
        atol=1e-5,
    )
    # saving other weights into the directory makes the file stale
    save_model(random_model(name, seed=5), tmp_path / "m")
    assert load_onnx_model(tmp_path / "m") is None
    main([str(tmp_path / "m")])  # python -m dexnet.learn.export rewrites it
    assert isinstance(load_onnx_model(tmp_path / "m"), OnnxGQCNN)


def test_export_without_the_onnx_package_says_how_to_install_it(tmp_path, monkeypatch):
    save_model(random_model("gqcnn-4.0-pj-32"), tmp_path / "m")
    monkeypatch.setitem(sys.modules, "onnx", None)
    with pytest.raises(DexnetError, match="pip install onnx"):
        export_model_dir(tmp_path / "m")
    assert not (tmp_path / "m" / ONNX_FILE).exists()


def test_train_command_writes_a_fresh_model_onnx(tmp_path, pj_dataset):
    app = typer.Typer()
    app.command("train")(train_command)

    @app.callback()
    def root() -> None:
        """Test root."""

    out = tmp_path / "model"
    result = CliRunner().invoke(
        app,
        ["train", str(pj_dataset.root), "--out", str(out), "--epochs", "1", "--no-report"],
    )
    assert result.exit_code == 0, result.output
    assert "model.onnx" in result.output
    assert isinstance(load_onnx_model(out), OnnxGQCNN)
