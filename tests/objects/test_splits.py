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


def test_mixed_heldout_draws_every_group_alike_and_is_seeded():
    import numpy as np

    from dexnet.objects.splits import heldout_groups, heldout_keys, sample_heldout, training_keys

    groups = heldout_groups()
    assert set(groups) == {"builtin", "random_urdfs", "household"}
    assert heldout_keys("mixed") == [k for keys in groups.values() for k in keys]
    training = set(training_keys("builtin")) | set(training_keys("pybullet"))
    assert not training & set(heldout_keys("mixed"))
    keys = sample_heldout("mixed", 300, np.random.default_rng(3))
    assert keys == sample_heldout("mixed", 300, np.random.default_rng(3))
    counts = {name: sum(k in members for k in keys) for name, members in groups.items()}
    # uniform over 3 groups: 100 each, σ ≈ 8; by key the urdfs would take 90 %
    assert all(70 <= n <= 130 for n in counts.values()), counts
    few = sample_heldout("mixed", 20, np.random.default_rng(0))
    small = [k for k in few if k in groups["builtin"]]
    assert len(small) == len(set(small)) or len(small) > len(groups["builtin"])
    # other sources: the same draw as before (rng.choice over the source's held-out keys)
    rng = np.random.default_rng(1)
    expected = [heldout_keys("builtin")[int(i)] for i in rng.choice(10, 4, replace=False)]
    assert sample_heldout("builtin", 4, np.random.default_rng(1)) == expected


def test_basic_class_is_the_held_out_prisms_and_leaves_the_other_splits_unchanged():
    import trimesh

    from dexnet.objects.sources.registry import list_keys, read_raw

    basic = heldout_keys("basic")
    assert len(basic) == 25 and all(k.startswith("builtin/prism-") for k in basic)
    assert not set(basic) & set(training_keys("builtin"))
    # the builtin test family and the mixed heaps draw what they drew before prism existed
    assert heldout_keys("builtin") == [f"builtin/revolve-{i:02d}" for i in range(10)]
    assert not set(basic) & set(heldout_keys("mixed"))
    assert set(training_keys("builtin")) | set(heldout_keys("builtin")) | set(basic) == set(
        list_keys("builtin")
    )
    # prismatic solids: every one is convex (boxes, cylinders, regular n-gon prisms)
    for key in basic:
        mesh = read_raw(key).mesh
        hull = trimesh.convex.convex_hull(mesh)
        assert abs(hull.volume - mesh.volume) <= 1e-6 * mesh.volume, key


def test_sample_loadable_skips_broken_meshes_and_is_seeded():
    import numpy as np

    from dexnet.objects.splits import sample_loadable

    keys = [f"pybullet/random_urdfs/{i:03d}" for i in range(160, 176)]  # 168 has NaN vertices
    picked = sample_loadable(keys, len(keys), np.random.default_rng(0))
    assert "pybullet/random_urdfs/168" not in picked and len(picked) == len(keys) - 1
    again = sample_loadable(keys, 5, np.random.default_rng(0))
    assert again == picked[:5]  # the same draw order, cut at the count


def test_the_adversarial_set_is_held_out_and_a_heap_of_ten_takes_each_once():
    import numpy as np

    from dexnet.objects.splits import ADVERSARIAL_KEYS, sample_heldout

    keys = heldout_keys("adversarial")
    assert keys == list(ADVERSARIAL_KEYS) and len(set(keys)) == 10
    training = {k for source in ("builtin", "pybullet") for k in training_keys(source)}
    assert not set(keys) & training
    assert set(keys) <= set(heldout_keys("mixed"))
    heap = sample_heldout("adversarial", 10, np.random.default_rng(0))
    assert sorted(heap) == sorted(keys)
