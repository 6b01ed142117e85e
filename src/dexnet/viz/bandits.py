"""Pictures of the Dex-Net 1.0 bandit studies: convergence (Fig. 3.5) and sensitivity (Fig. 3.8).

matplotlib (Agg) is imported on use; :mod:`dexnet.mab.run` writes the CSVs beside them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_convergence", "plot_sensitivity"]


def plot_convergence(path: Path, iterations, summary: dict, prior_methods) -> None:
    """Fig. 3.5: mean normalized P_F per method against iterations (log), 95 % bands.

    Parameters
    ----------
    path : Path
        PNG written.
    iterations : (T,) int
        Recorded iterations (0: before any pull, drawn at the left edge).
    summary : dict
        ``{"objects": n, "methods": {name: {"mean": (T,), "half_width": (T,)}}}``.
    prior_methods : collection of str
        Methods drawn with thicker lines (those with priors).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    x = np.maximum(np.asarray(iterations), 0.8)  # iteration 0 (prior only) drawn at the left
    for name, curve in summary["methods"].items():
        mean, half = np.array(curve["mean"]), np.array(curve["half_width"])
        ax.plot(x, mean, label=name, lw=2 if name in prior_methods else 1.5)
        ax.fill_between(x, mean - half, mean + half, alpha=0.2)
    ax.set_xscale("log")
    ax.set_xlabel("iteration (log; leftmost: before any pull)")
    ax.set_ylabel("normalized P_F of the reported grasp")
    ax.set_title(f"Dex-Net 1.0 bandits: {summary['objects']} test objects (Fig. 3.5)")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_sensitivity(path: Path, name: str, summaries: dict) -> None:
    """Fig. 3.8: the chosen method's curve under bandwidth and uncertainty variants.

    Parameters
    ----------
    path : Path
        PNG written.
    name : str
        The method whose curves are drawn.
    summaries : dict
        Variant -> a study summary (as :func:`plot_convergence`'s, plus ``"iterations"``);
        ``"default"`` is the chosen setting, the others are named ``bandwidth...`` or
        ``uncertainty...`` for the two panels.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    panels = (("bandwidth", "kernel bandwidths"), ("uncertainty", "pose and friction uncertainty"))
    for ax, (prefix, title) in zip(axes, panels, strict=True):
        for variant, summary in summaries.items():
            if variant != "default" and not variant.startswith(prefix):
                continue
            x = np.maximum(np.asarray(summary["iterations"]), 0.8)
            mean = np.array(summary["methods"][name]["mean"])
            half = np.array(summary["methods"][name]["half_width"])
            label = f"{name} (chosen)" if variant == "default" else variant
            ax.plot(x, mean, label=label, lw=2 if variant == "default" else 1.5)
            ax.fill_between(x, mean - half, mean + half, alpha=0.15)
        ax.set_xscale("log")
        ax.set_xlabel("iteration (log; leftmost: before any pull)")
        ax.set_title(f"Sensitivity to the {title}")
        ax.grid(alpha=0.3)
        ax.legend()
    axes[0].set_ylabel("normalized P_F of the reported grasp")
    fig.suptitle("Dex-Net 1.0 sensitivity (thesis Fig. 3.8)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
