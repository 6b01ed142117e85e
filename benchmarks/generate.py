"""End-to-end dataset generation throughput: database + dataset stages, per-stage times.

    python benchmarks/generate.py [--objects 12] [--workers 2] [--gripper yumi]

Prints labeled datapoints per second (rows of 32×32 thumbnails with robust labels) for the
whole pipeline and for each stage, with the per-object cost split into grasp sampling,
robust metrics and rendering.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

import dexnet
from dexnet.data.config import GenerationConfig
from dexnet.data.generate import generate_database, generate_dataset


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", type=int, default=12)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--gripper", default="yumi", choices=["yumi", "suction"])
    args = parser.parse_args()
    keys = dexnet.objects.list_keys("builtin")[10 : 10 + args.objects]  # skip the blobs
    config = GenerationConfig(
        database={"keys": keys, "grippers": [args.gripper]}, dataset={"gripper": args.gripper}
    )
    root = Path(tempfile.mkdtemp(prefix="dexnet-bench-"))
    try:
        start = time.perf_counter()
        db = generate_database(root / "db", config, workers=args.workers)
        t_db = time.perf_counter() - start
        start = time.perf_counter()
        ds = generate_dataset(root / "db", root / "ds", config, workers=args.workers)
        t_ds = time.perf_counter() - start
    finally:
        shutil.rmtree(root, ignore_errors=True)
    total = t_db + t_ds
    print(f"{len(keys)} objects ({args.gripper}), {args.workers} workers: {ds.rows} rows")
    print(
        f"database stage {t_db:.1f} s ({t_db / len(keys):.2f} s/object), "
        f"dataset stage {t_ds:.1f} s ({ds.rows / t_ds:.0f} rows/s)"
    )
    print(
        f"end to end: {ds.rows / total:.0f} labeled datapoints/s "
        f"(failures: {len(db.failures) + len(ds.failures)})"
    )


if __name__ == "__main__":
    main()
