"""Rendering and thumbnail throughput, printed side by side with slower alternatives.

Depth: a 10,000-triangle torus on the table at 640×480, a new random camera (Dex-Net 2.0
distribution) per image. The OpenGL platforms (EGL, OSMesa) bind PyOpenGL once per process,
so each is timed in its own subprocess, alternating over ``--rounds`` rounds (the best round
counts: the machine is shared); then the raycast reference and, if installed, pyrender
(depth + segmentation pass). OSMesa is timed where ``libOSMesa`` can be loaded (installed, or
on ``LD_LIBRARY_PATH``). Thumbnails: 96→32 crops around random grasps on one image, stacked
cv2.remap against the numpy gather and a per-grasp cv2.warpAffine loop. Targets (issues 5
and 15, 2 cores): EGL at least as fast as OSMesa, ≥ 250 depth + label images/s,
≥ 20,000 thumbnails/s.

    python benchmarks/render.py [--images 200] [--grasps 20000] [--repeat 3] [--rounds 3]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

import numpy as np
import trimesh

from dexnet.render import (
    BackendUnavailableError,
    Scene,
    extract_thumbnails,
    get_backend,
    place_on_table,
    render,
    sample_cameras,
    thumbnail_affines,
)


def best_rate(function, count: int, repeat: int) -> float:
    """Largest items/s over ``repeat`` runs of ``function()`` that handles ``count`` items."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return count / min(times)


def torus_scene() -> Scene:
    torus = trimesh.creation.torus(0.04, 0.015, major_sections=100, minor_sections=50)
    assert len(torus.faces) == 10_000
    T = np.eye(4)
    T[2, 3] = -torus.bounds[0, 2]
    return Scene((place_on_table(torus, T, 0.02, -0.03, 0.7),))


def pyrender_rate(scene: Scene, cameras, repeat: int) -> float | None:
    try:
        import pyrender
    except Exception:
        return None
    camera0 = cameras[0]
    scene_pr = pyrender.Scene()
    nodes = {}
    for mesh, T, label in scene.render_items():
        node = scene_pr.add(pyrender.Mesh.from_trimesh(mesh, smooth=False), pose=T)
        nodes[node] = (label % 256, label // 256, 0)
    intr = camera0.intrinsics
    flip = np.diag([1.0, -1.0, -1.0, 1.0])  # OpenCV → OpenGL camera axes
    cam_node = scene_pr.add(
        pyrender.IntrinsicsCamera(intr.fx, intr.fy, intr.cx + 0.5, intr.cy + 0.5, 0.3, 1.5)
    )
    renderer = pyrender.OffscreenRenderer(intr.width, intr.height)

    def run():
        for camera in cameras:
            cam_node.camera.fx = cam_node.camera.fy = camera.intrinsics.fx
            scene_pr.set_pose(cam_node, camera.T_world_camera @ flip)
            renderer.render(scene_pr, flags=pyrender.RenderFlags.SEG, seg_node_map=nodes)

    return best_rate(run, len(cameras), repeat)


def thumbnail_loop(depth, centers, angles, crop=96, size=32):
    """The per-grasp baseline: warpAffine into the crop, then an area resize."""
    import cv2

    out = np.empty((len(centers), size, size), np.float32)
    for i, A in enumerate(thumbnail_affines(centers, angles)):
        A = A.copy()
        A[:, :2] /= crop / size  # crop pixel → source
        A[:, 2] = A @ [-1.0, -1.0, 1.0]
        crop_im = cv2.warpAffine(depth, A, (crop, crop), flags=cv2.INTER_LINEAR |
                                 cv2.WARP_INVERSE_MAP, borderMode=cv2.BORDER_REPLICATE)  # fmt: skip
        out[i] = cv2.resize(crop_im, (size, size), interpolation=cv2.INTER_AREA)
    return out


def worker(backend: str, images: int, repeat: int) -> None:
    """Print ``{"rate": images/s}`` (or ``{"error": ...}``) for one backend, as one JSON line."""
    scene = torus_scene()
    cameras = sample_cameras(np.random.default_rng(0), images)
    try:
        get_backend(backend)
    except BackendUnavailableError as error:
        print(json.dumps({"error": str(error)}))
        return
    render(scene, cameras[0], backend=backend)  # context creation and upload outside timing
    rate = best_rate(
        lambda: [render(scene, c, backend=backend) for c in cameras], len(cameras), repeat
    )
    print(json.dumps({"rate": rate}))


def opengl_rates(images: int, repeat: int, rounds: int) -> dict[str, float]:
    """Best images/s of each OpenGL platform, timed in alternating subprocesses."""
    rates: dict[str, float] = {}
    unavailable: dict[str, str] = {}
    for _ in range(rounds):
        for backend in ("egl", "osmesa"):
            if backend in unavailable:
                continue
            command = [sys.executable, __file__, "--worker", backend, "--images", str(images),
                       "--repeat", str(repeat)]  # fmt: skip
            line = subprocess.run(command, capture_output=True, text=True, check=True).stdout
            result = json.loads(line.strip().splitlines()[-1])
            if "error" in result:
                unavailable[backend] = result["error"]
            else:
                rates[backend] = max(rates.get(backend, 0.0), result["rate"])
    for backend, reason in unavailable.items():
        print(f"{backend} unavailable: {reason}")
    return {f"opengl on {name} (depth + labels)": rate for name, rate in rates.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--images", type=int, default=200)
    parser.add_argument("--grasps", type=int, default=20_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--rounds", type=int, default=3, help="alternations of EGL and OSMesa")
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker(args.worker, args.images, args.repeat)
        return
    rng = np.random.default_rng(0)
    scene = torus_scene()
    cameras = sample_cameras(rng, args.images)
    rates = opengl_rates(args.images, args.repeat, args.rounds)
    few = cameras[: max(2, args.images // 20)]
    rates["raycast, embree (depth + labels)"] = best_rate(
        lambda: [render(scene, c, backend="raycast") for c in few], len(few), 1
    )
    pr = pyrender_rate(scene, cameras, args.repeat)
    if pr is not None:
        rates["pyrender OSMesa (depth + SEG pass)"] = pr
    print(f"depth images/s, 640x480, 10k-triangle object on a table ({args.images} cameras):")
    base_name = next(iter(rates))
    base = rates[base_name]
    for name, rate in rates.items():
        ratio = f"  ({base_name.split()[2]} is {base / rate:5.2f}x)" if rate != base else ""
        print(f"  {name:38s} {rate:9.1f}{ratio}")
    egl, osmesa = (rates.get(f"opengl on {n} (depth + labels)") for n in ("egl", "osmesa"))
    if egl and osmesa:
        print(f"EGL / OSMesa: {egl / osmesa:.2f} (target >= 1)")
    if egl:
        print(f"EGL: {egl:.0f} images/s (target >= 250)")

    depth, _ = render(scene, cameras[0], backend="raycast")
    centers = rng.uniform([48, 48], [592, 432], (args.grasps, 2))
    angles = rng.uniform(-np.pi, np.pi, args.grasps)
    extract_thumbnails(depth, centers[:100], angles[:100])
    fast = best_rate(lambda: extract_thumbnails(depth, centers, angles), args.grasps, args.repeat)
    numpy_rate = best_rate(lambda: extract_thumbnails(depth, centers, angles, method="numpy"),
                           args.grasps, 1)  # fmt: skip
    n_loop = min(args.grasps, 5000)
    loop = best_rate(lambda: thumbnail_loop(depth, centers[:n_loop], angles[:n_loop]), n_loop, 1)
    print(f"thumbnails/s, 96->32 on 640x480 ({args.grasps} grasps):")
    print(f"  {'stacked cv2.remap (default)':38s} {fast:9.0f}")
    print(
        f"  {'numpy bilinear gather':38s} {numpy_rate:9.0f}  (remap is {fast / numpy_rate:5.1f}x)"
    )
    print(
        f"  {'per-grasp warpAffine + area resize':38s} {loop:9.0f}  (remap is {fast / loop:5.1f}x)"
    )


if __name__ == "__main__":
    main()
