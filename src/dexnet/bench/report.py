"""Report directory of a benchmark: ``results.csv``, ``report.md`` and PNG plots.

The plots are drawn by :mod:`dexnet.viz.bench`.
"""

from __future__ import annotations

import csv
import math
import re
from collections.abc import Sequence
from pathlib import Path

from dexnet.bench.metrics import SUMMARY_COLUMNS
from dexnet.viz.bench import save_success_figures

__all__ = [
    "attempt_outcome",
    "format_table",
    "outcome_table",
    "reason_rows",
    "write_report",
]

_HEADERS = {
    "policy": "Policy",
    "gripper": "Gripper",
    "trials": "Trials",
    "physics_success_rate": "Success (physics)",
    "ci": "95% CI",
    "success_rate": "Success (analytic)",
    "precision": "Precision",
    "robust_grasp_rate": "Robust grasp rate",
    "ap": "AP",
    "planning_time_s": "Planning (s)",
    "agreement": "Agreement",
}


def _pct(value: float) -> str:
    return "–" if value is None or math.isnan(value) else f"{100 * value:.1f}%"


def format_table(summary: list[dict]) -> str:
    """A markdown table of the summary rows (thesis-style: percentages, CI, times).

    A row's optional ``"gripper"`` (``BenchPolicy.gripper``: parallel jaw, suction or
    composite) fills the Gripper column; without it the cell is "–".
    """
    lines = ["| " + " | ".join(_HEADERS.values()) + " |", "|" + "---|" * len(_HEADERS)]
    for row in summary:
        cells = []
        for key in _HEADERS:
            if key == "policy":
                cells.append(row["policy"])
            elif key == "gripper":  # in the table only, not in results.csv (SUMMARY_COLUMNS)
                cells.append(row.get("gripper") or "–")
            elif key == "trials":
                cells.append(str(row["trials"]))
            elif key == "ci":
                cells.append(f"[{_pct(row['ci_low'])}, {_pct(row['ci_high'])}]")
            elif key == "ap":
                cells.append("–" if math.isnan(row["ap"]) else f"{row['ap']:.3f}")
            elif key == "planning_time_s":
                t = row["planning_time_s"]
                cells.append("–" if math.isnan(t) else f"{t:.3f}")
            else:
                cells.append(_pct(row[key]))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


_PHASE = re.compile(r"during (\w+)")


def attempt_outcome(record: dict) -> str:
    """The :data:`~dexnet.sim.outcome.OUTCOMES` name of one attempt or trial record.

    Records written before outcomes were stored get theirs from the trial reason and detail
    (the phase read from "... during <phase>"; collisions by the body the detail names).
    """
    from dexnet.sim.outcome import outcome_of

    if record.get("outcome"):
        return record["outcome"]
    detail = record.get("detail") or ""
    phase = _PHASE.search(detail)
    body = next((k for k in ("bin", "table") if f"the {k}" in detail), "object")
    return outcome_of(record["reason"], detail, phase and phase.group(1), body)


def reason_rows(records: Sequence[dict], policies: Sequence[str], nested: bool) -> list[dict]:
    """Outcome counts per policy: rows ``policy, outcome, count, attempts, share``.

    Parameters
    ----------
    records : sequence of dict
        Bin episodes (``nested``: each with its ``attempts``) or tabletop trials.
    policies : sequence of str
    nested : bool

    Returns
    -------
    list of dict
        One row per policy and outcome that occurred, outcomes in :data:`OUTCOMES` order;
        ``share`` is the fraction of the policy's attempts.
    """
    from dexnet.sim.outcome import OUTCOMES

    rows = []
    for name in policies:
        mine = [r for r in records if r["policy"] == name]
        attempts = [a for r in mine for a in r["attempts"]] if nested else mine
        counts: dict[str, int] = {}
        for a in attempts:
            key = attempt_outcome(a)
            counts[key] = counts.get(key, 0) + 1
        for key in sorted(counts, key=lambda k: list(OUTCOMES).index(k)):
            n = counts[key]
            share = n / len(attempts)
            rows.append(
                {
                    "policy": name,
                    "outcome": key,
                    "count": n,
                    "attempts": len(attempts),
                    "share": share,
                }
            )
    return rows


def outcome_table(rows: Sequence[dict], policies: Sequence[str]) -> str:
    """A markdown table of :func:`reason_rows`: one row per outcome, one column per policy.

    Parameters
    ----------
    rows : sequence of dict
        Rows of :func:`reason_rows` (``policy``, ``outcome``, ``count``, ``share``).
    policies : sequence of str
        Column order.

    Returns
    -------
    str
        Markdown: outcomes that occurred, in :data:`~dexnet.sim.outcome.OUTCOMES` order,
        with "count (share %)" cells and the outcome's meaning.
    """
    from dexnet.sim.outcome import OUTCOMES

    cells = {(r["policy"], r["outcome"]): r for r in rows}
    present = [k for k in OUTCOMES if any(o == k for _, o in cells)]
    lines = ["| Outcome | " + " | ".join(policies) + " | Meaning |",
             "|---|" + "---|" * len(policies) + "---|"]  # fmt: skip
    for key in present:
        values = []
        for name in policies:
            r = cells.get((name, key))
            values.append("–" if r is None else f"{r['count']} ({100 * r['share']:.0f}%)")
        lines.append(f"| {key} | " + " | ".join(values) + f" | {OUTCOMES[key]} |")
    return "\n".join(lines)


def write_report(out: Path, result, title: str, config=None, extra: str = "") -> None:
    """Write ``results.csv``, ``report.md``, ``success_rates.png``, ``success_curve.png``.

    Parameters
    ----------
    out : Path
        Report directory (exists).
    result : TabletopResult or BinResult
        With ``summary``, ``records``, ``policies`` and ``notes``.
    title : str
        Heading of ``report.md``.
    config : pydantic model, optional
        Settings printed in the report.
    extra : str
        Markdown appended after the table.
    """
    with (out / "results.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(SUMMARY_COLUMNS), extrasaction="ignore")
        writer.writeheader()
        for row in result.summary:
            writer.writerow(
                {k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()}
            )
    parts = [f"# {title}", ""]
    if config is not None:
        settings = config.model_dump(mode="json", exclude={"camera", "planar", "noise"})
        if hasattr(config, "objects_config"):  # the objects as loaded (the trial's mass)
            settings["object_config"] = config.objects_config().model_dump(mode="json")
        noise = getattr(config, "noise", None)
        if noise is not None:
            settings["noise_sigma_m"] = noise.sigma if noise.additive else 0.0
            settings["multiplicative_noise"] = noise.multiplicative
        parts += ["Settings: " + ", ".join(f"`{k}={v}`" for k, v in settings.items()), ""]
    parts += [format_table(result.summary), ""]
    parts += [
        "Success (physics): lifted, transported and shaken in MuJoCo, with a 95% Wilson "
        "interval. Success (analytic): collision-free and robust Ferrari-Canny > 0.002 "
        "(suction: seal and robust wrench resistance > 0.5) on the true mesh. Precision: "
        "physics success among grasps with q > 0.5. AP: average precision of q against the "
        "physics outcome. Agreement: analytic == physics among executed grasps. Declined "
        "plans count as failures.",
        "",
        "Outcomes of the physics trials (count and % of the policy's trials):",
        "",
        outcome_table(reason_rows(result.records, result.policies, False), result.policies),
        "",
    ]
    if extra:
        parts += [extra, ""]
    if result.notes:
        parts += ["Notes:", ""] + [f"- {n}" for n in result.notes] + [""]
    parts += ["![success rates](success_rates.png)", "", "![success curve](success_curve.png)"]
    (out / "report.md").write_text("\n".join(parts) + "\n")
    save_success_figures(out, result.summary, result.records, result.policies)
