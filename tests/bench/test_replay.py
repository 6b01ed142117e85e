"""Replaying one bin attempt: the same outcome as the benchmark's, every time, and its PNGs."""

from __future__ import annotations

import json

import pytest

from dexnet.bench.bin import BinBenchConfig, run_bin
from dexnet.bench.replay import parse_attempt, replay_attempt
from dexnet.errors import DexnetError


def _config(objects):
    return BinBenchConfig(
        seed=1, episodes=1, num_objects=2, max_attempts=3, objects=objects, backend="raycast"
    )


@pytest.mark.parametrize("renderer", ["mujoco", "depth"])
def test_replay_reproduces_the_attempt_and_writes_its_pictures(tmp_path, bench_objects, renderer):
    config = _config(bench_objects)
    result = run_bin(tmp_path, config, ["oracle-suction"])
    attempts = result.records[0]["attempts"]
    last = len(attempts) - 1
    first = replay_attempt(tmp_path, config, "oracle-suction", 0, last, renderer=renderer)
    again = replay_attempt(tmp_path, config, "oracle-suction", 0, last, renderer=renderer)
    assert first.matches is True, (first.record, first.stored)
    assert first.stored == attempts[last]
    keep = ("success", "reason", "outcome", "detail", "object", "target", "q")
    assert {k: first.record[k] for k in keep} == {k: again.record[k] for k in keep}
    assert first.renderer in (renderer, "depth")
    names = [p.name for p in first.files]
    assert names[0] == "observation.png" and names[1] == "1_approach.png"
    assert names[-1].endswith("_end.png") and len(names) >= 3  # approach, end at least
    assert all(p.is_file() and p.stat().st_size > 1000 for p in first.files)
    summary = json.loads((first.directory / "replay.json").read_text())
    assert summary["matches"] is True and summary["files"] == names


def test_replay_of_an_image_policy_draws_its_plan(tmp_path, bench_objects):
    config = _config(bench_objects)
    run_bin(tmp_path, config, ["igq"])
    replay = replay_attempt(tmp_path, config, "igq", 0, 0, renderer="depth")
    assert replay.matches is True
    assert (replay.directory / "observation.png").is_file()


def test_attempt_numbers_are_checked():
    assert parse_attempt("2:5") == (2, 5)
    for text in ("3", "a:b", "-1:2"):
        with pytest.raises(DexnetError):
            parse_attempt(text)
