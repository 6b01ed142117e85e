"""GQ-CNN architectures as typed configs, and the registry that names them.

A GQ-CNN has three streams (thesis Fig. 4.3, 4.2.3): an image stream of convolutions on a
grasp-aligned depth thumbnail ending in the fully connected layer ``fc3``; a pose stream
``pc1`` on the gripper depth (plus the approach angle for suction, thesis 7.4.1); and a merge
stream ``fc4`` on both, followed by the two-class output ``fc5``. Every conv layer is
convolution (stride 1) → ReLU → optional local response normalization → optional max pooling
(size = stride), the order of the original gqcnn code.

Registered names (parameter counts in :func:`parameter_count`)::

    gqcnn-2.0              parallel jaw, 32×32 from a 96 px crop, ≈ 18.0 M   [4.2.3, orig]
    gqcnn-3.0              suction, as 2.0 with (depth, approach angle)      [7.4.1]
    gqcnn-4.0-pj           parallel jaw, 96×96, ≈ 1.2 M                      [8.3.3]
    gqcnn-4.0-suction      suction, 96×96                                    [8.3.3]
    gqcnn-4.0-pj-32        4.0 layer sizes on 32×32 (shippable, ≈ 0.17 M)
    gqcnn-4.0-suction-32
    fc-gqcnn-4.0-pj        4.0 with "valid" padding, 96×96 (FC-GQ-CNN conv stack, orig)
    fc-gqcnn-4.0-suction
    fc-gqcnn-4.0-pj-32     4.0 with "valid" padding on 32×32
    fc-gqcnn-4.0-suction-32
    fc-gqcnn-4.0-pj-32-wide   valid 32×32 with 64-channel conv2 layers and no last pooling:
    fc-gqcnn-4.0-suction-32-wide  2×2×64 features into fc3 instead of 1×1×16 (≈ 0.19 M,
                           1.3× the multiply-adds; fully-convolutional stride 2)
    <any 32×32 name>-sub    the same network on thumbnail depth minus gripper depth
                           (image_input 'depth_sub', the original's im_depth_sub)

Padding: "same" keeps the spatial size through convolutions (the original per-thumbnail
networks; 2.0 needs it for its 18 M parameters). "valid" convolutions make the
fully-convolutional evaluation of a whole image (:mod:`dexnet.learn.network`) exactly equal
to the per-thumbnail network on every window; with "same" padding a window's border units
see the neighbouring pixels instead of zeros, so the image map is an approximation there.

Deviation from DESIGN.md section 5: its GQ-CNN 2.0 row pools after conv2_2, which gives
5.5 M parameters; the original configuration (cfg/tools/dexnet_2.yaml) pools only after
conv1_2 (16×16×64 features into fc3), which gives the thesis's ≈ 18 M. We follow the
original.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from dexnet.config import DexnetModel
from dexnet.errors import UnknownNameError

__all__ = [
    "ArchitectureConfig",
    "ConvLayerConfig",
    "architecture_names",
    "get_architecture",
    "parameter_count",
    "register_architecture",
]

Gripper = Literal["parallel_jaw", "suction"]
POSE_INPUTS: dict[str, tuple[str, ...]] = {
    "parallel_jaw": ("grasp_depths",),
    "suction": ("grasp_depths", "approach_angles"),
}


class ConvLayerConfig(DexnetModel):
    """One convolution → ReLU → (LRN) → (max pool) block."""

    name: str = Field(description="Layer name, e.g. 'conv1_1' (weights are stored under it).")
    kernel_size: int = Field(ge=1, description="Square filter side, pixels (odd for 'same').")
    channels: int = Field(ge=1, description="Number of filters.")
    pool: int = Field(1, ge=1, description="Max-pool size and stride; 1 = no pooling.")
    local_response_norm: bool = Field(
        False, description="Local response normalization after the ReLU (2.0/3.0; 4.0 drops it)."
    )


class ArchitectureConfig(DexnetModel):
    """A GQ-CNN: image stream, pose stream, merge stream [4.2.3, 7.4.1, 8.3.3].

    Cross-field checks: the spatial size stays positive and every pooling divides it (so the
    fully-convolutional stride is exact), and 'same' padding uses odd kernels.
    """

    name: str = Field(description="Registry name, stored with every model.")
    gripper: Gripper = Field(description="Which grasps the network scores.")
    input_size: int = Field(ge=1, description="Thumbnail side fed to the network, pixels.")
    crop_size: int = Field(
        96, ge=1, description="Source-image crop resized to input_size, pixels [4.2, 8.3.2]."
    )
    padding: Literal["same", "valid"] = Field("same", description="Convolution padding.")
    image_input: Literal["depth", "depth_sub"] = Field(
        "depth",
        description="What the image stream sees: the thumbnail's depths, or the depths minus "
        "the gripper depth ('depth_sub', the im_depth_sub mode of the original gqcnn code): "
        "whether the jaws clear a surface becomes a per-pixel sign the first convolution can "
        "read, instead of a comparison the merge layer has to learn.",
    )
    conv_layers: tuple[ConvLayerConfig, ...] = Field(min_length=1)
    fc_size: int = Field(ge=1, description="Outputs of fc3, the image stream's last layer.")
    pose_fc_size: int = Field(ge=1, description="Outputs of pc1, the pose stream.")
    merge_fc_size: int = Field(ge=1, description="Outputs of fc4, the merge layer.")
    lrn_radius: int = Field(3, ge=0, description="LRN depth radius (window 2r+1) [orig 2.0].")
    lrn_alpha: float = Field(2.0e-5, gt=0, description="LRN α, per squared input [orig].")
    lrn_beta: float = Field(0.75, gt=0, description="LRN β [orig].")
    lrn_bias: float = Field(1.0, gt=0, description="LRN bias k [orig].")
    online_noise: bool = Field(
        False,
        description="The thesis trained this architecture with online depth noise "
        "(2.0/3.0: yes [4.2.3]; 4.0: no [8.3.3]); the training default.",
    )
    description: str = ""

    @property
    def pose_inputs(self) -> tuple[str, ...]:
        """Dataset fields that form the pose input, in order."""
        return POSE_INPUTS[self.gripper]

    @property
    def pose_size(self) -> int:
        """Length of the pose input vector."""
        return len(self.pose_inputs)

    @property
    def stride(self) -> int:
        """Product of the pooling strides: thumbnail pixels between fully-conv windows."""
        stride = 1
        for layer in self.conv_layers:
            stride *= layer.pool
        return stride

    def spatial_sizes(self) -> list[int]:
        """Feature-map side after each conv layer (after its pooling), for ``input_size``."""
        return self.feature_sizes(self.input_size)

    def feature_sizes(self, size: int) -> list[int]:
        """Feature-map sides after each conv layer for an input of side ``size``."""
        sizes = []
        for layer in self.conv_layers:
            if self.padding == "valid":
                size -= layer.kernel_size - 1
            size //= layer.pool
            sizes.append(size)
        return sizes

    @property
    def feature_shape(self) -> tuple[int, int, int]:
        """(channels, height, width) of the image stream's last feature map."""
        side = self.spatial_sizes()[-1]
        return self.conv_layers[-1].channels, side, side

    @model_validator(mode="after")
    def _check(self) -> ArchitectureConfig:
        if self.input_size > self.crop_size:
            raise ValueError(
                f"input_size ({self.input_size}) must not exceed crop_size ({self.crop_size})"
            )
        names = [layer.name for layer in self.conv_layers]
        if len(set(names)) != len(names):
            raise ValueError(f"conv layer names must be unique, got {names}")
        size = self.input_size
        for layer in self.conv_layers:
            if self.padding == "same" and layer.kernel_size % 2 == 0:
                raise ValueError(
                    f"{layer.name}: 'same' padding needs an odd kernel_size, "
                    f"got {layer.kernel_size}"
                )
            if self.padding == "valid":
                size -= layer.kernel_size - 1
            if size < layer.pool or size % layer.pool:
                raise ValueError(
                    f"{layer.name}: a {size}×{size} feature map cannot be pooled by "
                    f"{layer.pool} (input_size {self.input_size}, padding {self.padding!r})"
                )
            size //= layer.pool
        return self


def parameter_count(architecture: ArchitectureConfig) -> int:
    """Number of trainable parameters (weights + biases), by formula."""
    count, channels = 0, 1
    for layer in architecture.conv_layers:
        count += layer.kernel_size**2 * channels * layer.channels + layer.channels
        channels = layer.channels
    c, h, w = architecture.feature_shape
    count += c * h * w * architecture.fc_size + architecture.fc_size
    count += architecture.pose_size * architecture.pose_fc_size + architecture.pose_fc_size
    merge_in = architecture.fc_size + architecture.pose_fc_size
    count += merge_in * architecture.merge_fc_size + architecture.merge_fc_size
    return count + architecture.merge_fc_size * 2 + 2


def _conv(name, kernel, channels, pool=1, lrn=False) -> ConvLayerConfig:
    return ConvLayerConfig(
        name=name, kernel_size=kernel, channels=channels, pool=pool, local_response_norm=lrn
    )


# 2.0: conv1_1 7×7×64, conv1_2 5×5×64 + LRN + pool 2, conv2_1 3×3×64, conv2_2 3×3×64 + LRN
# (orig cfg/tools/dexnet_2.yaml; see the module docstring for the DESIGN.md deviation).
_V2_CONV = (
    _conv("conv1_1", 7, 64),
    _conv("conv1_2", 5, 64, pool=2, lrn=True),
    _conv("conv2_1", 3, 64),
    _conv("conv2_2", 3, 64, lrn=True),
)
# 4.0: conv1_1 9×9×16, conv1_2 5×5×16 pool 2, conv2_1 5×5×16, conv2_2 5×5×16 pool 2 [8.3.3].
_V4_CONV = (
    _conv("conv1_1", 9, 16),
    _conv("conv1_2", 5, 16, pool=2),
    _conv("conv2_1", 5, 16),
    _conv("conv2_2", 5, 16, pool=2),
)

# Wide 32×32 variant: the conv2 layers run on a 10×10 map, so 64 channels there cost little
# (0.9 M + 0.4 M multiply-adds of 4.7 M); without the last pooling fc3 sees 2×2×64 features.
_V4_WIDE_CONV = (
    _conv("conv1_1", 9, 16),
    _conv("conv1_2", 5, 16, pool=2),
    _conv("conv2_1", 5, 64),
    _conv("conv2_2", 5, 64),
)

_REGISTRY: dict[str, ArchitectureConfig] = {}


def register_architecture(architecture: ArchitectureConfig) -> None:
    """Add an architecture under ``architecture.name`` (replacing one of that name)."""
    _REGISTRY[architecture.name] = architecture


def architecture_names() -> list[str]:
    """Registered architecture names, sorted."""
    return sorted(_REGISTRY)


def get_architecture(name: str) -> ArchitectureConfig:
    """The registered architecture ``name``.

    Raises
    ------
    UnknownNameError
        Naming the known architectures.
    """
    try:
        return _REGISTRY[name]
    except KeyError:
        raise UnknownNameError(
            f"unknown GQ-CNN architecture {name!r}; known: {', '.join(architecture_names())}"
        ) from None


def _register_defaults() -> None:
    v2 = dict(
        conv_layers=_V2_CONV,
        fc_size=1024,
        pose_fc_size=16,
        merge_fc_size=1024,
        input_size=32,
        crop_size=96,
        online_noise=True,
    )
    register_architecture(
        ArchitectureConfig(
            name="gqcnn-2.0",
            gripper="parallel_jaw",
            **v2,
            description="Dex-Net 2.0 GQ-CNN [4.2.3]: 32×32 thumbnail + gripper depth.",
        )
    )
    register_architecture(
        ArchitectureConfig(
            name="gqcnn-3.0",
            gripper="suction",
            **v2,
            description="Dex-Net 3.0 GQ-CNN [7.4.1]: 2.0 with (depth, approach angle) pose input.",
        )
    )
    v4 = dict(
        conv_layers=_V4_CONV,
        fc_size=128,
        pose_fc_size=16,
        merge_fc_size=128,
        crop_size=96,
        lrn_radius=2,
    )
    wide = (
        "4.0 with valid padding on 32×32, 64-channel conv2 layers and no last pooling "
        "(2×2×64 features into fc3)."
    )
    variants = {
        "gqcnn-4.0-{}": (96, "same", "Dex-Net 4.0 GQ-CNN [8.3.3], 96×96 thumbnails.", _V4_CONV),
        "gqcnn-4.0-{}-32": (32, "same", "4.0 layer sizes on 32×32 thumbnails (compact).", _V4_CONV),
        "fc-gqcnn-4.0-{}": (
            96,
            "valid",
            "4.0 with valid padding (exact fully-conv), 96×96.",
            _V4_CONV,
        ),
        "fc-gqcnn-4.0-{}-32": (
            32,
            "valid",
            "4.0 with valid padding (exact fully-conv), 32×32.",
            _V4_CONV,
        ),
        "fc-gqcnn-4.0-{}-32-wide": (32, "valid", wide, _V4_WIDE_CONV),
    }
    for pattern, (size, padding, text, conv_layers) in variants.items():
        for short, gripper in (("pj", "parallel_jaw"), ("suction", "suction")):
            inputs = [("depth", "", "")]
            if size == 32:
                inputs.append(("depth_sub", "-sub", " Image minus gripper depth."))
            for image_input, suffix, extra in inputs:
                register_architecture(
                    ArchitectureConfig(
                        name=pattern.format(short) + suffix,
                        gripper=gripper,
                        input_size=size,
                        padding=padding,
                        image_input=image_input,
                        description=text + extra,
                        **{**v4, "conv_layers": conv_layers},
                    )
                )


_register_defaults()
