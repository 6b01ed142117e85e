"""Collision checks of a suction gripper's housing against an object and a table.

The housing is a cylinder of ``housing_radius`` on the approach line, starting at the cup
apex and running ``housing_length`` back against the approach; the straight approach over
``approach_distance`` sweeps the same cylinder, longer, so the swept check is one static
cylinder. The cup cone itself is checked by the seal model (:mod:`dexnet.contacts.suction_seal`).
"""

from __future__ import annotations

import fcl
import numpy as np
import trimesh

from dexnet.contacts.soft_finger import tangent_frames

__all__ = ["SuctionCollisionChecker"]


class SuctionCollisionChecker:
    """Housing collision queries of one suction gripper against one mesh, built once.

    Parameters
    ----------
    cup : SuctionGripper
    mesh : trimesh.Trimesh
        Object surface, meters, object frame.
    """

    def __init__(self, cup, mesh: trimesh.Trimesh):
        self.cup = cup
        bvh = fcl.BVHModel()
        bvh.beginModel(len(mesh.vertices), len(mesh.faces))
        bvh.addSubModel(np.asarray(mesh.vertices, np.float64), np.asarray(mesh.faces, np.int64))
        bvh.endModel()
        self._mesh = fcl.CollisionObject(bvh, fcl.Transform())
        self._length = cup.housing_length + cup.approach_distance
        self._cylinder = fcl.CollisionObject(
            fcl.Cylinder(cup.housing_radius, self._length), fcl.Transform()
        )
        self._request = fcl.CollisionRequest()

    def housing_axes(self, apexes: np.ndarray, approaches: np.ndarray):
        """Centers and rotations of the swept housing cylinders.

        Each cylinder (length ``housing_length + approach_distance``) starts at the apex and
        runs back against the approach direction.

        Parameters
        ----------
        apexes : (N, 3) float
            Cup apex positions, meters, object frame.
        approaches : (N, 3) float
            Approach directions, object frame; normalized here, must be nonzero.

        Returns
        -------
        centers : (N, 3) float64
            Cylinder centers, meters, object frame.
        rotations : (N, 3, 3) float64
            ``R_object_cylinder``: columns are two unit tangents and the unit approach, so
            the cylinder's z axis runs along the approach line.
        """
        v = np.asarray(approaches, dtype=np.float64).reshape(-1, 3)
        v = v / np.linalg.norm(v, axis=1, keepdims=True)
        t1, t2 = tangent_frames(v)
        rotation = np.stack([t1, t2, v], axis=-1)
        centers = np.asarray(apexes, dtype=np.float64).reshape(-1, 3) - 0.5 * self._length * v
        return centers, rotation

    def collides(self, apexes: np.ndarray, approaches: np.ndarray) -> np.ndarray:
        """Whether the swept housing behind each cup apex touches the object.

        Parameters
        ----------
        apexes : (N, 3) float
            Cup apex positions (e.g. ``SealBatch.apex``), meters, object frame.
        approaches : (N, 3) float
            Approach directions, object frame; normalized here.

        Returns
        -------
        (N,) bool
        """
        centers, rotation = self.housing_axes(apexes, approaches)
        out = np.zeros(len(centers), dtype=bool)
        for i, (c, R) in enumerate(zip(centers, rotation, strict=True)):
            self._cylinder.setTransform(fcl.Transform(R, c))
            out[i] = fcl.collide(self._cylinder, self._mesh, self._request, fcl.CollisionResult())
        return out

    def table_collides(
        self, apexes: np.ndarray, approaches: np.ndarray, T_table_obj: np.ndarray
    ) -> np.ndarray:
        """Whether the swept housing dips below the table plane z = 0 (exact for a cylinder).

        Parameters
        ----------
        apexes : (N, 3) float
            Cup apex positions, meters, object frame.
        approaches : (N, 3) float
            Approach directions, object frame; normalized here.
        T_table_obj : (4, 4) float
            Pose of the object on the table: maps object-frame points to the table (world)
            frame, z up, table plane z = 0, meters.

        Returns
        -------
        (N,) bool
            True where the lowest point of the swept cylinder lies below z = 0.
        """
        centers, rotation = self.housing_axes(apexes, approaches)
        T = np.asarray(T_table_obj, dtype=np.float64)
        axis = rotation[:, :, 2] @ T[:3, :3].T  # cylinder axis in the table frame
        mid = centers @ T[:3, :3].T + T[:3, 3]
        reach = self.cup.housing_radius * np.sqrt(np.clip(1 - axis[:, 2] ** 2, 0, 1))
        lowest = mid[:, 2] - 0.5 * self._length * np.abs(axis[:, 2]) - reach
        return lowest < 0
