"""Automated checks of planned grasps on real depth images (issue 23 targets).

For every image of a folder (``depth_<i>.npy`` float meters or uint16 mm, ``segmask_<i>.png``)
and every policy, plans one grasp and checks it against the raw image, independently of the
policies' own samplers:

* parallel jaw: walking in from each jaw tip along the grasp axis, the first pixel is
  a contact when its depth reaches the fingertips' (the grasp depth); both contacts must be
  object pixels (within 2 px of the mask), measured (not missing in the raw image, their
  3x3 neighbourhoods included), in one connected component of the mask, and every pixel
  between them solid at the jaws' height (no gap deeper than ``--gap``: two objects side by
  side, or a rim and the floor beyond it);
* suction: every pixel of the cup's footprint (the 15 mm cup projected at the grasp depth)
  must be an object pixel, measured, and at least ``--margin`` above the support plane;
* composite: the check of the gripper it chose.

Prints the pass rate per policy (targets: >= 95 %) with the failing images and reasons, and
writes ``real_images.json`` (and with ``--figures``, one plan figure per image and policy).

    F=../shared/fixtures/original-dexnet
    python benchmarks/real_images.py $F/depth/single_object/primesense $F/depth/clutter/phoxi \
        --intrinsics $F/calib/primesense.intr $F/calib/phoxi.intr --out real-checks
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import re
from pathlib import Path

import cv2
import numpy as np

#: policy label -> (registry name, options)
POLICIES = {
    "cem (jaw)": ("cem", {}),
    "ranking (jaw)": ("ranking", {}),
    "fully-convolutional": ("fully-convolutional", {}),
    "cem (suction)": ("cem", {"kind": "suction"}),
    "ranking (suction)": ("ranking", {"kind": "suction"}),
    "composite": ("composite", {}),
}
#: Sampler settings with the measured-support checks off (``--unchecked``).
UNCHECKED = {
    "parallel_jaw": {"measured_contact_px": None, "contact_mask_px": None, "jaw_gap": None},
    "suction": {
        "footprint_radius": None,
        "mask_erosion_px": 0,
        "min_height": 0.0,
        "max_plane_residual": None,
    },
}
CUP_RADIUS = 0.0075  # m, the shipped suction gripper's ring
MASK_TOLERANCE_PX = 2  # a contact this close to the mask is on it (masks are a pixel or two off)
MIN_GAP_PX = 2.0  # a gap narrower than this is the staircase of a slanted edge, not a gap


def images(folder: Path) -> list[tuple[str, Path, Path]]:
    """``(name, depth, segmask)`` for each ``depth_<i>`` with a ``segmask_<i>``."""
    out = []
    for depth in sorted(folder.glob("depth_*.npy")) + sorted(folder.glob("depth_*.png")):
        index = re.sub(r"^depth_", "", depth.stem)
        masks = [folder / f"segmask_{index}{ext}" for ext in (".png", ".npy")]
        mask = next((m for m in masks if m.exists()), None)
        if mask is not None:
            out.append((f"{folder.parent.name}/{folder.name}/{depth.stem}", depth, mask))
    return out


def jaw_check(observation, action, gap: float) -> tuple[bool, str]:
    """Both jaws close on one object, on measured depth (see the module docstring).

    Along the grasp axis from tip to tip, a pixel is solid at the jaws' height when its depth
    is at most the grasp depth (the fingertips' depth). Each jaw stops at the first solid
    pixel from its side; between the two contacts every pixel must be solid (within ``gap``;
    runs under ``MIN_GAP_PX`` are ignored), or the jaws would close over a gap: two objects,
    or a rim and what lies beyond it.
    """
    g = action.grasp_dict()
    mask = observation.object_mask
    missing = observation.missing if observation.missing is not None else np.zeros_like(mask)
    height, width = mask.shape
    center = np.array(g["center_px"])
    axis = np.array([math.cos(g["angle"]), math.sin(g["angle"])])
    steps = np.arange(-g["width"] / 2, g["width"] / 2 + 0.25, 0.5)
    pixels = np.floor(center + steps[:, None] * axis + 0.5).astype(int)
    inside = (
        (pixels[:, 0] >= 0) & (pixels[:, 0] < width) & (pixels[:, 1] >= 0) & (pixels[:, 1] < height)
    )
    pixels = pixels[inside]
    depth = observation.depth[pixels[:, 1], pixels[:, 0]]
    solid = depth <= g["depth"]
    if not solid.any():
        return False, "nothing between the jaws reaches the fingertips' depth"
    first, last = np.flatnonzero(solid)[[0, -1]]
    if first == 0 or last == len(solid) - 1:
        return False, "a jaw tip lands on the surface (no free space outside the contact)"
    between = depth[first : last + 1]
    hollow = between > g["depth"] + gap
    runs = np.diff(np.flatnonzero(np.diff(np.r_[0, hollow.astype(int), 0])))[::2]  # lengths
    if len(runs) and runs.max() * 0.5 >= MIN_GAP_PX:
        deepest = (between.max() - g["depth"]) * 1000
        return False, (
            f"the jaws close over a gap {runs.max() * 0.5:.0f} px wide, {deepest:.0f} mm below "
            "the fingertips (two objects or a rim)"
        )
    contacts = [tuple(pixels[first]), tuple(pixels[last])]
    _, labels = cv2.connectedComponents(mask.astype(np.uint8), connectivity=8)
    owners = []
    for u, v in contacts:
        window = (slice(max(v - MASK_TOLERANCE_PX, 0), v + MASK_TOLERANCE_PX + 1),
                  slice(max(u - MASK_TOLERANCE_PX, 0), u + MASK_TOLERANCE_PX + 1))  # fmt: skip
        near = labels[window][labels[window] > 0]
        if len(near) == 0:
            return False, f"contact ({u}, {v}) off the object mask"
        owners.append(set(near.tolist()))
        if missing[max(v - 1, 0) : v + 2, max(u - 1, 0) : u + 2].any():
            return False, f"contact ({u}, {v}) on missing (inpainted) depth"
    if not owners[0] & owners[1]:
        return False, "contacts on two mask components"
    return True, "ok"


def suction_check(observation, action, margin: float) -> tuple[bool, str]:
    """The whole cup footprint on measured object pixels above the support plane."""
    g = action.grasp_dict()
    mask = observation.object_mask
    missing = observation.missing if observation.missing is not None else np.zeros_like(mask)
    radius = observation.intrinsics.fx * CUP_RADIUS / g["depth"]
    u0, v0 = g["center_px"]
    rows, cols = np.mgrid[0 : mask.shape[0], 0 : mask.shape[1]]
    disc = (cols - u0) ** 2 + (rows - v0) ** 2 <= radius**2
    if not disc.any():
        return False, "empty footprint"
    if not mask[disc].all():
        return False, f"{(~mask[disc]).mean() * 100:.0f} % of the cup footprint off the object mask"
    if missing[disc].any():
        return False, f"{missing[disc].mean() * 100:.0f} % of the cup footprint on missing depth"
    plane = observation.support_plane
    if plane is not None:
        height = observation.points[disc] @ plane[:3] + plane[3]
        if height.min() < margin:
            return False, f"cup footprint {height.min() * 1000:.1f} mm above the support plane"
    return True, "ok"


def check_image(name, depth, mask, intr, policies, args) -> list[dict]:
    """Plan with every policy on one image and check each plan; one record per policy."""
    import dexnet.policy as P

    records = []
    observation = P.Observation.create(depth, intr, mask)
    for label, policy in policies.items():
        try:
            action = policy.plan(observation)
        except P.NoGraspFoundError as error:
            records.append({"image": name, "policy": label, "ok": False, "reason": str(error)[:80]})
            continue
        kind = action.kind
        check = (
            jaw_check(observation, action, args.gap)
            if kind == "parallel_jaw"
            else suction_check(observation, action, args.margin)
        )
        records.append(
            {
                "image": name,
                "policy": label,
                "gripper": kind,
                "q": action.q,
                "ok": check[0],
                "reason": check[1],
                "grasp": action.grasp_dict(),
            }
        )
        if args.figures:
            from dexnet.viz.plans import save_plan_figure

            safe = re.sub(r"[^a-z0-9]+", "-", f"{name}-{label}".lower())
            save_plan_figure(
                observation.depth,
                action,
                args.out / f"{safe}.png",
                mask=observation.segmask,
            )
    return records


def variants(name, depth, mask, intrinsics, enabled: bool):
    """The image, and with ``enabled`` its mirror images and 180° rotation.

    Yields ``(name, depth, mask, intrinsics)``; the principal point is mirrored with the
    image (``cx -> width - 1 - cx``), so each copy is a consistent view of a mirrored scene:
    images no policy setting was tuned on, from the same sensor.
    """
    yield name, depth, mask, intrinsics
    if not enabled:
        return
    width, height = intrinsics.width, intrinsics.height
    flips = (("fliplr", False, True), ("flipud", True, False), ("rot180", True, True))
    for suffix, rows, cols in flips:
        d, m = depth, mask
        cx, cy = intrinsics.cx, intrinsics.cy
        if rows:
            d, m, cy = d[::-1], m[::-1], height - 1 - cy
        if cols:
            d, m, cx = d[:, ::-1], m[:, ::-1], width - 1 - cx
        intr = dataclasses.replace(intrinsics, cx=cx, cy=cy)
        yield f"{name}@{suffix}", np.ascontiguousarray(d), np.ascontiguousarray(m), intr


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("folders", type=Path, nargs="+", help="Folders of depth_<i> + segmask_<i>.")
    parser.add_argument(
        "--intrinsics", type=Path, nargs="+", required=True, help="One per folder (or one for all)."
    )
    parser.add_argument(
        "--gap", type=float, default=0.002, help="Depth below the fingertips that is a gap, m."
    )
    parser.add_argument(
        "--margin", type=float, default=0.003, help="Cup height above the support plane, m."
    )
    parser.add_argument(
        "--policies", default=",".join(POLICIES), help="Comma-separated labels of POLICIES."
    )
    parser.add_argument("--figures", action="store_true")
    parser.add_argument(
        "--unchecked",
        action="store_true",
        help="Turn the samplers' measured-support checks off (the behaviour before issue 23).",
    )
    parser.add_argument(
        "--variants",
        action="store_true",
        help="Also check each image mirrored left-right, up-down and rotated 180 degrees.",
    )
    parser.add_argument("--out", type=Path, default=Path("real-image-checks"))
    args = parser.parse_args()

    import dexnet.policy as P
    from dexnet.geometry import CameraIntrinsics
    from dexnet.render.image_files import read_image

    labels = [p.strip() for p in args.policies.split(",") if p.strip()]
    intrinsics = (
        args.intrinsics * len(args.folders) if len(args.intrinsics) == 1 else args.intrinsics
    )
    args.out.mkdir(parents=True, exist_ok=True)
    policies = {}
    for label in labels:
        name, options = POLICIES[label]
        if args.unchecked and name != "composite":  # the samplers before issue 23's checks
            kind = options.get("kind", "parallel_jaw")
            options = {**options, "sampler": UNCHECKED[kind]}
        policies[label] = P.load(name, **options)
    records = []
    for folder, intr_path in zip(args.folders, intrinsics, strict=True):
        sensor = CameraIntrinsics.load(intr_path)
        for image_name, depth_path, mask_path in images(folder):
            depth_image, mask_image = read_image(depth_path), read_image(mask_path)
            for name, depth, mask, intr in variants(
                image_name, depth_image, mask_image, sensor, args.variants
            ):
                records += check_image(name, depth, mask, intr, policies, args)
    (args.out / "real_images.json").write_text(json.dumps(records, indent=2))
    print(f"{'policy':22s} {'pass':>9s}  failures")
    for label in labels:
        mine = [r for r in records if r["policy"] == label]
        passed = sum(r["ok"] for r in mine)
        failures = "; ".join(f"{r['image']}: {r['reason']}" for r in mine if not r["ok"])
        rate = 100 * passed / max(len(mine), 1)
        print(f"{label:22s} {passed:>3d}/{len(mine):<3d} {rate:5.1f} %  {failures}")
    print(f"wrote {args.out / 'real_images.json'}")


if __name__ == "__main__":
    main()
