"""Do heap labels and GQ-CNNs predict the physics? Image candidates executed from one state.

The heap datasets label each image candidate with full state (`dexnet.bench.heap_judge`:
one object, collision-free, seal, robust quality); the bin benchmark judges by simulated
forces. This measures how well each predicts the other on heaps of *training* objects (the
dataset's own distribution, no test object is touched): for each sampled heap state, a
stratified sample of candidates per gripper (half labelled positive where there are
enough) is executed in physics from the same snapshot, and the label, the judge's robust
quality and the models' predictions are scored against the physics outcome (precision of
the positive labels, average precision of each score).

    python benchmarks/heap_label_physics.py --heaps 4 --steps 2 --per-gripper 30

Prints a table and writes ``--out`` (JSON) with every trial.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np


def _ap(scores: np.ndarray, outcomes: np.ndarray) -> float:
    from sklearn.metrics import average_precision_score

    if outcomes.min() == outcomes.max():
        return float("nan")
    return float(average_precision_score(outcomes, scores))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--heaps", type=int, default=3)
    parser.add_argument("--num-objects", type=int, default=15)
    parser.add_argument("--steps", type=int, default=2, help="Heap states per heap.")
    parser.add_argument("--per-gripper", type=int, default=30, help="Trials per gripper per state.")
    parser.add_argument(
        "--seed", type=int, default=1000, help="Episodes seed (not the dataset's 0)."
    )
    parser.add_argument(
        "--models", nargs="*", default=None, help="Model dirs to score (default: shipped)."
    )
    parser.add_argument("--urdf-pool", type=int, default=None,
                        help="random_urdfs below this only, as a dataset's pool (default: all "
                        "800, what the recorded runs used).")  # fmt: skip
    parser.add_argument("--backend", default="raycast")
    parser.add_argument("--out", type=Path, default=Path("heap_label_physics.json"))
    parser.add_argument("--summarize", type=Path, help="Only print the table of saved trials.")
    args = parser.parse_args()
    if args.summarize is not None:
        print(summarize(json.loads(args.summarize.read_text())))
        return

    from dexnet import learn, render
    from dexnet.bench.bin import Planned, execute_attempt
    from dexnet.bench.judge import judge_physics
    from dexnet.bench.settings import bench_sim
    from dexnet.data.seeding import derive_rng
    from dexnet.rollouts.heap_dataset import HeapDatasetConfig, _label_step, load_heap_objects
    from dexnet.shipped_models import default_model_path
    from dexnet.sim import PhysicsWorld, drop_heap
    from dexnet.sim.config import TrialConfig

    roles = {
        "parallel_jaw": ["parallel_jaw", "heap_parallel_jaw"],
        "suction": ["suction", "heap_suction"],
    }
    models = {}
    for gripper, names in roles.items():
        for role in names:
            path = default_model_path(role)
            if path is not None:
                models[(gripper, path.name)] = learn.load_model(path)
    config = HeapDatasetConfig(
        num_objects=args.num_objects,
        backend=args.backend,
        supervisor_mixing=0,
        seed=args.seed,
        urdf_pool=args.urdf_pool,
    )
    trials = []
    start = time.perf_counter()
    for heap in range(args.heaps):
        rng = derive_rng(args.seed, "label-physics", heap)
        world = PhysicsWorld(config=bench_sim(trial=TrialConfig(jaw_shake=False)), bin=True)
        drop_heap(load_heap_objects(config, rng), rng, world=world)
        camera = render.sample_cameras(rng, 1, config.camera)[0]
        for step in range(args.steps):
            if not world.keys:
                break
            srng = derive_rng(args.seed, "label-physics", heap, step)
            rows, plans, supervisor, _, _ = _label_step(world, camera, config, srng, heap, step)
            snapshot = world.snapshot()
            for gripper in ("parallel_jaw", "suction"):
                mine = [p for p in plans if p.kind == gripper]
                block = rows[gripper]
                if block is None or not mine:
                    continue
                labels = block["labels"][: len(mine)]
                pos, neg = np.flatnonzero(labels == 1), np.flatnonzero(labels == 0)
                k = min(len(pos), args.per_gripper // 2)
                chosen = list(srng.choice(pos, k, replace=False)) + list(
                    srng.choice(neg, min(len(neg), args.per_gripper - k), replace=False)
                )
                n = len(mine)
                inputs = [block["depth_images"][:n], block["grasp_depths"][:n]]
                if gripper == "suction":
                    inputs.append(block["approach_angles"][:n])
                predictions = {
                    name: model.predict(*inputs)
                    for (g, name), model in models.items()
                    if g == gripper
                }
                for i in chosen:
                    world.restore(snapshot)
                    outcome = judge_physics(world, mine[int(i)], camera.T_world_camera)
                    trials.append(
                        {
                            "heap": heap,
                            "step": step,
                            "gripper": gripper,
                            "label": int(labels[i]),
                            "metric": float(block["metrics"][i]),
                            "physics": bool(outcome.success),
                            "outcome": outcome.outcome,
                            **{f"model:{n}": float(p[i]) for n, p in predictions.items()},
                        }
                    )
            world.restore(snapshot)
            record = execute_attempt(
                world, camera, Planned(supervisor.plan, "", supervisor.key), srng
            )
            print(
                f"heap {heap} step {step}: {len(trials)} trials, supervisor "
                f"{'held' if record['success'] else record['outcome']} "
                f"({time.perf_counter() - start:.0f} s)",
                flush=True,
            )
    args.out.write_text(json.dumps(trials, indent=1))
    print(f"\n{len(trials)} trials in {time.perf_counter() - start:.0f} s → {args.out}")
    print(summarize(trials))


def summarize(trials: list[dict]) -> str:
    """The markdown table of the trials: label precision and each score's AP against physics.

    A score that is NaN (the judge's quality of a grasp that touched nothing) ranks lowest.
    """
    names = sorted({k[6:] for r in trials for k in r if k.startswith("model:")})
    lines = [
        "| gripper | trials | physics success | P(physics \\| label 1) | P(physics \\| label 0) "
        "| AP label | AP robust quality | " + " | ".join(f"AP {n}" for n in names) + " |",
        "|---|---|---|---|---|---|---|" + "---|" * len(names),
    ]
    for gripper in ("parallel_jaw", "suction"):
        t = [r for r in trials if r["gripper"] == gripper]
        if not t:
            continue
        phys = np.array([r["physics"] for r in t], dtype=int)
        lab = np.array([r["label"] for r in t])
        cells = [
            f"{np.mean(phys[lab == v]):.2f} ({np.sum(lab == v)})" if np.any(lab == v) else "–"
            for v in (1, 0)
        ]
        scores = [lab, [r["metric"] for r in t]]
        scores += [[r.get(f"model:{n}", np.nan) for r in t] for n in names]
        aps = []
        for i, score in enumerate(scores):
            score = np.asarray(score, dtype=float)
            if i >= 2 and np.isnan(score).all():  # another gripper's model
                aps.append(float("nan"))
                continue
            aps.append(_ap(np.nan_to_num(score, nan=-1.0), phys))
        lines.append(
            f"| {gripper} | {len(t)} | {phys.mean():.2f} | {cells[0]} | {cells[1]} | "
            + " | ".join("–" if np.isnan(a) else f"{a:.2f}" for a in aps)
            + " |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    main()
