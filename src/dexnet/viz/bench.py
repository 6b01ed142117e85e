"""Pictures of benchmark results: success rates with intervals, cumulative successes.

matplotlib (Agg) is imported on use; the reports of :mod:`dexnet.bench.report` and
:mod:`dexnet.bench.bin` embed these PNGs.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

__all__ = ["plot_binned_rates", "plot_cumulative", "save_picks_curve", "save_success_figures"]


def save_success_figures(
    out: Path, summary: Sequence[dict], records: Sequence[dict], policies: Sequence[str]
) -> None:
    """Write ``success_rates.png`` and ``success_curve.png`` in the folder ``out``.

    The first: physics success per policy with 95 % Wilson bars; the second: cumulative
    successes per attempt.

    Parameters
    ----------
    summary : rows with ``policy``, ``physics_success_rate``, ``ci_low``, ``ci_high``
    records : one per trial, with ``policy`` and ``physics_success``
    policies : the policies in their report order
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [row["policy"] for row in summary]
    rates = np.array([row["physics_success_rate"] for row in summary], dtype=float)
    low = np.array([row["ci_low"] for row in summary], dtype=float)
    high = np.array([row["ci_high"] for row in summary], dtype=float)
    rates, low, high = (np.nan_to_num(a) for a in (rates, low, high))
    fig, ax = plt.subplots(figsize=(max(4.0, 0.9 * len(names) + 1), 3.5))
    x = np.arange(len(names))
    ax.bar(x, rates, yerr=[np.clip(rates - low, 0, None), np.clip(high - rates, 0, None)],
           capsize=4, color="tab:blue")  # fmt: skip
    ax.set_xticks(x, names, rotation=30, ha="right")
    ax.set_ylim(0, 1)
    ax.set_ylabel("physics success rate")
    ax.set_title("Success rate (95% Wilson CI)")
    fig.tight_layout()
    fig.savefig(out / "success_rates.png", dpi=100)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(5, 3.5))
    curves = {
        name: [bool(r["physics_success"]) for r in records if r["policy"] == name]
        for name in policies
    }
    plot_cumulative(ax, curves)
    ax.set_xlabel("attempts")
    ax.set_ylabel("successful grasps")
    ax.set_title("Successes vs attempts")
    fig.tight_layout()
    fig.savefig(out / "success_curve.png", dpi=100)
    plt.close(fig)


#: (line style, marker) per policy in order; with ten colors no two policies look alike.
_STYLES = (("-", "o"), ("--", "s"), ("-.", "^"), (":", "D"), ("-", "v"), ("--", "P"))
#: Vertical offset between curves with identical results, as a fraction of the y range.
_TIE_OFFSET = 0.012


def plot_cumulative(ax, curves: dict[str, list[bool]]) -> None:
    """Cumulative successes per attempt, one line per policy, every policy visible.

    Each policy gets its own color, line style and marker. Policies with identical results
    (often a policy that matches the oracle) would hide under one line: the group's reference
    (an oracle if one is in it, else its first policy) is drawn as is, each other member
    shifted up by a small fraction of the y range, with a legend entry that says
    ``= <reference>`` so the shift is never read as a difference.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    curves : dict of str to list of bool
        Policy name → success of each attempt, in order; empty lists are skipped.
    """
    groups: dict[tuple[bool, ...], list[str]] = {}
    for name, hits in curves.items():
        if hits:
            groups.setdefault(tuple(hits), []).append(name)
    reference = {}
    for members in groups.values():
        first = next((m for m in members if m.startswith("oracle")), members[0])
        for rank, name in enumerate([first] + [m for m in members if m != first]):
            reference[name] = (first, rank)
    top = max((sum(hits) for hits in groups), default=0)
    step = _TIE_OFFSET * max(top, 1)
    for i, (name, hits) in enumerate(curves.items()):
        if not hits:
            continue
        first, rank = reference[name]
        linestyle, marker = _STYLES[i % len(_STYLES)]
        ax.plot(
            np.arange(1, len(hits) + 1),
            np.cumsum(hits) + step * rank,
            label=name if rank == 0 else f"{name} (= {first})",
            color=f"C{i % 10}",
            linestyle=linestyle,
            marker=marker,
            markersize=4,
            markevery=max(1, len(hits) // 8),
            linewidth=1.5,
        )
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True))  # attempts and successes are counts
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    if groups:
        ax.legend(fontsize=7)


def save_picks_curve(out: Path, records: Sequence[dict], policies: Sequence[str]) -> None:
    """``picks_vs_attempts.png`` in ``out``: cumulative picks per attempt over all episodes.

    Parameters
    ----------
    out : Path
        Existing folder the PNG is written to.
    records : sequence of dict
        Bin episodes in order, each with ``policy`` and ``attempts`` (a list of dicts with
        a boolean ``success``); a policy's attempts are concatenated over its episodes.
    policies : sequence of str
        The policies to draw, in legend order (see :func:`plot_cumulative`).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 3.5))
    curves = {
        name: [a["success"] for r in records if r["policy"] == name for a in r["attempts"]]
        for name in policies
    }
    plot_cumulative(ax, curves)
    ax.set_xlabel("attempts")
    ax.set_ylabel("cumulative picks")
    fig.tight_layout()
    fig.savefig(out / "picks_vs_attempts.png", dpi=100)
    plt.close(fig)


def plot_binned_rates(path: Path, panels: Sequence[tuple[str, Sequence[tuple]]]) -> None:
    """Success rate per bin of a score, one panel each, 95 % normal error bars (PNG).

    Parameters
    ----------
    path : Path
        PNG file to write.
    panels : sequence of (title, bins)
        ``bins``: ``(mean score, success rate, count)`` per bin (may be empty).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(panels), figsize=(3.2 * len(panels), 3.2), squeeze=False)
    for ax, (title, bins) in zip(axes[0], panels, strict=True):
        if len(bins):
            x, rate, count = (np.array(v) for v in zip(*bins, strict=True))
            se = np.sqrt(rate * (1 - rate) / np.maximum(count, 1))
            ax.errorbar(x, rate, yerr=1.96 * se, marker="o", capsize=3)
            for xi, ri, ci in zip(x, rate, count, strict=True):
                ax.annotate(f"n={ci}", (xi, ri), textcoords="offset points", xytext=(3, 5),
                            fontsize=7)  # fmt: skip
        ax.set_ylim(-0.05, 1.05)
        ax.set_title(title, fontsize=8)
        ax.set_xlabel("metric value (bin mean)", fontsize=8)
        ax.set_ylabel("physics success rate", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
