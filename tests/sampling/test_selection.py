"""Grasp distance and farthest-point selection."""

from __future__ import annotations

import numpy as np
import pytest

from dexnet.sampling import GraspSelector, grasp_distances


def test_grasp_distance_closed_form():
    centers = np.array([[0.0, 0, 0], [0.003, 0, 0], [0, 0, 0], [0, 0, 0]])
    axes = np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, 1.0, 0], [np.cos(0.1), np.sin(0.1), 0]])
    d = grasp_distances(centers, axes, np.zeros(3), np.array([1.0, 0, 0]), 0.05)
    # the axis sign is irrelevant; perpendicular axes are axis_weight apart
    np.testing.assert_allclose(d, [0.0, 0.003, 0.05, 0.05 * 0.1 / (np.pi / 2)], atol=1e-12)


def random_grasps(rng, k):
    axes = rng.normal(size=(k, 3))
    return rng.uniform(-0.05, 0.05, (k, 3)), axes / np.linalg.norm(axes, axis=1, keepdims=True)


def pairwise(centers, axes, weight):
    pairs = zip(centers, axes, strict=True)
    rows = [grasp_distances(centers, axes, c, a, weight) for c, a in pairs]
    return np.stack(rows)


@pytest.mark.parametrize("order", ["farthest_point", "random_order"])
@pytest.mark.parametrize("min_distance", [0.0, 0.01, 0.03])
def test_selected_grasps_are_separated(rng, min_distance, order):
    centers, axes = random_grasps(rng, 400)
    picked = GraspSelector(centers, axes, min_distance, 0.05, rng, order).select(1000)
    assert len(set(picked)) == len(picked)
    d = pairwise(centers[picked], axes[picked], 0.05)
    assert d[~np.eye(len(picked), dtype=bool)].min() >= min_distance
    # maximal: every candidate left out is within min_distance of a picked one
    rest = np.setdiff1d(np.arange(400), picked)
    if len(rest):
        to_picked = pairwise(centers, axes, 0.05)[np.ix_(rest, picked)]
        assert (to_picked.min(axis=1) < min_distance).all()


def test_farthest_point_spreads_along_a_line(rng):
    x = np.linspace(0, 1, 101)
    centers = np.c_[x, np.zeros(101), np.zeros(101)]
    axes = np.tile([0.0, 0, 1], (101, 1))
    picked = GraspSelector(centers, axes, 0.0, 0.05, rng).select(3)
    ends = {picked[1], picked[2]}
    # after any start, the next two picks are the far end and then the other end or middle
    assert 0 in ends or 100 in ends
    assert centers[picked, 0].max() - centers[picked, 0].min() >= 0.5


def test_random_order_keeps_the_given_order(rng):
    centers, axes = random_grasps(rng, 50)
    picked = GraspSelector(centers, axes, 0.0, 0.05, rng, "random_order").select(10)
    assert picked == list(range(10))
    with pytest.raises(ValueError, match="order"):
        GraspSelector(centers, axes, 0.0, 0.05, rng, "nearest")


@pytest.mark.parametrize("order", ["farthest_point", "random_order"])
def test_peek_matches_propose_after_rejections(rng, order):
    centers, axes = random_grasps(rng, 60)
    s = GraspSelector(centers, axes, 0.03, 0.05, rng, order)
    for _ in range(4):
        upcoming = s.peek(7)
        assert len(upcoming) == 7
        for i in upcoming[:3]:
            assert s.propose() == i
            s.reject()
        assert s.propose() == upcoming[3]
        s.accept()
    while (i := s.propose()) is not None:  # drain: peek and propose agree on the end too
        s.accept()
    assert s.peek(5) == []


def test_rejected_candidates_do_not_repel(rng):
    centers = np.array([[0.0, 0, 0], [0.001, 0, 0], [1.0, 0, 0]])
    axes = np.tile([1.0, 0, 0], (3, 1))
    s = GraspSelector(centers, axes, 0.0025, 0.05, np.random.default_rng(0))
    order = []
    while (i := s.propose()) is not None:
        order.append(i)
        if i == 2:
            s.reject()
        else:
            s.accept()
    # 0 and 1 are 1 mm apart: only one of them is accepted; 2 is rejected
    assert sorted(s.accepted) in ([0], [1]) and 2 in order


def test_seeded_and_protocol_errors():
    centers, axes = random_grasps(np.random.default_rng(1), 30)
    a = GraspSelector(centers, axes, 0.0, 0.05, np.random.default_rng(5)).select(10)
    b = GraspSelector(centers, axes, 0.0, 0.05, np.random.default_rng(5)).select(10)
    assert a == b
    firsts = {GraspSelector(centers, axes, 0, 0.05, np.random.default_rng(s)).select(1)[0]
              for s in range(20)}  # fmt: skip
    assert len(firsts) > 5
    s = GraspSelector(centers, axes, 0.0, 0.05, np.random.default_rng(5))
    with pytest.raises(RuntimeError):
        s.accept()
    s.propose()
    with pytest.raises(RuntimeError):
        s.propose()
    empty = GraspSelector(np.zeros((0, 3)), np.zeros((0, 3)), 0.0, 0.05,
                                  np.random.default_rng(0))  # fmt: skip
    assert empty.select(5) == [] and empty.peek(3) == []
    assert empty.propose() is None
