"""Procedural objects at scale: ``procedural/<family>-<NNNNN>``, 12,000 distinct meshes.

Dex-Net 1.0 draws its priors from 10,000 objects (thesis 3.2.1); we have no download, so the
generators of the built-in families (:mod:`dexnet.objects.sources.builtin`) make them:
:data:`PER_FAMILY` objects for each of the eight families, every one rebuilt bit for bit from
its name (parameters from ``numpy.random.default_rng`` seeded by a BLAKE2b hash of
``procedural/<name>``, so none repeats a built-in). The canonical closed-form shapes of the
built-ins (their indices 0 and 1) are skipped; a draw that fails the built-in mesh checks is
redrawn from the same generator (up to :data:`MAX_DRAWS` times), so every name is valid.

Splits follow the built-ins: the ``revolve`` and ``prism`` families are held out from
training (:mod:`dexnet.objects.splits`), the other six may train.
"""

from __future__ import annotations

import functools

import numpy as np
import trimesh

from dexnet.errors import InvalidMeshError, UnknownNameError

__all__ = ["MAX_DRAWS", "PER_FAMILY", "make_procedural", "procedural_names"]

#: Objects per family (8 families: 12,000 objects).
PER_FAMILY = 1500
#: Draws of a family generator before a name is declared broken.
MAX_DRAWS = 20
#: Digits of the index in a name.
_DIGITS = 5


def _families() -> dict:
    from dexnet.objects.sources.builtin import _FAMILIES

    return {family: fn for family, (fn, _) in _FAMILIES.items()}


def procedural_names() -> list[str]:
    """Every procedural name ``<family>-<NNNNN>``, sorted."""
    return sorted(f"{f}-{i:0{_DIGITS}d}" for f in _families() for i in range(PER_FAMILY))


def _parse(name: str) -> tuple[str, int]:
    family, _, number = str(name).rpartition("-")
    if (
        family in _families()
        and len(number) == _DIGITS
        and number.isascii()
        and number.isdigit()
        and int(number) < PER_FAMILY
    ):
        return family, int(number)
    raise UnknownNameError(
        f"unknown procedural object {name!r}; names are <family>-<NNNNN> with families "
        f"{', '.join(_families())} and indices 00000..{PER_FAMILY - 1:05d}"
    )


@functools.lru_cache(maxsize=256)
def _generate(name: str) -> tuple[trimesh.Trimesh, str]:
    from dexnet.objects.sources.builtin import _finalize, _seed

    family, index = _parse(name)
    rng = np.random.default_rng(_seed(f"procedural/{name}"))
    problems = []
    for _ in range(MAX_DRAWS):
        mesh, description = _families()[family](rng, 2 + index)
        try:
            return _finalize(mesh, f"procedural/{name}"), f"procedural {description}"
        except InvalidMeshError as exc:
            problems.append(str(exc))
    raise InvalidMeshError(f"procedural/{name}: {MAX_DRAWS} draws failed; last: {problems[-1]}")


def make_procedural(name: str) -> tuple[trimesh.Trimesh, str]:
    """(mesh, description) of one procedural object; the mesh is a fresh copy (meters).

    Raises
    ------
    UnknownNameError
        ``name`` is not ``<family>-<NNNNN>`` of a known family and index.
    """
    mesh, description = _generate(name)
    return mesh.copy(), description
