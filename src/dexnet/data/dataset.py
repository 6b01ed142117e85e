"""Training datasets on disk: a manifest plus equal-size, checksummed, memory-mapped shards.

Layout (DESIGN.md section 4)::

    <dir>/manifest.json          schema, config, seed, code version, shards (rows, checksums)
    <dir>/shards/00000/<field>.npy   one uncompressed array per field (memory-mappable)

Every shard except the last holds exactly ``shard_rows`` rows. A shard is written into a
temporary folder and renamed when complete, and the manifest is rewritten atomically after
each shard, so an interrupted writer leaves only complete shards behind; a leftover temporary
folder is ignored and replaced. Reads memory-map the arrays; :meth:`TrainingDataset.verify`
checks every file against its checksum.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dexnet.errors import DatasetError

__all__ = ["FieldSpec", "ShardWriter", "TrainingDataset", "file_checksum", "write_json_atomic"]

#: A heap dataset row's ``image_ids`` is ``episode * HEAP_IMAGE_STRIDE + step`` (steps < 1000),
#: so ``image_ids // HEAP_IMAGE_STRIDE`` is its heap (the unit of a heap-wise split).
HEAP_IMAGE_STRIDE = 1000

MANIFEST = "manifest.json"
FORMAT = "dexnet-dataset-1"


@dataclass(frozen=True)
class FieldSpec:
    """One field of a dataset: dtype and per-row shape.

    Attributes
    ----------
    dtype : str
        numpy dtype name (e.g. "float32").
    shape : tuple of int
        Shape of one row (e.g. (32, 32, 1) for a thumbnail, () for a scalar).
    description : str
        Meaning, units and frame.
    """

    dtype: str
    shape: tuple[int, ...]
    description: str = ""

    def to_json(self) -> dict:
        """JSON form stored in the manifest."""
        return {"dtype": self.dtype, "shape": list(self.shape), "description": self.description}

    @classmethod
    def from_json(cls, data: Mapping) -> FieldSpec:
        """Inverse of :meth:`to_json`."""
        return cls(
            str(data["dtype"]),
            tuple(int(s) for s in data["shape"]),
            str(data.get("description", "")),
        )


def file_checksum(path: Path) -> str:
    """sha256 hex digest of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def write_json_atomic(path: Path, data: dict) -> None:
    """Write JSON to a temporary file, fsync it, and rename it over ``path``.

    Parameters
    ----------
    path : Path
        Destination file; written first as ``<path>.tmp``.
    data : dict
        JSON-serializable mapping, written with sorted keys and indent 1.

    Raises
    ------
    DatasetError
        The file could not be written (disk full, permissions); ``path`` is unchanged.
    """
    tmp = path.with_name(path.name + ".tmp")
    try:
        with open(tmp, "w") as handle:
            json.dump(data, handle, indent=1, sort_keys=True)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise DatasetError(f"{path}: could not write ({exc.strerror or exc})") from exc


class ShardWriter:
    """Append rows to a dataset, cutting equal-size shards; resumable.

    Parameters
    ----------
    root : Path
        Dataset folder (created).
    schema : dict of str to FieldSpec
    shard_rows : int
        Rows per shard.
    metadata : dict
        Stored in the manifest (config, seed, code version, object keys, ...). Reopening an
        existing dataset requires the same schema, shard size and metadata["fingerprint"].

    Notes
    -----
    Rows are buffered in memory until a shard is full. :meth:`close` writes the last,
    shorter shard and marks the dataset complete. Reopening an incomplete dataset keeps its
    complete shards and reports how many rows they hold (:attr:`rows_written`), so the caller
    skips that many rows of its deterministic row stream.
    """

    def __init__(self, root: Path, schema: dict[str, FieldSpec], shard_rows: int, metadata: dict):
        if shard_rows < 1:
            raise DatasetError(f"shard_rows must be positive, got {shard_rows}")
        self.root = Path(root)
        self.schema = dict(schema)
        self.shard_rows = int(shard_rows)
        self.metadata = dict(metadata)
        (self.root / "shards").mkdir(parents=True, exist_ok=True)
        self._shards: list[dict] = []
        self._buffer: dict[str, list[np.ndarray]] = {name: [] for name in self.schema}
        self._buffered = 0
        self._resume()

    @property
    def rows_written(self) -> int:
        """Rows held in complete shards on disk."""
        return sum(s["rows"] for s in self._shards)

    def _resume(self) -> None:
        path = self.root / MANIFEST
        if not path.is_file():
            return
        manifest = _read_manifest(path)
        same = (
            manifest.get("schema") == {k: v.to_json() for k, v in self.schema.items()}
            and manifest.get("shard_rows") == self.shard_rows
            and manifest.get("metadata", {}).get("fingerprint") == self.metadata.get("fingerprint")
        )
        if not same:
            raise DatasetError(
                f"{self.root}: holds a dataset made with other settings (schema, shard size or "
                "config differ); choose another folder or delete it"
            )
        if manifest.get("complete"):
            raise DatasetError(f"{self.root}: the dataset is already complete")
        self._shards = list(manifest["shards"])
        for shard in self._shards:  # a shard listed in the manifest must be intact
            _check_shard(self.root, shard, self.schema)

    def append(self, rows: Mapping[str, np.ndarray]) -> None:
        """Append a block of rows (every field, same first dimension)."""
        counts = {name: len(rows[name]) for name in self.schema if name in rows}
        missing = set(self.schema) - set(rows)
        if missing:
            raise DatasetError(f"rows lack fields {sorted(missing)}")
        if len(set(counts.values())) > 1:
            raise DatasetError(f"fields have different row counts: {counts}")
        n = next(iter(counts.values()), 0)
        for name, spec in self.schema.items():
            value = np.asarray(rows[name], dtype=spec.dtype)
            if value.shape[1:] != spec.shape:
                raise DatasetError(
                    f"field {name!r}: rows of shape {value.shape[1:]}, expected {spec.shape}"
                )
            self._buffer[name].append(value)
        self._buffered += n
        while self._buffered >= self.shard_rows:
            self._flush(self.shard_rows)

    def _flush(self, count: int) -> None:
        joined = {name: np.concatenate(parts) for name, parts in self._buffer.items()}
        index = len(self._shards)
        name = f"{index:05d}"
        final = self.root / "shards" / name
        tmp = self.root / "shards" / f"{name}.tmp"
        shutil.rmtree(tmp, ignore_errors=True)
        shutil.rmtree(final, ignore_errors=True)  # an unlisted leftover from a killed run
        checksums = {}
        try:
            tmp.mkdir()
            for field, values in joined.items():
                path = tmp / f"{field}.npy"
                with open(path, "wb") as handle:
                    np.save(handle, np.ascontiguousarray(values[:count]))
                    handle.flush()
                    os.fsync(handle.fileno())
                checksums[field] = file_checksum(path)
            os.replace(tmp, final)
        except OSError as exc:
            shutil.rmtree(tmp, ignore_errors=True)
            raise DatasetError(
                f"{final}: could not write the shard ({exc.strerror or exc}); the dataset keeps "
                f"its {len(self._shards)} complete shards and resumes from there"
            ) from exc
        self._shards.append({"name": name, "rows": count, "checksums": checksums})
        self._buffer = {field: [values[count:]] for field, values in joined.items()}
        self._buffered -= count
        self._write_manifest(complete=False)

    def _write_manifest(self, complete: bool) -> None:
        write_json_atomic(
            self.root / MANIFEST,
            {
                "format": FORMAT,
                "schema": {k: v.to_json() for k, v in self.schema.items()},
                "shard_rows": self.shard_rows,
                "num_rows": self.rows_written,
                "shards": self._shards,
                "metadata": self.metadata,
                "complete": complete,
            },
        )

    def close(self, complete: bool = True) -> None:
        """Write the remaining rows as the last shard and mark the dataset complete.

        Parameters
        ----------
        complete : bool
            False: write the rows but leave the dataset incomplete (some of its input failed;
            readers need ``allow_incomplete``).
        """
        if self._buffered:
            self._flush(self._buffered)
        self._write_manifest(complete=complete)


def _read_manifest(path: Path) -> dict:
    try:
        manifest = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise DatasetError(f"{path}: unreadable manifest ({exc})") from exc
    if manifest.get("format") != FORMAT:
        raise DatasetError(
            f"{path}: not a dexnet dataset manifest (format {manifest.get('format')!r})"
        )
    return manifest


def _check_shard(root: Path, shard: dict, schema: dict[str, FieldSpec], checksums: bool = True):
    folder = root / "shards" / shard["name"]
    for field, spec in schema.items():
        path = folder / f"{field}.npy"
        if not path.is_file():
            raise DatasetError(f"{path}: missing (the manifest lists shard {shard['name']})")
        if checksums and file_checksum(path) != shard["checksums"][field]:
            raise DatasetError(f"{path}: checksum mismatch: the shard is corrupt")
        array = np.load(path, mmap_mode="r")
        if array.shape != (shard["rows"], *spec.shape) or array.dtype != np.dtype(spec.dtype):
            raise DatasetError(
                f"{path}: holds {array.dtype}{array.shape}, the manifest says "
                f"{spec.dtype}{(shard['rows'], *spec.shape)}"
            )


class TrainingDataset:
    """Read-only, memory-mapped view of a dataset written by :class:`ShardWriter`.

    Parameters
    ----------
    root : str or Path
        Dataset folder.
    allow_incomplete : bool
        Open a dataset whose generation has not finished (its complete shards only).

    Raises
    ------
    DatasetError
        Missing or unreadable manifest, missing shard files, or arrays that disagree with the
        manifest's shapes (checksums are checked by :meth:`verify`).
    """

    def __init__(self, root: str | Path, allow_incomplete: bool = False):
        self.root = Path(root)
        path = self.root / MANIFEST
        if not path.is_file():
            raise DatasetError(f"{self.root}: no {MANIFEST}; not a dexnet dataset")
        self.manifest = _read_manifest(path)
        if not self.manifest.get("complete") and not allow_incomplete:
            failures = self.manifest.get("metadata", {}).get("failures") or {}
            if failures:
                key, error = next(iter(failures.items()))
                raise DatasetError(
                    f"{self.root}: incomplete, {len(failures)} object(s) failed (first: {key}: "
                    f"{error}); fix the cause and run the same generate command again, it "
                    "retries them"
                )
            raise DatasetError(f"{self.root}: generation has not finished (resume it first)")
        self.schema = {k: FieldSpec.from_json(v) for k, v in self.manifest["schema"].items()}
        self.shards = self.manifest["shards"]
        for shard in self.shards:
            _check_shard(self.root, shard, self.schema, checksums=False)
        self._offsets = np.cumsum([0] + [s["rows"] for s in self.shards])
        self._arrays: dict[str, list[np.ndarray]] = {}

    def __len__(self) -> int:
        return int(self._offsets[-1])

    @property
    def fields(self) -> list[str]:
        """Field names."""
        return list(self.schema)

    @property
    def metadata(self) -> dict:
        """The writer's metadata (config, seed, object keys, ...)."""
        return self.manifest.get("metadata", {})

    def _field(self, name: str) -> list[np.ndarray]:
        if name not in self.schema:
            raise DatasetError(f"no field {name!r}; fields: {', '.join(self.schema)}")
        if name not in self._arrays:
            self._arrays[name] = [
                np.load(self.root / "shards" / s["name"] / f"{name}.npy", mmap_mode="r")
                for s in self.shards
            ]
        return self._arrays[name]

    def read(self, name: str, indices: np.ndarray | slice | None = None) -> np.ndarray:
        """Rows of one field, in the order of ``indices`` (all rows by default).

        Parameters
        ----------
        name : str
            Field name (one of :attr:`fields`).
        indices : (n,) int array or slice, optional
            Global row indices in ``[0, len(self))``, in any order and with repeats; None
            reads every row.

        Returns
        -------
        (n, *shape) ndarray
            A copy, with the field's dtype and per-row shape from the schema (units and
            frame: the field's ``description``).

        Raises
        ------
        DatasetError
            Unknown field, or an index out of range.
        """
        parts = self._field(name)
        if indices is None:
            return np.concatenate(parts) if parts else np.zeros((0, *self.schema[name].shape))
        idx = np.arange(len(self))[indices] if isinstance(indices, slice) else np.asarray(indices)
        if idx.size and (idx.min() < 0 or idx.max() >= len(self)):
            raise DatasetError(f"row index out of range [0, {len(self)})")
        shard = np.searchsorted(self._offsets, idx, side="right") - 1
        out = np.empty((len(idx), *self.schema[name].shape), dtype=self.schema[name].dtype)
        for s in np.unique(shard):
            rows = shard == s
            out[rows] = parts[s][idx[rows] - self._offsets[s]]
        return out

    def iter_shards(self, name: str) -> Iterator[np.ndarray]:
        """Memory-mapped arrays of one field, shard by shard."""
        yield from self._field(name)

    def verify(self) -> None:
        """Check every shard file against its manifest checksum.

        Raises
        ------
        DatasetError
            Naming the first corrupt or missing file.
        """
        for shard in self.shards:
            _check_shard(self.root, shard, self.schema, checksums=True)

    def checksum(self) -> str:
        """One digest over all shard checksums (equal datasets have equal digests)."""
        digest = hashlib.sha256()
        for shard in self.shards:
            for field in sorted(shard["checksums"]):
                digest.update(shard["checksums"][field].encode())
        return digest.hexdigest()

    def split(self, by: str = "object", val_fraction: float = 0.2, seed: int = 0):
        """Train/validation row indices, split image-, stable-pose-, object- or heap-wise.

        Parameters
        ----------
        by : {"image", "pose", "object", "heap"}
            Group rows by ``image_ids``, (``object_ids``, ``pose_ids``), ``object_ids`` or the
            heap (episode) of a heap dataset, ``image_ids // HEAP_IMAGE_STRIDE``, and assign
            whole groups to one side (object-wise measures generalization; heap-wise keeps
            the correlated steps of a rollout together, and its rows of objects contacted by
            no grasp, ``object_ids`` -1, are not one giant group).
        val_fraction : float
            Fraction of groups held out.
        seed : int

        Returns
        -------
        train, val : (n,) int64
        """
        if by == "image":
            groups = self.read("image_ids")
        elif by == "pose":
            groups = self.read("object_ids").astype(np.int64) * 100_000 + self.read("pose_ids")
        elif by == "object":
            groups = self.read("object_ids")
        elif by == "heap":
            if not self.metadata.get("heap"):
                raise DatasetError(
                    f"{self.root}: a heap-wise split needs a heap dataset "
                    "(`dexnet generate heap-dataset`); use 'object', 'pose' or 'image'"
                )
            groups = self.read("image_ids") // HEAP_IMAGE_STRIDE
        else:
            raise DatasetError(f"split must be 'image', 'pose', 'object' or 'heap', got {by!r}")
        unique = np.unique(groups)
        if len(unique) < 2:
            raise DatasetError(f"a {by}-wise split needs at least 2 groups, found {len(unique)}")
        rng = np.random.default_rng(seed)
        n_val = min(max(1, round(val_fraction * len(unique))), len(unique) - 1)
        held = rng.permutation(unique)[:n_val]
        is_val = np.isin(groups, held)
        return np.flatnonzero(~is_val), np.flatnonzero(is_val)
