"""Stable poses: dexnet vs trimesh.poses.compute_stable_poses (sigma = 0), side by side.

Runs both on every built-in object (normalized, COM as dexnet computes it), checks that they
agree, and prints per-object and total times with the speed-up ratio.

    python benchmarks/stable_poses.py [--source builtin] [--repeat 3] [--limit N]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import trimesh

import dexnet
from dexnet.objects import compute_stable_poses


def _best_time(func, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        func()
        best = min(best, time.perf_counter() - start)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--source", default="builtin")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--limit", type=int, default=None)
    args = parser.parse_args()
    keys = dexnet.objects.list_keys(args.source)[: args.limit]
    ours_total = theirs_total = 0.0
    worst = 0.0
    header = f"{'object':32s} {'hull faces':>10s} {'dexnet ms':>10s} {'trimesh ms':>11s}"
    print(f"{header} {'ratio':>7s}")
    for key in keys:
        obj = dexnet.objects.load(key)
        vertices, faces, com = obj.mesh.vertices, obj.mesh.faces, obj.center_of_mass

        def ours(vertices=vertices, com=com):
            return compute_stable_poses(vertices, com)

        def theirs(vertices=vertices, faces=faces, com=com):
            fresh = trimesh.Trimesh(vertices, faces, process=False)  # no cached hull
            return trimesh.poses.compute_stable_poses(fresh, center_mass=com)

        _, p_ours, n_ours = ours()
        T_ref, p_ref = theirs()
        match = np.argmax(n_ours @ (-T_ref[:, 2, :3]).T, axis=1)
        worst = max(worst, float(np.abs(p_ours - p_ref[match]).max()))
        t_ours = _best_time(ours, args.repeat)
        t_theirs = _best_time(theirs, args.repeat)
        ours_total += t_ours
        theirs_total += t_theirs
        hull_faces = len(trimesh.convex.convex_hull(vertices).faces)
        print(
            f"{key:32s} {hull_faces:10d} {t_ours * 1e3:10.2f} {t_theirs * 1e3:11.2f} "
            f"{t_theirs / t_ours:6.1f}x"
        )
    print(
        f"\n{len(keys)} objects: dexnet {ours_total:.3f} s, trimesh {theirs_total:.3f} s, "
        f"ratio {theirs_total / ours_total:.1f}x faster; "
        f"max probability difference {worst:.2e}"
    )


if __name__ == "__main__":
    main()
