"""Read and write the original perception/autolab_core ``.tf`` rigid-transform files.

Format (plain text, six lines)::

    phoxi                               <- from-frame
    world                               <- to-frame
    0.385146 -0.121589 0.808145         <- translation, meters
    0.005659 -0.999983 0.001249         <- rotation, row 1
    -0.989208 -0.005415 0.146420        <- rotation, row 2
    -0.146410 -0.002064 -0.989222       <- rotation, row 3

The matrix maps from-frame coordinates into the to-frame: a camera calibration file
``primesense.tf`` (from ``primesense_overhead`` to ``world``) holds ``T_world_camera``.
"""

from __future__ import annotations

from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from dexnet.errors import CameraError
from dexnet.geometry import is_rigid_transform

__all__ = ["FrameTransform", "read_tf", "write_tf"]

#: Rotation rows are written with 6 decimals, so a read-back rotation is orthonormal to
#: about 1e-6; accept up to 1e-4 (a 0.006° error), refuse anything worse.
_TF_RIGID_TOL = 1e-4


@dataclass(frozen=True)
class FrameTransform:
    """A named rigid transform ``T_to_from``.

    Attributes
    ----------
    from_frame, to_frame : str
        Frame names.
    matrix : (4, 4) float64
        Maps ``from_frame`` coordinates into ``to_frame`` coordinates, meters.
    """

    from_frame: str
    to_frame: str
    matrix: NDArray[np.float64]


def read_tf(path: str | PathLike[str]) -> FrameTransform:
    """Read a ``.tf`` file; the rotation is projected onto the nearest exact rotation (SVD).

    Raises
    ------
    CameraError
        If the file is missing, has fewer than six lines, non-numeric values, or a rotation
        that is not orthonormal (within 1e-4, the precision of 6-decimal files).
    """
    path = Path(path)
    try:
        lines = [line.strip() for line in path.read_text().splitlines() if line.strip()]
    except OSError as error:
        raise CameraError(f"cannot read transform file {path}: {error}") from error
    if len(lines) < 6:
        raise CameraError(
            f"{path}: a .tf file has 6 lines (from-frame, to-frame, translation, 3 rotation "
            f"rows), found {len(lines)}"
        )
    try:
        rows = np.array([[float(x) for x in line.split()] for line in lines[2:6]])
    except ValueError as error:
        raise CameraError(f"{path}: non-numeric translation or rotation ({error})") from error
    if rows.shape != (4, 3):
        raise CameraError(f"{path}: lines 3-6 must hold 3 numbers each, got {rows.shape}")
    matrix = np.eye(4)
    matrix[:3, 3] = rows[0]
    matrix[:3, :3] = rows[1:]
    if not bool(is_rigid_transform(matrix, tol=_TF_RIGID_TOL)):
        raise CameraError(f"{path}: the rotation rows are not an orthonormal rotation:\n{rows[1:]}")
    # project the 6-decimal rotation onto SO(3) so downstream rigidity checks (1e-6) pass
    u, _, vt = np.linalg.svd(matrix[:3, :3])
    matrix[:3, :3] = u @ vt
    return FrameTransform(lines[0], lines[1], matrix)


def write_tf(path: str | PathLike[str], transform: FrameTransform) -> None:
    """Write ``transform`` as a ``.tf`` file readable by :func:`read_tf` and the original code.

    Parameters
    ----------
    path : path
        File to write (overwritten).
    transform : FrameTransform
        ``from_frame``, ``to_frame`` and the (4, 4) ``matrix`` ``T_to_from`` (meters); the
        translation and rotation rows are written with 6 decimals, and rigidity is not
        checked.
    """
    m = np.asarray(transform.matrix, dtype=np.float64)
    rows = [m[:3, 3], *m[:3, :3]]
    text = [transform.from_frame, transform.to_frame]
    text += [" ".join(f"{x:.6f}" for x in row) for row in rows]
    Path(path).write_text("\n".join(text) + "\n")
