"""Calibration of predicted grasp quality to the probability of physics success.

A grasp-quality function's q ranks one gripper's candidates, but q of two grippers is not on
one scale: a GQ-CNN trained on suction labels and one trained on parallel-jaw labels (or the
jaw and cup supervisors' robust metrics) each learn their own label's base rate, and their
labels hold in physics at different rates. A composite policy that picks the gripper by q
[8.3.4] must compare calibrated probabilities instead. A :class:`Calibration` is a monotone
step function q → P(success) per gripper, fitted by :func:`fit_calibration` on executed
attempts (isotonic regression over Laplace-smoothed q bins); being non-decreasing it never
changes a single gripper's ranking, only the comparison across grippers.

A model directory may hold its calibration as ``calibration.json``
(:data:`CALIBRATION_FILE`, read by :func:`model_calibration`); the composite policy uses it
when every member's model has one (``benchmarks/model_calibration.py`` fits them on bin
trials of training objects).
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dexnet.errors import ConfigError

__all__ = [
    "CALIBRATION_FILE",
    "Calibration",
    "fit_calibration",
    "load_calibration",
    "model_calibration",
]

#: File name of a model directory's calibration.
CALIBRATION_FILE = "calibration.json"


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

        Parameters
        ----------
        gripper : str
            Gripper name, a key of :attr:`curves` (e.g. ``"yumi"``, ``"suction"``).
        q : float
            Predicted grasp quality, in [0, 1].

        Returns
        -------
        float
            Calibrated probability of success, in [0, 1]; ``q`` itself for a gripper without
            a curve.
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

    Raises
    ------
    ConfigError
        ``bin_width`` outside (0, 1], or an attempt without a finite q.
    """
    from scipy.optimize import isotonic_regression

    if not 0 < bin_width <= 1:
        raise ConfigError(f"bin_width must be in (0, 1], got {bin_width}")
    bins = int(np.ceil(1.0 / bin_width - 1e-9))
    by_gripper: dict[str, list[tuple[float, float]]] = {}
    for gripper, q, success in attempts:
        if q is None or not np.isfinite(q):
            raise ConfigError(f"a {gripper} attempt without a finite q cannot be calibrated")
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


def load_calibration(path: str | Path) -> Calibration:
    """Read a calibration written by :meth:`Calibration.to_json`.

    Raises
    ------
    ConfigError
        Unreadable JSON, missing fields, or a curve that is not a monotone step function
        (a ``ValueError``, as every dexnet configuration error).
    """
    path = Path(path)
    try:
        data = json.loads(path.read_text())
        curves = {
            g: (np.asarray(c["q"], dtype=np.float64), np.asarray(c["p"], dtype=np.float64))
            for g, c in data["curves"].items()
        }
    except (OSError, ValueError, KeyError, TypeError) as error:
        raise ConfigError(f"cannot read the calibration {path}: {error}") from error
    for g, (x, p) in curves.items():
        if len(x) == 0 or len(x) != len(p) or np.any(np.diff(x) <= 0) or np.any(np.diff(p) < 0):
            raise ConfigError(f"calibration {path}: the {g} curve is not a monotone step function")
    return Calibration(curves, dict(data.get("counts", {})), str(data.get("source", "")))


def model_calibration(model) -> Calibration | None:
    """The calibration stored beside a model, or None.

    Parameters
    ----------
    model : path or model object
        A model directory, or a loaded model with a ``path`` attribute (torch
        :class:`~dexnet.learn.GQCNN` or the ONNX model); anything else has none.

    Raises
    ------
    ConfigError
        The directory holds a ``calibration.json`` that cannot be read.
    """
    path = getattr(model, "path", model)
    if not isinstance(path, (str, Path)):
        return None
    file = Path(path) / CALIBRATION_FILE
    return load_calibration(file) if file.is_file() else None
