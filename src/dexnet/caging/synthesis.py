"""EBCS-2D: synthesis of energy-bounded cages, ranked by certified escape energy (thesis 6.2).

For each gripper configuration the complex is built once (sampling and the alpha shape are
the expensive part); each potential (push direction) only re-sorts the free simplices
(6.2.3). Every free component that is bounded below some level is a candidate; its poses are
tried in order of increasing potential (Algorithm 3, lines 18-22), the first that is exactly
collision free (and, for a push, reachable by a straight approach along the push direction)
becomes the cage, with ``u = escape level - P(pose)``.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import shapely

from dexnet.caging.complex import ConfigurationComplex, build_complex
from dexnet.caging.escape import TOUCH_AREA, as_obstacles, as_potential, in_collision
from dexnet.caging.filtration import escape_levels, gudhi_void_pairs
from dexnet.caging.penetration import penetration_lower_bound
from dexnet.caging.polygons import Obstacles, Part, make_part
from dexnet.caging.potential import LinearPotential, push
from dexnet.errors import ConfigError

#: Default pruning threshold on escape energy (potential units: meters of travel against a
#: unit force). The thesis prunes shallow cages the same way (6.3.1); 2 mm is below what
#: s = 200,000 samples resolve on 2-4 cm parts (the cup test converges within ~4 mm).
MIN_ENERGY = 0.002
#: Collision-free candidate poses tried per component (for push reachability).
CHECKS_PER_COMPONENT = 64


@dataclass(frozen=True)
class Cage:
    """One synthesized energy-bounded cage.

    Attributes
    ----------
    pose : (3,) float64
        Part pose ``(x, y, theta)`` in the gripper frame, meters and radians; equivalently the
        gripper's placement relative to the part.
    energy : float
        Certified lower bound ``u`` on the escape energy (``inf``: complete cage).
    potential : LinearPotential
    gripper : str
        Name of the gripper configuration.
    gripper_index : int
        Its index in :attr:`Synthesis.grippers` (names may repeat).
    escape_level : float
        Potential at which the cage's component reaches the outside.
    component_size : int
        Free tetrahedra in the component: a rough size of the caged region.
    birth_level : float
        Lowest potential in the component: with ``escape_level``, its point in the
        persistence diagram.
    reachable : bool or None
        For a push: whether the part can enter the pose by a straight, collision-free motion
        from far ahead along the push direction (None for gravity).
    """

    pose: np.ndarray
    energy: float
    potential: LinearPotential
    gripper: str
    escape_level: float
    component_size: int
    birth_level: float = -math.inf
    gripper_index: int = 0
    reachable: bool | None = None

    def describe(self) -> dict:
        """JSON-ready description."""
        return {
            "pose": [float(v) for v in self.pose],
            "energy": self.energy if math.isfinite(self.energy) else "inf",
            "potential": self.potential.describe(),
            "gripper": self.gripper,
            "gripper_index": self.gripper_index,
            "escape_level": self.escape_level if math.isfinite(self.escape_level) else "inf",
            "component_size": self.component_size,
            "reachable": self.reachable,
        }


@dataclass
class Synthesis:
    """Result of :func:`synthesize`.

    Attributes
    ----------
    part : Part
    grippers : list of Obstacles
    cages : list of Cage, highest energy first
    diagrams : dict
        ``(gripper index, potential index) -> (M, 2)`` persistence pairs (birth, death) of the
        free-space components (:attr:`EscapeLevels.pairs`, union-find).
    gudhi_diagrams : dict
        With ``diagram=True``: gudhi's second persistent homology of the thesis's filtration
        of the *unrolled* complex (the angle seam not glued) for each gripper's best
        potential. It equals the union-find pairs of the unglued complex (tested); of the
        glued complex behind the cages, ``diagrams`` is the diagram to draw.
    seconds : dict
        Total time per stage: ``sampling`` (poses and penetration depths), ``alpha``
        (weighted alpha shape and free-space graph), ``persistence`` (filtration and
        union-find, per potential), ``pruning`` (collision and reachability checks).
    samples : int
    drawn : list of int
        Poses drawn per gripper to find ``samples`` in collision.
    """

    part: Part
    grippers: list
    potentials: list
    cages: list
    diagrams: dict
    seconds: dict = field(default_factory=dict)
    gudhi_diagrams: dict = field(default_factory=dict)
    samples: int = 0
    drawn: list = field(default_factory=list)
    complexes: list = field(default_factory=list)

    def best(self, potential_index: int | None = None) -> Cage | None:
        """The highest-energy cage (of one potential, if given), or None."""
        for cage in self.cages:
            if potential_index is None or cage.potential is self.potentials[potential_index]:
                return cage
        return None


def push_directions(
    angle_limit: float = math.pi / 4, count: int = 5, *, force: float = 1.0
) -> list:
    """Push potentials swept over ``pi/2 +- angle_limit`` (thesis 6.3.1: 5 steps of pi/8).

    ``pi/2`` is the gripper's approach axis (+y).

    Parameters
    ----------
    angle_limit : float
        Half-width of the sweep about ``pi/2``, radians, in ``[0, pi/2]``.
    count : int
        Number of directions (evenly spaced; 1 gives ``pi/2`` alone).
    force : float
        Push force bound ``F_p``, newtons (the potential's energy per meter of travel);
        1 gives energies in meters of travel.

    Returns
    -------
    list of LinearPotential
        One push potential per direction, gripper frame.

    Raises
    ------
    ConfigError
        If ``count`` is below 1 or ``angle_limit`` lies outside ``[0, pi/2]``.
    """
    if count < 1 or not 0 <= angle_limit <= math.pi / 2:
        raise ConfigError(
            f"need count >= 1 and 0 <= angle_limit <= pi/2; got {count}, {angle_limit}"
        )
    angles = (
        [math.pi / 2] if count == 1 else np.linspace(-angle_limit, angle_limit, count) + math.pi / 2
    )
    return [
        push(float(a)) if force == 1.0 else LinearPotential(float(a), force, "push") for a in angles
    ]


def synthesize(
    part,
    grippers,
    potentials,
    *,
    samples: int = 200_000,
    rng: np.random.Generator | None = None,
    min_energy: float = MIN_ENERGY,
    max_cages: int = 3,
    angle_margin: float = math.pi / 2,
    diagram: bool = False,
    progress: Callable[[str], None] | None = None,
) -> Synthesis:
    """Energy-bounded cages of a part by each gripper configuration under each potential.

    Parameters
    ----------
    part : Part, shapely Polygon, vertices or file
        Polygons are moved so their centroid is the origin (:func:`make_part`).
    grippers : Obstacles or sequence of Obstacles
        Gripper configurations to sweep (e.g. several openings), gripper frame.
    potentials : LinearPotential, "gravity", or a sequence of them
        E.g. :func:`push_directions`.
    samples : int
        Pose samples in collision per gripper configuration (thesis 200,000).
    rng : numpy Generator, optional (default seed 0)
    min_energy : float
        Cages with a lower certified energy are pruned.
    max_cages : int
        Cages kept per (gripper, potential), distinct components, best first.
    diagram : bool
        Also compute gudhi's second persistence diagram for each gripper's best potential
        (slower: the simplex tree is re-filtered in Python).

    Returns
    -------
    Synthesis
    """
    part = part if isinstance(part, Part) else make_part(part)
    gripper_list = [
        as_obstacles(g) for g in ([grippers] if isinstance(grippers, Obstacles) else grippers)
    ]
    if not gripper_list:
        raise ConfigError("synthesize needs at least one gripper configuration")
    single = isinstance(potentials, (str, LinearPotential))
    potential_list = [as_potential(p) for p in ([potentials] if single else potentials)]
    rng = rng or np.random.default_rng(0)
    seconds = {"sampling": 0.0, "alpha": 0.0, "persistence": 0.0, "pruning": 0.0}
    result = Synthesis(part, gripper_list, potential_list, [], {}, seconds=seconds, samples=samples)
    for g, gripper in enumerate(gripper_list):
        complex_ = build_complex(
            part,
            gripper,
            samples,
            rng,
            angle_margin=angle_margin,
            keep_tree=diagram,
            progress=progress,
        )
        seconds["sampling"] += complex_.seconds["sampling"]
        seconds["alpha"] += complex_.seconds["alpha"]
        result.drawn.append(complex_.drawn)
        result.complexes.append(complex_)
        poses = complex_.tet_poses()
        for k, potential in enumerate(potential_list):
            if progress:
                progress(
                    f"{gripper.name}: filtration for {potential.name} "
                    f"{math.degrees(potential.angle):.1f} deg"
                )
            start = time.perf_counter()
            levels = escape_levels(complex_, potential)
            result.diagrams[(g, k)] = levels.pairs
            seconds["persistence"] += time.perf_counter() - start
            start = time.perf_counter()
            found = _cages(part, gripper, potential, poses, levels, min_energy, max_cages)
            result.cages += [dataclasses.replace(c, gripper_index=g) for c in found]
            seconds["pruning"] += time.perf_counter() - start
        if diagram:
            mine = [c for c in result.cages if c.gripper_index == g]
            k = potential_list.index(max(mine, key=lambda c: c.energy).potential) if mine else 0
            start = time.perf_counter()
            result.gudhi_diagrams[(g, k)] = gudhi_void_pairs(complex_, potential_list[k])
            seconds["diagram"] = seconds.get("diagram", 0.0) + time.perf_counter() - start
        complex_.simplex_tree = None
    result.cages.sort(key=lambda c: -c.energy)
    return result


def _cages(part, gripper, potential, poses, levels, min_energy, max_cages) -> list:
    """The best collision-free (and reachable) pose of each bounded component.

    Free tetrahedra of the complex may still hold poses in collision (the alpha shape only
    under-approximates the collision space), so candidates are filtered by the exact
    piecewise-convex overlap test (zero penetration of every piece pair), and the chosen pose
    is confirmed with shapely.
    """
    here = potential(poses[:, :2])
    energy = levels.escape - here
    candidates = np.flatnonzero(energy > min_energy)
    if len(candidates) == 0:
        return []
    depth = penetration_lower_bound(part.pieces, gripper.pieces, poses[candidates])
    candidates = candidates[depth <= 0]
    if len(candidates) == 0:
        return []
    sizes = np.bincount(levels.region, minlength=len(levels.region))
    # Within a component, poses by increasing potential (= decreasing energy).
    order = np.lexsort((here[candidates], levels.region[candidates]))
    by_region: dict[int, list[int]] = {}
    for index in candidates[order].tolist():
        by_region.setdefault(int(levels.region[index]), []).append(index)
    best = {r: energy[indices[0]] for r, indices in by_region.items()}
    is_push = potential.name == "push"
    cages = []
    for r in sorted(best, key=lambda key: -best[key]):
        if len(cages) >= max_cages:
            break
        for index in by_region[r][:CHECKS_PER_COMPONENT]:
            if in_collision(part, gripper, poses[index][None])[0]:
                continue  # float disagreement at a touching pose: skip it
            reachable = (
                push_reachable(part, gripper, poses[index], potential.angle) if is_push else None
            )
            if reachable is False:
                continue
            cages.append(
                Cage(
                    pose=poses[index].copy(),
                    energy=float(energy[index]),
                    potential=potential,
                    gripper=gripper.name,
                    escape_level=float(levels.escape[index]),
                    component_size=int(sizes[r]),
                    birth_level=float(levels.tet_level[r]),
                    reachable=reachable,
                )
            )
            break
    return cages


def push_reachable(
    part: Part, obstacles: Obstacles, pose: Sequence[float], direction: float
) -> bool:
    """Whether the part can slide into ``pose`` along ``-direction`` from beyond the obstacles.

    In the gripper's frame a push along ``direction`` brings the part in from ahead; the swept
    area of each convex piece (the hull of the piece at the start and at the pose) must not
    overlap any obstacle's interior.

    Parameters
    ----------
    part : Part
        The part, part frame, meters.
    obstacles : Obstacles
        The gripper's polygons, gripper (world) frame, meters.
    pose : (3,) float
        Target pose ``(x, y, theta)``, meters and radians, gripper frame.
    direction : float
        Push direction, radians from the gripper's +x axis (``pi/2`` = +y).

    Returns
    -------
    bool
        True if no piece's swept area overlaps an obstacle by more than
        :data:`~dexnet.caging.escape.TOUCH_AREA`.
    """
    min_x, min_y, max_x, max_y = obstacles.bounds()
    reach = math.hypot(max_x - min_x, max_y - min_y) + 2 * part.radius
    pose = np.asarray(pose, dtype=np.float64)
    step = reach * np.array([math.cos(direction), math.sin(direction), 0.0])
    union = obstacles.union
    c, s = math.cos(pose[2]), math.sin(pose[2])
    rotation = np.array([[c, -s], [s, c]])
    for piece in part.pieces:
        placed = piece @ rotation.T + pose[:2]
        swept = shapely.MultiPoint(np.concatenate([placed, placed + step[:2]])).convex_hull
        if swept.intersection(union).area > TOUCH_AREA:
            return False
    return True


def complex_of(result: Synthesis, gripper_index: int = 0) -> ConfigurationComplex:
    """The configuration-space complex built for one gripper configuration.

    Parameters
    ----------
    result : Synthesis
        A result of :func:`synthesize`.
    gripper_index : int
        Index into ``result.grippers``.

    Returns
    -------
    ConfigurationComplex
    """
    return result.complexes[gripper_index]
