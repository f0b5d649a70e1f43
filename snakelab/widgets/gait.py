"""Figures behind the notebooks' interactive demos (course chapters 0–3).

Every ``*_demo`` function takes plain numbers (the values of the notebook's sliders, angles in
degrees as the labels say), runs what it needs from :mod:`snakelab.gait`, :mod:`snakelab.tasks`
and :mod:`snakelab.analysis`, draws one matplotlib figure and returns it together with the
numbers it shows, so that the tests can check the numbers and the notebook cell stays a thin
``ipywidgets.interact`` wrapper. Durations default to short runs under ``snakelab.config.FAST``.
The runs are :func:`snakelab.tasks.run_gait`; the measurements those of the report (R1–R3):
the turning radius is :func:`snakelab.analysis.turning_circle` (the head's path over whole
periods), the head yaw :func:`snakelab.analysis.yaw_amplitude`. Only the settling time is the
demos' own: 1 s (a third of very short runs), so that a run of a few seconds still shows it.

- :func:`draw_hierarchy` the controller hierarchy of thesis Fig. 6.1 (chapter 0);
- :func:`serpentine_curves_figure`, :func:`chain_figure`, :func:`wave_figure`,
  :func:`startup_damping_figure`, :func:`path_figure` the serpentine curve, the chain laid on
  it, the travelling wave and its start-up damping, a path seen from above (ch. 1, thesis §3.1,
  eqs. 3.1–3.8);
- :func:`gait_demo` body shape, joint angles and a short run of the slithering gait (ch. 1);
- :func:`bias_figure`, :func:`effective_length_figure`, :func:`radius_figure`,
  :func:`radius_experiment`, :func:`steering_demo` bias steering against the radius theory
  (ch. 2, §3.2, eqs. 3.9–3.16);
- :func:`body_profile_figure`, :func:`regulation_demo`, :func:`compensation_weights_figure`,
  :func:`compensation_demo`, :func:`head_yaw_figure`, :func:`head_yaw_experiment`,
  :func:`head_demo` body regulation and head compensation (ch. 3, §3.3–3.4, Figs. 3.5 and 3.8);
  :func:`slip_sweep_demo` the lateral grip Fig. 3.5's ratios need (docs/conventions.md#r2).

Units: SI and radians inside, degrees only in the arguments whose names end in ``_deg``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from snakelab import _validate as check
from snakelab.analysis import forward_speed, turning_circle
from snakelab.config import FAST
from snakelab.gait import (SlitheringParams, bias_for_radius, body_profile, chain_pose,
                           effective_length, head_compensation_coefficients, joint_angles,
                           serpentine_angle, serpentine_joint_angles, turning_radius,
                           turning_radius_printed)
from snakelab.sim2d import SnakeParams, SnakeRecord, plot_top_view
from snakelab.tasks import head_yaw_amplitude, run_gait

#: Module length of the planar snake, m (SnakeParams' default).
MODULE_LENGTH = SnakeParams().module_length


def _settle(duration: float, settle: float = 1.0) -> float:
    """The demos' settling time: ``settle`` s, or 1/3 of a very short run, s."""
    return min(settle, duration / 3.0)


def _turning_circle(record: SnakeRecord, period: float):
    """The turning circle of a demo run (head path, whole periods after the settling time)."""
    return turning_circle(record.t, record.head_xy, period, _settle(record.t[-1]))


# -- chapter 0 --------------------------------------------------------------------------------
HIERARCHY = [
    ("sensors", "camera,\nproximity, DVS", "sim2d"),
    ("encoders", "Poisson rate,\nIF, DVS pool", "coding"),
    ("SNN controllers", "LIF + R-STDP,\nreward: dopamine", "snn, tasks"),
    ("decoder", "spikes → bias C,\nspeed ω", "coding"),
    ("selection", "which sub-\ncontroller wins", "control"),
    ("CPG", "gradient chain,\nsmooth changes", "cpg"),
    ("joint targets", "PD servos,\ntorque limits", "gait, control"),
    ("physics", "pymunk 2-D,\nMuJoCo 3-D", "sim2d, sim3d"),
]


def draw_hierarchy(ax=None):
    """Draw the controller hierarchy (thesis Fig. 6.1) as boxes and arrows; returns the figure.

    Each box shows the stage, what it does and the snakelab subpackage that implements it;
    an arrow from the physics back to the sensors closes the loop through the world.
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

    if ax is None:
        _, ax = plt.subplots(figsize=(12, 3.2))
    n = len(HIERARCHY)
    w, h, gap = 1.25, 1.1, 0.35
    colors = plt.cm.viridis(np.linspace(0.15, 0.85, n))
    texts = []
    for k, (name, what, pkg) in enumerate(HIERARCHY):
        x = k * (w + gap)
        ax.add_patch(FancyBboxPatch((x, 0), w, h, boxstyle="round,pad=0.04", fc=colors[k],
                                    alpha=0.35, ec="k"))
        texts += [ax.text(x + w / 2, 0.80 * h, name, ha="center", va="center", fontsize=9,
                          weight="bold"),
                  ax.text(x + w / 2, 0.45 * h, what, ha="center", va="center", fontsize=7),
                  ax.text(x + w / 2, 0.10 * h, f"snakelab.{pkg}" if "," not in pkg else pkg,
                          ha="center", va="center", fontsize=7, family="monospace")]
        if k < n - 1:
            ax.add_patch(FancyArrowPatch((x + w + 0.04, h / 2), (x + w + gap - 0.04, h / 2),
                                         arrowstyle="-|>", mutation_scale=12))
    right = (n - 1) * (w + gap) + w / 2
    ax.add_patch(FancyArrowPatch((right, -0.05), (w / 2, -0.05), connectionstyle="arc3,rad=-0.12",
                                 arrowstyle="-|>", mutation_scale=12, color="tab:gray"))
    ax.text(right / 2 + w / 4, -1.05, "world state: target, walls, obstacles", ha="center",
            fontsize=8, color="tab:gray")
    ax.set_xlim(-0.2, n * (w + gap))
    ax.set_ylim(-1.5, h + 0.25)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title("The controller hierarchy, one control step every 50 ms")
    for text in texts:                  # every line inside its box: shrink the ones too wide
        fit_text_width(text, 0.92 * w)
    return ax.figure


def fit_text_width(text, width: float, min_size: float = 5.0) -> None:
    """Shrink the font of a matplotlib ``text`` until it is at most ``width`` wide in the data
    units of its axes (not below ``min_size`` pt); the axes' limits must already be set."""
    ax = text.axes
    renderer = ax.figure.canvas.get_renderer()
    ax.apply_aspect()
    while text.get_fontsize() > min_size:
        box = text.get_window_extent(renderer).transformed(ax.transData.inverted())
        if box.width <= width:
            return
        text.set_fontsize(max(min_size, text.get_fontsize() - 0.5))


# -- chapter 1 --------------------------------------------------------------------------------
@dataclass
class CurvesFigure:
    """What :func:`serpentine_curves_figure` drew: α (deg) and each curve's points (m, (k, 2))."""

    figure: object
    alpha_deg: tuple
    paths: list


def serpentine_curves_figure(alphas_deg=(20, 45, 70), wavelength: float = 2.0, waves: float = 2.0,
                             points: int = 400) -> CurvesFigure:
    """Serpentine curves θ(s) = α cos(bs) (thesis eq. 3.2) for a few α, drawn by integrating the
    tangent (cos θ, sin θ) over ``waves`` wavelengths of arc length (``wavelength`` in m)."""
    import matplotlib.pyplot as plt

    points = check.integer("points", points, lo=2)
    s = np.linspace(0.0, waves * wavelength, points)
    ds = s[1] - s[0]
    fig, ax = plt.subplots(figsize=(8, 2.5))
    paths = []
    for alpha_deg in alphas_deg:
        theta = serpentine_angle(s, math.radians(alpha_deg), wavelength)
        xy = np.column_stack([np.cumsum(np.cos(theta)) * ds, np.cumsum(np.sin(theta)) * ds])
        ax.plot(*xy.T, label=f"α = {alpha_deg}°")
        paths.append(xy)
    ax.set(xlabel="x [m]", ylabel="y [m]",
           title=f"serpentine curves, L = {wavelength:g} m of arc per wave")
    ax.set_aspect("equal")
    ax.legend(fontsize="small")
    return CurvesFigure(fig, tuple(alphas_deg), paths)


@dataclass
class ChainFigure:
    """What :func:`chain_figure` drew: the joint angles (rad) and the module positions (m)."""

    figure: object
    joint_angles: np.ndarray
    positions: np.ndarray


def chain_figure(alpha_deg: float = 45.0, wavelength: float = 9 * MODULE_LENGTH / 2,
                 module_length: float = MODULE_LENGTH, n_joints: int = 8) -> ChainFigure:
    """The joint angles of a chain laid on the serpentine curve (bars) and the chain itself.

    Args:
        alpha_deg: α of the curve, degrees.
        wavelength: L, m of arc per wave (default 4.5 modules: β = 2π/4.5).
        module_length: 2l, m.
        n_joints: N.
    """
    import matplotlib.pyplot as plt

    phi = serpentine_joint_angles(math.radians(alpha_deg), wavelength, module_length, n_joints)
    positions, _ = chain_pose((0.0, 0.0, 0.0), phi, module_length)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 3))
    ax1.bar(np.arange(1, n_joints + 1), np.degrees(phi))
    ax1.set(xlabel="joint i", ylabel="φ_i [deg]", title="joint angles on the curve")
    ax2.plot(*positions.T, "o-")
    ax2.plot(*positions[0], "ro", label="head")
    ax2.set_aspect("equal")
    ax2.legend()
    ax2.set(xlabel="x [m]", ylabel="y [m]", title="the chain")
    return ChainFigure(fig, phi, positions)


@dataclass
class TimeFigure:
    """A figure over time: the times (s) and the values drawn (degrees), one row per curve or
    per joint."""

    figure: object
    t: np.ndarray
    values_deg: np.ndarray


#: s drawn per "period" by :func:`wave_figure` for a gait with ω = 0 (which has none)
STILL_WINDOW = 5.0


def wave_figure(params: SlitheringParams | None = None, periods: float = 2.0,
                points: int = 300) -> TimeFigure:
    """All joint angles of the gait over ``periods`` periods as a colour map (joint against t);
    ``values_deg`` has one row per joint."""
    import matplotlib.pyplot as plt

    params = SlitheringParams() if params is None else params
    still = not math.isfinite(params.period)             # ω = 0: a standing wave, no period
    t = np.linspace(0.0, periods * (STILL_WINDOW if still else params.period), points)
    phi = np.degrees(joint_angles(params, t)).T
    fig, ax = plt.subplots(figsize=(8, 3))
    im = ax.imshow(phi, aspect="auto", origin="lower", cmap="coolwarm",
                   extent=(t[0], t[-1], 0.5, params.n_joints + 0.5))
    ax.set(xlabel="t [s]", ylabel="joint i",
           title=("ω = 0: the joint angles stand still" if still else
                  "the joint angles travel from head to tail"))
    fig.colorbar(im, label="φ [deg]")
    return TimeFigure(fig, t, phi)


def _joint1_figure(t: np.ndarray, variants, title: str) -> TimeFigure:
    """Joint 1 of each (label, gait) of ``variants`` over ``t`` (s), one line each, degrees."""
    import matplotlib.pyplot as plt

    rows = np.array([np.degrees(joint_angles(p, t)[:, 0]) for _, p in variants])
    fig, ax = plt.subplots(figsize=(8, 3))
    for (label, _), row in zip(variants, rows):
        ax.plot(t, row, label=label)
    ax.set(xlabel="t [s]", ylabel="φ_1 [deg]", title=title)
    ax.legend(fontsize="small")
    return TimeFigure(fig, t, rows)


def startup_damping_figure(params: SlitheringParams | None = None, rates=(0.0, 1.0, 3.0),
                           duration: float = 4.0, points: int = 400) -> TimeFigure:
    """Joint 1 of the gait with the start-up factor 1 − e^(−λt) for a few λ (1/s);
    ``values_deg`` has one row per rate."""
    params = SlitheringParams() if params is None else params
    t = np.linspace(0.0, duration, points)
    return _joint1_figure(t, [(f"λ = {r} 1/s", params.with_(startup_rate=r)) for r in rates],
                          "joint 1 with start-up damping")


@dataclass
class PathFigure:
    """What :func:`path_figure` drew: the path's points (m, (k, 2))."""

    figure: object
    path: np.ndarray


def path_figure(path, title: str = "") -> PathFigure:
    """A path in the plane (m), seen from above with equal axes."""
    import matplotlib.pyplot as plt

    path = np.asarray(path, dtype=float)
    fig, ax = plt.subplots()
    ax.plot(*path.T)
    ax.axis("equal")
    ax.set(xlabel="x [m]", ylabel="y [m]", title=title)
    return PathFigure(fig, path)


@dataclass
class GaitDemo:
    """What :func:`gait_demo` drew: the figure, the gait, the run and its net speed (m/s)."""

    figure: object
    params: SlitheringParams
    record: SnakeRecord
    speed: float


def gait_params(amplitude_deg: float = 40.0, frequency_hz: float = 0.75,
                phase_lag_deg: float = 40.0, startup_rate: float = 0.0) -> SlitheringParams:
    """The slithering gait from slider units (degrees, Hz, 1/s)."""
    return SlitheringParams(amplitude=math.radians(amplitude_deg),
                            temporal_frequency=2.0 * math.pi * frequency_hz,
                            phase_lag=math.radians(phase_lag_deg), startup_rate=startup_rate)


def gait_demo(amplitude_deg: float = 40.0, frequency_hz: float = 0.75, phase_lag_deg: float = 40.0,
              startup_rate: float = 0.0, duration: float | None = None) -> GaitDemo:
    """Body shape, joint angles over time and a short simulated run of the slithering gait.

    Args:
        amplitude_deg: A, degrees.
        frequency_hz: ω/2π, Hz.
        phase_lag_deg: β, degrees.
        startup_rate: λ, 1/s (0 = no start-up damping).
        duration: simulated time, s (default 3 s under FAST, else 8 s).
    """
    import matplotlib.pyplot as plt

    duration = (3.0 if FAST else 8.0) if duration is None else duration
    p = gait_params(amplitude_deg, frequency_hz, phase_lag_deg, startup_rate)
    rec = run_gait(p, duration)
    t = np.linspace(0.0, duration, 400)
    phi = joint_angles(p, t)
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    pos, _ = chain_pose((0.0, 0.0, 0.0), joint_angles(p, duration), MODULE_LENGTH)
    axes[0].plot(pos[:, 0], pos[:, 1], "o-", color="tab:green")
    axes[0].plot(*pos[0], "o", color="tab:red", label="head")
    axes[0].set_aspect("equal", adjustable="datalim")
    axes[0].set(title=f"body shape at t = {duration:.1f} s", xlabel="x [m]", ylabel="y [m]")
    axes[0].legend(fontsize="small")
    for i in (0, p.n_joints // 2, p.n_joints - 1):
        axes[1].plot(t, np.degrees(phi[:, i]), label=f"joint {i + 1}")
    axes[1].set(title="commanded joint angles", xlabel="t [s]", ylabel="φ [deg]")
    # head-room above the largest angle for the legend, so it covers no curve
    top = max(float(np.degrees(np.abs(phi).max())), 1.0)
    axes[1].set_ylim(-1.1 * top, 1.6 * top)
    axes[1].legend(fontsize="small", loc="upper center", ncol=3)
    plot_top_view(rec, ax=axes[2], snapshots=3, trajectory="com")
    moving = p.temporal_frequency > 0 and duration >= p.period
    speed = forward_speed(rec.t, rec.com_xy, p.period) if moving else float("nan")
    axes[2].set_title(f"simulated run, net speed {speed:.2f} m/s" if moving else
                      "simulated run (no net speed: ω = 0)" if p.temporal_frequency == 0 else
                      f"simulated run (net speed over whole periods: run ≥ {p.period:.2f} s)")
    fig.tight_layout()
    return GaitDemo(fig, p, rec, speed)


# -- chapter 2 --------------------------------------------------------------------------------
def bias_figure(params: SlitheringParams | None = None, biases_deg=(0, 5, 10),
                points: int = 200) -> TimeFigure:
    """Joint 1 over one period for a few biases C (degrees); ``values_deg`` has one row per bias."""
    params = SlitheringParams(amplitude=math.radians(30)) if params is None else params
    t = np.linspace(0.0, params.period if math.isfinite(params.period) else STILL_WINDOW, points)
    return _joint1_figure(t, [(f"C = {c}°", params.with_(bias=math.radians(c)))
                              for c in biases_deg], "the bias shifts the oscillation")


@dataclass
class LengthFigure:
    """What :func:`effective_length_figure` drew: amplitudes (deg) and l_e (m) per reference."""

    figure: object
    amplitude_deg: np.ndarray
    lengths: dict


def effective_length_figure(amplitudes_deg=None, phase_lag: float = 2 * math.pi / 9,
                            n_joints: int = 8,
                            module_length: float = MODULE_LENGTH) -> LengthFigure:
    """The effective body length l_e (thesis eq. 3.12) against the amplitude, measured from the
    mean of the module directions and from the head, with the straight body N·l0."""
    import matplotlib.pyplot as plt

    amps = np.linspace(5, 60, 12) if amplitudes_deg is None else np.asarray(amplitudes_deg, float)
    lengths = {ref: np.array([effective_length(a, phase_lag, n_joints, module_length, reference=ref)
                              for a in np.radians(amps)]) for ref in ("mean", "head")}
    fig, ax = plt.subplots()
    for ref, le in lengths.items():
        ax.plot(amps, le, "o-", label=f"reference = {ref!r}")
    ax.axhline(n_joints * module_length, color="k", lw=0.8, label="N·l0 (straight body)")
    ax.set(xlabel="A [deg]", ylabel="l_e [m]",
           title=f"effective body length, β = {math.degrees(phase_lag):.0f}°, N = {n_joints}")
    ax.legend(fontsize="small")
    return LengthFigure(fig, amps, lengths)


@dataclass
class RadiusFigure:
    """What :func:`radius_figure` drew: measured ÷ wanted radius per run, by its reference."""

    figure: object
    ratios: dict


def radius_figure(*runs: "RadiusExperiment") -> RadiusFigure:
    """Measured against wanted radius for :func:`radius_experiment` runs, with the diagonal."""
    import matplotlib.pyplot as plt

    if not runs:
        raise ValueError("radius_figure needs at least one radius_experiment(...) run")
    if any(len(run.wanted) == 0 for run in runs):
        raise ValueError("every run must hold at least one wanted radius (radius_experiment([]) "
                         "measured none)")
    fig, ax = plt.subplots(figsize=(5, 4.5))
    for run, marker in zip(runs, "os^v"):
        ax.plot(run.wanted, run.measured, marker, label=f"bias from {run.reference}-referenced l_e")
    values = np.concatenate([runs[0].wanted] + [run.measured for run in runs])
    lo, hi = 1.1 * min(values.min(), 0.0), 1.1 * max(values.max(), 0.0)
    ax.plot([lo, hi], [lo, hi], "k--", lw=0.8, label="measured = wanted")
    ax.set(xlabel="wanted r [m]", ylabel="measured r [m]")
    ax.legend(fontsize="small")
    return RadiusFigure(fig, {run.reference: run.measured / run.wanted for run in runs})


@dataclass
class RadiusExperiment:
    """Wanted radii (m), the bias used (rad) and the radius measured in the simulation (m)."""

    wanted: np.ndarray
    bias: np.ndarray
    measured: np.ndarray
    reference: str


def radius_experiment(radii, amplitude_deg: float = 30.0, reference: str = "mean",
                      duration: float | None = None) -> RadiusExperiment:
    """Steer with C = bias_for_radius(r, …, reference) for every wanted r and measure the circle.

    The measured radius is signed (+ = left), :func:`snakelab.analysis.turning_circle` of the
    head's path after the settling time.

    Args:
        radii: wanted signed radii, m.
        amplitude_deg: A, degrees (β = 2π/9 and ω = 1.5π as in the thesis's experiments).
        reference: which effective length picks the bias: ``"mean"`` or ``"head"``.
        duration: simulated time per run, s (default 4 s under FAST, else 12 s).
    """
    duration = (4.0 if FAST else 12.0) if duration is None else duration
    wanted = np.asarray(radii, dtype=float)
    base = SlitheringParams(amplitude=math.radians(amplitude_deg))
    biases, measured = [], []
    for r in wanted:
        c = bias_for_radius(float(r), base.amplitude, base.phase_lag, base.n_joints, MODULE_LENGTH,
                            reference=reference)
        p = base.with_(bias=c)
        biases.append(c)
        measured.append(_turning_circle(run_gait(p, duration), p.period).radius)
    return RadiusExperiment(wanted, np.array(biases), np.array(measured), reference)


@dataclass
class SteeringDemo:
    """What :func:`steering_demo` drew; radii in m, bias in rad."""

    figure: object
    bias: float
    predicted: float
    printed: float
    measured: float


def steering_demo(radius: float = 3.0, amplitude_deg: float = 30.0,
                  duration: float | None = None) -> SteeringDemo:
    """Pick the bias for a wanted radius, simulate, and draw the predicted and the driven circle.

    Args:
        radius: wanted signed radius, m (positive = left).
        amplitude_deg: A, degrees.
        duration: simulated time, s (default 4 s under FAST, else 12 s).
    """
    import matplotlib.pyplot as plt

    duration = (4.0 if FAST else 12.0) if duration is None else duration
    base = SlitheringParams(amplitude=math.radians(amplitude_deg))
    args = (base.amplitude, base.phase_lag, base.n_joints, MODULE_LENGTH)
    c = bias_for_radius(radius, *args)
    p = base.with_(bias=c)
    rec = run_gait(p, duration)
    predicted = turning_radius(c, *args)
    printed = turning_radius_printed(c, *args)
    circle = _turning_circle(rec, p.period)
    measured, fit = circle.radius, circle.fit
    fig, ax = plt.subplots(figsize=(6, 5.5))
    plot_top_view(rec, ax=ax, snapshots=2, trajectory="head")
    if math.isfinite(predicted):
        ang = np.linspace(0, 2 * np.pi, 200)
        ax.plot(*(fit.center[:, None] + abs(predicted) * np.stack([np.cos(ang), np.sin(ang)])),
                "--", color="tab:orange", label=f"predicted r = {predicted:.2f} m")
    else:                                  # C = 0: the prediction is a straight line, no circle
        ax.plot([], [], "--", color="tab:orange", label="predicted: straight ahead (C = 0)")
    ax.legend(loc="best", fontsize="small")
    ax.set_title(f"C = {math.degrees(c):.2f}°: measured r = {measured:.2f} m "
                 f"(printed (3.16): {printed:.1f} m)", fontsize=10)
    return SteeringDemo(fig, c, predicted, printed, measured)


# -- chapter 3 --------------------------------------------------------------------------------
@dataclass
class ProfileFigure:
    """What :func:`body_profile_figure` drew: the (p_head, p_tail) pairs and P_i, one row each."""

    figure: object
    settings: list
    factors: np.ndarray


def body_profile_figure(settings=((1.0, 1.0), (0.5, 1.0), (0.2, 1.0), (1.0, 0.3)),
                        n_joints: int = 8) -> ProfileFigure:
    """The body-regulation factors P_i for a few (p_head, p_tail)."""
    import matplotlib.pyplot as plt

    factors = np.array([body_profile(ph, pt, n_joints) for ph, pt in settings])
    fig, ax = plt.subplots()
    for (ph, pt), row in zip(settings, factors):
        ax.plot(np.arange(1, n_joints + 1), row, "o-", label=f"p_head={ph}, p_tail={pt}")
    ax.set(xlabel="joint i", ylabel="P_i", ylim=(0, 1.05), title="body-regulation factors")
    ax.legend(fontsize="small")
    return ProfileFigure(fig, list(settings), factors)


@dataclass
class RegulationDemo:
    """What :func:`regulation_demo` drew: one label and head-yaw amplitude (deg) per setting."""

    figure: object
    labels: list
    amplitudes_deg: np.ndarray


def regulation_demo(settings=((1.0, 1.0, False), (0.5, 1.0, False), (0.2, 1.0, False)),
                    duration: float | None = None) -> RegulationDemo:
    """Bars of the head-yaw amplitude (:func:`head_yaw_experiment`) per (p_head, p_tail, comp)."""
    import matplotlib.pyplot as plt

    amplitudes = head_yaw_experiment(settings, duration)
    any_comp = any(comp for _, _, comp in settings)
    labels = [f"({ph}, {pt})" + ((", comp." if comp else ", no comp.") if any_comp else "")
              for ph, pt, comp in settings]
    fig, ax = plt.subplots()
    x = np.arange(len(labels))              # by position: equal labels are still two bars
    ax.bar(x, amplitudes, color="tab:blue")
    ax.set_xticks(x, labels)
    ax.set(xlabel="(p_head, p_tail" + (", head compensation)" if any_comp else ")"),
           ylabel="head yaw amplitude [deg]", title="body regulation calms the head")
    return RegulationDemo(fig, labels, amplitudes)


@dataclass
class WeightsFigure:
    """What :func:`compensation_weights_figure` drew: the weights g_2 … g_N."""

    figure: object
    weights: np.ndarray


def compensation_weights_figure(n_joints: int = 8,
                                phase_lag: float = 2 * math.pi / 9) -> WeightsFigure:
    """The fixed weights g of the head compensation φ_1 = Σ g_j φ_j (thesis §3.4)."""
    import matplotlib.pyplot as plt

    g = head_compensation_coefficients(n_joints, phase_lag)
    fig, ax = plt.subplots()
    ax.bar(np.arange(2, n_joints + 1), g)
    ax.set(xlabel="joint j", ylabel="weight g_j",
           title=f"φ_1 = Σ g_j φ_j  (N = {n_joints}, β = {math.degrees(phase_lag):.0f}°)")
    return WeightsFigure(fig, g)


@dataclass
class CompensationDemo:
    """What :func:`compensation_demo` drew: head-yaw amplitudes (deg), compensation off and on,
    going straight and turning with the given bias."""

    figure: object
    straight: np.ndarray
    turning: np.ndarray

    @property
    def reduction(self) -> tuple[float, float]:
        """How much the compensation removes, %, straight and turning."""
        return (100.0 * (1.0 - self.straight[1] / self.straight[0]),
                100.0 * (1.0 - self.turning[1] / self.turning[0]))


def compensation_demo(bias: float, turning_label: str = "turning",
                      duration: float | None = None) -> CompensationDemo:
    """Head-yaw amplitude with compensation off and on, straight and with ``bias`` (rad)."""
    import matplotlib.pyplot as plt

    settings = [(1, 1, False), (1, 1, True)]
    straight = head_yaw_experiment(settings, duration)
    turning = head_yaw_experiment(settings, duration, bias=bias)
    x = np.arange(2)
    fig, ax = plt.subplots()
    ax.bar(x - 0.2, straight, 0.4, label="straight")
    ax.bar(x + 0.2, turning, 0.4, label=turning_label)
    ax.set_xticks(x, ["compensation off", "compensation on"])
    ax.set_ylabel("head yaw amplitude [deg]")
    ax.legend()
    return CompensationDemo(fig, straight, turning)


def head_yaw_figure(record: SnakeRecord) -> TimeFigure:
    """The head's yaw in the world frame over a run (``values_deg``: one row)."""
    import matplotlib.pyplot as plt

    yaw = np.degrees(record.head_yaw)[None, :]
    fig, ax = plt.subplots()
    ax.plot(record.t, yaw[0])
    ax.set(xlabel="t [s]", ylabel="head yaw [deg]")
    return TimeFigure(fig, record.t, yaw)


def head_yaw_experiment(settings, duration: float | None = None, bias: float = 0.0,
                        snake: SnakeParams | None = None) -> np.ndarray:
    """Head-yaw amplitude (deg) for each (p_head, p_tail, compensation) in ``settings``.

    The gait is the thesis's (A = 40°, β = 2π/9, ω = 1.5π) with the given bias (rad); the
    amplitude is :func:`snakelab.tasks.head_yaw_amplitude` over the whole periods after 1 s of
    settling, on ``snake`` (default: the default planar snake).
    """
    duration = (4.0 if FAST else 10.0) if duration is None else duration
    out = []
    for p_head, p_tail, comp in settings:
        p = SlitheringParams(p_head=p_head, p_tail=p_tail, head_compensation=bool(comp), bias=bias)
        amp, _ = head_yaw_amplitude(p, duration, snake, settle=_settle(duration))
        out.append(math.degrees(amp))
    return np.array(out)


#: The head yaw of thesis Fig. 3.5, deg, for (p_head, p_tail) = (1, 1), (0.5, 1), (0.2, 1).
THESIS_REGULATION_DEG = (60.0, 25.0, 10.0)


@dataclass
class SlipSweep:
    """What :func:`slip_sweep_demo` drew: per lateral friction coefficient, the head-yaw
    amplitudes (deg) of (1, 1), (0.5, 1), (0.2, 1) and the two ratios to (1, 1)."""

    figure: object
    frictions: np.ndarray
    amplitudes_deg: np.ndarray
    ratios: np.ndarray
    thesis_ratios: np.ndarray


def slip_sweep_demo(frictions=(1.5, 2.0, 2.5, 3.0), duration: float | None = None) -> SlipSweep:
    """Body regulation's head-yaw ratios against the lateral friction of the wheels.

    Less lateral grip (``SnakeParams.friction_lateral``, Coulomb coefficient across a module)
    lets the wheels slip sideways; the thesis's ratios 25/60 and 10/60 (Fig. 3.5) are drawn as
    the point to reach, the default snake's grip as a dotted line.

    Args:
        frictions: lateral friction coefficients, each > 0.
        duration: simulated time per run, s (default 4 s under FAST, else 10 s).
    """
    import matplotlib.pyplot as plt

    mus = np.array([float(m) for m in frictions])
    if mus.size == 0 or not np.all(np.isfinite(mus) & (mus > 0)):
        raise ValueError(f"frictions must be one or more coefficients > 0, got {frictions!r}")
    settings = [(1.0, 1.0, False), (0.5, 1.0, False), (0.2, 1.0, False)]
    amps = np.array([head_yaw_experiment(settings, duration, snake=SnakeParams(friction_lateral=m))
                     for m in mus])
    ratios = amps[:, 1:] / amps[:, :1]
    thesis = np.array(THESIS_REGULATION_DEG[1:]) / THESIS_REGULATION_DEG[0]
    fig, ax = plt.subplots()
    for k, (label, colour) in enumerate((("(0.5, 1) ÷ (1, 1)", "tab:orange"),
                                         ("(0.2, 1) ÷ (1, 1)", "tab:green"))):
        ax.plot(mus, ratios[:, k], "o-", color=colour, label=f"snakelab {label}")
        ax.axhline(thesis[k], color=colour, ls="--", lw=1.0,
                   label=f"thesis {label} = {thesis[k]:.2f}")
    ax.axvline(SnakeParams().friction_lateral, color="k", ls=":", lw=0.8, label="default grip")
    top = max(0.7, 1.1 * float(np.nanmax(ratios)))     # no point off the axes
    ax.set(xlabel="lateral friction coefficient friction_lateral", ylim=(0, top),
           ylabel="head yaw ÷ unregulated head yaw", title="how much slip the thesis's 10° needs")
    ax.legend(fontsize="small")
    return SlipSweep(fig, mus, amps, ratios, thesis)


@dataclass
class HeadDemo:
    """What :func:`head_demo` drew: the figure, the run and the head-yaw amplitude (deg)."""

    figure: object
    record: SnakeRecord
    amplitude_deg: float


def head_demo(p_head: float = 1.0, p_tail: float = 1.0, compensation: bool = False,
              duration: float | None = None) -> HeadDemo:
    """Head yaw over time (world frame) for a body-regulation setting, compensation on or off.

    Args:
        p_head, p_tail: body-regulation factors at the first and the last joint, in [0, 1].
        compensation: drive joint 1 with the head-compensation angle.
        duration: simulated time, s (default 4 s under FAST, else 10 s).
    """
    import matplotlib.pyplot as plt

    duration = (4.0 if FAST else 10.0) if duration is None else duration
    p = SlitheringParams(p_head=p_head, p_tail=p_tail, head_compensation=bool(compensation))
    amp_rad, rec = head_yaw_amplitude(p, duration, settle=_settle(duration))
    amp = math.degrees(amp_rad)
    fig, axes = plt.subplots(1, 2, figsize=(12, 3.8))
    axes[0].plot(rec.t, np.degrees(rec.head_yaw), label="head")
    axes[0].plot(rec.t, np.degrees(rec.yaw.mean(axis=1)), "--", label="mean of all modules")
    axes[0].set(xlabel="t [s]", ylabel="yaw [deg]",
                title=f"head yaw: amplitude {amp:.1f}° (p_head={p_head:.2f}, p_tail={p_tail:.2f}, "
                      f"compensation {'on' if compensation else 'off'})")
    axes[0].title.set_fontsize(9)
    axes[0].legend(fontsize="small")
    plot_top_view(rec, ax=axes[1], snapshots=3, trajectory="head")
    fig.tight_layout()
    return HeadDemo(fig, rec, amp)


__all__ = ["ChainFigure", "CompensationDemo", "CurvesFigure", "GaitDemo", "HIERARCHY", "HeadDemo",
           "LengthFigure", "MODULE_LENGTH", "PathFigure", "ProfileFigure", "RadiusExperiment",
           "RadiusFigure", "RegulationDemo", "SlipSweep", "SteeringDemo", "THESIS_REGULATION_DEG",
           "TimeFigure", "WeightsFigure",
           "bias_figure", "body_profile_figure", "chain_figure", "compensation_demo",
           "compensation_weights_figure", "draw_hierarchy", "effective_length_figure",
           "gait_demo", "gait_params", "head_demo", "head_yaw_experiment", "head_yaw_figure",
           "path_figure", "radius_experiment", "radius_figure", "regulation_demo",
           "serpentine_curves_figure", "slip_sweep_demo", "startup_damping_figure",
           "steering_demo", "wave_figure"]
