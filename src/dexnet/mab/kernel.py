"""The squared-exponential similarity kernel between grasp-object pairs (thesis 3.4.1).

    k(P_p, P_q) = exp(−½ Σ_m (φ_m(P_p) − φ_m(P_q))ᵀ C_m⁻¹ (φ_m(P_p) − φ_m(P_q)))

with diagonal inverse bandwidths C_m⁻¹ for the grasp parameters φ₁, the contact depthmap
gradients φ₂ (a Gaussian mask over the pixels, as the thesis's "isotropic Gaussian mask with
mean μ_d and σ_d") and the object embeddings φ₃. A fourth term, off by default, compares
φ₂'s orientation-free summary (:meth:`~dexnet.mab.features.GraspFeatures.tilts`: the sorted
gradient magnitudes of each map's central window); on our validation objects it ranks grasps
better than the masked maps, whose in-plane axes and contact order are noisy.
``KernelBandwidths`` holds them; the thesis's chosen values (3.5) are in its defaults'
descriptions, and ours are chosen on validation objects by
:func:`dexnet.mab.fit.select_bandwidths`.
"""

from __future__ import annotations

import numpy as np
from pydantic import Field
from scipy.spatial.distance import cdist

from dexnet.config import DexnetModel
from dexnet.errors import ConfigError
from dexnet.mab.features import GraspFeatures

__all__ = ["KernelBandwidths", "grasp_kernel", "scaled_features"]


class KernelBandwidths(DexnetModel):
    """Inverse bandwidths (diagonals of C_m⁻¹) of the three feature maps.

    The thesis's selection (3.5): C_g⁻¹ = diag(0, 0, 3e-5, 3e-5) for (center, axis, ‖ρ₁‖,
    ‖ρ₂‖), a Gaussian mask of peak 500 and σ 0.33 for the depthmap gradients, 1e6 · I for the
    shape features, in the original code's units; ours are in meters and chosen by the CCBP
    log-likelihood on validation objects.
    """

    center: float = Field(0.0, ge=0, description="Grasp center, 1/m².")
    axis: float = Field(0.0, ge=0, description="Grasp axis (unit vector components).")
    moment_arm: float = Field(1e3, ge=0, description="Moment-arm norms ‖ρᵢ‖, 1/m².")
    gradient_peak: float = Field(
        1.0, ge=0, description="Depthmap-gradient mask at the window's center."
    )
    gradient_sigma: float = Field(
        0.33, gt=0, description="Mask σ, as a fraction of the window's half side [3.5: 0.33]."
    )
    shape: float = Field(0.0, ge=0, description="Object embedding ψ (per component).")
    tilt: float = Field(0.0, ge=0, description="Sorted central gradient magnitudes (per pixel).")
    tilt_window: int = Field(5, ge=1, description="Side of the central window of the tilts, px.")

    def scaled(self, factor: float) -> KernelBandwidths:
        """Every inverse bandwidth × ``factor`` (> 1: a narrower kernel; thesis Fig. 3.8).

        Raises
        ------
        ConfigError
            If ``factor`` is not positive.
        """
        if not factor > 0:
            raise ConfigError(f"the bandwidth factor must be positive, got {factor}")
        names = ("center", "axis", "moment_arm", "gradient_peak", "shape", "tilt")
        return self.model_copy(update={n: getattr(self, n) * factor for n in names})


def _gradient_mask(size: int, peak: float, sigma: float) -> np.ndarray:
    """(m, m) weights: peak · exp(−r² / 2σ²), r the pixel's distance from the center / half side."""
    r = np.linspace(-1.0, 1.0, size)
    rr = r[None, :] ** 2 + r[:, None] ** 2
    return peak * np.exp(-0.5 * rr / sigma**2)


def scaled_features(features: GraspFeatures, bandwidths: KernelBandwidths) -> np.ndarray:
    """φ₁, φ₂ (and the tilts) multiplied by √C⁻¹, so that the kernel is exp(−½ ‖a − b‖²).

    Parameters
    ----------
    features : GraspFeatures
        K grasps on one object (parameters in meters, object frame; depthmaps m × m).
    bandwidths : KernelBandwidths
        Inverse bandwidths; a zero inverse bandwidth gives columns of zeros (the tilt
        columns are left out entirely when ``bandwidths.tilt`` is 0).

    Returns
    -------
    (K, D) float64
        Dimensionless rows: the 8 grasp parameters, the ``4 * m * m`` masked depthmap
        gradients (m pixels per side), then ``2 * tilt_window**2`` tilts if
        ``bandwidths.tilt > 0``.
    """
    b = bandwidths
    weights = np.array([b.center] * 3 + [b.axis] * 3 + [b.moment_arm] * 2)
    params = features.params * np.sqrt(weights)
    size = features.gradients.shape[-1]
    mask = np.sqrt(_gradient_mask(size, b.gradient_peak, b.gradient_sigma))
    gradients = (features.gradients * mask).reshape(len(features), -1)
    parts = [params, gradients]
    if b.tilt > 0:
        parts.append(features.tilts(b.tilt_window) * np.sqrt(b.tilt))
    return np.concatenate(parts, axis=1)


def grasp_kernel(
    a: GraspFeatures,
    b: GraspFeatures,
    bandwidths: KernelBandwidths,
    shape_a: np.ndarray | None = None,
    shape_b: np.ndarray | None = None,
) -> np.ndarray:
    """(Ka, Kb) float64 kernel between the grasps of two objects (or of one, a is b).

    Parameters
    ----------
    a, b : GraspFeatures
    bandwidths : KernelBandwidths
    shape_a, shape_b : (d,) float, optional
        The objects' embeddings ψ (φ₃); both or neither. Grasps on one object share ψ, so the
        shape term is one factor exp(−½ c_s ‖ψ_a − ψ_b‖²) for the whole block.

    Raises
    ------
    ConfigError
        If only one of ``shape_a`` and ``shape_b`` is given.
    """
    if (shape_a is None) != (shape_b is None):
        raise ConfigError("give both objects' shape embeddings or neither")
    d2 = cdist(scaled_features(a, bandwidths), scaled_features(b, bandwidths), "sqeuclidean")
    if shape_a is not None:
        gap = np.asarray(shape_a, dtype=np.float64) - np.asarray(shape_b, dtype=np.float64)
        d2 = d2 + bandwidths.shape * float(gap @ gap)
    return np.exp(-0.5 * d2)
