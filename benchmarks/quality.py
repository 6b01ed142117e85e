"""Parallel-jaw grasp analysis speed: per-stage timings and ratios against the original method.

Measured side by side in one run on the same grasps:
- Ferrari-Canny per grasp: dexnet (qhull facet equations) vs the original Dex-Net algorithm
  (qhull + one min-norm QP per facet, solved with cvxopt as the original did);
- wrench resistance per grasp: dexnet (NNLS / SOCP) vs the original QP in cvxopt;
- robust Ferrari-Canny, 25 samples per grasp, batched, with its stages (closing, metric);
- antipodal sampling of 100 grasps per object;
- suction: seal + wrench resistance per grasp (batched) vs a per-grasp loop with the
  constrained QP in cvxopt, and robust wrench resistance with 25 samples per grasp.

    python benchmarks/quality.py [--objects builtin/union-01 builtin/box-01 ...] [--reference 20]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import dexnet
from dexnet.contacts import wrench_basis
from dexnet.contacts.suction_ring import grasp_map, ring_constraints
from dexnet.grippers import ParallelJawGripper, SuctionGripper
from dexnet.quality import close_grasps, ferrari_canny, gravity_wrench, robust, wrench_resistance
from dexnet.quality.suction import resist_with_ring, robust_suction, seal_grasps
from dexnet.sampling import antipodal_grasps, suction_grasps

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "quality"))
from reference import cvxopt_bounded_nnls, reference_epsilon

DEFAULT_OBJECTS = [
    "builtin/box-01",
    "builtin/cylinder-00",
    "builtin/union-01",
    "builtin/blob-03",
    "builtin/revolve-05",
]


def _timed(func, *args, **kwargs):
    start = time.perf_counter()
    out = func(*args, **kwargs)
    return out, time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", nargs="+", default=DEFAULT_OBJECTS)
    parser.add_argument("--grasps", type=int, default=100)
    parser.add_argument("--reference", type=int, default=10, help="grasps for the slow methods")
    args = parser.parse_args()
    gripper = ParallelJawGripper.yumi()
    rng = np.random.default_rng(0)
    totals = {k: 0.0 for k in ("sample", "fc", "fc_ref", "wr", "wr_ref", "robust")}
    counts = {k: 0 for k in totals}
    print(
        f"{'object':22s} {'sample ms/obj':>13s} {'FC ms':>7s} {'orig FC ms':>10s} "
        f"{'WR ms':>7s} {'orig WR ms':>10s} {'robust ms':>9s}"
    )
    for key in args.objects:
        obj = dexnet.objects.load(key)
        grasps, t_sample = _timed(
            lambda obj=obj: antipodal_grasps(obj, gripper, args.grasps, rng=rng)
        )
        closed = close_grasps(
            obj,
            gripper,
            np.array([g.center for g in grasps]),
            np.array([g.axis for g in grasps]),
            np.array([g.width for g in grasps]),
        )
        ok = np.flatnonzero(closed.found)
        pts, nrm, dirs = closed.points[ok], closed.normals[ok], closed.directions[ok]
        com = obj.center_of_mass
        _, t_fc = _timed(ferrari_canny, pts, nrm, com, 0.5, dirs)
        ref = ok[: args.reference]
        w_ref, _ = wrench_basis(
            closed.points[ref], closed.normals[ref], com, 0.5, closed.directions[ref]
        )
        _, t_fc_ref = _timed(lambda w=w_ref: [reference_epsilon(x.reshape(-1, 6)) for x in w])
        gravity = gravity_wrench(obj.mass)

        def ours_wr(pts=pts, nrm=nrm, dirs=dirs, com=com, gravity=gravity):
            return [
                wrench_resistance(p, n, com, gravity, 0.5, d)
                for p, n, d in zip(pts[: args.reference], nrm, dirs, strict=False)
            ]

        def orig_wr(w=w_ref, gravity=gravity):
            groups = np.repeat([0, 1], w.shape[2])
            target = -gravity.copy()
            return [
                cvxopt_bounded_nnls(x.reshape(-1, 6).T, target, groups, np.array([20.0, 20.0]))
                for x in w
            ]

        _, t_wr = _timed(ours_wr)
        _, t_wr_ref = _timed(orig_wr)
        _, t_robust = _timed(
            lambda obj=obj, grasps=grasps: robust(
                None, obj, grasps, gripper, rng=np.random.default_rng(1)
            )
        )
        n_ok, n_ref = max(len(ok), 1), max(len(ref), 1)
        row = {
            "sample": t_sample,
            "fc": t_fc / n_ok,
            "fc_ref": t_fc_ref / n_ref,
            "wr": t_wr / n_ref,
            "wr_ref": t_wr_ref / n_ref,
            "robust": t_robust / max(len(grasps), 1),
        }
        for k, v in row.items():
            totals[k] += v
            counts[k] += 1
        print(
            f"{key:22s} {row['sample'] * 1e3:13.1f} {row['fc'] * 1e3:7.3f} "
            f"{row['fc_ref'] * 1e3:10.1f} {row['wr'] * 1e3:7.3f} {row['wr_ref'] * 1e3:10.2f} "
            f"{row['robust'] * 1e3:9.2f}   ({len(grasps)} grasps)"
        )
    mean = {k: totals[k] / counts[k] for k in totals}
    print(
        f"\nmean: antipodal sampling {mean['sample']:.3f} s per object ({args.grasps} grasps); "
        f"Ferrari-Canny {mean['fc'] * 1e3:.3f} ms/grasp vs original algorithm "
        f"{mean['fc_ref'] * 1e3:.1f} ms ({mean['fc_ref'] / mean['fc']:.0f}x); wrench resistance "
        f"{mean['wr'] * 1e3:.3f} ms vs cvxopt {mean['wr_ref'] * 1e3:.2f} ms "
        f"({mean['wr_ref'] / mean['wr']:.1f}x); robust Ferrari-Canny (25 samples) "
        f"{mean['robust'] * 1e3:.2f} ms/grasp"
    )
    suction_section(args.objects, args.grasps, args.reference)


def _cvxopt_loop(seal, center_of_mass, gravity, A, b, count):
    """The obvious per-grasp implementation: one constrained QP per grasp in cvxopt."""
    import cvxopt

    for i in range(count):
        G = grasp_map(seal.frame[i], seal.center[i], center_of_mass)
        cvxopt.solvers.qp(
            cvxopt.matrix(2 * G.T @ G),
            cvxopt.matrix(2 * G.T @ gravity),
            cvxopt.matrix(A),
            cvxopt.matrix(b),
        )


def suction_section(keys: list[str], n: int, reference: int) -> None:
    """Time seal + wrench resistance and robust wrench resistance on suction grasps."""
    import cvxopt

    cvxopt.solvers.options["show_progress"] = False
    cup = SuctionGripper()
    print(f"\n{'object':22s} {'seal+WR ms':>10s} {'cvxopt loop ms':>14s} {'RWR(25) ms':>10s}")
    rows = []
    for key in keys:
        obj = dexnet.objects.load(key)
        grasps = suction_grasps(obj, cup, n, rng=np.random.default_rng(0))
        points = np.array([g.point for g in grasps])
        approaches = np.array([g.approach for g in grasps])
        gravity = np.r_[0, 0, -obj.mass * 9.81, 0, 0, 0]

        def ours(points=points, approaches=approaches, obj=obj, gravity=gravity):
            seal = seal_grasps(obj, cup, points, approaches)
            return seal, resist_with_ring(
                seal.frame, seal.center, obj.center_of_mass, gravity, 0.5, cup
            )

        (seal, _), t_ours = _timed(ours)
        A, b = ring_constraints(0.5, cup.radius, cup.vacuum_force, cup.material_limit)

        count = min(reference, len(grasps))
        _, t_loop = _timed(_cvxopt_loop, seal, obj.center_of_mass, gravity, A, b, count)
        _, t_rwr = _timed(robust_suction, obj, cup, grasps, None, np.random.default_rng(1))
        row = (t_ours / len(grasps), t_loop / count, t_rwr / len(grasps))
        rows.append(row)
        print(f"{key:22s} {row[0] * 1e3:10.3f} {row[1] * 1e3:14.3f} {row[2] * 1e3:10.3f}")
    mean = np.mean(rows, axis=0)
    print(
        f"\nmean suction: seal + wrench resistance {mean[0] * 1e3:.3f} ms/grasp (per-grasp cvxopt "
        f"QP alone {mean[1] * 1e3:.2f} ms, {mean[1] / mean[0]:.0f}x); robust wrench resistance "
        f"(25 samples) {mean[2] * 1e3:.2f} ms/grasp"
    )


if __name__ == "__main__":
    main()
