"""Parameters of the 3-D modular snake robot (thesis §7.1, Table 7.1).

The robot: 13 actuated modules and a head, Ø 60 mm, 0.70 m long, about 2 kg, joint axes
alternating between the lateral (yaw) and the dorsal (pitch) plane, ±90° per joint, one
DS1509MG hobby servo per joint driving the joint through a 3.71 : 1 gearbox.

Servo data → joint limits (the conversion, done once here):

- torque: the servo's 12.8 kgf·cm is 12.8 × 9.80665 N × 0.01 m = 1.2553 N·m at the servo
  horn; the gearbox multiplies it by the reduction (and its efficiency η, 1 by default, since
  the thesis gives none): τ_max = 1.2553 × 3.71 × η = **4.657 N·m** at the joint;
- speed: 0.07 s per 60° at the horn is (π/3)/0.07 = 14.96 rad/s; the gearbox divides it:
  ω_max = 14.96 / 3.71 = **4.032 rad/s** (231°/s) at the joint.

Modelling choices not fixed by the thesis, each a parameter:

- Table 7.1 lists 0.3 kg per module but 2 kg in all, which cannot both hold for 14 modules;
  the total (2 kg, docs/conventions.md#module-mass) is kept and spread evenly: 0.143 kg per module.
- ``total_length`` is tip to tip: each module is a capsule of the robot's diameter whose
  joint-to-joint pitch is (length − diameter)/n_modules (45.7 mm), the end caps making up the
  rest.
- PD gains: k_p = 25 N·m/rad saturates the servo at ≈ 10.7° of error; k_d = 0.3 N·m·s/rad damps
  the tail joints critically with the armature below.
- ``armature`` 1e-3 kg·m² stands for the rotor inertia reflected through the servo's and the
  module's gears (not given in the thesis; it also keeps the stiff servos stable at a 2 ms step).
- Isotropic Coulomb friction μ = 0.6 between modules and ground; modules do not collide with
  each other (``self_collision=False``), as the brackets of the real robot let neighbours pass.
- The head camera looks along the head's axis (``head_camera_yaw = 0``); a yawed mount turns
  it about the head's vertical (+ left) and moves it round the head's front cap to face that
  way. Sidewinding travels to the body's left, so a camera that is to look where the snake goes
  is mounted at +π/2 (docs/conventions.md#tracking-3d).

Units: SI (m, kg, s, N·m), rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from snakelab import _validate as check

STANDARD_GRAVITY = 9.80665              # m/s², converts kgf to N


def servo_torque_nm(torque_kgcm: float) -> float:
    """Servo torque in N·m from a datasheet value in kgf·cm (finite, > 0)."""
    return check.real("torque_kgcm", torque_kgcm, 0.0, lo_open=True, unit="kgf·cm") \
        * STANDARD_GRAVITY * 0.01


def servo_speed_rad_s(seconds_per_60deg: float) -> float:
    """Servo no-load speed in rad/s from a datasheet value in s per 60° (finite, > 0)."""
    return (math.pi / 3.0) / check.real("seconds_per_60deg", seconds_per_60deg, 0.0,
                                        lo_open=True, unit="s")


@dataclass(frozen=True)
class ModularSnakeParams:
    """Mechanics, servos and numerics of the 3-D modular snake (defaults: thesis Table 7.1).

    Attributes:
        n_modules: modules including the head (≥ 2); the robot has ``n_modules − 1`` joints.
        total_length: m, tip to tip.
        diameter: m, of every module.
        total_mass: kg, spread evenly over the modules.
        first_lateral: joint 1 (next to the head) is lateral (yaw); joints then alternate.
        joint_limit: rad, mechanical range ±joint_limit of every joint, in (0, π/2].
        servo_torque_kgcm: kgf·cm, servo stall torque (datasheet).
        servo_time_per_60deg: s per 60° at the servo horn (datasheet).
        gear_ratio: reduction of the module gearbox (joint turns 1/ratio per servo turn).
        gear_efficiency: η of the gearbox, in (0, 1].
        kp: N·m/rad, proportional gain of the position servo.
        kv: N·m·s/rad, derivative gain. The defaults hold a joint still; stiffer gains chatter
            at the 2 ms ``timestep`` (measured holding 0.5 rad, the last 0.5 s of 2 s: with
            kv = 0 from kp ≈ 100, a joint's SD 0.17 rad at kp = 400; with kv = 0.3 still up
            to kp = 800, SD 0.08 rad at kp = 2,000 and 0.12 rad at kp = 10⁴, still at 10⁴
            with a 0.5 ms timestep). The torque limit keeps it finite, not right: shorten ``timestep`` or
            soften the gains.
        armature: kg·m², reflected rotor inertia per joint.
        friction: isotropic sliding-friction coefficient between modules and ground.
        self_collision: whether modules collide with each other (neighbours never do).
        timestep: s, physics step.
        control_dt: s, control step (an integer number of physics steps).
        head_camera_yaw: rad, in [−π/2, π/2], the head camera's mount turned about the head's
            vertical (+ left); 0 looks along the head's axis.
    """

    n_modules: int = 14
    total_length: float = 0.70
    diameter: float = 0.060
    total_mass: float = 2.0
    first_lateral: bool = True
    joint_limit: float = math.pi / 2
    servo_torque_kgcm: float = 12.8
    servo_time_per_60deg: float = 0.07
    gear_ratio: float = 3.71
    gear_efficiency: float = 1.0
    kp: float = 25.0
    kv: float = 0.3
    armature: float = 1e-3
    friction: float = 0.6
    self_collision: bool = False
    timestep: float = 0.002
    control_dt: float = 0.05
    head_camera_yaw: float = 0.0

    def __post_init__(self) -> None:
        check.integer("n_modules", self.n_modules, lo=2, hi=200)
        check.real("diameter", self.diameter, 0.0, 1.0, lo_open=True, unit="m")
        check.real("total_length", self.total_length, self.diameter, 100.0, lo_open=True, unit="m")
        check.real("total_mass", self.total_mass, 0.0, 1e4, lo_open=True, unit="kg")
        if not isinstance(self.first_lateral, bool):
            raise TypeError(f"first_lateral must be a bool, got {self.first_lateral!r}")
        check.real("joint_limit", self.joint_limit, 0.0, math.pi / 2, lo_open=True, unit="rad")
        check.real("servo_torque_kgcm", self.servo_torque_kgcm, 0.0, lo_open=True, unit="kgf·cm")
        check.real("servo_time_per_60deg", self.servo_time_per_60deg, 0.0, lo_open=True, unit="s")
        check.real("gear_ratio", self.gear_ratio, 0.0, lo_open=True)
        check.real("gear_efficiency", self.gear_efficiency, 0.0, 1.0, lo_open=True)
        check.real("kp", self.kp, 0.0, lo_open=True, unit="N·m/rad")
        check.real("kv", self.kv, 0.0, unit="N·m·s/rad")
        check.real("armature", self.armature, 0.0, unit="kg·m²")
        check.real("friction", self.friction, 0.0, 10.0, lo_open=True)
        if not isinstance(self.self_collision, bool):
            raise TypeError(f"self_collision must be a bool, got {self.self_collision!r}")
        check.real("timestep", self.timestep, 0.0, 0.005, lo_open=True, unit="s")
        check.real("control_dt", self.control_dt, self.timestep, 1.0, unit="s")
        check.real("head_camera_yaw", self.head_camera_yaw, -math.pi / 2, math.pi / 2, unit="rad")
        ratio = self.control_dt / self.timestep
        if abs(ratio - round(ratio)) > 1e-6:
            raise ValueError(f"control_dt must be an integer multiple of timestep, got "
                             f"control_dt={self.control_dt!r} s, timestep={self.timestep!r} s")

    def with_(self, **changes) -> "ModularSnakeParams":
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    # -- derived quantities ---------------------------------------------------------------
    @property
    def n_joints(self) -> int:
        """Number of joints (modules − 1)."""
        return self.n_modules - 1

    @property
    def radius(self) -> float:
        """m, half the module diameter."""
        return 0.5 * self.diameter

    @property
    def module_pitch(self) -> float:
        """m, distance between neighbouring joints (and module centres)."""
        return (self.total_length - self.diameter) / self.n_modules

    @property
    def module_mass(self) -> float:
        """kg, the mass of one module (total mass shared equally)."""
        return self.total_mass / self.n_modules

    @property
    def torque_limit(self) -> float:
        """N·m at the joint: servo torque × gear ratio × efficiency (4.657 N·m by default)."""
        return servo_torque_nm(self.servo_torque_kgcm) * self.gear_ratio * self.gear_efficiency

    @property
    def speed_limit(self) -> float:
        """rad/s at the joint: servo speed ÷ gear ratio (4.032 rad/s by default)."""
        return servo_speed_rad_s(self.servo_time_per_60deg) / self.gear_ratio

    @property
    def substeps(self) -> int:
        """Physics steps per control step."""
        return int(round(self.control_dt / self.timestep))

    @property
    def lateral_mask(self) -> np.ndarray:
        """Boolean (N,): True where joint n (from the head, 1 … N) is lateral (yaw)."""
        odd = np.arange(1, self.n_joints + 1) % 2 == 1
        return odd if self.first_lateral else ~odd
