"""Built-in procedural objects: named, watertight meshes in meters that need no download.

Every object is named ``<family>-<NN>`` (``box-00`` ... ``thin-09``) and is rebuilt bit for bit
from its name alone: its parameters come from ``numpy.random.default_rng(seed)`` where ``seed``
is a BLAKE2b hash of the name (never Python's salted ``hash``). Meshes are closed,
consistently outward-wound ``trimesh.Trimesh`` objects in meters, with largest bounding-box
extent in [0.03, 0.25] m, smallest extent at least 0.004 m and at most 4000 faces. They are
not normalized (most are centered, revolutions and extrusions start at z = 0); the
normalization layer centers and aligns them.

Families (10 objects each, ``prism`` 25):

- ``box``: cubes, blocks, plates and bars.
- ``cylinder``: cans, discs and rods (64-sided prisms).
- ``prism``: the held-out *Basic* test class of the thesis (7.5.1, 8.4.1): boxes, cubes,
  cans, pucks and regular n-gon prisms, centered; 25 objects like the thesis's set.
- ``revolve``: bottles, vases, hollow bowls, cones/frusta, spools and capsules, from smooth
  profiles revolved with ``trimesh.creation.revolve`` (48 sections).
- ``extrusion``: extruded stars, T and U shapes, gears with a bore, regular n-gons, hex nuts,
  crosses.
- ``union``: exact unions (manifold3d) of 2-4 primitives: hammer, mug, dumbbell, pipe tee,
  mallet, knob, pan, jack.
- ``blob``: star-shaped blobs: a subdivided icosphere (1280 faces) whose vertices are moved
  along their rays by ``exp`` of a few random Fourier terms on the unit sphere, then scaled
  per axis; radial displacement cannot self-intersect or flip a face.
- ``thin``: sheets, washers, thin-walled tubes and rings, bent brackets and channels,
  perforated plates. Flat parts are 4-6 mm thick (the 4 mm smallest-extent rule); bent and
  tubular parts have 1.5-5 mm walls.

Canonical objects, for closed-form tests (meters; ``A_n(R) = n R² sin(2π/n) / 2`` is the
area of the regular n-gon of circumradius R):

- box-00: cube, side 0.05, centered; volume 0.05³.
- box-01: block 0.10 × 0.06 × 0.03, centered; volume 1.8e-4.
- cylinder-00: r 0.02, h 0.10, 64 sides, axis z, centered; volume A_64(0.02) · 0.10.
- cylinder-01: disc r 0.04, h 0.012, 64 sides, centered; volume A_64(0.04) · 0.012.
- revolve-00: cone r 0.03, h 0.08, 48 sides, base on z = 0; volume A_48(0.03) · 0.08 / 3.
- revolve-01: stepped shaft, r 0.03 on z in [0, 0.01], r 0.015 on z in [0.01, 0.05], 48 sides;
  volume A_48(0.03) · 0.01 + A_48(0.015) · 0.04.
- extrusion-00: hexagonal prism, circumradius 0.025, z in [0, 0.04]; volume A_6(0.025) · 0.04.
- extrusion-01: L, legs 0.08 (x) and 0.06 (y), width 0.02, z in [0, 0.03]; volume 7.2e-5.
- union-00: bar 0.10 × 0.02 × 0.02 centered ∪ stem 0.02 × 0.016 × 0.07 on z in [-0.07, 0];
  volume 5.92e-5 (overlap 3.2e-6). Union vertices pass through float32 in manifold3d, so
  volumes of unions match closed forms to ~1e-8 relative, not to round-off.
- blob-00: icosphere, 3 subdivisions, every vertex at radius 0.03; volume 0.9914 · 4/3 π r³.
- blob-01: blob-00's unit icosphere scaled to semi-axes (0.05, 0.03, 0.02); volume is
  blob-00's times 0.05 · 0.03 · 0.02 / 0.03³ = 10/9.
- thin-00: sheet 0.08 × 0.06 × 0.004, centered; volume 1.92e-5.
- thin-01: washer, r 0.008 to 0.015, 64 sides, z in [0, 0.004]; volume
  (A_64(0.015) - A_64(0.008)) · 0.004.
"""

from __future__ import annotations

import functools
import hashlib
from collections.abc import Callable

import numpy as np
import shapely.geometry as sg
import trimesh
from trimesh.transformations import rotation_matrix, translation_matrix

from dexnet.constants import DEGENERATE_AREA_TOL
from dexnet.errors import InvalidMeshError, UnknownNameError

__all__ = ["builtin_description", "builtin_families", "builtin_names", "make_builtin"]

#: Most faces a built-in mesh may have; keeps per-object geometry work (sampling, SDFs) cheap.
MAX_FACES = 4000
#: Allowed range (meters) of the largest bounding-box extent: graspable household objects.
LARGEST_EXTENT_RANGE = (0.03, 0.25)
#: Smallest bounding-box extent (meters); thinner flat parts are not graspable by our jaws.
MIN_SMALLEST_EXTENT = 0.004
#: Sides of the canonical cylinders and washer (their closed-form prism volumes use this n).
CYLINDER_SECTIONS = 64
#: Sections of revolved profiles (48 keeps a 30-point profile under MAX_FACES).
REVOLVE_SECTIONS = 48
#: Sides of cylinders inside unions, of tubes and of holes (unions add up face counts).
PART_SECTIONS = 40

Generator = np.random.Generator
Mesh = trimesh.Trimesh
#: A family generator: ``(rng, index) -> (mesh, one-line description)``.
FamilyFn = Callable[[Generator, int], tuple[Mesh, str]]


# --- small helpers -------------------------------------------------------------------------


def _draw(rng: Generator, low: float, high: float) -> float:
    """Draw a uniform float in [low, high), rounded to 1e-4 so descriptions show it exactly."""
    return round(float(rng.uniform(low, high)), 4)


def _m(value: float) -> str:
    """Format a length in meters for a description."""
    return f"{value:.4f}"


def _seed(name: str) -> int:
    """Stable 64-bit seed of an object name (independent of PYTHONHASHSEED and platform)."""
    return int.from_bytes(hashlib.blake2b(name.encode(), digest_size=8).digest(), "little")


def _regular_polygon(sides: int, radius: float, center=(0.0, 0.0)) -> np.ndarray:
    """Return the (sides, 2) float64 vertices of a regular polygon, counter-clockwise."""
    angles = 2.0 * np.pi * np.arange(sides) / sides
    return np.column_stack((np.cos(angles), np.sin(angles))) * radius + np.asarray(center)


def _extrude(polygon: sg.Polygon, height: float) -> Mesh:
    """Extrude a valid shapely polygon (meters) along +z from z = 0 to ``height``."""
    if not polygon.is_valid or polygon.geom_type != "Polygon":
        raise InvalidMeshError(f"built-in generator made an invalid polygon: {polygon.wkt[:80]}")
    return trimesh.creation.extrude_polygon(polygon, height)


def _annulus(outer: float, inner: float, height: float, sides: int) -> Mesh:
    """Extrude a regular-polygon ring (washer, tube, ring) along +z."""
    ring = sg.Polygon(_regular_polygon(sides, outer), [_regular_polygon(sides, inner)])
    return _extrude(ring, height)


def _cylinder(radius: float, height: float, axis: str = "z", center=(0.0, 0.0, 0.0)) -> Mesh:
    """Return a PART_SECTIONS-sided cylinder along ``axis`` ("x", "y" or "z") at ``center``."""
    direction = {"x": [0, 1, 0], "y": [1, 0, 0], "z": [0, 0, 1]}[axis]
    transform = rotation_matrix(0.0 if axis == "z" else np.pi / 2, direction)
    transform[:3, 3] = center
    return trimesh.creation.cylinder(radius, height, sections=PART_SECTIONS, transform=transform)


def _box(extents, center=(0.0, 0.0, 0.0)) -> Mesh:
    """Return an axis-aligned box of (3,) extents (meters) centered at ``center``."""
    return trimesh.creation.box(extents=extents, transform=translation_matrix(center))


def _dims(rng: Generator, ranges) -> tuple[float, ...]:
    """Draw one length per (low, high) pair in ``ranges``."""
    return tuple(_draw(rng, low, high) for low, high in ranges)


# --- box and cylinder ----------------------------------------------------------------------

#: box kind -> (low, high) per extent (meters); plates and bars are the thin/long cases.
_BOX_RANGES = {
    "block": ((0.04, 0.16), (0.03, 0.10), (0.02, 0.08)),
    "plate": ((0.06, 0.22), (0.04, 0.15), (0.006, 0.02)),
    "bar": ((0.08, 0.25), (0.008, 0.03), (0.008, 0.03)),
}
#: cylinder kind -> ((low, high) radius, (low, high) height) in meters.
_CYLINDER_RANGES = {
    "can": ((0.015, 0.045), (0.05, 0.2)),
    "disc": ((0.02, 0.06), (0.005, 0.02)),
    "rod": ((0.004, 0.012), (0.08, 0.25)),
}


def _make_box(rng: Generator, index: int) -> tuple[Mesh, str]:
    """Cubes, blocks, plates and bars (12 faces each), centered and axis aligned."""
    if index < 2:
        kind, dims = [("cube", (0.05, 0.05, 0.05)), ("block", (0.10, 0.06, 0.03))][index]
    else:
        kind = ("cube", "block", "plate", "bar")[index % 4]
        dims = (_draw(rng, 0.03, 0.09),) * 3 if kind == "cube" else _dims(rng, _BOX_RANGES[kind])
    return _box(dims), f"box {kind} {' x '.join(_m(d) for d in dims)} m"


def _make_cylinder(rng: Generator, index: int) -> tuple[Mesh, str]:
    """Cans, discs and rods: CYLINDER_SECTIONS-sided prisms along z, centered."""
    if index < 2:
        kind, radius, height = [("can", 0.02, 0.10), ("disc", 0.04, 0.012)][index]
    else:
        kind = ("can", "disc", "rod")[index % 3]
        radius, height = _dims(rng, _CYLINDER_RANGES[kind])
    mesh = trimesh.creation.cylinder(radius, height, sections=CYLINDER_SECTIONS)
    return mesh, f"cylinder {kind} r={_m(radius)} m h={_m(height)} m"


# --- prism: the held-out Basic test objects ------------------------------------------------

#: prism kind -> (low, high) per dimension (meters): boxes (3 extents), cylinders (radius,
#: height), n-gon prisms (circumradius, height). Household-sized, none thin: every kind has
#: faces a 15 mm cup can seal on and a width the YuMi jaws can close over in some pose.
_PRISM_RANGES = {
    "box": ((0.05, 0.14), (0.03, 0.09), (0.02, 0.07)),
    "cube": ((0.03, 0.07),),
    "can": ((0.02, 0.045), (0.05, 0.15)),
    "puck": ((0.025, 0.05), (0.02, 0.04)),
    "n-gon prism": ((0.02, 0.045), (0.03, 0.12)),
}


def _make_prism(rng: Generator, index: int) -> tuple[Mesh, str]:
    """Rectangular prisms, cubes, cylinders and regular n-gon prisms (3-8 sides), centered.

    The thesis's *Basic* test class ("prismatic solids, e.g. rectangular prisms, cylinders",
    7.5.1, 8.4.1): held out from training like ``revolve``, new instances of shapes the
    ``box`` and ``cylinder`` families train on.
    """
    kind = tuple(_PRISM_RANGES)[index % len(_PRISM_RANGES)]
    dims = _dims(rng, _PRISM_RANGES[kind])
    if kind == "box":
        return _box(dims), f"prism box {' x '.join(_m(d) for d in dims)} m"
    if kind == "cube":
        return _box(dims * 3), f"prism cube side {_m(dims[0])} m"
    radius, height = dims
    if kind == "n-gon prism":
        sides = int(rng.integers(3, 9))
        mesh = _extrude(sg.Polygon(_regular_polygon(sides, radius)), height)
        mesh.apply_translation((0.0, 0.0, -height / 2))
        return mesh, f"prism {sides}-gon r={_m(radius)} m h={_m(height)} m"
    mesh = trimesh.creation.cylinder(radius, height, sections=CYLINDER_SECTIONS)
    return mesh, f"prism {kind} cylinder r={_m(radius)} m h={_m(height)} m"


# --- revolve: (radius, z) profiles from the axis at the bottom to the axis at the top ------


def _profile(radius: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Stack a revolve profile (n, 2) of (radius, z), snapping round-off radii to the axis."""
    return np.column_stack((np.where(np.abs(radius) < 1e-12, 0.0, radius), z))


def _bottle(rng: Generator) -> tuple[np.ndarray, str]:
    height, body = _draw(rng, 0.12, 0.24), _draw(rng, 0.02, 0.04)
    neck = round(body * _draw(rng, 0.3, 0.5), 4)
    start = height * _draw(rng, 0.5, 0.65)
    stop = start + height * _draw(rng, 0.12, 0.2)
    z = np.concatenate(([0.0, 0.5 * start], np.linspace(start, stop, 14), [height]))
    t = np.clip((z - start) / (stop - start), 0.0, 1.0)
    radius = body + (neck - body) * t * t * (3.0 - 2.0 * t)  # smoothstep shoulder
    profile = np.vstack(([0.0, 0.0], _profile(radius, z), [0.0, height]))
    return profile, f"bottle body r={_m(body)} m neck r={_m(neck)} m h={_m(height)} m"


def _vase(rng: Generator) -> tuple[np.ndarray, str]:
    height, base = _draw(rng, 0.08, 0.22), _draw(rng, 0.02, 0.045)
    amplitudes = rng.uniform(-1.0, 1.0, 3) * np.array([0.25, 0.15, 0.1])  # radius >= 0.5 base
    phases = rng.uniform(0.0, 2.0 * np.pi, 3)
    z = np.linspace(0.0, height, 26)
    waves = np.sin(np.outer(z / height, np.pi * np.arange(1, 4)) + phases) @ amplitudes
    profile = np.vstack(([0.0, 0.0], _profile(base * (1.0 + waves), z), [0.0, height]))
    return profile, f"vase mean r={_m(base)} m h={_m(height)} m"


def _bowl(rng: Generator) -> tuple[np.ndarray, str]:
    """Hollow bowl: outer and inner quarter-ellipses centered on the rim, with a flat foot."""
    rim, height, wall = _dims(rng, ((0.04, 0.09), (0.035, 0.07), (0.004, 0.007)))
    foot = _draw(rng, 0.35, 0.55)  # foot radius / rim radius
    foot_z = height * (1.0 - np.sqrt(1.0 - foot**2))
    inner_depth = height - foot_z - wall  # smaller semi-axes: the inner ellipse nests inside
    outer, inner = np.linspace(np.arcsin(foot), np.pi / 2, 14), np.linspace(np.pi / 2, 0.0, 14)
    profile = np.vstack(
        (
            [0.0, foot_z],
            _profile(rim * np.sin(outer), height - height * np.cos(outer)),
            _profile((rim - wall) * np.sin(inner), height - inner_depth * np.cos(inner)),
        )
    )
    return profile, f"bowl rim r={_m(rim)} m h={_m(height)} m wall={_m(wall)} m"


def _frustum(rng: Generator) -> tuple[np.ndarray, str]:
    height, bottom = _draw(rng, 0.04, 0.15), _draw(rng, 0.02, 0.05)
    top = round(bottom * _draw(rng, 0.0, 0.7), 4)
    top = 0.0 if top < 0.003 else top  # a pointed cone rather than a needle-thin top
    ring = [[top, height]] if top > 0.0 else []
    profile = np.array([[0.0, 0.0], [bottom, 0.0], *ring, [0.0, height]])
    return profile, f"frustum r={_m(bottom)}->{_m(top)} m h={_m(height)} m"


def _spool(rng: Generator) -> tuple[np.ndarray, str]:
    outer, length, flange = _dims(rng, ((0.02, 0.045), (0.04, 0.12), (0.004, 0.01)))
    core = round(outer * _draw(rng, 0.4, 0.7), 4)
    r = [0.0, outer, outer, core, core, outer, outer, 0.0]
    z = [0.0, 0.0, flange, flange, length - flange, length - flange, length, length]
    return np.column_stack((r, z)), f"spool r={_m(outer)} m core r={_m(core)} m l={_m(length)} m"


def _capsule(rng: Generator) -> tuple[np.ndarray, str]:
    radius, length = _draw(rng, 0.01, 0.03), _draw(rng, 0.02, 0.12)
    bottom, top = np.linspace(-np.pi / 2, 0.0, 10), np.linspace(0.0, np.pi / 2, 10)
    profile = np.vstack(
        (
            _profile(radius * np.cos(bottom), radius + radius * np.sin(bottom)),
            _profile(radius * np.cos(top), radius + length + radius * np.sin(top)),
        )
    )
    return profile, f"capsule r={_m(radius)} m straight l={_m(length)} m"


_REVOLVE_KINDS = (_bottle, _vase, _bowl, _frustum, _spool, _capsule)


def _make_revolve(rng: Generator, index: int) -> tuple[Mesh, str]:
    """Solids of revolution about z from (radius, z) profiles that start and end on the axis."""
    if index == 0:
        profile, description = [[0, 0], [0.03, 0], [0, 0.08]], "cone r=0.0300 m h=0.0800 m"
    elif index == 1:
        r, z = [0.0, 0.03, 0.03, 0.015, 0.015, 0.0], [0.0, 0.0, 0.01, 0.01, 0.05, 0.05]
        profile = np.column_stack((r, z))
        description = "stepped shaft r=0.0300 m x 0.0100 m + r=0.0150 m x 0.0400 m"
    else:
        profile, description = _REVOLVE_KINDS[index % len(_REVOLVE_KINDS)](rng)
    mesh = trimesh.creation.revolve(profile, sections=REVOLVE_SECTIONS)
    return mesh, f"revolve {description} ({REVOLVE_SECTIONS} sections)"


# --- extrusion: shapely polygons in the xy plane (meters) ----------------------------------


def _star(rng: Generator) -> tuple[sg.Polygon, str]:
    points, outer = int(rng.integers(5, 9)), _draw(rng, 0.025, 0.06)
    inner = round(outer * _draw(rng, 0.4, 0.65), 4)
    radii = np.where(np.arange(2 * points) % 2 == 0, outer, inner)
    ring = _regular_polygon(2 * points, 1.0) * radii[:, None]
    return sg.Polygon(ring), f"{points}-point star r={_m(inner)}..{_m(outer)} m"


def _tee(rng: Generator) -> tuple[sg.Polygon, str]:
    bar, stem, width = _dims(rng, ((0.05, 0.12), (0.04, 0.1), (0.012, 0.03)))
    top = sg.box(-bar / 2, stem - width, bar / 2, stem)
    upright = sg.box(-width / 2, 0, width / 2, stem)
    return top.union(upright), f"T bar={_m(bar)} m stem={_m(stem)} m width={_m(width)} m"


def _channel(rng: Generator) -> tuple[sg.Polygon, str]:
    span, depth, wall = _dims(rng, ((0.04, 0.1), (0.03, 0.08), (0.006, 0.015)))
    shape = sg.box(0, 0, span, depth).difference(sg.box(wall, wall, span - wall, 2 * depth))
    return shape, f"U span={_m(span)} m depth={_m(depth)} m wall={_m(wall)} m"


def _gear(rng: Generator) -> tuple[sg.Polygon, str]:
    teeth, root = int(rng.integers(8, 17)), _draw(rng, 0.015, 0.045)
    tip = root * (1.0 + _draw(rng, 0.12, 0.25))
    angles = (np.arange(teeth)[:, None] + [0.0, 0.15, 0.45, 0.6]).ravel() * (2 * np.pi / teeth)
    radii = np.tile([root, tip, tip, root], teeth)[:, None]  # trapezoidal teeth
    ring = np.column_stack((np.cos(angles), np.sin(angles))) * radii
    bore = _regular_polygon(PART_SECTIONS, 0.3 * root)
    return sg.Polygon(ring, [bore]), f"gear {teeth} teeth r={_m(root)}..{_m(tip)} m"


def _ngon(rng: Generator) -> tuple[sg.Polygon, str]:
    sides, radius = int(rng.integers(3, 11)), _draw(rng, 0.02, 0.06)
    return sg.Polygon(_regular_polygon(sides, radius)), f"{sides}-gon r={_m(radius)} m"


def _nut(rng: Generator) -> tuple[sg.Polygon, str]:
    radius = _draw(rng, 0.016, 0.035)
    hole = round(radius * _draw(rng, 0.4, 0.6), 4)
    shape = sg.Polygon(_regular_polygon(6, radius), [_regular_polygon(PART_SECTIONS, hole)])
    return shape, f"hex nut r={_m(radius)} m hole r={_m(hole)} m"


def _cross(rng: Generator) -> tuple[sg.Polygon, str]:
    arm, width = _draw(rng, 0.04, 0.12), _draw(rng, 0.01, 0.03)
    across = sg.box(-arm / 2, -width / 2, arm / 2, width / 2)
    down = sg.box(-width / 2, -arm / 2, width / 2, arm / 2)
    return across.union(down), f"cross arm={_m(arm)} m width={_m(width)} m"


#: extrusion kind -> (low, high) extrusion height in meters.
_EXTRUSION_KINDS = {
    _star: (0.01, 0.04),
    _tee: (0.01, 0.04),
    _channel: (0.01, 0.05),
    _gear: (0.006, 0.025),
    _ngon: (0.01, 0.08),
    _nut: (0.006, 0.025),
    _cross: (0.01, 0.04),
}


def _make_extrusion(rng: Generator, index: int) -> tuple[Mesh, str]:
    """Prisms over shapely polygons (some with holes), extruded along +z from z = 0."""
    if index == 0:
        shape, height = sg.Polygon(_regular_polygon(6, 0.025)), 0.04
        description = "hexagon r=0.0250 m"
    elif index == 1:
        shape = sg.Polygon([(0, 0), (0.08, 0), (0.08, 0.02), (0.02, 0.02), (0.02, 0.06), (0, 0.06)])
        height = 0.03
        description = "L legs=0.0800/0.0600 m width=0.0200 m"
    else:
        kind = list(_EXTRUSION_KINDS)[index % len(_EXTRUSION_KINDS)]
        shape, description = kind(rng)
        height = _draw(rng, *_EXTRUSION_KINDS[kind])
    return _extrude(shape, height), f"extrusion {description} h={_m(height)} m"


# --- union: overlapping primitives (no coplanar or tangent faces) joined by manifold3d -----


def _hammer(rng: Generator) -> tuple[list[Mesh], str]:
    grip, length = _draw(rng, 0.006, 0.012), _draw(rng, 0.15, 0.22)
    head = _dims(rng, ((0.06, 0.1), (0.02, 0.035), (0.02, 0.035)))
    handle = _cylinder(grip, length, center=(0, 0, length / 2))
    parts = [handle, _box(head, (0, 0, length - 0.3 * head[2]))]
    return parts, f"hammer handle r={_m(grip)} m l={_m(length)} m head={_m(head[0])} m"


def _mug(rng: Generator) -> tuple[list[Mesh], str]:
    radius, height = _draw(rng, 0.03, 0.045), _draw(rng, 0.07, 0.11)
    loop = height * _draw(rng, 0.25, 0.32)
    tube = loop * _draw(rng, 0.2, 0.3)  # < 0.45 loop: the handle leaves a hole
    transform = rotation_matrix(np.pi / 2, [1, 0, 0])
    transform[:3, 3] = (radius + 0.55 * loop, 0.0, 0.0)
    handle = trimesh.creation.torus(loop, tube, 32, 12, transform=transform)
    return [_cylinder(radius, height), handle], f"mug r={_m(radius)} m h={_m(height)} m"


def _dumbbell(rng: Generator) -> tuple[list[Mesh], str]:
    bar, length, weight = _dims(rng, ((0.006, 0.012), (0.1, 0.2), (0.018, 0.03)))
    balls = [trimesh.creation.icosphere(2, weight) for _ in range(2)]
    for ball, sign in zip(balls, (-1, 1), strict=True):
        ball.apply_translation((0, 0, sign * (length / 2 - 0.5 * weight)))
    return [_cylinder(bar, length), *balls], f"dumbbell bar l={_m(length)} m ball r={_m(weight)} m"


def _tee_pipe(rng: Generator) -> tuple[list[Mesh], str]:
    radius, length, branch = _dims(rng, ((0.01, 0.025), (0.08, 0.16), (0.04, 0.08)))
    thinner = round(radius * _draw(rng, 0.6, 0.85), 4)  # equal radii would touch tangentially
    parts = [_cylinder(radius, length), _cylinder(thinner, branch, "x", (branch / 2, 0, 0))]
    return parts, f"pipe tee r={_m(radius)}/{_m(thinner)} m l={_m(length)}/{_m(branch)} m"


def _mallet(rng: Generator) -> tuple[list[Mesh], str]:
    ranges = ((0.008, 0.014), (0.12, 0.2), (0.02, 0.035), (0.06, 0.1))
    grip, length, head, head_length = _dims(rng, ranges)
    mallet_head = _cylinder(head, head_length, "x", (0, 0, length / 2 - 0.3 * head))
    parts = [_cylinder(grip, length), mallet_head]
    return parts, f"mallet handle l={_m(length)} m head r={_m(head)} m"


def _knob(rng: Generator) -> tuple[list[Mesh], str]:
    ball, stem, length = _dims(rng, ((0.015, 0.025), (0.004, 0.009), (0.03, 0.08)))
    sphere = trimesh.creation.icosphere(2, ball)
    sphere.apply_translation((0, 0, length / 2 + 0.6 * ball))
    return [_cylinder(stem, length), sphere], f"knob ball r={_m(ball)} m stem l={_m(length)} m"


def _pan(rng: Generator) -> tuple[list[Mesh], str]:
    radius, thick = _draw(rng, 0.035, 0.06), _draw(rng, 0.006, 0.015)
    grip = (_draw(rng, 0.05, 0.1), _draw(rng, 0.012, 0.02), round(thick * _draw(rng, 0.5, 0.8), 4))
    handle = _box(grip, (0.8 * radius + grip[0] / 2, 0, 0))
    return [_cylinder(radius, thick), handle], f"pan r={_m(radius)} m handle l={_m(grip[0])} m"


def _jack(rng: Generator) -> tuple[list[Mesh], str]:
    radius, lengths = _draw(rng, 0.006, 0.014), _dims(rng, [(0.05, 0.1)] * 3)
    radii = (radius, 0.85 * radius, 0.7 * radius)  # distinct, so no tangential contact
    parts = [_cylinder(r, ln, axis) for r, ln, axis in zip(radii, lengths, "xyz", strict=True)]
    return parts, f"jack r={_m(radius)} m arms={'/'.join(_m(ln) for ln in lengths)} m"


_UNION_KINDS = (_hammer, _mug, _dumbbell, _tee_pipe, _mallet, _knob, _pan, _jack)


def _make_union(rng: Generator, index: int) -> tuple[Mesh, str]:
    """Exact unions (manifold3d) of 2-4 overlapping primitives."""
    if index == 0:
        parts = [_box((0.10, 0.02, 0.02)), _box((0.02, 0.016, 0.07), (0, 0, -0.035))]
        description = "T bar=0.1000x0.0200x0.0200 m stem=0.0200x0.0160x0.0700 m"
    else:
        parts, description = _UNION_KINDS[index % len(_UNION_KINDS)](rng)
    return trimesh.boolean.union(parts, engine="manifold"), f"union {description}"


# --- blob ----------------------------------------------------------------------------------


def _make_blob(rng: Generator, index: int) -> tuple[Mesh, str]:
    """Star-shaped smooth blobs: icosphere vertices moved along their rays, scaled per axis.

    Each vertex ``u`` (unit) moves to ``u · exp(f(u)) · aspect`` with ``f`` a sum of a few
    random plane waves ``a_k cos(ω_k · u + φ_k)``, |ω_k| in [1, 2.5]. A positive radius per
    ray and a positive diagonal scale keep every face's orientation seen from the origin, so
    the surface stays embedded and outward wound.
    """
    sphere = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
    if index == 0:
        return sphere.apply_scale(0.03), "blob sphere r=0.0300 m (icosphere, 3 subdivisions)"
    if index == 1:
        mesh = Mesh(sphere.vertices * [0.05, 0.03, 0.02], sphere.faces, process=False)
        return mesh, "blob ellipsoid semi-axes 0.0500/0.0300/0.0200 m"
    terms = int(rng.integers(3, 7))
    waves = rng.normal(size=(terms, 3))
    waves *= rng.uniform(1.0, 2.5, (terms, 1)) / np.linalg.norm(waves, axis=1, keepdims=True)
    phases, weights = rng.uniform(0, 2 * np.pi, terms), rng.uniform(-1, 1, terms)
    field = np.cos(sphere.vertices @ waves.T + phases) @ weights
    amplitude = _draw(rng, 0.25, 0.6)
    radius = np.exp(amplitude * field / np.max(np.abs(field)))  # in [e^-0.6, e^0.6]
    aspect = np.array([1.0, _draw(rng, 0.55, 1.0), _draw(rng, 0.45, 1.0)])
    vertices = sphere.vertices * radius[:, None] * aspect
    size = _draw(rng, 0.05, 0.14)
    vertices *= size / np.ptp(vertices, axis=0).max()
    mesh = Mesh(vertices, sphere.faces, process=False)
    return mesh, f"blob {terms} waves amplitude={amplitude} largest extent={_m(size)} m"


# --- thin ----------------------------------------------------------------------------------

#: annular kind -> (low, high) of outer radius, wall, height (meters); washers are flat, so
#: their height obeys MIN_SMALLEST_EXTENT, tubes and rings have thin walls.
_ANNULI = {
    "washer": ((0.015, 0.04), (0.005, 0.012), (0.004, 0.006)),
    "tube": ((0.008, 0.03), (0.0015, 0.003), (0.04, 0.15)),
    "ring": ((0.015, 0.045), (0.002, 0.004), (0.005, 0.015)),
}


def _annular(rng: Generator, kind: str) -> tuple[Mesh, str]:
    outer, wall, height = _dims(rng, _ANNULI[kind])
    mesh = _annulus(outer, outer - wall, height, PART_SECTIONS)
    return mesh, f"{kind} r={_m(outer)} m wall={_m(wall)} m h={_m(height)} m"


def _sheet(rng: Generator) -> tuple[Mesh, str]:
    dims = _dims(rng, ((0.05, 0.22), (0.03, 0.15), (0.004, 0.006)))
    return _box(dims), f"sheet {' x '.join(_m(d) for d in dims)} m"


def _bent(points, thick: float, width: float) -> Mesh:
    """Extrude by ``width`` along z a polyline (k, 2) in xy thickened to ``thick`` meters."""
    outline = sg.LineString(points).buffer(thick / 2, cap_style="flat", join_style="mitre")
    return _extrude(outline, width)


def _bracket(rng: Generator) -> tuple[Mesh, str]:
    legs, angle = _dims(rng, [(0.03, 0.08)] * 2), _draw(rng, 60.0, 150.0)
    thick, width = _draw(rng, 0.002, 0.005), _draw(rng, 0.015, 0.04)
    bend = np.radians(angle)
    points = [(legs[0] * np.cos(bend), legs[0] * np.sin(bend)), (0.0, 0.0), (legs[1], 0.0)]
    mesh = _bent(points, thick, width)
    return mesh, f"bracket {angle} deg legs={_m(legs[0])}/{_m(legs[1])} m t={_m(thick)} m"


def _bent_channel(rng: Generator) -> tuple[Mesh, str]:
    ranges = ((0.03, 0.08), (0.015, 0.05), (0.002, 0.004), (0.02, 0.08))
    span, depth, thick, width = _dims(rng, ranges)
    mesh = _bent([(0, depth), (0, 0), (span, 0), (span, depth)], thick, width)
    return mesh, f"bent channel span={_m(span)} m depth={_m(depth)} m t={_m(thick)} m"


def _perforated(rng: Generator) -> tuple[Mesh, str]:
    length, width, thick = _dims(rng, ((0.06, 0.2), (0.03, 0.1), (0.004, 0.006)))
    holes = int(rng.integers(2, 5))
    radius = min(_draw(rng, 0.003, 0.008), 0.3 * width, 0.3 * length / (holes + 1))
    centers = [(length * (k + 1) / (holes + 1) - length / 2, 0.0) for k in range(holes)]
    rings = [_regular_polygon(PART_SECTIONS // 2, radius, c) for c in centers]
    plate = sg.Polygon(sg.box(-length / 2, -width / 2, length / 2, width / 2).exterior, rings)
    mesh = _extrude(plate, thick)
    return mesh, f"perforated sheet {_m(length)} x {_m(width)} x {_m(thick)} m, {holes} holes"


_THIN_KINDS = (
    _sheet,
    functools.partial(_annular, kind="washer"),
    functools.partial(_annular, kind="tube"),
    functools.partial(_annular, kind="ring"),
    _bracket,
    _perforated,
    _bent_channel,
)


def _make_thin(rng: Generator, index: int) -> tuple[Mesh, str]:
    """Thin parts: sheets, washers, tubes, rings, bent brackets and channels, perforated plates."""
    if index == 0:
        return _box((0.08, 0.06, 0.004)), "thin sheet 0.0800 x 0.0600 x 0.0040 m"
    if index == 1:
        mesh = _annulus(0.015, 0.008, 0.004, CYLINDER_SECTIONS)
        return mesh, f"thin washer r=0.0080..0.0150 m t=0.0040 m ({CYLINDER_SECTIONS} sides)"
    mesh, description = _THIN_KINDS[index % len(_THIN_KINDS)](rng)
    return mesh, f"thin {description}"


#: family -> (generator, number of objects); names are ``<family>-00`` ... ``<family>-<count-1>``.
_FAMILIES: dict[str, tuple[FamilyFn, int]] = {
    "blob": (_make_blob, 10),
    "box": (_make_box, 10),
    "cylinder": (_make_cylinder, 10),
    "extrusion": (_make_extrusion, 10),
    "prism": (_make_prism, 25),
    "revolve": (_make_revolve, 10),
    "thin": (_make_thin, 10),
    "union": (_make_union, 10),
}


# --- validation and public API -------------------------------------------------------------


def _finalize(mesh: Mesh, name: str) -> Mesh:
    """Merge, validate and check a generated mesh; raise InvalidMeshError naming each defect."""
    vertices = np.ascontiguousarray(mesh.vertices, dtype=np.float64)
    mesh = Mesh(vertices, np.ascontiguousarray(mesh.faces), process=True, validate=True)
    if not mesh.is_winding_consistent:
        trimesh.repair.fix_winding(mesh)
    if mesh.volume < 0:
        mesh.invert()
    small, large = np.sort(mesh.extents)[[0, -1]]
    low, high = LARGEST_EXTENT_RANGE
    problems = {
        "not watertight": not mesh.is_watertight,
        "inconsistent winding": not mesh.is_winding_consistent,
        f"{mesh.body_count} disconnected bodies": mesh.body_count != 1,
        f"volume {mesh.volume:.3g} m³ not positive": not mesh.volume > 0,
        f"{len(mesh.faces)} faces > {MAX_FACES}": len(mesh.faces) > MAX_FACES,
        "degenerate faces": bool(np.any(mesh.area_faces <= DEGENERATE_AREA_TOL)),
        f"largest extent {large:.4f} m outside [{low}, {high}]": not low <= large <= high,
        f"smallest extent {small:.4f} m < {MIN_SMALLEST_EXTENT}": small < MIN_SMALLEST_EXTENT,
    }
    found = [problem for problem, bad in problems.items() if bad]
    if found:
        raise InvalidMeshError(f"built-in object {name!r} generated a bad mesh: {', '.join(found)}")
    return mesh


def _parse_name(name: str) -> tuple[str, int]:
    """Split a valid name into (family, index); raise UnknownNameError for any other input."""
    family, _, number = str(name).rpartition("-")
    count = _FAMILIES[family][1] if family in _FAMILIES else 0
    if len(number) == 2 and number.isascii() and number.isdigit() and int(number) < count:
        return family, int(number)
    ranges = ", ".join(f"{f}-00..{f}-{n - 1:02d}" for f, (_, n) in _FAMILIES.items())
    raise UnknownNameError(
        f"unknown built-in object {name!r}; names are <family>-<NN> with families "
        f"{', '.join(_FAMILIES)} and valid ranges {ranges} (see builtin_names())"
    )


def _generate(name: str) -> tuple[Mesh, str]:
    """Build a built-in object from scratch (uncached); return (mesh, description)."""
    family, index = _parse_name(name)
    mesh, description = _FAMILIES[family][0](np.random.default_rng(_seed(name)), index)
    return _finalize(mesh, name), description


_cached = functools.lru_cache(maxsize=None)(_generate)


def builtin_families() -> list[str]:
    """Return the built-in object families.

    Returns
    -------
    list of str
        Family names in sorted order (``"blob"``, ``"box"``, ...).
    """
    return list(_FAMILIES)


def builtin_names() -> list[str]:
    """Return every built-in object name.

    Returns
    -------
    list of str
        Names ``<family>-<NN>`` in sorted order; stable unless objects are added.
    """
    return sorted(f"{family}-{i:02d}" for family, (_, n) in _FAMILIES.items() for i in range(n))


def make_builtin(name: str) -> trimesh.Trimesh:
    """Build a built-in object mesh.

    Parameters
    ----------
    name : str
        Object name ``<family>-<NN>``, one of :func:`builtin_names`.

    Returns
    -------
    trimesh.Trimesh
        A fresh copy (safe to mutate) of the watertight, outward-wound mesh: vertices
        (V, 3) float64 in meters, object frame; faces (F, 3) int64, F <= 4000. Bit-for-bit
        identical on every call and in every process (same numpy, trimesh, manifold3d).

    Raises
    ------
    UnknownNameError
        If ``name`` is not a built-in object; the message lists families and index ranges.
    """
    return _cached(name)[0].copy()


def builtin_description(name: str) -> str:
    """Describe a built-in object in one line.

    Parameters
    ----------
    name : str
        Object name ``<family>-<NN>``, one of :func:`builtin_names`.

    Returns
    -------
    str
        The family, the kind of shape and its parameters in meters, e.g.
        ``"cylinder can r=0.0200 m h=0.1000 m"``.

    Raises
    ------
    UnknownNameError
        If ``name`` is not a built-in object.
    """
    return _cached(name)[1]
