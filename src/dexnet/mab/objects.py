"""The objects of the Dex-Net 1.0 study, fixed in advance (thesis 3.5).

- **test** (45, as the thesis): 15 random_urdfs of the held-out 800-999, 10 built-in
  ``revolve`` and 10 built-in ``prism`` objects (held-out families), and 10 built-ins of the
  other families (non-canonical indices 2-9). None is in any prior database.
- **validation** (40, for the kernel bandwidths; the thesis used 300): 20 random_urdfs of
  700-799 and 20 procedural objects, none in the prior databases.
- **prior databases**: ``size`` objects drawn uniformly, by a fixed permutation, from the pool
  of random_urdfs 000-699 and the 12,000 procedural objects less the validation ones; the
  1,000-object database is the first 1,000 of the 10,000-object one's draw order (the thesis
  samples both uniformly from Dex-Net).

Procedural objects come from the generators of the built-in families, so the test objects
have relatives in the databases but never a copy (a different seed per name).
"""

from __future__ import annotations

from dexnet.data.seeding import derive_rng
from dexnet.errors import ConfigError

__all__ = ["prior_keys", "test_keys", "validation_keys"]

_SEED = 18  # the issue that fixed these splits


def _urdfs(start: int, stop: int) -> list[str]:
    return [f"pybullet/random_urdfs/{i:03d}" for i in range(start, stop)]


def _pick(keys: list[str], count: int, name: str) -> list[str]:
    order = derive_rng(_SEED, "mab-split", name).permutation(len(keys))
    return sorted(keys[int(i)] for i in order[:count])


def test_keys() -> list[str]:
    """The 45 test objects (module docstring), sorted."""
    from dexnet.objects.sources import list_keys

    builtin = list_keys("builtin")

    def family(name: str, indices=range(10)) -> list[str]:
        return [
            k
            for k in builtin
            if k.split("/")[1].split("-")[0] == name and int(k.rsplit("-", 1)[1]) in indices
        ]

    others = [
        k
        for f in ("blob", "box", "cylinder", "extrusion", "thin", "union")
        for k in family(f, range(2, 10))
    ]
    return sorted(
        _pick(_urdfs(800, 1000), 15, "test-urdfs")
        + _pick(family("revolve"), 10, "test-revolve")
        + _pick(family("prism", range(25)), 10, "test-prism")
        + _pick(others, 10, "test-others")
    )


def validation_keys() -> list[str]:
    """The 40 validation objects (module docstring), sorted."""
    from dexnet.objects.sources import list_keys

    return sorted(
        _pick(_urdfs(700, 800), 20, "validation-urdfs")
        + _pick(list_keys("procedural"), 20, "validation-procedural")
    )


def prior_keys(size: int) -> list[str]:
    """The ``size`` objects of a prior database, in draw order (a prefix of a larger one's).

    Raises
    ------
    ConfigError
        ``size`` is below 1 or exceeds the pool (12,680 objects).
    """
    from dexnet.objects.sources import list_keys

    held = set(validation_keys())
    pool = [k for k in _urdfs(0, 700) + list_keys("procedural") if k not in held]
    if not 0 < size <= len(pool):
        raise ConfigError(f"a prior database holds 1 to {len(pool)} objects, not {size}")
    order = derive_rng(_SEED, "mab-prior-pool").permutation(len(pool))
    return [pool[int(i)] for i in order[:size]]
