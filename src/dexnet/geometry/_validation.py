"""Input checks shared by the geometry modules (private).

Every public function converts its array arguments through :func:`as_float_array`, so wrong
shapes and non-finite values fail early with the offending shape in the message.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dexnet.errors import ConfigError, GeometryError


def _shape_text(trailing: Sequence[int]) -> str:
    return "(..., " + ", ".join(str(d) for d in trailing) + ")" if trailing else "(...)"


def as_float_array(
    value: ArrayLike,
    name: str,
    trailing: Sequence[int] = (),
    *,
    finite: bool = True,
) -> NDArray[np.float64]:
    """Convert ``value`` to float64 and check its trailing dimensions.

    Parameters
    ----------
    value : array_like
        Input from the caller.
    name : str
        Argument name used in error messages.
    trailing : sequence of int
        Required trailing shape, e.g. ``(4, 4)``; any leading batch shape is accepted.
    finite : bool
        If True, NaN or infinite entries raise.

    Returns
    -------
    (..., *trailing) float64 ndarray

    Raises
    ------
    GeometryError
        If the value is not numeric, has the wrong trailing shape, or is not finite.
    """
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise GeometryError(
            f"{name} must be a numeric array, got {type(value).__name__}"
        ) from error
    trailing = tuple(trailing)
    if array.ndim < len(trailing) or (trailing and array.shape[-len(trailing) :] != trailing):
        raise GeometryError(
            f"{name} must have shape {_shape_text(trailing)}, got shape {array.shape}"
        )
    if finite and not np.all(np.isfinite(array)):
        bad = int(np.count_nonzero(~np.isfinite(array)))
        raise GeometryError(f"{name} (shape {array.shape}) has {bad} non-finite entries")
    return array


def as_nonnegative_scalar(value: float, name: str) -> float:
    """Return ``value`` as a float after checking it is finite and >= 0.

    Parameters
    ----------
    value : float
        Scalar parameter from the caller (a standard deviation, a tolerance, ...), in the
        caller's units; the value is returned unchanged, only converted to ``float``.
    name : str
        Argument name used in error messages.

    Returns
    -------
    float
        ``float(value)``.

    Raises
    ------
    ConfigError
        If the value is negative, NaN or infinite.
    """
    number = float(value)
    if not np.isfinite(number) or number < 0.0:
        raise ConfigError(f"{name} must be a finite number >= 0, got {value!r}")
    return number


def as_range(value: Sequence[float], name: str) -> tuple[float, float]:
    """Return ``(low, high)`` as floats after checking ``low <= high`` and finiteness.

    Parameters
    ----------
    value : (2,) float
        ``(low, high)`` bounds from the caller, in the caller's units (meters, radians, ...).
    name : str
        Argument name used in error messages.

    Returns
    -------
    (float, float)
        ``(low, high)``, unchanged apart from the conversion to ``float``.

    Raises
    ------
    GeometryError
        If an entry is not numeric or not finite.
    ConfigError
        If the range does not have exactly two entries with low <= high.
    """
    array = as_float_array(value, name)
    if array.shape != (2,) or array[0] > array[1]:
        raise ConfigError(f"{name} must be (low, high) with low <= high, got {tuple(array)}")
    return float(array[0]), float(array[1])
