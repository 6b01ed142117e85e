"""Why tabletop suction plans seal or not: approach tilt and the lip ring's reach.

For each executed suction plan of a tabletop run (``trials.jsonl``), rebuild the trial's
scene and measure, on the true mesh at its true pose:

- ``tilt_deg``: the angle between the planned approach and the inward normal of the face
  nearest the target point;
- ``spread_mm``: where the cup's ring (16 points at the cup radius, about the target point,
  across the approach) meets the mesh along the approach: the largest minus the smallest
  distance, i.e. how far the cup must press past the first touch to reach all round.

Prints one row per plan and the medians and ranges for held and failed plans.

    python benchmarks/suction_lip_reach.py RUN_DIR --policy planarity-centroid --source basic
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import trimesh

from dexnet.bench.tabletop import TabletopConfig, render_trial
from dexnet.grippers import SuctionGripper

#: Points on the cup's ring.
RING_POINTS = 16
#: How far behind the ring the rays start, m.
RAY_BACKOFF = 0.05


def measure(record: dict, config: TabletopConfig, cup: SuctionGripper) -> dict:
    """Tilt (degrees) and ring spread (mm) of one record's plan on the true mesh."""
    _, obj, T_world_obj, camera, _, _ = render_trial(config, record["trial"])
    T_obj_grasp = np.linalg.inv(T_world_obj) @ camera.T_world_camera @ np.array(record["pose"])
    point, approach = T_obj_grasp[:3, 3], T_obj_grasp[:3, 2]
    approach = approach / np.linalg.norm(approach)
    mesh = obj.mesh
    _, _, triangle = trimesh.proximity.closest_point(mesh, point[None])
    cosine = float(np.clip(-approach @ mesh.face_normals[triangle[0]], -1.0, 1.0))
    x = T_obj_grasp[:3, 0] / np.linalg.norm(T_obj_grasp[:3, 0])
    y = np.cross(approach, x)
    angles = np.linspace(0.0, 2.0 * np.pi, RING_POINTS, endpoint=False)
    ring = point + cup.radius * (np.cos(angles)[:, None] * x + np.sin(angles)[:, None] * y)
    origins = ring - RAY_BACKOFF * approach
    directions = np.repeat(approach[None], RING_POINTS, axis=0)
    hits, index, _ = mesh.ray.intersects_location(origins, directions, multiple_hits=False)
    reach = np.full(RING_POINTS, np.nan)
    reach[index] = np.linalg.norm(hits - origins[index], axis=1) - RAY_BACKOFF
    found = np.isfinite(reach)
    spread = float(np.nanmax(reach) - np.nanmin(reach)) if found.any() else float("nan")
    return {
        "trial": record["trial"],
        "object": record["object"],
        "held": bool(record["physics_success"]),
        "outcome": record["outcome"],
        "tilt_deg": round(float(np.degrees(np.arccos(cosine))), 1),
        "ring_hits": int(found.sum()),
        "spread_mm": round(1000.0 * spread, 2),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="tabletop run directory (its trials.jsonl)")
    parser.add_argument("--policy", default="planarity-centroid")
    parser.add_argument("--source", default="builtin", help="the run's --source")
    parser.add_argument("--trials", type=int, default=100, help="the run's --trials")
    parser.add_argument("--limit", type=int, default=None, help="first N plans only")
    args = parser.parse_args()
    lines = (args.run / "trials.jsonl").read_text().splitlines()
    records = [json.loads(line) for line in lines if line.strip()]
    records = [r for r in records if r["policy"] == args.policy and r["pose"] is not None]
    records = sorted(records, key=lambda r: r["trial"])[: args.limit]
    config = TabletopConfig(source=args.source, trials=args.trials)
    cup = SuctionGripper()
    rows = []
    for record in records:
        rows.append(measure(record, config, cup))
        print(rows[-1], flush=True)
    for label, held in (("held", True), ("failed", False)):
        group = [r for r in rows if r["held"] == held]
        if not group:
            continue
        tilt = np.array([r["tilt_deg"] for r in group])
        spread = np.array([r["spread_mm"] for r in group])
        low, high = np.nanmin(spread), np.nanmax(spread)
        print(
            f"{label}: {len(group)} plans, tilt median {np.median(tilt):.1f} deg "
            f"({tilt.min():.1f}-{tilt.max():.1f}), ring spread median "
            f"{np.nanmedian(spread):.2f} mm ({low:.2f}-{high:.2f})"
        )


if __name__ == "__main__":
    main()
