"""Benchmarks of grasp policies: single-object tabletop and bin picking (thesis 4.4, 5.3, 7.7).

>>> result = dexnet.bench.run_tabletop("out/", TabletopConfig(trials=10), ["random", "igq"])
>>> result.summary        # one row per policy: success rates, Wilson CI, precision, AP, ...

Every planned grasp is judged twice on the true object: analytically (robust quality,
:mod:`dexnet.bench.judge`) and in physics (:mod:`dexnet.sim`). A full-state oracle
(:mod:`dexnet.bench.oracle`; in a bin :mod:`dexnet.bench.heap_oracle`) bounds what a policy
can reach.
"""

from __future__ import annotations

from dexnet.bench.heap_oracle import plan_heap_oracle
from dexnet.bench.judge import (
    FC_THRESHOLD,
    RWR_THRESHOLD,
    AnalyticVerdict,
    BenchPlan,
    judge_analytic,
    judge_physics,
)
from dexnet.bench.metrics import SUMMARY_COLUMNS, average_precision, summarize, wilson_interval
from dexnet.bench.oracle import plan_oracle
from dexnet.bench.policies import BENCH_POLICIES, BenchPolicy, resolve_policies
from dexnet.bench.records import RecordLog, load_records
from dexnet.bench.tabletop import TabletopConfig, TabletopResult, run_tabletop

__all__ = [
    "BENCH_POLICIES",
    "FC_THRESHOLD",
    "RWR_THRESHOLD",
    "SUMMARY_COLUMNS",
    "AnalyticVerdict",
    "BenchPlan",
    "BenchPolicy",
    "RecordLog",
    "TabletopConfig",
    "TabletopResult",
    "average_precision",
    "judge_analytic",
    "judge_physics",
    "load_records",
    "plan_heap_oracle",
    "plan_oracle",
    "resolve_policies",
    "run_tabletop",
    "summarize",
    "wilson_interval",
]
