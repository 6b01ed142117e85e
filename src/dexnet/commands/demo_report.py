"""``report.md`` of ``dexnet demo``: one page linking every stage's tables and images."""

from __future__ import annotations

import math
from pathlib import Path

__all__ = ["write_demo_report"]


def _pct(value) -> str:
    return "–" if value is None or (isinstance(value, float) and math.isnan(value)) else (
        f"{100 * value:.1f}%"
    )  # fmt: skip


def _num(value, digits: int = 3) -> str:
    return "–" if value is None else f"{value:.{digits}f}"


def _database_section(database: list[dict]) -> list[str]:
    lines = [
        "## 1. Object database", "",
        "Stable poses, grasps sampled per gripper, and the fraction of parallel-jaw grasps "
        "whose robust Ferrari-Canny exceeds 0.002 (suction labels depend on the pose).", "",
        "| Object | Stable poses | Parallel-jaw grasps | Robust | Suction grasps |",
        "|---|---|---|---|---|",
    ]  # fmt: skip
    for row in database:
        lines.append(
            f"| {row['object']} | {row['poses']} | {row.get('yumi_grasps', '–')} | "
            f"{_pct(row.get('yumi_robust'))} | {row.get('suction_grasps', '–')} |"
        )
    return lines + [""]


def _dataset_section(card: str) -> list[str]:
    facts = [line for line in card.splitlines()[1:] if line.startswith("- ")]
    return ["## 2. Training dataset (parallel jaw)", "", *facts, "",
            "![dataset card](dataset/card.png)", ""]  # fmt: skip


def _training_section(metrics: dict, epochs: int, architecture: str) -> list[str]:
    keys = ("accuracy", "balanced_accuracy", "precision", "recall", "average_precision",
            "roc_auc", "num_samples")  # fmt: skip
    lines = [
        "## 3. Brief GQ-CNN training", "",
        f"`{architecture}`, {epochs} epoch(s), evaluated on held-out objects (object-wise "
        "split). This only shows that the pipeline trains; the plans and benchmarks below use "
        "the shipped models. Full report: [model/report.md](model/report.md).", "",
        "| Metric | Value |", "|---|---|",
    ]  # fmt: skip
    for key in keys:
        value = metrics.get(key)
        text = f"{value:.4f}" if isinstance(value, float) else str(value)
        lines.append(f"| {key.replace('_', ' ')} | {text} |")
    return lines + ["", "![training curves](model/curves.png)", ""]


def _planning_section(plans: list[dict]) -> list[str]:
    lines = [
        "## 4. Planning on rendered held-out scenes", "",
        "CEM on the shipped GQ-CNNs (`gqcnn-pj`: parallel jaw, `gqcnn-suction`: suction); "
        "each grasp is judged on the true mesh (robust Ferrari-Canny > 0.002, or seal and "
        "robust wrench resistance > 0.5).", "",
        "| Scene | Object | Policy | q | Robust quality | Analytic success |",
        "|---|---|---|---|---|---|",
    ]  # fmt: skip
    for row in plans:
        quality = row["robust_quality"]
        lines.append(
            f"| {row['scene']} | {row['object']} | {row['policy']} | {_num(row['q'])} | "
            f"{_num(quality, 4)} | {'yes' if row['analytic_success'] else 'no'} |"
        )
    lines.append("")
    lines += [f"![{r['policy']} on scene {r['scene']}](plans/{r['png']})" for r in plans
              if r["png"]]  # fmt: skip
    return lines + [""]


def _bench_section(tabletop, heap) -> list[str]:
    from dexnet.bench.report import format_table

    lines = [
        "## 5. Benchmarks", "",
        "### Tabletop (single held-out objects)", "",
        format_table(tabletop.summary), "",
        "Details, outcome reasons and settings: "
        "[bench-tabletop/report.md](bench-tabletop/report.md); numbers: "
        "[bench-tabletop/results.csv](bench-tabletop/results.csv).", "",
        "![tabletop success rates](bench-tabletop/success_rates.png)", "",
        "### Bin picking (one heap)", "",
        "| Policy | Attempts | Picks | Success | Cleared | Picks/h |", "|---|---|---|---|---|---|",
    ]  # fmt: skip
    for r in heap.summary:
        lines.append(
            f"| {r['policy']} | {r['attempts']} | {r['picks']} | {_pct(r['success_rate'])} | "
            f"{_pct(r['cleared'])} | {r['picks_per_hour']:.0f} |"
        )
    lines += ["", "Details: [bench-bin/report.md](bench-bin/report.md).", "",
              "![bin picks](bench-bin/picks_vs_attempts.png)", ""]  # fmt: skip
    notes = tabletop.notes + heap.notes
    if notes:
        lines += ["Notes:", ""] + [f"- {n}" for n in notes] + [""]
    return lines


def write_demo_report(
    out: Path, *, sizes, seed: int, database, card: str, metrics: dict, plans, tabletop, heap,
    times: dict[str, float], architecture: str,
) -> Path:  # fmt: skip
    """Write ``out/report.md`` (and the dataset card figure) and return its path.

    Parameters
    ----------
    out : Path
        Demo folder (holds the stage folders).
    sizes : DemoSizes
    seed : int
    database : list of dict
        Rows of the database table.
    card : str
        Dataset card (markdown).
    metrics : dict
        Held-out metrics of the trained model.
    plans : list of dict
        Rows of the planning stage.
    tabletop, heap : TabletopResult, BinResult
    times : dict of str to float
        Wall seconds per stage (the only numbers that vary between runs of one seed).
    architecture : str
        Architecture of the briefly trained GQ-CNN.
    """
    from dexnet.data.dataset import TrainingDataset
    from dexnet.viz.datasets import save_card_figure

    save_card_figure(TrainingDataset(out / "dataset"), out / "dataset" / "card.png")
    total = sum(times.values())
    lines = [
        "# Dex-Net demo", "",
        f"Seed {seed}; {len(sizes.objects)} training objects, both grippers; "
        f"{sizes.trials} tabletop trials, a heap of {sizes.bin_objects} objects. Every number "
        "below is reproduced by the same command and seed, except wall times (stage times, "
        "planning times and the picks per hour that include them).", "",
        "| Stage | Wall time (s) |", "|---|---|",
        *[f"| {name} | {seconds:.1f} |" for name, seconds in times.items()],
        f"| total | {total:.1f} |", "",
    ]  # fmt: skip
    lines += _database_section(database)
    lines += _dataset_section(card)
    lines += _training_section(metrics, sizes.epochs, architecture)
    lines += _planning_section(plans)
    lines += _bench_section(tabletop, heap)
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
