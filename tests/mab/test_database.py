"""Prior databases: labelled, reproducible, resumable, and loud about bad input."""

import json

import numpy as np
import pytest

from dexnet.errors import ConfigError, DexnetError
from dexnet.mab import objects as study
from dexnet.mab.database import (
    PriorDatabase,
    PriorDatabaseConfig,
    build_database,
    refeature_database,
)

SMALL = PriorDatabaseConfig(grasps_per_object=20, draws=10)
KEYS = ["builtin/box-01", "builtin/extrusion-01"]


def test_build_labels_resumes_and_reproduces(tmp_path):
    report = build_database(tmp_path / "a", KEYS + ["builtin/nope-00"], SMALL, "inline")
    assert report.built == 2 and report.reused == 0
    assert "unknown object" in report.failed["builtin/nope-00"]
    db = PriorDatabase(tmp_path / "a")
    assert db.keys() == KEYS and db.config == SMALL
    for key in KEYS:
        labelled = db.load(key)
        assert 10 <= len(labelled) <= 20 and labelled.features.found.all()
        assert ((0 <= labelled.successes) & (labelled.successes <= 10)).all()
        assert labelled.successes.sum() > 0  # some grasps close under the perturbations
    again = build_database(tmp_path / "a", KEYS, SMALL, "inline")
    assert again.built == 0 and again.reused == 2
    build_database(tmp_path / "b", KEYS[::-1], SMALL, "inline")
    for key in KEYS:
        a, b = db.load(key), PriorDatabase(tmp_path / "b").load(key)
        np.testing.assert_array_equal(a.successes, b.successes)
        np.testing.assert_array_equal(a.features.depthmaps, b.features.depthmaps)
    with pytest.raises(ConfigError, match="another config"):
        build_database(tmp_path / "a", KEYS, PriorDatabaseConfig(draws=11), "inline")


def test_corrupt_files_and_missing_databases_are_clear_errors(tmp_path):
    build_database(tmp_path, KEYS[:1], SMALL, "inline")
    db = PriorDatabase(tmp_path)
    db.path(KEYS[0]).write_bytes(b"not a zip")
    with pytest.raises(DexnetError, match="delete it"):
        db.load(KEYS[0])
    with pytest.raises(DexnetError, match="not in the prior database"):
        db.load("builtin/box-02")
    with pytest.raises(DexnetError, match="not a prior database"):
        PriorDatabase(tmp_path / "nothing")


def test_study_splits_are_disjoint_and_nested():
    test, validation = set(study.test_keys()), set(study.validation_keys())
    priors = study.prior_keys(10_000)
    assert len(test) == 45 and len(validation) == 40 and len(set(priors)) == 10_000
    assert not test & validation and not (test | validation) & set(priors)
    assert study.prior_keys(1000) == priors[:1000]
    with pytest.raises(ValueError, match="holds 1 to"):
        study.prior_keys(10**6)


def test_refeaturing_equals_a_fresh_build_and_old_databases_read_as_center_of_mass(tmp_path):
    """Features do not enter the grasps or the counts: recomputing them in a new directory
    gives the bytes of a build made with the new projection, and leaves the source as it was."""
    legacy = SMALL.model_copy(update={"projection": "center_of_mass"})
    build_database(tmp_path / "old", KEYS, legacy, "inline")
    raw = json.loads((tmp_path / "old" / "config.json").read_text())
    del raw["projection"]  # as written before the field existed
    (tmp_path / "old" / "config.json").write_text(json.dumps(raw))
    assert PriorDatabase(tmp_path / "old").config.projection == "center_of_mass"
    before = PriorDatabase(tmp_path / "old").load(KEYS[0]).features.depthmaps.copy()
    report = refeature_database(tmp_path / "old", tmp_path / "new", "axis", "inline")
    assert report.built == 2 and not report.failed
    build_database(tmp_path / "fresh", KEYS, SMALL, "inline")
    new, fresh = PriorDatabase(tmp_path / "new"), PriorDatabase(tmp_path / "fresh")
    assert new.config == fresh.config == SMALL
    for key in KEYS:
        a, b = new.load(key), fresh.load(key)
        np.testing.assert_array_equal(a.successes, b.successes)
        np.testing.assert_array_equal(a.centers, b.centers)
        np.testing.assert_array_equal(a.features.depthmaps, b.features.depthmaps)
    old = PriorDatabase(tmp_path / "old").load(KEYS[0]).features.depthmaps
    np.testing.assert_array_equal(old, before)
    assert np.abs(old - new.load(KEYS[0]).features.depthmaps).max() > 1e-4  # it did change
    again = refeature_database(tmp_path / "old", tmp_path / "new", "axis", "inline")
    assert again.built == 0 and again.reused == 2
    with pytest.raises(ConfigError, match="new directory"):
        refeature_database(tmp_path / "old", tmp_path / "old", "axis", "inline")
    with pytest.raises(ValueError, match="projection"):
        PriorDatabaseConfig(projection="sideways")
