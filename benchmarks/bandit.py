"""Dex-Net 1.0 bandit costs, side by side: rewards and one bandit iteration.

Force-closure rewards by the line test against the 6-D hull, and one bandit iteration
(uniform, Thompson, correlated Thompson) for K candidate grasps.

    python benchmarks/bandit.py [--object builtin/box-01] [--arms 250] [--samples 40]

The thesis (3.5.1): 16 ms per iteration for uniform allocation, 17 ms for Thompson sampling,
22 ms for Dex-Net 1.0 (rewards included); issue 18 asks ≤ 1 ms for the bandit's own work.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import dexnet.objects
from dexnet.grippers import ParallelJawGripper
from dexnet.mab import (
    BetaBelief,
    CorrelatedBandit,
    ForceClosureArms,
    KernelBandwidths,
    grasp_features,
    grasp_kernel,
    run_bandit,
    uncertainty_config,
)
from dexnet.quality import robust
from dexnet.quality.two_contact import antipodal_force_closure
from dexnet.sampling import antipodal_grasps


def _seconds(fn, repeat: int = 3) -> float:
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--object", default="builtin/box-01")
    parser.add_argument("--arms", type=int, default=250)
    parser.add_argument("--samples", type=int, default=40, help="Draws per arm for the FC timing.")
    parser.add_argument("--iterations", type=int, default=2000)
    args = parser.parse_args()
    obj = dexnet.objects.load(args.object)
    gripper = ParallelJawGripper.yumi()
    grasps = antipodal_grasps(obj, gripper, args.arms, rng=np.random.default_rng(0))
    K = len(grasps)
    config = uncertainty_config(num_samples=args.samples)
    draws = K * args.samples
    hull = _seconds(
        lambda: robust("force_closure", obj, grasps, gripper, config, np.random.default_rng(1)), 1
    )
    line = _seconds(
        lambda: robust(
            antipodal_force_closure, obj, grasps, gripper, config, np.random.default_rng(1)
        )
    )
    print(f"{args.object}: {K} candidates, {draws} perturbed draws (jaws closed + force closure)")
    print(f"  hull force closure   {hull / draws * 1e6:8.1f} µs per draw")
    print(f"  line-test + band     {line / draws * 1e6:8.1f} µs per draw   ({hull / line:.1f}x)")
    features = grasp_features(obj, grasps, gripper)
    kernel = grasp_kernel(features, features, KernelBandwidths())
    rewards = np.random.default_rng(2).random((K, args.iterations)) < 0.4

    def loop(rule, correlated):
        streams = [list(r) for r in rewards]
        bandit = CorrelatedBandit(BetaBelief.uniform(K), kernel if correlated else None)
        return lambda: run_bandit(
            bandit, lambda a: streams[a].pop(), args.iterations, np.random.default_rng(3), rule
        )

    print(f"bandit work per iteration, K = {K} (selection, update, 75 % lower bound):")
    methods = (
        ("uniform allocation", "uniform", False),
        ("Thompson sampling", "thompson", False),
        ("correlated Thompson (Dex-Net 1.0)", "thompson", True),
    )
    for name, rule, correlated in methods:
        seconds = _seconds(loop(rule, correlated), 1)
        print(f"  {name:34s} {seconds / args.iterations * 1e3:6.3f} ms")
    arms = ForceClosureArms(obj, grasps, gripper, np.random.default_rng(4))
    bandit = CorrelatedBandit(BetaBelief.uniform(K), kernel)
    seconds = _seconds(
        lambda: run_bandit(bandit, arms.pull, args.iterations, np.random.default_rng(5)), 1
    )
    label = f"with live rewards (blocks of {arms.block})"
    print(f"  {label:34s} {seconds / args.iterations * 1e3:6.3f} ms")


if __name__ == "__main__":
    main()
