"""Indices into a compiled model, looked up by name (see :mod:`dexnet.sim.mjspec`).

Geoms are labeled by *owner codes*: an object's code is its index (≥ 0) in the world; the
table, bin and gripper parts have the negative codes below. Every part of the suction cup
(the rigid ``suction:cup``, and for the physics judge the lip elements ``suction:lip:<i>``
and the cup body ``suction:body`` behind them) is :data:`CUP`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "BIN",
    "CUP",
    "FINGER_L",
    "FINGER_R",
    "HOUSING",
    "OTHER",
    "PALM",
    "PJ_PARTS",
    "STATIC",
    "SUCTION_PARTS",
    "TABLE",
    "BodyIds",
    "HandIds",
    "ModelIds",
    "owner_label",
    "resolve",
]

TABLE, BIN, PALM, FINGER_L, FINGER_R, CUP, HOUSING, OTHER = -1, -2, -3, -4, -5, -6, -7, -8
STATIC = (TABLE, BIN)
PJ_PARTS = (PALM, FINGER_L, FINGER_R)
SUCTION_PARTS = (CUP, HOUSING)
HAND_JOINT_NAMES = ("x", "y", "z", "rz", "ry", "rx")  # as built by model.HAND_JOINTS
_LABELS = {
    TABLE: "table",
    BIN: "bin",
    PALM: "palm",
    FINGER_L: "left finger",
    FINGER_R: "right finger",
    CUP: "suction cup",
    HOUSING: "suction housing",
}
_GEOM_CODES = {
    "table": TABLE,
    "pj:palm": PALM,
    "pj:finger:l": FINGER_L,
    "pj:finger:r": FINGER_R,
    "suction:cup": CUP,
    "suction:body": CUP,  # the rigid cup behind the lip (judge "physics")
    "suction:housing": HOUSING,
}
#: Geom-name prefixes of parts with one owner code: the bin walls and the cup's lip elements.
_PREFIX_CODES = (("bin:", BIN), ("suction:lip:", CUP))


def owner_label(code: int) -> str:
    """Name of a non-object owner code ("table", "bin", "palm", ...)."""
    return _LABELS.get(code, "other")


@dataclass(frozen=True)
class HandIds:
    """Model indices of one hand: its body, six joints (x, y, z, rz, ry, rx) and servos."""

    body: int
    qpos: np.ndarray  # (6,) int qpos addresses
    dof: np.ndarray  # (6,) int dof addresses
    kp: np.ndarray  # (6,) int position-servo actuator ids
    kv: np.ndarray  # (6,) int velocity-servo actuator ids


@dataclass(frozen=True)
class BodyIds:
    """Model indices of one object."""

    body: int
    qpos: int
    dof: int
    weld: int  # its suction attachment equality
    geoms: np.ndarray


@dataclass(frozen=True)
class ModelIds:
    """Everything the world looks up after a compile."""

    pj_hand: HandIds
    suction_hand: HandIds
    pj_joints: tuple[int, int]  # qpos addresses of the left and right finger joints
    pj_finger_dofs: tuple[int, int]
    pj_servos: tuple[int, int]  # actuator ids of the finger servos
    cup_geom: int
    geom_owner: np.ndarray  # (ngeom,) int owner codes
    objects: tuple[BodyIds, ...]


def resolve(mujoco, model, num_objects: int) -> ModelIds:
    """Look up every index the world uses in ``model`` (objects ``obj:0`` … ``obj:n-1``).

    Parameters
    ----------
    mujoco : module
        The imported ``mujoco`` package (passed in so this module does not import it).
    model : mujoco.MjModel
        A model compiled from :mod:`dexnet.sim.mjspec`'s spec.
    num_objects : int
        Objects in the model (bodies ``obj:0`` … ``obj:<n-1>``).

    Returns
    -------
    ModelIds
        Hands, finger joints and servos, the cup geom, the (ngeom,) owner code of every
        geom, and each object's body, free-joint and weld indices.

    Raises
    ------
    KeyError
        A name the world relies on is missing from the model.
    """

    def find(kind, name):
        index = mujoco.mj_name2id(model, kind, name)
        if index < 0:
            raise KeyError(f"model has no {kind} named {name!r}")
        return int(index)

    body_kind, joint_kind = mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_JOINT

    def free_body(name):
        body = find(body_kind, name)
        joint = model.body_jntadr[body]
        return body, int(model.jnt_qposadr[joint]), int(model.jnt_dofadr[joint])

    def hand(prefix):
        joints = [find(joint_kind, f"{prefix}:joint:{name}") for name in HAND_JOINT_NAMES]
        act = mujoco.mjtObj.mjOBJ_ACTUATOR
        return HandIds(
            body=find(body_kind, f"{prefix}:hand"),
            qpos=np.array([model.jnt_qposadr[j] for j in joints]),
            dof=np.array([model.jnt_dofadr[j] for j in joints]),
            kp=np.array([find(act, f"{prefix}:kp:{name}") for name in HAND_JOINT_NAMES]),
            kv=np.array([find(act, f"{prefix}:kv:{name}") for name in HAND_JOINT_NAMES]),
        )

    joints = [find(joint_kind, f"pj:joint:{side}") for side in "lr"]
    owner = np.full(model.ngeom, OTHER)
    for g in range(model.ngeom):
        name = model.geom(g).name
        prefixed = [code for prefix, code in _PREFIX_CODES if name.startswith(prefix)]
        owner[g] = prefixed[0] if prefixed else _GEOM_CODES.get(name, OTHER)
    objects = []
    for i in range(num_objects):
        body, qpos, dof = free_body(f"obj:{i}")
        weld = find(mujoco.mjtObj.mjOBJ_EQUALITY, f"suction:attach:{i}")
        geoms = np.flatnonzero(model.geom_bodyid == body)
        owner[geoms] = i
        objects.append(BodyIds(body, qpos, dof, weld, geoms))
    return ModelIds(
        pj_hand=hand("pj"),
        suction_hand=hand("suction"),
        pj_joints=tuple(int(model.jnt_qposadr[j]) for j in joints),
        pj_finger_dofs=tuple(int(model.jnt_dofadr[j]) for j in joints),
        pj_servos=tuple(find(mujoco.mjtObj.mjOBJ_ACTUATOR, f"pj:servo:{s}") for s in "lr"),
        cup_geom=find(mujoco.mjtObj.mjOBJ_GEOM, "suction:cup"),
        geom_owner=owner,
        objects=tuple(objects),
    )
