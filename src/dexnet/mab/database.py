"""Prior databases of labelled grasps (thesis 3.2).

Per object: K antipodal grasps with their features and the number Z of force-closure
successes in N perturbed draws.

A database is a directory::

    ROOT/config.json            the PriorDatabaseConfig that made it (checked on reuse)
    ROOT/objects/<key>.npz      one object's grasps, features and counts (key's "/" → "__")
    ROOT/failures.json          objects that could not be labelled, with the reason

Objects are labelled independently (seeded by the config's seed and the object key), written
atomically, and skipped when their file exists, so an interrupted build resumes where it
stopped and the bytes do not depend on the executor or the worker count. Objects with fewer
than ``min_grasps`` antipodal grasps (too large for the jaws, too thin to sample) are
recorded as failures, not silently dropped.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from dexnet.config import ObjectConfig
from dexnet.errors import ConfigError, DexnetError
from dexnet.mab.features import PATCH_SIZE, PATCH_WIDTH, GraspFeatures, grasp_features

__all__ = [
    "LabelledGrasps",
    "PriorDatabase",
    "PriorDatabaseConfig",
    "build_database",
    "label_object",
]


class PriorDatabaseConfig(BaseModel):
    """How each object of a prior database is labelled (thesis 3.2.2, 3.5)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    grasps_per_object: int = Field(250, ge=1, description="K antipodal grasps [3.2.2: ≤ 250].")
    draws: int = Field(
        100,
        ge=1,
        description="N perturbed draws per grasp [3.2.2: 500; 100 here: 2 cores, not 1,500 VMs].",
    )
    min_grasps: int = Field(10, ge=1, description="Fewer antipodal grasps: a failure.")
    patch_size: int = Field(PATCH_SIZE, ge=3, description="Depthmap pixels per side.")
    patch_width: float = Field(PATCH_WIDTH, gt=0, description="Depthmap side, m.")
    sigma_translation: float = Field(0.005, ge=0, description="σ_t, m [3.5].")
    sigma_rotation: float = Field(0.1, ge=0, description="σ_r, rad [3.5].")
    sigma_friction: float = Field(0.1, ge=0, description="σ_γ [3.5].")
    friction_coef: float = Field(0.5, ge=0, description="Nominal γ [3.1].")
    seed: int = Field(0, description="Global seed (grasps and draws per object derive from it).")
    objects: ObjectConfig = Field(
        ObjectConfig(rescale="min_extent", rescale_to=0.04, rescale_only_shrinks=True),
        description="Normalization: smallest extent fit within the jaws [3.2.1: within the "
        "gripper width], as the training datasets (0.04 m of the YuMi's 0.05 m opening).",
    )

    def uncertainty(self):
        """The perturbations as a :class:`~dexnet.config.RobustQualityConfig`."""
        from dexnet.mab.rewards import uncertainty_config

        return uncertainty_config(
            self.sigma_translation, self.sigma_rotation, self.sigma_friction, self.friction_coef
        )


@dataclass(frozen=True)
class LabelledGrasps:
    """One object's grasps with features and force-closure counts.

    Attributes
    ----------
    key : str
    centers, axes : (K, 3) float64
        Grasp centers (m) and unit axes, object frame.
    width : float
        Opening, m.
    features : GraspFeatures
    successes : (K,) int64
        Z: force-closure draws out of ``draws``.
    draws : int
        N.
    """

    key: str
    centers: np.ndarray
    axes: np.ndarray
    width: float
    features: GraspFeatures
    successes: np.ndarray
    draws: int

    def __len__(self) -> int:
        return len(self.centers)

    @property
    def probability(self) -> np.ndarray:
        """(K,) Z / N."""
        return self.successes / self.draws

    def grasps(self):
        """The grasps as :class:`~dexnet.grasps.ParallelJawGrasp` (object frame)."""
        from dexnet.grasps import ParallelJawGrasp

        return [
            ParallelJawGrasp(c, a, self.width) for c, a in zip(self.centers, self.axes, strict=True)
        ]

    def save(self, path: Path) -> None:
        """Write atomically (a temporary file renamed into place)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp.npz")
        f = self.features
        np.savez_compressed(
            tmp,
            key=self.key,
            centers=self.centers,
            axes=self.axes,
            width=self.width,
            params=f.params,
            depthmaps=f.depthmaps.astype(np.float32),
            found=f.found,
            patch_width=f.width,
            successes=self.successes,
            draws=self.draws,
        )
        os.replace(tmp, path)

    @classmethod
    def load(cls, path: Path) -> LabelledGrasps:
        """Read one object's file.

        Raises
        ------
        DexnetError
            The file is unreadable or incomplete (a corrupt shard: delete it to relabel).
        """
        try:
            with np.load(path) as data:
                features = GraspFeatures(
                    data["params"], data["depthmaps"], data["found"], float(data["patch_width"])
                )
                successes = data["successes"].astype(np.int64)
                return cls(
                    str(data["key"]),
                    data["centers"],
                    data["axes"],
                    float(data["width"]),
                    features,
                    successes,
                    int(data["draws"]),
                )
        except (OSError, KeyError, ValueError) as exc:
            raise DexnetError(
                f"{path}: unreadable prior-database file ({exc}); delete it and "
                "rerun the build to relabel that object"
            ) from exc


def label_object(key: str, config: PriorDatabaseConfig, gripper=None) -> LabelledGrasps:
    """Sample, featurize and label one object's grasps (seeded by ``config.seed`` and ``key``).

    Raises
    ------
    DexnetError
        The object does not load, or has fewer than ``config.min_grasps`` antipodal grasps.
    """
    import dexnet.objects
    from dexnet.data.seeding import derive_rng
    from dexnet.grippers import ParallelJawGripper
    from dexnet.mab.rewards import ForceClosureArms
    from dexnet.sampling import antipodal_grasps

    gripper = gripper or ParallelJawGripper.yumi()
    obj = dexnet.objects.load(key, config.objects)
    grasps = antipodal_grasps(
        obj, gripper, config.grasps_per_object, rng=derive_rng(config.seed, "mab-grasps", key)
    )
    if len(grasps) < config.min_grasps:
        raise DexnetError(
            f"{key}: {len(grasps)} antipodal grasps, fewer than the "
            f"{config.min_grasps} a prior needs"
        )
    features = grasp_features(obj, grasps, gripper, config.patch_size, config.patch_width)
    keep = np.flatnonzero(features.found)
    grasps = [grasps[i] for i in keep]
    features = features.subset(keep)
    arms = ForceClosureArms(
        obj, grasps, gripper, derive_rng(config.seed, "mab-draws", key), config.uncertainty()
    )
    counts = arms.draw(np.arange(len(grasps)), config.draws, arms.rng).sum(axis=1)
    return LabelledGrasps(
        key=key,
        centers=np.array([g.center for g in grasps]),
        axes=np.array([g.axis for g in grasps]),
        width=float(gripper.max_width),
        features=features,
        successes=counts.astype(np.int64),
        draws=config.draws,
    )


def _file_name(key: str) -> str:
    return key.replace("/", "__") + ".npz"


class PriorDatabase:
    """A prior database directory (see the module docstring)."""

    def __init__(self, root: str | Path):
        self.root = Path(root)
        config_path = self.root / "config.json"
        if not config_path.is_file():
            raise DexnetError(
                f"{self.root} is not a prior database (no config.json); "
                "build one with `dexnet bandits database`"
            )
        self.config = PriorDatabaseConfig.model_validate_json(config_path.read_text())

    def path(self, key: str) -> Path:
        """Where object ``key``'s file lives."""
        return self.root / "objects" / _file_name(key)

    def keys(self) -> list[str]:
        """Keys of the labelled objects, sorted."""
        names = sorted(
            p.name for p in (self.root / "objects").glob("*.npz") if not p.name.endswith(".tmp.npz")
        )
        return [n[: -len(".npz")].replace("__", "/") for n in names]

    def load(self, key: str) -> LabelledGrasps:
        """One object's labelled grasps."""
        path = self.path(key)
        if not path.is_file():
            raise DexnetError(f"object {key!r} is not in the prior database {self.root}")
        return LabelledGrasps.load(path)

    def failures(self) -> dict[str, str]:
        """Objects that could not be labelled, key → reason."""
        path = self.root / "failures.json"
        return json.loads(path.read_text()) if path.is_file() else {}


@dataclass(frozen=True)
class BuildReport:
    """What :func:`build_database` did: objects labelled now, found done, and failed."""

    built: int
    reused: int
    failed: dict


def _label_and_save(key: str, config_json: str, root: str) -> int:
    config = PriorDatabaseConfig.model_validate_json(config_json)
    labelled = label_object(key, config)
    labelled.save(Path(root) / "objects" / _file_name(key))
    return len(labelled)


def build_database(
    root: str | Path,
    keys: list[str],
    config: PriorDatabaseConfig | None = None,
    executor: str = "local",
    workers: int | None = None,
    progress=None,
) -> BuildReport:
    """Label ``keys`` into the database at ``root`` (created, or resumed).

    Parameters
    ----------
    root : str or Path
    keys : list of str
        Object keys.
    config : PriorDatabaseConfig, optional
        Must equal the existing database's, if ``root`` holds one.
    executor, workers
        :func:`dexnet.data.executors.get_executor` (``inline``, ``local``, ``ray``).
    progress : callable, optional
        ``progress(done, total)`` after each object.

    Raises
    ------
    ConfigError
        ``root`` holds a database made with another config.
    """
    from dexnet.data.executors import TaskFailure, get_executor

    root = Path(root)
    config = config or PriorDatabaseConfig()
    config_path = root / "config.json"
    if config_path.is_file():
        existing = PriorDatabaseConfig.model_validate_json(config_path.read_text())
        if existing != config:
            raise ConfigError(
                f"{root} was built with another config ({existing.model_dump()}); "
                "use a new directory or the same settings"
            )
    root.mkdir(parents=True, exist_ok=True)
    config_path.write_text(config.model_dump_json(indent=1) + "\n")
    failures_path = root / "failures.json"
    failures = json.loads(failures_path.read_text()) if failures_path.is_file() else {}
    todo = [
        k for k in keys if not (root / "objects" / _file_name(k)).is_file() and k not in failures
    ]
    reused = len(keys) - len(todo)
    built = 0
    pool = get_executor(executor, workers)
    task = partial(_label_and_save, config_json=config.model_dump_json(), root=str(root))
    try:
        for done, (key, result) in enumerate(pool.map(task, todo), start=1):
            if isinstance(result, TaskFailure):
                failures[key] = result.error
                failures_path.write_text(json.dumps(dict(sorted(failures.items())), indent=1))
            else:
                built += 1
            if progress is not None:
                progress(reused + done, len(keys))
    finally:
        pool.close()
    return BuildReport(
        built=built, reused=reused, failed={k: failures[k] for k in keys if k in failures}
    )
