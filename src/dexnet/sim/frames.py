"""Color pictures of a physics world at the moments of a trial, for replays of failures.

:class:`FrameRecorder` watches a trial (:func:`dexnet.sim.trials.observing`) and keeps one
RGB frame per event: ``approach`` (the hand at the grasp pose, or where the approach stopped),
``closed`` (jaws closed or seal formed, before lifting), ``lifted``, ``transported`` and
``end`` (the state the trial ended in, before the hands are parked). Frames are drawn by

- ``"mujoco"``: MuJoCo's offscreen renderer (``mujoco.Renderer``) on EGL or OSMesa;
  :func:`configure_mujoco_gl` must run before MuJoCo is first imported to pick the platform
  (the one our depth renderer uses, since PyOpenGL binds one platform per process). It runs
  in a thread of its own, so its OpenGL context never replaces the depth renderer's current
  context on the calling thread;
- ``"depth"``: the fallback, our depth renderer (:func:`dexnet.render.render`) of the
  world's meshes and the hand's geoms at their physics poses, colored by label and shaded by
  depth.

Both look at the same point from the same direction (:class:`FrameView`). Colors: the target
object red, the other objects from a palette, the gripper dark gray, the bin brown.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from dexnet.errors import ConfigError
from dexnet.sim import tolerances as tol
from dexnet.sim.model_ids import BIN, PJ_PARTS, SUCTION_PARTS, TABLE
from dexnet.sim.world import PhysicsWorld

__all__ = [
    "FRAME_EVENTS",
    "FrameRecorder",
    "FrameView",
    "configure_mujoco_gl",
    "frame_renderer",
]

#: Trial events (:mod:`dexnet.sim.trials`) that become frames, and the frames' names.
FRAME_EVENTS = {
    "approach": "approach",
    "closed": "closed",
    "lift": "lifted",
    "transport": "transported",
    "end": "end",
}
#: RGB in [0, 1]: the target, other objects (cycled), gripper, bin, table.
TARGET_COLOR = (0.85, 0.1, 0.1)
OBJECT_COLORS = (
    (0.12, 0.47, 0.71), (0.17, 0.63, 0.17), (1.0, 0.5, 0.05), (0.58, 0.4, 0.74),
    (0.55, 0.34, 0.29), (0.89, 0.47, 0.76), (0.74, 0.74, 0.13), (0.09, 0.75, 0.81),
)  # fmt: skip
GRIPPER_COLOR = (0.25, 0.25, 0.28)
BIN_COLOR = (0.6, 0.45, 0.3)
TABLE_COLOR = (0.8, 0.8, 0.78)
#: Near and far clipping distances of the MuJoCo frames, meters.
NEAR_CLIP, FAR_CLIP = 0.02, 10.0


def configure_mujoco_gl() -> str:
    """Set ``MUJOCO_GL`` (if unset) to the OpenGL platform of this process; return it.

    ``osmesa`` when the depth renderer is bound to OSMesa, else ``egl``. Takes effect only
    before MuJoCo is first imported (it reads the variable then).
    """
    from dexnet.render.backends.gl_context import current_platform

    if not os.environ.get("MUJOCO_GL"):
        os.environ["MUJOCO_GL"] = "osmesa" if current_platform() == "osmesa" else "egl"
    return os.environ["MUJOCO_GL"]


@dataclass(frozen=True)
class FrameView:
    """Where the frames look from: MuJoCo's free-camera parameters.

    Attributes
    ----------
    target : (3,) float
        The point looked at, meters, world frame.
    distance : float
        Meters from the target to the eye.
    azimuth : float
        Degrees about world z of the viewing direction (0: looking along +x).
    elevation : float
        Degrees of the viewing direction above the horizontal (negative: looking down).
    width, height : int
        Pixels (at most MuJoCo's default offscreen buffer, 640 × 480).
    """

    target: tuple[float, float, float]
    distance: float = 0.55
    azimuth: float = 120.0
    elevation: float = -35.0
    width: int = 640
    height: int = 480

    def eye(self) -> np.ndarray:
        """(3,) float64 camera center, meters, world frame."""
        az, el = np.radians(self.azimuth), np.radians(self.elevation)
        forward = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        return np.asarray(self.target, dtype=np.float64) - self.distance * forward

    @classmethod
    def around(cls, point: np.ndarray) -> FrameView:
        """A view of a grasp at ``point`` (3,) m, framing the lift and transport above it."""
        p = np.asarray(point, dtype=np.float64)
        return cls(target=(float(p[0]) + 0.04, float(p[1]), float(p[2]) + 0.07))


def _owner_colors(world: PhysicsWorld, target: str | None) -> np.ndarray:
    """(ngeom, 3) float RGB of every geom by its owner code."""
    owners = world.ids.geom_owner
    colors = np.tile(np.array(GRIPPER_COLOR), (len(owners), 1))
    keys = world.added_keys
    for g, code in enumerate(owners.tolist()):
        if code >= 0:
            is_target = keys[code] == target
            colors[g] = TARGET_COLOR if is_target else OBJECT_COLORS[code % len(OBJECT_COLORS)]
        elif code == BIN:
            colors[g] = BIN_COLOR
        elif code == TABLE:
            colors[g] = TABLE_COLOR
    return colors


class MujocoFrames:
    """MuJoCo's offscreen renderer, in a worker thread of its own.

    Raises whatever MuJoCo raises when it cannot create a context (see
    :func:`frame_renderer` for the fallback).
    """

    name = "mujoco"

    def __init__(self, world: PhysicsWorld, view: FrameView):
        configure_mujoco_gl()
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="mujoco-frames")
        self.view = view
        try:
            self._renderer = self._pool.submit(self._create, world).result()
        except BaseException:
            self._pool.shutdown()
            raise

    def _create(self, world: PhysicsWorld):
        import importlib

        from mujoco.rendering.classic import gl_context

        mujoco = world._mujoco
        platform = os.environ.get("MUJOCO_GL", "")
        chosen = getattr(gl_context, "_MUJOCO_GL", platform)
        if platform not in ("egl", "osmesa") or chosen == platform:
            return mujoco.Renderer(world.model, self.view.height, self.view.width)
        # MuJoCo was imported before MUJOCO_GL was set (it reads it once, on import): hand
        # the Renderer the context class of the configured platform while it is built
        wanted = importlib.import_module(f"mujoco.{platform}").GLContext
        saved = gl_context.GLContext
        gl_context.GLContext = wanted
        try:
            return mujoco.Renderer(world.model, self.view.height, self.view.width)
        finally:
            gl_context.GLContext = saved

    def draw(self, world: PhysicsWorld, target: str | None = None) -> np.ndarray:
        """(height, width, 3) uint8 RGB frame of the world now.

        Parameters
        ----------
        world : PhysicsWorld
            The world this renderer was made for (same compiled model), in its current
            state; not changed (visual model fields are restored after drawing).
        target : str, optional
            Object key drawn in the target color (others by their index).

        Returns
        -------
        (height, width, 3) uint8
            RGB image of :attr:`view`, ``view.height`` × ``view.width`` pixels.
        """
        return self._pool.submit(self._draw, world, target).result()

    def _draw(self, world: PhysicsWorld, target: str | None) -> np.ndarray:
        mujoco, model = world._mujoco, world.model
        camera = mujoco.MjvCamera()
        camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        camera.lookat[:] = self.view.target
        camera.distance = self.view.distance
        camera.azimuth = self.view.azimuth
        camera.elevation = self.view.elevation
        # visual-only model fields, restored after: colors; clipping planes (relative to the
        # model's extent, which the parked objects put at tens of meters, so the default
        # near plane would cut the bin away); a brighter headlight (the model has no lights)
        light, vmap = model.vis.headlight, model.vis.map
        saved = (model.geom_rgba.copy(), vmap.znear, vmap.zfar, light.ambient.copy(),
                 light.diffuse.copy())  # fmt: skip
        try:
            model.geom_rgba[:, :3] = _owner_colors(world, target)
            model.geom_rgba[:, 3] = 1.0
            model.geom_rgba[world.ids.geom_owner == BIN, 3] = 0.6  # see into the bin
            vmap.znear = NEAR_CLIP / model.stat.extent
            vmap.zfar = FAR_CLIP / model.stat.extent
            light.ambient[:] = 0.45
            light.diffuse[:] = 0.6
            self._renderer.update_scene(world.data, camera=camera)
            return self._renderer.render().copy()
        finally:
            model.geom_rgba[:] = saved[0]
            vmap.znear, vmap.zfar = saved[1], saved[2]
            light.ambient[:], light.diffuse[:] = saved[3], saved[4]

    def close(self) -> None:
        """Free the OpenGL context and stop the thread."""
        try:
            self._pool.submit(self._renderer.close).result()
        finally:
            self._pool.shutdown()


def _primitive(kind: int, size: np.ndarray, mujoco):
    import trimesh

    g = mujoco.mjtGeom
    if kind == g.mjGEOM_BOX:
        return trimesh.creation.box(extents=2.0 * size)
    if kind == g.mjGEOM_CYLINDER:
        return trimesh.creation.cylinder(radius=size[0], height=2.0 * size[1], sections=24)
    if kind == g.mjGEOM_SPHERE:
        return trimesh.creation.icosphere(subdivisions=1, radius=size[0])
    return None


class DepthFrames:
    """The fallback: our depth renderer of meshes and hand geoms, colored by label."""

    name = "depth"

    def __init__(self, world: PhysicsWorld, view: FrameView, backend: str = "auto"):
        from dexnet.geometry.intrinsics import CameraIntrinsics
        from dexnet.geometry.spherical import camera_pose_looking_at
        from dexnet.render.camera import Camera

        self.view, self.backend = view, backend
        focal = 0.5 * view.width / np.tan(np.radians(22.5))  # MuJoCo's 45° vertical fov ~
        intrinsics = CameraIntrinsics(
            fx=focal, fy=focal, cx=0.5 * (view.width - 1), cy=0.5 * (view.height - 1),
            width=view.width, height=view.height,
        )  # fmt: skip
        pose = camera_pose_looking_at(view.eye(), np.asarray(view.target, dtype=np.float64))
        self.camera = Camera.from_pose(intrinsics, pose)

    def _hand_items(self, world: PhysicsWorld) -> list:
        """(mesh, T_world_geom) of every gripper geom that is not parked."""
        mujoco, model, data = world._mujoco, world.model, world.data
        items = []
        for g in np.flatnonzero(np.isin(world.ids.geom_owner, PJ_PARTS + SUCTION_PARTS)):
            if data.geom_xpos[g, 2] > 0.5 * tol.PARK_HEIGHT:
                continue
            mesh = _primitive(int(model.geom_type[g]), np.asarray(model.geom_size[g]), mujoco)
            if mesh is None:
                continue
            T = np.eye(4)
            T[:3, :3] = np.asarray(data.geom_xmat[g]).reshape(3, 3)
            T[:3, 3] = data.geom_xpos[g]
            items.append((mesh, T))
        return items

    def draw(self, world: PhysicsWorld, target: str | None = None) -> np.ndarray:
        """(height, width, 3) uint8 RGB frame of the world now.

        Parameters
        ----------
        world : PhysicsWorld
            Its objects, unparked gripper geoms, table and bin, in their current poses
            (world frame); not changed.
        target : str, optional
            Object key drawn in the target color (others by their index).

        Returns
        -------
        (height, width, 3) uint8
            RGB image of :attr:`view`: label colors shaded by depth (nearer is brighter),
            white where nothing is hit.
        """
        from dexnet import render
        from dexnet.render.scene import Scene, SceneObject

        keys = list(world.keys)
        hand = self._hand_items(world)
        objects = [SceneObject(world.object(k).mesh, world.pose(k), name=k) for k in keys]
        objects += [SceneObject(m, T, name=f"hand:{i}") for i, (m, T) in enumerate(hand)]
        scene = Scene(objects=tuple(objects), table=True, bin=world.bin_mesh())
        depth, labels = render.render(scene, self.camera, backend=self.backend)
        palette = np.zeros((render.LABEL_FIRST_OBJECT + len(objects), 3))
        palette[render.LABEL_TABLE] = TABLE_COLOR
        palette[render.LABEL_BIN] = BIN_COLOR
        for i, key in enumerate(keys):
            index = world.added_keys.index(key)
            color = TARGET_COLOR if key == target else OBJECT_COLORS[index % len(OBJECT_COLORS)]
            palette[render.LABEL_FIRST_OBJECT + i] = color
        palette[render.LABEL_FIRST_OBJECT + len(keys) :] = GRIPPER_COLOR
        valid = depth > 0
        shade = np.ones_like(depth, dtype=np.float64)
        if valid.any():
            near, far = np.percentile(depth[valid], [1.0, 99.0])
            shade = 1.0 - 0.6 * np.clip((depth - near) / max(far - near, 1e-6), 0.0, 1.0)
        rgb = palette[np.minimum(labels, len(palette) - 1)] * shade[..., None]
        rgb[~valid] = 1.0
        return np.clip(255.0 * rgb, 0, 255).astype(np.uint8)

    def close(self) -> None:
        """Nothing to free (the depth renderer is process-wide)."""


def frame_renderer(world: PhysicsWorld, view: FrameView, prefer: str = "mujoco", backend="auto"):
    """A frame renderer: MuJoCo's if ``prefer`` is "mujoco" and it works, else the fallback.

    Parameters
    ----------
    world : PhysicsWorld
        The world to draw (MuJoCo's renderer is tried on it once).
    view : FrameView
        Camera target (meters, world frame), distance, angles (degrees) and image size.
    prefer : {"mujoco", "depth"}
        Renderer to try first; "depth" uses the fallback directly.
    backend : str
        Render backend of the fallback (:func:`dexnet.render.render`).

    Returns
    -------
    renderer : MujocoFrames or DepthFrames
        With ``draw(world, target) -> (H, W, 3) uint8`` and ``close()``.
    note : str
        Why MuJoCo's renderer was not used ('' if it was or was not asked for).

    Raises
    ------
    ConfigError
        ``prefer`` is neither "mujoco" nor "depth".
    """
    if prefer == "mujoco":
        try:
            renderer = MujocoFrames(world, view)
            renderer.draw(world)  # a context can be created yet fail to draw
            return renderer, ""
        except Exception as exc:  # any GL failure means: use the fallback
            note = f"MuJoCo cannot render here ({type(exc).__name__}: {exc}); depth frames"
            return DepthFrames(world, view, backend), note
    if prefer != "depth":
        raise ConfigError(f"unknown frame renderer {prefer!r}; known: mujoco, depth")
    return DepthFrames(world, view, backend), ""


@dataclass
class FrameRecorder:
    """A trial observer that keeps one frame per :data:`FRAME_EVENTS` event.

    Use with :func:`dexnet.sim.trials.observing`; ``frames`` maps frame names to
    (height, width, 3) uint8 RGB images in the order taken.
    """

    renderer: object
    target: str | None = None
    frames: dict[str, np.ndarray] = field(default_factory=dict)

    def __call__(self, world: PhysicsWorld, event: str) -> None:
        """Draw a frame if ``event`` is one of :data:`FRAME_EVENTS`."""
        name = FRAME_EVENTS.get(event)
        if name is not None:
            self.frames[name] = self.renderer.draw(world, self.target)
