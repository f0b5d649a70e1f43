"""The steered sidewinding gait of the 3-D snake: turning and heading commands (beyond the thesis).

:class:`SteeredSidewindingController` drives :class:`snakelab.sim3d.Snake3D` with the steerable
sidewinding gait (:class:`snakelab.gait.SidewindingSteering`;
docs/conventions.md#steered-sidewinding):
``controller(t, sim) -> joint targets``, like :class:`~snakelab.control.Gait3DController`. It
takes one of three commands, the way :class:`~snakelab.control.SlitheringController` takes its
bias:

- a **curvature** κ (1/m, + left) or a **radius** (m): C_odd from the measured table, open loop;
- a **travel heading** (rad, world frame): a proportional loop on the measured heading,
  κ = clip(gain·wrap(heading − measured), ±κ_max). The measured heading is the direction of
  the centre of mass's displacement over the last gait period (the gait-averaged travel
  direction; on the robot, an odometry or a tracking camera would give it): the gait sways
  the centre of mass within a period, and only its average shows where the snake goes. Until
  one period has been seen the loop holds κ = 0;
- a raw **offset** C_odd (rad), for calibration (:func:`snakelab.tasks.steering_table_3d`).

Head compensation (docs/conventions.md#head-still-3d) is the steering's
``head_compensation``; ``compensation_source`` says which shape the head follows: ``"measured"``
(default: the measured joint angles, carried forward by the gait's own motion over half a
control step, to the middle of the step the targets act in) or ``"command"`` (the commanded
shape, feed-forward).

Importing this module does not import MuJoCo.

Units: rad, s, m; curvature 1/m.
"""

from __future__ import annotations

import math
from collections import deque
from typing import TYPE_CHECKING, Literal

import numpy as np

from snakelab import _validate as check
from snakelab.gait.sidewinding import SidewindingSteering, check_heading, wrap_angle

if TYPE_CHECKING:
    from snakelab.sim3d import Snake3D

Source = Literal["command", "measured"]


class SteeredSidewindingController:
    """Sidewinding that turns on command or holds a travel heading: ``controller(t, sim)``.

    Args:
        steering: the gait and its calibration (default
            :class:`~snakelab.gait.SidewindingSteering`).
        curvature: initial turning command κ, 1/m (+ left).
        heading: initial travel-heading command, rad in [−π, π] (world); None: no heading loop.
        gain: 1/(m·rad), κ per radian of heading error, > 0.
        compensation_source: ``"measured"`` or ``"command"`` (see the module).
        t0: s, time origin of the gait.

    Attributes:
        curvature: 1/m, the turning command in force at the last call (the command, or the
            heading loop's output; left unchanged under a raw offset command).

    Raises:
        TypeError: ``steering`` is not a :class:`~snakelab.gait.SidewindingSteering`.
        ValueError: a non-finite or out-of-range command (the message names it and its range).
    """

    def __init__(self, steering: SidewindingSteering | None = None, *, curvature: float = 0.0,
                 heading: float | None = None, gain: float = 3.0,
                 compensation_source: Source = "measured", t0: float = 0.0) -> None:
        self.steering = steering if steering is not None else SidewindingSteering()
        check.instance("steering", self.steering, SidewindingSteering)
        if compensation_source not in ("command", "measured"):
            raise ValueError(f"compensation_source must be 'command' or 'measured', "
                             f"got {compensation_source!r}")
        self.compensation_source = compensation_source
        self.gain = check.real("gain", gain, 0.0, 1e3, lo_open=True, unit="1/(m·rad)")
        self.t0 = check.real("t0", t0, unit="s")
        self._offset_cmd: float | None = None
        self._heading: float | None = None
        self.command_curvature(curvature)
        if heading is not None:
            self.command_heading(heading)
        self._track: deque = deque()
        self.curvature = float(curvature)

    # -- commands -------------------------------------------------------------------------
    def command_curvature(self, curvature: float) -> None:
        """Turn with curvature κ (1/m, + left, within ±``steering.max_curvature``); ends a
        heading command."""
        self._curvature_cmd = self.steering.check_curvature(curvature)
        self._heading = None
        self._offset_cmd = None

    def command_radius(self, radius: float) -> None:
        """Turn on a circle of signed radius (m, + left, ±inf straight; abs(radius) ≥
        ``min_radius``)."""
        self.command_curvature(self.steering.curvature_for_radius(radius))

    def command_heading(self, heading: float) -> None:
        """Travel along ``heading`` (rad in [−π, π], world frame), closing the loop."""
        self._heading = check_heading(heading)
        self._offset_cmd = None

    def command_offset(self, offset: float) -> None:
        """Set C_odd directly (rad, within ±(π/2 − amplitude)): the calibration's command."""
        lim = math.pi / 2 - self.steering.amplitude
        self._offset_cmd = check.real("offset", offset, -lim, lim, unit="rad")
        self._heading = None

    @property
    def heading_command(self) -> float | None:
        """The travel heading commanded, rad, or None."""
        return self._heading

    @property
    def measured_heading(self) -> float | None:
        """Direction of the centre of mass's displacement over the last gait period, rad
        (world frame), or None before a period has passed."""
        if len(self._track) < 2:
            return None
        (ta, a), (tb, b) = self._track[0], self._track[-1]
        if tb - ta < self.steering.period - 1e-9:
            return None
        d = b - a
        if not np.any(d):
            return None
        return math.atan2(d[1], d[0])

    # -- the controller -------------------------------------------------------------------
    def _observe(self, t: float, sim: "Snake3D") -> None:
        tr = self._track
        if tr and t < tr[-1][0]:                     # the simulator was reset
            tr.clear()
        tr.append((t, sim.com[:2].copy()))
        while len(tr) > 2 and tr[-1][0] - tr[1][0] >= self.steering.period - 1e-9:
            tr.popleft()

    def offset(self) -> float:
        """C_odd in force now, rad (from the command and, for a heading, the measurement)."""
        if self._offset_cmd is not None:
            return self._offset_cmd
        s = self.steering
        if self._heading is not None:
            meas = self.measured_heading
            if meas is None:
                k = 0.0
            else:
                k = float(np.clip(self.gain * wrap_angle(self._heading - meas),
                                  -s.max_curvature, s.max_curvature))
        else:
            k = self._curvature_cmd
        self.curvature = k
        return s.offset_for_curvature(k)

    def __call__(self, t: float, sim: "Snake3D") -> np.ndarray:
        s = self.steering
        if sim.params.n_joints != s.n_joints or sim.params.first_lateral is not True:
            raise ValueError(f"the steering is for {s.n_joints} joints, joint 1 lateral; the "
                             f"robot has {sim.params.n_joints}, first_lateral="
                             f"{sim.params.first_lateral}")
        self._observe(t, sim)
        c = self.offset()
        tg = t - self.t0
        shape = None
        if s.head_compensation and self.compensation_source == "measured":
            half = 0.5 * sim.params.control_dt
            shape = sim.joint_angles + s.shape(tg + half, c) - s.shape(tg, c)
        return s.targets(tg, c, shape)
