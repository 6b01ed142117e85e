"""A square M × M grid of SDF cells in the plane, with bilinear interpolation of sampled SDFs.

Cell (i, j) (row i, column j) has its center at ``origin + (j, i) · cell``: x grows with the
column, y with the row, meters. Values on the grid are flattened row-major: (…, M²).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dexnet.errors import ConfigError

__all__ = ["SdfGrid"]


@dataclass(frozen=True)
class SdfGrid:
    """An M × M grid: ``origin`` (2,) m is the center of cell (0, 0); ``cell`` its side, m.

    Raises
    ------
    ConfigError
        If ``cell`` is not positive or ``size`` is below 2.
    """

    origin: np.ndarray
    cell: float
    size: int

    def __post_init__(self):
        object.__setattr__(self, "origin", np.asarray(self.origin, dtype=np.float64).reshape(2))
        if not self.cell > 0 or self.size < 2:
            raise ConfigError(f"a grid needs cell > 0 and size ≥ 2, got {self.cell}, {self.size}")

    def points(self) -> np.ndarray:
        """(M², 2) cell centers, row-major, m."""
        j, i = np.meshgrid(np.arange(self.size), np.arange(self.size), indexing="xy")
        return self.origin + self.cell * np.stack([j.ravel(), i.ravel()], axis=1)

    def inside(self, xy) -> np.ndarray:
        """(…,) bool: the points lie within the cell centers' hull (interpolation is defined)."""
        u = (np.asarray(xy, dtype=np.float64) - self.origin) / self.cell
        return np.all((u >= 0) & (u <= self.size - 1), axis=-1)

    def _weights(self, xy):
        u = (np.asarray(xy, dtype=np.float64) - self.origin) / self.cell
        u = np.clip(u, 0.0, self.size - 1 - 1e-9)
        j0, i0 = np.floor(u[..., 0]).astype(np.intp), np.floor(u[..., 1]).astype(np.intp)
        fx, fy = u[..., 0] - j0, u[..., 1] - i0
        index = np.stack(
            [
                i0 * self.size + j0,
                i0 * self.size + j0 + 1,
                (i0 + 1) * self.size + j0,
                (i0 + 1) * self.size + j0 + 1,
            ],
            axis=-1,
        )
        weight = np.stack([(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy], axis=-1)
        return index, weight

    def interpolate(self, values, xy) -> np.ndarray:
        """Bilinear values of sampled fields at points.

        Points outside the grid take the nearest border value.

        Parameters
        ----------
        values : (S, M²) float
            S fields on the grid (e.g. SDF samples, meters), row-major.
        xy : (P, 2) or (S, P, 2) float
            Points, meters, in the grid's frame: the same P points for every field, or P
            points per field.

        Returns
        -------
        (S, P) float64
            Interpolated values, in the units of ``values``.
        """
        values = np.asarray(values, dtype=np.float64)
        index, weight = self._weights(xy)
        if index.ndim == 2:  # the same points for every sample
            return np.einsum("spk,pk->sp", values[:, index], weight)
        gathered = np.take_along_axis(values, index.reshape(len(values), -1), axis=1)
        gathered = gathered.reshape(index.shape)
        return np.sum(gathered * weight, axis=-1)

    def gradients(self, values) -> np.ndarray:
        """(S, M², 2) central-difference gradients (∂/∂x, ∂/∂y) of sampled SDFs (S, M²)."""
        grids = np.asarray(values, dtype=np.float64).reshape(-1, self.size, self.size)
        gy, gx = np.gradient(grids, self.cell, axis=(1, 2))
        return np.stack([gx, gy], axis=-1).reshape(len(grids), -1, 2)
