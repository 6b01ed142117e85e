"""Exception types raised by dexnet.

Every error names the input it is about and, where possible, what to do next. The command-line
interface catches :class:`DexnetError` and prints its message without a traceback.
"""

from __future__ import annotations


class DexnetError(Exception):
    """Base class of every error dexnet raises on purpose."""


class ConfigError(DexnetError, ValueError):
    """A configuration value or a combination of values is invalid."""


class MeshLoadError(DexnetError, ValueError):
    """A file could not be read as a triangle mesh (missing, empty, not a mesh, no faces)."""


class InvalidMeshError(DexnetError, ValueError):
    """A mesh was read but its contents are unusable (NaN vertices, no volume, degenerate)."""


class UnitsError(DexnetError, ValueError):
    """A mesh's size suggests it is not in meters; pass an explicit scale to proceed."""


class UnknownNameError(DexnetError, KeyError):
    """A registry lookup (object key, source, metric, ...) found no entry of that name."""

    def __str__(self) -> str:  # KeyError quotes its message; show it plainly instead
        return str(self.args[0]) if self.args else ""


class GeometryError(DexnetError, ValueError):
    """Geometric input is malformed: wrong shape, non-finite values, non-rigid, zero length."""


class IntrinsicsError(DexnetError, ValueError):
    """Camera intrinsics are malformed or inconsistent with the image they are used on."""


class RenderError(DexnetError, RuntimeError):
    """A renderer failed at run time (context creation, shader compilation, ...)."""


class BackendUnavailableError(RenderError):
    """A render backend's libraries are missing; the message says what to install."""


class SceneError(DexnetError, ValueError):
    """A scene is invalid: empty, a mesh without faces, a non-rigid or non-finite pose."""


class CameraError(DexnetError, ValueError):
    """A camera pose or a camera pose file is malformed or inconsistent with the intrinsics."""


class DepthImageError(DexnetError, ValueError):
    """A depth image has the wrong shape, dtype or units, or cannot be repaired."""


class DatasetError(DexnetError, ValueError):
    """A dataset or database on disk is missing, corrupt, or inconsistent with its manifest."""


class ModelError(DexnetError, ValueError):
    """A model directory is missing or corrupt, or inputs do not fit the model."""


class PolygonError(DexnetError, ValueError):
    """A planar part or obstacle polygon is unusable (empty, invalid, non-finite, no area)."""


class PoseInCollisionError(DexnetError, ValueError):
    """A part pose asked about overlaps an obstacle, so it cannot be a cage or an escape start."""
