"""Parallel-jaw gripper model: opening range, finger contact model, force limit, geometry.

Geometry is expressed in the grasp frame (DESIGN.md section 3: origin at the jaw center, x the
closing axis, z the approach direction, y = z × x) as boxes: two fingers at the opening width
and a palm behind them. A finger's pad is centered on the closing line and extends
``finger_radius`` past it along the approach; the finger runs back along -z to the palm.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from dexnet.config import DexnetModel
from dexnet.errors import ConfigError
from dexnet.grasps import InvalidGraspError, ParallelJawGrasp

__all__ = ["Box", "Contacts", "ParallelJawGripper"]


class Box(DexnetModel):
    """An axis-aligned box in the grasp frame: ``center`` (3,) and full ``size`` (3,), meters."""

    center: tuple[float, float, float]
    size: tuple[float, float, float]

    def corners(self) -> np.ndarray:
        """(8, 3) float64 corner points, grasp frame."""
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        return np.asarray(self.center) + 0.5 * signs * np.asarray(self.size)


class Contacts(BaseModel):
    """The two jaw contacts of a closed grasp, object frame.

    Attributes
    ----------
    points : (2, 3) float64
        Contact points, meters.
    normals : (2, 3) float64
        Outward unit surface normals.
    directions : (2, 3) float64
        Closing direction of each jaw (unit), i.e. the direction its force pushes.
    """

    model_config = ConfigDict(frozen=True, arbitrary_types_allowed=True)
    points: np.ndarray
    normals: np.ndarray
    directions: np.ndarray

    @property
    def width(self) -> float:
        """Distance between the contacts, meters."""
        return float(np.linalg.norm(self.points[1] - self.points[0]))


class ParallelJawGripper(DexnetModel):
    """A parallel-jaw gripper. Defaults are the ABB YuMi of Dex-Net 2.0 (orig params.json).

    All lengths in meters, forces in newtons.
    """

    name: str = Field("yumi", description="Name used in datasets and reports.")
    min_width: float = Field(0.0, ge=0, description="Jaws stop at this separation.")
    max_width: float = Field(0.05, gt=0, description="Opening width; jaws open fully first.")
    finger_radius: float = Field(0.01, gt=0, description="Pad radius: soft-finger torsion, disc.")
    force_limit: float = Field(20.0, gt=0, description="Per-finger force limit (N).")
    finger_model: Literal["point", "disc"] = Field(
        "point", description="Contact search: one ray per jaw, or a disc of finger_radius."
    )
    finger_thickness: float = Field(0.01, gt=0, description="Finger size along the axis.")
    finger_width: float = Field(0.02, gt=0, description="Finger size along grasp y.")
    finger_length: float = Field(0.03, gt=0, description="Finger size along the approach.")
    palm_depth: float = Field(0.03, gt=0, description="Palm size along the approach.")
    palm_width: float = Field(0.04, gt=0, description="Palm size along grasp y.")
    approach_distance: float = Field(
        0.05, ge=0, description="Straight approach before the grasp pose, checked for collision."
    )

    @model_validator(mode="after")
    def _check_widths(self) -> ParallelJawGripper:
        if self.min_width >= self.max_width:
            raise ValueError(
                f"min_width ({self.min_width}) must be below max_width ({self.max_width})"
            )
        if self.finger_radius > self.finger_length:
            raise ValueError(
                f"finger_radius ({self.finger_radius}) exceeds finger_length ({self.finger_length})"
            )
        return self

    @classmethod
    def yumi(cls) -> ParallelJawGripper:
        """The YuMi preset: 0–0.05 m opening, 0.01 m fingers, 20 N (Dex-Net 2.0)."""
        return cls()

    @classmethod
    def from_params(cls, params: str | Path | dict, **overrides) -> ParallelJawGripper:
        """Gripper from the original ``params.json`` (a path, a folder holding it, or a dict).

        Keys read: ``min_width``, ``max_width``, ``finger_radius``, ``force_limit``; the other
        fields keep their defaults unless given in ``overrides``.

        Parameters
        ----------
        params : str, Path or dict
            A ``params.json`` file, a folder holding one (the folder name becomes the
            gripper's ``name``), or the parsed dictionary. Widths and radius in meters,
            force limit in newtons.
        **overrides
            Field values that replace the file's values and the defaults.

        Returns
        -------
        ParallelJawGripper

        Raises
        ------
        ConfigError
            Missing file, invalid JSON, missing keys or invalid values.
        """
        name = "custom"
        if not isinstance(params, dict):
            path = Path(params)
            if path.is_dir():
                name = path.name
                path = path / "params.json"
            try:
                params = json.loads(path.read_text())
            except FileNotFoundError as exc:
                raise ConfigError(f"{path}: no such gripper params file") from exc
            except json.JSONDecodeError as exc:
                raise ConfigError(f"{path}: not valid JSON ({exc})") from exc
        keys = ("min_width", "max_width", "finger_radius", "force_limit")
        missing = [k for k in keys if k not in params]
        if missing:
            raise ConfigError(f"gripper params lack {', '.join(missing)} (have {sorted(params)})")
        values = {"name": name, **{k: float(params[k]) for k in keys}, **overrides}
        try:
            return cls(**values)
        except ValueError as exc:
            raise ConfigError(f"invalid gripper params: {exc}") from exc

    # ----------------------------------------------------------------- geometry
    def finger_boxes(self, width: float | None = None) -> tuple[Box, Box]:
        """The two fingers at opening ``width`` (default ``max_width``), grasp frame."""
        width = self.max_width if width is None else width
        x = 0.5 * width + 0.5 * self.finger_thickness
        z = self.finger_radius - 0.5 * self.finger_length
        size = (self.finger_thickness, self.finger_width, self.finger_length)
        return Box(center=(-x, 0.0, z), size=size), Box(center=(x, 0.0, z), size=size)

    def palm_box(self) -> Box:
        """The palm behind the fingers, spanning the fully open fingers, grasp frame."""
        z = self.finger_radius - self.finger_length - 0.5 * self.palm_depth
        span = self.max_width + 2 * self.finger_thickness
        return Box(center=(0.0, 0.0, z), size=(span, self.palm_width, self.palm_depth))

    def collision_boxes(self, width: float | None = None, swept: bool = True) -> list[Box]:
        """Fingers and palm; with ``swept`` each is extended back by ``approach_distance``.

        Parameters
        ----------
        width : float, optional
            Opening width of the fingers, meters; None uses ``max_width``.
        swept : bool
            If True, extend every box by ``approach_distance`` along -z (the straight
            approach); the box keeps its front face.

        Returns
        -------
        list of Box
            Finger 1, finger 2 and palm, grasp frame, meters.
        """
        boxes = [*self.finger_boxes(width), self.palm_box()]
        if not swept or self.approach_distance == 0:
            return boxes
        d = self.approach_distance
        return [
            Box(
                center=(b.center[0], b.center[1], b.center[2] - d / 2),
                size=(b.size[0], b.size[1], b.size[2] + d),
            )
            for b in boxes
        ]

    # ----------------------------------------------------------------- closing
    def check_grasp(self, grasp: ParallelJawGrasp) -> None:
        """Raise :class:`InvalidGraspError` if the gripper cannot open to the grasp's width."""
        if grasp.width > self.max_width * (1 + 1e-9):
            raise InvalidGraspError(
                f"grasp width {grasp.width:.4g} m exceeds the {self.name} gripper's maximum "
                f"opening {self.max_width:.4g} m"
            )

    def contacts(self, obj, grasp: ParallelJawGrasp) -> Contacts | None:
        """Close the jaws of ``grasp`` on ``obj``; the contacts, or None if they miss.

        Parameters
        ----------
        obj : GraspableObject
            Object with ``.mesh`` in the object frame.
        grasp : ParallelJawGrasp
            Grasp in the object frame; the jaws open to ``grasp.width`` first.

        Returns
        -------
        Contacts or None
            None when a jaw closes without touching the object or starts inside it.
        """
        from dexnet.geometry.mesh_rays import caster_for
        from dexnet.grippers.closing import close_jaws

        self.check_grasp(grasp)
        result = close_jaws(
            caster_for(obj),
            grasp.center[None],
            grasp.axis[None],
            np.array([grasp.width]),
            self.min_width,
            self.finger_model,
            self.finger_radius,
        )
        if not result.found[0]:
            return None
        return Contacts(
            points=result.points[0], normals=result.normals[0], directions=result.directions[0]
        )
