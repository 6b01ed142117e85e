"""What a policy returns: the chosen grasp in the image and in 3D, its quality, alternatives.

JSON form (:meth:`GraspAction.to_dict`), shared by ``dexnet plan --json`` and the service::

    {"policy": "cem", "gripper": "yumi", "declined": false, "q": 0.91,
     "grasp": {"type": "parallel_jaw", "center_px": [u, v], "angle": rad, "depth": m,
               "width": px, "width_m": m},
     "pose": [[4 x 4]],            # T_camera_grasp, OpenCV camera frame, meters
     "timing": {"sample": s, "score": s, ..., "total": s},
     "top_k": [{"grasp": ..., "pose": ..., "q": ...}, ...]}

Suction grasps have ``"type": "suction"``, ``center_px``, ``angle`` (in-plane direction of
the approach), ``approach_angle`` (to the optical axis), ``depth`` and ``approach`` (3,).
A calibrated composite policy reports the calibrated probability as ``"q"`` and the member
policy's own q as ``"q_raw"``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dexnet.render.image_grasps import ImageGraspBatch, ImageSuctionGraspBatch

__all__ = ["GraspAction"]


@dataclass(frozen=True)
class GraspAction:
    """A planned grasp.

    Attributes
    ----------
    grasp : ImageGraspBatch or ImageSuctionGraspBatch
        The image grasp, a batch of length 1 (DESIGN.md section 3 conventions).
    pose : (4, 4) float64
        ``T_camera_grasp``: grasp frame in the OpenCV camera frame, meters (parallel jaw:
        x = grasp axis, z = approach; suction: z = approach, origin at the contact).
    q : float or None
        Predicted probability of success (None for the uniform random policy).
    gripper : str
        Name of the gripper that executes it (``"yumi"``, ``"suction"``, ...).
    policy : str
        Registry name of the policy that planned it.
    width_m : float or None
        Parallel jaw: opening width, meters; None for suction.
    declined : bool
        True when q is below the policy's confidence threshold: do not execute.
    timing : dict of str to float
        Seconds per stage and ``"total"``.
    top_k : tuple of GraspAction
        The best actions, this one first (empty on the alternatives themselves).
    q_raw : float or None
        The planning policy's own q when a calibrated composite replaced ``q`` by the
        calibrated probability of success (:mod:`dexnet.policy.calibration`); else None.
    support : dict or None
        Whether the chosen grasp stands on depth the sensor measured (issue 23): parallel
        jaw ``{"measured": bool}`` (both contacts on measured depth of one mask component);
        suction ``{"measured": bool, "footprint_missing": fraction}`` (the cup's footprint on
        measured object pixels); ``"image_missing"``: the image's fraction of missing pixels.
        None when not computed.
    """

    grasp: ImageGraspBatch | ImageSuctionGraspBatch
    pose: NDArray[np.float64]
    q: float | None
    gripper: str
    policy: str
    width_m: float | None = None
    declined: bool = False
    timing: dict[str, float] = field(default_factory=dict)
    top_k: tuple[GraspAction, ...] = ()
    q_raw: float | None = None
    support: dict[str, Any] | None = None

    @property
    def kind(self) -> str:
        """``"parallel_jaw"`` or ``"suction"``."""
        return "suction" if isinstance(self.grasp, ImageSuctionGraspBatch) else "parallel_jaw"

    @property
    def center_px(self) -> NDArray[np.float64]:
        """(2,) ``(u, v)`` of the grasp center (suction: the contact)."""
        return self.grasp.centers[0]

    @property
    def angle(self) -> float:
        """In-plane angle, radians from +u towards +v."""
        return float(self.grasp.angles[0])

    @property
    def depth(self) -> float:
        """Camera-frame z of the grasp center, meters."""
        return float(self.grasp.depths[0])

    def grasp_dict(self) -> dict[str, Any]:
        """The image grasp as a JSON-ready dict (see the module docstring)."""
        g = self.grasp
        out: dict[str, Any] = {
            "type": self.kind,
            "center_px": [float(g.centers[0, 0]), float(g.centers[0, 1])],
            "angle": float(g.angles[0]),
            "depth": float(g.depths[0]),
        }
        if isinstance(g, ImageSuctionGraspBatch):
            out["approach_angle"] = float(g.approach_angles[0])
            out["approach"] = [float(x) for x in self.pose[:3, 2]]
        else:
            out["width"] = float(g.widths[0])
            out["width_m"] = self.width_m
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (plain floats and lists; see the module docstring)."""
        out = {
            "policy": self.policy,
            "gripper": self.gripper,
            "declined": self.declined,
            "q": None if self.q is None else float(self.q),
            "grasp": self.grasp_dict(),
            "pose": np.asarray(self.pose, dtype=np.float64).tolist(),
            "timing": {k: float(v) for k, v in self.timing.items()},
        }
        if self.q_raw is not None:
            out["q_raw"] = float(self.q_raw)
        if self.support is not None:
            out["support"] = dict(self.support)
        out["top_k"] = [
            {
                "grasp": a.grasp_dict(),
                "pose": np.asarray(a.pose).tolist(),
                "q": None if a.q is None else float(a.q),
                "gripper": a.gripper,
                **({} if a.q_raw is None else {"q_raw": float(a.q_raw)}),
            }
            for a in self.top_k
        ]
        return out
