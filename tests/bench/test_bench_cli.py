"""``dexnet bench`` commands (the sub-app, before it is mounted)."""

from __future__ import annotations

import csv

from typer.testing import CliRunner

from dexnet.commands.bench import bench_app

runner = CliRunner()


def test_tabletop_command(tmp_path, bench_objects):
    args = ["tabletop", "--policies", "random,oracle", "--trials", "1", "--seed", "3",
            "--out", str(tmp_path), "--backend", "raycast"]  # fmt: skip
    for path in bench_objects:
        args += ["--objects", path]
    result = runner.invoke(bench_app, args)
    assert result.exit_code == 0, result.output
    assert "Success (physics)" in result.output
    with (tmp_path / "results.csv").open() as f:
        assert [r["policy"] for r in csv.DictReader(f)] == ["random", "oracle"]


def test_unknown_policy_is_a_one_line_error(tmp_path):
    result = runner.invoke(bench_app, ["tabletop", "-p", "nope", "--out", str(tmp_path)])
    assert result.exit_code == 1
    assert "unknown bench policy" in result.output


def test_bin_command(tmp_path, bench_objects):
    args = ["bin", "--policies", "igq", "--num-objects", "2", "--max-attempts", "4",
            "--out", str(tmp_path), "--backend", "raycast"]  # fmt: skip
    for path in bench_objects:
        args += ["--objects", path]
    result = runner.invoke(bench_app, args)
    assert result.exit_code == 0, result.output
    assert (tmp_path / "picks_vs_attempts.png").is_file()
    with (tmp_path / "results.csv").open() as f:
        row = next(csv.DictReader(f))
    assert row["policy"] == "igq" and 1 <= int(row["attempts"]) <= 4
