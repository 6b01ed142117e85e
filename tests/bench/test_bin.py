"""Bin-picking benchmark: episode records, summary, determinism, resume."""

from __future__ import annotations

from dexnet.bench.bin import BIN_COLUMNS, BinBenchConfig, run_bin
from dexnet.bench.records import load_records


def _config(objects):
    return BinBenchConfig(
        seed=1, episodes=1, num_objects=2, max_attempts=3, objects=objects, backend="raycast"
    )


def _stable(records):
    return [
        {**r, "attempts": [{k: v for k, v in a.items() if k != "planning_time"}
                           for a in r["attempts"]]}
        for r in records
    ]  # fmt: skip


def test_bin_episode_and_resume(tmp_path, bench_objects):
    result = run_bin(tmp_path, _config(bench_objects), ["igq"])
    assert result.policies == ["igq"]
    (episode,) = result.records
    assert 1 <= len(episode["attempts"]) <= 3
    assert episode["stop"] in ("cleared", "failures", "attempt_limit")
    picks = sum(a["success"] for a in episode["attempts"])
    assert episode["remaining"] == 2 - picks
    (row,) = result.summary
    assert set(row) == set(BIN_COLUMNS)
    assert row["picks"] == picks and row["cleared"] == picks / 2
    assert row["picks_per_hour"] <= 3600 / 10 * row["success_rate"] + 1e-9
    for name in ("results.csv", "report.md", "picks_vs_attempts.png", "episodes.jsonl"):
        assert (tmp_path / name).is_file()
    again = run_bin(tmp_path, _config(bench_objects), ["igq"])
    assert again.reused == 1
    assert len(load_records(tmp_path / "episodes.jsonl")) == 1
    fresh = run_bin(tmp_path / "fresh", _config(bench_objects), ["igq"])
    assert _stable(fresh.records) == _stable(result.records)
