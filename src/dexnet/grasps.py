"""Grasp parameterizations: parallel-jaw (center, axis, width, approach angle) and suction.

Frames follow DESIGN.md section 3. A parallel-jaw grasp frame has its origin at the jaw
center, x along the grasp axis (the closing line), z along the approach direction (the gripper
moves along +z towards the object) and y = z × x. The approach angle rotates the approach
about the grasp axis, measured from a reference approach that is fixed by the axis alone:
the reference is the direction orthogonal to the axis that is closest to -z of the object
frame (the gripper coming "from above" in the object frame); for an axis parallel to z the
reference is +x projected, i.e. (1, 0, 0) made orthogonal. So an axis plus an angle names one
frame, and :meth:`ParallelJawGrasp.with_approach` finds the angle for a wanted approach.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dexnet.errors import DatasetError, DexnetError

__all__ = [
    "InvalidGraspError",
    "ParallelJawGrasp",
    "SuctionGrasp",
    "grasp_frames",
    "load_grasps",
    "reference_approach",
    "save_grasps",
]

_AXIS_TOL = 1e-9  # below this norm (meters or unitless) an axis is "zero length"


class InvalidGraspError(DexnetError, ValueError):
    """A grasp's parameters are invalid (NaN, zero-length axis, negative width, ...)."""


def reference_approach(axes: np.ndarray) -> np.ndarray:
    """Approach direction at approach angle 0 for each grasp axis.

    Parameters
    ----------
    axes : (..., 3) float
        Unit grasp axes, object frame.

    Returns
    -------
    (..., 3) float64
        Unit vectors orthogonal to ``axes``: -z of the object frame made orthogonal to the
        axis, or +x made orthogonal when the axis is (anti)parallel to z.
    """
    axes = np.asarray(axes, dtype=np.float64)
    down = np.broadcast_to([0.0, 0.0, -1.0], axes.shape)
    ref = down - np.sum(down * axes, axis=-1, keepdims=True) * axes
    norm = np.linalg.norm(ref, axis=-1, keepdims=True)
    fallback = np.broadcast_to([1.0, 0.0, 0.0], axes.shape)
    fallback = fallback - np.sum(fallback * axes, axis=-1, keepdims=True) * axes
    use_fallback = norm < 1e-6
    ref = np.where(use_fallback, fallback, ref)
    return ref / np.linalg.norm(ref, axis=-1, keepdims=True)


def grasp_frames(centers: np.ndarray, axes: np.ndarray, approach_angles: np.ndarray) -> np.ndarray:
    """Grasp frames ``T_obj_grasp`` for batches of parallel-jaw grasps.

    Parameters
    ----------
    centers : (..., 3) float
        Jaw centers, meters, object frame.
    axes : (..., 3) float
        Unit grasp axes, object frame.
    approach_angles : (...) float
        Radians about the axis, from :func:`reference_approach` (right-handed about +x).

    Returns
    -------
    (..., 4, 4) float64
        Columns x = axis, y = z × x, z = approach; translation = center.
    """
    axes = np.asarray(axes, dtype=np.float64)
    angles = np.asarray(approach_angles, dtype=np.float64)[..., None]
    z0 = reference_approach(axes)
    y0 = np.cross(z0, axes)
    # rotate (y0, z0) about x by the angle: right-handed, z0 → z0 cos a - y0 sin a... with
    # R_x(a): y → y cos a + z sin a, z → -y sin a + z cos a
    y = y0 * np.cos(angles) + z0 * np.sin(angles)
    z = -y0 * np.sin(angles) + z0 * np.cos(angles)
    T = np.zeros(axes.shape[:-1] + (4, 4))
    T[..., :3, 0] = axes
    T[..., :3, 1] = y
    T[..., :3, 2] = z
    T[..., :3, 3] = centers
    T[..., 3, 3] = 1.0
    return T


@dataclass(frozen=True)
class ParallelJawGrasp:
    """A parallel-jaw grasp on an object, in the object frame.

    Attributes
    ----------
    center : (3,) float64
        Midpoint between the jaws, meters.
    axis : (3,) float64
        Unit closing direction (normalized on construction).
    width : float
        Opening width before closing, meters (> 0).
    approach_angle : float
        Radians about the axis (see module docstring).
    """

    center: np.ndarray
    axis: np.ndarray
    width: float
    approach_angle: float = 0.0

    def __post_init__(self) -> None:
        center = np.asarray(self.center, dtype=np.float64).reshape(-1)
        axis = np.asarray(self.axis, dtype=np.float64).reshape(-1)
        if center.shape != (3,) or axis.shape != (3,):
            raise InvalidGraspError(
                f"grasp center and axis must be 3-vectors, got shapes {center.shape}, {axis.shape}"
            )
        if not np.isfinite(center).all():
            raise InvalidGraspError(f"grasp center is not finite: {center.tolist()}")
        norm = np.linalg.norm(axis)
        if not np.isfinite(norm) or norm < _AXIS_TOL:
            raise InvalidGraspError(f"grasp axis has zero length or is not finite: {axis.tolist()}")
        if not (np.isfinite(self.width) and self.width > 0):
            raise InvalidGraspError(f"grasp width must be positive, got {self.width}")
        if not np.isfinite(self.approach_angle):
            raise InvalidGraspError(f"approach angle is not finite: {self.approach_angle}")
        object.__setattr__(self, "center", center)
        object.__setattr__(self, "axis", axis / norm)
        object.__setattr__(self, "width", float(self.width))
        object.__setattr__(self, "approach_angle", float(self.approach_angle))

    @property
    def T_obj_grasp(self) -> np.ndarray:
        """(4, 4) float64: grasp frame in the object frame."""
        return grasp_frames(self.center, self.axis, self.approach_angle)

    @property
    def approach(self) -> np.ndarray:
        """(3,) float64: unit approach direction (grasp-frame z), object frame."""
        return self.T_obj_grasp[:3, 2]

    @property
    def endpoints(self) -> tuple[np.ndarray, np.ndarray]:
        """The open jaw positions ``center ∓ width/2 · axis``, (3,) each, meters."""
        half = 0.5 * self.width * self.axis
        return self.center - half, self.center + half

    @classmethod
    def from_endpoints(cls, p1: np.ndarray, p2: np.ndarray, approach_angle: float = 0.0):
        """Grasp whose open jaws sit at ``p1`` and ``p2`` (axis from p1 to p2).

        Parameters
        ----------
        p1, p2 : (3,) float
            Open positions of jaw 1 and jaw 2, meters, object frame; must differ.
        approach_angle : float
            Radians about the axis, from :func:`reference_approach`.

        Returns
        -------
        ParallelJawGrasp
            Center ``(p1 + p2) / 2``, axis ``p2 - p1`` normalized, width ``|p2 - p1|``.

        Raises
        ------
        InvalidGraspError
            If the points coincide or are not finite.
        """
        p1, p2 = np.asarray(p1, dtype=np.float64), np.asarray(p2, dtype=np.float64)
        return cls(0.5 * (p1 + p2), p2 - p1, float(np.linalg.norm(p2 - p1)), approach_angle)

    @classmethod
    def from_frame(cls, T_obj_grasp: np.ndarray, width: float) -> ParallelJawGrasp:
        """Grasp with the given frame (x = axis, z = approach) and opening width.

        Parameters
        ----------
        T_obj_grasp : (4, 4) float
            Grasp frame in the object frame: column 0 the grasp axis, column 2 the approach,
            translation the jaw center (meters). The approach angle is the one whose approach
            is closest to column 2 (see :meth:`with_approach`).
        width : float
            Opening width, meters (> 0).

        Returns
        -------
        ParallelJawGrasp

        Raises
        ------
        InvalidGraspError
            If the center is not finite, the axis is zero or the width is not positive.
        """
        T = np.asarray(T_obj_grasp, dtype=np.float64)
        axis = T[:3, 0]
        return cls(T[:3, 3], axis, width).with_approach(T[:3, 2])

    def with_approach(self, direction: np.ndarray) -> ParallelJawGrasp:
        """Same grasp with the approach angle whose approach is closest to ``direction``.

        Parameters
        ----------
        direction : (3,) float
            Wanted approach, object frame (e.g. table -z expressed in the object frame).
        """
        d = np.asarray(direction, dtype=np.float64)
        z0 = reference_approach(self.axis)
        y0 = np.cross(z0, self.axis)
        # z(a) = -y0 sin a + z0 cos a  →  maximize d·z(a)
        angle = float(np.arctan2(-d @ y0, d @ z0))
        return ParallelJawGrasp(self.center, self.axis, self.width, angle)


@dataclass(frozen=True)
class SuctionGrasp:
    """A suction grasp: the cup touches ``point`` moving along ``approach``.

    Attributes
    ----------
    point : (3,) float64
        Target contact point on the surface, meters, object frame.
    approach : (3,) float64
        Unit direction the cup moves in (into the surface, i.e. along the inward normal for a
        head-on grasp), object frame.
    """

    point: np.ndarray
    approach: np.ndarray

    def __post_init__(self) -> None:
        point = np.asarray(self.point, dtype=np.float64).reshape(-1)
        approach = np.asarray(self.approach, dtype=np.float64).reshape(-1)
        if point.shape != (3,) or approach.shape != (3,):
            raise InvalidGraspError(
                f"suction point and approach must be 3-vectors, got {point.shape}, {approach.shape}"
            )
        if not np.isfinite(point).all():
            raise InvalidGraspError(f"suction point is not finite: {point.tolist()}")
        norm = np.linalg.norm(approach)
        if not np.isfinite(norm) or norm < _AXIS_TOL:
            raise InvalidGraspError(
                f"suction approach has zero length or is not finite: {approach.tolist()}"
            )
        object.__setattr__(self, "point", point)
        object.__setattr__(self, "approach", approach / norm)


def save_grasps(path, grasps: list, metadata: dict | None = None, **arrays):
    """Write grasps (and per-grasp arrays such as metrics) to an ``.npz`` file.

    Parallel-jaw grasps are stored as ``centers`` (N, 3), ``axes`` (N, 3), ``widths`` (N,),
    ``approach_angles`` (N,); suction grasps as ``points`` (N, 3) and ``approaches`` (N, 3)
    (meters / radians, object frame). Every extra array given (first axis N) and a JSON
    ``metadata`` string are stored too. Written to a temporary name and renamed, so a file is
    never partial.

    Parameters
    ----------
    path : str or Path
        Output ``.npz`` file.
    grasps : list of ParallelJawGrasp or list of SuctionGrasp
        N grasps, object frame, all of one kind.
    metadata : dict, optional
        JSON-serializable facts stored with the grasps (object key, gripper, ...).
    **arrays : (N, ...) array_like
        Per-grasp arrays (metrics, labels, ...), stored under their keyword names.

    Raises
    ------
    DatasetError
        If an extra array does not have N rows, or the grasps are of mixed kinds.
    """
    import json
    import os
    from pathlib import Path

    path = Path(path)
    n = len(grasps)
    for name, value in arrays.items():
        if len(value) != n:
            raise DatasetError(f"array {name!r} has {len(value)} rows for {n} grasps")
    if n and all(isinstance(g, SuctionGrasp) for g in grasps):
        fields = {
            "points": np.array([g.point for g in grasps]).reshape(n, 3),
            "approaches": np.array([g.approach for g in grasps]).reshape(n, 3),
        }
    elif all(isinstance(g, ParallelJawGrasp) for g in grasps):
        fields = {
            "centers": np.array([g.center for g in grasps]).reshape(n, 3),
            "axes": np.array([g.axis for g in grasps]).reshape(n, 3),
            "widths": np.array([g.width for g in grasps]).reshape(n),
            "approach_angles": np.array([g.approach_angle for g in grasps]).reshape(n),
        }
    else:
        raise DatasetError("grasps must be all ParallelJawGrasp or all SuctionGrasp")
    data = {
        **fields,
        "metadata": np.array(json.dumps(metadata or {})),
        **{k: np.asarray(v) for k, v in arrays.items()},
    }
    tmp = path.with_name(path.name + ".tmp.npz")
    np.savez(tmp, **data)
    os.replace(tmp, path)


def load_grasps(path) -> tuple[list, dict, dict[str, np.ndarray]]:
    """Read a file written by :func:`save_grasps`: grasps, metadata, extra arrays.

    Raises
    ------
    DexnetError
        Missing file or not a grasp file.
    """
    import json
    from pathlib import Path

    path = Path(path)
    try:
        with np.load(path) as data:
            arrays = {k: data[k] for k in data.files}
    except (OSError, ValueError) as exc:
        raise DexnetError(f"{path}: not a readable grasp file ({exc})") from exc
    metadata = json.loads(str(arrays.pop("metadata", "{}")))
    if "points" in arrays and "approaches" in arrays:
        grasps = [
            SuctionGrasp(p, v)
            for p, v in zip(arrays.pop("points"), arrays.pop("approaches"), strict=True)
        ]
        return grasps, metadata, arrays
    required = ("centers", "axes", "widths", "approach_angles")
    missing = [k for k in required if k not in arrays]
    if missing:
        raise DexnetError(f"{path}: not a grasp file (missing {', '.join(missing)})")
    grasps = [
        ParallelJawGrasp(c, a, w, t)
        for c, a, w, t in zip(*(arrays.pop(k) for k in required), strict=True)
    ]
    return grasps, metadata, arrays
