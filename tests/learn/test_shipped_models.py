"""The shipped default models load, fit the policies' contract and keep their reports."""

import json
from pathlib import Path

import numpy as np
import pytest

import dexnet.learn as learn
from dexnet.shipped_models import DEFAULT_MODELS, ROLE_GRIPPERS, models_dir

ROOT = Path(__file__).resolve().parents[2] / "models"


@pytest.mark.parametrize(("role", "name"), sorted(DEFAULT_MODELS.items()))
def test_shipped_model_loads_and_predicts(role, name, monkeypatch):
    monkeypatch.delenv("DEXNET_MODELS", raising=False)
    assert models_dir() == ROOT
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
    metrics = json.loads((ROOT / name / "metrics.json").read_text())
    assert metrics  # held-out evaluation written by training
    size = sum(p.stat().st_size for p in (ROOT / name).iterdir())
    assert size < 10e6  # issue 7: each shipped model ≤ 10 MB
