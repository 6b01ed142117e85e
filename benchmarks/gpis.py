"""GPIS costs against issue 20's targets, on a real Primesense image when available.

Prints, for a 40 × 40 GPIS: the construction from one 640 × 480 depth image (hyperparameters
by maximum likelihood included; target ≤ 2 s), 1,000 shape samples (≤ 1 s) and P_F of 100
grasps over those 1,000 samples (≤ 1 s), each the best of ``--repeat`` runs, and the ratio of
each to its target.

    python benchmarks/gpis.py [--fixtures ../shared/fixtures/original-dexnet] [--repeat 3]
                              [--figures DIR]

Without the fixtures (research-only data, not shipped) a synthetic ellipse on a table is used.
``--figures DIR`` also writes the GPIS figure of rendered built-in objects (our renderer, the
sensor noise of :mod:`dexnet.render.noise`, five averaged frames) to DIR.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from dexnet.geometry.intrinsics import CameraIntrinsics
from dexnet.gpis import PlanarGrasps, gpis_from_depth, grasp_probability


def scene(fixtures: Path):
    single = fixtures / "depth" / "single_object" / "primesense"
    intr_path = fixtures / "calib" / "primesense.intr"
    if (single / "depth_0.npy").is_file() and intr_path.is_file():
        import json

        depth = np.load(single / "depth_0.npy")[..., 0]
        mask = np.array(__import__("PIL.Image").Image.open(single / "segmask_0.png")) > 0
        if mask.ndim == 3:
            mask = mask[..., 0]
        return depth, mask, CameraIntrinsics.from_dict(json.loads(intr_path.read_text())), "fixture"
    intr = CameraIntrinsics(fx=525.0, fy=525.0, cx=319.5, cy=239.5, width=640, height=480)
    v, u = np.mgrid[0:480, 0:640]
    x, y = (u - intr.cx) * 0.7 / intr.fx, (v - intr.cy) * 0.7 / intr.fy
    inside = (x / 0.04) ** 2 + (y / 0.025) ** 2 < 1
    return np.where(inside, 0.68, 0.7), inside, intr, "synthetic ellipse"


def rendered_figure(key: str, out: Path, frames: int = 5) -> None:
    """A built-in object in its likeliest stable pose, seen from 0.7 m above the table."""
    import dexnet.objects
    from dexnet.gpis import antipodal_planar_grasps, grasp_probability
    from dexnet.objects.stable_poses import stable_poses
    from dexnet.render import Camera, render
    from dexnet.render.config import NoiseConfig
    from dexnet.render.noise import add_noise
    from dexnet.viz.gpis import plot_gpis

    obj = dexnet.objects.load(key)
    pose = max(stable_poses(obj), key=lambda p: p.probability)
    intr = CameraIntrinsics(fx=525.0, fy=525.0, cx=319.5, cy=239.5, width=640, height=480)
    T_camera_world = np.array([[1.0, 0, 0, 0], [0, -1.0, 0, 0], [0, 0, -1.0, 0.7], [0, 0, 0, 1.0]])
    depth, labels = render([(obj.mesh, pose.T_table_obj)], Camera(intr, T_camera_world))
    rng = np.random.default_rng(0)
    noisy = np.stack([add_noise(depth, rng, NoiseConfig()) for _ in range(frames)])
    mask = labels >= 3
    built = gpis_from_depth(noisy, mask, intr)
    shapes = built.gpis.sample(built.grid.points(), 1000, rng)
    grasps = antipodal_planar_grasps(built.gpis, built.grid, 30, 0.05, rng)
    p, _ = grasp_probability(shapes, built.grid, grasps)
    name = key.replace("/", "_")
    plot_gpis(
        built,
        out / f"rendered_{name}.png",
        grasps,
        p,
        shapes,
        noisy.mean(0),
        title=f"GPIS of {key}, rendered ({frames} noisy frames averaged)",
    )
    print(f"wrote {out / f'rendered_{name}.png'}: P_F {p.min():.2f}-{p.max():.2f}")


def best_of(repeat, fn):
    times, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return min(times), result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fixtures", type=Path, default=Path("../shared/fixtures/original-dexnet"))
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--figures", type=Path, default=None)
    args = parser.parse_args()
    if args.figures is not None:
        for key in ("builtin/extrusion-03", "builtin/union-02"):
            rendered_figure(key, args.figures)
    depth, mask, intr, name = scene(args.fixtures)
    build, built = best_of(args.repeat, lambda: gpis_from_depth(depth, mask, intr, grid_size=40))
    points = built.grid.points()
    sample, shapes = best_of(
        args.repeat, lambda: built.gpis.sample(points, 1000, np.random.default_rng(0))
    )
    built.gpis._sampler = None  # the first call factors the covariance: count it
    first, _ = best_of(1, lambda: built.gpis.sample(points, 1000, np.random.default_rng(0)))
    rng = np.random.default_rng(1)
    inside = points[built.sdf.ravel() < 0]
    grasps = PlanarGrasps(
        inside[rng.integers(len(inside), size=100)], rng.uniform(0, np.pi, 100), 0.05
    )
    quality, (p, se) = best_of(args.repeat, lambda: grasp_probability(shapes, built.grid, grasps))
    print(
        f"GPIS on {name}: {len(built.gpis.points)} observed cells of 40 x 40, "
        f"cell {built.grid.cell * 1000:.2f} mm, C = {built.gpis.scale:.2e} m², "
        f"ℓ = {built.gpis.bandwidth * 1000:.1f} mm"
    )
    rows = [
        ("build from depth (ML fit)", build, 2.0),
        ("1,000 samples (first call, with the factorization)", first, 1.0),
        ("1,000 samples (factor reused)", sample, 1.0),
        ("P_F of 100 grasps x 1,000 samples", quality, 1.0),
    ]
    for label, seconds, target in rows:
        print(
            f"{label:52s} {seconds:7.3f} s   target {target:.1f} s   ratio {seconds / target:.2f}"
        )
    print(f"P_F range over the 100 grasps: {p.min():.2f}-{p.max():.2f}, max SE {se.max():.3f}")


if __name__ == "__main__":
    main()
