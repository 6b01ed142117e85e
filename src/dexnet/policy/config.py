"""Typed configuration of the grasp samplers and planning policies (thesis defaults).

Every model is frozen and rejects unknown keys. Defaults are the thesis values [Alg. 1,
Alg. 2, 4.3, 7.4.2, 8.3.4] and, where the thesis is silent, the original gqcnn configs
("orig"). Lengths are meters, angles radians, image quantities pixels of the full image.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field, model_validator

from dexnet.config import DexnetModel

__all__ = [
    "AntipodalSamplerConfig",
    "CEMConfig",
    "FullyConvolutionalConfig",
    "HeuristicConfig",
    "MemoryConfig",
    "PolicyConfig",
    "PolicySettings",
    "PushConfig",
    "SegmentationConfig",
    "SuctionSamplerConfig",
]


class AntipodalSamplerConfig(DexnetModel):
    """Antipodal pairs from depth edges and gradient normals [Alg. 1, orig].

    Friction ramp: pairs are drawn ``samples_per_friction`` at a time from the edge pairs
    within the gripper's reach and kept when antipodal for the current μ; μ starts at
    ``min_friction_coef`` and grows by ``friction_coef_step`` up to 1 until
    ``num_grasps`` grasps (pairs × depths) are found.
    """

    num_grasps: int = Field(1000, ge=1, description="Grasps M wanted (pairs × depths) [Alg. 1].")
    gradient_threshold: float = Field(
        0.0025,
        gt=0,
        description="Edge if |∇y| > g, meters per downsampled pixel [Alg. 1]. Algorithm 1 "
        "writes |∇y|² > g; the original code thresholds the magnitude, and only that finds "
        "object edges with g = 0.0025 (see dexnet.policy.image_samplers).",
    )
    min_friction_coef: float = Field(0.4, gt=0, description="First μ of the ramp [Alg. 1].")
    friction_coef_step: float = Field(0.2, ge=0, description="μ increment δμ [Alg. 1].")
    max_friction_coef: float = Field(1.0, gt=0, description="Last μ of the ramp [Alg. 1].")
    samples_per_friction: int = Field(
        1000, ge=1, description="Pairs drawn per friction coefficient N [Alg. 1]."
    )
    gaussian_sigma: float = Field(
        1.0, ge=0, description="Gaussian smoothing before gradients, pixels (orig)."
    )
    downsample: int = Field(
        2, ge=1, le=8, description="Edge detection on an image downsampled by this (orig 2-4)."
    )
    min_depth_offset: float = Field(
        0.005, ge=0, description="First grasp depth below the center surface, m (orig)."
    )
    max_depth_offset: float = Field(
        0.05, ge=0, description="Last grasp depth below the center surface, m (orig)."
    )
    depth_step: float = Field(0.01, gt=0, description="Depth discretization δh, m [Alg. 1].")
    tip_extension: float = Field(
        0.01,
        ge=0,
        description="How far the finger pads reach past the closing line along the approach, "
        "m (ParallelJawGripper.finger_radius: 0.01 for the YuMi): the deepest grasp keeps the "
        "pads this far above the surface under the jaw tips and above the table.",
    )
    finger_clearance: float = Field(
        0.0,
        ge=0,
        description="Grasp depth must stay this far above the surface under both open jaw "
        "tips (the table or a neighbour), m. Plays the role of Alg. 1's h > 0 when no camera "
        "pose is given.",
    )
    collision_clearance: float | None = Field(
        0.002,
        description="Candidates whose open gripper (finger and palm boxes, swept along the "
        "approach) comes within this distance of an observed point are dropped, m "
        "(dexnet.policy.collisions); negative allows that much overlap, None turns the check "
        "off.",
    )
    collision_table_band: float = Field(
        0.005,
        ge=0,
        description="Points less than this above the support plane (the table with a camera "
        "pose, else a plane fit to the background) are not obstacles for the collision "
        "check, m: depth_limits keeps the pads above the surface under the jaw tips.",
    )
    collision_stride: int = Field(
        2, ge=1, le=8, description="Pixel step of the point cloud the collision check uses."
    )
    measured_contact_px: int | None = Field(
        1,
        ge=0,
        description="Jaw contacts (depth-edge pixels) within this many pixels of a pixel the "
        "sensor did not measure are not used: inpainted depth is invented, and on PhoXi images "
        "jaws landed on it (issue 23). None uses every edge, as the original.",
    )
    contact_mask_px: int | None = Field(
        2,
        ge=0,
        description="Both jaw contacts (the first pixels from the open tips that reach the "
        "fingertips' depth) within this many pixels of one connected component of the object "
        "mask: a jaw that first meets the bin wall, the table or a neighbour pinches the "
        "wrong thing (issue 23's plate lip). 2 px allows for real masks' offsets. None turns "
        "the check off.",
    )
    jaw_gap: float | None = Field(
        0.005,
        ge=0,
        description="No stretch of jaw_gap_px or more between the two jaw contacts may lie "
        "deeper than this below the fingertips, m: the jaws would close over a hollow, on two "
        "objects side by side (a clutter mask joins them) or a rim and the floor beyond it "
        "(issue 23; the real two-object case was 13 mm deep). 5 mm stays clear of 1-2 mm "
        "sensor noise: at 2 mm, 25-object heaps lost picks (55.8 % vs 57.0 % at 5 mm and "
        "61.9 % off, 5 heaps each, within noise). None turns the check off, as the original.",
    )
    jaw_gap_px: float = Field(
        2.0, gt=0, description="Shortest hollow between the jaw contacts that counts, px."
    )
    center_window: int = Field(
        1, ge=0, description="Half size of the window whose minimum is the center depth (orig)."
    )
    min_dist_from_boundary: int = Field(
        16, ge=0, description="Grasp centers at least this far from the image border, px."
    )

    @model_validator(mode="after")
    def _check(self) -> AntipodalSamplerConfig:
        if self.max_depth_offset < self.min_depth_offset:
            raise ValueError(
                f"max_depth_offset ({self.max_depth_offset}) < min_depth_offset "
                f"({self.min_depth_offset})"
            )
        if self.max_friction_coef < self.min_friction_coef:
            raise ValueError(
                f"max_friction_coef ({self.max_friction_coef}) < min_friction_coef "
                f"({self.min_friction_coef})"
            )
        return self

    @property
    def depth_offsets(self) -> list[float]:
        """Offsets below the center surface, ``min, min + step, ...`` up to ``max``, m."""
        span = (self.max_depth_offset - self.min_depth_offset) / self.depth_step
        count = math.floor(span + 1e-9) + 1
        return [self.min_depth_offset + i * self.depth_step for i in range(count)]


class SuctionSamplerConfig(DexnetModel):
    """Suction points on the (masked) surface, approach = inward point-cloud normal (orig)."""

    num_grasps: int = Field(1000, ge=1, description="Candidates wanted.")
    gaussian_sigma: float = Field(
        1.0, ge=0, description="Smoothing of the depth image before normals, pixels (orig)."
    )
    normal_method: Literal["plane_fit", "cross"] = Field(
        "plane_fit",
        description="'plane_fit': least-squares plane through the masked points under the "
        "cup (within normal_radius of the contact, depth within normal_radius of its depth); "
        "'cross': cross product of central differences over normal_window pixels of the "
        "smoothed image (the original's point-cloud normals). At 1 mm sensor noise the "
        "cross product errs by a median 11° on the held-out objects, more than the seal "
        "tolerates (about 10°); the plane fit averages the noise out (docs/deviations.md).",
    )
    normal_radius: float = Field(
        0.0075, gt=0, description="Plane-fit radius, m (the 15 mm cup's radius [7.5.2])."
    )
    normal_window: int = Field(
        2, ge=1, description="'cross': normals from the points this many pixels away."
    )
    max_approach_angle: float = Field(
        math.radians(45.0),
        gt=0,
        le=math.pi / 2,
        description="Largest angle between approach and optical axis, rad.",
    )
    min_dist_from_boundary: int = Field(
        16, ge=0, description="Centers at least this far from the image border, px."
    )
    footprint_radius: float | None = Field(
        0.0075,
        gt=0,
        description="Cup radius, m: every pixel of the cup's footprint (this radius projected "
        "at the nearest object depth, so never too small) must be a measured object pixel at "
        "least min_height above the support plane (real masks run past the object and real "
        "images miss pixels; issue 23). None tests the center pixel only, as the original.",
    )
    mask_erosion_px: int = Field(
        2,
        ge=0,
        description="Mask uncertainty: the object mask is eroded by this many pixels before "
        "the footprint test (masks of real images extend a few pixels past the object).",
    )
    min_height: float = Field(
        0.003,
        ge=0,
        description="Least height of the cup footprint above the support plane, m: a cup "
        "partly on the table seals on the table, not on the object.",
    )
    max_plane_residual: float | None = Field(
        0.002,
        gt=0,
        description="Largest RMS distance of the footprint's measured object points (all of "
        "them, across depth steps) from their best plane, m (plane_fit normals only): the "
        "seal (7.3) needs a nearly planar ring, and a cup where parts meet fits no plane "
        "(the real-image case of issue 23: 13.8 mm). On the five Primesense single-object "
        "fixture images the footprints' residuals are 0.56-0.72 mm median, at most 1.2 mm at "
        "the 99th percentile, so 2 mm rejects 0-0.1 % of them; a step the best plane can "
        "tilt across (6 mm: 1.4-1.9 mm) passes too. None accepts any surface.",
    )


class HeuristicConfig(DexnetModel):
    """Baseline heuristics [4.4.3, 5.3.5, 8.4.4]."""

    centroid_length_scale: float = Field(
        0.02,
        gt=0,
        description="q = exp(-d / scale) for a distance d (m) to the mask centroid: the "
        "thesis ranks by inverse distance; the exponential keeps that order and q in (0, 1].",
    )
    igq_depth_offset: float = Field(
        0.01,
        ge=0,
        description="IGQ sets the depth at a fixed offset below the center pixel [4.4.3]; "
        "the thesis gives no value.",
    )
    planarity_radius: float = Field(
        0.01, gt=0, description="Sphere radius of the planarity fit, m [8.4.4]."
    )
    planarity_mse: float = Field(
        1e-6, gt=0, description="Planar if the plane-fit MSE (m²) is below this [8.4.4]."
    )
    planarity_top_fraction: float = Field(
        0.05, gt=0, le=1, description="...or in the best fraction of candidates [8.4.4]."
    )
    force_closure_friction_coef: float = Field(
        0.8, gt=0, description="μ of the image force closure baseline [5.3.5]."
    )


class PolicyConfig(DexnetModel):
    """Options shared by every policy."""

    top_k: int = Field(5, ge=1, le=100, description="Actions returned (best first).")
    confidence_threshold: float = Field(
        0.0, ge=0, le=1, description="Decline to grasp when the best q is below this."
    )
    seed: int = Field(0, description="Seed of the generator used when plan() gets none.")
    min_distance_px: float = Field(
        5.0,
        ge=0,
        description="Top-k actions keep centers at least this far apart unless their axes "
        "differ by more than 15°, px.",
    )
    flip_average: bool = Field(
        False,
        description="Ranking, CEM and composite on a GQ-CNN: q of a candidate = mean over its "
        "thumbnail's centered flips, the set the network trained on (jaws 4, cup 2; one pass "
        "each). A model's calibration.json was fitted on plain q: refit it for this.",
    )


class CEMConfig(DexnetModel):
    """Cross-entropy method with a Gaussian mixture [Alg. 2]."""

    num_iterations: int = Field(3, ge=1, description="CEM rounds m [Alg. 2].")
    num_initial: int = Field(100, ge=1, description="Initial antipodal grasps n [Alg. 2].")
    num_resampled: int = Field(50, ge=1, description="Grasps c resampled per round [Alg. 2].")
    num_components: int = Field(3, ge=1, description="GMM components k [Alg. 2].")
    elite_fraction: float = Field(0.25, gt=0, le=1, description="Elite percentage γ [Alg. 2].")
    friction_coef: float = Field(
        0.8, gt=0, description="μ of the initial antipodal set, no ramp [Alg. 2]."
    )
    covariance_regularization: float = Field(
        0.01, gt=0, description="Added to GMM covariances (standardized units), orig 0.01."
    )
    oversample: int = Field(
        4, ge=1, description="Draw this many times c from the GMM; keep the first c valid."
    )


class FullyConvolutionalConfig(DexnetModel):
    """Dense scoring of every pixel, angle and depth bin (FC-GQ-CNN)."""

    num_depth_bins: int = Field(
        16,
        ge=1,
        description="Grasp depths scored per pixel (the image part of the network is shared "
        "by all, so more bins cost little; 8 missed the 1-2 cm windows of low objects).",
    )
    num_angle_bins: int = Field(
        16, ge=1, description="Angle bins of the heuristic map (a model sets its own)."
    )
    stride: int = Field(4, ge=1, description="Output stride of the heuristic map, px.")
    min_depth_offset: float = Field(
        0.005,
        ge=0,
        description="Depth bins run from the mask's nearest depth + this to its farthest "
        "depth, m (orig offset); bins deeper than the jaw-tip surface are dropped per pixel.",
    )
    refine_seeds: int = Field(
        256,
        ge=0,
        description="When fewer than top_k entries of the dense map are supported and clear, "
        "the best this many (of allowed depth) seed a local search scored one grasp at a "
        "time by the same network (0: off; the quality needs a score method).",
    )
    refine_samples: int = Field(
        64,
        ge=1,
        description="Perturbed copies per seed: center within half a cell, angle within half "
        "an angle bin, the seed's depth.",
    )


class SegmentationConfig(DexnetModel):
    """Object segments of a heap image and their matching (:mod:`dexnet.policy.segments`)."""

    smooth_px: float = Field(
        0.0, ge=0, description="Gaussian smoothing of the depth before edges, px (0: none)."
    )
    jump_m: float = Field(
        0.003, gt=0, description="A depth step between neighbour pixels above this is an edge, m."
    )
    min_pixels: int = Field(40, ge=1, description="Smaller components are not segments, px.")
    max_shift_px: float = Field(
        25.0, ge=0, description="A remembered segment matches one whose centroid moved ≤ this, px."
    )
    max_area_ratio: float = Field(
        1.6, gt=1, description="...and whose area and principal spreads changed ≤ this factor."
    )
    max_depth_change_m: float = Field(
        0.02, ge=0, description="...and whose mean depth changed ≤ this, m."
    )


class PushConfig(DexnetModel):
    """Linear pushes that separate an object from its neighbours [8.4.10, 29]."""

    length_m: float = Field(0.06, gt=0, description="How far the push moves past the object, m.")
    clearance_m: float = Field(
        0.015, ge=0, description="The fingers start this far behind the object's edge, m."
    )
    directions: int = Field(16, ge=1, description="Push directions tried in the table plane.")
    height_fraction: float = Field(
        0.5, gt=0, lt=1,
        description="Fingertips at this fraction of the object's height above the floor.",
    )  # fmt: skip
    min_height_m: float = Field(
        0.008, ge=0, description="...but at least this far above the floor around it, m."
    )
    corridor_margin_m: float = Field(
        0.01, ge=0, description="The swept corridor is the object's width plus this each side, m."
    )
    descent_radius_m: float = Field(
        0.035, gt=0,
        description="Points above the push height this near the start block the descent, m "
        "(the closed jaws' palm spans 7 cm across the push).",
    )  # fmt: skip


class MemoryConfig(DexnetModel):
    """Failure memory around an image policy [8.4.10] (:mod:`dexnet.policy.memory`)."""

    segmentation: SegmentationConfig = Field(default_factory=SegmentationConfig)
    push: PushConfig = Field(default_factory=PushConfig)
    push_after: int | None = Field(
        3, ge=1,
        description="Push the most-failed segment after more than this many observed "
        "failures in a row, as the thesis [8.4.10]; None: never push.",
    )  # fmt: skip
    grasp_radius_px: float = Field(
        10.0, ge=0, description="A grasp off every segment is on the most common one this near."
    )
    forget_after: int = Field(
        8, ge=1, description="A remembered failure is dropped after this many later attempts."
    )


class PolicySettings(DexnetModel):
    """The planners' settings in one value: the ``policies`` section of a combined file.

    ``dexnet plan --config`` passes them to :func:`dexnet.policy.load`: ``policy`` as its
    top-level keywords, the sampler of the policy's gripper as ``sampler`` (a composite's
    members keep their own), ``heuristic``, ``cem`` and ``fully_convolutional`` as ``fc``.
    """

    policy: PolicyConfig = Field(default_factory=PolicyConfig)
    antipodal_sampler: AntipodalSamplerConfig = Field(default_factory=AntipodalSamplerConfig)
    suction_sampler: SuctionSamplerConfig = Field(default_factory=SuctionSamplerConfig)
    heuristic: HeuristicConfig = Field(default_factory=HeuristicConfig)
    cem: CEMConfig = Field(default_factory=CEMConfig)
    fully_convolutional: FullyConvolutionalConfig = Field(default_factory=FullyConvolutionalConfig)
    memory: MemoryConfig = Field(default_factory=MemoryConfig)
