"""EBCS-2D sample complexity and run time (thesis Fig. 6.6), and the cage gallery (Fig. 6.5).

For each part/gripper case and each sample count s, synthesizes cages under one push
direction (the gripper's approach, +y) and records the best certified escape energy û* and
the time per stage. Prints û*(s) / û*(s_max) averaged over trials (Fig. 6.6 left) and the
mean seconds per stage (Fig. 6.6 right), and writes ``caging.json`` and ``caging.png``.
With ``--gallery``, also runs the thesis's sweep (5 push directions over ±45°, s = 200,000)
per case and draws the best cages (``gallery.png``) and one persistence diagram.

    python benchmarks/caging.py --out docs/benchmarks/2026-12-18/caging --trials 2 --gallery
    python benchmarks/caging.py --sizes 2000 4000 --trials 1 --cases 2   # smoke test
"""

from __future__ import annotations

import argparse
import json
import math
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

SIZES = (12_500, 25_000, 50_000, 100_000, 200_000, 400_000)


def cases():
    """(label, part name, gripper builder name, size): the benchmark's part/gripper cases."""
    return [
        ("A tee / jaws 20 mm", "tee", "parallel-jaw", 0.020),
        ("B l-bracket / jaws 30 mm", "l-bracket", "parallel-jaw", 0.030),
        ("C cross / jaws 20 mm", "cross", "parallel-jaw", 0.020),
        ("D hook / zymark 30 mm", "hook", "zymark", 0.030),
        ("E square / cup (exact 20 mm)", "square", "cup", 0.030),
        ("F cross / zymark 30 mm", "cross", "zymark", 0.030),
        ("G mug silhouette / jaws 80 mm", "object:pybullet/mug", "parallel-jaw", 0.080),
    ]


def _build(part_name, gripper_name, size):
    from dexnet.caging import GRIPPERS, u_cup
    from dexnet.caging.parts import named_part

    if gripper_name == "cup":  # 20 mm walls: under a push along +y the exact answer is 20 mm
        return named_part(part_name), u_cup(size, 0.02)
    return named_part(part_name), GRIPPERS[gripper_name][0](size)


def run_one(job):
    """One synthesis: ``(case index, s, trial) -> record``."""
    from dexnet.caging import push, synthesize
    from dexnet.caging.verify import grid_escape_energy

    index, samples, trial = job
    label, part_name, gripper_name, size = cases()[index]
    part, gripper = _build(part_name, gripper_name, size)
    start = time.perf_counter()
    result = synthesize(
        part,
        gripper,
        push(math.pi / 2),
        samples=samples,
        rng=np.random.default_rng(1000 * trial + index),
    )
    best = result.cages[0] if result.cages else None
    judged = None
    if best is not None:  # the independent judge: a grid search for a cheaper escape
        grid = grid_escape_energy(part.polygon, list(gripper.polygons), best.pose, best.potential)
        judged = {"energy": grid.energy, "resolution": grid.resolution}
    return {
        "case": label,
        "samples": samples,
        "trial": trial,
        "energy": (best.energy if best else 0.0),
        "pose": best.pose.tolist() if best else None,
        "seconds": result.seconds,
        "total_seconds": time.perf_counter() - start,
        "drawn": result.drawn[0],
        "judge": judged,
        "violation": bool(judged and best.energy > judged["energy"] + 2 * judged["resolution"]),
    }


def gallery(out: Path, selected):
    """Thesis sweep at s = 200,000 per case: best cages and one persistence diagram."""
    import matplotlib

    from dexnet.caging import push_directions, synthesize
    from dexnet.viz.caging import plot_cages, plot_persistence

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from dexnet.viz.caging import draw_cage

    fig, axes = plt.subplots(2, 4, figsize=(12.8, 6.8))
    summary = []
    for ax, index in zip(axes.ravel(), selected, strict=False):
        label, part_name, gripper_name, size = cases()[index]
        part, gripper = _build(part_name, gripper_name, size)
        result = synthesize(part, gripper, push_directions(), samples=200_000)
        if result.cages:
            draw_cage(ax, part, gripper, result.cages[0])
        ax.set_xlabel(label, fontsize=8)
        summary.append(
            {
                "case": label,
                "cages": [c.describe() for c in result.cages[:5]],
                "seconds": result.seconds,
            }
        )
        if index == selected[0]:
            plot_cages(result, out / "gallery-case-a.png")
            best = result.best()
            k = result.potentials.index(best.potential) if best else 0
            chosen = [
                (c.birth_level, c.escape_level)
                for c in result.cages
                if c.potential is result.potentials[k]
            ]
            plot_persistence(
                result.diagrams[(0, k)], out / "persistence.png", threshold=0.002, selected=chosen
            )
        print(
            f"gallery {label}: "
            + ", ".join(
                f"{c.energy * 1000:.1f} mm @ {math.degrees(c.potential.angle):.0f}°"
                for c in result.cages[:3]
            ),
            flush=True,
        )
    fig.suptitle(
        "EBCS-2D, s = 200,000, 5 push directions over ±45°: best cage per case (mm)", fontsize=9
    )
    fig.tight_layout()
    fig.savefig(out / "gallery.png", dpi=130)
    (out / "gallery.json").write_text(json.dumps(summary, indent=2))


def plot(records, out: Path, sizes):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = sorted({r["case"] for r in records})
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    top = max(sizes)
    for label in labels:
        mine = [r for r in records if r["case"] == label]
        reference = np.mean([r["energy"] for r in mine if r["samples"] == top])
        if reference <= 0:
            continue
        ratios = [
            np.mean([r["energy"] for r in mine if r["samples"] == s]) / reference for s in sizes
        ]
        left.plot(sizes, ratios, marker="o", label=label)
    left.axhline(0.95, color="gray", ls=":", lw=0.8)
    left.set_xscale("log")
    left.set_xticks(sizes, [f"{s / 1000:g}k" for s in sizes])
    left.minorticks_off()
    left.set_xlabel("pose samples in collision s")
    left.set_ylabel(f"û*(s) / û*({top:,})")
    left.legend(fontsize=7)
    stages = ["sampling", "alpha", "persistence", "pruning"]
    bottom = np.zeros(len(sizes))
    for stage in stages:
        values = np.array(
            [np.mean([r["seconds"][stage] for r in records if r["samples"] == s]) for s in sizes]
        )
        right.bar([f"{s / 1000:g}k" for s in sizes], values, bottom=bottom, label=stage)
        bottom += values
    right.set_xlabel("pose samples in collision s")
    right.set_ylabel("seconds per push direction (mean over cases)")
    right.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "caging.png", dpi=130)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    parser.add_argument("--trials", type=int, default=2)
    parser.add_argument("--cases", type=int, default=len(cases()))
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--gallery", action="store_true")
    parser.add_argument("--out", type=Path, default=Path("caging-benchmark"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    jobs = [
        (i, s, t)
        for s in sorted(args.sizes, reverse=True)
        for i in range(args.cases)
        for t in range(args.trials)
    ]
    records = []
    with ProcessPoolExecutor(args.workers) as pool:
        for record in pool.map(run_one, jobs):
            records.append(record)
            print(
                f"{record['case']:28s} s={record['samples']:>7,} trial {record['trial']}: "
                f"û* = {record['energy'] * 1000:6.2f} mm in {record['total_seconds']:5.1f} s"
                + (
                    f" (grid judge {record['judge']['energy'] * 1000:.2f} mm)"
                    if record["judge"]
                    else ""
                ),
                flush=True,
            )
    (args.out / "caging.json").write_text(json.dumps(records, indent=2, default=str))
    violations = sum(r["violation"] for r in records)
    judged = sum(r["judge"] is not None for r in records)
    print(
        f"\ngrid judge: {violations} violations in {judged} best cages (û > grid escape + 2 cells)"
    )
    top = max(args.sizes)
    print(f"\nû*(s) / û*({top:,}), mean over {args.trials} trials")
    print("case".ljust(28) + "".join(f"{s:>10,}" for s in args.sizes))
    for i in range(args.cases):
        label = cases()[i][0]
        mine = [r for r in records if r["case"] == label]
        reference = np.mean([r["energy"] for r in mine if r["samples"] == top])
        cells = [np.mean([r["energy"] for r in mine if r["samples"] == s]) for s in args.sizes]
        print(
            label.ljust(28)
            + "".join(f"{(c / reference if reference > 0 else float('nan')):>10.2f}" for c in cells)
            + f"   (û* at {top:,}: {reference * 1000:.2f} mm)"
        )
    print("\nmean seconds per stage")
    for s in args.sizes:
        mine = [r for r in records if r["samples"] == s]
        stages = {k: np.mean([r["seconds"][k] for r in mine]) for k in mine[0]["seconds"]}
        print(
            f"s={s:>7,}: "
            + ", ".join(f"{k} {v:.2f}" for k, v in stages.items())
            + f"; total {sum(stages.values()):.1f} s"
        )
    plot(records, args.out, sorted(args.sizes))
    if args.gallery:
        gallery(args.out, list(range(min(8, args.cases))))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
