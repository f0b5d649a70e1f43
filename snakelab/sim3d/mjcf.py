"""Procedural MJCF for the 3-D modular snake (thesis §7.1).

:func:`build_mjcf` grows the robot from :class:`~snakelab.sim3d.params.ModularSnakeParams` the
way ``dm_control/suite/swimmer.py`` grows its n-link body: module 0 (the head, body ``head``)
carries a free joint; every further module ``m1 … mN`` is a child of the one in front of it,
hinged to it at their common face by joint ``j<n>``, so that the XML nests from head to tail.

Geometry and frames. The robot lies along its +x axis, head in front (+x). Each module is a
capsule of the robot's diameter whose segment spans the joint-to-joint pitch; consecutive
module centres are one pitch apart. Every module frame has x pointing to the head, z up when the
robot lies straight and flat.

Joint conventions (the same sense as :mod:`snakelab.gait` and :mod:`snakelab.sim2d`: a joint
angle says how the module *in front* is turned relative to the module *behind*):

- lateral (yaw) joint, hinge axis −z of the rear module: φ > 0 turns the front part to the left
  (counter-clockwise seen from above);
- dorsal (pitch) joint, hinge axis +y of the rear module: φ > 0 raises the front part relative
  to the rear one, so a run of positive dorsal angles bends the body concave-up (ends lifted).

Joint limits are MuJoCo's soft constraints made as stiff as the step allows (time constant
2·timestep, critically damped), so that a mechanical stop yields by about a degree at most.

Actuators: one MuJoCo ``position`` servo per joint, force = k_p (u − φ) − k_v φ̇ clamped to
±``torque_limit`` (the servo's stall torque through the gearbox); the speed limit is enforced on
the set-point u by :class:`snakelab.sim3d.Snake3D`. Sensors (``sensordata``, in this order):
``jointpos`` for every joint, ``jointvel`` for every joint, ``actuatorfrc`` for every servo,
``framepos`` and ``framequat`` of the head. Cameras: ``head`` (looking forward from the head's
tip, 90° field of view, like the thesis's vision sensor; ``head_camera_yaw`` turns its mount)
and ``tracking`` (follows the centre of mass from behind and above, fixed orientation). An
optional red ball (``target_radius``) is a mocap body: kinematic, moved by the simulator, and
without contacts.

Lighting: a headlight and an overhead directional "sun" that casts no shadow. The head camera
sits 3 cm above the floor and sees most of it at grazing angles, where MuJoCo's shadow map of a
directional light (a fixed square of ±``shadowclip``·extent about the light) shadows the floor
by itself in stripes; the sun straight overhead would only put a shadow under the body.

Units: SI, rad (the XML uses ``<compiler angle="radian"/>``).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

import mujoco

from snakelab import _validate as check
from snakelab.sim3d.params import ModularSnakeParams

LATERAL_AXIS = np.array([0.0, 0.0, -1.0])
DORSAL_AXIS = np.array([0.0, 1.0, 0.0])

HEAD_RGBA = "0.85 0.25 0.2 1"
LATERAL_RGBA = "0.95 0.65 0.2 1"
DORSAL_RGBA = "0.25 0.5 0.85 1"
TARGET_RGBA = "0.9 0.05 0.05 1"

# contact bits: ground has bit 0 in contype; modules have bit 1 in contype (and in conaffinity
# when they collide with each other); ground's conaffinity has bit 1.
_GROUND_CONTYPE, _GROUND_CONAFF, _MODULE_CONTYPE = 1, 2, 2


def _fmt(*xs: float) -> str:
    return " ".join(f"{float(x):.10g}" for x in xs)


def joint_axes(params: ModularSnakeParams) -> np.ndarray:
    """Hinge axes of joints 1 … N in the frame of the module behind each joint, (N, 3)."""
    if not isinstance(params, ModularSnakeParams):
        raise TypeError(f"params must be a ModularSnakeParams, got {params!r} "
                        f"({type(params).__name__})")
    lat = params.lateral_mask[:, None]
    return np.where(lat, LATERAL_AXIS[None, :], DORSAL_AXIS[None, :])


def build_mjcf(params: ModularSnakeParams | None = None, *, name: str = "modular_snake",
               target_radius: float | None = None) -> str:
    """MJCF text of the modular snake on a flat floor.

    Args:
        params: robot and numerics; the thesis robot by default.
        name: model name.
        target_radius: m, add a red ball of this radius (body ``target``, a mocap body whose
            geom collides with nothing), resting on the floor at the origin; ``None``: none.

    Returns:
        The XML document as a string (compile with :func:`build_model`).
    """
    p = params if params is not None else ModularSnakeParams()
    if not isinstance(p, ModularSnakeParams):
        raise TypeError(f"params must be a ModularSnakeParams, got {type(p).__name__}")
    if not isinstance(name, str) or not name:
        raise TypeError(f"name must be a non-empty string, got {name!r} ({type(name).__name__})")
    if target_radius is not None:
        check.real("target_radius", target_radius, 0.0, 10.0, lo_open=True, unit="m")
    r, pitch, lim, tau = p.radius, p.module_pitch, p.joint_limit, p.torque_limit
    n = p.n_joints
    axes = joint_axes(p)
    lateral = p.lateral_mask

    root = ET.Element("mujoco", model=name)
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    ET.SubElement(root, "option", timestep=_fmt(p.timestep), integrator="implicitfast")
    visual = ET.SubElement(root, "visual")
    ET.SubElement(visual, "global", offwidth="640", offheight="480")
    ET.SubElement(visual, "headlight", ambient="0.35 0.35 0.35", diffuse="0.5 0.5 0.5")

    asset = ET.SubElement(root, "asset")
    ET.SubElement(asset, "texture", name="grid", type="2d", builtin="checker", width="256",
                  height="256", rgb1="0.82 0.84 0.86", rgb2="0.62 0.65 0.68")
    ET.SubElement(asset, "material", name="grid", texture="grid", texrepeat="4 4",
                  texuniform="true", reflectance="0.05")
    ET.SubElement(asset, "texture", name="sky", type="skybox", builtin="gradient",
                  rgb1="0.55 0.7 0.9", rgb2="0.95 0.95 1.0", width="64", height="64")

    world = ET.SubElement(root, "worldbody")
    # no shadow map: MuJoCo's directional-light shadows streak the floor that the low head
    # camera sees at grazing angles (docs/conventions.md#head-camera-3d); overhead, the sun's
    # shadow would lie under the body anyway
    ET.SubElement(world, "light", name="sun", pos="0 0 4", dir="0 0 -1", directional="true",
                  castshadow="false", diffuse="0.6 0.6 0.6")
    ET.SubElement(world, "geom", name="ground", type="plane", size="0 0 0.05", material="grid",
                  friction=_fmt(p.friction, 0.005, 0.0001), condim="3",
                  contype=str(_GROUND_CONTYPE), conaffinity=str(_GROUND_CONAFF))

    module_conaff = str(_MODULE_CONTYPE if p.self_collision else 0)

    def add_geom(body: ET.Element, label: str, rgba: str) -> None:
        ET.SubElement(body, "geom", name=f"{label}_geom", type="capsule",
                      fromto=_fmt(-pitch / 2, 0, 0, pitch / 2, 0, 0), size=_fmt(r),
                      mass=_fmt(p.module_mass), rgba=rgba, condim="3",
                      friction=_fmt(p.friction, 0.005, 0.0001),
                      contype=str(_MODULE_CONTYPE), conaffinity=module_conaff)

    head = ET.SubElement(world, "body", name="head", pos=_fmt(0, 0, r))
    ET.SubElement(head, "freejoint", name="root")
    add_geom(head, "head", HEAD_RGBA)
    # head camera: on the front cap, looking along +x turned by head_camera_yaw about +z,
    # image "up" = +z, image "right" = the view direction turned 90° clockwise
    yaw = p.head_camera_yaw
    if yaw == 0.0:
        ET.SubElement(head, "camera", name="head", pos=_fmt(pitch / 2 + r + 1e-3, 0, 0),
                      xyaxes="0 -1 0 0 0 1", fovy="90")
    else:
        c, s = np.cos(yaw), np.sin(yaw)
        ET.SubElement(head, "camera", name="head",
                      pos=_fmt(pitch / 2 + (r + 1e-3) * c, (r + 1e-3) * s, 0),
                      xyaxes=_fmt(s, -c, 0, 0, 0, 1), fovy="90")
    # tracking camera: behind-right and above the centre of mass, fixed orientation
    back, up = 1.0, 0.8
    norm = np.hypot(back, up)
    ET.SubElement(head, "camera", name="tracking", mode="trackcom",
                  pos=_fmt(-p.total_length / 2, -back, up),
                  xyaxes=_fmt(1, 0, 0, 0, up / norm, back / norm), fovy="45")

    parent = head
    for k in range(1, n + 1):
        body = ET.SubElement(parent, "body", name=f"m{k}", pos=_fmt(-pitch, 0, 0))
        ET.SubElement(body, "joint", name=f"j{k}", type="hinge", pos=_fmt(pitch / 2, 0, 0),
                      axis=_fmt(*axes[k - 1]), range=_fmt(-lim, lim), armature=_fmt(p.armature),
                      solreflimit=_fmt(2 * p.timestep, 1))
        add_geom(body, f"m{k}", LATERAL_RGBA if lateral[k - 1] else DORSAL_RGBA)
        parent = body

    if target_radius is not None:
        # the target: a kinematic (mocap) red ball that collides with nothing, so it is seen
        # but never pushes the robot; Snake3D moves it along its track
        tr = float(target_radius)
        ball = ET.SubElement(world, "body", name="target", mocap="true", pos=_fmt(0, 0, tr))
        ET.SubElement(ball, "geom", name="target_geom", type="sphere", size=_fmt(tr),
                      rgba=TARGET_RGBA, contype="0", conaffinity="0", group="1")

    act = ET.SubElement(root, "actuator")
    for k in range(1, n + 1):
        ET.SubElement(act, "position", name=f"servo{k}", joint=f"j{k}", kp=_fmt(p.kp),
                      kv=_fmt(p.kv), ctrlrange=_fmt(-lim, lim), forcerange=_fmt(-tau, tau))

    sens = ET.SubElement(root, "sensor")
    for k in range(1, n + 1):
        ET.SubElement(sens, "jointpos", name=f"angle{k}", joint=f"j{k}")
    for k in range(1, n + 1):
        ET.SubElement(sens, "jointvel", name=f"velocity{k}", joint=f"j{k}")
    for k in range(1, n + 1):
        ET.SubElement(sens, "actuatorfrc", name=f"torque{k}", actuator=f"servo{k}")
    ET.SubElement(sens, "framepos", name="head_pos", objtype="xbody", objname="head")
    ET.SubElement(sens, "framequat", name="head_quat", objtype="xbody", objname="head")

    ET.indent(root)
    return ET.tostring(root, encoding="unicode")


def build_model(params: ModularSnakeParams | None = None, *,
                target_radius: float | None = None) -> mujoco.MjModel:
    """Compiled :class:`mujoco.MjModel` of :func:`build_mjcf`."""
    return mujoco.MjModel.from_xml_string(build_mjcf(params, target_radius=target_radius))
