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
    """A 128-bit integer seed from the global seed and naming parts."""
    payload = json.dumps([int(seed), *parts], separators=(",", ":")).encode()
    return int.from_bytes(hashlib.blake2b(payload, digest_size=16).digest(), "little")


def derive_rng(seed: int, *parts: str | int) -> np.random.Generator:
    """Generator for ``(seed, *parts)``, e.g. ``derive_rng(0, "grasps", "builtin/box-00")``."""
    return np.random.default_rng(np.random.SeedSequence(derive_seed(seed, *parts)))
