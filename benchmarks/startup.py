"""Start-up time: ``dexnet --version``, ``dexnet --help``, ``import dexnet``, ``dexnet plan``.

Targets (issue 15, 2 cores): ``dexnet --version`` and ``dexnet --help`` ≤ 0.4 s,
``import dexnet`` ≤ 0.3 s, and ``dexnet plan`` (CEM with the shipped parallel-jaw GQ-CNN) on a
real 640×480 Primesense depth image ≤ 2 s wall, start-up included (the GQ-CNN runs on
onnxruntime when the model's model.onnx is fresh; the last line says). Every number is the median
wall time of ``--runs`` fresh subprocesses; the best run and the median CPU time (user + system
of the subprocess) are printed too: on a shared machine the wall median carries other people's
load, the CPU time much less.

The real image is the original Dex-Net single-object Primesense image 0, read from
``../shared/fixtures/original-dexnet`` relative to the repository root (research-only
license: it is read in place, never copied into the repository). Without it, a box on the
table rendered by the ray caster stands in, and the line says so.

    python benchmarks/startup.py              # 7 runs each, 3 of the plan
    python benchmarks/startup.py --runs 3 --plan-runs 1

To measure another checkout (e.g. before a change), run this script with
``PYTHONPATH=<checkout>/src``: every subprocess inherits it.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FIXTURE = ROOT.parent / "shared" / "fixtures" / "original-dexnet"
TARGETS_S = {"version": 0.4, "help": 0.4, "import": 0.3, "plan": 2.0}


def dexnet_command() -> list[str]:
    """The installed ``dexnet`` script of this interpreter, else ``python -m dexnet.cli``."""
    script = Path(sys.executable).with_name("dexnet")
    if script.is_file():
        return [str(script)]
    found = shutil.which("dexnet")
    return [found] if found else [sys.executable, "-m", "dexnet.cli"]


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def wall_times(command: list[str], runs: int, cwd: Path) -> tuple[list[float], list[float]]:
    """Wall and CPU seconds of ``runs`` fresh runs of ``command`` (output discarded)."""
    walls, cpus = [], []
    for _ in range(runs):
        cpu, start = _children_cpu(), time.perf_counter()
        done = subprocess.run(command, cwd=cwd, capture_output=True, text=True)
        walls.append(time.perf_counter() - start)
        cpus.append(_children_cpu() - cpu)
        if done.returncode != 0:
            raise SystemExit(f"{' '.join(command)} failed:\n{done.stderr or done.stdout}")
    return walls, cpus


def plan_inputs(folder: Path) -> tuple[list[str], str]:
    """Arguments of ``dexnet plan`` for the real image (or a rendered one) and its label."""
    images = FIXTURE / "depth" / "single_object" / "primesense"
    if (images / "depth_0.npy").is_file():
        args = [
            "--depth", str(images / "depth_0.npy"),
            "--segmask", str(images / "segmask_0.png"),
            "--intrinsics", str(FIXTURE / "calib" / "primesense.intr"),
        ]  # fmt: skip
        return args, "real Primesense image (original Dex-Net, single object 0), 640×480"
    return rendered_inputs(folder), "RENDERED stand-in (no fixture found), 640×480"


def rendered_inputs(folder: Path) -> list[str]:
    """A 4 × 6 × 5 cm box on the table seen from 0.7 m above, as depth, mask and intrinsics."""
    import numpy as np
    import trimesh

    from dexnet.geometry import CameraIntrinsics, camera_pose_from_spherical
    from dexnet.render import Camera, render

    box = trimesh.creation.box([0.04, 0.06, 0.05])
    T_world_box = np.eye(4)
    T_world_box[2, 3] = 0.025
    table = trimesh.creation.box([1.0, 1.0, 0.01])
    T_world_table = np.eye(4)
    T_world_table[2, 3] = -0.005
    intrinsics = CameraIntrinsics(fx=525, fy=525, cx=319.5, cy=239.5, width=640, height=480)
    camera = Camera.from_pose(intrinsics, camera_pose_from_spherical(0.7, 0.0, 0.0, (0, 0, 0)))
    depth, labels = render([(table, T_world_table), (box, T_world_box)], camera, backend="raycast")
    np.save(folder / "depth.npy", depth)
    np.save(folder / "mask.npy", (labels == labels.max()).astype(np.uint8) * 255)
    intrinsics.save(folder / "cam.intr")
    return [
        "--depth", str(folder / "depth.npy"),
        "--segmask", str(folder / "mask.npy"),
        "--intrinsics", str(folder / "cam.intr"),
    ]  # fmt: skip


def plan_runtime() -> str:
    """Which runtime the CEM plan's GQ-CNN ran on: onnxruntime (fresh model.onnx) or torch."""
    from dexnet.shipped_models import default_model_path

    try:
        from dexnet.onnx_gqcnn import load_onnx_model
    except ImportError:  # a checkout from before the ONNX path (PYTHONPATH=...)
        return "torch (this checkout has no ONNX path)"
    path = default_model_path("parallel_jaw")
    if path is None:
        return "no shipped model"
    try:
        fresh = load_onnx_model(path) is not None
    except Exception as error:  # report, do not fail the benchmark
        return f"torch ({error})"
    return f"onnxruntime ({path.name}/model.onnx)" if fresh else "torch (no fresh model.onnx)"


def line(name: str, times: tuple[list[float], list[float]], target: float, note: str = "") -> str:
    walls, cpus = times
    median = statistics.median(walls)
    verdict = "ok" if median <= target else "OVER"
    text = (
        f"{name:28s} median {median:5.2f} s  best {min(walls):5.2f} s  "
        f"cpu {statistics.median(cpus):5.2f} s  ({len(walls)} runs)  target ≤ {target:.1f} s  "
        f"{verdict}"
    )
    return text + (f"\n{'':28s} {note}" if note else "")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7, help="runs of each start-up command")
    parser.add_argument("--plan-runs", type=int, default=3, help="runs of dexnet plan")
    args = parser.parse_args()
    dexnet = dexnet_command()
    source = os.environ.get("PYTHONPATH") or "the installed dexnet"
    print(f"dexnet start-up, {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}; {source}")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        results = [
            line("dexnet --version", wall_times([*dexnet, "--version"], args.runs, folder),
                 TARGETS_S["version"]),
            line("dexnet --help", wall_times([*dexnet, "--help"], args.runs, folder),
                 TARGETS_S["help"]),
            line("python -c 'import dexnet'",
                 wall_times([sys.executable, "-c", "import dexnet"], args.runs, folder),
                 TARGETS_S["import"]),
        ]  # fmt: skip
        for text in results:
            print(text, flush=True)
        inputs, label = plan_inputs(folder)
        command = [*dexnet, "plan", *inputs, "--policy", "cem"]
        times = wall_times(command, args.plan_runs, folder)
        print(line("dexnet plan --policy cem", times, TARGETS_S["plan"], label))
        print(f"{'':28s} scored with {plan_runtime()}")


if __name__ == "__main__":
    main()
