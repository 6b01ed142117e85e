"""``dexnet bench`` commands (the sub-app, before it is mounted)."""

from __future__ import annotations

import csv

from typer.testing import CliRunner

from dexnet.bench import SUMMARY_COLUMNS
from dexnet.commands.bench import bench_app

runner = CliRunner()


POLICIES = ["random", "igq", "oracle"]
#: results.csv of ``dexnet bench tabletop``, as documented (dexnet.bench.SUMMARY_COLUMNS)
COLUMNS = [
    "policy", "trials", "success_rate", "physics_success_rate", "precision",
    "robust_grasp_rate", "ap", "planning_time_s", "ci_low", "ci_high", "agreement",
]  # fmt: skip
TIMING = {"planning_time_s"}


def _tabletop(out, objects, seed=3):
    args = ["tabletop", "--policies", ",".join(POLICIES), "--trials", "3", "--seed", str(seed),
            "--out", str(out), "--backend", "raycast"]  # fmt: skip
    for path in objects:
        args += ["--objects", path]
    result = runner.invoke(bench_app, args)
    assert result.exit_code == 0, result.output
    return result


def _rows(out):
    with (out / "results.csv").open() as f:
        reader = csv.DictReader(f)
        return reader.fieldnames, list(reader)


def test_tabletop_command_report_is_complete_and_reproducible(tmp_path, bench_objects):
    """The short end-to-end benchmark CI runs: report structure, and same seed → same numbers."""
    result = _tabletop(tmp_path / "a", bench_objects)
    assert "Success (physics)" in result.output
    out = tmp_path / "a"
    columns, rows = _rows(out)
    assert columns == COLUMNS == list(SUMMARY_COLUMNS)
    assert [r["policy"] for r in rows] == POLICIES
    assert all(r["trials"] == "3" for r in rows)
    for row in rows:
        for key in ("success_rate", "physics_success_rate", "robust_grasp_rate", "agreement"):
            assert 0.0 <= float(row[key]) <= 1.0, (row["policy"], key)
    report = (out / "report.md").read_text()
    table = [line for line in report.splitlines() if line.startswith("|")]
    assert table[0].startswith("| Policy | Gripper | Trials | Success (physics) | 95% CI |")
    assert [line.split("|")[1].strip() for line in table[2 : 2 + len(POLICIES)]] == POLICIES
    for png in ("success_rates.png", "success_curve.png"):
        assert (out / png).stat().st_size > 1000
        assert f"]({png})" in report
    _tabletop(tmp_path / "b", bench_objects)
    _, again = _rows(tmp_path / "b")

    def numbers(table_rows):
        return [{k: v for k, v in r.items() if k not in TIMING} for r in table_rows]

    assert numbers(again) == numbers(rows)
    # a rerun in place resumes: every record is reused and the numbers stay
    rerun = _tabletop(out, bench_objects)
    assert "reused 9" in rerun.output
    assert numbers(_rows(out)[1]) == numbers(rows)


def test_unknown_policy_is_a_one_line_error(tmp_path):
    result = runner.invoke(bench_app, ["tabletop", "-p", "nope", "--out", str(tmp_path)])
    assert result.exit_code == 1
    assert "unknown bench policy" in result.output


def test_objects_are_comma_separated_like_policies(tmp_path):
    """``--objects a,b`` is two objects: the error names the one unknown key alone."""
    args = ["tabletop", "-p", "random", "--objects", "builtin/box-01,builtin/nope-99",
            "--trials", "1", "--out", str(tmp_path), "--backend", "raycast"]  # fmt: skip
    result = runner.invoke(bench_app, args)
    assert result.exit_code == 1
    assert "unknown object 'builtin/nope-99'" in result.output
    assert "box-01,builtin" not in result.output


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


def test_bin_replay_command_writes_the_frames(tmp_path, bench_objects):
    args = ["bin", "--policies", "oracle-suction", "--num-objects", "2", "--max-attempts", "2",
            "--out", str(tmp_path), "--backend", "raycast"]  # fmt: skip
    for path in bench_objects:
        args += ["--objects", path]
    assert runner.invoke(bench_app, args).exit_code == 0
    assert (tmp_path / "reasons.csv").is_file()
    result = runner.invoke(bench_app, [*args, "--replay", "0:0", "--frames", "depth"])
    assert result.exit_code == 0, result.output
    assert "episode 0 attempt 0:" in result.output and "differs" not in result.output
    directory = tmp_path / "replay" / "e0-a0-oracle-suction"
    assert (directory / "observation.png").is_file() and (directory / "1_approach.png").is_file()
    bad = runner.invoke(bench_app, [*args, "--replay", "0:0", "--policies", "igq"])
    assert bad.exit_code != 0 and "exactly one policy" in bad.output
