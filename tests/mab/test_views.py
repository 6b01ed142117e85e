"""Multi-view renders and the family labels of the shape embedding."""

import numpy as np
import trimesh

from dexnet.config import ObjectConfig
from dexnet.mab.embedding import FAMILIES, family_label
from dexnet.mab.views import NUM_VIEWS, render_views, view_positions
from dexnet.objects import make_object


def test_a_sphere_looks_the_same_from_every_view_of_a_radius():
    r = 0.02
    ball = make_object(trimesh.creation.icosphere(5, r), "ball", ObjectConfig(frame="none"))
    views = render_views(ball, size=33)
    assert views.shape == (NUM_VIEWS, 33, 33)
    # nearness of the center pixel: (ρ + r) / 2ρ with ρ = r√3 the bounding sphere's radius
    expected = (np.sqrt(3) + 1) / (2 * np.sqrt(3))
    np.testing.assert_allclose(views[:, 16, 16], expected, atol=2e-3)
    for group in (views[:25], views[25:]):
        disagree = np.abs(group - group[0]) > 0.05
        assert disagree.mean() < 0.01  # a few rim pixels
    # the disc's radius over the image's half side: tan(asin(r/d)) / tan(asin(ρ/d))
    for view, d in ((views[0], 2 * r * 1), (views[25], 2 * r * 2)):  # R = 2r, then 2R
        rho = r * np.sqrt(3)
        radius = 16.5 * np.tan(np.arcsin(r / d)) / np.tan(np.arcsin(rho / d))
        assert abs((view > 0).sum() - np.pi * radius**2) < 0.12 * np.pi * radius**2


def test_view_grid_covers_the_sphere_once_at_two_radii():
    positions = view_positions(0.1)
    radii = np.linalg.norm(positions, axis=1)
    np.testing.assert_allclose(radii[:25], 0.1)
    np.testing.assert_allclose(radii[25:], 0.2)
    directions = positions[:25] / 0.1
    assert len(np.unique(np.round(directions, 6), axis=0)) == 25
    assert directions[:, 2].max() > 0.9 and directions[:, 2].min() < -0.9


def test_family_labels():
    assert family_label("procedural/union-00042") == FAMILIES.index("union")
    assert family_label("builtin/revolve-03") == FAMILIES.index("revolve")
    assert family_label("pybullet/random_urdfs/001") == -1
