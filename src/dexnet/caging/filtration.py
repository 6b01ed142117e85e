"""Energy filtration of the free space and its escape levels (thesis 6.2.1, Algorithm 3 13-16).

Each free simplex of ``D - A`` gets ``f = min`` of the potential over its vertices (the
minimum over the simplex for a concave potential, 6.2.1); at level ``p`` the free space is
the simplices with ``f <= p`` (the complement of the p-potential forbidden subcomplex
``W_p`` of 6.4). Lemma 1: a pose ``q`` whose component of that free space is bounded is a
``(p - P(q))``-energy-bounded cage.

The thesis adds the simplices of ``W_p`` in order of decreasing ``f`` and reads bounded
components off the second persistent homology (voids). By Alexander duality the voids of the
forbidden complex are the bounded components of its complement, so the same pairs come from
a union-find over the free tetrahedra joined through free triangles in order of increasing
``f``, with the outside as the eldest component (elder rule). That is what this module
computes, in one pass; :func:`gudhi_void_pairs` computes the voids with gudhi's persistent
homology instead and the tests check that both give the same diagram.

For every free tetrahedron we keep its *escape level*: the lowest ``p`` at which its
component joins the outside (``inf`` if never: a complete cage). That is at least the death
of the void it was born in (the level at which it first merges, possibly with another
bounded pocket), so ``escape - P(q)`` is a certified bound no smaller than the thesis's
``P(sigma_i) - P(q)`` (Algorithm 3, line 20).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dexnet.caging.complex import ConfigurationComplex
from dexnet.caging.potential import LinearPotential
from dexnet.errors import ConfigError


@dataclass
class EscapeLevels:
    """Escape levels of the free tetrahedra under one potential.

    Attributes
    ----------
    tet_level : (T,) float64
        ``f`` of each free tetrahedron: the lowest potential of its vertices.
    escape : (T,) float64
        Potential at which each tetrahedron's free component first reaches the outside;
        ``inf`` for components enclosed by the alpha shape alone.
    region : (T,) int64
        Component id at the escape level: the tetrahedron whose component joined the outside
        (or never did). Tetrahedra sharing a region are one candidate cage.
    pairs : (M, 2) float64
        ``(birth, death)`` potentials of the free-space components with positive persistence
        (death ``inf`` for complete cages); the second persistence diagram of the thesis read
        as ``(f(sigma_j), f(sigma_i))``.
    """

    tet_level: np.ndarray
    escape: np.ndarray
    region: np.ndarray
    pairs: np.ndarray


def escape_levels(complex_: ConfigurationComplex, potential: LinearPotential) -> EscapeLevels:
    """Union-find over the free space in order of increasing potential (elder rule).

    Parameters
    ----------
    complex_ : ConfigurationComplex
    potential : LinearPotential

    Returns
    -------
    EscapeLevels
    """
    vertex_level = potential(complex_.points[:, :2])
    tet_level = vertex_level[complex_.tets].min(axis=1)
    tri_level = vertex_level[complex_.triangles].min(axis=1)
    count = len(tet_level)
    outside = count
    order = np.lexsort((np.arange(len(tri_level)), tri_level))
    sides = complex_.triangle_tets[order]
    sides = np.where(sides < 0, outside, sides)
    parent = list(range(count + 1))
    birth = tet_level.tolist() + [-math.inf]
    children, parents, levels = [], [], []

    for (a, b), level in zip(sides.tolist(), tri_level[order].tolist(), strict=True):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        while parent[b] != b:
            parent[b] = parent[parent[b]]
            b = parent[b]
        if a == b:
            continue
        if (birth[a], a) > (birth[b], b):
            a, b = b, a
        parent[b] = a  # b is younger: its component dies here
        children.append(b)
        parents.append(a)
        levels.append(level)

    escape = np.full(count + 1, math.inf)
    region = np.arange(count + 1)
    escape[outside] = -math.inf
    for child, par, level in zip(
        reversed(children), reversed(parents), reversed(levels), strict=True
    ):
        if par == outside:
            escape[child] = level
        else:
            escape[child] = escape[par]
            region[child] = region[par]

    births = np.asarray(birth[:count])
    child_index = np.asarray(children, dtype=np.int64)
    died = (
        np.column_stack([births[child_index], np.asarray(levels)]) if children else np.zeros((0, 2))
    )
    roots = np.array([i for i in range(count) if parent[i] == i], dtype=np.int64)
    alive = np.column_stack([births[roots], np.full(len(roots), math.inf)])
    pairs = np.concatenate([died, alive]) if len(alive) else died
    pairs = pairs[pairs[:, 1] > pairs[:, 0]]
    return EscapeLevels(tet_level, escape[:count], region[:count], pairs)


def gudhi_void_pairs(complex_: ConfigurationComplex, potential: LinearPotential) -> np.ndarray:
    """Second persistent homology of the thesis's filtration, computed by gudhi.

    Simplices of the alpha shape enter first, then free simplices in order of decreasing
    ``f``; gudhi's H2 intervals ``(birth, death)`` in ``-f`` are returned as
    ``(f(death tet), f(birth triangle))`` to compare with :attr:`EscapeLevels.pairs`.
    Needs a complex built with ``keep_tree=True``.

    Parameters
    ----------
    complex_ : ConfigurationComplex
        Built with ``keep_tree=True``.
    potential : LinearPotential
        The potential ``f`` over the part's translation (world frame, meters).

    Returns
    -------
    (M, 2) float64
        ``(birth, death)`` potentials, death ``inf`` for voids born in the alpha shape;
        zero-persistence pairs dropped.

    Raises
    ------
    ConfigError
        If the complex was built without ``keep_tree=True``.
    """
    import gudhi

    tree = complex_.simplex_tree
    if tree is None:
        raise ConfigError("build the complex with keep_tree=True to compute gudhi's diagram")
    vertex_level = potential(complex_.points[:, :2])
    floor = -(np.abs(vertex_level).max() + 1.0) * 10
    by_size: dict[int, tuple[list, list]] = {}
    for simplex, alpha in tree.get_simplices():
        value = floor if alpha <= 0 else -float(vertex_level[simplex].min())
        lists = by_size.setdefault(len(simplex), ([], []))
        lists[0].append(simplex)
        lists[1].append(value)
    filtration = gudhi.SimplexTree()
    for size in sorted(by_size, reverse=True):
        simplices, values = by_size[size]
        filtration.insert_batch(np.asarray(simplices, dtype=np.int32).T, np.asarray(values))
    filtration.compute_persistence(homology_coeff_field=2, persistence_dim_max=True)
    intervals = filtration.persistence_intervals_in_dimension(2)
    out = []
    for born, dies in intervals:
        birth = -dies
        death = math.inf if born <= floor else -born
        if death > birth:
            out.append((birth, death))
    return np.asarray(out, dtype=np.float64).reshape(-1, 2)
