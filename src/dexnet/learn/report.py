"""Evaluation reports: markdown, CSV and JSON beside the PNGs of :mod:`dexnet.viz.learning`.

Training and evaluation call these only after their numbers are computed.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from dexnet.learn.evaluate import Evaluation
from dexnet.viz.learning import plot_curves, plot_pr, plot_reliability, plot_roc

__all__ = ["plot_curves", "write_report"]

#: Objects listed in the markdown table (worst accuracy first); all are in per_object.csv.
REPORT_OBJECTS = 25


def _fmt(value) -> str:
    if value is None or (isinstance(value, float) and not np.isfinite(value)):
        return "–"
    return f"{value:.4f}" if isinstance(value, float) else str(value)


def write_report(evaluation: Evaluation, out_dir: str | Path, curves: dict | None = None) -> Path:
    """Write report.md, metrics.json, per_object.csv, roc.png, pr.png, reliability.png.

    Parameters
    ----------
    evaluation : Evaluation
    out_dir : path
        Folder (created), usually the model directory.
    curves : dict, optional
        Training curves; also plotted to curves.png and linked.

    Returns
    -------
    Path of report.md.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    plot_roc(evaluation, out / "roc.png")
    plot_pr(evaluation, out / "pr.png")
    plot_reliability(evaluation, out / "reliability.png")
    (out / "metrics.json").write_text(json.dumps(evaluation.to_json(), indent=1))
    with open(out / "per_object.csv", "w", newline="") as handle:
        columns = [
            "object_id",
            "name",
            "num_samples",
            "positive_fraction",
            "accuracy",
            "balanced_accuracy",
            "average_precision",
            "mean_score",
        ]
        writer = csv.DictWriter(handle, fieldnames=columns)
        writer.writeheader()
        writer.writerows(evaluation.per_object)
    m = evaluation.metrics
    lines = [
        f"# Evaluation of {evaluation.model}",
        "",
        f"Dataset `{evaluation.dataset}`, split **{evaluation.split}**: {m['num_samples']} "
        f"grasps, {_fmt(m['positive_fraction'])} positive, "
        f"{len(evaluation.per_object)} objects.",
        "",
        "| metric | value |",
        "|---|---|",
    ]
    for key in (
        "accuracy",
        "balanced_accuracy",
        "precision",
        "recall",
        "f1",
        "true_negative_rate",
        "average_precision",
        "roc_auc",
        "log_loss",
    ):
        lines.append(f"| {key.replace('_', ' ')} | {_fmt(m[key])} |")
    lines.append(
        f"| expected calibration error | "
        f"{_fmt(evaluation.calibration['expected_calibration_error'])} |"
    )
    lines += [
        "",
        f"Confusion at 0.5: TP {m['tp']}, FP {m['fp']}, TN {m['tn']}, FN {m['fn']}.",
        "",
        "![ROC](roc.png) ![precision-recall](pr.png) ![reliability](reliability.png)",
    ]
    if curves:
        plot_curves(curves, out / "curves.png")
        lines += ["", "## Training", "", "![training curves](curves.png)"]
    if evaluation.per_object:
        shown = evaluation.per_object[:REPORT_OBJECTS]
        lines += [
            "",
            f"## Per object (worst {len(shown)} of {len(evaluation.per_object)} by "
            "accuracy; all in per_object.csv)",
            "",
            "| object | grasps | positive | accuracy | balanced acc. | AP |",
            "|---|---|---|---|---|---|",
        ]
        for row in shown:
            lines.append(
                f"| {row['name']} | {row['num_samples']} | "
                f"{_fmt(row['positive_fraction'])} | {_fmt(row['accuracy'])} | "
                f"{_fmt(row['balanced_accuracy'])} | {_fmt(row['average_precision'])} |"
            )
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
