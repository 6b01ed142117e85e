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
    """The key of object ``code`` (≥ 0), else "table", "bin" or a gripper part.

    Parameters
    ----------
    world : PhysicsWorld
        The world whose ``added_keys`` the object codes index.
    code : int
        Owner code (:mod:`dexnet.sim.model_ids`): an object index ≥ 0, or a negative code.

    Returns
    -------
    str
        The object key, or :func:`~dexnet.sim.model_ids.owner_label` of a negative code
        ("other" for an unlabeled one).
    """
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

    Parameters
    ----------
    world : PhysicsWorld
        Its current contacts (as of the last step or forward pass).
    codes : sequence of int
        Owner codes to report on (objects ≥ 0, table, bin, gripper parts < 0).
    min_depth : float
        Least penetration a contact must have to count, meters (0: touching or overlapping).

    Returns
    -------
    dict of int to set of int
        Every code of ``codes``, with the owner codes it is in contact with (possibly empty).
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
