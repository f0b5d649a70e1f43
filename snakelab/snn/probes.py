"""Experiments on single synapses of an :class:`~snakelab.snn.network.RSTDPNetwork`.

Thesis §5.2: the STDP window of eqs. 5.4–5.5 (Fig. 5.1) and the R-STDP learning curve of
Fig. 5.3 (eligibility, eq. 5.7; weight, eq. 5.8), measured in the NEST-identical network
rather than computed from the formulas, so that the course can set one next to the other.
Units: ms, pA.

- :func:`measured_window` — W(Δt) read off the eligibility of real synapses;
- :func:`rstdp_run` — one synapse through three pre/post pairings and a late reward (Fig. 5.3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from snakelab import _validate as check
from snakelab.snn.network import RSTDPNetwork
from snakelab.snn.params import LIFParams, RSTDPParams

#: Resolution of the probes, ms (Table A.2).
DT = 0.1

#: Pre- and postsynaptic spike times (ms) of the Fig. 5.3 run: a pre→post pair, a second
#: pre→post pair and a post→pre pair (depression). The post times are those at which the
#: output is driven; it fires shortly after each.
FIG53_PRE = (100.0, 400.0, 712.0)
FIG53_POST_DRIVE = (104.0, 404.0, 700.0)
#: ms, the shortest :func:`rstdp_run`: the pairings and a 50 ms step after the last one
RSTDP_RUN_MIN = 750.0


def measured_window(offsets_ms, stdp: RSTDPParams | None = None, lif: LIFParams | None = None,
                    delay: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """The STDP window (eq. 5.5) read off a real R-STDP network (no dopamine, so weights stay).

    One output neuron is driven to fire once (at about 50 ms); input i spikes once, at
    t_post + delay − offset_i, so that its pairing has Δt ≈ offsets_ms[i] as the synapse sees it
    (pre times are rounded to the grid). The eligibility of synapse i, divided by its decay
    since the later spike of the pair, is W(Δt).

    Args:
        offsets_ms: (n,) wanted Δt = t_post − t_pre, ms (within about ±45 ms).
        stdp: synapse parameters (``None`` = the thesis's).
        lif: neuron parameters, τ₋ among them (``None`` = Table A.2).
        delay: synaptic (dendritic) delay, ms.

    Returns:
        (Δt (ms) of each pair as realised on the grid, measured W).

    Raises:
        ValueError: an offset puts the pre spike outside the 100 ms run.
    """
    off = check.array("offsets_ms", offsets_ms, (None,))
    stdp = stdp or RSTDPParams()
    lif = lif or LIFParams()
    n_steps, drive_step = 1000, 489
    probe = RSTDPNetwork(1, 1, lif=lif, stdp=stdp, w_init=np.zeros((1, 1)), dopamine="spikes",
                         delay=delay)
    drive = np.zeros((n_steps, 1))
    drive[drive_step, 0] = 1500.0
    out = probe.run(np.zeros((n_steps, 1), dtype=np.int64), drive_ex=drive)
    t_post = (np.nonzero(out[:, 0])[0][0] + 1) * DT
    t_pre = np.round((t_post + delay - off) / DT) * DT
    if np.any(t_pre <= 0) or np.any(t_pre >= n_steps * DT):
        raise ValueError("offsets_ms must lie within about ±45 ms")
    net = RSTDPNetwork(off.size, 1, lif=lif, stdp=stdp, w_init=np.zeros((off.size, 1)),
                       dopamine="spikes", delay=delay)
    x = np.zeros((n_steps, off.size), dtype=np.int64)
    x[np.round(t_pre / DT).astype(int) - 1, np.arange(off.size)] = 1
    net.run(x, drive_ex=drive)
    dt_real = t_post + delay - t_pre
    later = np.maximum(t_pre, t_post + delay)
    return dt_real, net.eligibility[:, 0] / np.exp(-(n_steps * DT - later) / stdp.tau_c)


@dataclass(frozen=True)
class RSTDPRun:
    """A run of one R-STDP synapse sampled every ms (:func:`rstdp_run`).

    Attributes:
        t: sample times, ms.
        c: eligibility (eq. 5.7).
        n: dopamine (the reward signal of eq. 5.8).
        w: weight, pA.
        pre_times: presynaptic spike times, ms.
        post_times: postsynaptic spike times at the soma, ms.
        stdp: the synapse parameters of the run.
    """

    t: np.ndarray
    c: np.ndarray
    n: np.ndarray
    w: np.ndarray
    pre_times: np.ndarray
    post_times: np.ndarray
    stdp: RSTDPParams


def rstdp_run(tau_c: float = 1000.0, tau_n: float = 200.0, reward_time_ms: float = 500.0,
              mode: str = "spikes", duration_ms: float = 1000.0, reward: float = 1.0,
              reward_ms: float = 50.0) -> RSTDPRun:
    """One input → one output synapse through three pairings (:data:`FIG53_PRE`), rewarded late.

    The output is driven to fire by an external current shortly after each time in
    :data:`FIG53_POST_DRIVE`. The reward comes at ``reward_time_ms``:

    - ``mode="spikes"``: as one burst of ``reward``·τ_n dopamine spikes through a volume
      transmitter at ``reward_time_ms`` (each spike raises n by 1/τ_n, so n jumps by
      ``reward``), then n decays with τ_n;
    - ``mode="write"``: the thesis's mode, n = λ·r written at the start of every 50 ms control
      step, r = ``reward`` in the steps that start in [reward_time, reward_time + reward_ms),
      0 in the others (λ = 1 here, so that one step moves the weight visibly).

    Args:
        tau_c: eligibility time constant, ms (> 0; 1000 in Tables A.3–A.5).
        tau_n: dopamine time constant, ms (> 0; 200 in Tables A.3–A.5).
        reward_time_ms: when the reward comes, ms (in [0, duration]).
        mode: "spikes" or "write".
        duration_ms: length of the run, ms: a whole number of 50 ms control steps in
            [:data:`RSTDP_RUN_MIN`, 10000] (the last pairing is at 712 ms).
        reward: size of the reward (≥ 0 for ``"spikes"``: dopamine spikes cannot be negative;
            a punishment, ``reward`` < 0, is written in ``"write"`` mode).
        reward_ms: how long the reward is written ("write" mode), ms.

    Returns:
        :class:`RSTDPRun`.

    Raises:
        ValueError: another mode, a parameter out of range.
    """
    if mode not in ("spikes", "write"):
        raise ValueError(f"mode must be 'spikes' or 'write', got {mode!r}")
    T = check.real("duration_ms", duration_ms, RSTDP_RUN_MIN, 10000.0, unit="ms")
    if abs(T / 50.0 - round(T / 50.0)) > 1e-9:
        raise ValueError(f"duration_ms must be a whole number of 50 ms control steps, got {T!r}")
    reward = check.real("reward", reward, -1e3 if mode == "write" else 0.0, 1e3)
    tr = check.real("reward_time_ms", reward_time_ms, 0.0, T, unit="ms")
    rms = check.real("reward_ms", reward_ms, 1.0, T, unit="ms")
    stdp = RSTDPParams(tau_c=check.real("tau_c", tau_c, 0.0, lo_open=True, unit="ms"),
                       tau_n=check.real("tau_n", tau_n, 0.0, lo_open=True, unit="ms"),
                       reward_factor=1.0)
    net = RSTDPNetwork(1, 1, stdp=stdp, w_init=np.zeros((1, 1)), dopamine=mode)
    n = int(round(T / 50.0)) * 500
    x = np.zeros((n, 1), dtype=np.int64)
    x[np.round(np.asarray(FIG53_PRE) / DT).astype(int) - 1, 0] = 1
    drive = np.zeros((n, 1))
    drive[np.round(np.asarray(FIG53_POST_DRIVE) / DT).astype(int) - 1, 0] = 1500.0
    dopa = np.zeros(n)
    dopa[min(int(round(tr / DT)), n - 1)] = reward * stdp.tau_n
    samples, fired = [], []
    for k in range(0, n, 10):                 # 1 ms chunks (the delay), sampled after each
        if mode == "write" and k % 500 == 0:
            t0 = k * DT
            net.write_reward(reward if tr <= t0 < tr + rms else 0.0)
        out = net.run(x[k:k + 10], drive_ex=drive[k:k + 10],
                      dopamine_spikes=dopa[k:k + 10] if mode == "spikes" else None)
        fired.extend((k + np.nonzero(out[:, 0])[0] + 1) * DT)
        samples.append((net.eligibility[0, 0], net.dopamine[0, 0], net.weights[0, 0]))
    s = np.array(samples)
    return RSTDPRun((np.arange(len(s)) + 1) * 1.0, s[:, 0], s[:, 1], s[:, 2],
                    np.asarray(FIG53_PRE), np.asarray(fired), stdp)
