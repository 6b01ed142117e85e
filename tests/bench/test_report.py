"""Benchmark report pieces: the gripper column and curves that never hide a policy."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

from dexnet.bench import resolve_policies
from dexnet.bench.report import format_table
from dexnet.viz.bench import plot_cumulative


@pytest.fixture
def axes():
    figure, ax = plt.subplots()
    yield ax
    plt.close(figure)


def test_identical_results_are_drawn_apart_and_said_to_be_equal(axes):
    oracle = [True, True, False, True, True, True]
    curves = {"igq": list(oracle), "oracle": oracle, "random": [False, True] * 3, "none": []}
    plot_cumulative(axes, curves)
    lines = axes.get_lines()
    assert len(lines) == 3  # no line for a policy without attempts
    styles = {(line.get_color(), line.get_linestyle(), line.get_marker()) for line in lines}
    assert len(styles) == 3
    by_label = {line.get_label(): line.get_ydata() for line in lines}
    assert set(by_label) == {"oracle", "igq (= oracle)", "random"}
    np.testing.assert_array_equal(by_label["oracle"], np.cumsum(oracle))
    shift = by_label["igq (= oracle)"] - by_label["oracle"]
    assert np.all(shift > 0) and np.allclose(shift, shift[0]) and shift[0] < 0.1  # a nudge
    np.testing.assert_array_equal(by_label["random"], [0, 1, 1, 2, 2, 3])
    legend = [t.get_text() for t in axes.get_legend().get_texts()]
    assert legend == ["igq (= oracle)", "oracle", "random"]  # the oracle is the reference


def test_no_attempts_draw_nothing(axes):
    plot_cumulative(axes, {"oracle": []})
    assert axes.get_lines() == [] and axes.get_legend() is None


def _row(policy, **extra):
    nan = math.nan
    return {"policy": policy, "trials": 2, "physics_success_rate": 0.5, "ci_low": 0.1,
            "ci_high": 0.9, "success_rate": 0.5, "precision": nan, "robust_grasp_rate": 0.5,
            "ap": nan, "planning_time_s": 0.1, "agreement": 1.0, **extra}  # fmt: skip


def test_the_table_names_each_policy_gripper():
    table = format_table([_row("a", gripper="suction"), _row("b")]).splitlines()
    assert table[0].startswith("| Policy | Gripper | Trials |")
    assert table[2].startswith("| a | suction | 2 |")
    assert table[3].startswith("| b | – | 2 |")  # a summary without grippers still renders


def test_bench_policies_say_their_gripper():
    bench, _ = resolve_policies(["random", "random-suction", "composite", "oracle-suction"])
    assert [bp.gripper for bp in bench] == ["parallel jaw", "suction", "composite", "suction"]
