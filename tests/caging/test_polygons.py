"""Part and obstacle polygons: convex pieces, inputs, silhouettes, errors."""

import json

import numpy as np
import pytest
import shapely
import trimesh
from shapely.geometry import Polygon, box

from dexnet.caging.parts import PART_NAMES, named_part
from dexnet.caging.polygons import as_polygon, convex_pieces, make_part, mesh_silhouette
from dexnet.errors import PolygonError, UnknownNameError


@pytest.mark.parametrize("name", PART_NAMES)
def test_convex_pieces_tile_the_part(name):
    part = named_part(name)
    pieces = [Polygon(p) for p in part.pieces]
    for piece in pieces:
        assert piece.convex_hull.area == pytest.approx(piece.area, rel=1e-9)
    assert sum(p.area for p in pieces) == pytest.approx(part.polygon.area, rel=1e-9)
    assert shapely.union_all(pieces).symmetric_difference(part.polygon).area < 1e-12


def test_merging_leaves_few_pieces():
    assert len(convex_pieces(box(0, 0, 1, 1))) == 1
    assert len(named_part("l-bracket").pieces) == 2
    assert len(named_part("cross").pieces) <= 5


def test_make_part_centres_the_centroid_and_measures_radius():
    part = make_part(box(0.1, 0.2, 0.14, 0.22))
    assert np.allclose(part.offset, [0.12, 0.21])
    assert np.allclose(part.polygon.centroid.coords[0], [0, 0], atol=1e-15)
    assert part.radius == pytest.approx(np.hypot(0.02, 0.01))


def test_polygon_files(tmp_path):
    vertices = [[0, 0], [0.03, 0], [0.0, 0.02]]
    (tmp_path / "p.json").write_text(json.dumps({"vertices": vertices}))
    (tmp_path / "p.csv").write_text("\n".join(f"{x},{y}" for x, y in vertices))
    (tmp_path / "p.wkt").write_text(Polygon(vertices).wkt)
    areas = [as_polygon(tmp_path / f"p.{ext}").area for ext in ("json", "csv", "wkt")]
    assert areas == pytest.approx([0.0003] * 3)


def test_bad_polygons_raise():
    with pytest.raises(PolygonError, match="invalid"):
        as_polygon([(0, 0), (1, 1), (1, 0), (0, 1)])  # bow tie
    with pytest.raises(PolygonError, match="non-finite"):
        as_polygon([(0, 0), (np.nan, 1), (1, 0)])
    with pytest.raises(PolygonError, match="does not exist"):
        as_polygon("/nonexistent/part.json")
    with pytest.raises(UnknownNameError, match="l-bracket"):
        named_part("banana")


def test_box_silhouette_in_a_resting_pose():
    """A 40 x 20 mm footprint, shrunk by 0.25 mm on each side (tolerance 0.5 mm)."""
    mesh = trimesh.creation.box(extents=(0.04, 0.02, 0.01))
    outline = mesh_silhouette(mesh)
    assert outline.area == pytest.approx(0.0395 * 0.0195, rel=1e-6)
    turn = trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0])
    assert mesh_silhouette(mesh, turn).area == pytest.approx(0.0395 * 0.0095, rel=1e-6)


def test_silhouette_stays_inside_the_footprint_and_keeps_holes():
    """A ring with a notch: simplification never fills the notch or the hole."""
    ring = trimesh.creation.annulus(r_min=0.01, r_max=0.02, height=0.005, sections=64)
    notch = trimesh.creation.box(extents=(0.002, 0.02, 0.01))
    notch.apply_translation((0.02, 0.0, 0.0))
    mesh = ring.difference(notch)
    footprint = shapely.union_all(
        shapely.polygons(np.asarray(mesh.vertices)[np.asarray(mesh.faces)][:, :, :2])
    ).buffer(0)
    outline = mesh_silhouette(mesh, tolerance=0.001)
    assert outline.difference(footprint).area < 1e-12
    assert len(outline.interiors) == 1
