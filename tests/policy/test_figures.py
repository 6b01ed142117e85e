"""Plan figures: a depth colorbar in meters and a legend for the chosen vs other grasps."""

from __future__ import annotations

import dataclasses

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from policy_helpers import GeometricTestModel

import dexnet.policy as P
from dexnet.viz.plans import (
    CHOSEN_COLOR,
    depth_colors,
    depth_range,
    plan_figure,
    save_plan_figure,
)


@pytest.fixture(scope="module")
def box_action(box_scene):
    return P.load("ranking", GeometricTestModel()).plan(box_scene.observation())


def _colorbar_axes(figure):
    return next(ax for ax in figure.axes if ax.get_label() == "<colorbar>")


def test_the_colorbar_spans_the_mapped_depths_in_meters(box_scene, box_action):
    figure = plan_figure(box_scene.depth, box_action, box_scene.mask)
    try:
        colorbar = _colorbar_axes(figure)
        assert colorbar.get_ylabel().startswith("depth (m)")
        near, far = depth_range(box_scene.depth, box_scene.mask)
        # the box top is 4 cm above the table, the camera 0.7 m above the table
        assert 0.6 < near < far < 0.75
        np.testing.assert_allclose(colorbar.get_ylim(), (near, far))
    finally:
        plt.close(figure)


def test_depth_colors_use_the_colorbar_range(box_scene):
    near, far = depth_range(box_scene.depth)
    colors = depth_colors(box_scene.depth)
    lut = (matplotlib.colormaps["viridis_r"]([0.0, 1.0])[:, :3] * 255).astype(np.uint8)
    assert (colors[box_scene.depth <= near] == lut[0]).all()
    assert (colors[box_scene.depth >= far] == lut[1]).all()


def test_the_legend_tells_the_chosen_grasp_from_the_others(box_scene, box_action):
    assert len(box_action.top_k) > 1
    figure = plan_figure(box_scene.depth, box_action, box_scene.mask)
    try:
        legend = figure.axes[0].get_legend()
        texts = [t.get_text() for t in legend.get_texts()]
        assert texts[0] == "chosen grasp (jaws)"
        assert texts[1] == f"other top-{len(box_action.top_k)} candidates"
        assert legend.legend_handles[0].get_color() == CHOSEN_COLOR
    finally:
        plt.close(figure)


def test_a_suction_plan_without_alternatives_has_one_legend_entry(box_scene, tmp_path):
    action = P.load("ranking", GeometricTestModel("suction")).plan(box_scene.observation())
    action = dataclasses.replace(action, top_k=())
    figure = plan_figure(box_scene.depth, action)
    try:
        texts = [t.get_text() for t in figure.axes[0].get_legend().get_texts()]
        assert texts == ["chosen grasp (suction point, tick = approach)"]
    finally:
        plt.close(figure)
    save_plan_figure(box_scene.depth, action, tmp_path / "plan.png")
    assert (tmp_path / "plan.png").stat().st_size > 0


@pytest.mark.parametrize("masked", [True, False])
def test_the_zoomed_plan_crops_to_the_mask_or_shows_all_without_one(
    box_scene, box_action, tmp_path, masked
):
    from PIL import Image

    from dexnet.viz.plans import save_zoomed_plan

    observation = box_scene.observation()
    if not masked:
        observation = dataclasses.replace(observation, segmask=None)
    path = tmp_path / "zoom.png"
    save_zoomed_plan(observation, box_action, path, "box")
    width, height = Image.open(path).size
    rows = np.flatnonzero(box_scene.mask.any(axis=1))
    cols = np.flatnonzero(box_scene.mask.any(axis=0))
    crop = (cols[-1] - cols[0] + 1 + 96) / (rows[-1] - rows[0] + 1 + 96)
    aspect = width / height  # the figure keeps the crop's aspect (plus a title strip)
    expected = crop if masked else 640 / 480
    assert aspect == pytest.approx(expected, rel=0.25)
