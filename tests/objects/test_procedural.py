"""The procedural source: 12,000 valid, distinct, reproducible objects."""

import numpy as np
import pytest

import dexnet.objects
from dexnet.errors import UnknownNameError
from dexnet.objects.sources import list_keys, read_raw
from dexnet.objects.sources.builtin import builtin_families, make_builtin
from dexnet.objects.sources.procedural import PER_FAMILY, _generate, make_procedural
from dexnet.objects.splits import heldout_keys, training_keys


def test_names_cover_every_family():
    keys = list_keys("procedural")
    assert len(keys) == len(set(keys)) == PER_FAMILY * len(builtin_families()) >= 10_000
    assert keys[0] == "procedural/blob-00000"
    assert keys[-1] == f"procedural/union-{PER_FAMILY - 1:05d}"


def test_objects_are_valid_distinct_and_rebuilt_bit_for_bit():
    rng = np.random.default_rng(0)
    keys = list_keys("procedural")
    sample = [keys[int(i)] for i in rng.choice(len(keys), 40, replace=False)]
    volumes = []
    for key in sample:
        obj = dexnet.objects.load(key)
        assert obj.mesh.is_watertight and obj.mesh.volume > 0
        volumes.append(obj.mesh.volume)
    assert len(set(np.round(volumes, 14))) == len(sample)
    name = sample[0].split("/", 1)[1]
    first, _ = make_procedural(name)
    _generate.cache_clear()
    again, _ = make_procedural(name)
    assert first.vertices.tobytes() == again.vertices.tobytes()
    assert first.faces.tobytes() == again.faces.tobytes()
    # not a copy of the built-in of the same family and index
    family, index = name.rsplit("-", 1)
    if int(index) + 2 < 10:
        assert make_builtin(f"{family}-{int(index) + 2:02d}").vertices.shape != first.vertices.shape


def test_splits_hold_out_the_same_families_as_the_builtins():
    train = training_keys("procedural")
    held = heldout_keys("procedural")
    assert not set(train) & set(held)
    assert {k.split("/")[1].split("-")[0] for k in held} == {"revolve", "prism"}
    assert len(train) + len(held) == len(list_keys("procedural"))


@pytest.mark.parametrize(
    "key", ["procedural/box-1", "procedural/box-99999", "procedural/nope-00001"]
)
def test_unknown_names_are_clear_errors(key):
    with pytest.raises(UnknownNameError):
        read_raw(key)
