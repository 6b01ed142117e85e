"""Collision checks of a parallel-jaw gripper against an object and a table (linear approach).

The gripper is three boxes in the grasp frame (DESIGN.md section 3: origin at the jaw center,
x the closing axis, z the approach, y = z × x): two fingers at the opening width and the palm
(:meth:`ParallelJawGripper.collision_boxes`). The gripper reaches the grasp pose by a straight
motion along +z over ``approach_distance``; the volume a box sweeps on the way is the box
extended back along -z by that distance, so the swept check is a static check of longer boxes.

At a valid grasp pose the open fingers straddle the object: the object lies between them and
touches no box. A box collides when it intersects the object's surface (python-fcl, a BVH of
the mesh built once) or, for watertight meshes, lies wholly inside the solid (one ray from the
box center leaves the surface first: the inside rule of :func:`dexnet.grippers.closing.close_jaws`).

The table is the infinite half-space z ≤ 0 of the table frame; a box collides with it when one
of its corners lies below z = 0 (exact for boxes, which are convex).
"""

from __future__ import annotations

import fcl
import numpy as np
import trimesh

from dexnet.geometry.mesh_rays import MeshRayCaster

__all__ = ["BOX_NAMES", "GripperCollisionChecker"]

#: Order of the boxes in per-box results: jaw 1 finger (-x), jaw 2 finger (+x), palm.
BOX_NAMES = ("finger_1", "finger_2", "palm")

_CHECK_ORDER = np.array([2, 0, 1])  # box indices in the order fcl is asked

#: Direction of the inside-test ray from a box center (object frame); any fixed direction works
#: for a closed mesh, an irrational-looking one avoids grazing axis-aligned faces and edges.
_INSIDE_RAY = np.array([0.5773, 0.5774, 0.5775]) / np.linalg.norm([0.5773, 0.5774, 0.5775])


class GripperCollisionChecker:
    """Collision queries of one gripper against one mesh (and tables), built once.

    Parameters
    ----------
    gripper : ParallelJawGripper
        Gripper whose :meth:`collision_boxes` are checked.
    mesh : trimesh.Trimesh
        Object surface, meters, object frame. Treated as a solid for the inside test, which
        needs a watertight mesh; an open mesh gets surface-intersection checks only.

    Notes
    -----
    python-fcl queries one pair at a time, so a batch of N poses makes up to 3N calls into fcl
    (about 2e5 box-vs-mesh queries per second on these machines). Boxes whose bounding box
    misses the mesh's bounding box are skipped without calling fcl.
    """

    def __init__(self, gripper, mesh: trimesh.Trimesh):
        self.gripper = gripper
        self.mesh = mesh
        vertices = np.asarray(mesh.vertices, dtype=np.float64)
        faces = np.asarray(mesh.faces, dtype=np.int64)
        bvh = fcl.BVHModel()
        bvh.beginModel(len(vertices), len(faces))
        bvh.addSubModel(vertices, faces)
        bvh.endModel()
        self._mesh_object = fcl.CollisionObject(bvh, fcl.Transform())
        self._request = fcl.CollisionRequest()
        self._bounds = np.asarray(mesh.bounds, dtype=np.float64)  # (2, 3)
        self._caster = MeshRayCaster(mesh) if mesh.is_watertight else None
        self._box_objects: dict[bool, list[fcl.CollisionObject]] = {}
        self._geometry: dict[bool, tuple[np.ndarray, np.ndarray]] = {}  # open centers, sizes

    # ------------------------------------------------------------------ geometry
    def box_geometry(
        self, n: int, width: float | np.ndarray | None = None, swept: bool = True
    ) -> tuple[np.ndarray, np.ndarray]:
        """Centers and sizes of the three boxes for ``n`` poses.

        Parameters
        ----------
        n : int
            Batch size.
        width : float or (n,) float, optional
            Opening width of each pose, meters; default ``gripper.max_width``.
        swept : bool
            Extend each box back along -z by ``approach_distance``.

        Returns
        -------
        centers : (n, 3, 3) float64
            Box centers, meters, grasp frame, in :data:`BOX_NAMES` order.
        sizes : (3, 3) float64
            Full box sizes, meters (independent of the width).
        """
        g = self.gripper
        width = g.max_width if width is None else width
        widths = np.broadcast_to(np.asarray(width, dtype=np.float64), (n,))
        if swept not in self._geometry:
            boxes = g.collision_boxes(g.max_width, swept)
            self._geometry[swept] = (np.array([b.center for b in boxes]),
                                     np.array([b.size for b in boxes]))  # fmt: skip
        open_centers, sizes = self._geometry[swept]
        centers = np.broadcast_to(open_centers, (n, 3, 3)).copy()
        shift = 0.5 * (widths - g.max_width)  # fingers move out by half the extra width
        centers[:, 0, 0] -= shift
        centers[:, 1, 0] += shift
        return centers, sizes.copy()

    def _objects(self, swept: bool) -> list[fcl.CollisionObject]:
        """The three fcl box objects (made once per ``swept`` flag, then re-posed)."""
        if swept not in self._box_objects:
            _, sizes = self.box_geometry(1, swept=swept)
            self._box_objects[swept] = [
                fcl.CollisionObject(fcl.Box(*size), fcl.Transform()) for size in sizes
            ]
        return self._box_objects[swept]

    # ------------------------------------------------------------------ object
    def box_collisions(
        self,
        T_obj_grasp: np.ndarray,
        width: float | np.ndarray | None = None,
        swept: bool = True,
        stop_at_first: bool = False,
    ) -> np.ndarray:
        """Which boxes of each gripper pose collide with the object.

        Parameters
        ----------
        T_obj_grasp : (N, 4, 4) or (4, 4) float
            Gripper poses (grasp frames), object frame.
        width : float or (N,) float, optional
            Opening width, meters; default ``gripper.max_width``.
        swept : bool
            Check the volume swept along the approach, not only the final pose.
        stop_at_first : bool
            Skip a pose's remaining boxes once one collides (their entries stay False).

        Returns
        -------
        (N, 3) bool
            Per pose, per box in :data:`BOX_NAMES` order.
        """
        T = np.asarray(T_obj_grasp, dtype=np.float64).reshape(-1, 4, 4)
        n = len(T)
        centers, sizes = self.box_geometry(n, width, swept)
        R = T[:, :3, :3]
        world_centers = np.einsum("nij,nbj->nbi", R, centers) + T[:, None, :3, 3]  # (N, 3, 3)
        # world-aligned half extents of each rotated box: |R| @ (size / 2)
        half = np.einsum("nij,bj->nbi", np.abs(R), 0.5 * sizes)
        near = np.all(
            (world_centers + half >= self._bounds[0]) & (world_centers - half <= self._bounds[1]),
            axis=-1,
        )  # (N, 3): bounding boxes overlap, so fcl must decide
        hits = np.zeros((n, 3), dtype=bool)
        objects = self._objects(swept)
        # pose by pose, palm first (it collides most often, so early exits come sooner)
        poses, slots = np.nonzero(near[:, _CHECK_ORDER])
        hit_pose = -1
        for i, b in zip(poses.tolist(), _CHECK_ORDER[slots].tolist(), strict=True):
            if stop_at_first and i == hit_pose:
                continue
            box = objects[b]
            box.setRotation(R[i])
            box.setTranslation(world_centers[i, b])
            if fcl.collide(box, self._mesh_object, self._request, fcl.CollisionResult()):
                hits[i, b] = True
                hit_pose = i
        if self._caster is not None:
            # a box that misses the surface is wholly inside or outside; only one whose
            # bounding box lies within the mesh's can be inside
            within = np.all(
                (world_centers - half >= self._bounds[0])
                & (world_centers + half <= self._bounds[1]),
                axis=-1,
            )
            hits |= self._centers_inside(world_centers, within & ~hits)
        return hits

    def _centers_inside(self, world_centers: np.ndarray, mask: np.ndarray) -> np.ndarray:
        """(N, 3) bool: masked box centers lie inside the solid (the first face hit is left)."""
        inside = np.zeros(mask.shape, dtype=bool)
        if not mask.any():
            return inside
        origins = world_centers[mask]
        directions = np.broadcast_to(_INSIDE_RAY, origins.shape)
        _, face, normal = self._caster.first_hit(origins, directions)
        inside[mask] = (face >= 0) & (np.nan_to_num(normal) @ _INSIDE_RAY > 0)
        return inside

    def collides(
        self,
        T_obj_grasp: np.ndarray,
        width: float | np.ndarray | None = None,
        swept: bool = True,
    ) -> np.ndarray:
        """Whether each gripper pose (or its approach) collides with the object.

        Parameters
        ----------
        T_obj_grasp : (N, 4, 4) or (4, 4) float
            Gripper poses (grasp frames), object frame.
        width : float or (N,) float, optional
            Opening width, meters; default ``gripper.max_width``.
        swept : bool
            Check the volume swept along the approach, not only the final pose.

        Returns
        -------
        (N,) bool
        """
        return self.box_collisions(T_obj_grasp, width, swept, stop_at_first=True).any(axis=1)

    # ------------------------------------------------------------------ table
    def table_box_collisions(
        self,
        T_obj_grasp: np.ndarray,
        T_table_obj: np.ndarray,
        width: float | np.ndarray | None = None,
        swept: bool = True,
    ) -> np.ndarray:
        """Which boxes of each gripper pose reach below the table plane.

        Parameters
        ----------
        T_obj_grasp : (N, 4, 4) or (4, 4) float
            Gripper poses, object frame.
        T_table_obj : (4, 4) or (N, 4, 4) float
            Object pose in the table frame (table plane z = 0, z up), e.g. a stable pose's
            ``T_table_obj``.
        width : float or (N,) float, optional
            Opening width, meters; default ``gripper.max_width``.
        swept : bool
            Check the volume swept along the approach, not only the final pose.

        Returns
        -------
        (N, 3) bool
            Per pose, per box in :data:`BOX_NAMES` order.
        """
        T = np.asarray(T_obj_grasp, dtype=np.float64).reshape(-1, 4, 4)
        centers, sizes = self.box_geometry(len(T), width, swept)
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        corners = centers[:, :, None, :] + 0.5 * signs * sizes[None, :, None, :]  # (N, 3, 8, 3)
        T_table_grasp = np.asarray(T_table_obj, dtype=np.float64) @ T
        # only the table-frame z of each corner matters: row 2 of T_table_grasp
        z = (
            np.einsum("nj,nbkj->nbk", T_table_grasp[:, 2, :3], corners)
            + T_table_grasp[:, None, None, 2, 3]
        )
        return (z < 0.0).any(axis=-1)

    def table_collides(
        self,
        T_obj_grasp: np.ndarray,
        T_table_obj: np.ndarray,
        width: float | np.ndarray | None = None,
        swept: bool = True,
    ) -> np.ndarray:
        """Whether each gripper pose (or its approach) reaches below the table plane.

        Parameters are those of :meth:`table_box_collisions`.

        Returns
        -------
        (N,) bool
        """
        return self.table_box_collisions(T_obj_grasp, T_table_obj, width, swept).any(axis=1)
