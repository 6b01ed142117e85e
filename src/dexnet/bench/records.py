"""Append-only JSONL record files of the benchmarks, and resuming from them.

Both benchmarks write one JSON record per (trial or episode, policy) as soon as it is made. A
rerun reuses every record whose key ``(fingerprint, index, policy)`` matches; the fingerprint
holds the run settings and the policy's identity but never the count, so a longer run extends
a shorter one and a changed setting or retrained model recomputes only what it affects.

An interrupted write leaves a partial last line. :func:`load_records` skips it and
:class:`RecordLog` cuts it off before appending, so the next record starts on its own line.
"""

from __future__ import annotations

import json
from pathlib import Path

__all__ = ["RecordLog", "load_records"]


def load_records(path: str | Path) -> list[dict]:
    """Records of a JSONL file, in order; lines that are not complete JSON are skipped."""
    path = Path(path)
    if not path.exists():
        return []
    records = []
    for line in path.read_text().splitlines():
        try:
            records.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    return records


def _cut_partial_line(path: Path) -> None:
    """Drop the bytes after the last newline (an interrupted write)."""
    if not path.exists():
        return
    data = path.read_bytes()
    if data and not data.endswith(b"\n"):
        with path.open("r+b") as f:
            f.truncate(data.rfind(b"\n") + 1)


class RecordLog:
    """The records of one run file: lookup of stored records and appending of new ones.

    Use as a context manager::

        with RecordLog(out / "trials.jsonl", index_field="trial") as log:
            record = log.get(fingerprint, t, name) or log.add(compute())

    Parameters
    ----------
    path : Path
        The JSONL file (created on entry).
    index_field : str
        The record field that numbers trials or episodes.
    """

    def __init__(self, path: str | Path, index_field: str):
        self.path = Path(path)
        self.index_field = index_field
        self.reused = 0
        self._old = {
            (r["fingerprint"], r[index_field], r["policy"]): r for r in load_records(self.path)
        }
        self._sink = None

    def __enter__(self) -> RecordLog:
        _cut_partial_line(self.path)
        self._sink = self.path.open("a")
        return self

    def __exit__(self, *exc) -> None:
        self._sink.close()
        self._sink = None

    def get(self, fingerprint: str, index: int, policy: str) -> dict | None:
        """The stored record of this key (counted in ``reused``), or None.

        Parameters
        ----------
        fingerprint : str
            Settings fingerprint the record was made with.
        index : int
            Its value of ``index_field`` (trial, episode or grasp index).
        policy : str
            Bench name of the policy.

        Returns
        -------
        dict or None
            The record as it was read when the log was opened.
        """
        hit = self._old.get((fingerprint, index, policy))
        if hit is not None:
            self.reused += 1
        return hit

    def add(self, record: dict) -> dict:
        """Append ``record`` (flushed at once) and return it."""
        if self._sink is None:
            raise RuntimeError("RecordLog.add outside its `with` block")
        self._sink.write(json.dumps(record) + "\n")
        self._sink.flush()
        return record
