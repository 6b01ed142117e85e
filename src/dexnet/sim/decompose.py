"""Collision shapes of object meshes: the convex hull or a convex decomposition (CoACD).

Physics engines collide convex pieces, so a non-convex object becomes a set of convex parts.
CoACD (approximate convex decomposition by collision-aware concavity) takes seconds per mesh,
so results are cached on disk under a key that hashes the mesh arrays and every setting
that changes the result. With ``method="auto"`` the convex hull is used instead when the mesh
is (nearly) convex by volume, or open and tiny; a mesh of several closed convex connected
components (the pybullet ``random_urdfs``) is collided as those components, exactly and at
once; :attr:`CollisionShape.reason` says which.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import trimesh

from dexnet.sim.config import DecompositionConfig
from dexnet.sim.errors import PhysicsUnavailableError

__all__ = ["CollisionShape", "collision_shape", "default_cache_dir"]

log = logging.getLogger(__name__)

_CACHE_VERSION = 1  # bump when the stored layout or the CoACD call changes
#: A connected component is collided as its hull when volume / hull volume is at least this:
#: its hull is then the piece itself to round-off (a concave piece goes to CoACD instead).
_COMPONENT_CONVEXITY = 0.999


@dataclass(frozen=True)
class CollisionShape:
    """Convex parts of one mesh, in the mesh's frame.

    Attributes
    ----------
    parts : tuple of (k_i, 3) float64
        Vertices of each convex part, meters, object frame (the engine takes their hulls).
    method : str
        "hull", "components" (the mesh's own convex connected components) or "coacd".
    reason : str
        Why this method was chosen, for logs and reports.
    seconds : float
        Time spent decomposing (0 when read from the cache).
    """

    parts: tuple[np.ndarray, ...]
    method: str
    reason: str
    seconds: float = 0.0

    @cached_property
    def mesh(self) -> trimesh.Trimesh:
        """The parts as one triangle soup: each the hull of its vertices, as the engine takes it.

        Object frame, meters; overlapping parts are not merged. Built on first use.
        """
        return trimesh.util.concatenate(
            [trimesh.convex.convex_hull(np.asarray(p, dtype=np.float64)) for p in self.parts]
        )


def default_cache_dir() -> Path:
    """``$DEXNET_CACHE/convex`` if set, else ``~/.cache/dexnet/convex``."""
    root = os.environ.get("DEXNET_CACHE")
    base = Path(root) if root else Path.home() / ".cache" / "dexnet"
    return base / "convex"


def collision_shape(mesh: trimesh.Trimesh, config: DecompositionConfig | None = None):
    """Convex parts for ``mesh`` following ``config`` (cached for CoACD).

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Surface in meters, object frame.
    config : DecompositionConfig, optional

    Returns
    -------
    CollisionShape

    Raises
    ------
    PhysicsUnavailableError
        CoACD is needed but not installed.
    """
    config = config or DecompositionConfig()
    hull = np.asarray(mesh.convex_hull.vertices, dtype=np.float64)
    reason = None
    if config.method == "hull":
        reason = "convex hull requested (method='hull')"
    elif config.method == "auto" and mesh.is_watertight:
        # a watertight mesh is judged by its volume, however few its faces: a 20-face L
        # extrusion is not convex, and its hull would fill the notch the jaws reach into
        with np.errstate(invalid="ignore", divide="ignore"):
            ratio = float(mesh.volume / mesh.convex_hull.volume)
        if ratio >= config.convex_volume_ratio:
            reason = f"convex hull: mesh is convex (volume / hull volume = {ratio:.3f})"
    elif len(mesh.faces) < config.min_faces:
        reason = f"convex hull: tiny open mesh ({len(mesh.faces)} < {config.min_faces} faces)"
    if reason is not None:
        log.debug(reason)
        return CollisionShape((hull,), "hull", reason)
    if config.method == "auto":
        parts = _components_of(mesh)
        if parts is not None:
            return CollisionShape(
                parts, "components", f"{len(parts)} convex connected components (exact)"
            )
    return _cached_coacd(mesh, config)


#: Convex components per mesh content (digest -> parts or None), for this process: a world is
#: built per trial or episode, and splitting a 123-solid mesh costs ~0.25 s each time.
_COMPONENTS: dict[str, tuple[np.ndarray, ...] | None] = {}
_COMPONENTS_MAX = 2048


def _components_of(mesh: trimesh.Trimesh) -> tuple[np.ndarray, ...] | None:
    """:func:`_convex_components`, computed once per mesh content in this process."""
    digest = hashlib.sha256()
    digest.update(np.ascontiguousarray(mesh.vertices, dtype=np.float64).tobytes())
    digest.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
    key = digest.hexdigest()
    if key not in _COMPONENTS:
        if len(_COMPONENTS) >= _COMPONENTS_MAX:
            _COMPONENTS.clear()
        _COMPONENTS[key] = _convex_components(mesh)
    return _COMPONENTS[key]


def _convex_components(mesh: trimesh.Trimesh) -> tuple[np.ndarray, ...] | None:
    """Vertices of each connected component, if there are several and all are convex.

    A mesh made of closed convex pieces (964 of the 1000 pybullet ``random_urdfs``: 2 to 127
    overlapping convex solids) is its own exact decomposition; CoACD would take ~15 s per
    object (some ran into the 300 s timeout) to approximate it. A component counts as
    convex when it is watertight and its volume is within :data:`_COMPONENT_CONVEXITY` of
    its hull's (the random_urdfs pieces: within 1e-5). None when the mesh is one component,
    or any component is open, flat (no hull) or not convex: then CoACD decides.
    """
    components = mesh.split(only_watertight=False)
    if len(components) < 2:
        return None
    parts = []
    for component in components:
        if not component.is_watertight:
            return None
        try:
            hull = component.convex_hull
            ratio = float(component.volume / hull.volume)
        except Exception:  # qhull refuses flat or degenerate pieces
            return None
        if not ratio >= _COMPONENT_CONVEXITY:  # also False for a NaN ratio (no volume)
            return None
        vertices = np.array(hull.vertices, dtype=np.float64)
        vertices.flags.writeable = False  # shared by every world that adds this mesh
        parts.append(vertices)
    return tuple(parts)


def _cache_key(mesh: trimesh.Trimesh, config: DecompositionConfig) -> str:
    digest = hashlib.sha256()
    digest.update(np.ascontiguousarray(mesh.vertices, dtype=np.float64).tobytes())
    digest.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
    settings = config.model_dump(
        exclude={"method", "cache_dir", "convex_volume_ratio", "min_faces", "timeout"}
    )
    digest.update(json.dumps({"v": _CACHE_VERSION, **settings}, sort_keys=True).encode())
    return digest.hexdigest()[:32]


def _cached_coacd(mesh: trimesh.Trimesh, config: DecompositionConfig) -> CollisionShape:
    directory = Path(config.cache_dir) if config.cache_dir else default_cache_dir()
    path = directory / f"{_cache_key(mesh, config)}.npz"
    if path.is_file():
        try:
            with np.load(path) as data:
                parts = np.split(data["vertices"], data["offsets"][1:-1])
            return CollisionShape(tuple(parts), "coacd", f"CoACD, {len(parts)} parts (cached)")
        except (OSError, ValueError, KeyError) as exc:
            log.warning("%s: unreadable decomposition cache entry (%s); recomputing", path, exc)
    failed = path.with_suffix(".failed.json")
    hull = np.asarray(mesh.convex_hull.vertices, dtype=np.float64)
    if failed.is_file():  # CoACD failed on this mesh before: do not wait for it again
        why = json.loads(failed.read_text()).get("reason", "failed")
        return CollisionShape((hull,), "hull", f"convex hull: CoACD {why} before (cached; "
                              f"delete {failed} to retry)")  # fmt: skip
    start = time.perf_counter()
    parts, why = _run_coacd(mesh, config)
    seconds = time.perf_counter() - start
    if parts is None:
        directory.mkdir(parents=True, exist_ok=True)
        tmp = failed.with_name(f"{failed.name}.{os.getpid()}.tmp")
        tmp.write_text(json.dumps({"reason": why, "seconds": seconds}))
        os.replace(tmp, failed)
        return CollisionShape((hull,), "hull", f"convex hull: CoACD {why} (see log)", seconds)
    directory.mkdir(parents=True, exist_ok=True)
    offsets = np.cumsum([0] + [len(p) for p in parts])
    tmp = path.with_name(f"{path.stem}.{os.getpid()}.tmp.npz")
    np.savez(tmp, vertices=np.concatenate(parts), offsets=offsets)
    os.replace(tmp, path)  # atomic: concurrent workers never read a partial file
    log.info("CoACD: %d parts in %.1f s (cached at %s)", len(parts), seconds, path)
    return CollisionShape(tuple(parts), "coacd", f"CoACD, {len(parts)} parts", seconds)


#: Runs CoACD in a child process (so a hung decomposition can be stopped): argv is the input
#: .npz (vertices, faces), the keyword arguments as JSON, and the output .npz path.
_WORKER = """
import json, sys
import numpy as np, coacd
coacd.set_log_level("error")
data = np.load(sys.argv[1])
parts = coacd.run_coacd(coacd.Mesh(data["vertices"], data["faces"]), **json.loads(sys.argv[2]))
np.savez(sys.argv[3], *[np.asarray(v, dtype=np.float64) for v, _ in parts])
"""


def _run_coacd(
    mesh: trimesh.Trimesh, config: DecompositionConfig
) -> tuple[list[np.ndarray] | None, str]:
    """CoACD parts of ``mesh`` (vertex arrays) and "", or None and why it failed or timed out.

    A failure is remembered next to the cache entry (``<key>.failed.json``): the mesh gets
    its convex hull at once from then on (a 300 s timeout would otherwise be paid again by
    every heap holding it); deleting that file retries.
    """
    try:
        import coacd  # noqa: F401  (checked here; it runs in the child)
    except ImportError as exc:
        raise PhysicsUnavailableError(
            "convex decomposition needs CoACD: pip install coacd (or use "
            "DecompositionConfig(method='hull'))"
        ) from exc
    kwargs = {
        "threshold": config.threshold,
        "max_convex_hull": config.max_convex_hulls,
        "preprocess_mode": config.preprocess,
        "preprocess_resolution": config.preprocess_resolution,
        "resolution": config.resolution,
        "mcts_iterations": config.mcts_iterations,
        "mcts_nodes": config.mcts_nodes,
        "seed": config.seed,
    }
    with tempfile.TemporaryDirectory(prefix="dexnet-coacd-") as tmp:
        source, target = Path(tmp) / "mesh.npz", Path(tmp) / "parts.npz"
        np.savez(
            source,
            vertices=np.asarray(mesh.vertices, np.float64),
            faces=np.asarray(mesh.faces, np.int64),
        )
        command = [sys.executable, "-c", _WORKER, str(source), json.dumps(kwargs), str(target)]
        try:
            subprocess.run(command, check=True, capture_output=True, timeout=config.timeout)
        except subprocess.TimeoutExpired:
            log.warning("CoACD took over %.0f s; using the convex hull", config.timeout)
            return None, f"took over {config.timeout:.0f} s"
        except subprocess.CalledProcessError as exc:
            log.warning("CoACD failed (%s); using the convex hull", exc.stderr.decode()[-200:])
            return None, f"failed (exit status {exc.returncode})"
        with np.load(target) as data:
            parts = [data[name] for name in sorted(data.files, key=lambda n: int(n[4:]))]
    parts = [p for p in parts if len(p) >= 4]
    if not parts:
        log.warning("CoACD returned no usable parts; using the convex hull")
        return None, "returned no usable parts"
    return parts, ""
