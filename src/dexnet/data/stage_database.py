"""Database stage for one object: normalize, stable poses, grasps, robust metrics.

Pure function of (object key, config, seed): every random draw comes from
:func:`dexnet.data.seeding.derive_rng` with the stage, key and gripper in the name, so the
result is the same on any worker. Parts already in the existing record with the same
fingerprint are kept (adding a gripper or changing one metric config recomputes only that).
"""

from __future__ import annotations

import numpy as np

import dexnet
from dexnet.data.config import GenerationConfig, fingerprint
from dexnet.data.seeding import derive_rng
from dexnet.grasps import grasp_frames

__all__ = ["ALGORITHM_VERSIONS", "build_object_record", "grasps_of", "object_fingerprint"]


#: Versions of the algorithms behind a record, part of its fingerprints: bump one when its
#: results change, so a resumed run recomputes the records instead of reusing stale ones.
ALGORITHM_VERSIONS = {
    "stable_poses": 2,  # 2: rests equal up to a spin about the table normal merged (issue 15)
    "parallel_jaw": 2,  # 2: friction pyramids oriented as the original code's (issue 15)
    "suction": 1,
}


def object_fingerprint(config: GenerationConfig) -> str:
    """What the object part (mesh, mass properties, stable poses) depends on.

    Which objects a run selects (``database.keys``, ``database.limit``) is not part of it:
    adding objects to a run reuses the records of the objects already there.
    """
    version = ALGORITHM_VERSIONS["stable_poses"]
    return fingerprint(config.objects, config.stable_poses, _per_object(config)) + f"-p{version}"


def _per_object(config: GenerationConfig):
    """The database section without the object selection."""
    return config.database.model_copy(update={"keys": None, "limit": None})


def build_object_record(key: str, config: GenerationConfig, existing: dict | None = None) -> dict:
    """Compute (or complete) the database record of one object.

    Parameters
    ----------
    key : str
        Object key of ``config.database.source``.
    config : GenerationConfig
    existing : dict, optional
        The stored record, whose up-to-date parts are reused.

    Returns
    -------
    dict
        Nested record for :func:`dexnet.data.database.write_record`.
    """
    prefix = key.split("/", 1)[0]  # keys of registered sources load from their own source
    spec = prefix if prefix in dexnet.objects.source_names() else config.database.source
    obj = dexnet.objects.get_source(spec).load(key, config.objects)
    poses = dexnet.objects.stable_poses(obj, config.stable_poses)[
        : config.database.max_stable_poses
    ]
    fp = object_fingerprint(config)
    same_object = existing is not None and existing["@attrs"].get("fingerprint") == fp
    props = obj.mass_properties
    record = {
        "@attrs": {
            "key": key,
            "source": obj.source,
            "scale": obj.scale,
            "mass": props.mass,
            "volume": props.volume,
            "watertight": obj.watertight,
            "mass_method": props.method,
            "fingerprint": fp,
            "object_config": config.objects.model_dump_json(),
            "dexnet": dexnet.__version__,
        },
        "mesh": {"vertices": obj.mesh.vertices, "faces": obj.mesh.faces},
        "center_of_mass": props.center_of_mass,
        "inertia": props.inertia,
        "stable_poses": {
            "T_table_obj": np.array([p.T_table_obj for p in poses]).reshape(-1, 4, 4),
            "probabilities": np.array([p.probability for p in poses]),
        },
        "grippers": {},
    }
    old_grippers = existing.get("grippers", {}) if same_object else {}
    for name in config.database.grippers:
        gripper_fp = _gripper_fingerprint(name, config)
        old = old_grippers.get(name)
        if old is not None and old["@attrs"].get("fingerprint") == gripper_fp:
            record["grippers"][name] = old
            continue
        build = _parallel_jaw_part if name != "suction" else _suction_part
        part = build(obj, poses, name, config)
        part["@attrs"]["fingerprint"] = gripper_fp
        record["grippers"][name] = part
    return record


def _gripper_fingerprint(name: str, config: GenerationConfig) -> str:
    gripper = dexnet.grippers.get_gripper(name)
    quality = config.suction_quality if name == "suction" else config.robust_quality
    version = ALGORITHM_VERSIONS["suction" if name == "suction" else "parallel_jaw"]
    return fingerprint(gripper, quality, _per_object(config)) + f"-{config.seed}-v{version}"


def _down(T_table_obj: np.ndarray) -> np.ndarray:
    """Gravity (table -z) in the object frame."""
    return T_table_obj[:3, :3].T @ np.array([0.0, 0.0, -1.0])


def _parallel_jaw_part(obj, poses, name: str, config: GenerationConfig) -> dict:
    from dexnet.grippers import GripperCollisionChecker
    from dexnet.quality import robust
    from dexnet.sampling import AntipodalSamplerConfig, antipodal_grasps

    gripper = dexnet.grippers.get_gripper(name)
    sampler = AntipodalSamplerConfig(selection="random_order")  # uniform candidates [4.1]
    grasps = antipodal_grasps(
        obj,
        gripper,
        config.database.num_grasps,
        rng=derive_rng(config.seed, "grasps", obj.key, name),
        config=sampler,
    )
    quality = config.robust_quality
    result = robust(
        quality.metric,
        obj,
        grasps,
        gripper,
        quality,
        derive_rng(config.seed, "robust", obj.key, name),
    )
    metric = f"robust_{quality.metric}"
    centers = np.array([g.center for g in grasps]).reshape(-1, 3)
    axes = np.array([g.axis for g in grasps]).reshape(-1, 3)
    part = {
        "@attrs": {
            "gripper": gripper.model_dump_json(),
            "config": quality.model_dump_json(),
            "kind": "parallel_jaw",
            "label_metric": metric,
            "label_threshold": quality.label_threshold,
        },
        "centers": centers,
        "axes": axes,
        "widths": np.array([g.width for g in grasps]).reshape(-1),
        "metrics": {metric: result.mean, f"{metric}_std_error": result.std_error},
        "poses": {},
    }
    checker = GripperCollisionChecker(gripper, obj.mesh) if grasps else None
    tolerance = np.sin(config.database.axis_table_tolerance)
    for p, pose in enumerate(poses):
        down = _down(pose.T_table_obj)
        aligned = np.abs(axes @ down) <= tolerance
        angles = np.array([g.with_approach(down).approach_angle for g in grasps]).reshape(-1)
        free = np.zeros(len(grasps), dtype=bool)
        if grasps:
            frames = grasp_frames(centers, axes, angles)
            free = ~checker.collides(frames) & ~checker.table_collides(frames, pose.T_table_obj)
        part["poses"][str(p)] = {
            "approach_angles": angles,
            "aligned": aligned,
            "collision_free": free,
        }
    return part


def _suction_part(obj, poses, name: str, config: GenerationConfig) -> dict:
    from dexnet.grippers.suction_collision import SuctionCollisionChecker
    from dexnet.quality.suction import robust_suction, seal_grasps
    from dexnet.sampling import suction_grasps

    cup = dexnet.grippers.get_gripper(name)
    grasps = suction_grasps(
        obj, cup, config.database.num_grasps, rng=derive_rng(config.seed, "grasps", obj.key, name)
    )
    quality = config.suction_quality
    points = np.array([g.point for g in grasps]).reshape(-1, 3)
    approaches = np.array([g.approach for g in grasps]).reshape(-1, 3)
    part = {
        "@attrs": {
            "gripper": cup.model_dump_json(),
            "config": quality.model_dump_json(),
            "kind": "suction",
            "label_metric": "robust_wrench_resistance",
            "label_threshold": quality.label_threshold,
        },
        "points": points,
        "approaches": approaches,
        "metrics": {},
        "poses": {},
    }
    if grasps:
        seal = seal_grasps(obj, cup, points, approaches)
        part["metrics"] = {"seal": seal.sealed, "spring_stretch": seal.max_stretch}
        checker = SuctionCollisionChecker(cup, obj.mesh)
        housing_free = ~checker.collides(seal.apex, approaches)
    for p, pose in enumerate(poses):
        if not grasps:
            part["poses"][str(p)] = {
                "robust_wrench_resistance": np.zeros(0),
                "collision_free": np.zeros(0, bool),
            }
            continue
        down = _down(pose.T_table_obj)
        rwr = robust_suction(
            obj,
            cup,
            grasps,
            quality,
            derive_rng(config.seed, "robust", obj.key, name, p),
            down=down,
        )
        free = housing_free & ~checker.table_collides(seal.apex, approaches, pose.T_table_obj)
        part["poses"][str(p)] = {
            "robust_wrench_resistance": rwr.mean,
            "robust_wrench_resistance_std_error": rwr.std_error,
            "collision_free": free,
        }
    return part


def grasps_of(record: dict, gripper: str, pose: int) -> dict:
    """Arrays of one gripper's grasps for one stable pose (the dataset stage's input).

    Parameters
    ----------
    record : dict
        An object record as read from the :class:`~dexnet.data.ObjectDatabase` (layout:
        :mod:`dexnet.data.database`).
    gripper : str
        Gripper name under ``record["grippers"]`` (``"yumi"``, ``"suction"``, ...).
    pose : int
        Stable pose index of the object.

    Returns
    -------
    dict
        ``kind`` (str), ``threshold`` (float, the label threshold on ``metric``),
        ``metric`` (G,) float (parallel jaw: the pose-independent robust label metric;
        suction: this pose's robust wrench resistance), ``collision_free`` (G,) bool (this
        pose, gripper and table), and for parallel jaw ``centers`` (G, 3) and ``axes``
        (G, 3, unit) float64 in meters, object frame, ``widths`` (G,) float64 meters,
        ``approach_angles`` (G,) float64 radians (approach about the axis that points
        along gravity in this pose), ``aligned`` (G,) bool (axis parallel to the table
        within ``axis_table_tolerance``); for suction ``points`` (G, 3) float64 meters and
        ``approaches`` (G, 3, unit) float64, object frame.
    """
    part = record["grippers"][gripper]
    attrs = part["@attrs"]
    per_pose = part["poses"][str(pose)]
    out = {
        "kind": attrs["kind"],
        "threshold": float(attrs["label_threshold"]),
        "collision_free": per_pose["collision_free"].astype(bool),
    }
    if attrs["kind"] == "parallel_jaw":
        out.update(
            centers=part["centers"],
            axes=part["axes"],
            widths=part["widths"],
            approach_angles=per_pose["approach_angles"],
            aligned=per_pose["aligned"].astype(bool),
            metric=part["metrics"][attrs["label_metric"]],
        )
    else:
        out.update(
            points=part["points"],
            approaches=part["approaches"],
            metric=per_pose["robust_wrench_resistance"],
        )
    return out
