"""Small synthetic datasets a GQ-CNN can genuinely learn (bars on a table)."""

from __future__ import annotations

import numpy as np

from dexnet.data import ShardWriter, TrainingDataset, schema_for

TABLE = 0.7  # meters from the camera


def bar_thumbnails(rng, n, size=32):
    """Depth thumbnails of a bar 3 cm above the table through the center.

    Returns images (n, size, size) float32, orientation (n,) rad from +u, width (n,) px.
    """
    m = size // 2
    v, u = np.mgrid[0:size, 0:size].astype(np.float32) - m
    theta = rng.uniform(0, np.pi, n).astype(np.float32)
    width = rng.uniform(2, 14, n).astype(np.float32)
    offset = rng.uniform(-2, 2, n).astype(np.float32)
    # distance of each pixel to the bar's center line (direction theta)
    dist = np.abs(
        -np.sin(theta)[:, None, None] * u + np.cos(theta)[:, None, None] * v - offset[:, None, None]
    )
    images = np.where(dist < width[:, None, None] / 2, TABLE - 0.03, TABLE).astype(np.float32)
    images += rng.normal(0, 0.0005, images.shape).astype(np.float32)
    return images, theta, width


def write_bars(
    root,
    n=600,
    gripper="parallel_jaw",
    size=32,
    seed=0,
    shard_rows=128,
    num_objects=8,
    nan_rows=0,
    metadata=None,
):
    """A dataset of bars; parallel jaw: positive when the bar crosses the grasp axis nearly
    perpendicularly and is narrow; suction: positive when the center is well inside the bar
    and the approach angle is small."""
    rng = np.random.default_rng(seed)
    images, theta, width = bar_thumbnails(rng, n, size)
    across = np.abs(np.cos(theta)) < np.cos(np.deg2rad(55))  # bar within 35° of vertical
    depths = (TABLE - 0.03 + rng.uniform(-0.005, 0.01, n)).astype(np.float32)
    if gripper == "parallel_jaw":
        labels = across & (width < 9)
    else:
        approach = rng.uniform(0, 0.8, n).astype(np.float32)
        labels = (width > 7) & (approach < 0.4)
    schema = schema_for(gripper, size)
    rows = {
        "depth_images": images[..., None],
        "grasp_depths": depths,
        "grasp_centers": rng.uniform(0, 640, (n, 2)).astype(np.float32),
        "labels": labels.astype(np.uint8),
        "metrics": np.where(labels, 0.01, 0.0).astype(np.float32),
        "object_ids": (np.arange(n) * num_objects // n).astype(np.int32),
        "pose_ids": (np.arange(n) % 3).astype(np.int32),
        "image_ids": (np.arange(n) // 4).astype(np.int64),
        "grasp_ids": np.arange(n, dtype=np.int32),
    }
    if gripper == "parallel_jaw":
        rows["grasp_angles"] = np.zeros(n, np.float32)
        rows["grasp_widths"] = width
        rows["collision_free"] = np.ones(n, np.uint8)
    else:
        rows["approach_angles"] = approach
        rows["approach_image_angles"] = np.zeros(n, np.float32)
    if nan_rows:
        rows["depth_images"][:nan_rows, 0, 0] = np.nan
    objects = [f"synthetic/bar-{i:02d}" for i in range(num_objects)]
    metadata = {"fingerprint": f"bars-{seed}-{n}", "objects": objects, **(metadata or {})}
    writer = ShardWriter(root, schema, shard_rows, metadata)
    writer.append(rows)
    writer.close()
    return TrainingDataset(root)


def random_model(name, seed=0):
    """A GQCNN of architecture ``name`` with random weights and plausible normalization."""
    import torch

    from dexnet.learn import GQCNN, GQCNNNetwork, ModelConfig, Normalization, get_architecture

    arch = get_architecture(name)
    suction = arch.gripper == "suction"
    subtract = arch.image_input == "depth_sub"
    norm = Normalization(
        image_mean=0.0 if subtract else 0.69,  # depth minus gripper depth: around 0
        image_std=0.012,
        subtract_grasp_depth=subtract,
        pose_mean=(0.68, 0.3) if suction else (0.68,),
        pose_std=(0.01, 0.2) if suction else (0.01,),
        pose_inputs=arch.pose_inputs,
    )
    network = GQCNNNetwork(arch, torch.Generator().manual_seed(seed))
    return GQCNN(ModelConfig(architecture=arch, normalization=norm), network)


def blob_image(rng, shape=(90, 120)):
    """A depth image (meters) of smooth blobs 3 cm above a table at 0.7 m."""
    import cv2

    field = cv2.GaussianBlur(rng.random(shape).astype(np.float32), (0, 0), 6)
    depth = np.where(field > np.median(field), TABLE - 0.03, TABLE).astype(np.float32)
    return depth + rng.normal(0, 0.001, shape).astype(np.float32)
