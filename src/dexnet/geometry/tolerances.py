"""Tolerances of :mod:`dexnet.geometry`, each with the reason for its value.

They live here rather than in :mod:`dexnet.constants` because the geometry layer imports
nothing of ours except :mod:`dexnet.errors`.
"""

from __future__ import annotations

#: Rotation angle (radians) below which exp/log maps switch from closed forms to Taylor series.
#: At 1e-3 rad the first dropped Taylor term is below 1e-21 (θ⁶/5040) while the closed forms
#: still lose at most ~1e-10 relative accuracy to cancellation, so both sides agree to 1e-16.
SMALL_ANGLE = 1e-3

#: Default tolerance of :func:`dexnet.geometry.is_rigid_transform` on ‖RᵀR − I‖, |det R − 1|
#: and the bottom row. Transforms composed from float64 factors stay near 1e-15; values
#: read from float32 files or text with 6–7 digits carry errors near 1e-7.
RIGID_TOL = 1e-6

#: Below this norm of (view direction × up), the up vector counts as parallel to the viewing
#: direction and the documented fallback up vector is used. It is far above float64
#: round-off and far below any tilt a camera would be sampled with (1e-9 rad).
PARALLEL_TOL = 1e-9
