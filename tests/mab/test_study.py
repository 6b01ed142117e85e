"""Bandwidth selection, retrieval metrics and the study's trial runner."""

import dataclasses

import numpy as np
import pytest
from scipy import stats

import dexnet.objects
from dexnet.grippers import ParallelJawGripper
from dexnet.mab.bandit import BetaBelief
from dexnet.mab.database import PriorDatabase, PriorDatabaseConfig, build_database, label_object
from dexnet.mab.fit import beta_binomial_loglik, select_bandwidths
from dexnet.mab.kernel import KernelBandwidths, grasp_kernel
from dexnet.mab.similarity import ShapeIndex, retrieval_metrics
from dexnet.mab.study import (
    BanditStudyConfig,
    ObjectPrior,
    normalized_quality,
    record_iterations,
    run_methods,
)

SMALL = PriorDatabaseConfig(grasps_per_object=40, draws=20)


def test_beta_binomial_loglik_is_scipys():
    z, n = np.array([0, 3, 20]), 20
    alpha, beta = np.array([1.0, 2.5, 7.0]), np.array([1.0, 4.0, 0.5])
    np.testing.assert_allclose(
        beta_binomial_loglik(z, n, alpha, beta),
        stats.betabinom.logpmf(z, n, alpha, beta),
        rtol=1e-10,
    )


def test_retrieval_metrics_by_hand():
    """1-D points A=0, B=1, A=2, B=3: every nearest neighbor is of the other class."""
    scores = retrieval_metrics(np.array([[0.0], [1.0], [2.0], [3.0]]), ["a", "b", "a", "b"])
    assert scores["nearest_neighbor"] == 0.0 and scores["first_tier"] == 0.0
    assert scores["second_tier"] == pytest.approx(0.5)
    assert scores["dcg"] == pytest.approx((2 + 2 / np.log2(3)) / 4)
    assert scores["e_measure"] == pytest.approx(2 * (1 / 32) / (1 + 1 / 32))
    perfect = retrieval_metrics(np.array([[0.0], [0.1], [5.0], [5.1]]), [0, 0, 1, 1])
    assert all(v == pytest.approx(1.0) for k, v in perfect.items() if k != "e_measure")


@pytest.fixture(scope="module")
def database(tmp_path_factory):
    root = tmp_path_factory.mktemp("priors")
    build_database(root, ["builtin/box-01", "builtin/extrusion-01"], SMALL, "inline")
    db = PriorDatabase(root)
    index = ShapeIndex.fit(db.keys(), np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])[:2], 2)
    return db, index


def test_bandwidths_that_tell_grasps_apart_win_on_a_relabelled_copy(database):
    """A validation object whose neighbor is itself (other grasps, other draws) prefers an
    informative kernel to a constant one."""
    db, index = database
    copy = label_object(
        "builtin/box-01", PriorDatabaseConfig(grasps_per_object=40, draws=20, seed=5)
    )
    copy = dataclasses.replace(copy, key="validation/box-01-copy")
    psi = index.vectors[index.keys.index("builtin/box-01")]
    fit = select_bandwidths([copy], db, index, psi[None], neighbors=1)
    constant = [
        ll for bw, ll in fit.table if bw.moment_arm == 0 and bw.gradient_peak == 0 and bw.tilt == 0
    ]
    best = max(ll for _, ll in fit.table)
    assert fit.best.moment_arm > 0 or fit.best.gradient_peak > 0 or fit.best.tilt > 0
    assert best > max(constant) + 0.05  # nats per candidate
    assert max(fit.table, key=lambda row: row[1])[0] == fit.best
    capped = select_bandwidths([copy], db, index, psi[None], neighbors=1, prior_cap=5.0)
    assert max(ll for _, ll in capped.table) < best  # 20-draw labels: 5 pseudo-counts is weak


def test_a_prior_that_knows_the_best_arm_reports_it_before_any_pull():
    key = "builtin/box-01"
    candidates = label_object(key, PriorDatabaseConfig(grasps_per_object=30, draws=200))
    truth = candidates.probability
    assert np.ptp(truth) > 0.2
    K = len(candidates)
    alpha, beta = np.ones(K), np.full(K, 50.0)
    alpha[np.argmax(truth)] = 50.0
    obj = dexnet.objects.load(key, SMALL.objects)
    kernel = grasp_kernel(candidates.features, candidates.features, KernelBandwidths())
    config = BanditStudyConfig(iterations=300, recorded=10)

    def trial():
        prior = {"dexnet-oracle": ObjectPrior(BetaBelief(alpha, beta), [])}
        return run_methods(
            candidates, obj, ParallelJawGripper.yumi(), SMALL.uncertainty(), prior, kernel,
            config, trial=0,
        )  # fmt: skip

    results = trial()
    assert set(results) == {"uniform", "thompson", "dexnet-oracle"}
    R = len(record_iterations(300, 10))
    assert all(len(v) == 1 + R for v in results.values())
    assert results["dexnet-oracle"][0] == 1.0  # the prior's own choice is the best arm
    assert all(((0 <= v) & (v <= 1)).all() for v in results.values())
    again = trial()
    for name in results:
        np.testing.assert_array_equal(results[name], again[name])


def test_normalization_and_recorded_iterations():
    np.testing.assert_allclose(normalized_quality(np.array([0.2, 0.8, 0.4]), [2, 1]), [0.5, 1])
    with pytest.raises(ValueError, match="no candidate"):
        normalized_quality(np.zeros(3), [0])
    grid = record_iterations(2000, 60)
    assert grid[0] == 1 and grid[-1] == 2000 and (np.diff(grid) > 0).all()
