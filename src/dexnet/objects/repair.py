"""Repair what can be repaired in a triangle mesh, and report what cannot.

Repairs, in order: merge coincident vertices, drop degenerate triangles (repeated indices or
zero area), drop duplicate triangles, drop unreferenced vertices, make the winding consistent
and the normals point outward, fill small holes. What remains wrong (open boundaries,
non-manifold edges) is reported in :class:`RepairReport` so callers can choose a stated
approximation (see :mod:`dexnet.objects.mass`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import trimesh

from dexnet.constants import DEGENERATE_AREA_TOL, MERGE_VERTEX_TOL
from dexnet.errors import InvalidMeshError

__all__ = ["RepairReport", "repair_mesh"]


@dataclass(frozen=True)
class RepairReport:
    """What :func:`repair_mesh` changed and what it could not fix.

    Attributes
    ----------
    merged_vertices : int
        Vertices removed by merging coincident ones (closer than ``MERGE_VERTEX_TOL``).
    degenerate_faces : int
        Triangles dropped for repeated vertex indices or area below ``DEGENERATE_AREA_TOL``.
    duplicate_faces : int
        Triangles dropped because another triangle has the same three vertices.
    unreferenced_vertices : int
        Vertices dropped because no triangle used them.
    flipped_faces : int
        Triangles whose winding was reversed to make the surface consistently outward.
    filled_holes : bool
        Whether hole filling changed the mesh.
    watertight : bool
        Every edge is shared by exactly two triangles after repair.
    winding_consistent : bool
        Neighbouring triangles agree on orientation after repair.
    issues : tuple of str
        Human-readable problems that remain (empty when the mesh is a clean closed surface).
    """

    merged_vertices: int = 0
    degenerate_faces: int = 0
    duplicate_faces: int = 0
    unreferenced_vertices: int = 0
    flipped_faces: int = 0
    filled_holes: bool = False
    watertight: bool = True
    winding_consistent: bool = True
    issues: tuple[str, ...] = field(default_factory=tuple)

    @property
    def changed(self) -> bool:
        """Whether any repair modified the mesh."""
        return bool(
            self.merged_vertices
            or self.degenerate_faces
            or self.duplicate_faces
            or self.unreferenced_vertices
            or self.flipped_faces
            or self.filled_holes
        )

    def summary(self) -> str:
        """One line describing the repairs and remaining issues."""
        parts = [
            f"{n} {what}"
            for n, what in (
                (self.merged_vertices, "vertices merged"),
                (self.degenerate_faces, "degenerate faces dropped"),
                (self.duplicate_faces, "duplicate faces dropped"),
                (self.unreferenced_vertices, "unreferenced vertices dropped"),
                (self.flipped_faces, "faces flipped"),
            )
            if n
        ]
        if self.filled_holes:
            parts.append("holes filled")
        text = ", ".join(parts) if parts else "no repairs needed"
        if self.issues:
            text += "; remaining: " + "; ".join(self.issues)
        return text


def repair_mesh(mesh: trimesh.Trimesh, name: str = "mesh") -> tuple[trimesh.Trimesh, RepairReport]:
    """Return a repaired copy of ``mesh`` and a report of what was done.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Input mesh, any units; it is not modified.
    name : str
        Used in error messages.

    Returns
    -------
    repaired : trimesh.Trimesh
        Cleaned mesh (vertex order may differ from the input).
    report : RepairReport
        Counts of each repair and the problems that remain.

    Raises
    ------
    InvalidMeshError
        Nothing is left after dropping degenerate triangles (the mesh has no area).
    """
    out = trimesh.Trimesh(vertices=mesh.vertices.copy(), faces=mesh.faces.copy(), process=False)
    n_vertices = len(out.vertices)
    out.merge_vertices(digits_vertex=_digits(MERGE_VERTEX_TOL))
    merged = n_vertices - len(out.vertices)

    repeated = (
        (out.faces[:, 0] == out.faces[:, 1])
        | (out.faces[:, 1] == out.faces[:, 2])
        | (out.faces[:, 0] == out.faces[:, 2])
    )
    keep = ~repeated & (out.area_faces > DEGENERATE_AREA_TOL)
    degenerate = int((~keep).sum())
    if not keep.any():
        raise InvalidMeshError(f"{name}: every triangle is degenerate (the mesh has no area)")
    out.update_faces(keep)

    unique = trimesh.grouping.unique_rows(np.sort(out.faces, axis=1))[0]
    duplicates = len(out.faces) - len(unique)
    if duplicates:
        mask = np.zeros(len(out.faces), dtype=bool)
        mask[unique] = True
        out.update_faces(mask)

    n_vertices = len(out.vertices)
    out.remove_unreferenced_vertices()
    unreferenced = n_vertices - len(out.vertices)

    filled = False
    if not out.is_watertight:
        n_faces = len(out.faces)
        trimesh.repair.fill_holes(out)
        filled = len(out.faces) != n_faces

    before = out.faces.copy()
    trimesh.repair.fix_normals(out, multibody=True)
    flipped = _count_flipped(before, out.faces)

    issues = []
    if not out.is_watertight:
        issues.append(f"not watertight ({_open_edge_count(out)} open or non-manifold edges)")
    if not out.is_winding_consistent:
        issues.append("winding could not be made consistent")
    if out.is_watertight and out.volume <= 0:
        issues.append("closed surface encloses no positive volume")
    report = RepairReport(
        merged_vertices=merged,
        degenerate_faces=degenerate,
        duplicate_faces=duplicates,
        unreferenced_vertices=unreferenced,
        flipped_faces=flipped,
        filled_holes=filled,
        watertight=bool(out.is_watertight),
        winding_consistent=bool(out.is_winding_consistent),
        issues=tuple(issues),
    )
    return out, report


def _digits(tolerance: float) -> int:
    """Decimal digits trimesh rounds to for a merge tolerance."""
    return round(-math.log10(tolerance))


def _count_flipped(before: np.ndarray, after: np.ndarray) -> int:
    """Count triangles whose vertex cycle was reversed, given the same face order."""
    if before.shape != after.shape:
        return 0
    same_cycle = np.zeros(len(before), dtype=bool)
    for shift in range(3):
        same_cycle |= (np.roll(before, shift, axis=1) == after).all(axis=1)
    return int((~same_cycle).sum())


def _open_edge_count(mesh: trimesh.Trimesh) -> int:
    """Number of distinct edges not shared by exactly two triangles."""
    counts = np.bincount(mesh.edges_unique_inverse, minlength=len(mesh.edges_unique))
    return int((counts != 2).sum())
