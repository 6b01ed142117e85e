"""ONNX export of a GQ-CNN, normalization included, for runtimes without torch.

The exported graph takes raw inputs and returns probabilities, like :meth:`GQCNN.predict`:

- ``depth_images``: (N, S, S, 1) float32, meters (S = input_size);
- ``poses``: (N, P) float32 — gripper depth in meters, and for suction models the approach
  angle in radians as a second column;
- output ``probability``: (N,) float32, probability of success.

The batch axis is dynamic. Export uses torch's TorchScript-based exporter (``dynamo=False``),
which needs only the ``onnx`` package; check parity with onnxruntime as the tests do.

:func:`export_model_dir` writes ``model.onnx`` into a model directory and records in its
metadata the SHA-256 of the weights and normalization it came from, so the torch-free
evaluator of the planning policies (:mod:`dexnet.onnx_gqcnn`) can tell a stale file::

    python -m dexnet.learn.export models/fc-gqcnn-4.0-pj-32-wide-sub [more model dirs]
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import torch
from torch import nn

from dexnet.errors import DexnetError
from dexnet.learn.model import GQCNN

__all__ = ["export_model_dir", "export_onnx"]

#: ONNX operator set; 17 is supported by onnxruntime ≥ 1.11 and every current runtime.
OPSET = 17


class _Exported(nn.Module):
    """Normalization → network → softmax[:, 1], on channels-last float32 inputs."""

    def __init__(self, model: GQCNN):
        super().__init__()
        norm = model.config.normalization
        self.network = model.network
        self.register_buffer("image_mean", torch.tensor(norm.image_mean, dtype=torch.float32))
        self.register_buffer("image_std", torch.tensor(norm.image_std, dtype=torch.float32))
        self.register_buffer("pose_mean", torch.tensor(norm.pose_mean, dtype=torch.float32))
        self.register_buffer("pose_std", torch.tensor(norm.pose_std, dtype=torch.float32))
        self.subtract_grasp_depth = norm.subtract_grasp_depth

    def forward(self, depth_images: torch.Tensor, poses: torch.Tensor) -> torch.Tensor:
        if self.subtract_grasp_depth:  # image input 'depth_sub': relative to the gripper depth
            depth_images = depth_images - poses[:, 0, None, None, None]
        images = ((depth_images - self.image_mean) / self.image_std).permute(0, 3, 1, 2)
        logits = self.network(images, (poses - self.pose_mean) / self.pose_std)
        return torch.softmax(logits, dim=1)[:, 1]


def export_onnx(model: GQCNN, path: str | Path, metadata: dict[str, str] | None = None) -> Path:
    """Write ``model`` as an ONNX file (see the module docstring for inputs and output).

    Parameters
    ----------
    model : GQCNN
    path : path
        Output ``.onnx`` file.
    metadata : dict of str to str, optional
        Stored as the model's ``metadata_props``.

    Returns
    -------
    Path of the file.

    Raises
    ------
    DexnetError
        If the ``onnx`` package is missing (install hint in the message).
    """
    try:
        import onnx  # the exporter needs it too
    except ImportError as exc:
        raise DexnetError("ONNX export needs the onnx package: pip install onnx") from exc

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    size = model.config.input_size
    wrapper = _Exported(model).eval()
    example = (torch.zeros(2, size, size, 1), torch.zeros(2, model.config.architecture.pose_size))
    with torch.no_grad(), warnings.catch_warnings():
        # the TorchScript exporter is deprecated in favour of torch.export, which needs the
        # onnxscript package; it still exports these plain conv/linear graphs exactly
        warnings.simplefilter("ignore", DeprecationWarning)
        torch.onnx.export(
            wrapper,
            example,
            str(tmp),
            dynamo=False,
            opset_version=OPSET,
            input_names=["depth_images", "poses"],
            output_names=["probability"],
            dynamic_axes={
                "depth_images": {0: "batch"},
                "poses": {0: "batch"},
                "probability": {0: "batch"},
            },
        )
    if metadata:
        graph = onnx.load(str(tmp))
        onnx.helper.set_model_props(graph, {str(k): str(v) for k, v in metadata.items()})
        onnx.save(graph, str(tmp))
    tmp.replace(path)  # a reader never sees half a file
    return path


def export_model_dir(model_dir: str | Path, model: GQCNN | None = None) -> Path:
    """Write ``model_dir/model.onnx`` with the digests of the weights it was exported from.

    Parameters
    ----------
    model_dir : path
        A model directory (``save_model``, ``dexnet train``).
    model : GQCNN, optional
        The model saved there (default: loaded from ``model_dir``).

    Returns
    -------
    Path of ``model.onnx``.

    Raises
    ------
    DexnetError
        If the ``onnx`` package is missing; ModelError for a broken model directory.
    """
    from dexnet.learn.model_dir import load_model
    from dexnet.onnx_gqcnn import ONNX_FILE, source_digests

    root = Path(model_dir)
    model = model if model is not None else load_model(root)
    return export_onnx(model, root / ONNX_FILE, source_digests(root))


def main(argv: list[str] | None = None) -> None:
    """``python -m dexnet.learn.export MODEL_DIR...``: (re)write each directory's model.onnx."""
    folders = sys.argv[1:] if argv is None else argv
    if not folders:
        raise SystemExit("usage: python -m dexnet.learn.export MODEL_DIR [MODEL_DIR ...]")
    for folder in folders:
        print(f"wrote {export_model_dir(folder)}")


if __name__ == "__main__":
    main()
