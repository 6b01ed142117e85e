import json

import numpy as np
import pytest

from dexnet.bench.records import RecordLog, load_records


def _rec(i, policy="p", fp="f"):
    return {"fingerprint": fp, "trial": i, "policy": policy, "value": i * 10}


def test_records_are_reused_by_key_only(tmp_path):
    path = tmp_path / "trials.jsonl"
    with RecordLog(path, "trial") as log:
        for i in range(3):
            assert log.get("f", i, "p") is None
            log.add(_rec(i))
    log = RecordLog(path, "trial")
    assert log.get("f", 1, "p") == _rec(1)
    assert log.get("other", 1, "p") is None  # changed settings or model
    assert log.get("f", 1, "q") is None
    assert log.get("f", 3, "p") is None
    assert log.reused == 1


def test_an_interrupted_write_is_cut_off_before_appending(tmp_path):
    path = tmp_path / "trials.jsonl"
    with RecordLog(path, "trial") as log:
        log.add(_rec(0))
    with path.open("a") as f:  # a crash in the middle of the second record
        f.write(json.dumps(_rec(1))[:17])
    assert load_records(path) == [_rec(0)]
    log = RecordLog(path, "trial")
    with log:
        assert log.get("f", 1, "p") is None
        log.add(_rec(1))
    # without the cut, the new record would share the partial line and be lost
    assert load_records(path) == [_rec(0), _rec(1)]
    assert path.read_text().count("\n") == 2


def test_add_outside_the_block_is_refused(tmp_path):
    with pytest.raises(RuntimeError, match="outside"):
        RecordLog(tmp_path / "x.jsonl", "trial").add(_rec(0))


def test_policy_settings_enter_the_identity():
    """A changed sampler default (here the suction normals) must not reuse old records."""
    from dexnet.bench.policies import _settings, resolve_policies
    from dexnet.policy.config import SuctionSamplerConfig

    (random_suction, composite), _ = resolve_policies(["random-suction", "composite"])
    before = random_suction.identity
    again, _ = resolve_policies(["random-suction"])
    assert again[0].identity == before  # deterministic
    random_suction.policy.sampler = SuctionSamplerConfig(normal_method="cross")
    assert _settings(random_suction.policy) not in before
    # a composite's members are part of its settings
    old = _settings(composite.policy)
    suction_member = composite.policy.policies[1]
    suction_member.sampler = SuctionSamplerConfig(normal_radius=0.01)
    assert _settings(composite.policy) != old


def test_a_model_identity_does_not_depend_on_where_the_model_lies(tmp_path):
    import shutil

    from dexnet.bench.policies import _model_identity
    from dexnet.shipped_models import default_model_path

    shipped = default_model_path("suction")
    if shipped is None:
        pytest.skip("the shipped models are not installed")
    moved = tmp_path / "elsewhere" / shipped.name
    shutil.copytree(shipped, moved)
    assert _model_identity(moved) == _model_identity(shipped)
    assert _model_identity(str(moved)).startswith(f"{shipped.name}@")
    weights = next(moved.glob("*.safetensors"))
    data = weights.read_bytes()
    weights.write_bytes(data[:-1] + bytes([data[-1] ^ 1]))  # other weights, same place
    assert _model_identity(moved) != _model_identity(shipped)


def test_heap_policies_use_the_shipped_heap_models_and_say_which_is_missing(tmp_path, monkeypatch):
    """dexnet-4.0 runs the heap-trained pair; without it the note names the missing folder."""
    import shutil

    from dexnet.bench.policies import resolve_policies
    from dexnet.shipped_models import DEFAULT_MODELS, models_dir

    shipped = models_dir() / DEFAULT_MODELS["parallel_jaw"]
    monkeypatch.setenv("DEXNET_MODELS", str(tmp_path))
    shutil.copytree(shipped, tmp_path / DEFAULT_MODELS["heap_parallel_jaw"])
    policies, notes = resolve_policies(["dexnet-4.0-pj", "dexnet-4.0", "dexnet-2.1"])
    assert [p.name for p in policies] == ["dexnet-4.0-pj"]
    assert f"pj_heap={DEFAULT_MODELS['heap_parallel_jaw']}@" in policies[0].identity
    assert notes == [
        f"dexnet-4.0: skipped, no shipped model ({tmp_path / DEFAULT_MODELS['heap_suction']})",
        "dexnet-2.1: skipped, no shipped model "
        f"({tmp_path / DEFAULT_MODELS['heap_parallel_jaw_2_1']})",
    ]


def test_an_alias_runs_its_entry_and_is_left_out_of_every_policy(monkeypatch, tmp_path):
    from dexnet.bench.policies import ALIASES, BENCH_POLICIES, resolve_policies

    monkeypatch.setenv("DEXNET_MODELS", str(tmp_path))  # no models: only model-free policies
    assert ALIASES == {"dexnet-2.0": "gqcnn-pj"}
    for alias, entry in ALIASES.items():
        assert BENCH_POLICIES[alias] == BENCH_POLICIES[entry]
    policies, notes = resolve_policies(None)
    assert "random" in [p.name for p in policies]
    assert not any(n.startswith("dexnet-2.0:") for n in notes)
    assert any(n.startswith("gqcnn-pj:") for n in notes)


def test_a_calibrated_composite_reruns_when_its_calibration_changes(tmp_path, monkeypatch):
    """The models' calibration.json enters dexnet-4.0's identity, not the single grippers'."""
    import shutil

    from dexnet.bench.policies import resolve_policies
    from dexnet.policy.calibration import CALIBRATION_FILE, Calibration
    from dexnet.shipped_models import DEFAULT_MODELS, models_dir

    shipped = {"heap_parallel_jaw": models_dir() / DEFAULT_MODELS["parallel_jaw"],
               "heap_suction": models_dir() / DEFAULT_MODELS["suction"]}  # fmt: skip
    monkeypatch.setenv("DEXNET_MODELS", str(tmp_path))
    for role, source in shipped.items():
        target = tmp_path / DEFAULT_MODELS[role]
        shutil.copytree(source, target)
        (target / CALIBRATION_FILE).unlink(missing_ok=True)

    def identities():
        policies, notes = resolve_policies(["dexnet-4.0-pj", "dexnet-4.0"])
        assert not notes
        return {p.name: p.identity for p in policies}, policies

    bare, _ = identities()
    assert "calibration=" not in bare["dexnet-4.0"]
    for role, kind, p in (
        ("heap_parallel_jaw", "parallel_jaw", 0.8),
        ("heap_suction", "suction", 0.3),
    ):
        cal = Calibration({kind: (np.array([0.0]), np.array([p]))})
        (tmp_path / DEFAULT_MODELS[role] / CALIBRATION_FILE).write_text(json.dumps(cal.to_json()))
    first, policies = identities()
    assert "calibration=" in first["dexnet-4.0"] and first["dexnet-4.0-pj"] == bare["dexnet-4.0-pj"]
    assert policies[1].policy.calibrations is not None
    cal = Calibration({"suction": (np.array([0.0]), np.array([0.4]))})
    (tmp_path / DEFAULT_MODELS["heap_suction"] / CALIBRATION_FILE).write_text(
        json.dumps(cal.to_json())
    )
    second, _ = identities()
    assert second["dexnet-4.0"] != first["dexnet-4.0"]
