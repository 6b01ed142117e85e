"""Evaluation reports (markdown + PNG) and training-curve plots, with matplotlib (Agg).

Plotting lives here, outside training and evaluation; both call these functions only after
their numbers are computed.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from dexnet.learn.evaluate import Evaluation

__all__ = ["plot_curves", "write_report"]

#: Objects listed in the markdown table (worst accuracy first); all are in per_object.csv.
REPORT_OBJECTS = 25


def _figure(width: float = 4.5, height: float = 4.0):
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt, *plt.subplots(figsize=(width, height), dpi=110)


def _save(plt, fig, path: Path) -> None:
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_curves(curves: dict, path: str | Path) -> Path:
    """Training loss / accuracy (per logged step) and validation (per epoch) to a PNG.

    Parameters
    ----------
    curves : dict
        ``{"train": [{"epoch", "loss", "accuracy", ...}], "val": [{"epoch", ...}]}``.
    path : path
    """
    plt, fig, ax = _figure(9.0, 3.6)
    fig.delaxes(ax)
    loss_ax, acc_ax = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    for name, style in (("train", "-"), ("val", "o-")):
        points = curves.get(name, [])
        if not points:
            continue
        epoch = [p["epoch"] for p in points]
        loss_ax.plot(epoch, [p["loss"] for p in points], style, label=name, markersize=3)
        acc_ax.plot(epoch, [p["accuracy"] for p in points], style, label=name, markersize=3)
    loss_ax.set(xlabel="epoch", ylabel="cross-entropy", title="loss")
    acc_ax.set(xlabel="epoch", ylabel="accuracy", title="accuracy")
    for axis in (loss_ax, acc_ax):
        axis.grid(alpha=0.3)
        axis.legend()
    path = Path(path)
    _save(plt, fig, path)
    return path


def _plot_roc(evaluation: Evaluation, path: Path) -> None:
    fpr, tpr, _ = evaluation.roc()
    plt, fig, ax = _figure()
    ax.plot(fpr, tpr, label=f"AUC {evaluation.metrics['roc_auc']:.3f}")
    ax.plot([0, 1], [0, 1], "k:", linewidth=0.8)
    ax.set(
        xlabel="false positive rate",
        ylabel="true positive rate",
        title="ROC",
        xlim=(0, 1),
        ylim=(0, 1.01),
    )
    ax.legend(loc="lower right")
    ax.grid(alpha=0.3)
    _save(plt, fig, path)


def _plot_pr(evaluation: Evaluation, path: Path) -> None:
    precision, recall, _ = evaluation.precision_recall()
    plt, fig, ax = _figure()
    ax.step(
        np.r_[0.0, recall],
        np.r_[1.0, precision],
        where="post",
        label=f"AP {evaluation.metrics['average_precision']:.3f}",
    )
    ax.axhline(evaluation.metrics["positive_fraction"], color="k", linestyle=":", linewidth=0.8)
    ax.set(
        xlabel="recall", ylabel="precision", title="precision-recall", xlim=(0, 1), ylim=(0, 1.01)
    )
    ax.legend(loc="lower left")
    ax.grid(alpha=0.3)
    _save(plt, fig, path)


def _plot_reliability(evaluation: Evaluation, path: Path) -> None:
    cal = evaluation.calibration
    centers = 0.5 * (cal["edges"][1:] + cal["edges"][:-1])
    width = cal["edges"][1] - cal["edges"][0]
    plt, fig, ax = _figure()
    filled = cal["count"] > 0
    ax.bar(
        centers[filled],
        cal["fraction_positive"][filled],
        width=width * 0.9,
        edgecolor="k",
        alpha=0.7,
        label="observed",
    )
    ax.plot([0, 1], [0, 1], "k:", linewidth=0.8, label="perfect")
    ax.set(
        xlabel="predicted probability",
        ylabel="fraction positive",
        title=f"reliability (ECE {cal['expected_calibration_error']:.3f})",
        xlim=(0, 1),
        ylim=(0, 1),
    )
    ax.legend(loc="upper left")
    _save(plt, fig, path)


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
    _plot_roc(evaluation, out / "roc.png")
    _plot_pr(evaluation, out / "pr.png")
    _plot_reliability(evaluation, out / "reliability.png")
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
