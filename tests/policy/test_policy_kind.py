"""The ``kind`` option: which gripper a one-gripper policy plans for, and its checks."""

import pytest

import dexnet.policy as P
from dexnet.errors import ConfigError
from dexnet.shipped_models import default_model_path


def test_policy_grippers_cover_every_policy():
    assert set(P.policy_names()) == {name for name in P.policy_names() if P.policy_grippers(name)}
    assert P.policy_grippers("planarity-centroid") == ("suction",)
    assert P.policy_grippers("fc") == ("parallel_jaw",)


@pytest.mark.skipif(default_model_path("suction") is None, reason="no shipped suction model")
@pytest.mark.parametrize("name", ["cem", "ranking"])
def test_kind_suction_uses_the_shipped_suction_model(name):
    assert P.load(name, kind="suction").quality.gripper == "suction"
    assert P.load(name).quality.gripper == "parallel_jaw"


def test_kind_suction_for_random_samples_suction_points():
    assert P.load("random", kind="suction").kind == "suction"


@pytest.mark.parametrize(
    ("name", "options", "match"),
    [
        ("igq", {"kind": "suction"}, "plans for parallel_jaw"),
        ("fully-convolutional", {"kind": "suction"}, "plans for parallel_jaw"),
        ("planarity-centroid", {"kind": "parallel_jaw"}, "plans for suction"),
        ("composite", {"kind": "suction"}, "chooses the gripper itself"),
        ("cem", {"kind": "suction", "quality": "jaw-clearance"}, "scores parallel_jaw grasps"),
    ],
)
def test_kind_mismatches_are_errors(name, options, match):
    with pytest.raises(ConfigError, match=match):
        P.load(name, **options)
