"""Fixed object splits: objects that train the shipped models and objects held out to test them.

Evaluation objects must never be seen in training (thesis 4.4, 8.4: novel objects). Held out:
the whole ``revolve`` built-in family (bottles, vases, bowls: household-like shapes), the last
200 ``random_urdfs`` (800–999) and the named household models of pybullet_data. Everything
else may be used for training.
"""

from __future__ import annotations

from dexnet.objects.sources.registry import list_keys

__all__ = [
    "HELDOUT_BUILTIN_FAMILIES",
    "HOUSEHOLD",
    "heldout_keys",
    "household_keys",
    "training_keys",
]

#: Pseudo-source of :func:`heldout_keys`: the named household models of pybullet_data.
HOUSEHOLD = "household"

#: Built-in families never used for training.
HELDOUT_BUILTIN_FAMILIES = ("revolve",)
#: random_urdfs indices from this one on are held out.
HELDOUT_RANDOM_URDF_START = 800


def _is_heldout(key: str) -> bool:
    source, _, name = key.partition("/")
    if source == "builtin":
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
    """Keys of ``source`` reserved for evaluation (``"household"``: :func:`household_keys`)."""
    if source == HOUSEHOLD:
        return household_keys()
    return [k for k in list_keys(source) if _is_heldout(k)]


def household_keys() -> list[str]:
    """The named household models of pybullet_data (duck, teddy, mug, bunny, toys, ...)."""
    return [k for k in list_keys("pybullet") if not k.startswith("pybullet/random_urdfs/")]
