"""Fully-convolutional policy: score every pixel, angle and depth bin at once (FC-GQ-CNN).

A dense quality (:class:`DenseQualityFunction`) returns ``q (A, D, H', W')`` for A angle
bins, D grasp depths and an output grid of H' × W' image positions. The policy masks the
grid with the object mask, ranks the entries whose depth the antipodal sampler would allow
there (below the center surface + ``min_depth_offset``, above the jaw-tip limit), and keeps
the best whose jaw contacts are supported and whose gripper clears the image. When fewer
than ``top_k`` survive, it samples around the best entries and scores those grasps one at a
time (the quality's ``score``; for the GQ-CNN the network the map slides).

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
from dexnet.policy.image_samplers import TIP_HALF_SIZE, _min_filter, center_depths, depth_limits
from dexnet.policy.observation import Observation
from dexnet.policy.scoring import (
    GQCNNQuality,
    ModelContractError,
    _model_config,
    clearance_score,
    model_lock,
)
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
        """Scores whose cells share one grid for all angles: columns ``u``, rows ``v``.

        Parameters
        ----------
        q : (A, D, H', W') float
            Quality per angle bin, depth and grid cell.
        angles : (A,) float
            Axis angles, radians from +u towards +v.
        u : (W',) float
            Pixel column of each grid column, image pixels.
        v : (H',) float
            Pixel row of each grid row, image pixels.

        Returns
        -------
        DenseScores
            With ``centers`` (A, H', W', 2) = ``(u[j], v[i])`` for every angle (a read-only
            broadcast view).
        """
        grid = np.stack(np.meshgrid(u, v), axis=-1)
        return DenseScores(q, angles, np.broadcast_to(grid, (len(angles), *grid.shape)))


@runtime_checkable
class DenseQualityFunction(Protocol):
    """Scores every grid position, angle bin and depth of an image (parallel jaw)."""

    gripper: str

    def score_map(self, observation: Observation, grasp_depths: NDArray) -> DenseScores:
        """Dense scores for the (D,) grasp depths, meters.

        Parameters
        ----------
        observation : Observation
            Prepared depth image ((H, W) float32 meters, camera frame), intrinsics and mask.
        grasp_depths : (D,) float
            Grasp depths to score (camera-frame z of the jaw center), meters.

        Returns
        -------
        DenseScores
            q (A, D, H', W') float64, axis angles (A,) radians from +u towards +v, and cell
            centers (A, H', W', 2) image pixels (u, v).
        """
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
        self._single = GQCNNQuality(model)

    def score_map(self, observation: Observation, grasp_depths: NDArray) -> DenseScores:
        """Dense q from the model, on the part of the image that can hold a masked center.

        The model sees the mask's bounding box grown by the half-diagonal of a thumbnail
        crop (every window centered in the box lies inside), not the whole image: the same
        window contents for the cells that matter, at a fraction of the cost.

        Parameters
        ----------
        observation : Observation
            Prepared depth image ((H, W) float32 meters, camera frame), intrinsics and mask.
        grasp_depths : (D,) float
            Grasp depths to score (camera-frame z of the jaw center), meters.

        Returns
        -------
        DenseScores
            q (A, D, H', W') float64, axis angles (A,) radians from +u towards +v, and cell
            centers (A, H', W', 2) image pixels (u, v).
            Cell centers are in the full image's pixels.

        Raises
        ------
        ModelContractError
            ``predict_image`` or ``image_grid`` returned arrays of the wrong shape or
            non-finite q.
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

    def score(self, observation: Observation, candidates) -> NDArray[np.float64]:
        """(N,) q of single grasps, on their thumbnails (the network the dense map slides).

        Parameters
        ----------
        observation : Observation
            Prepared depth image ((H, W) float32 meters, camera frame), intrinsics and mask.
        candidates : ParallelJawCandidates
            N candidates: center pixels (u, v), angles (radians), depths (meters).

        Returns
        -------
        (N,) float64
            As :meth:`dexnet.policy.scoring.GQCNNQuality.score`: q in [0, 1].
        """
        return self._single.score(observation, candidates)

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
        """Dense heuristic q.

        Parameters
        ----------
        observation : Observation
            Prepared depth image ((H, W) float32 meters, camera frame), intrinsics and mask.
        grasp_depths : (D,) float
            Grasp depths to score (camera-frame z of the jaw center), meters; the jaw-tip
            window size uses their mean.

        Returns
        -------
        DenseScores
            q (A, D, H', W') float64, axis angles (A,) radians from +u towards +v, and cell
            centers (A, H', W', 2) image pixels (u, v).
            Cells every ``stride`` pixels (starting at ``stride // 2``), ``num_angles`` bins
            over [0, π); q is :func:`clearance_score` on object-mask cells, 0 elsewhere.
        """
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
        """The best valid entries of the dense map (at most 4 top_k), refined if too few.

        Entries are ranked among the depths allowed at their cell (:meth:`_depth_fits`) and
        kept when their jaw contacts are supported and the gripper clears the image
        (:func:`clear_indices`). When fewer than ``top_k`` are kept (on images with many
        unmeasured pixels only a few cells put both jaws on measured depth), the
        neighbourhoods of the best ``fc.refine_seeds`` entries are sampled and scored one
        grasp at a time by the same network (:meth:`_refine`).

        Parameters
        ----------
        observation, rng, timing
            As for :meth:`Policy.evaluate <dexnet.policy.base.Policy.evaluate>`; ``rng``
            draws the refinement samples; adds ``"score"``, ``"select"`` and (when refining)
            ``"refine"`` (seconds) to ``timing``.

        Returns
        -------
        list of ScoredCandidates
            One entry (parallel jaw, axis angles as the map's, about [0, π), each q the
            network's at exactly that angle): the kept dense-map entries
            with their q, then any refined grasps with theirs; an empty list when none is
            valid.
        """
        start = time.perf_counter()
        depths = self.grasp_depths(observation)
        dense = self.quality.score_map(observation, depths)
        timing["score"] = time.perf_counter() - start
        start = time.perf_counter()
        wanted = 4 * self.config.top_k
        seeds, parts, scores = None, [], []
        for entries, q in self._ranked_entries(observation, dense, depths):
            if seeds is None:
                seeds = entries
            clear = clear_indices(observation, entries, self.gripper, self.sampler, wanted)
            parts.append(entries.subset(clear))
            scores.append(q[clear])
            wanted -= len(clear)
            if wanted <= 0:
                break
        timing["select"] = time.perf_counter() - start
        kept = sum(map(len, scores))
        if seeds is not None and kept < self.config.top_k and self._can_refine:
            start = time.perf_counter()
            found, q = self._refine(observation, dense, seeds, rng, wanted)
            parts.append(found)
            scores.append(q)
            timing["refine"] = time.perf_counter() - start
        if not parts:
            return []
        # angles stay the map's (its q is the network's at that angle, and the GQ-CNN is not
        # symmetric under a half turn of the thumbnail): the same jaw grasp as angle - π
        candidates = ParallelJawCandidates.concatenate(parts)
        return [ScoredCandidates(candidates, np.concatenate(scores))]

    @property
    def _can_refine(self) -> bool:
        return self.fc.refine_seeds > 0 and callable(getattr(self.quality, "score", None))

    def _ranked_entries(self, observation, dense: DenseScores, depths):
        """Yield blocks ``(candidates, q)`` of the dense map's entries, best first.

        Only entries whose cell is in the mask and the image margin and whose depth is
        allowed there; angles as the map's (``dense.angles``).
        """
        _, num_depths, rows, cols = dense.q.shape
        grid = dense.centers.reshape(-1, 2)  # cells (a, i, j) in C order
        cells = np.flatnonzero(self._allowed_centers(observation, grid))
        angles = dense.angles[cells // (rows * cols)]
        fits = self._depth_fits(observation, grid[cells], angles, depths)
        per_cell = dense.q.transpose(0, 2, 3, 1).reshape(-1, num_depths)
        q = np.where(fits, per_cell[cells], -np.inf).ravel()  # rank allowed depths only
        if len(q) == 0:
            return
        opening = self.gripper.max_width
        for best in _best_blocks(q):
            best = best[np.isfinite(q[best])]
            if len(best) == 0:
                return
            k, d = np.unravel_index(best, (len(cells), num_depths))
            centers, angle = grid[cells[k]], angles[k]
            widths = opening_pixels(angle, depths[d], opening, observation.intrinsics)
            grasps = ImageGraspBatch(centers, angle, depths[d], widths)
            yield ParallelJawCandidates(grasps, opening), q[best]

    def _refine(self, observation, dense, seeds, rng, wanted: int):
        """Supported, clear grasps near the best seeds, scored by ``quality.score``.

        Each of the best ``fc.refine_seeds`` seeds gets ``fc.refine_samples`` perturbed
        copies: center uniform within ± half a cell along u and v, angle within ± half an
        angle bin, the seed's depth. Copies whose depth is no longer allowed, or whose
        contacts are unsupported or gripper not clear, are dropped; the rest are scored
        one grasp at a time (the same network as the dense map: for 'valid' padding exactly
        its value on a cell). Returns the best ``wanted`` and their q.
        """
        count = min(self.fc.refine_seeds, len(seeds))
        samples = self.fc.refine_samples
        g = seeds.grasps
        half_cell = 0.5 * _cell_size(dense)
        half_bin = 0.5 * np.pi / max(len(dense.angles), 1)
        shifts = rng.uniform(-half_cell, half_cell, (count, samples, 2))
        centers = g.centers[:count, None, :] + shifts
        angles = g.angles[:count, None] + rng.uniform(-half_bin, half_bin, (count, samples))
        depths = np.repeat(g.depths[:count, None], samples, axis=1)
        centers, angles, depths = centers.reshape(-1, 2), angles.ravel(), depths.ravel()
        keep = self._allowed_centers(observation, centers)
        lower, limit = self._depth_window(observation, centers, angles)
        keep &= (depths >= lower) & (depths <= limit)
        keep = np.flatnonzero(keep)
        opening = self.gripper.max_width
        widths = opening_pixels(angles[keep], depths[keep], opening, observation.intrinsics)
        candidates = ParallelJawCandidates(
            ImageGraspBatch(centers[keep], angles[keep], depths[keep], widths), opening
        )
        candidates = candidates.subset(
            clear_indices(observation, candidates, self.gripper, self.sampler)
        )
        if len(candidates) == 0:
            return candidates, np.zeros(0)
        q = np.asarray(self.quality.score(observation, candidates), dtype=np.float64)
        order = np.argsort(-q, kind="stable")[: max(wanted, 0)]
        return candidates.subset(order), q[order]

    def _allowed_centers(self, observation, centers) -> NDArray[np.bool_]:
        """(N,) bool: ``(u, v)`` in the object mask and ``min_dist_from_boundary`` inside."""
        height, width = observation.shape
        margin = self.sampler.min_dist_from_boundary
        allowed = observation.in_mask(centers)
        allowed &= (centers[:, 0] >= margin) & (centers[:, 0] <= width - 1 - margin)
        allowed &= (centers[:, 1] >= margin) & (centers[:, 1] <= height - 1 - margin)
        return allowed

    def _depth_window(self, observation, centers, angles):
        """(N,) ``(lower, limit)`` of the grasp depths allowed at each center and axis, m.

        As the antipodal sampler's: at least ``min_depth_offset`` below the center surface
        ``z0`` and no deeper than :func:`depth_limits` (the pads above the surface under
        both jaw tips). Where the limit is less than ``min_depth_offset`` below ``z0`` (an
        object lower than the pads' reach, which the sampler grasps at the limit), the
        deeper half between ``z0`` and the limit.
        """
        z0 = center_depths(observation, self.sampler, centers)  # the limits are symmetric in ±π
        limit = depth_limits(observation, self.gripper.max_width, self.sampler, centers, angles, z0)
        lower = z0 + self.sampler.min_depth_offset
        return np.where(limit < lower, 0.5 * (z0 + limit), lower), limit

    def _depth_fits(self, observation, centers, angles, depths) -> NDArray[np.bool_]:
        """(N, D) bool: depth bin ``depths[d]`` lies in the window of cell ``n``."""
        lower, limit = self._depth_window(observation, centers, angles)
        return (depths[None, :] >= lower[:, None]) & (depths[None, :] <= limit[:, None])


def _cell_size(dense: DenseScores) -> float:
    """Distance between neighbouring cell centers of a dense map, pixels (0: one cell)."""
    centers = dense.centers
    if centers.shape[2] > 1:
        return float(np.linalg.norm(centers[0, 0, 1] - centers[0, 0, 0]))
    if centers.shape[1] > 1:
        return float(np.linalg.norm(centers[0, 1, 0] - centers[0, 0, 0]))
    return 0.0
