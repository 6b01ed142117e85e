"""GQ-CNNs in PyTorch: architectures, training, evaluation, model directories, ONNX export.

The only dexnet package that imports torch. Importing it sets torch's intra-op threads to
``DEXNET_TORCH_THREADS`` (default 2, the cores of our machines, DESIGN.md section 7).

Main entry points::

    model = dexnet.learn.load_model("models/gqcnn-4.0-pj-32")
    q = model.predict(thumbnails, grasp_depths)                # (N,) float64
    q_map = model.predict_image(depth, depth_bins)             # (A, D, H', W')
    model = dexnet.learn.train("datasets/pj", TrainingConfig(epochs=5), "models/mine")
    evaluation = dexnet.learn.evaluate(model, TrainingDataset("datasets/pj"))
    dexnet.learn.export_onnx(model, "gqcnn.onnx")
"""

from __future__ import annotations

import os

import torch

from dexnet.learn.architectures import (
    ArchitectureConfig,
    ConvLayerConfig,
    architecture_names,
    get_architecture,
    parameter_count,
    register_architecture,
)
from dexnet.learn.config import TrainingConfig, load_training_config
from dexnet.learn.evaluate import Evaluation, evaluate, held_out_indices
from dexnet.learn.export import export_onnx
from dexnet.learn.model import GQCNN, FCGrid, ModelConfig, ModelError
from dexnet.learn.model_dir import load_model, read_model_config, save_model
from dexnet.learn.network import FullyConvolutionalGQCNN, GQCNNNetwork
from dexnet.learn.normalization import Normalization, compute_normalization
from dexnet.learn.report import plot_curves, write_report
from dexnet.learn.train import TrainingEvent, train

torch.set_num_threads(int(os.environ.get("DEXNET_TORCH_THREADS", "2")))

__all__ = [
    "GQCNN",
    "ArchitectureConfig",
    "ConvLayerConfig",
    "Evaluation",
    "FCGrid",
    "FullyConvolutionalGQCNN",
    "GQCNNNetwork",
    "ModelConfig",
    "ModelError",
    "Normalization",
    "TrainingConfig",
    "TrainingEvent",
    "architecture_names",
    "compute_normalization",
    "evaluate",
    "export_onnx",
    "get_architecture",
    "held_out_indices",
    "load_model",
    "load_training_config",
    "parameter_count",
    "plot_curves",
    "read_model_config",
    "register_architecture",
    "save_model",
    "train",
    "write_report",
]
