import json

import numpy as np
import pytest
from learn_helpers import write_bars

from dexnet.errors import DatasetError
from dexnet.learn import evaluate, held_out_indices, write_report


def test_report_files_and_per_object_breakdown(trained_pj, pj_dataset):
    model, out = trained_pj
    for name in (
        "report.md",
        "roc.png",
        "pr.png",
        "reliability.png",
        "curves.png",
        "metrics.json",
        "per_object.csv",
        "normalization.json",
        "weights.safetensors",
    ):
        assert (out / name).is_file(), name
    report = (out / "report.md").read_text()
    assert "| accuracy |" in report and "synthetic/bar-" in report
    metrics = json.loads((out / "metrics.json").read_text())  # strict JSON: no NaN
    assert metrics["split"] == "val"
    val_objects = np.unique(pj_dataset.read("object_ids", held_out_indices(model, pj_dataset)[0]))
    assert [
        row["object_id"] for row in sorted(metrics["per_object"], key=lambda r: r["object_id"])
    ] == val_objects.tolist()
    total = sum(row["num_samples"] for row in metrics["per_object"])
    assert total == metrics["metrics"]["num_samples"]


def test_held_out_rows_and_other_datasets(trained_pj, pj_dataset, tmp_path):
    model, _ = trained_pj
    rows, split = held_out_indices(model, pj_dataset)
    _, val = pj_dataset.split("object", 0.2, 0)
    assert split == "val" and np.array_equal(rows, val)
    train_rows, _ = held_out_indices(model, pj_dataset, "train")
    assert len(train_rows) + len(rows) == len(pj_dataset)
    other = write_bars(tmp_path / "other", n=120, seed=9)
    rows, split = held_out_indices(model, other)
    assert split == "all" and len(rows) == 120
    with pytest.raises(DatasetError, match="not the dataset this model was trained on"):
        held_out_indices(model, other, "val")
    evaluation = evaluate(model, other, rows, split=split)
    assert evaluation.metrics["num_samples"] == 120 and evaluation.metrics["accuracy"] > 0.8
    assert write_report(evaluation, tmp_path / "report").name == "report.md"


def test_evaluate_rejects_a_mismatched_dataset(trained_pj, suction_dataset):
    model, _ = trained_pj
    with pytest.raises(DatasetError, match="suction dataset cannot train"):
        evaluate(model, suction_dataset)


def test_stored_labels_override_the_models_training_threshold(trained_pj, pj_dataset, monkeypatch):
    from dexnet.errors import ConfigError

    model, _ = trained_pj
    rows = np.arange(100)
    stored = pj_dataset.read("labels", rows)
    metrics = pj_dataset.read("metrics", rows)
    threshold = float(np.median(metrics[metrics > 0]))  # the bars' metrics: 0 or this; none above
    training = {**model.metadata.get("training", {}), "label_threshold": threshold}
    monkeypatch.setitem(model.metadata, "training", training)
    relabelled = evaluate(model, pj_dataset, rows)  # the model's own training labels
    assert relabelled.metrics["positive_fraction"] == pytest.approx(np.mean(metrics > threshold))
    kept = evaluate(model, pj_dataset, rows, stored_labels=True)
    assert kept.metrics["positive_fraction"] == pytest.approx(stored.mean())
    assert kept.metrics["positive_fraction"] != relabelled.metrics["positive_fraction"]
    with pytest.raises(ConfigError, match="stored_labels"):
        evaluate(model, pj_dataset, rows, label_threshold=0.1, stored_labels=True)
