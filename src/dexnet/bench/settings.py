"""Settings every benchmark shares: objects, sensor, physics, the oracle; and their fingerprint.

One mass for both judges: objects are loaded with the physics trial's mass
(``sim.physics.object_mass``, 0.25 kg: the YuMi payload of the physical trials, see
docs/deviations.md), so the analytic suction judge (robust wrench resistance, which depends on
the mass) and the physics trial judge the same object. Robust Ferrari-Canny does not depend
on the mass.
"""

from __future__ import annotations

import hashlib
import json
from typing import ClassVar

from pydantic import BaseModel, ConfigDict, Field

from dexnet.config import ObjectConfig
from dexnet.data.config import GenerationConfig
from dexnet.render.config import NoiseConfig
from dexnet.sim.config import SimConfig

__all__ = ["BENCH_NOISE_SIGMA", "BenchSettings", "bench_noise"]

#: Default additive depth noise σ of the benchmarks, meters.
BENCH_NOISE_SIGMA = 0.001
#: Version of the record format; part of every fingerprint.
RECORD_VERSION = 3  # 3: watertight low-poly non-convex meshes are decomposed (issue 16)


def bench_noise(sigma: float = BENCH_NOISE_SIGMA, multiplicative: bool = False) -> NoiseConfig:
    """Benchmark sensor noise: correlated additive ε (σ = 1 mm), no multiplicative α.

    The training noise of :class:`NoiseConfig` (α with σ ≈ 3%, ~2 cm at 0.65 m, and ε with
    σ = 5 mm) randomizes a dataset; applied to a test image it puts the surface centimeters
    from where it is, and every suction contact inside or above the object. 1 mm is the
    order of a structured-light sensor's noise at 0.6 m.
    """
    return NoiseConfig(sigma=sigma, multiplicative=multiplicative)


class BenchSettings(BaseModel):
    """Fields of every benchmark config; all but ``count_field`` enter the fingerprint."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    #: The field that only says how much to run (more of it extends a run, never changes it).
    count_field: ClassVar[str] = ""

    seed: int = Field(0, ge=0, description="Global seed.")
    source: str = Field("builtin", description="Object source; its held-out keys are used.")
    objects: tuple[str, ...] | None = Field(None, description="Object keys instead of held-out.")
    noise: NoiseConfig = Field(
        default_factory=lambda: bench_noise(),
        description="Sensor noise (:func:`bench_noise`: correlated ε with σ = 1 mm, no α).",
    )
    backend: str = Field(
        "auto",
        description="Renderer: auto (EGL, OSMesa, then ray casting), egl, osmesa, opengl, raycast.",
    )
    object_config: ObjectConfig = Field(
        default_factory=lambda: GenerationConfig().objects,
        description="How test objects are normalized: the same rule as the training data "
        "(smallest extent fitted inside the gripper, larger objects only), so held-out objects "
        "are graspable by the gripper the models were trained for. Its mass is replaced by "
        "the physics trial's (see the module docstring).",
    )
    sim: SimConfig = Field(default_factory=SimConfig, description="The physics world.")
    oracle_samples: int = Field(50, ge=1, description="Grasps the oracle samples per object.")

    def objects_config(self) -> ObjectConfig:
        """How objects are loaded: ``object_config`` with the physics trial's mass."""
        mass = self.sim.physics.object_mass
        return (
            self.object_config
            if mass is None
            else self.object_config.model_copy(update={"mass": mass})
        )

    def fingerprint(self, identity: str) -> str:
        """Hash of the settings that decide the records of one policy (``identity``)."""
        data = self.model_dump(mode="json", exclude={self.count_field})
        text = json.dumps(
            {"v": RECORD_VERSION, "config": data, "policy": identity, "grippers": _grippers()},
            sort_keys=True,
        )
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def _grippers() -> dict:
    """The grippers every benchmark world and analytic judge uses (their defaults).

    Part of every fingerprint, so that records made with other gripper parameters (e.g. the
    suction cup's V and κ) are not reused.
    """
    from dexnet.grippers import ParallelJawGripper, SuctionGripper

    return {
        "parallel_jaw": ParallelJawGripper.yumi().model_dump(mode="json"),
        "suction": SuctionGripper().model_dump(mode="json"),
    }
