"""Fixed object splits: objects that train the shipped models and objects held out to test them.

Evaluation objects must never be seen in training (thesis 4.4, 8.4: novel objects). Held out:
the whole ``revolve`` built-in family (bottles, vases, bowls: household-like shapes), the
``prism`` family (the thesis's *Basic* class: boxes, cylinders, n-gon prisms), the last 200
``random_urdfs`` (800–999) and the named household models of pybullet_data. Everything else
may be used for training.

Pseudo-sources of :func:`heldout_keys`: ``"basic"`` (the ``prism`` family), ``"household"``,
``"mixed"`` and ``"adversarial"`` (held-out objects that defeat single-shot policies). The
held-out keys of ``"builtin"`` are the ``revolve`` family only, as they were before ``prism``
was added, so heaps and tabletop runs of ``builtin`` and ``mixed`` are drawn from the same
objects as the records made before it.
"""

from __future__ import annotations

import numpy as np

from dexnet.objects.sources.registry import list_keys

__all__ = [
    "ADVERSARIAL",
    "ADVERSARIAL_KEYS",
    "BASIC",
    "HELDOUT_BUILTIN_FAMILIES",
    "HOUSEHOLD",
    "MIXED",
    "heldout_groups",
    "heldout_keys",
    "household_keys",
    "sample_heldout",
    "sample_loadable",
    "training_keys",
]

#: Pseudo-source of :func:`heldout_keys`: the named household models of pybullet_data.
HOUSEHOLD = "household"
#: Pseudo-source: the held-out objects of every source (:func:`heldout_groups`).
MIXED = "mixed"
#: Pseudo-source: the held-out ``prism`` family, the thesis's Basic test class [7.5.1, 8.4.1].
BASIC = "basic"
#: Pseudo-source: :data:`ADVERSARIAL_KEYS`, held-out objects that defeat single-shot policies.
ADVERSARIAL = "adversarial"
#: Held-out objects on which the heap-trained single-shot policies (bench ``dexnet-4.0``,
#: ``dexnet-4.0-pj``, ``dexnet-4.0-suction``) held fewer than half of at least 10 executed
#: picks in the mixed-heap benchmarks of docs/benchmarks/2026-12-18/heaps*/ (success in
#: brackets): smooth round shapes, heavy blocks and rings [issue 21, cf. 8.4.10].
ADVERSARIAL_KEYS = (
    "pybullet/random_urdfs/941",  # 0.14
    "pybullet/jenga",  # 0.14: a 15 cm, 225 g block
    "builtin/revolve-00",  # 0.26
    "pybullet/toy-prism",  # 0.31
    "pybullet/torus",  # 0.32
    "builtin/revolve-02",  # 0.37
    "pybullet/random_urdfs/973",  # 0.40
    "pybullet/duck",  # 0.42
    "builtin/revolve-07",  # 0.46
    "pybullet/random_urdfs/849",  # 0.48
)

#: Built-in families never used for training.
HELDOUT_BUILTIN_FAMILIES = ("revolve", "prism")
#: The held-out built-in family of ``heldout_keys("builtin")`` and of the ``mixed`` heaps.
_BUILTIN_TEST_FAMILY = "revolve"
#: The built-in family of the ``basic`` pseudo-source.
_BASIC_FAMILY = "prism"
#: random_urdfs indices from this one on are held out.
HELDOUT_RANDOM_URDF_START = 800


def _is_heldout(key: str) -> bool:
    source, _, name = key.partition("/")
    if source in ("builtin", "procedural"):
        return name.split("-")[0] in HELDOUT_BUILTIN_FAMILIES
    if source == "pybullet":
        if name.startswith("random_urdfs/"):
            return int(name.rsplit("/", 1)[1]) >= HELDOUT_RANDOM_URDF_START
        return True  # the named household models (duck, teddy, mug, bunny, toys, ...)
    return False


def training_keys(source: str = "builtin") -> list[str]:
    """Keys of ``source`` that may be used for training."""
    return [k for k in list_keys(source) if not _is_heldout(k)]


def heldout_keys(source: str = "builtin") -> list[str]:
    """Keys of ``source`` reserved for evaluation.

    ``"household"``: :func:`household_keys`; ``"adversarial"``: :data:`ADVERSARIAL_KEYS`;
    ``"mixed"``: every group of
    :func:`heldout_groups`, concatenated; ``"basic"``: the ``prism`` family; ``"builtin"``:
    the ``revolve`` family (``prism`` is held out of training as well, but only ``"basic"``
    draws it).
    """
    if source == HOUSEHOLD:
        return household_keys()
    if source == ADVERSARIAL:
        return list(ADVERSARIAL_KEYS)
    if source == MIXED:
        return [k for keys in heldout_groups().values() for k in keys]
    if source == BASIC:
        return _family_keys(_BASIC_FAMILY)
    if source == "builtin":
        return _family_keys(_BUILTIN_TEST_FAMILY)
    return [k for k in list_keys(source) if _is_heldout(k)]


def _family_keys(family: str) -> list[str]:
    return [k for k in list_keys("builtin") if k.split("/")[1].split("-")[0] == family]


def heldout_groups() -> dict[str, list[str]]:
    """The held-out objects by kind.

    The built-in ``revolve`` family (bottles, vases, bowls), random_urdfs 800–999 and the
    household models.
    """
    pybullet = heldout_keys("pybullet")
    return {
        "builtin": heldout_keys("builtin"),
        "random_urdfs": [k for k in pybullet if k.startswith("pybullet/random_urdfs/")],
        HOUSEHOLD: household_keys(),
    }


def sample_heldout(source: str, count: int, rng: np.random.Generator) -> list[str]:
    """``count`` held-out keys of ``source``, uniformly (with repeats only when too few).

    For ``"mixed"`` each object first draws its group uniformly (:func:`heldout_groups`),
    so a heap holds bottles and bowls, random solids and household models alike rather
    than the 200 random_urdfs almost only; keys are not repeated while a group has unused ones.

    Parameters
    ----------
    source : str
        Source name as for :func:`heldout_keys` (``"builtin"``, ``"pybullet"``,
        ``"household"``, ``"adversarial"``, ``"basic"``, ``"mixed"``, ...).
    count : int
        Number of keys to draw.
    rng : numpy.random.Generator
        Source of randomness.

    Returns
    -------
    list of str
        ``count`` object keys (an empty list if ``source`` has no held-out keys and is
        not ``"mixed"``).
    """
    if source != MIXED:
        keys = heldout_keys(source)
        if not keys:
            return []
        chosen = rng.choice(len(keys), count, replace=len(keys) < count)
        return [keys[int(i)] for i in chosen]
    groups = [list(keys) for keys in heldout_groups().values() if keys]
    out: list[str] = []
    for _ in range(count):
        group = groups[int(rng.integers(len(groups)))]
        unused = [k for k in group if k not in out] or group
        out.append(unused[int(rng.integers(len(unused)))])
    return out


def sample_loadable(keys: list[str], count: int, rng: np.random.Generator) -> list[str]:
    """Up to ``count`` of ``keys`` in the order of ``rng.permutation``, skipping broken meshes.

    A key whose mesh fails to load (random_urdfs/168 has NaN vertices) is passed over, so a
    pool drawn for a benchmark holds only objects a world can take. One permutation of
    ``len(keys)`` is drawn from ``rng``; fewer than ``count`` keys come back only when too few
    load.

    Parameters
    ----------
    keys : list of str
        Candidate object keys.
    count : int
        Maximum number of keys to return.
    rng : numpy.random.Generator
        Source of randomness (one ``permutation(len(keys))`` call).

    Returns
    -------
    list of str
        At most ``count`` keys whose objects load without :class:`InvalidMeshError`, in
        permutation order.
    """
    from dexnet import objects
    from dexnet.errors import InvalidMeshError

    chosen: list[str] = []
    for i in rng.permutation(len(keys)):
        if len(chosen) == count:
            break
        try:
            objects.load(keys[int(i)])
        except InvalidMeshError:
            continue
        chosen.append(keys[int(i)])
    return chosen


def household_keys() -> list[str]:
    """The named household models of pybullet_data (duck, teddy, mug, bunny, toys, ...)."""
    return [k for k in list_keys("pybullet") if not k.startswith("pybullet/random_urdfs/")]
