import numpy as np
import pytest
import torch
from pydantic import ValidationError

from dexnet.errors import ConfigError, UnknownNameError
from dexnet.learn import (
    ArchitectureConfig,
    GQCNNNetwork,
    TrainingConfig,
    architecture_names,
    get_architecture,
    load_training_config,
    parameter_count,
)


def conv(k, c_in, c_out):
    return k * k * c_in * c_out + c_out


def fc(n_in, n_out):
    return n_in * n_out + n_out


def v4(side, pose):
    """4.0 layer sizes: conv 9×9×16, 5×5×16 ×3; fc3 128, pc1 16, fc4 128, fc5 2."""
    convs = conv(9, 1, 16) + 3 * conv(5, 16, 16)
    return convs + fc(side * side * 16, 128) + fc(pose, 16) + fc(128 + 16, 128) + fc(128, 2)


def v4_wide(pose):
    """Wide valid 32×32: conv 9×9×16, 5×5×16, 5×5×64, 5×5×64, no last pool: 2×2×64 into fc3."""
    convs = conv(9, 1, 16) + conv(5, 16, 16) + conv(5, 16, 64) + conv(5, 64, 64)
    return convs + fc(2 * 2 * 64, 128) + fc(pose, 16) + fc(128 + 16, 128) + fc(128, 2)


def v2(pose):
    convs = conv(7, 1, 64) + conv(5, 64, 64) + 2 * conv(3, 64, 64)
    return convs + fc(16 * 16 * 64, 1024) + fc(pose, 16) + fc(1024 + 16, 1024) + fc(1024, 2)


# By hand: 'same' padding keeps 32 → 16 (2.0: one pool), 32 → 8 and 96 → 24 (4.0: two pools);
# 'valid' 96: 88, 84 → 42, 38, 34 → 17; 'valid' 32: 24, 20 → 10, 6, 2 → 1.
EXPECTED = {
    "gqcnn-2.0": v2(1),
    "gqcnn-3.0": v2(2),
    "gqcnn-4.0-pj": v4(24, 1),
    "gqcnn-4.0-suction": v4(24, 2),
    "gqcnn-4.0-pj-32": v4(8, 1),
    "gqcnn-4.0-suction-32": v4(8, 2),
    "fc-gqcnn-4.0-pj": v4(17, 1),
    "fc-gqcnn-4.0-suction": v4(17, 2),
    "fc-gqcnn-4.0-pj-32": v4(1, 1),
    "fc-gqcnn-4.0-suction-32": v4(1, 2),
    # image minus gripper depth: the same networks, so the same parameter counts
    "gqcnn-4.0-pj-32-sub": v4(8, 1),
    "gqcnn-4.0-suction-32-sub": v4(8, 2),
    "fc-gqcnn-4.0-pj-32-sub": v4(1, 1),
    "fc-gqcnn-4.0-suction-32-sub": v4(1, 2),
    "fc-gqcnn-4.0-pj-32-wide": v4_wide(1),
    "fc-gqcnn-4.0-suction-32-wide": v4_wide(2),
    "fc-gqcnn-4.0-pj-32-wide-sub": v4_wide(1),
    "fc-gqcnn-4.0-suction-32-wide-sub": v4_wide(2),
}


def test_registry_holds_the_expected_architectures():
    assert sorted(EXPECTED) == architecture_names()


def test_gqcnn_2_has_about_18_million_parameters():
    assert EXPECTED["gqcnn-2.0"] == 18_025_826  # thesis 4.2.3: "approximately 18 million"
    assert parameter_count(get_architecture("gqcnn-2.0")) == 18_025_826


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_parameter_counts_and_output_shapes(name):
    arch = get_architecture(name)
    net = GQCNNNetwork(arch, torch.Generator().manual_seed(0))
    assert parameter_count(arch) == EXPECTED[name]
    assert sum(p.numel() for p in net.parameters()) == EXPECTED[name]
    size = arch.input_size
    logits = net(torch.zeros(3, 1, size, size), torch.zeros(3, arch.pose_size))
    assert logits.shape == (3, 2)
    if "4.0" in name and "32" in name:  # the shippable defaults must fit in 10 MB
        assert EXPECTED[name] * 4 < 10e6


def test_he_initialization_variance():
    net = GQCNNNetwork(get_architecture("gqcnn-4.0-pj-32"), torch.Generator().manual_seed(1))
    weight = net.fc3.weight.detach().numpy()
    assert np.isclose(weight.var(), 2.0 / weight.shape[1], rtol=0.05)
    assert not net.fc3.bias.detach().numpy().any()


def test_local_response_norm_matches_the_tensorflow_formula():
    arch = get_architecture("gqcnn-2.0")
    block = GQCNNNetwork(arch).convs["conv1_2"]
    x = torch.rand(2, 64, 5, 5) * 30
    r, alpha, beta, bias = arch.lrn_radius, arch.lrn_alpha, arch.lrn_beta, arch.lrn_bias
    squares = torch.nn.functional.pad(x**2, (0, 0, 0, 0, r, r))
    window = sum(squares[:, k : k + 64] for k in range(2 * r + 1))
    expected = x / (bias + alpha * window) ** beta  # tf.nn.local_response_normalization
    assert torch.allclose(block.norm(x), expected, rtol=1e-5)


def test_unknown_name_lists_known_architectures():
    with pytest.raises(UnknownNameError, match=r"gqcnn-4\.0-pj-32"):
        get_architecture("gqcnn-9")
    with pytest.raises(UnknownNameError, match="known: fc-gqcnn"):
        TrainingConfig(architecture="gqcnn-9")


def test_invalid_architectures_name_the_values():
    base = get_architecture("gqcnn-4.0-pj-32").model_dump()
    with pytest.raises(ValidationError, match="cannot be pooled by 2"):
        ArchitectureConfig.model_validate({**base, "input_size": 30})
    with pytest.raises(ValidationError, match="odd kernel_size"):
        layers = [dict(layer) for layer in base["conv_layers"]]
        layers[0]["kernel_size"] = 4
        ArchitectureConfig.model_validate({**base, "conv_layers": layers})
    with pytest.raises(ValidationError, match="must not exceed crop_size"):
        ArchitectureConfig.model_validate({**base, "crop_size": 16})


def test_training_config_checks_and_yaml(tmp_path):
    with pytest.raises(ValidationError, match="freeze_conv=True needs init_model"):
        TrainingConfig(freeze_conv=True)
    config = TrainingConfig(architecture="gqcnn-3.0")
    assert config.use_noise() and config.flip_set() == "mirror"
    assert not TrainingConfig().use_noise() and TrainingConfig().flip_set() == "all"
    path = tmp_path / "train.yaml"
    path.write_text("training:\n  epochs: 3\n  architecture: gqcnn-4.0-suction-32\n")
    loaded = load_training_config(path, {"seed": 4})
    assert (loaded.epochs, loaded.seed, loaded.resolved_architecture().gripper) == (3, 4, "suction")
    path.write_text("epoch: 3\n")
    with pytest.raises(ConfigError, match="epoch"):
        load_training_config(path)
    custom = {**get_architecture("gqcnn-4.0-pj-32").model_dump(), "name": "mine", "fc_size": 64}
    assert TrainingConfig(architecture=custom).resolved_architecture().fc_size == 64
