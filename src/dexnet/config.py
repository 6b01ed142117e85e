"""Typed configuration models; defaults are the thesis values (section noted per field).

Every model is a frozen pydantic model that rejects unknown keys, so a typo in a YAML file is
an error naming the key rather than a silently ignored setting. Load and save with
:func:`load_config` / :func:`save_config`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal, TypeVar

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from dexnet.constants import DEFAULT_MASS
from dexnet.errors import ConfigError

__all__ = [
    "SECTIONS",
    "DexnetConfig",
    "DexnetModel",
    "ObjectConfig",
    "RobustQualityConfig",
    "StablePoseConfig",
    "SuctionQualityConfig",
    "load_config",
    "save_config",
    "section_data",
    "section_model",
    "update_config",
]


class DexnetModel(BaseModel):
    """Base of every dexnet configuration: frozen, and unknown keys are errors.

    A typo in a YAML file then names the key instead of being ignored.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)


class ObjectConfig(DexnetModel):
    """How meshes become objects: units, repair, frame, center of mass, size, mass."""

    scale: float | None = Field(
        None,
        gt=0,
        description="Factor converting the file's units to meters (e.g. 0.001 for mm). "
        "None: the file is taken to be in meters and implausible sizes are refused.",
    )
    repair: bool = Field(True, description="Merge vertices, drop bad faces, fix winding.")
    frame: Literal["pca", "none"] = Field(
        "pca", description="'pca': principal axes, origin at the COM [3.2.1]; 'none': keep."
    )
    pca_weighting: Literal["vertices", "area"] = Field(
        "vertices",
        description="PCA of the vertices as in the thesis [3.2.1], or of the surface area "
        "(independent of tessellation).",
    )
    center_of_mass: Literal["bbox", "centroid"] = Field(
        "bbox",
        description="COM at the bounding-box center as in Dex-Net 2.0 [4.2.2], or at the "
        "volume centroid (convex hull's for open meshes).",
    )
    rescale: Literal["none", "min_extent", "max_extent", "diagonal"] = Field(
        "none",
        description="Bounding-box measure set to rescale_to. Dex-Net 2.0 uses 'min_extent' "
        "with the gripper width [4.2.2]; the default keeps the true size.",
    )
    rescale_to: float = Field(0.05, gt=0, description="Meters; YuMi opening width [4.2.2].")
    rescale_only_shrinks: bool = Field(
        False,
        description='Apply the rescale rule only to objects larger than rescale_to ("fit '
        'within the gripper width" [4.2.2]); smaller ones keep their size.',
    )
    mass: float = Field(
        DEFAULT_MASS,
        gt=0,
        description="Kilograms; 1.0 as in [4.2.2, 7.7.3]. With density set: the most an "
        "object weighs.",
    )
    density: float | None = Field(
        None,
        gt=0,
        description="kg/m³. When set, an object weighs density × its volume (its convex "
        "hull's when open), at most `mass`; None: every object weighs `mass` [4.2.2].",
    )
    allow_open: bool = Field(
        True,
        description="Accept meshes that are not closed, with convex-hull mass properties; "
        "False refuses them.",
    )


class StablePoseConfig(DexnetModel):
    """Quasi-static stable resting poses on a plane [4.1, ref 49]."""

    min_probability: float = Field(
        0.01, ge=0, lt=1, description="Drop poses at or below this probability (orig 0.01)."
    )
    max_poses: int | None = Field(None, ge=1, description="Keep at most this many, likeliest.")


class RobustQualityConfig(DexnetModel):
    """Monte-Carlo robust grasp quality (thesis eq. 2.2.4, 3.2, 4.1; DESIGN section 5).

    Perturbations are zero-mean Gaussians: the grasp pose and the object pose on se(3)
    (translation σ in meters, rotation σ in radians), the friction coefficient (truncated to
    [0, 1]) and the center of mass. Defaults lie inside the Dex-Net 2.0 ranges of DESIGN.md
    (gripper σ_t 0.001–0.005, object σ_t 0.005–0.01); the original configs varied them by
    dataset.
    """

    metric: Literal["ferrari_canny", "force_closure", "wrench_resistance"] = Field(
        "ferrari_canny", description="Metric averaged over the samples (2.0: ferrari_canny)."
    )
    num_samples: int = Field(25, ge=1, description="Samples per grasp [orig: 25].")
    friction_coef: float = Field(0.5, ge=0, description="Nominal μ [4.1].")
    friction_sigma: float = Field(0.1, ge=0, description="σ_γ [4.1, 5.3.5].")
    grasp_sigma_translation: float = Field(0.0025, ge=0, description="Gripper σ_t, m.")
    grasp_sigma_rotation: float = Field(0.001, ge=0, description="Gripper σ_r, rad [orig].")
    object_sigma_translation: float = Field(0.005, ge=0, description="Object σ_t, m [orig].")
    object_sigma_rotation: float = Field(0.01, ge=0, description="Object σ_r, rad [orig].")
    com_sigma: float = Field(
        0.0, ge=0, description="Center-of-mass σ, m (parallel-jaw labels: not perturbed)."
    )
    label_threshold: float = Field(
        0.002, ge=0, description="Positive label: robust metric above this [4.2: δ = 0.002]."
    )


class SuctionQualityConfig(DexnetModel):
    """Robust suction wrench resistance (Dex-Net 3.0, thesis 7.2.3, 7.7.3, 7.7.4).

    All σ are standard deviations of zero-mean Gaussians (the thesis writes N(0, σ I)):
    the disturbing wrench is gravity on the object's mass plus force noise; the target point
    and approach are perturbed, as are the object pose (se(3)) and center of mass.
    """

    num_samples: int = Field(25, ge=1, description="Samples per grasp [7.7.4].")
    friction_coef: float = Field(0.5, ge=0, description="Nominal μ [7.7.3].")
    friction_sigma: float = Field(0.1, ge=0, description="σ of μ, truncated to [0, 1].")
    wrench_sigma: float = Field(0.01, ge=0, description="Force noise σ, N [7.7.3].")
    point_sigma: float = Field(0.001, ge=0, description="Target point σ, m [7.7.3].")
    approach_sigma: float = Field(0.1, ge=0, description="Approach rotation σ, rad [7.7.3].")
    object_sigma_translation: float = Field(0.001, ge=0, description="Object σ_t, m [7.7.3].")
    object_sigma_rotation: float = Field(0.1, ge=0, description="Object σ_r, rad [7.7.3].")
    com_sigma: float = Field(0.0025, ge=0, description="Center-of-mass σ, m [7.7.3].")
    mass: float | None = Field(
        0.25,
        gt=0,
        description="Mass whose weight the seal must resist, kg: 0.25, the YuMi payload of the "
        "physical trials and the physics benchmark's object mass, for which the cup's ring "
        "limits are set (dexnet.grippers.suction.ring_limits; the thesis uses 1 kg [7.7.3], "
        "more than the 0.9 kg cup holds). Objects keep their mass, so the parallel-jaw labels "
        "of the same database are reused. None = the object's mass (objects.mass).",
    )
    label_threshold: float = Field(0.5, ge=0, le=1, description="Positive: RWR > τ [7.7.4].")


class DexnetConfig(DexnetModel):
    """Top-level configuration file: one section per stage."""

    seed: int = Field(0, ge=0, description="Global seed; stages derive their generators.")
    objects: ObjectConfig = ObjectConfig()
    stable_poses: StablePoseConfig = StablePoseConfig()
    robust_quality: RobustQualityConfig = RobustQualityConfig()
    suction_quality: SuctionQualityConfig = SuctionQualityConfig()

    @model_validator(mode="after")
    def _check_rescale(self) -> DexnetConfig:
        if self.objects.rescale != "none" and self.objects.frame == "none":
            raise ValueError(
                f"objects.rescale={self.objects.rescale!r} needs objects.frame='pca' "
                "(extents are measured along the principal axes)"
            )
        return self


_M = TypeVar("_M", bound=BaseModel)


#: Sections of one combined configuration file (``dexnet config show``): name -> (the model,
#: as ``module:Class`` so nothing heavy is imported until asked, and the commands that read
#: the section from ``--config``; None: printed for reference, no command reads it yet).
SECTIONS: dict[str, tuple[str, str | None]] = {
    "generation": ("dexnet.data.config:GenerationConfig", "objects, grasps, generate"),
    "training": ("dexnet.learn.config:TrainingConfig", "train"),
    "policies": ("dexnet.policy.config:PolicySettings", "plan"),
    "simulation": ("dexnet.sim.config:SimConfig", None),
    "tabletop": ("dexnet.bench.tabletop:TabletopConfig", "bench tabletop"),
    "bin": ("dexnet.bench.bin:BinBenchConfig", "bench bin"),
    "service": ("dexnet.serve.app:ServeConfig", "serve"),
}


def section_model(name: str) -> type[BaseModel]:
    """The model class of combined-file section ``name`` (imports its package).

    Raises
    ------
    ConfigError
        Unknown section (the known ones are listed).
    """
    import importlib

    if name not in SECTIONS:
        raise ConfigError(f"unknown config section {name!r}; sections: {', '.join(SECTIONS)}")
    module, _, cls = SECTIONS[name][0].partition(":")
    return getattr(importlib.import_module(module), cls)


def load_config(
    path: str | Path | None, model: type[_M] = DexnetConfig, section: str | None = None
) -> _M:
    """Load a YAML file into ``model``; ``None`` gives the defaults.

    Parameters
    ----------
    path : path or None
        YAML file: either ``model``'s fields at the top level, or a combined file whose top
        level holds only sections of :data:`SECTIONS` (as ``dexnet config show`` writes).
    model : pydantic model class
    section : str, optional
        The section of a combined file that holds ``model`` (absent: the defaults).

    Raises
    ------
    ConfigError
        Missing file, invalid YAML, unknown keys or invalid values (all named).
    """
    if path is None:
        return model()
    data = _read_yaml(Path(path))
    if section is not None and data and set(data) <= set(SECTIONS):
        data = data.get(section) or {}
        if not isinstance(data, dict):
            raise ConfigError(f"{path}: section {section!r} must be a mapping")
    return _validate(model, data, str(path))


def section_data(path: str | Path | None, section: str) -> dict:
    """The mapping a file holds for ``section`` ({} without a file or that section).

    Parameters
    ----------
    path : path or None
        A combined file (``dexnet config show``), or one holding the section's fields at the
        top level.
    section : str
        A name of :data:`SECTIONS`.
    """
    if path is None:
        return {}
    data = _read_yaml(Path(path))
    if data and set(data) <= set(SECTIONS):
        data = data.get(section) or {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: section {section!r} must be a mapping")
    return data


def _read_yaml(path: Path) -> dict:
    """The mapping at the top of a YAML file ({} for an empty file)."""
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except FileNotFoundError as exc:
        raise ConfigError(f"{path}: no such config file") from exc
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML ({exc})") from exc
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping at the top level, got {type(data).__name__}")
    return data


def update_config(config: _M, overrides: dict[str, object]) -> _M:
    """Copy of ``config`` with dotted keys replaced, validated (``{"objects.scale": 0.001}``).

    Parameters
    ----------
    config : pydantic model
        Any dexnet configuration.
    overrides : dict of str to object
        Dotted field path (``section.field``) -> new value, in the YAML's JSON form.

    Returns
    -------
    A new model of ``config``'s type.

    Raises
    ------
    ConfigError
        Unknown key or invalid value.
    """
    data = config.model_dump(mode="json")
    for dotted, value in overrides.items():
        node = data
        *parents, leaf = dotted.split(".")
        for part in parents:
            if not isinstance(node.get(part), dict):
                raise ConfigError(f"unknown config section {part!r} in {dotted!r}")
            node = node[part]
        node[leaf] = value
    return _validate(type(config), data, "config override")


def _validate(model: type[_M], data: dict, where: str) -> _M:
    """Validate ``data`` into ``model``, turning pydantic's errors into one ConfigError."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        problems = "; ".join(
            f"{'.'.join(str(p) for p in err['loc']) or '<root>'}: {err['msg']}"
            f" (got {err.get('input')!r})"
            for err in exc.errors()
        )
        raise ConfigError(f"{where}: {problems}") from exc


def save_config(config: BaseModel, path: str | Path) -> None:
    """Write ``config`` as YAML (every field, defaults included).

    Parameters
    ----------
    config : pydantic model
    path : path
        File written (replaced if it exists).
    """
    Path(path).write_text(yaml.safe_dump(config.model_dump(mode="json"), sort_keys=False))
