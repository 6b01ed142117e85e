"""Object report: normalize every object of a source, compute stable poses, write previews.

Output folder layout::

    report.md            table of every object (size, repair, mass method, poses), failures
    summary.json         the same facts, machine readable, plus the config used
    overview.png         histograms over the set (number of poses, top-pose probability, size)
    objects/<name>.json  per-object facts (the resume record)
    objects/<name>.png   the object resting in each stable pose, with probabilities

A run that is interrupted resumes: objects whose record exists with the same config are not
recomputed. Objects that fail (broken meshes, wrong units) are listed with the reason; they
never stop the run.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dexnet.config import DexnetConfig
from dexnet.errors import DexnetError
from dexnet.objects import get_source, stable_poses
from dexnet.viz.meshes import save_stable_pose_grid

__all__ = ["ObjectReport", "write_object_report"]


@dataclass(frozen=True)
class ObjectReport:
    """Result of :func:`write_object_report`.

    Attributes
    ----------
    out_dir : Path
    records : list of dict
        One per object that succeeded (see ``objects/<name>.json``).
    failures : list of dict
        ``{"key", "error"}`` for objects that could not be processed.
    reused : int
        Records taken from a previous run instead of being recomputed.
    """

    out_dir: Path
    records: list[dict]
    failures: list[dict]
    reused: int


def write_object_report(
    source: str,
    out_dir: str | Path,
    config: DexnetConfig | None = None,
    keys: list[str] | None = None,
    limit: int | None = None,
    previews: bool = True,
    progress: Callable[[str], None] | None = None,
) -> ObjectReport:
    """Process objects of ``source`` and write the report folder.

    Parameters
    ----------
    source : str
        ``"builtin"``, ``"pybullet"`` or a folder of meshes.
    out_dir : str or Path
        Report folder (created; existing per-object records are reused).
    config : DexnetConfig, optional
        Object and stable-pose settings.
    keys : list of str, optional
        Only these keys (default: all of the source).
    limit : int, optional
        Only the first ``limit`` keys.
    previews : bool
        Write the per-object stable-pose PNGs.
    progress : callable, optional
        Called with each key after it is processed (drives a progress bar).

    Returns
    -------
    ObjectReport
    """
    config = config or DexnetConfig()
    out_dir = Path(out_dir)
    (out_dir / "objects").mkdir(parents=True, exist_ok=True)
    src = get_source(source)
    keys = list(keys) if keys is not None else src.keys()
    keys = keys[:limit] if limit is not None else keys
    fingerprint = _config_fingerprint(config, previews)
    records, failures, reused = [], [], 0
    for key in keys:
        record_path = out_dir / "objects" / f"{_safe_name(key)}.json"
        previous = _read_record(record_path, fingerprint)
        if previous is not None:
            (failures if "error" in previous else records).append(previous)
            reused += 1
        else:
            record = _process(src, key, config, out_dir, previews)
            record["fingerprint"] = fingerprint
            _write_json_atomic(record_path, record)
            (failures if "error" in record else records).append(record)
        if progress is not None:
            progress(key)
    summary = {
        "source": str(source),
        "config": config.model_dump(mode="json"),
        "objects": records,
        "failures": failures,
    }
    _write_json_atomic(out_dir / "summary.json", summary)
    if records:
        _save_overview(records, out_dir / "overview.png")
    (out_dir / "report.md").write_text(_markdown(str(source), records, failures, previews))
    return ObjectReport(out_dir=out_dir, records=records, failures=failures, reused=reused)


def _process(src, key: str, config: DexnetConfig, out_dir: Path, previews: bool) -> dict:
    """Normalize one object, compute its stable poses, draw them; a dict either way."""
    start = time.perf_counter()
    try:
        obj = src.load(key, config.objects)
        poses = stable_poses(obj, config.stable_poses)
    except DexnetError as exc:
        return {"key": key, "error": str(exc)}
    seconds = time.perf_counter() - start
    preview = None
    if previews:
        preview = f"objects/{_safe_name(key)}.png"
        save_stable_pose_grid(
            obj.mesh,
            [p.T_table_obj for p in poses],
            [p.probability for p in poses],
            out_dir / preview,
            title=key,
        )
    props = obj.mass_properties
    return {
        "key": key,
        "source": obj.source,
        "faces": len(obj.mesh.faces),
        "extents_m": [round(float(e), 6) for e in obj.extents],
        "scale": obj.scale,
        "watertight": obj.watertight,
        "repair": obj.repair.summary(),
        "mass_kg": props.mass,
        "volume_m3": props.volume,
        "mass_method": props.method,
        "num_poses": len(poses),
        "probabilities": [round(p.probability, 6) for p in poses],
        "seconds": round(seconds, 4),
        "preview": preview,
    }


def _config_fingerprint(config: DexnetConfig, previews: bool) -> str:
    payload = json.dumps(
        {
            "objects": config.objects.model_dump(mode="json"),
            "stable_poses": config.stable_poses.model_dump(mode="json"),
            "previews": previews,
        },
        sort_keys=True,
    )
    return hashlib.sha256(payload.encode()).hexdigest()[:16]


def _read_record(path: Path, fingerprint: str) -> dict | None:
    """A previous run's record if it is complete and made with the same settings."""
    try:
        record = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if record.get("fingerprint") != fingerprint:
        return None
    preview = record.get("preview")
    if preview and not (path.parent.parent / preview).is_file():
        return None
    return record


def _write_json_atomic(path: Path, data: dict) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=1))
    os.replace(tmp, path)


def _safe_name(key: str) -> str:
    return key.replace("/", "__")


def _save_overview(records: list[dict], path: Path) -> None:
    import matplotlib.pyplot as plt

    poses = [r["num_poses"] for r in records]
    top = [r["probabilities"][0] if r["probabilities"] else 0.0 for r in records]
    size = [max(r["extents_m"]) * 100 for r in records]
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.4))
    axes[0].hist(poses, bins=np.arange(0.5, max(poses) + 1.5), color="tab:blue")
    axes[0].set(xlabel="stable poses with p > threshold", ylabel="objects")
    axes[1].hist(top, bins=20, range=(0, 1), color="tab:green")
    axes[1].set(xlabel="probability of the likeliest pose")
    axes[2].hist(size, bins=20, color="tab:orange")
    axes[2].set(xlabel="largest extent (cm)")
    fig.suptitle(f"{len(records)} objects")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def _markdown(source: str, records: list[dict], failures: list[dict], previews: bool) -> str:
    lines = [
        f"# Object report: {source}",
        "",
        f"{len(records)} objects processed, {len(failures)} failed. "
        "Stable poses from the convex hull (quasi-static), probabilities above the threshold.",
        "",
        "![overview](overview.png)" if records else "",
        "",
        "| key | faces | extents (cm) | watertight | mass properties | poses | top p | preview |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in records:
        ext = " × ".join(f"{e * 100:.1f}" for e in r["extents_m"])
        top = f"{r['probabilities'][0]:.3f}" if r["probabilities"] else "-"
        link = f"[png]({r['preview']})" if previews and r.get("preview") else ""
        lines.append(
            f"| {r['key']} | {r['faces']} | {ext} | {'yes' if r['watertight'] else 'no'} | "
            f"{r['mass_method']} | {r['num_poses']} | {top} | {link} |"
        )
    if failures:
        lines += ["", "## Failures", ""]
        lines += [f"- `{f['key']}`: {f['error']}" for f in failures]
    return "\n".join(lines) + "\n"
