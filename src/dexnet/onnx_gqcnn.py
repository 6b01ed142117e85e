"""Per-thumbnail GQ-CNN inference with onnxruntime, without torch.

A model directory may hold ``model.onnx`` next to ``weights.safetensors``: the network of
:func:`dexnet.learn.export_onnx` with its normalization, written by ``dexnet train`` and by
``python -m dexnet.learn.export MODEL_DIR``. The file records the SHA-256 of the weights and
of ``normalization.json`` it was exported from (ONNX metadata :data:`WEIGHTS_KEY`,
:data:`NORMALIZATION_KEY`); :func:`load_onnx_model` returns None, and says why in one log
line when the file exists, if onnxruntime is missing or the digests no longer match, so the
caller falls back to the torch model (``dexnet.learn.load_model``).

Importing torch costs about 3 s of a command's start-up and onnxruntime about 0.35 s, so the
ranking and CEM policies score with this evaluator by default. Its ``predict`` follows the
contract of ``dexnet.learn.GQCNN.predict`` (same checks, same errors, probabilities that
agree to 1e-5; tests/policy/test_onnx_gqcnn.py). The fully-convolutional policy needs
``predict_image`` and keeps the torch model.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dexnet.errors import ModelError
from dexnet.gqcnn_inputs import checked_thumbnails, pose_inputs

__all__ = [
    "NORMALIZATION_KEY",
    "ONNX_FILE",
    "WEIGHTS_KEY",
    "OnnxGQCNN",
    "OnnxModelConfig",
    "load_onnx_model",
    "source_digests",
]

logger = logging.getLogger(__name__)

#: File name of the exported network inside a model directory.
ONNX_FILE = "model.onnx"
#: ONNX metadata key: SHA-256 (hex) of the weights.safetensors the file was exported from.
WEIGHTS_KEY = "dexnet.weights_sha256"
#: ONNX metadata key: SHA-256 (hex) of the normalization.json baked into the graph.
NORMALIZATION_KEY = "dexnet.normalization_sha256"
#: The files whose digests are recorded, by metadata key.
_SOURCES = {WEIGHTS_KEY: "weights.safetensors", NORMALIZATION_KEY: "normalization.json"}
#: Thumbnails per onnxruntime call (1 M pixels at 32×32, as GQCNN.predict batches).
PREDICT_BATCH_PIXELS = 1 << 20
#: Model directory format this reader understands (dexnet.learn.model_dir.MODEL_FORMAT).
_MODEL_FORMAT = "dexnet-gqcnn-1"
_POSE_SIZE = {"parallel_jaw": 1, "suction": 2}


def source_digests(model_dir: str | Path) -> dict[str, str]:
    """``{metadata key: SHA-256 hex}`` of the weights and normalization of a model directory.

    Raises
    ------
    ModelError
        If one of the files is missing.
    """
    root = Path(model_dir)
    digests = {}
    for key, name in _SOURCES.items():
        try:
            digests[key] = hashlib.sha256((root / name).read_bytes()).hexdigest()
        except OSError as error:
            raise ModelError(f"{root}: cannot read {name} ({error})") from None
    return digests


@dataclass(frozen=True)
class OnnxModelConfig:
    """The fields of a model's config that planning reads (``ModelConfig`` without torch).

    Attributes
    ----------
    name : str
        Architecture name, e.g. 'fc-gqcnn-4.0-pj-32-wide-sub'.
    gripper : str
        'parallel_jaw' or 'suction'.
    input_size : int
        Thumbnail side the network takes, pixels.
    crop_size : int
        Source-image crop resized to ``input_size``, pixels.
    """

    name: str
    gripper: str
    input_size: int
    crop_size: int

    @property
    def pose_size(self) -> int:
        """Length of the pose input: 1 (gripper depth), 2 for suction (+ approach angle)."""
        return _POSE_SIZE[self.gripper]


def _session_options(ort):
    """Two intra-op threads (our machines' cores, DESIGN.md section 7), no spin-waiting."""
    options = ort.SessionOptions()
    options.intra_op_num_threads = int(os.environ.get("DEXNET_ONNX_THREADS", "2"))
    options.inter_op_num_threads = 1
    options.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    # spinning keeps both cores busy between the small per-round batches of CEM, which only
    # slows the numpy work that runs in between
    options.add_session_config_entry("session.intra_op.allow_spinning", "0")
    options.add_session_config_entry("session.inter_op.allow_spinning", "0")
    return options


class OnnxGQCNN:
    """A GQ-CNN scored by onnxruntime (see the module docstring).

    Parameters
    ----------
    config : OnnxModelConfig
    session : onnxruntime.InferenceSession
        On the exported graph: inputs ``depth_images`` (N, S, S, 1) float32 m and ``poses``
        (N, P) float32, output ``probability`` (N,) float32.
    path : Path, optional
        The model directory.
    """

    def __init__(self, config: OnnxModelConfig, session, path: Path | None = None):
        self.config = config
        self.session = session
        self.path = path

    def __repr__(self) -> str:
        return f"OnnxGQCNN({self.config.name}, {self.config.gripper}, {self.config.input_size} px)"

    def _poses(self, n: int, grasp_depths: ArrayLike, approach_angles) -> NDArray[np.float32]:
        c = self.config
        return pose_inputs(n, grasp_depths, approach_angles, c.gripper, c.name)

    def _checked_images(self, depth_images: ArrayLike) -> NDArray[np.float32]:
        images = checked_thumbnails(depth_images, self.config.input_size, self.config.name)
        return np.ascontiguousarray(images[..., None])

    def predict(
        self,
        depth_images: ArrayLike,
        grasp_depths: ArrayLike,
        approach_angles: ArrayLike | None = None,
        batch_size: int | None = None,
    ) -> NDArray[np.float64]:
        """Probability of success of each grasp (``dexnet.learn.GQCNN.predict``'s contract).

        Parameters
        ----------
        depth_images : (N, S, S, 1) or (N, S, S) float32
            Grasp-aligned thumbnails, meters, S = ``config.input_size``.
        grasp_depths : (N,) float32
            Gripper depth along the optical axis, meters.
        approach_angles : (N,) float32, optional
            Suction only: angle between approach and optical axis, radians.
        batch_size : int, optional
            Thumbnails per onnxruntime call (default: about 1 M pixels).

        Returns
        -------
        (N,) float64 in [0, 1].

        Raises
        ------
        DepthImageError
            Wrong thumbnail shape, or non-finite values.
        ModelError
            Pose inputs of the wrong length, missing or superfluous approach angles.
        """
        images = self._checked_images(depth_images)
        poses = self._poses(len(images), grasp_depths, approach_angles)
        size = self.config.input_size
        batch = batch_size or max(1, PREDICT_BATCH_PIXELS // (size * size))
        out = np.empty(len(images), dtype=np.float64)
        for start in range(0, len(images), batch):
            feed = {
                "depth_images": images[start : start + batch],
                "poses": poses[start : start + batch],
            }
            (q,) = self.session.run(["probability"], feed)
            out[start : start + batch] = q
        return out


def _read_config(root: Path) -> OnnxModelConfig:
    file = root / "config.json"
    try:
        info = json.loads(file.read_text())
    except (OSError, ValueError) as error:
        raise ModelError(f"{file}: unreadable ({error})") from None
    if info.get("format") != _MODEL_FORMAT:
        raise ModelError(f"{file}: format {info.get('format')!r}, expected {_MODEL_FORMAT!r}")
    if not info.get("complete", True):
        raise ModelError(f"{root}: training has not finished (resume it, or load a checkpoint)")
    try:
        arch = info["architecture"]
        config = OnnxModelConfig(
            name=str(arch["name"]),
            gripper=str(arch["gripper"]),
            input_size=int(arch["input_size"]),
            crop_size=int(arch.get("crop_size", 96)),
        )
    except (KeyError, TypeError, ValueError) as error:
        raise ModelError(f"{file}: invalid architecture ({error})") from None
    if config.gripper not in _POSE_SIZE:
        raise ModelError(f"{file}: unknown gripper {config.gripper!r}")
    return config


def load_onnx_model(model_dir: str | Path) -> OnnxGQCNN | None:
    """The directory's ``model.onnx`` as an :class:`OnnxGQCNN`, or None to use torch instead.

    None when onnxruntime is not importable, when there is no ``model.onnx``, or when the
    file is stale (its recorded digests differ from the directory's weights and
    normalization; one warning line names the file and the command that rewrites it).

    Raises
    ------
    ModelError
        If the directory is not a finished model directory (as ``load_model`` would).
    """
    root = Path(model_dir)
    config = _read_config(root)
    file = root / ONNX_FILE
    if not file.is_file():
        return None
    try:
        import onnxruntime as ort
    except ImportError:
        logger.info("onnxruntime is not installed: %s is scored with torch", root)
        return None
    options = _session_options(ort)
    try:
        session = ort.InferenceSession(str(file), options, providers=["CPUExecutionProvider"])
    except Exception as error:  # a corrupt or foreign file: torch still works
        logger.warning("%s: unreadable (%s); using the torch model", file, error)
        return None
    recorded = session.get_modelmeta().custom_metadata_map
    current = source_digests(root)
    if any(recorded.get(key) != digest for key, digest in current.items()):
        logger.warning(
            "%s is stale (exported from other weights or normalization); using the torch "
            "model. Rewrite it: python -m dexnet.learn.export %s",
            file,
            root,
        )
        return None
    inputs = {i.name: i.shape for i in session.get_inputs()}
    expected = [None, config.input_size, config.input_size, 1]
    images, poses = inputs.get("depth_images"), inputs.get("poses")
    if (
        images is None
        or poses is None
        or list(images[1:]) != expected[1:]
        or list(poses[1:]) != [config.pose_size]
    ):
        logger.warning(
            "%s does not take %s thumbnails and %d pose inputs; using the torch model",
            file,
            expected,
            config.pose_size,
        )
        return None
    return OnnxGQCNN(config, session, root)
