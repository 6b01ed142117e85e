"""Typed configuration of scene, camera, noise and thumbnail sampling (thesis values).

Every model is frozen and rejects unknown keys. Defaults are Dex-Net 2.0 [thesis 4.1, 5.3.5];
:meth:`CameraSamplingConfig.dexnet_2_1` and :meth:`CameraSamplingConfig.dexnet_3` give the
other presets. Angles are radians, lengths meters, image quantities pixels.
"""

from __future__ import annotations

import math

from pydantic import Field, model_validator

from dexnet.config import DexnetModel

__all__ = [
    "CameraSamplingConfig",
    "NoiseConfig",
    "PlanarPoseConfig",
    "RenderConfig",
    "ThumbnailConfig",
]

Range = tuple[float, float]


class _RangedModel(DexnetModel):
    """A config with ``(low, high)`` range fields, checked by :meth:`_check_ranges`."""

    def _check_ranges(self, *names: str) -> None:
        for name in names:
            low, high = getattr(self, name)
            if not (math.isfinite(low) and math.isfinite(high) and low <= high):
                raise ValueError(f"{name} must be (low, high) with low <= high, got {(low, high)}")


class CameraSamplingConfig(_RangedModel):
    """Random virtual cameras on a sphere around the table center [4.1, 5.3.5].

    Radius, polar angle, azimuth, roll, focal length and principal-point offsets are
    independent and uniform on their ranges (``low == high`` fixes a value).
    """

    width: int = Field(640, ge=1, description="Image width, pixels.")
    height: int = Field(480, ge=1, description="Image height, pixels.")
    radius_range: Range = Field(
        (0.65, 0.75), description="Camera distance from the target, meters [5.3.5]."
    )
    polar_range: Range = Field(
        (0.05 * math.pi, 0.1 * math.pi),
        description="Angle of the camera position from the table normal, radians [5.3.5].",
    )
    azimuth_range: Range = Field((0.0, 2.0 * math.pi), description="Radians [5.3.5].")
    roll_range: Range = Field(
        (0.0, 0.0),
        description="Rotation about the optical axis, radians. The thesis has none; the "
        "original dex-net configs jitter ±0.2°.",
    )
    focal_range: Range = Field(
        (520.0, 530.0), description="fx = fy, pixels, one draw per camera [5.3.5]."
    )
    cx_offset_range: Range = Field(
        (0.0, 0.0),
        description="Principal point u minus the image center (width - 1)/2, pixels. The "
        "original configs fix it at the center.",
    )
    cy_offset_range: Range = Field(
        (0.0, 0.0), description="Principal point v minus (height - 1)/2, pixels."
    )
    target: tuple[float, float, float] = Field(
        (0.0, 0.0, 0.0), description="Point every optical axis passes through, meters, world."
    )

    @model_validator(mode="after")
    def _check(self) -> CameraSamplingConfig:
        self._check_ranges(
            "radius_range", "polar_range", "azimuth_range", "roll_range", "focal_range",
            "cx_offset_range", "cy_offset_range",
        )  # fmt: skip
        if self.radius_range[0] <= 0:
            raise ValueError(f"radius_range must be > 0 meters, got {self.radius_range}")
        if self.focal_range[0] <= 0:
            raise ValueError(f"focal_range must be > 0 pixels, got {self.focal_range}")
        return self

    @classmethod
    def dexnet_2(cls, **overrides: object) -> CameraSamplingConfig:
        """Dex-Net 2.0: r ∈ [0.65, 0.75] m, polar ∈ [0.05π, 0.1π] [5.3.5] (the defaults)."""
        return cls(**overrides)

    @classmethod
    def dexnet_2_1(cls, **overrides: object) -> CameraSamplingConfig:
        """Dex-Net 2.1 bin picking: polar ∈ [1°, 10°] [5.3.5]."""
        values = {"polar_range": (math.radians(1.0), math.radians(10.0))}
        return cls(**(values | overrides))

    @classmethod
    def dexnet_3(cls, **overrides: object) -> CameraSamplingConfig:
        """Dex-Net 3.0: r ∈ [0.5, 0.7] m, polar ∈ [0.01π, 0.1π] [7.7.3]."""
        values = {"radius_range": (0.5, 0.7), "polar_range": (0.01 * math.pi, 0.1 * math.pi)}
        return cls(**(values | overrides))


class PlanarPoseConfig(_RangedModel):
    """Planar pose of an object on the table, uniform on each range [5.3.5]."""

    x_range: Range = Field((-0.1, 0.1), description="Meters, table frame.")
    y_range: Range = Field((-0.1, 0.1), description="Meters, table frame.")
    theta_range: Range = Field((0.0, 2.0 * math.pi), description="Rotation about z, radians.")

    @model_validator(mode="after")
    def _check(self) -> PlanarPoseConfig:
        self._check_ranges("x_range", "y_range", "theta_range")
        return self


class NoiseConfig(_RangedModel):
    """Depth noise ``y = α ŷ + ε`` [4.2.3, 5.3.5]; see :mod:`dexnet.render.noise`."""

    gamma_shape: float = Field(1000.0, gt=0, description="Shape of α ~ Gamma [5.3.5].")
    gamma_scale: float = Field(0.001, gt=0, description="Scale of α ~ Gamma [5.3.5].")
    sigma: float = Field(0.005, ge=0, description="Standard deviation of ε, meters [5.3.5].")
    grid_spacing: float = Field(
        4.0,
        gt=0,
        description="Pixels between the white-noise samples that are upsampled to ε "
        "(gqcnn's gp_rescale_factor = 4). The thesis states a GP with ℓ = √2 px; upsampling "
        "white noise from this grid is the approximation the original code used.",
    )
    multiplicative: bool = Field(True, description="Apply α (False: α = 1).")
    additive: bool = Field(True, description="Apply ε (False: ε = 0).")


class ThumbnailConfig(_RangedModel):
    """Grasp-aligned thumbnails: crop around the grasp, then resize [4.2, 8.3.2]."""

    crop_size: int = Field(96, ge=1, description="Side of the square crop, source pixels.")
    size: int = Field(
        32, ge=1, description="Side of the output thumbnail, pixels (32 for 2.0/3.0, 96 for 4.0)."
    )

    @model_validator(mode="after")
    def _check(self) -> ThumbnailConfig:
        if self.size > self.crop_size:
            raise ValueError(
                f"size ({self.size}) must not exceed crop_size ({self.crop_size}): "
                "thumbnails are downsampled crops"
            )
        return self

    @property
    def scale(self) -> float:
        """Source pixels per thumbnail pixel, ``crop_size / size``."""
        return self.crop_size / self.size


class RenderConfig(_RangedModel):
    """Everything needed to turn an object into observations."""

    backend: str = Field(
        "auto",
        description="Render backend (see backend_names()); auto takes EGL, then OSMesa, then "
        "the ray caster.",
    )
    table: bool = Field(True, description="Render the table plane z = 0.")
    table_half_extent: float = Field(
        1.0, gt=0, description="Half side of the square table, meters (covers every view)."
    )
    camera: CameraSamplingConfig = CameraSamplingConfig()
    planar_pose: PlanarPoseConfig = PlanarPoseConfig()
    noise: NoiseConfig = NoiseConfig()
    thumbnail: ThumbnailConfig = ThumbnailConfig()
