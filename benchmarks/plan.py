"""Planning speed on 640×480 depth images: ranking (1000 candidates), CEM, fully-convolutional.

Targets (issue 8, 2 cores, shipped models): ranking ≤ 150 ms, CEM ≤ 300 ms, FC ≤ 100 ms per
plan; with ``--suction-model PATH`` also the composite of the two CEM policies (``--model``
and the suction model, calibrated when both directories hold a ``calibration.json``),
≤ 500 ms (issue 17). With ``--model PATH`` (and ``--fc-model PATH`` for a
fully-convolutional model) the GQ-CNN scores the grasps; without, the geometric
jaw-clearance HEURISTIC stands in (it reads the same thumbnails, so sampling, thumbnail
extraction and CEM bookkeeping are timed, but network inference is not) and every line
says so. Ranking and CEM score with the model
directory's model.onnx on onnxruntime when it is fresh, as the policies do (``--torch``: with
the torch model); the fully-convolutional policy always runs on torch.

    python benchmarks/plan.py                       # heuristic stand-in
    python benchmarks/plan.py --model models/fc-gqcnn-4.0-pj-32-wide-sub \
        --fc-model models/fc-gqcnn-4.0-pj-32
    python benchmarks/plan.py --untrained gqcnn-4.0-pj-32 --untrained-fc fc-gqcnn-4.0-pj-32
    python benchmarks/plan.py --model models/dexnet-4.0-pj --suction-model \
        models/dexnet-4.0-suction --fc-model models/fc-gqcnn-4.0-pj-32

``--untrained ARCH`` builds a dexnet.learn GQCNN of a registered architecture with fresh
weights: its q are meaningless but its inference time is that of a trained model.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
import trimesh

import dexnet.policy as P
from dexnet.geometry import CameraIntrinsics, camera_pose_from_spherical
from dexnet.render import Camera, render

TARGETS_MS = {"ranking": 150.0, "cem": 300.0, "fully-convolutional": 100.0, "composite": 500.0}
FIXTURE = Path("/work/shared/fixtures/original-dexnet")


def synthetic_scene(seed: int = 0) -> P.Observation:
    """Six boxes on a table seen from 0.7 m, 640×480, with their mask."""
    rng = np.random.default_rng(seed)
    items = []
    for i in range(6):
        size = rng.uniform([0.02, 0.04, 0.02], [0.045, 0.1, 0.06])
        box = trimesh.creation.box(size)
        T = trimesh.transformations.rotation_matrix(rng.uniform(0, np.pi), [0, 0, 1])
        T[:3, 3] = [0.09 * (i % 3 - 1), 0.1 * (i // 3 - 0.5), size[2] / 2]
        items.append((box, T))
    intrinsics = CameraIntrinsics(fx=525, fy=525, cx=319.5, cy=239.5, width=640, height=480)
    camera = Camera.from_pose(intrinsics, camera_pose_from_spherical(0.7, 0.0, 0.0, (0, 0, 0)))
    depth, labels = render(items, camera, backend="raycast")
    return P.Observation.create(depth, intrinsics, labels >= 3)


def fixture_scene() -> P.Observation | None:
    """The original Primesense clutter image 0 (research-only), if present."""
    folder = FIXTURE / "depth/clutter/primesense"
    if not folder.exists():
        return None
    import cv2

    depth = np.load(folder / "depth_0.npy")
    mask = cv2.imread(str(folder / "segmask_0.png"), 0)
    return P.Observation.create(
        depth, CameraIntrinsics.load(FIXTURE / "calib/primesense.intr"), mask
    )


def policies(model, fc_model):
    """(name, policy, label) of the three timed policies."""
    sampler = {"num_grasps": 1000}
    if model is None:
        label = "HEURISTIC jaw-clearance (no model; network time not included)"
        ranking = P.load("ranking", quality="jaw-clearance", sampler=sampler)
        cem = P.load("cem", quality="jaw-clearance")
    else:
        label = getattr(model, "label", f"model {type(model).__name__}")
        ranking = P.load("ranking", model, sampler=sampler)
        cem = P.load("cem", model)
    if fc_model is None:
        fc = P.load("fc", quality="jaw-clearance")
        fc_label = "HEURISTIC dense jaw-clearance map (no model)"
    else:
        fc = P.load("fc", fc_model)
        fc_label = getattr(fc_model, "label", f"model {type(fc_model).__name__}")
    return [("ranking", ranking, label), ("cem", cem, label), ("fully-convolutional", fc, fc_label)]


def load_per_grasp(path: Path, use_torch: bool = False):
    """The ranking/CEM model as the policies load it: model.onnx if fresh, else torch."""
    from dexnet.onnx_gqcnn import load_onnx_model

    model = None if use_torch else load_onnx_model(path)
    runtime = "onnxruntime"
    if model is None:
        from dexnet.learn import load_model

        model, runtime = load_model(path), "torch"
    model.label = f"model {path.name} ({runtime})"
    return model


def untrained(name: str):
    """A dexnet.learn GQCNN of architecture ``name`` with fresh weights (timing only)."""
    from dexnet.learn import GQCNN, ModelConfig, Normalization, get_architecture

    arch = get_architecture(name)
    k = len(arch.pose_inputs)
    norm = Normalization(
        image_mean=0.7,
        image_std=0.03,
        pose_mean=[0.7] * k,
        pose_std=[0.03] * k,
        pose_inputs=arch.pose_inputs,
        num_rows=1,
    )
    model = GQCNN(ModelConfig(architecture=arch, normalization=norm))
    model.label = f"UNTRAINED {name} (timing only)"
    return model


def time_plan(policy, observation, repeat: int) -> tuple[list[float], object]:
    policy.plan(observation)  # warm-up (imports, caches)
    times, action = [], None
    for i in range(repeat):
        start = time.perf_counter()
        action = policy.plan(observation, rng=np.random.default_rng(i))
        times.append((time.perf_counter() - start) * 1000)
    return times, action


def candidates(policy, observation) -> int:
    scored = policy.evaluate(observation, np.random.default_rng(0), {})
    return sum(len(s.candidates) for s in scored)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--model", type=Path, help="GQ-CNN model for ranking and CEM")
    parser.add_argument("--fc-model", type=Path, help="fully-convolutional GQ-CNN model")
    parser.add_argument("--untrained", help="architecture name: fresh-weight GQCNN (timing)")
    parser.add_argument("--untrained-fc", help="architecture name of an FC GQCNN (timing)")
    parser.add_argument(
        "--suction-model", type=Path, help="suction GQ-CNN: also time the composite (--model)"
    )
    parser.add_argument("--repeat", type=int, default=20)
    parser.add_argument(
        "--torch", action="store_true", help="score ranking/CEM with torch, not model.onnx"
    )
    args = parser.parse_args()
    model = load_per_grasp(args.model, args.torch) if args.model else None
    fc_model = None
    if args.fc_model:
        from dexnet.learn import load_model

        fc_model = load_model(args.fc_model)
        fc_model.label = f"model {args.fc_model.name} (torch)"
    model = untrained(args.untrained) if args.untrained else model
    fc_model = untrained(args.untrained_fc) if args.untrained_fc else fc_model
    scenes = [("synthetic 6 boxes", synthetic_scene())]
    real = fixture_scene()
    if real is not None:
        scenes.append(("primesense clutter 0", real))
    print(
        f"{'scene':22s} {'policy':20s} {'cands':>6s} {'median ms':>10s} {'p90 ms':>8s} "
        f"{'target':>7s} {'ratio':>6s}  scored by"
    )
    timed = policies(model, fc_model)
    if args.suction_model is not None:
        if args.model is None:
            parser.error("--suction-model needs --model (the composite's parallel-jaw member)")
        composite = P.load("composite", [args.model, args.suction_model])
        how = "calibrated" if composite.calibrations else "raw q"
        timed.append(("composite", composite,
                      f"models {args.model.name} + {args.suction_model.name} ({how})"))  # fmt: skip
    for scene_name, observation in scenes:
        for name, policy, label in timed:
            times, _ = time_plan(policy, observation, args.repeat)
            median = statistics.median(times)
            p90 = float(np.percentile(times, 90))
            target = TARGETS_MS[name]
            print(
                f"{scene_name:22s} {name:20s} {candidates(policy, observation):6d} "
                f"{median:10.1f} {p90:8.1f} {target:7.0f} {median / target:6.2f}  {label}"
            )
    print(
        "ratio = median / target (≤ 1 meets the issue-8 budget); preprocessing excluded "
        "(inpainting: see Observation.preprocess_seconds)"
    )


if __name__ == "__main__":
    main()
