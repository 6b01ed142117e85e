"""OpenGL 3.3 rasterizer on Mesa's CPU llvmpipe: depth and labels in one pass.

Each fragment writes ``(z_camera, label)`` into a single-sample float32 RG target; the
camera-frame z is a perspective-correct varying, so a pixel's depth is the exact depth of the
surface at the pixel center up to float32 round-off (no depth-buffer linearization). The
24-bit depth buffer only decides which surface is nearest. The projection matrix maps the
OpenCV camera frame straight to clip space, with pixel ``(u, v)`` centered at window
coordinate ``(u + 0.5, v + 0.5)``, so image row 0 is read first and nothing is flipped.

The context is offscreen: ``egl`` (surfaceless EGL, no extra package on a Linux image with
Mesa) or ``osmesa`` (``libOSMesa``); ``opengl`` takes the first of the two that works. The
renderer draws into its own framebuffers, so the images are the same on either; see
:mod:`dexnet.render.backends.gl_context`. Contexts are per process and per thread (each
thread that renders gets its own); a spawned worker creates its own, a forked child of a
process that has one cannot render (Mesa's threads are not forked) and says so.
"""

from __future__ import annotations

import os
import threading
import weakref
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dexnet.errors import BackendUnavailableError, RenderError
from dexnet.render.backends import Backend, RenderItem
from dexnet.render.backends.frustum import visible_depth_range
from dexnet.render.backends.gl_context import EGLContext, OSMesaContext
from dexnet.render.tolerances import GPU_MESH_CACHE_SIZE

__all__ = ["EGLBackend", "OSMesaBackend", "OpenGLBackend", "projection_matrix"]

_CONTEXTS = {"egl": EGLContext, "osmesa": OSMesaContext}
_current_on_thread = threading.local()  # .context: the context last made current here

_VERTEX_SHADER = """#version 330 core
layout(location = 0) in vec3 position;
uniform mat4 projection;
uniform mat4 model_view;
out float camera_z;
void main() {
    vec4 p = model_view * vec4(position, 1.0);
    camera_z = p.z;
    gl_Position = projection * p;
}
"""
_FRAGMENT_SHADER = """#version 330 core
in float camera_z;
uniform float label;
layout(location = 0) out vec2 depth_label;
void main() { depth_label = vec2(camera_z, label); }
"""


def projection_matrix(intrinsics, near: float, far: float) -> NDArray[np.float32]:
    """(4, 4) float32 clip-from-camera matrix for an OpenCV camera frame.

    ``x_ndc = 2 (u + 0.5) / width - 1`` and ``y_ndc = 2 (v + 0.5) / height - 1`` with
    ``(u, v)`` the pixel coordinates of :class:`~dexnet.geometry.CameraIntrinsics`; camera z
    in ``[near, far]`` maps to ``z_ndc`` in ``[-1, 1]``; ``w_clip = z``.

    Parameters
    ----------
    intrinsics : CameraIntrinsics
        ``fx, fy, skew, cx, cy`` and ``width, height``, pixels.
    near, far : float
        Camera-frame z of the near and far clipping planes, meters, ``0 < near < far``
        (not checked).

    Returns
    -------
    (4, 4) float32
        Maps homogeneous camera-frame points (meters, OpenCV frame: x right, y down,
        z forward) to clip coordinates; pixel ``(u, v)`` lands at window coordinate
        ``(u + 0.5, v + 0.5)``, so the read-back image starts with row ``v = 0``.
    """
    w, h = intrinsics.width, intrinsics.height
    return np.array(
        [
            [2 * intrinsics.fx / w, 2 * intrinsics.skew / w, 2 * (intrinsics.cx + 0.5) / w - 1, 0],
            [0, 2 * intrinsics.fy / h, 2 * (intrinsics.cy + 0.5) / h - 1, 0],
            [0, 0, (far + near) / (far - near), -2 * far * near / (far - near)],
            [0, 0, 1, 0],
        ],
        dtype=np.float32,
    )


@dataclass
class _GpuMesh:
    ref: weakref.ref
    key: int
    vao: int
    buffers: tuple[int, int]
    count: int


class _Renderer:
    """A context with a shader program, framebuffers and uploaded meshes."""

    def __init__(self, platforms: Sequence[str]) -> None:
        reasons = []
        for platform in platforms:
            try:
                self.context = _CONTEXTS[platform]()
                break
            except BackendUnavailableError as error:
                reasons.append(f"{platform}: {error}" if len(platforms) > 1 else str(error))
        else:
            raise BackendUnavailableError("; ".join(reasons))
        _current_on_thread.context = self.context  # contexts are made current when created
        from OpenGL import GL  # after the context: PYOPENGL_PLATFORM is set by then

        self.gl = gl = GL
        self.platform = self.context.platform
        self.description = (
            f"OpenGL on {self.context.description}, "
            f"{gl.glGetString(gl.GL_RENDERER).decode(errors='replace')}"
        )
        self.program = self._link_program()
        self.uniforms = {
            name: gl.glGetUniformLocation(self.program, name)
            for name in ("projection", "model_view", "label")
        }
        self.framebuffers: dict[tuple[int, int], tuple[int, int, int, NDArray]] = {}
        self.meshes: OrderedDict[int, _GpuMesh] = OrderedDict()

    def _link_program(self) -> int:
        gl = self.gl
        program = gl.glCreateProgram()
        for source, kind in [(_VERTEX_SHADER, gl.GL_VERTEX_SHADER),
                             (_FRAGMENT_SHADER, gl.GL_FRAGMENT_SHADER)]:  # fmt: skip
            shader = gl.glCreateShader(kind)
            gl.glShaderSource(shader, source)
            gl.glCompileShader(shader)
            if not gl.glGetShaderiv(shader, gl.GL_COMPILE_STATUS):
                raise RenderError(f"shader compilation failed: {gl.glGetShaderInfoLog(shader)}")
            gl.glAttachShader(program, shader)
        gl.glLinkProgram(program)
        if not gl.glGetProgramiv(program, gl.GL_LINK_STATUS):
            raise RenderError(f"shader link failed: {gl.glGetProgramInfoLog(program)}")
        return program

    def framebuffer(self, width: int, height: int) -> tuple[int, NDArray[np.float32]]:
        """Single-sample RG32F + depth framebuffer of this size and its readback buffer."""
        gl = self.gl
        if (width, height) not in self.framebuffers:
            fbo = gl.glGenFramebuffers(1)
            gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, fbo)
            color, depth = gl.glGenRenderbuffers(2)
            for buffer, fmt, attachment in [(color, gl.GL_RG32F, gl.GL_COLOR_ATTACHMENT0),
                                            (depth, gl.GL_DEPTH_COMPONENT24,
                                             gl.GL_DEPTH_ATTACHMENT)]:  # fmt: skip
                gl.glBindRenderbuffer(gl.GL_RENDERBUFFER, buffer)
                gl.glRenderbufferStorage(gl.GL_RENDERBUFFER, fmt, width, height)
                gl.glFramebufferRenderbuffer(gl.GL_FRAMEBUFFER, attachment, gl.GL_RENDERBUFFER,
                                             buffer)  # fmt: skip
            if gl.glCheckFramebufferStatus(gl.GL_FRAMEBUFFER) != gl.GL_FRAMEBUFFER_COMPLETE:
                raise RenderError(f"framebuffer of {width}x{height} is incomplete")
            readback = np.empty((height, width, 2), dtype=np.float32)
            self.framebuffers[(width, height)] = (fbo, color, depth, readback)
        fbo, _, _, readback = self.framebuffers[(width, height)]
        return fbo, readback

    def mesh(self, mesh) -> _GpuMesh:
        """Uploaded buffers of ``mesh``, re-uploaded when its vertices or faces changed."""
        key = hash(mesh)  # trimesh content hash, cached until the arrays change
        entry = self.meshes.get(id(mesh))
        if entry is not None and entry.ref() is mesh and entry.key == key:
            self.meshes.move_to_end(id(mesh))
            return entry
        if entry is not None:
            self._free(id(mesh))
        gl = self.gl
        vertices = np.ascontiguousarray(mesh.vertices, dtype=np.float32)
        faces = np.ascontiguousarray(mesh.faces, dtype=np.uint32)
        vao = gl.glGenVertexArrays(1)
        gl.glBindVertexArray(vao)
        vbo, ebo = gl.glGenBuffers(2)
        gl.glBindBuffer(gl.GL_ARRAY_BUFFER, vbo)
        gl.glBufferData(gl.GL_ARRAY_BUFFER, vertices.nbytes, vertices, gl.GL_STATIC_DRAW)
        gl.glEnableVertexAttribArray(0)
        gl.glVertexAttribPointer(0, 3, gl.GL_FLOAT, False, 0, None)
        gl.glBindBuffer(gl.GL_ELEMENT_ARRAY_BUFFER, ebo)
        gl.glBufferData(gl.GL_ELEMENT_ARRAY_BUFFER, faces.nbytes, faces, gl.GL_STATIC_DRAW)
        gl.glBindVertexArray(0)
        entry = _GpuMesh(weakref.ref(mesh), key, vao, (vbo, ebo), faces.size)
        self.meshes[id(mesh)] = entry
        self._evict()
        return entry

    def _free(self, mesh_id: int) -> None:
        entry = self.meshes.pop(mesh_id)
        self.gl.glDeleteVertexArrays(1, [entry.vao])
        self.gl.glDeleteBuffers(2, list(entry.buffers))

    def _evict(self) -> None:
        for mesh_id in [i for i, e in self.meshes.items() if e.ref() is None]:
            self._free(mesh_id)
        while len(self.meshes) > GPU_MESH_CACHE_SIZE:
            self._free(next(iter(self.meshes)))


class OpenGLBackend(Backend):
    """Rasterize with OpenGL on EGL or OSMesa, the first that works; see the module docstring.

    Raises
    ------
    BackendUnavailableError
        At construction, when no platform gives a context (the message gives each reason).
    """

    name = "opengl"
    platforms: tuple[str, ...] = ("egl", "osmesa")

    def __init__(self) -> None:
        renderer = _Renderer(self.platforms)
        self._platform = renderer.platform
        self._local = threading.local()  # one context per thread: no hand-over per render
        self._local.renderer = renderer
        self._pid = os.getpid()
        self.description = renderer.description

    def _current(self) -> _Renderer:
        if self._pid != os.getpid():
            raise RenderError(
                f"this process was forked from one that made an OpenGL context on "
                f"{self._platform}, and Mesa's llvmpipe threads do not survive a fork (the "
                "child would hang); start workers with the 'spawn' method (dexnet's executors "
                "do)"
            )
        renderer = getattr(self._local, "renderer", None)
        if renderer is None:  # a new thread: its own context, current on it from now on
            renderer = self._local.renderer = _Renderer((self._platform,))
        elif getattr(_current_on_thread, "context", None) is not renderer.context:
            renderer.context.make_current()  # another backend's context was current here
            _current_on_thread.context = renderer.context
        return renderer

    def render(
        self, items: Sequence[RenderItem], camera
    ) -> tuple[NDArray[np.float32], NDArray[np.uint16]]:
        """Render ``items`` seen by ``camera``; see :meth:`Backend.render`.

        Parameters
        ----------
        items : sequence of (trimesh.Trimesh, (4, 4) float, int)
            Meshes in their own frames (meters), their poses ``T_world_mesh`` and labels
            (1..65535).
        camera : dexnet.render.Camera
            Intrinsics (image size, pixels) and ``T_camera_world``.

        Returns
        -------
        depth : (height, width) float32
            Camera-frame z of the nearest surface at each pixel center, meters; 0 = nothing.
        labels : (height, width) uint16
            Label of the nearest surface; 0 where nothing is hit.

        Raises
        ------
        RenderError
            In a process forked from one that had created this backend's context.
        BackendUnavailableError
            On a new thread whose own context cannot be created.
        """
        height, width = camera.shape
        depth_range = visible_depth_range(items, camera)
        if depth_range is None:
            return np.zeros((height, width), np.float32), np.zeros((height, width), np.uint16)
        return self._draw(self._current(), items, camera, depth_range)

    def _draw(self, context: _Renderer, items, camera, depth_range):
        height, width = camera.shape
        gl = context.gl
        fbo, readback = context.framebuffer(width, height)
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, fbo)
        gl.glViewport(0, 0, width, height)
        gl.glDisable(gl.GL_CULL_FACE)  # meshes may have inconsistent winding
        gl.glEnable(gl.GL_DEPTH_TEST)
        gl.glDepthFunc(gl.GL_LESS)
        gl.glClearColor(0.0, 0.0, 0.0, 0.0)
        gl.glClear(gl.GL_COLOR_BUFFER_BIT | gl.GL_DEPTH_BUFFER_BIT)
        gl.glUseProgram(context.program)
        projection = projection_matrix(camera.intrinsics, *depth_range)
        gl.glUniformMatrix4fv(context.uniforms["projection"], 1, True, projection)
        for mesh, T_world_mesh, label in items:
            entry = context.mesh(mesh)
            model_view = (camera.T_camera_world @ T_world_mesh).astype(np.float32)
            gl.glUniformMatrix4fv(context.uniforms["model_view"], 1, True, model_view)
            gl.glUniform1f(context.uniforms["label"], float(label))
            gl.glBindVertexArray(entry.vao)
            gl.glDrawElements(gl.GL_TRIANGLES, entry.count, gl.GL_UNSIGNED_INT, None)
        gl.glBindVertexArray(0)
        gl.glReadPixels(0, 0, width, height, gl.GL_RG, gl.GL_FLOAT, readback)
        return readback[..., 0].copy(), readback[..., 1].astype(np.uint16)


class EGLBackend(OpenGLBackend):
    """OpenGL on a surfaceless EGL display only."""

    name = "egl"
    platforms = ("egl",)


class OSMesaBackend(OpenGLBackend):
    """OpenGL on OSMesa only."""

    name = "osmesa"
    platforms = ("osmesa",)
