"""The generation stages: objects → database (``generate_database``) → dataset.

Both stages split work by object and run it on an executor (inline, local processes, Ray).
They resume: the database keeps every finished object (atomic per-object files), and the
dataset stage keeps every finished object's rows (``units/``, atomic) and every complete shard,
then packs rows in sorted object order, so an interrupted and resumed run (even after SIGKILL)
writes exactly the bytes of an uninterrupted one. Objects that fail are listed, not fatal to
the run, but never cached as done: a failed object has no database record, and a dataset with
failed objects is packed from the others and left *incomplete* (its manifest says so and its
``units/`` stay), so running the same command again retries exactly the failed objects.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import dexnet
from dexnet.data.config import GenerationConfig, fingerprint
from dexnet.data.database import ObjectDatabase, safe_name
from dexnet.data.dataset import MANIFEST, ShardWriter, TrainingDataset
from dexnet.data.executors import TaskFailure, get_executor
from dexnet.data.schema import schema_for
from dexnet.errors import DatasetError

__all__ = ["StageSummary", "generate_database", "generate_dataset"]

Progress = Callable[[str, int, int], None]  # (object key, done, total)


@dataclass
class StageSummary:
    """Outcome of a stage run.

    Attributes
    ----------
    done : list of str
        Objects computed in this run.
    reused : list of str
        Objects already up to date from an earlier run.
    failures : dict of str to str
        Object key → error message.
    rows : int
        Dataset rows written (dataset stage).
    """

    done: list[str] = field(default_factory=list)
    reused: list[str] = field(default_factory=list)
    failures: dict[str, str] = field(default_factory=dict)
    rows: int = 0

    @property
    def complete(self) -> bool:
        """Whether every object succeeded (a stage with failures is not done; rerun it)."""
        return not self.failures

    @property
    def produced_nothing(self) -> bool:
        """Whether no object succeeded (now or in an earlier run): nothing to build on."""
        return not self.done and not self.reused

    def failure_text(self) -> str:
        """The failures in one line, each distinct error once ("8 of 8 objects failed: ...")."""
        if not self.failures:
            return ""
        total = len(self.done) + len(self.reused) + len(self.failures)
        by_error: dict[str, list[str]] = {}
        for key, error in self.failures.items():
            by_error.setdefault(error, []).append(key)
        head = f"{len(self.failures)} of {total} objects failed"
        if len(by_error) == 1:
            return f"{head}: {next(iter(by_error))}"
        parts = [
            f"{keys[0]}{f' and {len(keys) - 1} more' if len(keys) > 1 else ''}: {error}"
            for error, keys in by_error.items()
        ]
        return f"{head}: " + "; ".join(parts)


def _selected_keys(config: GenerationConfig) -> list[str]:
    keys = config.database.keys or dexnet.objects.list_keys(config.database.source)
    return keys[: config.database.limit] if config.database.limit else list(keys)


def _database_task(item) -> str:
    """Worker: compute (or complete) one object's record and store it; returns its status."""
    from dexnet.data.stage_database import build_object_record

    root, key, config_json = item
    config = GenerationConfig.model_validate_json(config_json)
    db = ObjectDatabase(root)
    existing = db.read(key) if key in db else None
    record = build_object_record(key, config, existing)
    if existing is not None and _same_fingerprints(existing, record):
        return "reused"
    db.write(key, record)
    return "done"


def _same_fingerprints(a: dict, b: dict) -> bool:
    if a["@attrs"].get("fingerprint") != b["@attrs"].get("fingerprint"):
        return False
    fa = {k: v["@attrs"].get("fingerprint") for k, v in a.get("grippers", {}).items()}
    fb = {k: v["@attrs"].get("fingerprint") for k, v in b.get("grippers", {}).items()}
    return fa == fb


def generate_database(
    root: str | Path,
    config: GenerationConfig | None = None,
    executor: str = "local",
    workers: int | None = None,
    address: str | None = None,
    progress: Progress | None = None,
) -> StageSummary:
    """Objects → stable poses → grasps → robust metrics, one HDF5 record per object.

    Parameters
    ----------
    root : str or Path
        Database folder (created; existing objects are kept and completed).
    config : GenerationConfig, optional
    executor : {"local", "inline", "ray"}
    workers : int, optional
        Worker processes (default: all cores).
    address : str, optional
        Ray cluster address.
    progress : callable, optional
        Called as ``progress(key, done, total)`` after each object.

    Returns
    -------
    StageSummary
    """
    config = config or GenerationConfig()
    db = ObjectDatabase(root)
    db.remove_leftovers()
    keys = _selected_keys(config)
    db.write_info(
        {"config": config.model_dump(mode="json"), "keys": keys, "dexnet": dexnet.__version__}
    )
    config_json = config.model_dump_json()
    items = [(str(db.root), key, config_json) for key in keys]
    return _run_tasks(_database_task, items, 1, (executor, workers, address), progress)


def _run_tasks(func, items: list, key_at: int, executor: tuple, progress) -> StageSummary:
    """Run ``func`` over per-object items; results "reused" or a negative count mean reused."""
    summary = StageSummary()
    runner = get_executor(*executor)
    try:
        for count, (item, result) in enumerate(runner.map(func, items), start=1):
            key = item[key_at]
            if isinstance(result, TaskFailure):
                summary.failures[key] = result.error
            elif result == "reused" or (isinstance(result, int) and result < 0):
                summary.reused.append(key)
            else:
                summary.done.append(key)
            if progress is not None:
                progress(key, count, len(items))
    finally:
        runner.close()
    return summary


def _dataset_task(item) -> int:
    """Worker: render one object's rows into ``units/<object>.npz``; returns the row count."""
    from dexnet.data.stage_dataset import render_object_rows

    db_root, out_root, key, object_id, config_json, fp, backend = item
    config = GenerationConfig.model_validate_json(config_json)
    path = Path(out_root) / "units" / f"{safe_name(key)}.npz"
    if path.is_file() and _unit_fingerprint(path) == fp:
        return -1  # reused
    record = ObjectDatabase(db_root).read(key)
    if config.dataset.gripper not in record.get("grippers", {}):
        raise DatasetError(f"{key}: the database has no {config.dataset.gripper} grasps")
    rows = render_object_rows(record, object_id, config, backend)
    tmp = path.with_name(path.name + ".tmp.npz")
    np.savez(tmp, __fingerprint__=np.array(fp), **rows)
    os.replace(tmp, path)
    return len(rows["labels"])


def _unit_fingerprint(path: Path) -> str:
    try:
        with np.load(path) as data:
            return str(data["__fingerprint__"])
    except (OSError, ValueError, KeyError):
        return ""


def generate_dataset(
    db_root: str | Path,
    out_root: str | Path,
    config: GenerationConfig | None = None,
    executor: str = "local",
    workers: int | None = None,
    address: str | None = None,
    progress: Progress | None = None,
    backend: str = "auto",
) -> StageSummary:
    """Database → scenes → renders → thumbnails + labels, as a sharded training dataset.

    Parameters
    ----------
    db_root : str or Path
        Database from :func:`generate_database`.
    out_root : str or Path
        Dataset folder (created; an interrupted run resumes).
    config, executor, workers, address, progress
        As for :func:`generate_database`.
    backend : str
        Render backend (:func:`dexnet.render.backend_names`; ``"auto"`` picks one).

    Returns
    -------
    StageSummary
        When objects failed, the dataset holds the others' rows but is not complete
        (:class:`~dexnet.data.TrainingDataset` refuses it without ``allow_incomplete``); the
        same call again retries the failed objects and reuses the rest.
    """
    config = config or GenerationConfig()
    db = ObjectDatabase(db_root)
    keys = [k for k in _selected_keys(config) if k in db]
    if not keys:
        raise DatasetError(f"{db.root}: none of the selected objects are in the database")
    out = Path(out_root).resolve()  # workers (e.g. on Ray) may run in another directory
    (out / "units").mkdir(parents=True, exist_ok=True)
    for leftover in (out / "units").glob("*.tmp.npz"):
        leftover.unlink()
    fp = fingerprint(config) + "-" + str(config.seed)
    finished = _finished_dataset(out, fp, keys)
    if finished is not None:
        return StageSummary(reused=list(keys), rows=len(finished))
    _discard_partial_pack(out)
    items = [
        (str(db.root), str(out), key, i, config.model_dump_json(), fp, backend)
        for i, key in enumerate(keys)
    ]
    summary = _run_tasks(_dataset_task, items, 2, (executor, workers, address), progress)
    summary.rows = _pack(out, keys, config, fp, summary.failures)
    if summary.complete:  # the units of a dataset with failures are kept for the retry
        shutil.rmtree(out / "units", ignore_errors=True)
    return summary


def _finished_dataset(out: Path, fp: str, keys: list[str]) -> TrainingDataset | None:
    """The complete dataset in ``out`` made with fingerprint ``fp``, if there is one."""
    try:
        dataset = TrainingDataset(out)
    except DatasetError:
        return None
    if dataset.metadata.get("fingerprint") != fp:
        raise DatasetError(f"{out}: holds a dataset made with another config; use another folder")
    if dataset.metadata.get("objects") != keys:
        made = len(dataset.metadata.get("objects", []))
        raise DatasetError(
            f"{out}: holds a dataset of {made} objects, the database now has {len(keys)} of the "
            "selected ones; delete it or use another folder to make it again (dexnet demo: "
            "--fresh)"
        )
    return dataset


def _discard_partial_pack(out: Path) -> None:
    """Remove shards packed by a run with failed objects (their rows are in ``units/``).

    Such a dataset skipped the failed objects' rows; once they succeed their rows belong in
    the middle of the object order, so the shards are packed again from the units. (A pack
    interrupted without failures is resumed instead: its rows are a prefix of the final ones.)
    """
    try:
        partial = TrainingDataset(out, allow_incomplete=True)
    except DatasetError:
        return
    if partial.manifest.get("complete") or not partial.metadata.get("failures"):
        return
    (out / MANIFEST).unlink()
    shutil.rmtree(out / "shards", ignore_errors=True)


def _pack(out: Path, keys: list[str], config: GenerationConfig, fp: str, failures: dict) -> int:
    """Pack the object units into shards in object order (skipping rows already packed)."""
    kind = "suction" if config.dataset.gripper == "suction" else "parallel_jaw"
    schema = schema_for(kind, config.dataset.thumbnail.size)
    metadata = {
        "fingerprint": fp,
        "objects": keys,
        "config": config.model_dump(mode="json"),
        "seed": config.seed,
        "gripper": config.dataset.gripper,
        "kind": kind,
        "dexnet": dexnet.__version__,
        "failures": failures,
    }
    writer = ShardWriter(out, schema, config.dataset.shard_rows, metadata)
    skip = writer.rows_written
    for key in keys:
        if key in failures:
            continue
        with np.load(out / "units" / f"{safe_name(key)}.npz") as unit:
            rows = {name: unit[name] for name in schema}
        n = len(rows["labels"])
        if skip >= n:
            skip -= n
            continue
        writer.append({name: value[skip:] for name, value in rows.items()})
        skip = 0
    writer.close(complete=not failures)
    return len(TrainingDataset(out, allow_incomplete=bool(failures)))
