"""Pictures of GQ-CNN training and evaluation: loss/accuracy curves, ROC, PR, reliability.

matplotlib (Agg) is imported on use. :mod:`dexnet.learn.report` writes the reports that
embed them; these functions take the numbers only (an ``Evaluation``'s attributes), so
nothing here imports torch.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from dexnet.learn.evaluate import Evaluation

__all__ = ["plot_curves", "plot_pr", "plot_reliability", "plot_roc"]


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


def plot_roc(evaluation: Evaluation, path: Path) -> None:
    """ROC curve of an evaluation (``.roc()``, ``.metrics["roc_auc"]``) to the PNG ``path``.

    Parameters
    ----------
    evaluation : dexnet.learn.evaluate.Evaluation
        Its ``roc()`` (false and true positive rates) and ``metrics["roc_auc"]``.
    path : Path
        PNG to write.
    """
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


def plot_pr(evaluation: Evaluation, path: Path) -> None:
    """Precision-recall curve of an evaluation to the PNG ``path``.

    Parameters
    ----------
    evaluation : dexnet.learn.evaluate.Evaluation
        Its ``precision_recall()``, ``metrics["average_precision"]`` and
        ``metrics["positive_fraction"]`` (the chance level, drawn dotted).
    path : Path
        PNG to write.
    """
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


def plot_reliability(evaluation: Evaluation, path: Path) -> None:
    """Reliability diagram (``.calibration``: bin edges, mean q, success rate) to ``path``.

    Parameters
    ----------
    evaluation : dexnet.learn.evaluate.Evaluation
        Its ``calibration`` dict: equal-width ``edges`` (B + 1,) of predicted
        probability, ``count`` and ``fraction_positive`` (B,) per bin (empty bins are
        not drawn) and ``expected_calibration_error``.
    path : Path
        PNG to write.
    """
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
