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

:func:`refeature_database` recomputes the features of a database's stored grasps into a new
directory (e.g. after a change of depthmap projection) without relabelling: the grasps and
the counts do not depend on the features, so the result equals a fresh build.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np
from pydantic import Field, field_validator

from dexnet.config import DexnetModel, ObjectConfig
from dexnet.errors import ConfigError, DatasetError
from dexnet.mab.features import (
    PATCH_SIZE,
    PATCH_WIDTH,
    PROJECTIONS,
    GraspFeatures,
    grasp_features,
)

__all__ = [
    "LabelledGrasps",
    "PriorDatabase",
    "PriorDatabaseConfig",
    "build_database",
    "label_object",
    "refeature_database",
]


class PriorDatabaseConfig(DexnetModel):
    """How each object of a prior database is labelled (thesis 3.2.2, 3.5)."""

    grasps_per_object: int = Field(250, ge=1, description="K antipodal grasps [3.2.2: ≤ 250].")
    draws: int = Field(
        100,
        ge=1,
        description="N perturbed draws per grasp [3.2.2: 500; 100 here: 2 cores, not 1,500 VMs].",
    )
    min_grasps: int = Field(10, ge=1, description="Fewer antipodal grasps: a failure.")
    patch_size: int = Field(PATCH_SIZE, ge=3, description="Depthmap pixels per side.")
    patch_width: float = Field(PATCH_WIDTH, gt=0, description="Depthmap side, m.")
    projection: str = Field(
        "axis",
        description="Depthmaps projected along the jaws' closing direction ('axis', Fig. 3.2) "
        "or toward the center of mass ('center_of_mass', 3.3.1's text); databases written "
        "before this field are 'center_of_mass'.",
    )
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

    @field_validator("projection")
    @classmethod
    def _known_projection(cls, value: str) -> str:
        if value not in PROJECTIONS:
            raise ValueError(f"projection must be one of {PROJECTIONS}, got {value!r}")
        return value

    @classmethod
    def read(cls, path: Path) -> PriorDatabaseConfig:
        """A database's ``config.json`` (one from before ``projection`` existed: center of mass)."""
        raw = json.loads(Path(path).read_text())
        raw.setdefault("projection", "center_of_mass")
        return cls.model_validate(raw)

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
        DatasetError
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
            raise DatasetError(
                f"{path}: unreadable prior-database file ({exc}); delete it and "
                "rerun the build to relabel that object"
            ) from exc


def label_object(key: str, config: PriorDatabaseConfig, gripper=None) -> LabelledGrasps:
    """Sample, featurize and label one object's grasps (seeded by ``config.seed`` and ``key``).

    Parameters
    ----------
    key : str
        Object key (normalized by ``config.objects``).
    config : PriorDatabaseConfig
        Grasps per object, draws, perturbations, depthmap settings and seed.
    gripper : ParallelJawGripper, optional
        Samples and closes the grasps; None uses the YuMi.

    Returns
    -------
    LabelledGrasps
        The sampled grasps whose jaws both met the object (object frame, meters), their
        features and their force-closure counts out of ``config.draws``.

    Raises
    ------
    DatasetError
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
        raise DatasetError(
            f"{key}: {len(grasps)} antipodal grasps, fewer than the "
            f"{config.min_grasps} a prior needs"
        )
    features = grasp_features(
        obj, grasps, gripper, config.patch_size, config.patch_width, config.projection
    )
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
            raise DatasetError(
                f"{self.root} is not a prior database (no config.json); "
                "build one with `dexnet bandits database`"
            )
        self.config = PriorDatabaseConfig.read(config_path)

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
            raise DatasetError(f"object {key!r} is not in the prior database {self.root}")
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
    root = Path(root)
    config = config or PriorDatabaseConfig()
    _open(root, config, "was built with another config; use a new directory or the same settings")
    failures_path = root / "failures.json"
    failures = json.loads(failures_path.read_text()) if failures_path.is_file() else {}
    todo = [
        k for k in keys if not (root / "objects" / _file_name(k)).is_file() and k not in failures
    ]
    reused = len(keys) - len(todo)
    task = partial(_label_and_save, config_json=config.model_dump_json(), root=str(root))
    built = _run_objects(task, todo, reused, len(keys), failures, failures_path, executor, workers,
                         progress)  # fmt: skip
    return BuildReport(
        built=built, reused=reused, failed={k: failures[k] for k in keys if k in failures}
    )


def _refeature_and_save(key: str, source: str, config_json: str, root: str) -> int:
    import dexnet.objects
    from dexnet.grippers import ParallelJawGripper

    config = PriorDatabaseConfig.model_validate_json(config_json)
    old = PriorDatabase(source).load(key)
    obj = dexnet.objects.load(key, config.objects)
    features = grasp_features(
        obj,
        old.grasps(),
        ParallelJawGripper.yumi(),
        config.patch_size,
        config.patch_width,
        config.projection,
    )
    if not features.found.all():  # the stored grasps all closed on this object when labelled
        raise DatasetError(f"{key}: stored grasps no longer close on the object; relabel it")
    new = LabelledGrasps(
        old.key, old.centers, old.axes, old.width, features, old.successes, old.draws
    )
    new.save(Path(root) / "objects" / _file_name(key))
    return len(new)


def refeature_database(
    source: str | Path,
    root: str | Path,
    projection: str = "axis",
    executor: str = "local",
    workers: int | None = None,
    progress=None,
) -> BuildReport:
    """Copy database ``source`` into ``root`` with features recomputed (counts kept); resumes.

    Parameters
    ----------
    source : str or Path
        An existing database (left untouched).
    root : str or Path
        The new database: ``source``'s config with ``projection``.
    projection : str
        :data:`~dexnet.mab.features.PROJECTIONS`.
    executor, workers, progress
        As :func:`build_database`.
    """
    source, root = Path(source), Path(root)
    if source.resolve() == root.resolve():
        raise ConfigError("refeature into a new directory: the source stays as it is")
    old = PriorDatabase(source)
    config = old.config.model_copy(update={"projection": projection})
    config = PriorDatabaseConfig.model_validate(config.model_dump())
    _open(root, config, "holds a database with another config; use a new directory")
    failures = old.failures()
    keys = old.keys()
    todo = [k for k in keys if not (root / "objects" / _file_name(k)).is_file()]
    reused = len(keys) - len(todo)
    task = partial(
        _refeature_and_save,
        source=str(source),
        config_json=config.model_dump_json(),
        root=str(root),
    )
    failures_path = root / "failures.json"
    failures_path.write_text(json.dumps(dict(sorted(failures.items())), indent=1))
    built = _run_objects(task, todo, reused, len(keys), failures, failures_path, executor, workers,
                         progress)  # fmt: skip
    return BuildReport(built=built, reused=reused, failed=failures)


def _open(root: Path, config: PriorDatabaseConfig, mismatch: str) -> None:
    """Create ``root`` with ``config``, or check that it holds a database with that config."""
    config_path = root / "config.json"
    if config_path.is_file():
        existing = PriorDatabaseConfig.read(config_path)
        if existing != config:
            raise ConfigError(f"{root} {mismatch} (it has {existing.model_dump()})")
    root.mkdir(parents=True, exist_ok=True)
    config_path.write_text(config.model_dump_json(indent=1) + "\n")


def _run_objects(task, todo, reused, total, failures, failures_path, executor, workers, progress):
    """Run ``task`` on every key of ``todo``; failures recorded (and written) as they come.

    Returns the number of objects done.
    """
    from dexnet.data.executors import TaskFailure, get_executor

    built = 0
    pool = get_executor(executor, workers)
    try:
        for done, (key, result) in enumerate(pool.map(task, todo), start=1):
            if isinstance(result, TaskFailure):
                failures[key] = result.error
                failures_path.write_text(json.dumps(dict(sorted(failures.items())), indent=1))
            else:
                built += 1
            if progress is not None:
                progress(reused + done, total)
    finally:
        pool.close()
    return built
