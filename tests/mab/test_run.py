"""The bandit study end to end on a tiny prior: files, resumption, and the curves' meaning."""

import csv
import json

import numpy as np
import pytest

from dexnet.errors import ConfigError
from dexnet.mab.database import PriorDatabaseConfig, build_database
from dexnet.mab.embedding import render_all, train_and_index
from dexnet.mab.objects import prior_keys
from dexnet.mab.run import run_study
from dexnet.mab.similarity import SimilarityTrainConfig
from dexnet.mab.study import BanditStudyConfig


@pytest.mark.slow
def test_tiny_study_writes_curves_and_resumes(tmp_path):
    keys = prior_keys(4)
    labelling = PriorDatabaseConfig()
    db_config = PriorDatabaseConfig(grasps_per_object=30, draws=20)
    report = build_database(tmp_path / "db", keys, db_config, "inline")
    views = render_all(tmp_path / "views", keys, labelling.objects, "inline")
    train_and_index(
        tmp_path / "views", keys, views, 4, SimilarityTrainConfig(steps=2, batch_objects=4), None
    )
    config = BanditStudyConfig(
        candidates=30, truth_draws=60, iterations=60, trials=2, neighbors=2, recorded=6
    )
    sizes = {"dexnet-2": 2, "dexnet-4": 4}
    test, validation = ["builtin/box-01"], ["builtin/extrusion-01"]
    summary = run_study(
        tmp_path / "out",
        config,
        tmp_path / "db",
        sizes,
        tmp_path / "views",
        test,
        validation,
        "inline",
    )
    assert report.built == len(keys) - len(report.failed)
    assert summary["failed"] == {} and summary["objects"] == 1
    assert set(summary["methods"]) == {"uniform", "thompson", "dexnet-2", "dexnet-4"}
    with (tmp_path / "out" / "convergence.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 4 * len(summary["iterations"])
    assert all(0 <= float(r["mean_normalized_pf"]) <= 1 for r in rows)
    assert all(r["ci_low"] == "nan" for r in rows)  # one object: no interval over objects
    assert (tmp_path / "out" / "convergence.png").stat().st_size > 5000
    fitted = json.loads((tmp_path / "out" / "bandwidths.json").read_text())
    assert len(fitted["grid"]) > 10 and fitted["validation"] == validation
    with np.load(tmp_path / "out" / "results" / "builtin__box-01.npz") as data:
        values = data["values"]
        neighbors = json.loads(str(data["neighbors"]))
    assert values.shape == (4, 2, len(summary["iterations"]))
    assert len(neighbors["dexnet-2"]) == 2 and len(neighbors["dexnet-4"]) == 2
    again = run_study(
        tmp_path / "out",
        config,
        tmp_path / "db",
        sizes,
        tmp_path / "views",
        test,
        validation,
        "inline",
    )
    for name, curve in summary["methods"].items():  # reused, not rerun
        assert again["methods"][name]["mean"] == curve["mean"]
    with pytest.raises(ConfigError, match="other config"):
        run_study(
            tmp_path / "out",
            BanditStudyConfig(trials=3),
            tmp_path / "db",
            sizes,
            tmp_path / "views",
            test,
            validation,
            "inline",
        )
