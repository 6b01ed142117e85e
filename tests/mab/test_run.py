"""The bandit study end to end on a tiny prior: files, resumption, and the curves' meaning."""

import csv
import json

import numpy as np
import pytest

from dexnet.errors import ConfigError
from dexnet.mab.database import PriorDatabaseConfig, build_database
from dexnet.mab.embedding import render_all, train_and_index
from dexnet.mab.objects import prior_keys
from dexnet.mab.run import run_sensitivity, run_study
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
    assert fitted["validation"] == validation
    from dexnet.mab.tune import CAPS, SCALES, UPDATES

    assert len(fitted["settings"]) == len(CAPS) * len(SCALES) * len(UPDATES)
    chosen = max(fitted["settings"], key=lambda row: row["log_area"])
    assert (fitted["prior_cap"], fitted["update"]) == (chosen["prior_cap"], chosen["update"])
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
    variants = {
        "bandwidth-x10": {"bandwidth_scale": 10.0},
        "uncertainty-x2": {"uncertainty_scale": 2.0},
    }
    sensitivity = run_sensitivity(tmp_path / "out", tmp_path / "views", "inline", variants=variants)
    assert set(sensitivity) == {"default", *variants}
    assert set(sensitivity["uncertainty-x2"]["methods"]) == {"dexnet-4"}  # no baselines
    same = tmp_path / "out" / "sensitivity" / "bandwidth-x10" / "candidates" / "builtin__box-01.npz"
    assert (
        same.read_bytes() == (tmp_path / "out" / "candidates" / "builtin__box-01.npz").read_bytes()
    )
    with np.load(tmp_path / "out" / "candidates" / "builtin__box-01.npz") as data:
        default_pf = data["successes"].mean()
    noisier = tmp_path / "out" / "sensitivity" / "uncertainty-x2" / "candidates"
    with np.load(noisier / "builtin__box-01.npz") as data:
        assert data["successes"].mean() < default_pf  # twice the perturbation: fewer closures
    with (tmp_path / "out" / "sensitivity.csv").open() as f:
        assert len(list(csv.DictReader(f))) == 3 * len(summary["iterations"])
    assert (tmp_path / "out" / "sensitivity.png").stat().st_size > 5000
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


@pytest.mark.slow
def test_database_and_study_on_ray_give_the_inline_bytes(tmp_path):
    pytest.importorskip("ray")
    keys = prior_keys(3)
    db_config = PriorDatabaseConfig(grasps_per_object=20, draws=10)
    config = BanditStudyConfig(
        candidates=20,
        truth_draws=30,
        iterations=30,
        trials=2,
        neighbors=2,
        recorded=5,
        validation_trials=1,
    )
    outputs = {}
    for executor in ("inline", "ray"):
        root = tmp_path / executor
        build_database(root / "db", keys, db_config, executor, workers=2)
        views = render_all(root / "views", keys, PriorDatabaseConfig().objects, "inline")
        train_and_index(
            root / "views", keys, views, 3, SimilarityTrainConfig(steps=1, batch_objects=3), None
        )
        run_study(
            root / "out",
            config,
            root / "db",
            {"dexnet-3": 3},
            root / "views",
            ["builtin/box-01", "builtin/extrusion-02"],
            ["builtin/extrusion-01"],
            executor,
            workers=2,
        )
        outputs[executor] = root
    for key in keys:
        name = key.replace("/", "__") + ".npz"
        with (
            np.load(outputs["inline"] / "db" / "objects" / name) as a,
            np.load(outputs["ray"] / "db" / "objects" / name) as b,
        ):
            for field in ("successes", "depthmaps", "centers"):
                np.testing.assert_array_equal(a[field], b[field])
    for name in ("builtin__box-01.npz", "builtin__extrusion-02.npz"):
        with (
            np.load(outputs["inline"] / "out" / "results" / name) as a,
            np.load(outputs["ray"] / "out" / "results" / name) as b,
        ):
            np.testing.assert_array_equal(a["values"], b["values"])
