"""Off-screen rendering of the modular snake (no display needed).

The OpenGL backend is chosen by :mod:`snakelab.sim3d._gl` before MuJoCo is imported
(``MUJOCO_GL``: the user's value, else ``egl``, else ``osmesa``). :func:`make_renderer` opens a
:class:`mujoco.Renderer`; :func:`rendering_available` says, once per process, whether that works
here (tests skip image checks only when it does not). Frames are ``(height, width, 3)`` uint8
RGB arrays, ready for ``mediapy.show_video`` or ``matplotlib.pyplot.imshow``.

:func:`ball_mask` is the analytic alternative for one question, which pixels show a ball: the
pixel rays of a pinhole camera cut with a sphere, no OpenGL (docs/conventions.md#tracking-3d:
on this project's CPU-only machine a 64×64 off-screen frame takes 20–50 ms, the projection
about 0.1 ms). It knows nothing of what else is in the scene, so it does not see the robot
hide the ball (the floor cannot: a ball on the floor and a camera above it are on the same
side of it).
"""

from __future__ import annotations

import functools
import math
import os

import numpy as np

import mujoco

from snakelab import _validate as check
from snakelab.sim3d import _gl


def gl_backend() -> str | None:
    """The MuJoCo OpenGL backend in force (``MUJOCO_GL``), or ``None`` if none is set."""
    return os.environ.get("MUJOCO_GL") or None


def make_renderer(model: mujoco.MjModel, *, width: int = 320, height: int = 240) -> mujoco.Renderer:
    """A :class:`mujoco.Renderer` for ``model``.

    Args:
        model: the compiled model.
        width, height: frame size, px: from 1 up to the model's off-screen buffer
            (``model.vis.global_.offwidth`` × ``offheight``; 640 × 480 for the snake).

    Raises:
        TypeError: ``model`` is not a ``mujoco.MjModel``, or a size is not an integer.
        ValueError: a size outside [1, the off-screen buffer].
        RuntimeError: no off-screen backend could open a context; the message says which
            backend was tried and how to choose another.
    """
    check.instance("model", model, mujoco.MjModel)
    check.integer("width", width, lo=1, hi=int(model.vis.global_.offwidth))
    check.integer("height", height, lo=1, hi=int(model.vis.global_.offheight))
    try:
        return mujoco.Renderer(model, height=height, width=width)
    except Exception as exc:    # the GL stack raises many kinds (ImportError, GLError, …)
        raise RuntimeError(
            f"off-screen rendering failed with MUJOCO_GL={gl_backend()!r} ({exc}). Install an "
            f"off-screen OpenGL backend (EGL: libegl1 + libgl1; or OSMesa: libosmesa6) and "
            f"PyOpenGL, or set MUJOCO_GL to one of {_gl.CANDIDATES} before importing "
            f"snakelab.sim3d.") from exc


_PROBE_XML = """<mujoco><worldbody><light pos="0 0 2"/>
<geom type="sphere" size="0.1"/></worldbody></mujoco>"""


@functools.cache
def rendering_available() -> bool:
    """True if an off-screen frame can be rendered in this process (checked once)."""
    try:
        model = mujoco.MjModel.from_xml_string(_PROBE_XML)
        rend = make_renderer(model, width=16, height=16)
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        rend.update_scene(data)
        ok = rend.render().shape == (16, 16, 3)
        rend.close()
        return ok
    except Exception:
        return False


@functools.lru_cache(maxsize=8)
def _pixel_rays(width: int, height: int, fovy: float) -> np.ndarray:
    """Unit rays through the pixel centres in the camera frame (x right, y up, looking −z),
    (H·W, 3), row 0 at the top (MuJoCo's frames, flipped the right way up)."""
    th = math.tan(fovy / 2.0)
    u = ((np.arange(width) + 0.5) / width * 2.0 - 1.0) * th * width / height
    v = (1.0 - (np.arange(height) + 0.5) / height * 2.0) * th
    uu, vv = np.meshgrid(u, v)
    rays = np.stack([uu, vv, -np.ones_like(uu)], axis=-1).reshape(-1, 3)
    rays /= np.linalg.norm(rays, axis=1, keepdims=True)
    rays.setflags(write=False)
    return rays


def ball_mask(camera_position, camera_rotation, center, radius: float, *, width: int = 64,
              height: int = 64, fovy: float = math.pi / 2) -> np.ndarray:
    """The pixels of a pinhole camera whose central ray meets a ball, (height, width) bool.

    Args:
        camera_position: (3,) m, world frame (MuJoCo's ``data.cam_xpos``).
        camera_rotation: (3, 3) or (9,), the camera frame's axes as columns (``data.cam_xmat``;
            x right, y up, the view along −z).
        center: (3,) m, the ball's centre; radius: m.
        width, height: px; fovy: rad, the vertical field of view (MuJoCo's ``fovy``).
    """
    check.real("radius", radius, 0.0, lo_open=True, unit="m")
    check.real("fovy", fovy, 0.0, math.pi, lo_open=True, hi_open=True, unit="rad")
    rot = np.asarray(camera_rotation, dtype=float).reshape(3, 3)
    rel = rot.T @ (np.asarray(center, dtype=float) - np.asarray(camera_position, dtype=float))
    rays = _pixel_rays(check.integer("width", width, lo=1), check.integer("height", height, lo=1),
                       float(fovy))
    along = rays @ rel                                  # distance along each ray to the nearest point
    miss2 = rel @ rel - along * along                   # squared distance of the centre from the ray
    return ((miss2 <= radius * radius) & (along > 0.0)).reshape(height, width)
