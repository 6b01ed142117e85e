"""Grasp quality functions: a GQ-CNN on grasp-aligned thumbnails, and baseline heuristics.

Every quality function implements :class:`GraspQualityFunction`: ``score(observation,
candidates) -> (N,) float64`` in [0, 1] (a predicted probability of success, or a
heuristic ranked the same way), for the gripper kind it names (``"parallel_jaw"`` or
``"suction"``).

- :class:`GQCNNQuality` wraps a model of the ``dexnet.learn`` contract (``.config.gripper``,
  ``.config.input_size``, ``.config.crop_size``, ``.predict(thumbnails, depths, angles)``).
- :class:`IGQQuality` [4.4.3]: distance from the jaw center to the mask centroid.
- :class:`ImageForceClosureQuality` [5.3.5]: 1 if the edge pair is in force closure at μ.
- :class:`PlanarityCentroidQuality` [8.4.4]: planar patches near the mask centroid.
- :class:`JawClearanceQuality`: a geometric stand-in for a parallel-jaw GQ-CNN, computed
  from the same thumbnails; used by benchmarks and demos when no trained model is given.
  It is not a learned quality and makes no claim about success rates.
"""

from __future__ import annotations

import math
import threading
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from dexnet.errors import ConfigError, DexnetError
from dexnet.policy.candidates import PARALLEL_JAW, SUCTION
from dexnet.policy.config import HeuristicConfig
from dexnet.policy.observation import Observation
from dexnet.render.config import ThumbnailConfig
from dexnet.render.thumbnail_flips import SYMMETRIES, flip_set_for, flip_thumbnails
from dexnet.render.thumbnails import grasp_thumbnails, suction_thumbnails

__all__ = [
    "GQCNNQuality",
    "GraspQualityFunction",
    "IGQQuality",
    "ImageForceClosureQuality",
    "JawClearanceQuality",
    "ModelContractError",
    "PlanarityCentroidQuality",
    "clearance_score",
    "model_lock",
]

#: Softness (m) of the jaw-clearance heuristic's depth comparisons.
CLEARANCE_SOFTNESS = 0.004


class ModelContractError(DexnetError, RuntimeError):
    """A model does not follow the planning contract (config fields, predict output shapes)."""


@runtime_checkable
class GraspQualityFunction(Protocol):
    """Scores candidates of one gripper kind."""

    #: ``"parallel_jaw"`` or ``"suction"``.
    gripper: str

    def score(self, observation: Observation, candidates) -> NDArray[np.float64]:
        """(N,) float64 quality in [0, 1] of N candidates of :attr:`gripper` kind.

        Parameters
        ----------
        observation : Observation
            Prepared depth image ((H, W) float32 meters, camera frame), intrinsics and mask.
        candidates : ParallelJawCandidates or SuctionCandidates
            N candidates: center pixels (u, v), angles (radians), depths (meters),
            of :attr:`gripper` kind.

        Returns
        -------
        (N,) float64
            Quality in [0, 1], higher is better.
        """
        ...


def _check_kind(quality, candidates) -> None:
    if candidates.kind != quality.gripper:
        raise ConfigError(
            f"{type(quality).__name__} scores {quality.gripper} grasps, got {candidates.kind}"
        )


def _model_config(model) -> tuple[str, ThumbnailConfig]:
    config = getattr(model, "config", None)
    try:
        gripper = str(config.gripper)
        thumbnails = ThumbnailConfig(crop_size=int(config.crop_size), size=int(config.input_size))
    except (AttributeError, TypeError, ValueError) as error:
        raise ModelContractError(
            f"{type(model).__name__} does not follow the model contract (config.gripper, "
            f"config.crop_size, config.input_size): {error}"
        ) from error
    if gripper not in (PARALLEL_JAW, SUCTION):
        raise ModelContractError(
            f"model config.gripper must be 'parallel_jaw' or 'suction', got {gripper!r}"
        )
    return gripper, thumbnails


_MODEL_LOCKS: dict[int, tuple[object, threading.Lock]] = {}
_MODEL_LOCKS_GUARD = threading.Lock()


def model_lock(model) -> threading.Lock:
    """One lock per model object, shared by every quality function that wraps it."""
    with _MODEL_LOCKS_GUARD:
        entry = _MODEL_LOCKS.get(id(model))
        if entry is None or entry[0] is not model:
            entry = (model, threading.Lock())
            _MODEL_LOCKS[id(model)] = entry
        return entry[1]


class GQCNNQuality:
    """q from a GQ-CNN on grasp-aligned thumbnails (DESIGN.md §5 thumbnails).

    Parallel jaw: the axis runs along the middle row; suction: the approach along the middle
    column, and the approach angle (to the optical axis) goes to the pose input [7.4.1].
    Calls into the model are serialized by a lock per model (:func:`model_lock`), so
    instances wrapping the same model may be used from many threads (the service does).

    With ``flip_average`` a candidate's q is the mean of the network's q over its thumbnail's
    centered flips (:mod:`dexnet.render.thumbnail_flips`): ``training.symmetries`` of the
    model's metadata when it carries one (the torch model), else the gripper's default set,
    which every shipped model trained on (all four for parallel jaws, whose half turn is the
    same grasp, and the mirror for suction; the ONNX runtime model has no metadata). The
    network is not exactly invariant (mean |Δq| 0.05-0.08 between flips on heap rows), so
    averaging removes a part of its error: `benchmarks/flip_averaging.py` measures it.
    It costs one network pass per element.

    Parameters
    ----------
    model : object
        ``.config.gripper``, ``.config.crop_size``, ``.config.input_size`` and
        ``.predict(depth_images (N, S, S, 1) float32 m, grasp_depths (N,) float32,
        approach_angles (N,) or None) -> (N,) q``.
    flip_average : bool
        Average q over the flip set (default False: the plain thumbnail).
    """

    def __init__(self, model, flip_average: bool = False) -> None:
        self.model = model
        self.gripper, self.thumbnail_config = _model_config(model)
        self._lock = model_lock(model)
        self.flip_average = bool(flip_average)
        self.flips = SYMMETRIES["none"]
        if self.flip_average:
            metadata = getattr(model, "metadata", None)
            training = metadata.get("training") if isinstance(metadata, dict) else None
            setting = training.get("symmetries") if isinstance(training, dict) else None
            self.flips = SYMMETRIES[flip_set_for(self.gripper, setting or "auto")]

    def thumbnails(self, observation: Observation, candidates) -> NDArray[np.float32]:
        """(N, S, S, 1) float32 thumbnails, meters.

        Parameters
        ----------
        observation : Observation
            Prepared depth image ((H, W) float32 meters, camera frame), intrinsics and mask.
        candidates : ParallelJawCandidates or SuctionCandidates
            N candidates: center pixels (u, v), angles (radians), depths (meters),
            of the model's gripper kind.

        Returns
        -------
        (N, S, S, 1) float32
            Grasp-aligned depth crops (camera-frame z, meters), S = ``config.input_size``
            pixels: parallel jaw axis along the middle row, suction approach along the middle
            column.
        """
        extract = grasp_thumbnails if self.gripper == PARALLEL_JAW else suction_thumbnails
        return extract(observation.depth, candidates.grasps, self.thumbnail_config)[..., None]

    def score(self, observation: Observation, candidates) -> NDArray[np.float64]:
        """(N,) q predicted by the model.

        Parameters
        ----------
        observation : Observation
            Prepared depth image ((H, W) float32 meters, camera frame), intrinsics and mask.
        candidates : ParallelJawCandidates or SuctionCandidates
            N candidates: center pixels (u, v), angles (radians), depths (meters),
            of the model's gripper kind.

        Returns
        -------
        (N,) float64
            The model's predicted probability of success, clipped to [0, 1].

        Raises
        ------
        ConfigError
            The candidates are of another gripper kind than :attr:`gripper`.
        ModelContractError
            The model returned other than N finite values.
        """
        _check_kind(self, candidates)
        if len(candidates) == 0:
            return np.zeros(0)
        images = self.thumbnails(observation, candidates)
        depths = candidates.grasps.depths.astype(np.float32)
        angles = None
        if self.gripper == SUCTION:
            angles = candidates.grasps.approach_angles.astype(np.float32)
        total = np.zeros(len(candidates))
        for flip_u, flip_v in self.flips:
            view = np.ascontiguousarray(flip_thumbnails(images, flip_u, flip_v))
            with self._lock:
                q = self.model.predict(view, depths, angles)
            q = np.asarray(q, dtype=np.float64).reshape(-1) if q is not None else np.zeros(0)
            if q.shape != (len(candidates),) or not np.all(np.isfinite(q)):
                raise ModelContractError(
                    f"model predict returned {q.shape} values (finite: "
                    f"{bool(np.all(np.isfinite(q)))}) for {len(candidates)} grasps; expected "
                    "(N,) finite q"
                )
            total += np.clip(q, 0.0, 1.0)
        return total / len(self.flips)


def _centroid_distance(observation: Observation, centers, depths) -> NDArray[np.float64]:
    """Meters between (N, 2) pixels and the mask centroid, measured at the grasp depths."""
    offset = np.asarray(centers) - observation.mask_centroid
    f = 0.5 * (observation.intrinsics.fx + observation.intrinsics.fy)
    return np.linalg.norm(offset, axis=-1) * np.asarray(depths) / f


class IGQQuality:
    """Image-based grasp quality [4.4.3]: nearest to the mask centroid is best.

    ``q = exp(-d / centroid_length_scale)`` with ``d`` the distance (m) from the jaw center
    to the centroid of the segmentation mask (without a mask: of
    :attr:`Observation.object_mask`).
    """

    gripper = PARALLEL_JAW

    def __init__(self, config: HeuristicConfig | None = None) -> None:
        self.config = config or HeuristicConfig()

    def score(self, observation: Observation, candidates) -> NDArray[np.float64]:
        """(N,) q in (0, 1].

        Parameters
        ----------
        observation : Observation
            Prepared depth image ((H, W) float32 meters, camera frame), intrinsics and mask.
        candidates : ParallelJawCandidates
            N candidates: center pixels (u, v), angles (radians), depths (meters).

        Returns
        -------
        (N,) float64
            ``exp(-d / centroid_length_scale)``, d in meters (pixel distance to the mask
            centroid scaled by depth / focal length).

        Raises
        ------
        ConfigError
            The candidates are of another gripper kind than :attr:`gripper`.
        """
        _check_kind(self, candidates)
        g = candidates.grasps
        d = _centroid_distance(observation, g.centers, g.depths)
        return np.exp(-d / self.config.centroid_length_scale)


class ImageForceClosureQuality:
    """Image-based force closure [5.3.5]: 1 if both contacts lie in their friction cones."""

    gripper = PARALLEL_JAW

    def __init__(self, config: HeuristicConfig | None = None) -> None:
        self.config = config or HeuristicConfig()

    def score(self, observation: Observation, candidates) -> NDArray[np.float64]:
        """(N,) 0 or 1; needs the sampler's contacts and normals.

        Parameters
        ----------
        observation : Observation
            Prepared depth image ((H, W) float32 meters, camera frame), intrinsics and mask.
        candidates : ParallelJawCandidates
            N sampled pairs with ``contacts`` (N, 2, 2) edge pixels (u, v) and ``normals``
            (N, 2, 2) unit image-plane normals.

        Returns
        -------
        (N,) float64
            1.0 where the line between the contacts lies within both friction cones of
            ``force_closure_friction_coef`` (image plane), else 0.0.

        Raises
        ------
        ConfigError
            The candidates are of another gripper kind than :attr:`gripper`.
            Also when the candidates have no contacts (resampled grasps).
        """
        _check_kind(self, candidates)
        if candidates.contacts is None:
            raise ConfigError(
                "image force closure needs the edge contacts of sampled pairs; "
                "resampled grasps (CEM) have none"
            )
        p, n = candidates.contacts, candidates.normals
        line = p[:, 0] - p[:, 1]
        line /= np.maximum(np.linalg.norm(line, axis=-1, keepdims=True), 1e-12)
        cos_beta = np.minimum(np.sum(n[:, 0] * line, -1), np.sum(n[:, 1] * -line, -1))
        cone = math.cos(math.atan(self.config.force_closure_friction_coef))
        return (cos_beta > cone).astype(np.float64)


def _patch_mse(observation: Observation, centers, depths, radius) -> NDArray[np.float64]:
    """(N,) mean squared distance (m²) of the points within ``radius`` to their best plane."""
    intr = observation.intrinsics
    reach = int(np.ceil(radius * max(intr.fx, intr.fy) / max(float(np.min(depths)), 1e-3)))
    reach = min(reach, 40)
    step = max(1, reach // 6)  # ≤ 13 × 13 samples per patch
    offsets = np.arange(-reach, reach + 1, step)
    du, dv = np.meshgrid(offsets, offsets)
    height, width = observation.shape
    c = np.floor(np.asarray(centers) + 0.5).astype(np.intp)
    cols = np.clip(c[:, None, 0] + du.ravel(), 0, width - 1)
    rows = np.clip(c[:, None, 1] + dv.ravel(), 0, height - 1)
    points = observation.points[rows, cols]  # (N, K, 3)
    center = observation.points[c[:, 1].clip(0, height - 1), c[:, 0].clip(0, width - 1)]
    inside = np.linalg.norm(points - center[:, None], axis=-1) <= radius
    count = np.maximum(inside.sum(axis=1), 1)
    weights = inside / count[:, None]
    mean = np.einsum("nk,nki->ni", weights, points)
    centered = (points - mean[:, None]) * inside[..., None]
    covariance = np.einsum("nki,nkj->nij", centered, centered) / count[:, None, None]
    mse = np.linalg.eigvalsh(covariance)[:, 0]
    return np.where(inside.sum(axis=1) >= 3, mse, np.inf)


class PlanarityCentroidQuality:
    """Planarity-centroid suction heuristic [8.4.4].

    A candidate is planar if the MSE of the points within ``planarity_radius`` of the
    contact to their best-fit plane is below ``planarity_mse`` or among the best
    ``planarity_top_fraction`` of the candidates; planar candidates score
    ``exp(-d / centroid_length_scale)`` (d: meters to the mask centroid), the others 0.
    """

    gripper = SUCTION

    def __init__(self, config: HeuristicConfig | None = None) -> None:
        self.config = config or HeuristicConfig()

    def score(self, observation: Observation, candidates) -> NDArray[np.float64]:
        """(N,) q in [0, 1].

        Parameters
        ----------
        observation : Observation
            Prepared depth image ((H, W) float32 meters, camera frame), intrinsics and mask.
        candidates : SuctionCandidates
            N candidates: center pixels (u, v), angles (radians), depths (meters).

        Returns
        -------
        (N,) float64
            ``exp(-d / centroid_length_scale)`` (d in meters) for planar patches, 0 otherwise.

        Raises
        ------
        ConfigError
            The candidates are of another gripper kind than :attr:`gripper`.
        """
        _check_kind(self, candidates)
        g = candidates.grasps
        if len(g) == 0:
            return np.zeros(0)
        mse = _patch_mse(observation, g.centers, g.depths, self.config.planarity_radius)
        best = np.quantile(mse, self.config.planarity_top_fraction)
        planar = np.isfinite(mse) & ((mse < self.config.planarity_mse) | (mse <= best))
        d = _centroid_distance(observation, g.centers, g.depths)
        return np.where(planar, np.exp(-d / self.config.centroid_length_scale), 0.0)


def _sigmoid(x: NDArray) -> NDArray:
    return 0.5 * (1.0 + np.tanh(0.5 * x))


def clearance_score(center, tip_1, tip_2, depth) -> NDArray[np.float64]:
    """Soft ``center < depth < min(tips)``: material between the jaws, room under the tips.

    All arguments broadcast; depths in meters (the surface at the center, under each jaw
    tip, and the grasp depth).

    Parameters
    ----------
    center : float or array
        Surface depth at the grasp center, camera-frame z, meters.
    tip_1, tip_2 : float or array
        Nearest surface depth under each open jaw tip, camera-frame z, meters.
    depth : float or array
        Grasp depth (camera-frame z of the jaw center), meters.

    Returns
    -------
    float64 array of the broadcast shape
        In (0, 1): product of two sigmoids of softness ``CLEARANCE_SOFTNESS`` (0.004 m).
    """
    tips = np.minimum(tip_1, tip_2)
    s = CLEARANCE_SOFTNESS
    return _sigmoid((tips - depth) / s) * _sigmoid((depth - center) / s)


class JawClearanceQuality:
    """Geometric stand-in for a parallel-jaw GQ-CNN, on the same thumbnails (see module).

    From each thumbnail (axis along the middle row) it reads the surface depth at the
    center and the nearest depth under each open jaw tip, and returns
    :func:`clearance_score`. Not a learned model: use it for timing and demos only.
    """

    gripper = PARALLEL_JAW

    def __init__(self, thumbnail_config: ThumbnailConfig | None = None) -> None:
        self.thumbnail_config = thumbnail_config or ThumbnailConfig()

    def score(self, observation: Observation, candidates) -> NDArray[np.float64]:
        """(N,) heuristic q in (0, 1).

        Parameters
        ----------
        observation : Observation
            Prepared depth image ((H, W) float32 meters, camera frame), intrinsics and mask.
        candidates : ParallelJawCandidates
            N candidates: center pixels (u, v), angles (radians), depths (meters), widths (pixels).

        Returns
        -------
        (N,) float64
            :func:`clearance_score` of the thumbnail's center and jaw-tip depths.

        Raises
        ------
        ConfigError
            The candidates are of another gripper kind than :attr:`gripper`.
        """
        _check_kind(self, candidates)
        if len(candidates) == 0:
            return np.zeros(0)
        g = candidates.grasps
        t = grasp_thumbnails(observation.depth, g, self.thumbnail_config)
        size, scale = self.thumbnail_config.size, self.thumbnail_config.scale
        m = size // 2
        reach = np.clip(np.rint(0.5 * g.widths / scale).astype(np.intp), 1, m - 2)
        rows = np.arange(len(g))
        band = slice(max(m - 1, 0), m + 2)
        tips = []
        for sign in (-1, 1):
            cols = m + sign * reach
            window = np.stack([t[rows, :, np.clip(cols + k, 0, size - 1)] for k in (0, sign)], -1)
            tips.append(window[:, band].min(axis=(1, 2)))
        center = t[:, m, m]
        return clearance_score(center, tips[0], tips[1], g.depths)
