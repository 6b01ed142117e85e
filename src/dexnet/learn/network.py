"""The GQ-CNN as a torch module, and its fully-convolutional form with the same weights.

Tensors follow torch's layout: images ``(N, 1, H, W)`` float32, *normalized* (see
:mod:`dexnet.learn.normalization`), stored channels-last in memory (about 1.4–3× faster
convolutions on CPU, DESIGN.md section 7); poses ``(N, P)`` float32, normalized.

Fully-convolutional form (the FC-GQ-CNN idea): fc3 becomes a convolution whose kernel is the
last feature map's size, fc4 and fc5 become 1×1 convolutions, and the pose stream, which does
not depend on the image, is added to fc4's image part by broadcasting. On an input larger
than ``input_size`` the output at cell ``(i, j)`` scores the window whose top-left thumbnail
pixel is ``(row, col) = (i, j) · stride``, ``stride`` = product of the pooling strides.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from dexnet.learn.architectures import ArchitectureConfig

__all__ = ["FullyConvolutionalGQCNN", "GQCNNNetwork"]


class _ConvBlock(nn.Module):
    """Convolution → ReLU → (local response normalization) → (max pooling)."""

    def __init__(self, in_channels: int, layer, architecture: ArchitectureConfig):
        super().__init__()
        padding = layer.kernel_size // 2 if architecture.padding == "same" else 0
        self.conv = nn.Conv2d(in_channels, layer.channels, layer.kernel_size, padding=padding)
        self.pool = layer.pool
        self.norm = None
        if layer.local_response_norm:
            # tf.nn.local_response_normalization divides by (k + α Σ x²)^β over 2r+1
            # channels; torch's LocalResponseNorm uses α / size, so pass α · size.
            size = 2 * architecture.lrn_radius + 1
            self.norm = nn.LocalResponseNorm(
                size, architecture.lrn_alpha * size, architecture.lrn_beta, architecture.lrn_bias
            )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = F.relu(self.conv(x), inplace=True)  # the conv output is not needed again
        if self.norm is not None:
            x = self.norm(x)
        return F.max_pool2d(x, self.pool) if self.pool > 1 else x


class GQCNNNetwork(nn.Module):
    """Per-thumbnail GQ-CNN: (images, poses) → logits ``(N, 2)`` (index 1 = success).

    Parameters
    ----------
    architecture : ArchitectureConfig
    generator : torch.Generator, optional
        Weights ~ N(0, 2 / fan_in) (He initialization, thesis 4.2.3), biases 0.
    """

    def __init__(self, architecture: ArchitectureConfig, generator: torch.Generator | None = None):
        super().__init__()
        self.architecture = architecture
        channels = 1
        self.convs = nn.ModuleDict()
        for layer in architecture.conv_layers:
            self.convs[layer.name] = _ConvBlock(channels, layer, architecture)
            channels = layer.channels
        c, h, w = architecture.feature_shape
        self.fc3 = nn.Linear(c * h * w, architecture.fc_size)
        self.pc1 = nn.Linear(architecture.pose_size, architecture.pose_fc_size)
        self.fc4 = nn.Linear(
            architecture.fc_size + architecture.pose_fc_size, architecture.merge_fc_size
        )
        self.fc5 = nn.Linear(architecture.merge_fc_size, 2)
        self.reset_parameters(generator)
        self.to(memory_format=torch.channels_last)

    def reset_parameters(self, generator: torch.Generator | None = None) -> None:
        """He-normal weights (variance 2 / fan_in), zero biases."""
        with torch.no_grad():
            for module in self.modules():
                if isinstance(module, nn.Conv2d | nn.Linear):
                    nn.init.kaiming_normal_(
                        module.weight, mode="fan_in", nonlinearity="relu", generator=generator
                    )
                    nn.init.zeros_(module.bias)

    def conv_parameters(self) -> list[nn.Parameter]:
        """Parameters of the image-stream convolutions (frozen when fine-tuning fc only)."""
        return list(self.convs.parameters())

    def features(self, images: torch.Tensor) -> torch.Tensor:
        """Last conv feature map ``(N, C, h, w)`` of normalized images ``(N, 1, H, W)``."""
        x = images
        for block in self.convs.values():
            x = block(x)
        return x

    def forward(self, images: torch.Tensor, poses: torch.Tensor) -> torch.Tensor:
        """Logits ``(N, 2)`` for normalized images ``(N, 1, S, S)`` and poses ``(N, P)``.

        Parameters
        ----------
        images : (N, 1, S, S) float32 tensor
            Normalized thumbnails (:meth:`Normalization.images`), S = ``input_size``;
            channels-last memory is fastest.
        poses : (N, P) float32 tensor
            Normalized pose inputs (:meth:`Normalization.poses`), P = ``pose_size``.

        Returns
        -------
        (N, 2) float32 tensor
            Logits; ``softmax(...)[:, 1]`` is the predicted probability of success.
        """
        x = F.relu(self.fc3(self.features(images).flatten(1)))
        p = F.relu(self.pc1(poses))
        x = F.relu(self.fc4(torch.cat([x, p], dim=1)))
        return self.fc5(x)


class FullyConvolutionalGQCNN(nn.Module):
    """The network's weights applied to whole images (shares, never copies, parameters).

    Parameters
    ----------
    network : GQCNNNetwork
    """

    def __init__(self, network: GQCNNNetwork):
        super().__init__()
        self.network = network

    def output_size(self, size: int) -> int:
        """Output cells along a side of ``size`` input pixels (0 if smaller than a window)."""
        arch = self.network.architecture
        if size < arch.input_size:
            return 0
        return (size - arch.input_size) // arch.stride + 1

    def image_part(self, images: torch.Tensor) -> torch.Tensor:
        """Image contribution to fc4's pre-activation, ``(B, merge_fc_size, H', W')``.

        Parameters
        ----------
        images : (B, 1, H, W) float32, normalized
            ``H, W ≥ input_size``; ``(H - input_size)`` need not be a multiple of the stride
            (trailing pixels that do not fill a window are ignored).
        """
        net = self.network
        c, h, w = net.architecture.feature_shape
        features = net.features(images)
        fc3 = F.relu(F.conv2d(features, net.fc3.weight.view(-1, c, h, w), net.fc3.bias))
        fc4_image = net.fc4.weight[:, : net.architecture.fc_size]
        return F.conv2d(fc3, fc4_image[:, :, None, None], net.fc4.bias)

    def pose_part(self, poses: torch.Tensor) -> torch.Tensor:
        """Pose contribution to fc4's pre-activation, ``(D, merge_fc_size)``, poses ``(D, P)``."""
        net = self.network
        return F.relu(net.pc1(poses)) @ net.fc4.weight[:, net.architecture.fc_size :].T

    def forward(self, images: torch.Tensor, poses: torch.Tensor) -> torch.Tensor:
        """Logits ``(B, D, 2, H', W')`` of every window of every image for every pose.

        Parameters
        ----------
        images : (B, 1, H, W) float32, normalized
        poses : (D, P) float32, normalized
        """
        image = self.image_part(images)
        pose = self.pose_part(poses)
        merged = F.relu(image[:, None] + pose[None, :, :, None, None])  # (B, D, M, H', W')
        fc5 = self.network.fc5
        return torch.einsum("bdmhw,km->bdkhw", merged, fc5.weight) + fc5.bias[:, None, None]
