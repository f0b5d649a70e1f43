"""Target tracking on the 3-D modular snake, the controller (beyond the thesis; issue 24).

The loop of Fig. 6.1 closed through the MuJoCo body, every 50 ms:

    head camera 64×64 (turned +90°) ─► red-target mask ─► crop 24 px top and bottom ─► 4×16
    Poisson rates (300 Hz max) ─► R-STDP network (Table A.3) ─► 2 LIF outputs ─► agonist–
    antagonist decoder ─► bias C ─► curvature κ, gliding as the planar bias (eq. 4.15) ─►
    steered sidewinding (C_odd from the measured table, head compensation) ─► joint set-points
    ─► MuJoCo

**The bias → curvature rule** (:class:`CurvatureGait`). The planar snake turns on the radius
r = l_e/(N·abs(C)) (eq. 3.15), clipped to [1, 25] m (Table A.1); the 3-D gait's steering table
sets the curvature directly. The same bias gives the 3-D snake the same share of its turning
range that it gives the planar tracking gait of its own: κ = κ_max · clip(C/C_1, −1, 1), where
C_1 = l_e/(N·1 m) = 0.301 rad is the bias at which the planar gait reaches its tightest radius
(1 m) and κ_max = 1.763/m the table's largest curvature both ways (r = 0.567 m). A bias that
saturates the planar snake saturates the 3-D one; the curvature is linear in C through zero
(no 25 m floor: the table has a straight line).

**The command glides** (``CurvatureGait(bias_filter=…)``). The planar bias reaches the planar
body through the CPG, whose bias follows its set-point through the critically damped filter
of eq. 4.15, c̈ = a·(a/4·(C − c) − ċ) with a = 10/s (about 0.8 s to 90 %). The steered
sidewinding gait takes a curvature at once, so the same decoder's step-to-step jumps would
reach the 3-D body unsmoothed. The curvature command therefore passes the same filter, with
the same a, integrated exactly between the gait's calls (``bias_filter=None``: the command at
once, the third round's gait; docs/conventions.md#tracking-3d).

**Keeping pace** (:class:`StandCentred`; :class:`StandClose` was the printed stage). The gait
has one frequency (the table was measured at it), so it does not slow down; it stands, holding
its shape, while the ball is near and centred, and walks (and so turns) while the ball is off
the centre and not inside its tightest turning circle.

Units: SI and rad; rates in Hz; weights in pA.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from snakelab import _validate as check
from snakelab.tasks.stack import Command
from snakelab.tasks.tracking3d.task import (TRAINING_3D, Tracking3D, Tracking3DParams,
                                            training_sine_3d)

__all__ = ["PLANAR_FILTER_GAIN", "CurvatureGait", "StandCentred", "StandClose",
           "Tracking3DEvaluation", "Tracking3DTraining", "evaluate_tracking_3d",
           "planar_full_bias", "tracking_3d_network", "tracking_3d_stack",
           "train_tracking_3d"]


#: 1/s, the gain a of the planar CPG's amplitude and bias filters (eqs. 4.14–4.15;
#: :class:`snakelab.cpg.GradientCPG`'s default), which :class:`CurvatureGait`'s command passes.
PLANAR_FILTER_GAIN = 10.0


def planar_full_bias() -> float:
    """rad, C_1 = l_e/(N·1 m): the bias at which the planar tracking gait
    (:func:`snakelab.tasks.common.tracking_gait`) reaches its tightest radius, 1 m (Table A.1)."""
    from snakelab.gait import effective_length
    from snakelab.tasks.common import tracking_gait

    g = tracking_gait()
    return effective_length(g.amplitude, g.phase_lag, g.n_joints, 0.35) / (g.n_joints * 1.0)


class CurvatureGait:
    """The steered sidewinding controller as the stack's gait: a :class:`Command`'s bias C
    becomes the curvature κ = κ_max·clip(C/C_1, −1, 1), which the gait reaches through the
    planar bias's filter (module docstring), its frequency 0 a
    stand (the gait's clock stops, the body keeps its shape) and any other frequency a walk.

    Args:
        controller: a :class:`~snakelab.control.SteeredSidewindingController` (default: the
            gait with head compensation from the measured joint angles).
        full_bias: rad, C_1 (default :func:`planar_full_bias`).
        bias_filter: 1/s, the gain a of the critically damped filter the curvature command
            passes (eq. 4.15; default :data:`PLANAR_FILTER_GAIN`, the planar CPG's); ``None``:
            the command reaches the gait at once.

    Attributes:
        curvature: 1/m, the command in force (after the filter); target: 1/m, the last
            command (before it); standing: whether the gait stands.
    """

    def __init__(self, controller=None, full_bias: float | None = None,
                 bias_filter: float | None = PLANAR_FILTER_GAIN) -> None:
        from snakelab.control import SteeredSidewindingController
        from snakelab.gait import SidewindingSteering

        if controller is None:
            controller = SteeredSidewindingController(SidewindingSteering(head_compensation=True))
        check.instance("controller", controller, SteeredSidewindingController)
        self.controller = controller
        self.full_bias = check.real("full_bias", full_bias if full_bias is not None
                                    else planar_full_bias(), 0.0, math.pi / 2, lo_open=True,
                                    unit="rad")
        self.bias_filter = (None if bias_filter is None else
                            check.real("bias_filter", bias_filter, 0.0, 1e4, lo_open=True,
                                       unit="1/s"))
        self._initial = copy.deepcopy(controller)
        self._fresh = True
        self._start()

    def _start(self) -> None:
        self.curvature = 0.0
        self.target = 0.0
        self._rate = 0.0                     # dκ/dt of the filter, 1/(m·s)
        self.standing = False
        self.clock = 0.0
        self._last_t: float | None = None

    @property
    def params(self):
        """The gait's steering (:class:`~snakelab.gait.SidewindingSteering`)."""
        return self.controller.steering

    def reset(self, rng=None) -> None:
        """A new episode: the controller as it was handed in, the clock at 0."""
        if not self._fresh:
            self.controller = copy.deepcopy(self._initial)
        self._fresh = False
        self._start()

    def curvature_for_bias(self, bias: float) -> float:
        """κ (1/m, + left) for the decoder's bias C (rad, + left)."""
        kmax = self.controller.steering.max_curvature
        return float(kmax * np.clip(bias / self.full_bias, -1.0, 1.0))

    def command(self, command: Command) -> None:
        """Take the bias as a curvature command and the frequency as walk (> 0) or stand (0)."""
        if command.bias is not None:
            self.target = self.curvature_for_bias(command.bias)
            if self.bias_filter is None:
                self.curvature = self.target
                self.controller.command_curvature(self.curvature)
        if command.frequency is not None:
            self.standing = command.frequency == 0.0

    def _glide(self, dt: float) -> None:
        """The filter of eq. 4.15 over dt s towards the target, exactly: with λ = a/2 and
        e = κ − target, e(t) = (e₀ + (ė₀ + λe₀)·t)·e^(−λt) (a double root, no overshoot)."""
        lam = 0.5 * self.bias_filter
        e0 = self.curvature - self.target
        b = self._rate + lam * e0
        decay = math.exp(-lam * dt)
        self.curvature = self.target + (e0 + b * dt) * decay
        self._rate = (b - lam * (e0 + b * dt)) * decay
        self.controller.command_curvature(self.curvature)

    def __call__(self, t: float, sim):
        if self._last_t is not None:
            if not self.standing:
                self.clock += t - self._last_t
            if self.bias_filter is not None and t > self._last_t:
                self._glide(t - self._last_t)
        self._last_t = t
        return self.controller(self.clock, sim)


def _paced(command: Command, standing: bool) -> Command:
    """``command`` with the one-frequency gait's frequency: 0 (stand) or 1 rad/s (walk: any
    value > 0 walks, :class:`CurvatureGait`)."""
    return Command(bias=command.bias, frequency=0.0 if standing else 1.0,
                   amplitude=command.amplitude, params=command.params)


class StandClose:
    """Speed stage of the one-frequency gait: stand while the ball's apparent distance is below
    ``stop_distance``, walk once it is beyond ``go_distance`` (a hysteresis), keep the state
    when no distance can be read.

    Args:
        stop_distance, go_distance: m, 0 < stop ≤ go.
        key: observation entry of the distance (m or ``None``).
    """

    def __init__(self, stop_distance: float = 0.6, go_distance: float = 0.8,
                 key: str = "distance") -> None:
        self.stop_distance = check.real("stop_distance", stop_distance, 0.0, 100.0, lo_open=True,
                                        unit="m")
        self.go_distance = check.real("go_distance", go_distance, self.stop_distance, 100.0,
                                      unit="m")
        self.key = key
        self.reset()

    def reset(self, rng=None) -> None:
        """A new episode: walking."""
        self.standing = False

    def modulate(self, command: Command, observation) -> Command:
        """``command`` with the frequency 0 (stand) or 1 rad/s (walk: any value > 0)."""
        dist = observation.get(self.key)
        if dist is not None:
            if dist < self.stop_distance:
                self.standing = True
            elif dist > self.go_distance:
                self.standing = False
        return _paced(command, self.standing)


class StandCentred:
    """Speed stage of the one-frequency gait that stands only while the ball is near *and*
    centred, because a standing gait holds its shape and cannot turn
    (docs/conventions.md#tracking-3d). Every control step, with the offset d (eq. 6.2, ``None``
    out of view) and the apparent distance D (m, ``None`` when the ball is cut by the image
    border or out of view)::

        reach(d) = 2·turn_radius·sin β,  β = atan(abs(d)·tan(fov/2))   (0 without turn_radius)
        walking → standing   when D < stop_distance and (abs(d) ≤ stand_offset or D ≤ reach(d))
        standing → walking   when D > go_distance, or abs(d) > walk_offset and D > reach(d),
                             or d is None (out of view)

    reach(d) is the distance within which a ball at the bearing β lies inside the gait's
    tightest turning circle: walking cannot bring it to the centre, only run past it, so the
    stage stands there instead. With ``turn_radius`` a missing D (the ball cut by the border)
    is the last one read in the episode; without it, a missing D walks.

    The 3-D task's default (:func:`tracking_3d_stack`): 0.9/1.1 m, 0.2/0.4, the gait's tightest
    radius 1/κ_max = 0.567 m, with the area reading of the distance; chosen on seeds 0–1 and
    the selection scenes :func:`~snakelab.tasks.tracking3d.pace_probes_3d` against the printed
    :class:`StandClose` (docs/conventions.md#tracking-3d).

    Args:
        stop_distance, go_distance: m, 0 < stop ≤ go.
        stand_offset, walk_offset: abs(d) bounds, 0 ≤ stand ≤ walk ≤ 1.
        turn_radius: m, the gait's tightest turning radius, or ``None`` (no reach).
        fov: rad, the camera's horizontal field of view (d = ±1 at its edges).
        key, offset_key: observation entries of the distance (m or ``None``) and of d.
    """

    def __init__(self, stop_distance: float = 0.9, go_distance: float = 1.1,
                 stand_offset: float = 0.2, walk_offset: float = 0.4,
                 turn_radius: float | None = None, fov: float = math.pi / 2,
                 key: str = "distance", offset_key: str = "offset") -> None:
        self.stop_distance = check.real("stop_distance", stop_distance, 0.0, 100.0, lo_open=True,
                                        unit="m")
        self.go_distance = check.real("go_distance", go_distance, self.stop_distance, 100.0,
                                      unit="m")
        self.stand_offset = check.real("stand_offset", stand_offset, 0.0, 1.0)
        self.walk_offset = check.real("walk_offset", walk_offset, self.stand_offset, 1.0)
        self.turn_radius = (None if turn_radius is None else
                            check.real("turn_radius", turn_radius, 0.0, 100.0, lo_open=True,
                                       unit="m"))
        self.fov = check.real("fov", fov, 0.0, math.pi, lo_open=True, hi_open=True, unit="rad")
        self.key, self.offset_key = key, offset_key
        self.reset()

    def reset(self, rng=None) -> None:
        """A new episode: walking, no distance read yet."""
        self.standing = False
        self.last_distance: float | None = None

    def reach(self, offset: float) -> float:
        """m, reach(d) (0 without ``turn_radius``)."""
        if self.turn_radius is None:
            return 0.0
        return 2.0 * self.turn_radius * math.sin(math.atan(abs(offset) * math.tan(self.fov / 2)))

    def stands(self, distance, offset) -> bool:
        """The next state (True: stand) from the state in force, D (m or ``None``) and d."""
        if distance is not None:
            self.last_distance = float(distance)
        elif self.turn_radius is not None:
            distance = self.last_distance
        if distance is None or offset is None:
            return False
        off, reach = abs(offset), self.reach(offset)
        if self.standing:
            return distance <= self.go_distance and not (off > self.walk_offset
                                                         and distance > reach)
        return distance < self.stop_distance and (off <= self.stand_offset or distance <= reach)

    def modulate(self, command: Command, observation) -> Command:
        """``command`` with the frequency 0 (stand) or 1 rad/s (walk: any value > 0)."""
        self.standing = self.stands(observation.get(self.key), observation.get(self.offset_key))
        return _paced(command, self.standing)


def tracking_3d_network(seed: int | np.random.Generator = 0, plastic: bool = True, weights=None):
    """The R-STDP network of Table A.3's shape (:func:`snakelab.tasks.tracking.tracking_network`:
    64 inputs all to all onto 2 LIF outputs, U(500, 501) pA in [−2500, 2500], λ = 0.0015)."""
    from snakelab.tasks.tracking import tracking_network

    return tracking_network(seed, plastic=plastic, weights=weights)


def tracking_3d_stack(network, *, learn: bool = True, gait: CurvatureGait | None = None,
                      pace=None, encoder=None):
    """The hierarchy of Fig. 6.1 on the 3-D body: mask → :class:`~snakelab.coding.MaskEncoder`
    → ``network`` → agonist–antagonist decoder → :class:`StandCentred` → :class:`CurvatureGait`.

    Args:
        network: anything with ``step(rates, reward) -> counts`` for 2 outputs (left, right).
        learn: pass the reward to the network (training) or not (evaluation).
        gait: the gait stage (default :class:`CurvatureGait`).
        pace: the speed stage (default :class:`StandCentred` with the gait's tightest turning
            radius; :class:`StandClose` was the printed one).
        encoder: the image encoder (default :class:`~snakelab.coding.MaskEncoder`).
    """
    from snakelab.coding.adapters import MaskEncoder
    from snakelab.tasks.stack import ControllerStack, Pathway, SteeringDecoderStage

    gait = gait if gait is not None else CurvatureGait()
    if pace is None:
        pace = StandCentred(turn_radius=1.0 / gait.params.max_curvature)
    return ControllerStack(
        gait, pathways={"tracking": Pathway(encoder or MaskEncoder(), network,
                                            SteeringDecoderStage(), learn=learn)},
        modulators=[pace])


@dataclass
class Tracking3DTraining:
    """The outcome of :func:`train_tracking_3d`.

    Attributes:
        network: the trained network (still plastic).
        episodes: per episode: ``steps``, ``termination``, ``side``, ``start``,
            ``mean_abs_offset``.
        seed: the seed.
        budget: the control steps asked for (``steps``; the training may stop earlier).
    """

    network: Any
    episodes: list[dict]
    seed: int
    budget: int | None = None

    @property
    def steps(self) -> int:
        """Control steps of the whole training."""
        return int(sum(e["steps"] for e in self.episodes))

    def learned_at(self) -> int | None:
        """The training step at which an episode on each side (s = ±1) had reached the step
        limit (the end of the later of the two first full episodes), or ``None``: the planar
        task's rule (:meth:`snakelab.tasks.tracking.TrackingTraining.learned_at`)."""
        ends = {}
        for e in self.episodes:
            if e["termination"] == "step limit" and e["side"] not in ends:
                ends[e["side"]] = e["start"] + e["steps"]
        return max(ends.values()) if len(ends) == 2 else None


def train_tracking_3d(steps: int = 200, seed: int = 0, *, track=None,
                      params: Tracking3DParams = TRAINING_3D, network=None,
                      progress: bool = False, until_learned: bool = False,
                      pace=None) -> Tracking3DTraining:
    """Train the network on ``track`` (default :func:`training_sine_3d`) for ``steps`` control
    steps, episode after episode, through the one training loop
    (:func:`snakelab.tasks.training.train`).

    Args:
        steps: the budget of control steps (≥ 1).
        seed: seed of everything random (weights, Poisson inputs, start headings).
        track: the training track (with ``mirrored()`` when ``params.alternate``).
        params: the task's parameters (default :data:`TRAINING_3D`).
        network: a network to train further (default a fresh :func:`tracking_3d_network`).
        progress: a progress bar.
        until_learned: stop as soon as an episode on each side of the track (s = +1 and −1)
            has reached the step limit (the planar task's rule, :func:`train_tracking
            <snakelab.tasks.tracking.train_tracking>`; the thesis's sign of a learned task,
            Fig. 6.8).
        pace: the speed stage (default that of :func:`tracking_3d_stack`; a copy is used).
    """
    from snakelab.tasks.record import RecordOptions
    from snakelab.tasks.runner import Environment
    from snakelab.tasks.training import train

    steps = check.integer("steps", steps, lo=1)
    seed = check.integer("seed", seed, lo=0)
    rng = np.random.default_rng(seed)
    net = network if network is not None else tracking_3d_network(rng)
    pace = copy.deepcopy(pace) if pace is not None else None
    env = Environment(Tracking3D(track, params), tracking_3d_stack(net, learn=True, pace=pace),
                      record=RecordOptions(body=False, poses=False, stack=False), seed=rng)

    def learned(records) -> bool:
        sides = {r.metrics["side"] for r in records if r.termination == "step limit"}
        return sides >= {1, -1}

    records = train(env, steps, progress=progress, desc="tracking 3-D",
                    summary=lambda rec: {"mean|d|": f"{rec.metrics['mean_abs_offset']:.3f}"},
                    until=learned if until_learned else None)
    eps, start = [], 0
    for rec in records:
        eps.append({"steps": rec.steps, "termination": rec.termination, "start": start,
                    "side": rec.metrics["side"],
                    "mean_abs_offset": float(rec.metrics["mean_abs_offset"])})
        start += rec.steps
    return Tracking3DTraining(net, eps, seed, steps)


@dataclass
class Tracking3DEvaluation:
    """One frozen-network run along a track (:func:`evaluate_tracking_3d`).

    Attributes:
        record: the episode's :class:`~snakelab.tasks.record.TaskRecord`.
        track: the track; steps: control steps asked for; finished: the ball kept to the end;
        lost_at: the step it was lost (``None``: kept); mean_abs_offset: mean abs(d) in view;
        path_length: m, the head's path.
    """

    record: Any = field(repr=False)          # a print shows the verdict, not every array
    track: Any = field(repr=False)
    steps: int
    finished: bool
    lost_at: int | None
    mean_abs_offset: float
    path_length: float


def evaluate_tracking_3d(network, track=None, *, steps: int = 600, seed: int = 0,
                         sensor: str = "render", pace=None,
                         params: Tracking3DParams | None = None) -> Tracking3DEvaluation:
    """Run a network without learning along ``track`` (default :func:`training_sine_3d`), from
    the start pose facing the ball; an :class:`~snakelab.snn.RSTDPNetwork` runs as its frozen
    copy seeded with ``seed``, so evaluation never changes it.

    Args:
        network: the network; track: the ball's track; steps: control steps (≥ 1);
        seed: seed of the Poisson inputs; sensor: ``"render"`` or ``"projection"``;
        pace: the speed stage (default that of :func:`tracking_3d_stack`; a copy is used);
        params: the task's other parameters (default :class:`Tracking3DParams`; its
            ``max_steps``, ``alternate`` and ``sensor`` are set from ``steps``, ``False`` and
            ``sensor``).
    """
    from dataclasses import replace

    from snakelab.snn import RSTDPNetwork
    from snakelab.tasks.record import RecordOptions
    from snakelab.tasks.runner import Environment
    from snakelab.tasks.tracks import as_track

    track = as_track(track) if track is not None else training_sine_3d()
    n = check.integer("steps", steps, lo=1)
    if isinstance(network, RSTDPNetwork):
        network = network.frozen(seed)
    base = params if params is not None else Tracking3DParams()
    check.instance("params", base, Tracking3DParams)
    task = Tracking3D(track, replace(base, max_steps=n, alternate=False, sensor=sensor))
    pace = copy.deepcopy(pace) if pace is not None else None
    env = Environment(task, tracking_3d_stack(network, learn=False, pace=pace),
                      record=RecordOptions(body=False,
                                           sensors=("offset", "target", "true_distance")),
                      seed=seed)
    rec = env.run(steps=n)
    m = rec.metrics
    return Tracking3DEvaluation(rec, track, n, rec.termination != "target lost", m["lost_at"],
                                float(m["mean_abs_offset"]), float(m["path_length"]))
