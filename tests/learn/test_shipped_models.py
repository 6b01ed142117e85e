"""The shipped default models load, fit the policies' contract, keep their reports, and score
held-out objects as well as when they were pinned.

``data/shipped_model_sample.npz`` (``benchmarks/shipped_model_sample.py``) holds 300 rows per
gripper, 100 positive and 200 negative, of datasets generated as the shipped models' training
sets were (``configs/shipped-*.yaml``) but of 25 objects never used in training (random_urdfs
800-990 and revolve solids). Evaluation is deterministic, so the confusion counts, AP and log
loss of every shipped model on it are pinned: a changed model file, normalization, thumbnail
convention or evaluation path changes them.
"""

import json
import re
from pathlib import Path

import numpy as np
import pytest
from shipped_sample import SAMPLE, evaluate_role, load_sample

import dexnet.learn as learn
from dexnet.config import load_config
from dexnet.data.config import GenerationConfig
from dexnet.objects.splits import heldout_keys
from dexnet.shipped_models import (
    DEFAULT_MODELS,
    ROLE_GRIPPERS,
    default_model_path,
    models_dir,
)

ROOT = Path(__file__).resolve().parents[2] / "models"
CONFIGS = Path(__file__).resolve().parents[2] / "configs"

#: Measured by benchmarks/shipped_model_sample.py on the committed sample:
#: role -> (tp, fp, tn, fn at q >= 0.5, average precision, log loss).
PINNED = {
    "dense": (35, 7, 193, 65, 0.8081648982349869, 0.48869787308993956),
    "heap_parallel_jaw": (90, 105, 95, 10, 0.49383109134972036, 1.2813552996560256),
    "heap_parallel_jaw_2_1": (53, 30, 170, 47, 0.6891556975985923, 0.5530757052186853),
    "heap_suction": (4, 3, 197, 96, 0.4907407284641824, 1.0934285506547265),
    "parallel_jaw": (67, 12, 188, 33, 0.8838992235177526, 0.3204450501669862),
    "suction": (21, 5, 195, 79, 0.7386167627087528, 0.7831221516200673),
}
#: Models trained on single-object thumbnails, like the sample's (the heap models learned
#: heap rollouts: on single objects they are only asked to rank better than chance).
SINGLE_OBJECT_ROLES = ("parallel_jaw", "suction", "dense")


@pytest.fixture(autouse=True)
def _shipped_models(monkeypatch):
    monkeypatch.delenv("DEXNET_MODELS", raising=False)


@pytest.fixture(scope="module")
def sample_root(tmp_path_factory):
    return tmp_path_factory.mktemp("shipped-sample")


@pytest.mark.parametrize(("role", "name"), sorted(DEFAULT_MODELS.items()))
def test_shipped_model_loads_and_predicts(role, name):
    assert models_dir() == ROOT and default_model_path(role) == ROOT / name
    model = learn.load_model(ROOT / name)
    gripper = ROLE_GRIPPERS[role]
    assert model.config.gripper == gripper and model.config.input_size == 32
    if role == "dense":  # exact and one pass per angle in the fully-convolutional policy
        arch = model.config.architecture
        assert arch.padding == "valid" and arch.image_input == "depth"
    images = np.full((4, 32, 32, 1), 0.6, np.float32)
    angles = np.zeros(4, np.float32) if gripper == "suction" else None
    q = model.predict(images, np.full(4, 0.6, np.float32), angles)
    assert q.shape == (4,) and np.all((q >= 0) & (q <= 1))
    size = sum(p.stat().st_size for p in (ROOT / name).iterdir())
    assert size < 10e6  # issue 7: each shipped model ≤ 10 MB


def test_the_sample_holds_only_objects_the_models_never_trained_on():
    assert SAMPLE.stat().st_size < 1e6
    heldout = set(heldout_keys("pybullet")) | set(heldout_keys("builtin"))
    for config, gripper in (
        ("shipped-pj.yaml", "parallel_jaw"),
        ("shipped-suction.yaml", "suction"),
    ):
        training = set(load_config(CONFIGS / config, GenerationConfig).database.keys)
        rows = load_sample(gripper)
        used = {str(rows["object_keys"][i]) for i in np.unique(rows["object_ids"])}
        assert len(used) >= 20 and used <= heldout and not used & training
        assert rows["depth_images"].shape == (300, 32, 32, 1)
        assert 0.4 < np.median(rows["depth_images"]) < 0.8  # meters: a table 0.5-0.7 m away
        assert rows["labels"].sum() == 100


@pytest.mark.parametrize("role", sorted(DEFAULT_MODELS))
def test_shipped_model_scores_the_held_out_sample_as_pinned(role, sample_root):
    m = evaluate_role(role, SAMPLE, sample_root).metrics
    tp, fp, tn, fn, ap, log_loss = PINNED[role]
    assert (m["tp"], m["fp"], m["tn"], m["fn"]) == (tp, fp, tn, fn)
    # label-changing neighbours in score order are >= 2e-7 apart: float noise cannot swap them
    assert m["average_precision"] == pytest.approx(ap, abs=1e-6)
    assert m["log_loss"] == pytest.approx(log_loss, rel=1e-5)
    base = m["positive_fraction"]
    assert base == pytest.approx(1 / 3)
    if role in SINGLE_OBJECT_ROLES:  # novel objects, yet far better than chance
        assert m["accuracy"] > 1 - base  # beats always answering "fails"
        assert m["average_precision"] > 2 * base and m["roc_auc"] > 0.85
    else:
        assert m["average_precision"] > base + 0.05 and m["roc_auc"] > 0.6


def test_the_onnx_planning_path_scores_the_sample_as_torch_does():
    """Policies score with model.onnx: its decisions on held-out rows are the torch model's."""
    pytest.importorskip("onnxruntime")
    from dexnet.onnx_gqcnn import load_onnx_model

    for role in ("parallel_jaw", "suction"):
        onnx_model = load_onnx_model(default_model_path(role))
        assert onnx_model is not None, f"{role}: model.onnx missing or stale"
        rows = load_sample(ROLE_GRIPPERS[role])
        angles = rows.get("approach_angles")
        q = onnx_model.predict(rows["depth_images"], rows["grasp_depths"], angles)
        tp, fp = PINNED[role][:2]
        positive = q >= 0.5
        assert (
            np.sum(positive & (rows["labels"] == 1)),
            np.sum(positive & (rows["labels"] == 0)),
        ) == (
            tp,
            fp,
        )


def _report_value(text: str, name: str) -> float:
    return float(re.search(rf"^\| {name} \| ([0-9.]+) \|$", text, re.MULTILINE).group(1))


@pytest.mark.parametrize("name", sorted(DEFAULT_MODELS.values()))
def test_report_config_and_metrics_agree(name):
    """report.md, config.json and metrics.json state one evaluation of the model."""
    folder = ROOT / name
    metrics = json.loads((folder / "metrics.json").read_text())["metrics"]
    config = json.loads((folder / "config.json").read_text())
    report = (folder / "report.md").read_text()
    for key, value in config["evaluation"].items():
        assert metrics[key] == pytest.approx(value, rel=1e-12), key
    assert metrics["num_samples"] == config["dataset"]["num_val"]
    assert metrics["tp"] + metrics["fp"] + metrics["tn"] + metrics["fn"] == metrics["num_samples"]
    assert metrics["accuracy"] == pytest.approx(
        (metrics["tp"] + metrics["tn"]) / metrics["num_samples"], rel=1e-12
    )
    for key, label in (("accuracy", "accuracy"), ("average_precision", "average precision")):
        assert _report_value(report, label) == round(metrics[key], 4)
    confusion = f"TP {metrics['tp']}, FP {metrics['fp']}, TN {metrics['tn']}, FN {metrics['fn']}"
    assert confusion in report
    assert 0.5 < metrics["roc_auc"] and metrics["average_precision"] > metrics["positive_fraction"]
