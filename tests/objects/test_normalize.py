import numpy as np
import pytest
import trimesh

from dexnet.config import ObjectConfig
from dexnet.objects import make_object, principal_axes
from rigid_helpers import random_rigid


def _covariance(points):
    centered = points - points.mean(axis=0)
    return centered.T @ centered / len(points)


def test_pca_frame_invariants(asymmetric_mesh):
    obj = make_object(asymmetric_mesh, "test/asym")
    v = obj.mesh.vertices
    cov = _covariance(v)
    off_diagonal = cov - np.diag(np.diag(cov))
    assert np.abs(off_diagonal).max() < 1e-12 * np.abs(cov).max() * 1e3
    assert cov[0, 0] >= cov[1, 1] >= cov[2, 2]  # decreasing variance
    centered = v - v.mean(axis=0)
    assert (centered[:, 0] > 0).sum() >= (centered[:, 0] < 0).sum()  # +x toward more vertices
    assert (centered[:, 2] > 0).sum() >= (centered[:, 2] < 0).sum()  # +z toward more vertices
    np.testing.assert_allclose(obj.mesh.bounds.mean(axis=0), 0.0, atol=1e-15)  # COM = bbox center
    np.testing.assert_allclose(obj.center_of_mass, 0.0, atol=1e-15)
    assert obj.mesh.volume == pytest.approx(asymmetric_mesh.volume, rel=1e-12)  # size kept


def test_normalization_is_invariant_to_the_input_pose(asymmetric_mesh, rng):
    reference = make_object(asymmetric_mesh, "a").mesh
    for _ in range(5):
        moved = asymmetric_mesh.copy()
        moved.apply_transform(random_rigid(rng))
        result = make_object(moved, "b").mesh
        # same vertex set: every normalized vertex has a twin in the reference
        d = np.linalg.norm(result.vertices[:, None] - reference.vertices[None], axis=2).min(axis=1)
        assert d.max() < 1e-9


def test_transform_maps_file_coordinates_to_object_frame(asymmetric_mesh, rng):
    moved = asymmetric_mesh.copy()
    moved.apply_transform(random_rigid(rng))
    config = ObjectConfig(rescale="min_extent", rescale_to=0.05)
    obj = make_object(moved, "m", config)
    assert obj.extents.min() == pytest.approx(0.05, rel=1e-12)
    mapped = trimesh.transform_points(moved.vertices * obj.scale, obj.T_obj_file)
    d = np.linalg.norm(mapped[:, None] - obj.mesh.vertices[None], axis=2).min(axis=1)
    assert d.max() < 1e-12
    R = obj.T_obj_file[:3, :3]
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)


@pytest.mark.parametrize(
    ("rule", "measure"),
    [("max_extent", lambda e: e.max()), ("diagonal", lambda e: np.linalg.norm(e))],
)
def test_rescale_rules(asymmetric_mesh, rule, measure):
    obj = make_object(asymmetric_mesh, "m", ObjectConfig(rescale=rule, rescale_to=0.1))
    assert measure(obj.extents) == pytest.approx(0.1, rel=1e-12)


def test_centroid_rule_puts_volume_centroid_at_origin(asymmetric_mesh):
    obj = make_object(asymmetric_mesh, "m", ObjectConfig(center_of_mass="centroid"))
    np.testing.assert_allclose(obj.mesh.center_mass, 0.0, atol=1e-15)
    np.testing.assert_allclose(obj.center_of_mass, 0.0, atol=1e-15)
    bbox = make_object(asymmetric_mesh, "m")
    assert np.linalg.norm(bbox.mesh.center_mass) > 1e-4  # the two rules really differ here


def test_area_weighting_ignores_tessellation(asymmetric_mesh):
    # subdivide one end only: vertex PCA moves, area PCA does not
    mesh = asymmetric_mesh.copy()
    dense = mesh.vertices[mesh.faces].mean(axis=1)[:, 0] > 0.02
    vertices, faces = trimesh.remesh.subdivide(
        mesh.vertices, mesh.faces, face_index=np.flatnonzero(dense)
    )
    for _ in range(2):
        vertices, faces = trimesh.remesh.subdivide(vertices, faces)
    refined = trimesh.Trimesh(vertices, faces)
    R_area = principal_axes(mesh, "area")
    R_area_refined = principal_axes(refined, "area")
    np.testing.assert_allclose(R_area_refined, R_area, atol=1e-9)
    assert np.abs(principal_axes(refined, "vertices") - R_area).max() > 1e-3


def test_principal_axes_is_a_proper_rotation(asymmetric_mesh):
    for weighting in ("vertices", "area"):
        R = principal_axes(asymmetric_mesh, weighting)
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)


def test_frame_none_keeps_coordinates(asymmetric_mesh):
    obj = make_object(asymmetric_mesh, "m", ObjectConfig(frame="none"))
    np.testing.assert_allclose(
        np.sort(obj.mesh.vertices, axis=0), np.sort(asymmetric_mesh.vertices, axis=0)
    )
    np.testing.assert_allclose(obj.center_of_mass, asymmetric_mesh.bounds.mean(axis=0))


def test_mass_properties_of_a_box_are_exact():
    dims = np.array([0.04, 0.03, 0.02])
    obj = make_object(trimesh.creation.box(dims), "box", ObjectConfig(mass=2.0))
    props = obj.mass_properties
    assert not props.approximate
    assert props.volume == pytest.approx(np.prod(dims))
    # principal frame sorts extents decreasing; I = m/12 (b² + c²) about each axis
    e = np.sort(dims)[::-1]
    expected = (
        2.0 / 12 * np.array([e[1] ** 2 + e[2] ** 2, e[0] ** 2 + e[2] ** 2, e[0] ** 2 + e[1] ** 2])
    )
    np.testing.assert_allclose(np.diag(props.inertia), expected, rtol=1e-10)


def test_density_gives_mass_by_volume_after_rescaling_capped_at_mass():
    # a 4 × 3 × 2 cm box of water weighs 24 g; rescaled to a 1 cm min extent, 1/8 of it
    box = trimesh.creation.box([0.04, 0.03, 0.02])
    light = make_object(box, "box", ObjectConfig(density=1000.0, mass=0.25))
    assert light.mass == pytest.approx(0.024, rel=1e-9)
    small = ObjectConfig(density=1000.0, mass=0.25, rescale="min_extent", rescale_to=0.01)
    assert make_object(box, "box", small).mass == pytest.approx(0.003, rel=1e-9)
    # inertia scales with the mass: I = m/12 (b² + c²) about the long axis
    assert light.mass_properties.inertia[0, 0] == pytest.approx(0.024 / 12 * (0.03**2 + 0.02**2))
    capped = make_object(box, "box", ObjectConfig(density=20000.0, mass=0.25))
    assert capped.mass == 0.25  # 0.48 kg by volume, capped
    assert make_object(box, "box", ObjectConfig(mass=0.25)).mass == 0.25  # no density: fixed


def test_density_of_an_open_mesh_uses_its_hull_volume():
    box = trimesh.creation.box([0.04, 0.03, 0.02])
    open_box = trimesh.Trimesh(box.vertices, box.faces[:-2], process=False)  # one face gone
    config = ObjectConfig(density=1000.0, mass=0.25, repair=False)  # repair would close it
    obj = make_object(open_box, "open", config)
    assert obj.mass_properties.approximate
    assert obj.mass == pytest.approx(0.024, rel=1e-9)


def test_rescale_only_shrinks_keeps_small_objects(asymmetric_mesh):
    config = ObjectConfig(rescale="min_extent", rescale_to=0.01, rescale_only_shrinks=True)
    shrunk = make_object(asymmetric_mesh, "m", config)
    assert shrunk.extents.min() == pytest.approx(0.01, rel=1e-12)
    kept = make_object(asymmetric_mesh, "m", config.model_copy(update={"rescale_to": 0.5}))
    assert kept.scale == 1.0
    np.testing.assert_allclose(kept.extents, make_object(asymmetric_mesh, "m").extents)
