"""Seeds derived from names, so results do not depend on worker count, order or executor.

DESIGN.md section 3: every stage derives its generator from (global seed, stage name, object
key, index). The parts are hashed with BLAKE2b into a 128-bit entropy for numpy's
``SeedSequence``; Python's ``hash`` (salted per process) is never used.
"""

from __future__ import annotations

import hashlib
import json

import numpy as np

__all__ = ["derive_rng", "derive_seed"]


def derive_seed(seed: int, *parts: str | int) -> int:
    """A 128-bit integer seed from the global seed and naming parts.

    Parameters
    ----------
    seed : int
        Global seed of the run.
    *parts : str or int
        Naming parts (stage name, object key, index, ...); order matters. Each must be
        JSON-serializable, since the seed hashes ``json.dumps([seed, *parts])``.

    Returns
    -------
    int
        Non-negative integer below 2**128 (BLAKE2b digest, little-endian).
    """
    payload = json.dumps([int(seed), *parts], separators=(",", ":")).encode()
    return int.from_bytes(hashlib.blake2b(payload, digest_size=16).digest(), "little")


def derive_rng(seed: int, *parts: str | int) -> np.random.Generator:
    """Generator for ``(seed, *parts)``, e.g. ``derive_rng(0, "grasps", "builtin/box-00")``.

    Parameters
    ----------
    seed : int
        Global seed of the run.
    *parts : str or int
        Naming parts, as for :func:`derive_seed`.

    Returns
    -------
    numpy.random.Generator
        Default generator seeded with ``SeedSequence(derive_seed(seed, *parts))``.
    """
    return np.random.default_rng(np.random.SeedSequence(derive_seed(seed, *parts)))
