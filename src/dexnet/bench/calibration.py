"""P(physics success | q) of the full-state supervisor, per gripper, fitted on training heaps.

The supervisor's q are robust-metric estimates of P(success): for the jaws the fraction of
perturbed samples whose Ferrari-Canny quality exceeds the judge's threshold, for suction the
robust wrench resistance. Both are probabilities under the analytic models, not under the
physics that judges the pick, and they are not on one scale: in heaps of training objects jaw
grasps with q = 0.2 hold as often as q = 0.7, while suction grasps with q = 0.7 still peel.
The composite supervisor, which picks the gripper by predicted success like Dex-Net 4.0's
composite policy [8.3.4], therefore compares calibrated probabilities: an isotonic
(monotone non-decreasing) fit of the physics outcomes on q per gripper (scipy's
``isotonic_regression``), made from the supervisor's own attempts on heaps of *training*
objects (never the held-out test objects), stored with the package
(``oracle_calibration.json``) and rebuilt by ``python benchmarks/oracle_calibration.py``.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["DEFAULT_CALIBRATION", "Calibration", "fit_calibration", "load_calibration"]

#: The shipped calibration (see the module docstring).
DEFAULT_CALIBRATION = Path(__file__).with_name("oracle_calibration.json")


@dataclass(frozen=True)
class Calibration:
    """Monotone step functions q → P(success), one per gripper.

    Attributes
    ----------
    curves : dict of str to (q (k,), p (k,)) float64 arrays
        Per gripper: the distinct q of the fitting attempts, ascending, and the isotonic
        success rate at each.
    counts : dict of str to int
        Attempts each curve was fitted on.
    source : str
        How it was made (command, objects, date), for reports.
    """

    curves: dict[str, tuple[np.ndarray, np.ndarray]]
    counts: dict[str, int] = field(default_factory=dict)
    source: str = ""

    def probability(self, gripper: str, q: float) -> float:
        """Calibrated P(success) of a ``gripper`` grasp with supervisor quality ``q``.

        Between fitted q the value of the nearest fitted q at or below is taken (a step, as
        the isotonic fit is); below the first, the first; a gripper without a curve keeps q.
        """
        if gripper not in self.curves:
            return float(q)
        xs, ps = self.curves[gripper]
        i = int(np.searchsorted(xs, q, side="right")) - 1
        return float(ps[max(i, 0)])

    def to_json(self) -> dict:
        """A JSON-ready dict (:func:`load_calibration` reads it back)."""
        return {
            "source": self.source,
            "counts": self.counts,
            "curves": {
                g: {"q": [round(float(v), 6) for v in x], "p": [round(float(v), 6) for v in p]}
                for g, (x, p) in self.curves.items()
            },
        }


def fit_calibration(attempts: Iterable[tuple[str, float, bool]], source: str = "") -> Calibration:
    """Isotonic fit of success on q per gripper.

    Parameters
    ----------
    attempts : iterable of (gripper, q, success)
        Executed supervisor attempts (declined ones have no q and must be left out).
    source : str
        Provenance text stored with the result.

    Returns
    -------
    Calibration
    """
    from scipy.optimize import isotonic_regression

    by_gripper: dict[str, list[tuple[float, float]]] = {}
    for gripper, q, success in attempts:
        if q is None or not np.isfinite(q):
            raise ValueError(f"a {gripper} attempt without a finite q cannot be calibrated")
        by_gripper.setdefault(gripper, []).append((float(q), float(bool(success))))
    curves, counts = {}, {}
    for gripper, pairs in sorted(by_gripper.items()):
        data = np.array(sorted(pairs))
        qs, inverse, weights = np.unique(data[:, 0], return_inverse=True, return_counts=True)
        means = np.bincount(inverse, weights=data[:, 1]) / weights
        fitted = isotonic_regression(means, weights=weights.astype(np.float64)).x
        curves[gripper] = (qs, np.asarray(fitted, dtype=np.float64))
        counts[gripper] = len(pairs)
    return Calibration(curves, counts, source)


def load_calibration(path: str | Path | None = None) -> Calibration:
    """Read a calibration (default: the shipped one) written by :meth:`Calibration.to_json`."""
    path = Path(path) if path is not None else DEFAULT_CALIBRATION
    try:
        data = json.loads(path.read_text())
        curves = {
            g: (np.asarray(c["q"], dtype=np.float64), np.asarray(c["p"], dtype=np.float64))
            for g, c in data["curves"].items()
        }
    except (OSError, ValueError, KeyError, TypeError) as error:
        raise ValueError(f"cannot read the supervisor calibration {path}: {error}") from error
    for g, (x, p) in curves.items():
        if len(x) == 0 or len(x) != len(p) or np.any(np.diff(x) <= 0) or np.any(np.diff(p) < 0):
            raise ValueError(f"calibration {path}: the {g} curve is not a monotone step function")
    return Calibration(curves, dict(data.get("counts", {})), str(data.get("source", "")))
