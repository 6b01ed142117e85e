"""Label every grasp a policy executed in the bin benchmark with the full-state heap judge.

The heap models rank random image candidates well against physics
(``benchmarks/heap_label_physics.py``), yet the closed loop fails often. This probe asks
which of two things the failures are: grasps the heap labels already call bad (the network
chose a negative: a model error) or grasps the labels call good that the physics drops (a
label/physics gap). It re-runs the benchmark's episodes of one policy exactly (the same
heaps and per-attempt generators; every replayed record is checked against
``episodes.jsonl``), and before each attempt is executed labels its plan with
:class:`dexnet.bench.heap_judge.HeapJudge` (its own generator, so the run is unchanged).

    python benchmarks/heap_pick_labels.py --bench docs/benchmarks/<date>/heaps/bin-20 \
        --policy dexnet-4.0-pj --num-objects 20 --episodes 5 [--source mixed] [--out FILE]
    python benchmarks/heap_pick_labels.py --summarize FILE

Prints the table label × physics outcome and the judge's reasons for the failures. With
``--compare N`` it also labels, in each state, N candidates of the heap datasets' own
sampler scored by the policy's network: does the network's argmax over in-distribution
candidates find label-1 grasps more often than the policy's (CEM) pick?
"""

from __future__ import annotations

import argparse
import collections
import json
import time
from pathlib import Path

import numpy as np

from dexnet.bench.bin import EPISODES_FILE, BinBenchConfig, build_heap, run_attempt, start_episode
from dexnet.bench.heap_judge import HeapJudge
from dexnet.bench.policies import resolve_policies
from dexnet.bench.records import load_records
from dexnet.data.seeding import derive_rng


def alternatives(bp, planned, camera, judge, rng, count: int) -> dict:
    """Labels of ``count`` candidates of the heap datasets' sampler on the same image.

    Scored by the policy's own network: the labels' base rate, the label of the network's
    argmax over them (a ranking policy on the datasets' candidate distribution) and the
    mean label of its top 5, against the CEM pick.
    """
    from dexnet.bench.judge import BenchPlan
    from dexnet.policy import Observation
    from dexnet.policy.candidates import grasp_poses
    from dexnet.policy.config import AntipodalSamplerConfig, SuctionSamplerConfig
    from dexnet.policy.image_samplers import antipodal_candidates, suction_candidates

    if planned.depth is None:
        return {}
    intr = camera.intrinsics
    observation = Observation.create(planned.depth, intr, planned.mask, camera.T_world_camera)
    quality = bp.policy.quality
    g = judge.world.parallel_jaw
    if quality.gripper == "suction":
        candidates = suction_candidates(observation, SuctionSamplerConfig(), rng, num_grasps=count)
        plans = [BenchPlan("suction", T, None) for T in grasp_poses(candidates, intr)]
    else:
        candidates = antipodal_candidates(observation, g.max_width, AntipodalSamplerConfig(),
                                          rng, num_grasps=count, gripper=g)  # fmt: skip
        plans = [BenchPlan("parallel_jaw", T, None, g.max_width)
                 for T in grasp_poses(candidates, intr)]  # fmt: skip
    if not plans:
        return {"candidates": 0}
    q = np.asarray(quality.score(observation, candidates), dtype=np.float64)
    labels = np.array([v.success for v in judge.judge_many(plans, rng)], dtype=float)
    order = np.argsort(-q, kind="stable")
    return {"candidates": len(plans), "base_rate": float(labels.mean()),
            "argmax_label": bool(labels[order[0]]), "argmax_q": float(q[order[0]]),
            "top5_label": float(labels[order[:5]].mean()),
            "any_positive": bool(labels.any())}  # fmt: skip


def label_episode(
    config: BinBenchConfig, bp, episode: int, stored: dict, compare: int = 0
) -> list[dict]:
    """Re-run one stored episode, labelling each plan before it is executed.

    The attempts run as in the benchmark (:func:`dexnet.bench.bin.run_attempt`: a memory
    policy's masks and pushes included); each plan is labelled on the heap it was made on.
    """
    world, camera, snapshot = build_heap(config, episode)
    world.restore(snapshot)
    start_episode(bp)
    rows = []
    for k, want in enumerate(stored["attempts"]):
        seen: dict = {}

        def label(planned, k=k, seen=seen) -> None:
            judge = HeapJudge(world, camera.T_world_camera)
            seen["verdict"] = judge.judge(
                planned.plan, derive_rng(config.seed, "pick-labels", episode, k)
            )
            if compare:
                arng = derive_rng(config.seed, "pick-labels-alternatives", episode, k)
                seen["extra"] = alternatives(bp, planned, camera, judge, arng, compare)

        got = run_attempt(world, camera, bp, config, episode, k, before_execute=label)
        if got["success"] != want["success"] or got["outcome"] != want["outcome"]:
            raise SystemExit(
                f"episode {episode} attempt {k}: the replay gave {got['outcome']}, the "
                f"benchmark {want['outcome']}: not the same run (settings or code changed)"
            )
        verdict = seen["verdict"]
        rows.append({
            "episode": episode, "attempt": k, "gripper": got["gripper"], "q": got["q"],
            "declined": got["declined"], "success": got["success"], "outcome": got["outcome"],
            "label": bool(verdict.success), "label_reason": verdict.reason,
            "label_object": verdict.target, "robust_value": verdict.quality,
            **seen.get("extra", {}),
        })  # fmt: skip
    return rows


def summarize(rows: list[dict]) -> str:
    """Markdown: label × physics per gripper, and the label reasons of failed picks."""
    lines = ["| gripper | attempts | label 1, held | label 1, failed | label 0, held | "
             "label 0, failed | physics success | P(held \\| label 1) |",
             "|---|---|---|---|---|---|---|---|"]  # fmt: skip
    executed = [r for r in rows if not r["declined"]]
    for gripper in sorted({r["gripper"] for r in executed}):
        mine = [r for r in executed if r["gripper"] == gripper]
        cell = collections.Counter((r["label"], r["success"]) for r in mine)
        pos = cell[True, True] + cell[True, False]
        lines.append(
            f"| {gripper} | {len(mine)} | {cell[True, True]} | {cell[True, False]} | "
            f"{cell[False, True]} | {cell[False, False]} | "
            f"{sum(r['success'] for r in mine) / len(mine):.2f} | "
            f"{cell[True, True] / pos if pos else float('nan'):.2f} |"
        )
    failed = collections.Counter(
        (r["gripper"], r["label_reason"], r["outcome"]) for r in executed if not r["success"]
    )
    lines += [
        "",
        "| gripper | label reason | physics outcome | failed picks |",
        "|---|---|---|---|",
    ]
    lines += [f"| {g} | {why} | {out} | {n} |" for (g, why, out), n in failed.most_common()]
    compared = [r for r in executed if r.get("candidates")]
    if compared:
        lines += ["", "Label-1 rate of the pick, per way of choosing it, on the same states:", "",
                  "| states | CEM pick | argmax over the sampler's candidates | their top 5 | "
                  "a random candidate (base rate) | states with any positive |",
                  "|---|---|---|---|---|---|"]  # fmt: skip
        mean = lambda key: float(np.mean([float(r[key]) for r in compared]))  # noqa: E731
        lines.append(f"| {len(compared)} | {mean('label'):.2f} | {mean('argmax_label'):.2f} | "
                     f"{mean('top5_label'):.2f} | {mean('base_rate'):.2f} | "
                     f"{mean('any_positive'):.2f} |")  # fmt: skip
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bench", type=Path)
    parser.add_argument("--policy")
    parser.add_argument("--num-objects", type=int)
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--source", default="mixed")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("pick_labels.json"))
    parser.add_argument("--summarize", type=Path, help="Print the tables of a finished run.")
    parser.add_argument("--compare", type=int, default=0, metavar="N",
                        help="Label N dataset-sampler candidates per state too.")  # fmt: skip
    args = parser.parse_args()
    if args.summarize:
        print(summarize(json.loads(args.summarize.read_text())["rows"]))
        return
    if not (args.bench and args.policy and args.num_objects):
        parser.error("--bench, --policy and --num-objects are required (or --summarize)")
    config = BinBenchConfig(episodes=args.episodes, num_objects=args.num_objects,
                            source=args.source, seed=args.seed)  # fmt: skip
    (bp,), _ = resolve_policies([args.policy])
    fingerprint = config.fingerprint(bp.identity)
    stored = {r["episode"]: r for r in load_records(args.bench / EPISODES_FILE)
              if r["policy"] == bp.name and r["fingerprint"] == fingerprint}  # fmt: skip
    missing = [e for e in range(args.episodes) if e not in stored]
    if missing:
        raise SystemExit(f"{args.bench}: no records of {bp.name} with these settings for "
                         f"episodes {missing} (fingerprint {fingerprint})")  # fmt: skip
    start = time.perf_counter()
    rows = []
    for episode in range(args.episodes):
        rows += label_episode(config, bp, episode, stored[episode], args.compare)
        print(f"  episode {episode}: {len(rows)} attempts, {time.perf_counter() - start:.0f} s",
              flush=True)  # fmt: skip
    result = {"bench": str(args.bench), "policy": bp.name, "num_objects": args.num_objects,
              "rows": rows}  # fmt: skip
    args.out.write_text(json.dumps(result, indent=1))
    print(summarize(rows))


if __name__ == "__main__":
    main()
