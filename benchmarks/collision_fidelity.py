"""How far the physics' collision shapes stand outside the meshes that are rendered and analysed.

MuJoCo collides each object as convex parts (its hull, or a CoACD decomposition:
:mod:`dexnet.sim.decompose`); images and the analytic metrics use the mesh. Where a part's
hull bridges a concavity it stands outside the mesh, and a gripper meets it there. For each
held-out object of ``--source`` whose shape is the hull or already decomposed (cached; none
is computed here), sample points on the parts' surfaces and measure how far each lies outside
the mesh. Multi-body meshes (random_urdfs are overlapping primitives) are measured per body:
a point is outside when it is outside every body, by its distance to the nearest one.

Prints per object the method, the parts, the largest and the 99th-percentile overhang (mm),
then the distribution over the objects.

    python benchmarks/collision_fidelity.py [--source mixed] [--samples 3000] [--limit N]
"""

from __future__ import annotations

import argparse

import numpy as np
import trimesh

from dexnet import objects
from dexnet.bench.settings import bench_objects, bench_sim
from dexnet.objects.splits import heldout_keys
from dexnet.sim import decompose


def overhang_mm(mesh: trimesh.Trimesh, points: np.ndarray) -> np.ndarray:
    """(P,) mm by which each point lies outside ``mesh`` (negative: inside), per body."""
    bodies = mesh.split(only_watertight=False) if mesh.body_count > 1 else [mesh]
    outside = np.full(len(points), np.inf)
    for body in bodies:
        outside = np.minimum(outside, -trimesh.proximity.signed_distance(body, points))
    return 1000.0 * outside


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--source", default="mixed", help="held-out split (heldout_keys)")
    parser.add_argument("--samples", type=int, default=3000, help="points per part")
    parser.add_argument("--limit", type=int, default=None, help="first N objects only")
    args = parser.parse_args()
    config = bench_sim().decomposition
    rows = []
    for key in heldout_keys(args.source)[: args.limit]:
        mesh = objects.load(key, bench_objects()).mesh
        cached = decompose.default_cache_dir() / f"{decompose._cache_key(mesh, config)}.npz"
        convex = mesh.is_watertight and mesh.volume >= config.convex_volume_ratio * (
            mesh.convex_hull.volume
        )
        if not convex and not cached.is_file():
            continue  # would need a decomposition: not computed here
        shape = decompose.collision_shape(mesh, config)
        points = np.vstack([
            trimesh.sample.sample_surface(trimesh.convex.convex_hull(p), args.samples, seed=0)[0]
            for p in shape.parts
        ])  # fmt: skip
        d = overhang_mm(mesh, points)
        rows.append(
            (key, shape.method, len(shape.parts), float(d.max()), float(np.percentile(d, 99)))
        )
        print(f"{key:32s} {shape.method:5s} {len(shape.parts):3d} parts  max {d.max():5.2f} mm  "
              f"p99 {np.percentile(d, 99):5.2f} mm", flush=True)  # fmt: skip
    if rows:
        worst = np.array([r[3] for r in rows])
        worst_key = rows[int(np.argmax(worst))][0]
        print(
            f"{len(rows)} objects: largest overhang median {np.median(worst):.2f} mm, "
            f"90th percentile {np.percentile(worst, 90):.2f} mm, max {worst.max():.2f} mm "
            f"({worst_key}); over 1 mm: {int((worst > 1).sum())}"
        )


if __name__ == "__main__":
    main()
