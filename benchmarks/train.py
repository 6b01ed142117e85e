"""GQ-CNN throughput per architecture on this machine (2 torch threads by default).

Training: ``dexnet.learn.train`` on a synthetic dataset (random bars, written with
ShardWriter to a temporary folder), so the figure includes shard reading, shuffling, flips,
online noise (2.0/3.0) and the optimizer step; the rate is the median of the logged windows
after the first (warm-up) one. Inference: ``GQCNN.predict`` on in-memory thumbnails (best of
``--repeat``). Fully convolutional: ``predict_image`` on a 480×640 image with 10 depth bins,
seconds per angle bin (4.0 family only; a 2.0 network slides an 18 M-parameter fc3 at
stride 2; 96×96 models evaluate fc3, 9216 × 128 weights, at ~40,000 cells per angle).
Target (issue 7): 32×32 architectures train at ≥ 1,000 samples/s.

    python benchmarks/train.py [--architectures gqcnn-4.0-pj-32 ...] [--repeat 3]
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

import dexnet.learn as learn
from dexnet.data import ShardWriter, TrainingDataset, schema_for


def synthetic_dataset(root: Path, gripper: str, size: int, rows: int) -> TrainingDataset:
    """Random bar thumbnails at 0.67/0.70 m with random labels (throughput only)."""
    rng = np.random.default_rng(0)
    schema = schema_for(gripper, size)
    m = size // 2
    v, u = np.mgrid[0:size, 0:size] - m
    theta = rng.uniform(0, np.pi, rows)[:, None, None]
    bar = np.abs(-np.sin(theta) * u + np.cos(theta) * v) < size / 8
    data = {
        "depth_images": np.where(bar, 0.67, 0.70).astype(np.float32)[..., None],
        "grasp_depths": rng.uniform(0.66, 0.69, rows).astype(np.float32),
        "grasp_centers": np.zeros((rows, 2), np.float32),
        "labels": (rng.random(rows) < 0.3).astype(np.uint8),
        "metrics": np.zeros(rows, np.float32),
        "object_ids": (np.arange(rows) % 20).astype(np.int32),
        "pose_ids": np.zeros(rows, np.int32),
        "image_ids": np.arange(rows, dtype=np.int64),
        "grasp_ids": np.arange(rows, dtype=np.int32),
    }
    for name in schema:
        data.setdefault(name, np.zeros(rows, schema[name].dtype))
    writer = ShardWriter(root, schema, 4096, {"fingerprint": f"bench-{gripper}-{size}"})
    writer.append(data)
    writer.close()
    return TrainingDataset(root)


def train_rate(name: str, folder: Path) -> float:
    arch = learn.get_architecture(name)
    rows = {32: 12_000, 96: 1_500}.get(arch.input_size, 2_000)
    if arch.name in ("gqcnn-2.0", "gqcnn-3.0"):
        rows = 2_500
    dataset = synthetic_dataset(folder / f"data-{name}", arch.gripper, arch.input_size, rows)
    config = learn.TrainingConfig(architecture=name, epochs=1, val_fraction=0.05, log_every=5)
    learn.train(dataset, config, folder / f"model-{name}", report=False)
    points = json.loads((folder / f"model-{name}" / "curves.json").read_text())["train"]
    rates = [p["samples_per_second"] for p in points[1:]] or [points[0]["samples_per_second"]]
    return statistics.median(rates)


def inference_rate(model, repeat: int) -> float:
    size = model.config.input_size
    n = 8192 if size <= 32 else 1024
    rng = np.random.default_rng(1)
    images = (0.7 - 0.03 * (rng.random((n, size, size)) < 0.2)).astype(np.float32)
    depths = np.full(n, 0.68, np.float32)
    angles = np.zeros(n, np.float32) if model.config.gripper == "suction" else None
    model.predict(images[:256], depths[:256], None if angles is None else angles[:256])
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        model.predict(images, depths, angles)
        times.append(time.perf_counter() - start)
    return n / min(times)


def image_time(model, repeat: int) -> float:
    depth = np.full((480, 640), 0.7, np.float32)
    depth[200:280, 250:400] = 0.66
    bins = np.linspace(0.62, 0.7, 10).astype(np.float32)
    angles = 16 if model.config.input_size <= 32 else 2
    model.predict_image(depth, bins, num_angles=1)
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        model.predict_image(depth, bins, num_angles=angles)
        times.append(time.perf_counter() - start)
    return min(times) / angles


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--architectures", nargs="*", default=learn.architecture_names())
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    import torch

    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads")
    header = f"{'architecture':34s} {'params':>11s} {'MB':>6s} {'train/s':>9s} {'infer/s':>9s}"
    print(header + f" {'image s/angle':>14s}")
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.architectures:
            arch = learn.get_architecture(name)
            params = learn.parameter_count(arch)
            rate = train_rate(name, Path(tmp))
            model = learn.load_model(Path(tmp) / f"model-{name}")
            infer = inference_rate(model, args.repeat)
            fc = "–" if arch.fc_size > 512 else f"{image_time(model, args.repeat):.3f}"
            print(
                f"{name:34s} {params:11,d} {params * 4 / 1e6:6.2f} {rate:9,.0f} {infer:9,.0f}"
                f" {fc:>14s}",
                flush=True,
            )


if __name__ == "__main__":
    main()
