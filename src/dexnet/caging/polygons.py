"""Planar parts and obstacles for caging: validation, convex pieces, mesh silhouettes.

A *part* is a rigid polygon in its own frame with its center of mass (the area centroid,
uniform density) at the origin; a pose ``(x, y, theta)`` rotates it by ``theta`` about the
origin, then translates it by ``(x, y)`` (meters, radians, world frame). *Obstacles* are
polygons fixed in the world frame (a gripper's jaws, a cup, a table).

Penetration depth is exact only between convex polygons, so both are cut into convex pieces:
a constrained Delaunay triangulation (GEOS, through shapely) whose triangles are merged
greedily across shared edges while the union stays convex (Hertel-Mehlhorn; at most four
times the minimum number of pieces). Fewer, larger pieces give larger certified penetration
depths (thesis 6.6, Zhang et al. [188]).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from dexnet.errors import PolygonError

#: Relative area tolerance of the convexity test when merging pieces (area units of the
#: polygon's squared size): unions within this of their hull count as convex.
CONVEX_AREA_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Part:
    """A rigid planar part, center of mass at the origin of its frame.

    Attributes
    ----------
    polygon : shapely Polygon, meters, part frame
    pieces : tuple of (k_i, 2) float64
        Counter-clockwise vertices of convex pieces (:func:`convex_pieces`), part frame.
    radius : float, meters
        Largest distance of a vertex from the center of mass: no point of the part moves more
        than ``radius * |dtheta|`` under a rotation by ``dtheta``.
    offset : (2,) float64, meters
        The input polygon's centroid, subtracted to put the center of mass at the origin.
    name : str
    """

    polygon: Polygon
    pieces: tuple
    radius: float
    offset: np.ndarray
    name: str = "part"

    def placed(self, pose: Sequence[float]) -> Polygon:
        """The part's polygon at ``pose = (x, y, theta)`` in the world frame."""
        return place(self.polygon, pose)


@dataclass(frozen=True)
class Obstacles:
    """Fixed obstacle polygons in the world frame and their convex pieces.

    Attributes
    ----------
    polygons : tuple of shapely Polygon, meters, world frame
    pieces : tuple of (k_i, 2) float64 CCW vertex arrays
    name : str
    """

    polygons: tuple
    pieces: tuple
    name: str = "obstacles"

    @property
    def union(self):
        """All obstacles as one shapely geometry."""
        return shapely.union_all(list(self.polygons))

    def bounds(self) -> tuple[float, float, float, float]:
        """``(min_x, min_y, max_x, max_y)`` of all obstacles, meters."""
        return tuple(float(v) for v in self.union.bounds)


def place(polygon: Polygon, pose: Sequence[float]) -> Polygon:
    """Rotate ``polygon`` about the origin by ``pose[2]`` (radians), then shift by ``pose[:2]``.

    Parameters
    ----------
    polygon : shapely Polygon
        Outline in its own (part) frame, meters.
    pose : (3,) float
        ``(x, y, theta)``: translation in meters and counter-clockwise rotation in radians.

    Returns
    -------
    shapely Polygon
        The placed outline, meters, world frame.
    """
    x, y, theta = (float(v) for v in pose)
    c, s = math.cos(theta), math.sin(theta)
    return shapely.transform(polygon, lambda p: p @ np.array([[c, s], [-s, c]]) + (x, y))


def as_polygon(source, *, what: str = "polygon") -> Polygon:
    """A valid shapely Polygon from a Polygon, an ``(n, 2)`` vertex array, or a file.

    Files: ``.json`` (a list of ``[x, y]`` vertices, or ``{"vertices": [...]}``), ``.wkt``, or
    ``.csv``/``.txt`` (two columns ``x, y``), all in meters.

    Parameters
    ----------
    source : shapely Polygon or MultiPolygon, (n, 2) float, str or Path
        The outline (a MultiPolygon must have exactly one part), vertices in meters, or a
        file.
    what : str
        What the polygon is (``"part l-bracket"``, ``"obstacles[0]"``), for messages.

    Returns
    -------
    shapely Polygon
        Valid, counter-clockwise exterior, in the input's frame, meters.

    Raises
    ------
    PolygonError
        Empty, non-finite, self-intersecting, zero-area, or a multi-part geometry.
    """
    if isinstance(source, (str, Path)):
        source = _read_polygon_file(Path(source))
    if isinstance(source, MultiPolygon):
        if len(source.geoms) != 1:
            raise PolygonError(f"{what}: a single polygon is needed, got {len(source.geoms)} parts")
        source = source.geoms[0]
    if not isinstance(source, Polygon):
        vertices = np.asarray(source, dtype=np.float64)
        if vertices.ndim != 2 or vertices.shape[1] != 2 or len(vertices) < 3:
            raise PolygonError(
                f"{what}: need an (n >= 3, 2) vertex array, got shape {vertices.shape}"
            )
        if not np.isfinite(vertices).all():
            raise PolygonError(f"{what}: empty or non-finite vertices")
        source = Polygon(vertices)
    coords = np.asarray(source.exterior.coords)
    if source.is_empty or not np.isfinite(coords).all():
        raise PolygonError(f"{what}: empty or non-finite vertices")
    if not source.is_valid:
        raise PolygonError(f"{what}: invalid polygon ({shapely.is_valid_reason(source)})")
    if source.area <= 0:
        raise PolygonError(f"{what}: zero area")
    return shapely.orient_polygons(source)


def _read_polygon_file(path: Path):
    if not path.is_file():
        raise PolygonError(f"polygon file {path} does not exist")
    text = path.read_text()
    suffix = path.suffix.lower()
    try:
        if suffix == ".json":
            data = json.loads(text)
            return data["vertices"] if isinstance(data, dict) else data
        if suffix == ".wkt":
            return shapely.from_wkt(text.strip())
        return np.loadtxt(path, delimiter="," if "," in text else None, ndmin=2)
    except (ValueError, KeyError, shapely.errors.GEOSException) as error:
        raise PolygonError(f"polygon file {path}: {error}") from error


def make_part(source, *, name: str = "part") -> Part:
    """A :class:`Part` from any input :func:`as_polygon` accepts, moved so its centroid is 0.

    Parameters
    ----------
    source : shapely Polygon, (n, 2) float, str or Path
        The outline, meters (see :func:`as_polygon`).
    name : str
        Name of the part in messages and reports.

    Returns
    -------
    Part
        Polygon and convex pieces in the part frame (centroid at the origin), with the
        subtracted centroid as ``offset`` (meters, input frame).

    Raises
    ------
    PolygonError
        As :func:`as_polygon`.
    """
    polygon = as_polygon(source, what=f"part {name}")
    offset = np.asarray(polygon.centroid.coords[0])
    polygon = shapely.transform(polygon, lambda p: p - offset)
    radius = float(np.linalg.norm(np.asarray(polygon.exterior.coords), axis=1).max())
    return Part(polygon, tuple(convex_pieces(polygon)), radius, offset, name)


def make_obstacles(sources: Sequence, *, name: str = "obstacles") -> Obstacles:
    """:class:`Obstacles` from polygons (or vertex arrays, or files) in the world frame.

    Parameters
    ----------
    sources : sequence of shapely Polygon, (n, 2) float, str or Path
        At least one outline, meters, world frame (see :func:`as_polygon`).
    name : str
        Name of the obstacle set in messages and reports.

    Returns
    -------
    Obstacles

    Raises
    ------
    PolygonError
        If there is no source or one is unusable.
    """
    if len(sources) == 0:
        raise PolygonError(f"{name}: at least one obstacle polygon is needed")
    polygons = tuple(as_polygon(s, what=f"{name}[{i}]") for i, s in enumerate(sources))
    pieces = tuple(piece for polygon in polygons for piece in convex_pieces(polygon))
    return Obstacles(polygons, pieces, name)


def convex_pieces(polygon: Polygon) -> list[np.ndarray]:
    """Cut a polygon (holes allowed) into convex pieces.

    Returns
    -------
    list of (k_i, 2) float64
        Counter-clockwise vertex arrays (no repeated closing vertex) whose union is the polygon
        and whose interiors are disjoint.
    """
    scale = max(polygon.area, 1e-300)
    if abs(polygon.convex_hull.area - polygon.area) <= CONVEX_AREA_TOLERANCE * scale:
        return [_ccw_vertices(polygon)]
    triangles = list(shapely.constrained_delaunay_triangles(polygon).geoms)
    pieces = [t for t in triangles if t.area > CONVEX_AREA_TOLERANCE * scale]
    merged = True
    while merged:
        merged = False
        for i in range(len(pieces)):
            for j in range(i + 1, len(pieces)):
                shared = pieces[i].intersection(pieces[j])
                if shared.geom_type not in ("LineString", "MultiLineString") or shared.length <= 0:
                    continue
                union = shapely.union_all([pieces[i], pieces[j]])
                if union.geom_type != "Polygon":
                    continue
                if union.convex_hull.area - union.area <= CONVEX_AREA_TOLERANCE * scale:
                    pieces[i] = shapely.simplify(union, 0.0)
                    del pieces[j]
                    merged = True
                    break
            if merged:
                break
    return [_ccw_vertices(p) for p in pieces]


def _ccw_vertices(polygon: Polygon) -> np.ndarray:
    """``(k, 2)`` counter-clockwise vertices of a convex polygon, collinear ones dropped."""
    hull = shapely.orient_polygons(shapely.simplify(polygon.convex_hull, 0.0))
    return np.asarray(hull.exterior.coords, dtype=np.float64)[:-1]


def mesh_silhouette(
    mesh, T_table_obj: np.ndarray | None = None, *, tolerance: float = 5e-4
) -> Polygon:
    """The outline of a mesh seen from above the table: its footprint on the table plane.

    Parameters
    ----------
    mesh : trimesh.Trimesh, meters, object frame
    T_table_obj : (4, 4) float, optional
        Resting pose (e.g. a :class:`~dexnet.objects.StablePose`'s ``T_table_obj``); identity
        when omitted.
    tolerance : float, meters
        The outline is shrunk by half of it, then simplified (Douglas-Peucker) by half of it,
        so it keeps few vertices and never leaves the true footprint.

    Returns
    -------
    shapely Polygon, meters, table frame (x, y), holes kept (a finger may pass through one).
    Inside the true footprint by at most ``tolerance``: a cage certified for it is one for
    the object too (a smaller part has more free space, so never a higher escape energy);
    its centroid, the center of mass caging assumes, moves by at most about as much.
    """
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    if T_table_obj is not None:
        vertices = vertices @ np.asarray(T_table_obj)[:3, :3].T + np.asarray(T_table_obj)[:3, 3]
    triangles = vertices[np.asarray(mesh.faces)][:, :, :2]
    u, v = triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0]
    doubled = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    triangles = triangles[np.abs(doubled) > 1e-14]
    if len(triangles) == 0:
        raise PolygonError("mesh silhouette: every face projects to a segment")
    footprint = shapely.union_all(shapely.polygons(triangles)).buffer(0)
    if isinstance(footprint, MultiPolygon):
        footprint = max(footprint.geoms, key=lambda g: g.area)
    # slivers between projected triangles are not holes: keep holes a finger could enter
    holes = [ring for ring in footprint.interiors if Polygon(ring).area > (4 * tolerance) ** 2]
    footprint = Polygon(footprint.exterior, holes)
    inner = footprint.buffer(-tolerance / 2, join_style="mitre")
    if isinstance(inner, MultiPolygon):
        inner = max(inner.geoms, key=lambda g: g.area)
    if inner.is_empty:
        raise PolygonError(f"mesh silhouette: nothing is left {tolerance / 2} m inside it")
    outline = inner.simplify(tolerance / 2, preserve_topology=True)
    return as_polygon(outline, what="mesh silhouette")
