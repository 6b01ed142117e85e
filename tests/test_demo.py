"""``dexnet demo --quick`` (about 40 s): every stage runs and the report links what it made."""

from __future__ import annotations

import csv
import re

import pytest
from typer.testing import CliRunner

from dexnet.bench import SUMMARY_COLUMNS
from dexnet.bench.bin import BIN_COLUMNS
from dexnet.cli import app

pytest.importorskip("mujoco")
pytest.importorskip("torch")

runner = CliRunner()


def _numbers(path):
    with path.open() as f:
        return [{k: v for k, v in r.items() if not k.startswith("planning_time")
                 and k != "picks_per_hour"} for r in csv.DictReader(f)]  # fmt: skip


def test_quick_demo_writes_a_complete_report_and_resumes(tmp_path):
    out = tmp_path / "demo"
    args = ["demo", "--quick", "--out", str(out), "--workers", "1", "--backend", "raycast"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    for n, title in enumerate(("database", "dataset", "training", "planning", "benchmarks",
                               "report"), start=1):  # fmt: skip
        assert f"Stage {n}/6 · {title}" in result.output
    report = (out / "report.md").read_text()
    headings = ("# Dex-Net demo", "## 1. Object database", "## 2. Training dataset",
                "## 3. Brief GQ-CNN training", "## 4. Planning", "## 5. Benchmarks")  # fmt: skip
    for heading in headings:
        assert heading in report
    # every linked file exists
    links = re.findall(r"\]\(([^)]+)\)", report)
    assert any(link.startswith("plans/") for link in links)
    for link in links:
        assert (out / link).is_file(), link
    with (out / "bench-tabletop" / "results.csv").open() as f:
        assert tuple(csv.DictReader(f).fieldnames) == SUMMARY_COLUMNS
    with (out / "bench-bin" / "results.csv").open() as f:
        assert tuple(csv.DictReader(f).fieldnames) == BIN_COLUMNS
    assert "| accuracy |" in report and "| gqcnn-pj |" in report
    tabletop = _numbers(out / "bench-tabletop" / "results.csv")
    heap = _numbers(out / "bench-bin" / "results.csv")
    # a second run resumes every stage and reproduces the numbers
    again = runner.invoke(app, args)
    assert again.exit_code == 0, again.output
    assert "reused the finished model" in again.output
    assert _numbers(out / "bench-tabletop" / "results.csv") == tabletop
    assert _numbers(out / "bench-bin" / "results.csv") == heap
    strip = lambda text: re.sub(r"\| [a-z]+ \| [0-9.]+ \|", "", text)  # noqa: E731 stage times
    assert strip((out / "report.md").read_text()) == strip(report)
