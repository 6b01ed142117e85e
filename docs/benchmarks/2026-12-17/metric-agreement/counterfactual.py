"""Re-score the recorded suction grasps with the analytic ring limits of the simulated cup.

    python docs/benchmarks/2026-12-17/metric-agreement/counterfactual.py

The κ = 10 run (``suction-kappa10/``) scored WR and RWR with the defaults of the time,
V = 250 N (thesis 7.7.1) and κ = 10 (our deviation from the thesis's 0.005), so the ring
resists tangent torques up to
π r κ / √2 = 0.17 N·m. The simulated lip peels at M = (ΔP·A - m g)·r/2 = (8.8 N - 2.45 N) ×
7.5 mm / 2 = 0.024 N·m (``SuctionCupPhysics``), i.e. κ = 0.024 · √2 / (π r) = 1.44, and its
holding force is ΔP·A = 8.8 N. Both values come from the physics parameters, not from fitting
these grasps. Each scene is rebuilt exactly as in the run (same seed, settled pose) for the
gravity direction; the κ = 10 cup must reproduce the recorded WR, which is checked.

Since commit 9830fd0 the default ``SuctionGripper()`` is the simulated cup
(``dexnet.grippers.suction.ring_limits``: V = 8.836 N, κ = 1.437), so the κ = 10 cup is
spelled out here (every cup gives both V and κ); the run with the new defaults is ``suction/``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from dexnet.bench.metric_agreement import (
    MetricAgreementConfig,
    _setup_scene,
    spearman,
    suction_metric_values,
)
from dexnet.grasps import SuctionGrasp
from dexnet.grippers import SuctionGripper
from dexnet.metrics import average_precision

HERE = Path(__file__).parent
CUPS = {
    "V = 250 N, κ = 10 (the run)": SuctionGripper(vacuum_force=250.0, material_limit=10.0),
    "V = 8.8 N, κ = 10": SuctionGripper(vacuum_force=8.8, material_limit=10.0),
    "V = 250 N, κ = 1.44": SuctionGripper(vacuum_force=250.0, material_limit=1.44),
    "V = 8.8 N, κ = 1.44 (the simulated cup)": SuctionGripper(
        vacuum_force=8.8, material_limit=1.44
    ),
}
METRICS = ("wrench_resistance", "robust_wrench_resistance")


def main() -> None:
    """Print AP and Spearman ρ of WR and RWR for each cup on the recorded grasps."""
    config = MetricAgreementConfig(gripper="suction", grasps=400)
    lines = (HERE / "suction-kappa10" / "grasps.jsonl").read_text().splitlines()
    records = [r for r in map(json.loads, lines) if not r.get("empty")][: config.grasps]
    scores = {name: {m: [] for m in METRICS} for name in CUPS}
    cache: dict = {}
    for s in sorted({r["scene"] for r in records}):
        scene = [r for r in records if r["scene"] == s]
        _, obj, _, _, T_world_obj, _ = _setup_scene(config, cache, s)
        down = T_world_obj[:3, :3].T @ np.array([0.0, 0.0, -1.0])
        grasps = [SuctionGrasp(np.array(r["point"]), np.array(r["approach"])) for r in scene]
        for name, cup in CUPS.items():
            rng = np.random.default_rng(s)
            values = suction_metric_values(obj, cup, grasps, down, rng)
            for m in METRICS:
                scores[name][m].extend(values[m])
    labels = np.array([r["physics_success"] for r in records])
    recorded = np.array([r["wrench_resistance"] for r in records])
    assert np.array_equal(recorded, scores["V = 250 N, κ = 10 (the run)"]["wrench_resistance"])
    print(f"{len(records)} grasps, {int(labels.sum())} held in physics")
    print("| analytic cup | metric | AP % | Spearman ρ | predicted success % |")
    print("|---|---|---|---|---|")
    for name in CUPS:
        for m in METRICS:
            s = np.array(scores[name][m])
            print(
                f"| {name} | {m} | {100 * average_precision(labels, s):.0f} "
                f"| {spearman(labels, s):.2f} | {100 * np.mean(s >= 0.5):.0f} |"
            )


if __name__ == "__main__":
    main()
