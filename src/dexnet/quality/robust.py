"""Robust grasp quality: the expectation of a metric under pose, friction and COM noise.

For each grasp, ``num_samples`` perturbed copies are drawn (thesis eq. 2.2.4, 3.2):

- gripper pose  T̃_obj_grasp = T_obj_grasp · exp(ξ_g), ξ_g ~ N(0, diag(σ_gt² I, σ_gr² I)),
  a right perturbation in the grasp frame (``dexnet.geometry.perturb_transform``);
- object pose   T̃_obj = T_obj · exp(ξ_o): moving the object by exp(ξ_o) is the same as moving
  the grasp by exp(ξ_o)⁻¹ in the object frame, which is what we do (the mesh stays put);
- friction      μ̃ = clip(μ + N(0, σ_γ²), 0, 1);  center of mass  z̃ = z + N(0, σ_com² I).

Every sample of every grasp is closed and scored in one batch. The result keeps the samples
so callers can report the standard error of the mean.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dexnet.config import RobustQualityConfig
from dexnet.geometry import invert_transform, perturb_transform
from dexnet.grasps import grasp_frames
from dexnet.quality.metrics import close_grasps, get_metric

__all__ = ["RobustResult", "perturbed_grasp_frames", "robust"]


@dataclass(frozen=True)
class RobustResult:
    """Robust quality of a batch of grasps.

    Attributes
    ----------
    mean : (N,) float64
        Monte-Carlo estimate of the expected metric.
    std_error : (N,) float64
        Standard error of the mean (sample std / √S).
    samples : (N, S) float64
        Metric value of every perturbed sample.
    """

    mean: np.ndarray
    std_error: np.ndarray
    samples: np.ndarray


def perturbed_grasp_frames(
    T_obj_grasp: np.ndarray, config: RobustQualityConfig, rng: np.random.Generator
) -> np.ndarray:
    """Grasp frames relative to the perturbed object, for every sample.

    Parameters
    ----------
    T_obj_grasp : (N, 4, 4) float
        Nominal grasp frames, object frame.
    config : RobustQualityConfig
    rng : numpy.random.Generator

    Returns
    -------
    (N, S, 4, 4) float64
    """
    N, S = len(T_obj_grasp), config.num_samples
    nominal = np.broadcast_to(T_obj_grasp[:, None], (N, S, 4, 4))
    grasp = perturb_transform(
        nominal, rng, config.grasp_sigma_translation, config.grasp_sigma_rotation, size=(N, S)
    )
    object_motion = perturb_transform(
        np.broadcast_to(np.eye(4), (N, S, 4, 4)),
        rng,
        config.object_sigma_translation,
        config.object_sigma_rotation,
        size=(N, S),
    )
    return invert_transform(object_motion) @ grasp


def robust(
    metric,
    obj,
    grasps,
    gripper,
    config: RobustQualityConfig | None = None,
    rng: np.random.Generator | None = None,
    down: np.ndarray | None = None,
) -> RobustResult:
    """Robust (expected) quality of parallel-jaw grasps on an object.

    Parameters
    ----------
    metric : str or callable or None
        Metric name (``ferrari_canny``, ``force_closure``, ``wrench_resistance``) or function;
        None uses ``config.metric``.
    obj : GraspableObject
    grasps : sequence of ParallelJawGrasp
        Object frame.
    gripper : ParallelJawGripper
    config : RobustQualityConfig, optional
        Sample count and perturbation σs (defaults: DESIGN.md section 5).
    rng : numpy.random.Generator
        Source of all randomness (required for reproducibility; default seeds 0).
    down : (3,) float, optional
        Gravity direction in the object frame (wrench resistance); default -z.

    Returns
    -------
    RobustResult
    """
    config = config or RobustQualityConfig()
    rng = rng if rng is not None else np.random.default_rng(0)
    func = get_metric(metric or config.metric) if not callable(metric) else metric
    grasps = list(grasps)
    for g in grasps:
        gripper.check_grasp(g)
    N, S = len(grasps), config.num_samples
    if N == 0:
        empty = np.zeros(0)
        return RobustResult(empty, empty, np.zeros((0, S)))
    centers = np.array([g.center for g in grasps])
    axes = np.array([g.axis for g in grasps])
    angles = np.array([g.approach_angle for g in grasps])
    widths = np.repeat(np.array([g.width for g in grasps]), S)
    frames = perturbed_grasp_frames(grasp_frames(centers, axes, angles), config, rng)
    frames = frames.reshape(N * S, 4, 4)
    mu = np.clip(config.friction_coef + config.friction_sigma * rng.standard_normal(N * S), 0, 1)
    com = obj.center_of_mass + config.com_sigma * rng.standard_normal((N * S, 3))
    closed = close_grasps(obj, gripper, frames[:, :3, 3], frames[:, :3, 0], widths, com, mu, down)
    samples = func(closed, gripper).reshape(N, S)
    std_error = samples.std(axis=1, ddof=1) / np.sqrt(S) if S > 1 else np.zeros(N)
    return RobustResult(mean=samples.mean(axis=1), std_error=std_error, samples=samples)
