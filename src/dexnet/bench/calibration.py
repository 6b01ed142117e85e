"""P(physics success | q) of the full-state supervisor, per gripper, fitted on training heaps.

The supervisor's q are robust-metric estimates of P(success): for the jaws the fraction of
perturbed samples whose Ferrari-Canny quality exceeds the judge's threshold, for suction the
robust wrench resistance. Both are probabilities under the analytic models, not under the
physics that judges the pick, and they are not on one scale: in heaps of training objects jaw
grasps with q = 0.2 hold as often as q = 0.7, while suction grasps with q = 0.7 still peel.
The composite supervisor, which picks the gripper by predicted success like Dex-Net 4.0's
composite policy [8.3.4], therefore compares calibrated probabilities: an isotonic
(monotone non-decreasing) fit of Laplace-smoothed physics success rates in q bins per
gripper (scipy's ``isotonic_regression``), made from the supervisor's own attempts on heaps
of *training* objects (never the held-out test objects), stored with the package
(``oracle_calibration.json``) and rebuilt by ``python benchmarks/oracle_calibration.py``.
"""

from __future__ import annotations

import functools
from pathlib import Path

from dexnet.policy import calibration as _generic
from dexnet.policy.calibration import Calibration, fit_calibration

__all__ = [
    "DEFAULT_CALIBRATION",
    "Calibration",
    "default_calibration",
    "fit_calibration",
    "load_calibration",
]

#: The shipped calibration (see the module docstring).
DEFAULT_CALIBRATION = Path(__file__).with_name("oracle_calibration.json")


def load_calibration(path: str | Path | None = None) -> Calibration:
    """The supervisor calibration at ``path`` (default: the shipped one).

    The generic reader is :func:`dexnet.policy.calibration.load_calibration`.
    """
    return _generic.load_calibration(path if path is not None else DEFAULT_CALIBRATION)


@functools.cache
def default_calibration() -> Calibration:
    """The shipped calibration, read once per process (the supervisors plan every attempt)."""
    return load_calibration(DEFAULT_CALIBRATION)
