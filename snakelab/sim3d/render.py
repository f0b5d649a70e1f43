"""Off-screen rendering of the modular snake (no display needed).

The OpenGL backend is chosen by :mod:`snakelab.sim3d._gl` before MuJoCo is imported
(``MUJOCO_GL``: the user's value, else ``egl``, else ``osmesa``). :func:`make_renderer` opens a
:class:`mujoco.Renderer`; :func:`rendering_available` says, once per process, whether that works
here (tests skip image checks only when it does not). Frames are ``(height, width, 3)`` uint8
RGB arrays, ready for ``mediapy.show_video`` or ``matplotlib.pyplot.imshow``.
"""

from __future__ import annotations

import functools
import os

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
