"""The object database: objects, stable poses, grasps and their metrics, in HDF5.

Layout: one HDF5 file per object under ``<db>/objects/`` plus ``<db>/database.json`` (the
configuration fingerprints). Each file is written under a temporary name and renamed when
complete, so a run killed at any point (even SIGKILL) leaves only whole objects; HDF5 itself
has no journal, which is why objects do not share one file (DESIGN.md section 4 asks for
"one HDF5 file"; this is the crash-safe equivalent, readable with any HDF5 tool).

One object file::

    attrs: key, source, scale, mass, volume, watertight, mass_method, object_config
    mesh/vertices (V, 3), mesh/faces (F, 3)             object frame, meters
    center_of_mass (3,), inertia (3, 3)
    stable_poses/T_table_obj (P, 4, 4), stable_poses/probabilities (P,)
    grippers/<name>/  attrs: gripper (JSON), config (JSON), fingerprint
        parallel jaw: centers (G, 3), axes (G, 3), widths (G,)
        suction:      points (G, 3), approaches (G, 3)
        metrics/<metric> (G,), metrics/<metric>_std_error (G,)     pose-independent
        poses/<p>/...    per stable pose: approach_angles, aligned, collision_free, and
                         pose-dependent metrics (suction: robust_wrench_resistance)
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from dexnet.errors import DatasetError

__all__ = ["ObjectDatabase", "read_record", "write_record"]

# A record is a nested dict: str → np.ndarray | dict; attributes under the key "@attrs".
Record = dict


def write_record(path: Path, record: Record) -> None:
    """Write a nested record to an HDF5 file atomically (temporary name, then rename).

    Parameters
    ----------
    path : Path
        Destination file; the record is first written to ``<path>.tmp``, fsynced, then
        renamed onto ``path``.
    record : dict
        Nested record: str keys to arrays (stored as datasets with their own shape and
        dtype) or to nested dicts (stored as groups); the key ``"@attrs"`` holds a dict of
        the group's HDF5 attributes. Layout and units of an object record: module docstring.

    Raises
    ------
    DatasetError
        The file could not be written (disk full, permissions); nothing partial remains.
    """
    import h5py

    tmp = path.with_name(path.name + ".tmp")
    try:
        with h5py.File(tmp, "w") as handle:
            _write_group(handle, record)
        with open(tmp, "rb+") as raw:
            os.fsync(raw.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise DatasetError(f"{path}: could not write ({exc})") from exc


def _write_group(group, record: Record) -> None:
    for key, value in record.items():
        if key == "@attrs":
            for name, attr in value.items():
                group.attrs[name] = attr
        elif isinstance(value, dict):
            _write_group(group.create_group(key), value)
        else:
            group.create_dataset(key, data=np.asarray(value))


def read_record(path: Path) -> Record:
    """Read an object file back into a nested record.

    Raises
    ------
    DatasetError
        The file is not a readable HDF5 file.
    """
    import h5py

    try:
        with h5py.File(path, "r") as handle:
            return _read_group(handle)
    except OSError as exc:
        raise DatasetError(f"{path}: not a readable object file ({exc})") from exc


def _read_group(group) -> Record:
    import h5py

    out: Record = {}
    if group.attrs:
        out["@attrs"] = {k: _attr(v) for k, v in group.attrs.items()}
    for key, value in group.items():
        out[key] = _read_group(value) if isinstance(value, h5py.Group) else value[()]
    return out


def _attr(value):
    return value.decode() if isinstance(value, bytes) else value


def safe_name(key: str) -> str:
    """File name of an object key (``builtin/box-00`` → ``builtin__box-00``)."""
    return key.replace("/", "__")


class ObjectDatabase:
    """A folder of per-object HDF5 records.

    Parameters
    ----------
    root : str or Path
        Database folder (created).
    """

    def __init__(self, root: str | Path):
        self.root = Path(root).resolve()
        (self.root / "objects").mkdir(parents=True, exist_ok=True)

    def remove_leftovers(self) -> int:
        """Delete temporary files of writes interrupted by a kill (their objects are redone).

        Call only when no writer is running (the stage driver does, before starting tasks).
        """
        leftovers = list((self.root / "objects").glob("*.tmp"))
        for path in leftovers:
            path.unlink(missing_ok=True)
        return len(leftovers)

    def path(self, key: str) -> Path:
        """File of one object."""
        return self.root / "objects" / f"{safe_name(key)}.h5"

    def __contains__(self, key: str) -> bool:
        return self.path(key).is_file()

    def keys(self) -> list[str]:
        """Keys of the stored objects, sorted."""
        keys = []
        for path in sorted((self.root / "objects").glob("*.h5")):
            keys.append(read_record(path)["@attrs"]["key"])
        return keys

    def read(self, key: str) -> Record:
        """The record of one object.

        Raises
        ------
        DatasetError
            The object is not in the database.
        """
        path = self.path(key)
        if not path.is_file():
            raise DatasetError(f"{self.root}: no object {key!r} in the database")
        return read_record(path)

    def write(self, key: str, record: Record) -> None:
        """Store (or replace) one object's record atomically.

        Parameters
        ----------
        key : str
            Object key (``builtin/box-00``); the file name is :func:`safe_name` of it.
        record : dict
            Nested record as for :func:`write_record` (layout: module docstring).

        Raises
        ------
        DatasetError
            The file could not be written; the previous record, if any, is kept.
        """
        write_record(self.path(key), record)

    def records(self) -> Iterator[tuple[str, Record]]:
        """(key, record) of every object, sorted by key."""
        for path in sorted((self.root / "objects").glob("*.h5")):
            record = read_record(path)
            yield record["@attrs"]["key"], record

    def write_info(self, info: dict) -> None:
        """Store the run description (configs, fingerprints) in ``database.json``."""
        from dexnet.data.dataset import write_json_atomic

        write_json_atomic(self.root / "database.json", info)

    def info(self) -> dict:
        """The run description, or {} for a new database."""
        path = self.root / "database.json"
        return json.loads(path.read_text()) if path.is_file() else {}
