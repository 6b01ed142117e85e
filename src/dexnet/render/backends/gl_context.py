"""Offscreen OpenGL 3.3 core contexts on EGL (surfaceless) or OSMesa, one platform a process.

**EGL** needs only Mesa's ``libEGL.so.1`` and its DRI drivers (Debian ``libegl-mesa0`` and
``libgl1-mesa-dri``, present on most Linux images, no X server): the display comes from the
surfaceless platform (``EGL_MESA_platform_surfaceless``), else an EGL device, else the default
display, and the context has no surface at all (``EGL_KHR_surfaceless_context``); the renderer
draws into its own framebuffers. The EGL calls go through ctypes, so a failure is known
before PyOpenGL is imported, and OSMesa can still be tried in the same process.
**OSMesa** needs ``libOSMesa.so`` (``apt-get install libosmesa6``).

PyOpenGL binds its GL entry points to one platform per process, chosen by
``PYOPENGL_PLATFORM`` when ``OpenGL`` is first imported; :func:`claim_platform` sets it and
refuses the other platform afterwards, with a message that says so.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys

import numpy as np

from dexnet.errors import BackendUnavailableError, RenderError

__all__ = [
    "EGLContext",
    "OSMesaContext",
    "check_platform",
    "claim_platform",
    "current_platform",
]

_OSMESA_HINT = "install it with `apt-get install libosmesa6` and `pip install 'PyOpenGL>=3.1.7'`"
_EGL_HINT = (
    "it needs Mesa's EGL and DRI libraries (Debian: `apt-get install libegl1 libegl-mesa0 "
    "libgl1-mesa-dri`)"
)

# EGL constants (Khronos EGL 1.5 registry)
_EGL_SUCCESS = 0x3000
_EGL_NONE = 0x3038
_EGL_EXTENSIONS = 0x3055
_EGL_VENDOR = 0x3053
_EGL_SURFACE_TYPE = 0x3033
_EGL_PBUFFER_BIT = 0x0001
_EGL_RENDERABLE_TYPE = 0x3040
_EGL_OPENGL_BIT = 0x0008
_EGL_OPENGL_API = 0x30A2
_EGL_CONTEXT_MAJOR_VERSION = 0x3098
_EGL_CONTEXT_MINOR_VERSION = 0x30FB
_EGL_CONTEXT_OPENGL_PROFILE_MASK = 0x30FD
_EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT = 0x0001
_EGL_PLATFORM_SURFACELESS_MESA = 0x31DD
_EGL_PLATFORM_DEVICE_EXT = 0x313F

_claimed: str | None = None


def current_platform() -> str | None:
    """The OpenGL platform this process is bound to (``"egl"``, ``"osmesa"``) or None."""
    if _claimed is not None:
        return _claimed
    if "OpenGL.platform" in sys.modules:  # someone imported PyOpenGL before us
        platform = type(sys.modules["OpenGL.platform"].PLATFORM).__name__.lower()
        return "osmesa" if "osmesa" in platform else "egl"
    return None


def check_platform(platform: str) -> None:
    """Raise unless this process's PyOpenGL can be bound to ``platform``.

    Raises
    ------
    BackendUnavailableError
        If the process is already bound to the other platform, or ``PYOPENGL_PLATFORM`` names
        another one.
    """
    bound = current_platform()
    requested = os.environ.get("PYOPENGL_PLATFORM")
    if bound is None and requested not in (None, "", platform):
        raise BackendUnavailableError(
            f"PYOPENGL_PLATFORM is {requested!r}, but the {platform} backend needs "
            f"{platform!r}; unset it or choose backend={requested!r}"
        )
    if bound is not None and bound != platform:
        raise BackendUnavailableError(
            f"this process already renders with OpenGL on {bound}; PyOpenGL binds one platform "
            f"per process, so {platform} is not available here (use backend={bound!r}, or a "
            "new process)"
        )


def claim_platform(platform: str) -> None:
    """Bind this process's PyOpenGL to ``platform`` (``"egl"`` or ``"osmesa"``).

    Call before the first ``import OpenGL``. Raises as :func:`check_platform` does.
    """
    global _claimed
    check_platform(platform)
    os.environ["PYOPENGL_PLATFORM"] = platform
    _claimed = platform


def _egl_library() -> ctypes.CDLL:
    try:
        egl = ctypes.CDLL("libEGL.so.1")
    except OSError as error:
        raise BackendUnavailableError(f"EGL is not installed ({error}); {_EGL_HINT}") from error
    vp, i32, u32 = ctypes.c_void_p, ctypes.c_int32, ctypes.c_uint32
    pointer = ctypes.POINTER(i32)
    signatures = {
        "eglGetProcAddress": (vp, [ctypes.c_char_p]),
        "eglQueryString": (ctypes.c_char_p, [vp, i32]),
        "eglGetDisplay": (vp, [vp]),
        "eglInitialize": (u32, [vp, ctypes.POINTER(i32), ctypes.POINTER(i32)]),
        "eglBindAPI": (u32, [u32]),
        "eglChooseConfig": (u32, [vp, ctypes.POINTER(i32), ctypes.POINTER(vp), i32, pointer]),
        "eglCreateContext": (vp, [vp, vp, vp, ctypes.POINTER(i32)]),
        "eglMakeCurrent": (u32, [vp, vp, vp, vp]),
        "eglGetError": (i32, []),
    }
    for name, (restype, argtypes) in signatures.items():
        function = getattr(egl, name)
        function.restype, function.argtypes = restype, argtypes
    return egl


def _attributes(*pairs: int) -> ctypes.Array:
    return (ctypes.c_int32 * (len(pairs) + 1))(*pairs, _EGL_NONE)


class EGLContext:
    """An OpenGL 3.3 core context on a surfaceless EGL display (no window, no X server).

    Attributes
    ----------
    description : str
        Display kind and EGL vendor, e.g. ``"surfaceless EGL display (Mesa Project)"``.
    """

    platform = "egl"

    def __init__(self) -> None:
        check_platform("egl")
        self._egl = egl = _egl_library()
        self.display, kind = self._display()
        major, minor = ctypes.c_int32(), ctypes.c_int32()
        if not egl.eglInitialize(self.display, ctypes.byref(major), ctypes.byref(minor)):
            raise BackendUnavailableError(
                f"eglInitialize failed on the {kind} display (error {self._error()}); {_EGL_HINT}"
            )
        extensions = (egl.eglQueryString(self.display, _EGL_EXTENSIONS) or b"").decode().split()
        vendor = (egl.eglQueryString(self.display, _EGL_VENDOR) or b"?").decode()
        if "EGL_KHR_surfaceless_context" not in extensions:
            raise BackendUnavailableError(
                f"the {kind} EGL display ({vendor}) cannot make a context current without a "
                "surface (no EGL_KHR_surfaceless_context)"
            )
        if not egl.eglBindAPI(_EGL_OPENGL_API):
            raise BackendUnavailableError(f"EGL ({vendor}) has no desktop OpenGL API")
        config = self._config(extensions)
        context_attributes = _attributes(
            _EGL_CONTEXT_MAJOR_VERSION, 3, _EGL_CONTEXT_MINOR_VERSION, 3,
            _EGL_CONTEXT_OPENGL_PROFILE_MASK, _EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
        )  # fmt: skip
        self.context = egl.eglCreateContext(self.display, config, None, context_attributes)
        if not self.context:
            raise BackendUnavailableError(
                f"EGL ({vendor}) could not create an OpenGL 3.3 core context "
                f"(error {self._error()})"
            )
        self.description = f"{kind} EGL display ({vendor})"
        self.make_current()
        claim_platform("egl")  # PyOpenGL, imported next, binds to EGL

    def _error(self) -> str:
        return hex(self._egl.eglGetError())

    def _display(self) -> tuple[int, str]:
        """A display handle from the surfaceless platform, a device, or the default display."""
        egl = self._egl
        client = (egl.eglQueryString(None, _EGL_EXTENSIONS) or b"").decode().split()
        address = egl.eglGetProcAddress(b"eglGetPlatformDisplayEXT")
        if address and "EGL_EXT_platform_base" in client:
            get_platform_display = ctypes.CFUNCTYPE(
                ctypes.c_void_p, ctypes.c_uint32, ctypes.c_void_p, ctypes.c_void_p
            )(address)
            if "EGL_MESA_platform_surfaceless" in client:
                display = get_platform_display(_EGL_PLATFORM_SURFACELESS_MESA, None, None)
                if display:
                    return display, "surfaceless"
            device = self._first_device(client)
            if device:
                display = get_platform_display(_EGL_PLATFORM_DEVICE_EXT, device, None)
                if display:
                    return display, "device"
        display = egl.eglGetDisplay(None)
        if not display:
            raise BackendUnavailableError(f"EGL found no display; {_EGL_HINT}")
        return display, "default"

    def _first_device(self, client: list[str]) -> int | None:
        if "EGL_EXT_device_enumeration" not in client:
            return None
        address = self._egl.eglGetProcAddress(b"eglQueryDevicesEXT")
        if not address:
            return None
        query_devices = ctypes.CFUNCTYPE(
            ctypes.c_uint32, ctypes.c_int32, ctypes.POINTER(ctypes.c_void_p),
            ctypes.POINTER(ctypes.c_int32),
        )(address)  # fmt: skip
        devices, count = (ctypes.c_void_p * 4)(), ctypes.c_int32()
        if not query_devices(4, devices, ctypes.byref(count)) or count.value == 0:
            return None
        return devices[0]

    def _config(self, extensions: list[str]) -> int | None:
        """A pbuffer-capable desktop OpenGL config, or no config where the display allows."""
        config, count = ctypes.c_void_p(), ctypes.c_int32()
        wanted = _attributes(_EGL_SURFACE_TYPE, _EGL_PBUFFER_BIT, _EGL_RENDERABLE_TYPE,
                             _EGL_OPENGL_BIT)  # fmt: skip
        ok = self._egl.eglChooseConfig(self.display, wanted, ctypes.byref(config), 1,
                                       ctypes.byref(count))  # fmt: skip
        if ok and count.value > 0:
            return config.value
        if "EGL_KHR_no_config_context" in extensions:
            return None  # EGL_NO_CONFIG_KHR: fine, the renderer never draws to a surface
        raise BackendUnavailableError("EGL offers no OpenGL config for offscreen rendering")

    def make_current(self) -> None:
        """Make the context current on the calling thread (no draw or read surface)."""
        if not self._egl.eglMakeCurrent(self.display, None, None, self.context):
            raise RenderError(f"eglMakeCurrent failed (error {self._error()})")


class OSMesaContext:
    """An OpenGL 3.3 core context on OSMesa (``libOSMesa``, Mesa's software GL)."""

    platform = "osmesa"

    def __init__(self) -> None:
        check_platform("osmesa")
        if ctypes.util.find_library("OSMesa") is None:
            raise BackendUnavailableError(f"libOSMesa is not installed; {_OSMESA_HINT}")
        claim_platform("osmesa")  # before PyOpenGL is imported
        try:
            from OpenGL import GL, osmesa
        except Exception as error:  # ImportError, or PyOpenGL failing to load libOSMesa
            raise BackendUnavailableError(
                f"PyOpenGL could not load OSMesa ({error}); {_OSMESA_HINT}"
            ) from error
        self._gl, self._osmesa = GL, osmesa
        attributes = [
            osmesa.OSMESA_FORMAT, osmesa.OSMESA_RGBA, osmesa.OSMESA_DEPTH_BITS, 24,
            osmesa.OSMESA_PROFILE, osmesa.OSMESA_CORE_PROFILE,
            osmesa.OSMESA_CONTEXT_MAJOR_VERSION, 3, osmesa.OSMESA_CONTEXT_MINOR_VERSION, 3, 0,
        ]  # fmt: skip
        try:
            self.context = osmesa.OSMesaCreateContextAttribs(
                (ctypes.c_int * len(attributes))(*attributes), None
            )
        except Exception as error:
            raise BackendUnavailableError(
                f"OSMesa context creation failed ({error}); {_OSMESA_HINT}"
            ) from error
        if not self.context:
            raise BackendUnavailableError("OSMesa could not create an OpenGL 3.3 core context")
        self._dummy = np.zeros((1, 1, 4), dtype=np.uint8)  # default framebuffer (unused)
        self.description = "OSMesa"
        self.make_current()

    def make_current(self) -> None:
        """Make the context current on the calling thread."""
        if not self._osmesa.OSMesaMakeCurrent(
            self.context, self._dummy, self._gl.GL_UNSIGNED_BYTE, 1, 1
        ):
            raise RenderError("OSMesaMakeCurrent failed")
