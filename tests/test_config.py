import math

import pytest

from dexnet.config import DexnetConfig, ObjectConfig, load_config, save_config, update_config
from dexnet.errors import ConfigError


def test_defaults_are_the_thesis_values():
    config = DexnetConfig()
    assert config.objects.center_of_mass == "bbox"  # thesis 4.2.2
    assert config.objects.frame == "pca" and config.objects.pca_weighting == "vertices"  # 3.2.1
    assert config.objects.mass == 1.0  # 4.2.2
    assert config.objects.rescale_to == 0.05  # YuMi width, 4.2.2
    assert config.stable_poses.min_probability == 0.01  # original configs


def test_yaml_round_trip(tmp_path):
    config = update_config(DexnetConfig(), {"objects.rescale": "min_extent", "seed": 7})
    path = tmp_path / "c.yaml"
    save_config(config, path)
    assert load_config(path) == config


def test_partial_yaml_merges_over_defaults(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("objects:\n  mass: 0.25\n")
    config = load_config(path)
    assert config.objects.mass == 0.25 and config.objects.frame == "pca"


def test_unknown_key_is_named(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("objects:\n  mas: 0.25\n")
    with pytest.raises(ConfigError, match=r"objects\.mas"):
        load_config(path)


def test_invalid_value_is_named_with_its_value(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("objects:\n  mass: -1\n")
    with pytest.raises(ConfigError, match=r"objects\.mass.*-1"):
        load_config(path)


def test_cross_field_rule():
    with pytest.raises(ConfigError, match=r"needs objects\.frame='pca'"):
        update_config(DexnetConfig(), {"objects.rescale": "min_extent", "objects.frame": "none"})


def test_bad_yaml_and_missing_file(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("objects: [1, 2\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_config(path)
    with pytest.raises(ConfigError, match="no such config file"):
        load_config(tmp_path / "missing.yaml")


def test_models_are_frozen():
    config = ObjectConfig()
    with pytest.raises(Exception, match="frozen"):
        config.mass = 2.0  # type: ignore[misc]
    assert math.isclose(config.mass, 1.0)


def test_shipped_generation_presets_load_and_share_one_database():
    from pathlib import Path

    from dexnet.data.config import GenerationConfig
    from dexnet.data.stage_database import object_fingerprint

    root = Path(__file__).resolve().parents[1] / "configs"
    pj = load_config(root / "dexnet2.yaml", GenerationConfig)
    suction = load_config(root / "dexnet3.yaml", GenerationConfig)
    assert pj.dataset.gripper == "yumi" and suction.dataset.gripper == "suction"
    assert suction.dataset.camera.radius_range == (0.5, 0.7)  # thesis 7.7.3
    assert object_fingerprint(pj) == object_fingerprint(suction)
