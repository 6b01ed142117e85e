"""Contact queries on a world: who touches whom, and how deep.

Geoms are labeled by owner codes (:mod:`dexnet.sim.model_ids`): an object's index, or the table,
bin and gripper-part codes. MuJoCo reports contacts with penetration (dist < 0).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from dexnet.sim.model_ids import owner_label
from dexnet.sim.world import PhysicsWorld

__all__ = ["contacts", "owner_name", "touching"]


def owner_name(world: PhysicsWorld, code: int) -> str:
    """The key of object ``code`` (≥ 0), else "table", "bin" or a gripper part."""
    return world.added_keys[code] if code >= 0 else owner_label(code)


def contacts(world: PhysicsWorld) -> tuple[np.ndarray, np.ndarray]:
    """Current contacts as owner codes and penetration depths.

    Returns
    -------
    owners : (n, 2) int
        Owner code of each geom in contact.
    depth : (n,) float64
        Penetration, meters (positive = overlapping).
    """
    ncon = world.data.ncon
    if ncon == 0:
        return np.zeros((0, 2), dtype=int), np.zeros(0)
    contact = world.data.contact
    return world.ids.geom_owner[contact.geom[:ncon]], -np.asarray(contact.dist[:ncon])


def touching(
    world: PhysicsWorld, codes: Sequence[int], min_depth: float = 0.0
) -> dict[int, set[int]]:
    """``{code: set of owner codes}``: what each of ``codes`` touches now.

    Contacts shallower than ``min_depth`` (meters of penetration) are ignored.
    """
    owners, depth = contacts(world)
    found: dict[int, set[int]] = {c: set() for c in codes}
    for (a, b), d in zip(owners.tolist(), depth.tolist(), strict=True):
        if d < min_depth:
            continue
        if a in found:
            found[a].add(b)
        if b in found:
            found[b].add(a)
    return found
