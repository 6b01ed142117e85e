"""Benchmark statistics: Wilson intervals and per-policy summaries.

Average precision comes from :mod:`dexnet.metrics` (order ``(labels, scores)``, as
scikit-learn); it is re-exported here as ``dexnet.bench.average_precision``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from dexnet.metrics import average_precision

__all__ = ["SUMMARY_COLUMNS", "average_precision", "summarize", "wilson_interval"]

#: Columns of ``results.csv``, in order.
SUMMARY_COLUMNS = (
    "policy",
    "trials",
    "success_rate",
    "physics_success_rate",
    "precision",
    "robust_grasp_rate",
    "ap",
    "planning_time_s",
    "ci_low",
    "ci_high",
    "agreement",
)


def wilson_interval(successes: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (95% by default).

    Parameters
    ----------
    successes : int
        Successes, in [0, n].
    n : int
        Trials.
    z : float
        Standard-normal quantile of the confidence level (1.96: 95 %).

    Returns
    -------
    low, high : float
        Bounds of the proportion in [0, 1] (exactly 0 at no successes, 1 at all);
        ``(nan, nan)`` for ``n == 0``.
    """
    if n == 0:
        return math.nan, math.nan
    p = successes / n
    denom = 1.0 + z * z / n
    center = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # exact ends at 0 and n successes (the formula leaves float residue of ~1e-17 there)
    low = 0.0 if successes == 0 else max(0.0, center - half)
    high = 1.0 if successes == n else min(1.0, center + half)
    return low, high


def _mean(values) -> float:
    values = [v for v in values if v is not None]
    return float(np.mean(values)) if values else math.nan


def summarize(records: Sequence[dict], policies: Sequence[str]) -> list[dict]:
    """One summary row per policy (columns :data:`SUMMARY_COLUMNS`) from trial records.

    Parameters
    ----------
    records : sequence of dict
        Tabletop trial records with ``policy``, ``physics_success``, ``analytic_success``,
        ``robust``, ``q`` (or None), ``declined`` and ``planning_time`` (s).
    policies : sequence of str
        Bench names, in row order.

    Returns
    -------
    list of dict
        Keys :data:`SUMMARY_COLUMNS`: rates are fractions (NaN when empty), ``ap`` is the
        average precision of q for physics success, ``planning_time_s`` the mean in
        seconds, ``ci_low``/``ci_high`` the Wilson interval of the physics success rate.
    """
    rows = []
    for name in policies:
        rs = [r for r in records if r["policy"] == name]
        n = len(rs)
        physics = [bool(r["physics_success"]) for r in rs]
        analytic = [bool(r["analytic_success"]) for r in rs]
        low, high = wilson_interval(sum(physics), n)
        confident = [r["physics_success"] for r in rs if r["q"] is not None and r["q"] > 0.5]
        scored = [r for r in rs if r["q"] is not None]
        executed = [r for r in rs if not r["declined"]]
        rows.append(
            {
                "policy": name,
                "trials": n,
                "success_rate": _mean(analytic),
                "physics_success_rate": _mean(physics),
                "precision": _mean(confident),
                "robust_grasp_rate": _mean([bool(r["robust"]) for r in rs]),
                "ap": average_precision(
                    labels=[bool(r["physics_success"]) for r in scored],
                    scores=[r["q"] for r in scored],
                )
                if scored
                else math.nan,
                "planning_time_s": _mean([r["planning_time"] for r in rs]),
                "ci_low": low,
                "ci_high": high,
                "agreement": _mean(
                    [r["analytic_success"] == r["physics_success"] for r in executed]
                ),
            }
        )
    return rows
