from dexnet.objects.splits import heldout_keys, training_keys


def test_splits_are_disjoint_and_cover_each_source():
    for source in ("builtin", "pybullet"):
        train, held = set(training_keys(source)), set(heldout_keys(source))
        assert train and held and not train & held
    assert all(k.startswith("builtin/revolve-") for k in heldout_keys("builtin"))
    held_py = heldout_keys("pybullet")
    assert "pybullet/random_urdfs/800" in held_py and "pybullet/duck" in held_py
    assert "pybullet/random_urdfs/799" in training_keys("pybullet")


def test_household_set_is_the_named_pybullet_models_and_all_held_out():
    from dexnet.objects.splits import heldout_keys, household_keys

    household = household_keys()
    assert heldout_keys("household") == household
    assert "pybullet/bunny" in household and "pybullet/mug" in household
    assert not any("random_urdfs" in k for k in household)
    assert set(household) <= set(heldout_keys("pybullet"))
