"""Fully-convolutional policy: score every pixel, angle and depth bin at once (FC-GQ-CNN).

A dense quality (:class:`DenseQualityFunction`) returns ``q (A, D, H', W')`` for A angle
bins, D grasp depths and an output grid of H' × W' image positions. The policy masks the
grid with the object mask, takes the best entries, and keeps those whose depth lies
between the center surface (+ ``min_depth_offset``) and the jaw-tip limit of the
antipodal sampler.

Model contract for ``predict_image(depth (H, W), grasp_depths (D,)) -> (A, D, H', W')``:
where each cell is comes from ``model.image_grid((H, W), A)`` when the model has it (the
dexnet.learn GQCNN: ``.angles (A,)`` and per-angle ``.centers (A, H', W', 2)``, since it
slides over rotated canvases); otherwise angle bin ``a`` is the axis at ``a π / A`` and the
H' × W' cells tile the image evenly, ``u = (j + 0.5) W / W' - 0.5`` (same padding).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from dexnet.errors import ConfigError
from dexnet.grippers import ParallelJawGripper
from dexnet.policy.base import Policy, ScoredCandidates
from dexnet.policy.candidates import PARALLEL_JAW, ParallelJawCandidates, opening_pixels
from dexnet.policy.collisions import clear_indices
from dexnet.policy.config import AntipodalSamplerConfig, FullyConvolutionalConfig, PolicyConfig
from dexnet.policy.observation import Observation
from dexnet.policy.quality import ModelContractError, _model_config, clearance_score, model_lock
from dexnet.policy.sampling import TIP_HALF_SIZE, _min_filter, center_depths, depth_limits
from dexnet.render.image_grasps import ImageGraspBatch

__all__ = [
    "DenseQualityFunction",
    "DenseScores",
    "FullyConvolutionalPolicy",
    "GQCNNDenseQuality",
    "JawClearanceMap",
]

#: Entries of the dense map checked (best first) for depth validity before giving up.
_MAX_CHECKED = 4096
#: Blocks of the best entries tried, when too few of the first are valid and clear.
_MAX_BLOCKS = 8


def _best_blocks(q: NDArray[np.float64]):
    """Indices of ``q`` in blocks of :data:`_MAX_CHECKED`, best first (stable within ties).

    The first block is the top ``_MAX_CHECKED`` entries; later blocks (at most
    ``_MAX_BLOCKS`` in all) are sorted only when asked for.
    """
    count = min(_MAX_CHECKED, len(q))
    best = np.argpartition(-q, count - 1)[:count]
    yield best[np.argsort(-q[best], kind="stable")]
    if len(q) <= count:
        return
    rest = np.setdiff1d(np.arange(len(q)), best, assume_unique=True)
    rest = rest[np.argsort(-q[rest], kind="stable")][: _MAX_CHECKED * (_MAX_BLOCKS - 1)]
    for start in range(0, len(rest), _MAX_CHECKED):
        yield rest[start : start + _MAX_CHECKED]


@dataclass(frozen=True)
class DenseScores:
    """Dense q and its grid.

    Attributes
    ----------
    q : (A, D, H', W') float64
        Quality per angle bin, depth and grid cell.
    angles : (A,) float64
        Axis angles, radians from +u towards +v.
    centers : (A, H', W', 2) float64
        Grasp center ``(u, v)`` of every cell, image pixels.
    """

    q: NDArray[np.float64]
    angles: NDArray[np.float64]
    centers: NDArray[np.float64]

    @staticmethod
    def on_grid(q: NDArray, angles: NDArray, u: NDArray, v: NDArray) -> DenseScores:
        """Scores whose cells share one grid for all angles: columns ``u``, rows ``v``."""
        grid = np.stack(np.meshgrid(u, v), axis=-1)
        return DenseScores(q, angles, np.broadcast_to(grid, (len(angles), *grid.shape)))


@runtime_checkable
class DenseQualityFunction(Protocol):
    """Scores every grid position, angle bin and depth of an image (parallel jaw)."""

    gripper: str

    def score_map(self, observation: Observation, grasp_depths: NDArray) -> DenseScores:
        """Dense scores for the (D,) grasp depths, meters."""
        ...


class GQCNNDenseQuality:
    """A fully-convolutional GQ-CNN (``model.predict_image``); see the module contract."""

    gripper = PARALLEL_JAW

    def __init__(self, model) -> None:
        kind, thumbnails = _model_config(model)
        self._crop_size = thumbnails.crop_size  # image pixels a thumbnail window covers
        if kind != PARALLEL_JAW or not callable(getattr(model, "predict_image", None)):
            raise ModelContractError(
                "the fully-convolutional policy needs a parallel-jaw model with "
                "predict_image(depth, grasp_depths)"
            )
        self.model = model
        self._lock = model_lock(model)

    def score_map(self, observation: Observation, grasp_depths: NDArray) -> DenseScores:
        """Dense q from the model, on the part of the image that can hold a masked center.

        The model sees the mask's bounding box grown by the half-diagonal of a thumbnail
        crop (every window centered in the box lies inside), not the whole image: the same
        window contents for the cells that matter, at a fraction of the cost.
        """
        (v0, v1), (u0, u1) = self._region(observation)
        depth = observation.depth[v0:v1, u0:u1]
        with self._lock:
            q = self.model.predict_image(depth, np.asarray(grasp_depths, np.float32))
        q = np.asarray(q, dtype=np.float64)
        if q.ndim != 4 or q.shape[1] != len(grasp_depths) or not np.all(np.isfinite(q)):
            raise ModelContractError(
                f"predict_image returned shape {q.shape}; expected finite "
                f"(A, {len(grasp_depths)}, H', W')"
            )
        num_angles, _, rows, cols = q.shape
        if callable(getattr(self.model, "image_grid", None)):
            grid = self.model.image_grid(depth.shape, num_angles)
            centers = np.asarray(grid.centers, dtype=np.float64) + [u0, v0]
            if centers.shape != (num_angles, rows, cols, 2):
                raise ModelContractError(
                    f"image_grid centers have shape {centers.shape}, predict_image {q.shape}"
                )
            return DenseScores(q, np.asarray(grid.angles, dtype=np.float64), centers)
        height, width = depth.shape
        u = u0 + (np.arange(cols) + 0.5) * width / cols - 0.5
        v = v0 + (np.arange(rows) + 0.5) * height / rows - 0.5
        return DenseScores.on_grid(q, np.arange(num_angles) * np.pi / num_angles, u, v)

    def _region(self, observation: Observation) -> tuple[tuple[int, int], tuple[int, int]]:
        """Rows ``(v0, v1)`` and columns ``(u0, u1)`` of the image the model scores."""
        height, width = observation.shape
        rows = np.flatnonzero(observation.object_mask.any(axis=1))
        cols = np.flatnonzero(observation.object_mask.any(axis=0))
        if len(rows) == 0:
            return (0, height), (0, width)
        margin = int(np.ceil(self._crop_size / np.sqrt(2.0))) + 1
        return (
            (max(0, rows[0] - margin), min(height, rows[-1] + 1 + margin)),
            (max(0, cols[0] - margin), min(width, cols[-1] + 1 + margin)),
        )


class JawClearanceMap:
    """Dense geometric stand-in for an FC-GQ-CNN (:func:`clearance_score` on a grid).

    Evaluated on the grid cells of the object mask only (0 elsewhere). Not learned; for
    timing and demos when no model is given.
    """

    gripper = PARALLEL_JAW

    def __init__(self, opening: float = 0.05, num_angles: int = 16, stride: int = 4) -> None:
        self.opening, self.num_angles, self.stride = opening, num_angles, stride

    def score_map(self, observation: Observation, grasp_depths: NDArray) -> DenseScores:
        """Dense heuristic q."""
        intr = observation.intrinsics
        height, width = observation.shape
        s = self.stride
        u = np.arange(s // 2, width, s, dtype=np.float64)
        v = np.arange(s // 2, height, s, dtype=np.float64)
        depth = observation.depth
        depths = np.asarray(grasp_depths, dtype=np.float64)
        half_tip = max(1, round(TIP_HALF_SIZE * max(intr.fx, intr.fy) / float(depths.mean())))
        tips = _min_filter(depth, half_tip)
        rows, cols = np.nonzero(observation.object_mask[v.astype(np.intp)][:, u.astype(np.intp)])
        pu, pv = u[cols].astype(np.intp), v[rows].astype(np.intp)
        center = depth[pv, pu].astype(np.float64)
        angles = np.arange(self.num_angles) * np.pi / self.num_angles
        q = np.zeros((len(angles), len(depths), len(v), len(u)))
        for a, angle in enumerate(angles):
            direction = np.array([np.cos(angle), np.sin(angle)])
            reach = 0.5 * opening_pixels(np.full(len(depths), angle), depths, self.opening, intr)
            for d, (z, r) in enumerate(zip(depths, reach + half_tip, strict=True)):
                side = []
                for sign in (-1, 1):
                    du, dv = np.rint(sign * r * direction).astype(np.intp)
                    side.append(
                        tips[np.clip(pv + dv, 0, height - 1), np.clip(pu + du, 0, width - 1)]
                    )
                q[a, d, rows, cols] = clearance_score(center, side[0], side[1], z)
        return DenseScores.on_grid(q, angles, u, v)


class FullyConvolutionalPolicy(Policy):
    """Best entries of a dense quality map (see the module docstring).

    Parameters
    ----------
    quality : DenseQualityFunction
    fc : FullyConvolutionalConfig, optional
    gripper : ParallelJawGripper, optional
    sampler : AntipodalSamplerConfig, optional
        Its center window, offsets, clearance and image margin validate depths.
    config : PolicyConfig, optional
    """

    name = "fully-convolutional"

    def __init__(
        self,
        quality: DenseQualityFunction,
        fc: FullyConvolutionalConfig | None = None,
        gripper: ParallelJawGripper | None = None,
        sampler: AntipodalSamplerConfig | None = None,
        config: PolicyConfig | None = None,
    ):
        super().__init__(config)
        if not isinstance(quality, DenseQualityFunction):
            raise ConfigError(
                f"quality must implement score_map(observation, grasp_depths); "
                f"got {type(quality).__name__}"
            )
        self.quality = quality
        self.fc = fc or FullyConvolutionalConfig()
        self.gripper = gripper or ParallelJawGripper.yumi()
        self.sampler = sampler or AntipodalSamplerConfig()

    @property
    def gripper_names(self) -> dict[str, str]:
        """``{"parallel_jaw": gripper.name}``."""
        return {PARALLEL_JAW: self.gripper.name}

    def no_grasp_reason(self) -> str:
        """The dense map's own checks, not the antipodal sampler's."""
        return (
            "no entry of the dense map (every pixel of the object's mask, angle and depth bin) "
            "has a grasp depth between the object's top plus min_depth_offset and its far side, "
            "with jaws that clear the depth image at the model's gripper width (check the "
            "segmask, the depth units and that the object is within the gripper's reach)"
        )

    def grasp_depths(self, observation: Observation) -> NDArray[np.float64]:
        """(D,) depth bins from the mask's nearest depth + offset to its farthest depth."""
        values = observation.depth[observation.object_mask]
        near = float(values.min()) + self.fc.min_depth_offset
        far = max(float(np.percentile(values, 99.0)), near)
        return np.linspace(near, far, self.fc.num_depth_bins)

    def evaluate(self, observation, rng, timing) -> list[ScoredCandidates]:
        """The best valid entries of the dense map (at most 4 top_k)."""
        start = time.perf_counter()
        depths = self.grasp_depths(observation)
        dense = self.quality.score_map(observation, depths)
        timing["score"] = time.perf_counter() - start
        start = time.perf_counter()
        _, num_depths, rows, cols = dense.q.shape
        grid = dense.centers.reshape(-1, 2)  # cells (a, i, j) in C order
        height, width = observation.shape
        margin = self.sampler.min_dist_from_boundary
        allowed = observation.in_mask(grid)
        allowed &= (grid[:, 0] >= margin) & (grid[:, 0] <= width - 1 - margin)
        allowed &= (grid[:, 1] >= margin) & (grid[:, 1] <= height - 1 - margin)
        cells = np.flatnonzero(allowed)
        per_cell = dense.q.transpose(0, 2, 3, 1).reshape(-1, num_depths)
        # Depth bins above the surface under the center can never be valid: rank without them
        z0 = center_depths(observation, self.sampler, grid[cells])
        reachable = depths[None, :] >= z0[:, None] + self.sampler.min_depth_offset
        q = np.where(reachable, per_cell[cells], -np.inf).ravel()
        if len(q) == 0:
            timing["select"] = time.perf_counter() - start
            return []
        wanted = 4 * self.config.top_k
        parts, scores = [], []
        for best in _best_blocks(q):  # best first, until enough are clear
            best = best[np.isfinite(q[best])]
            found, kept = self._valid_entries(observation, dense, depths, cells, best, rows, cols)
            clear = clear_indices(observation, found, self.gripper, self.sampler, wanted)
            parts.append(found.subset(clear))
            scores.append(q[best][kept[clear]])
            wanted -= len(clear)
            if wanted <= 0:
                break
        timing["select"] = time.perf_counter() - start
        return [ScoredCandidates(ParallelJawCandidates.concatenate(parts), np.concatenate(scores))]

    def _valid_entries(self, observation, dense, depths, cells, best, rows, cols):
        """Candidates of the dense-map entries ``best`` whose grasp depth is reachable.

        Returns the candidates and the positions in ``best`` they came from.
        """
        num_depths = len(depths)
        grid = dense.centers.reshape(-1, 2)
        k, d = np.unravel_index(best, (len(cells), num_depths))
        cell = cells[k]
        centers = grid[cell]
        angles = dense.angles[cell // (rows * cols)]
        angles = (angles + 0.5 * np.pi) % np.pi - 0.5 * np.pi
        grasp_depth = depths[d]
        z0 = center_depths(observation, self.sampler, centers)
        opening = self.gripper.max_width
        limit = depth_limits(observation, opening, self.sampler, centers, angles, z0)
        valid = (grasp_depth >= z0 + self.sampler.min_depth_offset) & (grasp_depth <= limit)
        keep = np.flatnonzero(valid)
        widths = opening_pixels(angles[keep], grasp_depth[keep], opening, observation.intrinsics)
        found = ParallelJawCandidates(
            ImageGraspBatch(centers[keep], angles[keep], grasp_depth[keep], widths), opening
        )
        return found, keep
