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
import json
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = [
    "DEFAULT_CALIBRATION",
    "Calibration",
    "default_calibration",
    "fit_calibration",
    "load_calibration",
]

#: The shipped calibration (see the module docstring).
DEFAULT_CALIBRATION = Path(__file__).with_name("oracle_calibration.json")


@dataclass(frozen=True)
class Calibration:
    """Monotone step functions q → P(success), one per gripper.

    Attributes
    ----------
    curves : dict of str to (q (k,), p (k,)) float64 arrays
        Per gripper: the lower edges of the occupied q bins, ascending, and the fitted
        success rate of each bin.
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

        The value of the bin at or below q (a step function); below the first occupied bin,
        the first; a gripper without a curve keeps q.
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


def fit_calibration(
    attempts: Iterable[tuple[str, float, bool]], source: str = "", bin_width: float = 0.1
) -> Calibration:
    """Isotonic fit of success on q per gripper, over Laplace-smoothed q bins.

    Attempts are binned by q (``bin_width`` wide; q = 1 joins the last bin); each bin's rate
    is (successes + 1) / (attempts + 2), a uniform prior, so that a bin of two lucky attempts
    does not claim certainty; the rates are then made non-decreasing by an isotonic fit
    weighted by the bins' attempts (scipy's ``isotonic_regression``).

    Parameters
    ----------
    attempts : iterable of (gripper, q, success)
        Executed supervisor attempts (declined ones have no q and must be left out).
    source : str
        Provenance text stored with the result.
    bin_width : float
        Width of the q bins, in (0, 1].

    Returns
    -------
    Calibration
        Curves whose q are the lower edges of the occupied bins.
    """
    from scipy.optimize import isotonic_regression

    if not 0 < bin_width <= 1:
        raise ValueError(f"bin_width must be in (0, 1], got {bin_width}")
    bins = int(np.ceil(1.0 / bin_width - 1e-9))
    by_gripper: dict[str, list[tuple[float, float]]] = {}
    for gripper, q, success in attempts:
        if q is None or not np.isfinite(q):
            raise ValueError(f"a {gripper} attempt without a finite q cannot be calibrated")
        by_gripper.setdefault(gripper, []).append((float(q), float(bool(success))))
    curves, counts = {}, {}
    for gripper, pairs in sorted(by_gripper.items()):
        data = np.array(pairs)
        index = np.clip(np.floor(data[:, 0] / bin_width + 1e-9).astype(int), 0, bins - 1)
        used, inverse = np.unique(index, return_inverse=True)
        n = np.bincount(inverse).astype(np.float64)
        wins = np.bincount(inverse, weights=data[:, 1])
        fitted = isotonic_regression((wins + 1.0) / (n + 2.0), weights=n).x
        curves[gripper] = (used * bin_width, np.asarray(fitted, dtype=np.float64))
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


@functools.cache
def default_calibration() -> Calibration:
    """The shipped calibration, read once per process (the supervisors plan every attempt)."""
    return load_calibration(DEFAULT_CALIBRATION)
