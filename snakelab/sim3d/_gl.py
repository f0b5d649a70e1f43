"""Choice of MuJoCo's off-screen OpenGL backend, made before ``import mujoco``.

MuJoCo's Python bindings read the environment variable ``MUJOCO_GL`` once, when ``mujoco`` is
first imported, and bind the rendering context to it (``egl``, ``osmesa``, ``glfw``, …). A
headless machine (a CI runner, a notebook server, this course's test suite) has no display for
``glfw``, so the backend must be set first. :func:`select_gl_backend` does that:

1. a value the user already set is respected as it is;
2. otherwise ``egl`` (hardware or Mesa's software EGL) if an EGL display can be initialised;
3. otherwise ``osmesa`` (pure software) if ``libOSMesa`` is installed;
4. otherwise nothing is set; simulation still works, only rendering will fail, with a clear
   error from :func:`snakelab.sim3d.render`.

The probes use ``ctypes`` only (about 0.2 s for Mesa's EGL) and never import ``mujoco``. If
``mujoco`` was imported before this module ran without ``MUJOCO_GL``, it bound its rendering
context to ``glfw``, which needs a display; the chosen backend's context class is then swapped
into ``mujoco``'s renderer module (best effort, with a warning if that fails).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import importlib.util
import os
import sys
import warnings

CANDIDATES: tuple[str, ...] = ("egl", "osmesa")

_EGL_DEFAULT_DISPLAY = 0
_EGL_NO_DISPLAY = 0
_EGL_PLATFORM_DEVICE_EXT = 0x313F


def _has_pyopengl() -> bool:
    return importlib.util.find_spec("OpenGL") is not None


def _load(name: str, fallback: str) -> ctypes.CDLL | None:
    path = ctypes.util.find_library(name) or fallback
    try:
        return ctypes.CDLL(path)
    except OSError:
        return None


def probe_egl() -> bool:
    """True if an EGL display can be initialised (the way ``mujoco.egl`` opens one)."""
    if not _has_pyopengl():
        return False
    egl = _load("EGL", "libEGL.so.1")
    if egl is None:
        return False
    try:
        egl.eglGetProcAddress.restype = ctypes.c_void_p
        egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]
        egl.eglInitialize.restype = ctypes.c_uint
        egl.eglInitialize.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
        egl.eglTerminate.argtypes = [ctypes.c_void_p]
        query = egl.eglGetProcAddress(b"eglQueryDevicesEXT")
        get_display = egl.eglGetProcAddress(b"eglGetPlatformDisplayEXT")
        displays: list[int] = []
        if query and get_display:
            query_fn = ctypes.CFUNCTYPE(ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p),
                                        ctypes.POINTER(ctypes.c_int))(query)
            display_fn = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_uint, ctypes.c_void_p,
                                          ctypes.c_void_p)(get_display)
            devices = (ctypes.c_void_p * 16)()
            count = ctypes.c_int(0)
            if query_fn(16, devices, ctypes.byref(count)):
                for i in range(count.value):
                    d = display_fn(_EGL_PLATFORM_DEVICE_EXT, devices[i], None)
                    if d:
                        displays.append(d)
        for d in displays:
            if egl.eglInitialize(d, None, None):
                egl.eglTerminate(d)
                return True
        return False
    except (AttributeError, OSError, ValueError):
        return False


def probe_osmesa() -> bool:
    """True if ``libOSMesa`` and PyOpenGL are available."""
    return _has_pyopengl() and _load("OSMesa", "libOSMesa.so") is not None


_PROBES = {"egl": probe_egl, "osmesa": probe_osmesa}


def select_gl_backend(environ=None) -> str | None:
    """Set ``MUJOCO_GL`` (and ``PYOPENGL_PLATFORM``) before MuJoCo is imported.

    Args:
        environ: the environment mapping to read and update (``os.environ`` by default).

    Returns:
        The backend in force: the user's value, the first working candidate of
        :data:`CANDIDATES`, or ``None`` if none works (rendering will then be unavailable).
    """
    env = os.environ if environ is None else environ
    current = env.get("MUJOCO_GL", "").strip().lower()
    if current:
        return current                      # the user's choice wins
    late = environ is None and "mujoco" in sys.modules    # mujoco has read MUJOCO_GL already
    for name in CANDIDATES:
        if _PROBES[name]():
            env["MUJOCO_GL"] = name
            env.setdefault("PYOPENGL_PLATFORM", name)
            if late:
                _rebind(name)
            return name
    return None


def _rebind(name: str) -> None:
    """Point an already imported ``mujoco`` renderer at the ``name`` backend's GLContext."""
    try:
        import importlib

        backend = importlib.import_module(f"mujoco.{name}")
        ctx_module = importlib.import_module("mujoco.rendering.classic.gl_context")
        ctx_module.GLContext = backend.GLContext
    except Exception as exc:     # noqa: BLE001 - any failure leaves mujoco as it was
        warnings.warn(f"mujoco was imported before snakelab.sim3d without MUJOCO_GL; switching "
                      f"its renderer to {name!r} failed ({exc}). Set MUJOCO_GL={name} before "
                      f"importing mujoco.", RuntimeWarning, stacklevel=3)
