"""Cross-validation of snakelab.snn against NEST 3 (skipped when NEST is not installed).

Identical input spike trains go to snakelab and to NEST; output spike times must be identical,
membrane potentials within 1e-6 mV, weights within 1e-6 relative (the neuron of thesis
eqs. 5.2–5.3 with Table A.2, the R-STDP synapse of eqs. 5.4–5.8).
"""

from __future__ import annotations

import numpy as np
import pytest

nest = pytest.importorskip("nest")

from snakelab.snn import (HiddenRSTDPNetwork, LIFParams, RSTDPNetwork, RSTDPParams, poisson_counts,  # noqa: E402
                          simulate_lif)
from snakelab.snn.nest_backend import NestRSTDPNetwork, _quiet  # noqa: E402


@pytest.fixture(scope="module")
def kernel():
    _quiet(nest)
    return nest


def _nest_single_neuron(nest, p: LIFParams, ex_times, ex_w, in_times, in_w, T, delay):
    nest.ResetKernel()
    _quiet(nest)
    nest.resolution = 0.1
    n = nest.Create("iaf_psc_alpha", params=p.nest_dict())
    ge = nest.Create("spike_generator", params={"spike_times": ex_times, "spike_weights": ex_w})
    gi = nest.Create("spike_generator", params={"spike_times": in_times, "spike_weights": in_w})
    nest.Connect(ge, n, syn_spec={"delay": delay})
    nest.Connect(gi, n, syn_spec={"delay": delay})
    mm = nest.Create("multimeter", params={"record_from": ["V_m"], "interval": 0.1})
    sr = nest.Create("spike_recorder")
    nest.Connect(mm, n)
    nest.Connect(n, sr)
    nest.Simulate(T)
    ev = mm.get("events")
    return np.asarray(ev["times"]), np.asarray(ev["V_m"]), np.asarray(sr.get("events")["times"])


@pytest.mark.parametrize("seed", [0, 1])
def test_lif_identical_to_nest(kernel, seed):
    rng = np.random.default_rng(seed)
    p = LIFParams(tau_syn_ex=2.0, tau_syn_in=5.0 if seed else 2.0, I_e=100.0 * seed)
    n_steps, delay = 3000, 1.0
    ex_k = np.sort(rng.choice(np.arange(1, n_steps - 20), 300, replace=False))
    in_k = np.sort(rng.choice(np.arange(1, n_steps - 20), 80, replace=False))
    ex_w = rng.uniform(100.0, 1500.0, ex_k.size)
    in_w = -rng.uniform(100.0, 1500.0, in_k.size)
    tv, v_nest, t_nest = _nest_single_neuron(kernel, p, (ex_k * 0.1).round(1).tolist(), ex_w.tolist(),
                                         (in_k * 0.1).round(1).tolist(), in_w.tolist(), n_steps * 0.1, delay)
    ex = np.zeros((n_steps, 1))
    inh = np.zeros((n_steps, 1))
    d = int(delay / 0.1)
    ex[ex_k + d - 1, 0] = ex_w          # a spike at t arrives at t + d, the end of step t/h + d − 1
    inh[in_k + d - 1, 0] = in_w
    spikes, v = simulate_lif(p, ex, inh)
    t_ours = (np.nonzero(spikes[:, 0])[0] + 1) * 0.1
    assert t_nest.size >= 10                                   # fired, so refractory periods occur
    assert np.allclose(t_ours, t_nest, atol=1e-9, rtol=0)
    k = np.round(tv / 0.1).astype(int) - 1                     # NEST samples V_m at the step ends
    assert k.size > 2900
    assert np.max(np.abs(v[k, 0] - v_nest)) < 1e-6


def _random_trains(rng, n_steps, n_in, n_out, lead):
    x = (rng.random((n_steps, n_in)) < 0.02).astype(np.int64)
    x[rng.random((n_steps, n_in)) < 0.002] = 2                 # parrot multiplicity 2 as well
    dopa = (rng.random(n_steps) < 0.01).astype(float)
    dex = np.where(rng.random((n_steps, n_out)) < 0.01, rng.uniform(200, 900, (n_steps, n_out)), 0.0)
    din = np.where(rng.random((n_steps, n_out)) < 0.005, -rng.uniform(100, 500, (n_steps, n_out)), 0.0)
    for a in (x, dopa, dex, din):
        a[:lead] = 0
    return x, dopa, dex, din


def _assert_same_synapses(ours, ref):
    """Weights within 1e-6 relative, eligibilities and dopamine traces within 1e-6 of NEST's."""
    wn = ref.weights
    assert np.max(np.abs(ours.weights - wn) / np.abs(wn)) < 1e-6
    assert np.allclose(ours.eligibility, ref.eligibility, rtol=1e-6, atol=1e-9)
    assert np.allclose(ours.dopamine, ref.dopamine, rtol=1e-6, atol=1e-12)


@pytest.mark.parametrize("min_delay", [1.0, 0.1])
def test_rstdp_weight_trajectories_identical_to_nest(kernel, min_delay):
    rng = np.random.default_rng(11)
    ni, no, n_steps, chunk = 6, 2, 1500, 100
    x, dopa, dex, din = _random_trains(rng, n_steps, ni, no, lead=int(2 * min_delay / 0.1) + 1)
    stdp = RSTDPParams(W_min=-2000.0, W_max=2000.0)
    w0 = rng.uniform(-200.0, 800.0, (ni, no))
    ours = RSTDPNetwork(ni, no, stdp=stdp, w_init=w0, dopamine="spikes", min_delay=min_delay)
    ref = NestRSTDPNetwork(ni, no, stdp=stdp, w_init=w0, input_delay=min_delay, drive=True)
    ref.schedule_trains(x, dopamine_spikes=dopa, drive_ex=dex, drive_in=din)
    n_post = 0
    for c0 in range(0, n_steps, chunk):
        sl = slice(c0, c0 + chunk)
        a = ours.run(x[sl], dopamine_spikes=dopa[sl], drive_ex=dex[sl], drive_in=din[sl])
        b = ref.simulate(chunk)
        assert np.array_equal(a, b), f"output spikes differ in chunk starting at step {c0}"
        n_post += int(a.sum())
        _assert_same_synapses(ours, ref)
    assert n_post > 20
    assert np.max(np.abs(ours.weights - w0)) > 1.0                # the weights did learn


def test_thesis_network_identical_to_nest_over_100_steps(kernel):
    rng = np.random.default_rng(5)
    n_win = 100
    rates = rng.uniform(0.0, 300.0, (n_win, 64))
    counts = np.concatenate([poisson_counts(rates[k], 500, 0.1, rng) for k in range(n_win)])
    counts[:11] = 0                                   # NEST cannot schedule spikes before 1.1 ms
    rewards = rng.uniform(-1.0, 1.0, n_win)
    ours = RSTDPNetwork(rng=np.random.default_rng(7))           # Table A.2/A.3 defaults
    ref = NestRSTDPNetwork(rng=np.random.default_rng(7))
    assert np.array_equal(ours.weights, ref.weights)
    ref.schedule_trains(counts)
    for k in range(n_win):
        r = np.array([-rewards[k], rewards[k]])
        a = ours.step_spikes(counts[500 * k:500 * (k + 1)], r)
        b = ref.simulate(500, r).sum(axis=0)
        assert np.array_equal(a, b), f"spike counts differ at control step {k}"
        wn = ref.weights
        assert np.max(np.abs(ours.weights - wn) / np.abs(wn)) < 1e-6, f"weights differ at step {k}"


@pytest.mark.parametrize("hidden_plastic", [False, True])
def test_hidden_layer_network_identical_to_nest(kernel, hidden_plastic):
    rng = np.random.default_rng(21)
    ni, nh, no, n_win = 6, 4, 2, 30
    rates = rng.uniform(50.0, 300.0, (n_win, ni))
    counts = np.concatenate([poisson_counts(rates[k], 500, 0.1, rng) for k in range(n_win)])
    counts[:11] = 0                                   # NEST cannot schedule spikes before 1.1 ms
    rewards = rng.uniform(-1.0, 1.0, (n_win, no))
    kw = dict(w_hidden=(700.0, 1500.0), w_init=(400.0, 1500.0), hidden_plastic=hidden_plastic)
    ours = HiddenRSTDPNetwork(ni, nh, no, rng=np.random.default_rng(3), **kw)
    ref = NestRSTDPNetwork(ni, no, n_hidden=nh, rng=np.random.default_rng(3), **kw)
    wh0 = ours.hidden_weights
    assert np.array_equal(wh0, ref.hidden_weights) and np.array_equal(ours.weights, ref.weights)
    ref.schedule_trains(counts)
    n_hid = n_out = 0
    for k in range(n_win):
        a = ours.step_spikes(counts[500 * k:500 * (k + 1)], rewards[k])
        b = ref.simulate(500, rewards[k]).sum(axis=0)
        assert np.array_equal(ours.hidden_counts, ref.hidden_counts), f"hidden spikes differ at step {k}"
        assert np.array_equal(a, b), f"output spike counts differ at step {k}"
        n_hid, n_out = n_hid + int(ours.hidden_counts.sum()), n_out + int(a.sum())
        for mine, theirs in ((ours.weights, ref.weights), (ours.hidden_weights, ref.hidden_weights)):
            assert np.all(np.abs(mine - theirs) <= 1e-6 * np.maximum(np.abs(theirs), 1.0)), f"step {k}"
    assert n_hid > 50 and n_out > 50
    assert np.max(np.abs(ours.weights - ref.weights)) < 1e-6 * 2500
    moved = np.max(np.abs(ours.hidden_weights - wh0))
    assert (moved > 1.0) if hidden_plastic else (moved == 0.0)


def test_nest_backend_step_interface(kernel):
    net = NestRSTDPNetwork(4, 2, rng=np.random.default_rng(0))
    c = net.step(np.full(4, 300.0), [1.0, -1.0])
    assert c.shape == (2,) and np.all(c >= 0) and np.all(c <= 25)
    assert net.weights.shape == (4, 2)
    assert np.allclose(net.dopamine[:, 0], 0.0015 * np.exp(-50.0 / 200.0))
    with pytest.raises(ValueError, match="≥ 0"):
        net.step(-np.ones(4))


@pytest.mark.parametrize("min_delay", [1.0, 0.5])
def test_pre_spikes_inside_the_dendritic_delay_with_dopamine_between(kernel, min_delay):
    """The NEST event order for 0 < t_pre − t_post < d, with dopamine delivered in between.

    One output fires once (driven); input i then spikes i steps after it, so its synapse sees
    the pre spike before the post spike has reached it through the dendritic delay d. Dopamine
    spikes arrive inside that window and after it. Weights, eligibilities and dopamine traces
    must match NEST's.
    """
    d_steps = int(round(min_delay / 0.1))
    ni, no, n_steps = d_steps + 3, 1, 40 * d_steps
    stdp = RSTDPParams(W_min=-2000.0, W_max=2000.0)
    w0 = np.full((ni, no), 30.0)                               # too weak to add post spikes
    probe = RSTDPNetwork(ni, no, stdp=stdp, w_init=w0, dopamine="spikes", min_delay=min_delay)
    drive = np.zeros((n_steps, no))
    drive[5 * d_steps, 0] = 2000.0                             # one alpha PSC: a single spike
    post = np.nonzero(probe.run(np.zeros((n_steps, ni), dtype=np.int64), drive_ex=drive)[:, 0])[0]
    assert post.size == 1, post                                # one post spike, from the drive
    s = int(post[0])
    x = np.zeros((n_steps, ni), dtype=np.int64)
    for i in range(ni):                                        # pre spikes at s, s+1, …, s+d+2
        x[s + i, i] = 1
    dopa = np.zeros(n_steps)
    dopa[[s + 1, s + d_steps // 2, s + d_steps - 1, s + 3 * d_steps]] = 1.0
    ours = RSTDPNetwork(ni, no, stdp=stdp, w_init=w0, dopamine="spikes", min_delay=min_delay)
    ref = NestRSTDPNetwork(ni, no, stdp=stdp, w_init=w0, input_delay=min_delay, drive=True)
    ref.schedule_trains(x, dopamine_spikes=dopa, drive_ex=drive, drive_in=np.zeros_like(drive))
    a = ours.run(x, dopamine_spikes=dopa, drive_ex=drive)
    b = ref.simulate(n_steps)
    assert np.array_equal(a, b) and a.sum() == 1
    _assert_same_synapses(ours, ref)
    assert np.ptp(ours.weights) > 1e-3                         # the timings led to different changes


@pytest.mark.parametrize("delay", [5.0, 20.0])
def test_a_long_delay_with_a_mid_slice_pre_spike_matches_nest(kernel, delay):
    """The default 1 ms slices (NEST's for this network) and a history long enough for a driven
    output: eligibility as NEST's (a 20 ms slice gave −1.26 against NEST's −0.199)."""
    n_steps, k = 10000, 4950
    x = np.zeros((n_steps, 2), dtype=np.int64)
    x[k, 0] = 1
    dex = np.full((n_steps, 1), 800.0)
    dex[:int(2 * delay / 0.1) + 2] = 0.0              # NEST cannot schedule the first steps
    ours = RSTDPNetwork(2, 1, w_init=np.zeros((2, 1)), dopamine="spikes", delay=delay,
                        step_ms=1000.0)
    a = ours.run(x, drive_ex=dex)
    ref = NestRSTDPNetwork(2, 1, w_init=np.zeros((2, 1)), delay=delay, input_delay=delay,
                           step_ms=1000.0, drive=True)
    ref.schedule_trains(x, dopamine_spikes=np.zeros(n_steps), drive_ex=dex,
                        drive_in=np.zeros_like(dex))
    b = ref.simulate(n_steps)
    assert np.array_equal(a, b) and a.sum() > 300
    assert ours.eligibility[0, 0] == pytest.approx(float(ref.eligibility[0, 0]), abs=1e-9)
