"""Settings every benchmark shares: objects, sensor, physics, the oracle; and their fingerprint.

One mass for both judges. A test object weighs what its volume would at
:data:`BENCH_DENSITY` (1000 kg/m³), at most :data:`~dexnet.grippers.suction.PAYLOAD_MASS`
(0.25 kg, the YuMi payload: every object of the physical trials weighed less [4.4.1, 5.3]);
the physics world (``sim.physics.object_mass`` None) and the analytic suction judge
(:data:`BENCH_SUCTION_QUALITY`, the object's own mass) weigh the same object. Setting
``sim.physics.object_mass`` gives every object that mass instead. Robust Ferrari-Canny does
not depend on the mass. See docs/deviations.md, "Object masses in the benchmarks".
"""

from __future__ import annotations

import hashlib
import json
from typing import ClassVar

from pydantic import Field

from dexnet.config import DexnetModel, ObjectConfig, SuctionQualityConfig
from dexnet.data.config import GenerationConfig
from dexnet.grippers.suction import PAYLOAD_MASS
from dexnet.render.config import NoiseConfig
from dexnet.sim.config import PhysicsConfig, SimConfig

__all__ = [
    "BENCH_DENSITY",
    "BENCH_NOISE_SIGMA",
    "BENCH_SUCTION_QUALITY",
    "BenchSettings",
    "bench_noise",
    "bench_objects",
    "bench_sim",
]

#: Default additive depth noise σ of the benchmarks, meters.
BENCH_NOISE_SIGMA = 0.001
#: Version of the record format; part of every fingerprint.
#: 3: watertight low-poly non-convex meshes are decomposed (issue 16); 4: meshes of closed
#: convex components (the random_urdfs) are collided as those components, not CoACD parts
RECORD_VERSION = 4
#: Density of a benchmark object, kg/m³: water's, the heavy end of household items (solid
#: plastics 900-1400, but bottles, boxes and toys are mostly hollow). Objects fitted to the
#: 4 cm training size hold 10-210 cm³: held-out medians 18-41 g by source, under the payload.
BENCH_DENSITY = 1000.0
#: The analytic suction judge of the benchmarks: the seal resists the object's own weight.
BENCH_SUCTION_QUALITY = SuctionQualityConfig(mass=None)


def bench_objects() -> ObjectConfig:
    """The training data's normalization, with masses from :data:`BENCH_DENSITY`, capped."""
    return GenerationConfig().objects.model_copy(
        update={"density": BENCH_DENSITY, "mass": PAYLOAD_MASS}
    )


def bench_sim(**fields) -> SimConfig:
    """A :class:`SimConfig` whose objects keep their own mass (``object_mass`` None)."""
    return SimConfig(physics=PhysicsConfig(object_mass=None), **fields)


def bench_noise(sigma: float = BENCH_NOISE_SIGMA, multiplicative: bool = False) -> NoiseConfig:
    """Benchmark sensor noise: correlated additive ε (σ = 1 mm), no multiplicative α.

    The training noise of :class:`NoiseConfig` (α with σ ≈ 3%, ~2 cm at 0.65 m, and ε with
    σ = 5 mm) randomizes a dataset; applied to a test image it puts the surface centimeters
    from where it is, and every suction contact inside or above the object. 1 mm is the
    order of a structured-light sensor's noise at 0.6 m.

    Parameters
    ----------
    sigma : float
        Standard deviation of the correlated additive depth noise ε, meters.
    multiplicative : bool
        Also apply the multiplicative α of the training noise.

    Returns
    -------
    NoiseConfig
    """
    return NoiseConfig(sigma=sigma, multiplicative=multiplicative)


class BenchSettings(DexnetModel):
    """Fields of every benchmark config; all but ``count_field`` enter the fingerprint."""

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
        default_factory=bench_objects,
        description="How test objects are normalized: the same rule as the training data "
        "(smallest extent fitted inside the gripper, larger objects only), so held-out objects "
        "are graspable by the gripper the models were trained for; masses by volume at "
        "BENCH_DENSITY, at most the 0.25 kg payload (see the module docstring).",
    )
    sim: SimConfig = Field(
        default_factory=bench_sim,
        description="The physics world; objects keep the mass object_config gives them "
        "unless sim.physics.object_mass is set.",
    )
    oracle_samples: int = Field(50, ge=1, description="Grasps the oracle samples per object.")

    def objects_config(self) -> ObjectConfig:
        """How objects are loaded: ``object_config``, or every object at the physics mass."""
        mass = self.sim.physics.object_mass
        return (
            self.object_config
            if mass is None
            else self.object_config.model_copy(update={"mass": mass, "density": None})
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
