"""Tests of snakelab.snn without NEST: exact LIF, inputs, STDP closed forms, network state."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import expm

from snakelab.snn import (HiddenRSTDPNetwork, LIFParams, LIFState, Propagators, RSTDPNetwork,
                          RSTDPParams, alpha_psc, eligibility_trace, fi_curve, lif_rate, lif_response,
                          measured_window, poisson_counts, poisson_events, rheobase, rstdp_run,
                          simulate_lif, spike_times_to_counts, stdp_window, weight_change_hold,
                          weight_change_write)
from snakelab.snn import _kernel, io
from snakelab.snn.inputs import check_rates, checked_poisson_events, counts_to_times
from snakelab.snn.state import NetworkState

FIXTURES = Path(__file__).parent / "fixtures"
_trapz = getattr(np, "trapezoid", None) or np.trapz       # numpy < 2 has only trapz


# ----------------------------------------------------------------------------- LIF
@pytest.mark.parametrize("tau_s", [2.0, 5.0, 10.0, 10.0 + 1e-9])
def test_propagators_match_matrix_exponential(tau_s):
    p = LIFParams(tau_syn_ex=tau_s)
    h = 0.1
    P = Propagators.from_params(p, h)
    # state (dI, I, u): dI' = −dI/τs, I' = dI − I/τs, u' = I/C − u/τm
    A = np.array([[-1 / tau_s, 0, 0], [1, -1 / tau_s, 0], [0, 1 / p.C_m, -1 / p.tau_m]])
    E = expm(A * h)
    assert P.P11_ex == pytest.approx(E[0, 0], rel=1e-12)
    assert P.P21_ex == pytest.approx(E[1, 0], rel=1e-12)
    assert P.P31_ex == pytest.approx(E[2, 0], rel=1e-7)
    assert P.P32_ex == pytest.approx(E[2, 1], rel=1e-9)
    assert 1 + P.expm1_tau_m == pytest.approx(E[2, 2], rel=1e-12)


def test_psc_peaks_at_weight_at_tau_syn():
    p = LIFParams(V_th=0.0)              # does not fire
    ex = np.zeros((60, 1))
    ex[9, 0] = 800.0                     # arrives at t = 1.0 ms
    st = LIFState.rest(1)
    simulate_lif(p, ex[:10 + 20], state=st, record=False)   # 2.0 ms = τ_syn after arrival
    assert st.I_ex[0] == pytest.approx(800.0, rel=1e-12)


def test_f_i_curve_matches_grid_analytic_rate():
    h, T = 0.1, 2000.0
    for current in (400.0, 600.0, 1000.0):
        p = LIFParams(I_e=current)
        n = int(T / h)
        spikes, _ = simulate_lif(p, np.zeros((n, 1)), dt=h, record=False)
        times = (np.nonzero(spikes[:, 0])[0] + 1) * h
        isi = np.diff(times)
        ri = p.tau_m / p.C_m * current
        t_free = p.tau_m * math.log(ri / (ri - (p.V_th - p.E_L)))
        expect = p.t_ref + math.ceil(t_free / h - 1e-9) * h     # crossing seen at the step end
        assert np.allclose(isi, expect, atol=1e-9)
        assert 1000.0 / expect == pytest.approx(lif_rate(p, current), rel=h / expect * 1.01)
    assert lif_rate(LIFParams(), 300.0) == 0.0       # below rheobase (375 pA)


def test_refractory_clamp_and_reset():
    p = LIFParams(I_e=2000.0)
    spikes, v = simulate_lif(p, np.zeros((400, 1)))
    k = np.nonzero(spikes[:, 0])[0]
    assert k.size >= 3
    ref = int(round(p.t_ref / 0.1))
    for s in k[:-1]:
        assert np.all(v[s:s + ref + 1, 0] == p.V_reset)      # reset step + 20 clamped steps
        assert v[s + ref + 1, 0] > p.V_reset
    assert np.all(np.diff(k) > ref)


def test_lif_bad_input():
    with pytest.raises(ValueError, match="tau_m"):
        LIFParams(tau_m=0.0)
    with pytest.raises(ValueError, match="V_reset"):
        LIFParams(V_reset=-50.0)
    with pytest.raises(ValueError, match="ex_input"):
        simulate_lif(LIFParams(), -np.ones((5, 1)))
    with pytest.raises(ValueError, match="finite"):
        simulate_lif(LIFParams(), np.full((5, 1), np.nan))
    with pytest.raises(ValueError, match="shape"):
        simulate_lif(LIFParams(), np.zeros((5, 2)), np.zeros((5, 3)))


def test_alpha_psc_peaks_at_the_weight_and_carries_the_right_charge():
    t = np.linspace(-5.0, 200.0, 200001)
    i = alpha_psc(t, 300.0, 2.5)
    assert i.max() == pytest.approx(300.0, rel=1e-8)
    assert t[np.argmax(i)] == pytest.approx(2.5, abs=1e-3)
    assert np.all(i[t < 0] == 0.0)
    assert _trapz(i, t) == pytest.approx(300.0 * math.e * 2.5, rel=1e-6)   # ∫ = w·e·τ_s
    with pytest.raises(ValueError, match="tau_syn"):
        alpha_psc(t, 1.0, 0.0)


def test_fi_curve_matches_analytic_rate_within_one_grid_step():
    p = LIFParams()
    fc = fi_curve(np.array([300.0, 380.0, 500.0, 1000.0, 3000.0]), p)
    assert fc.simulated[0] == 0.0 and fc.analytic[0] == 0.0
    ok = fc.analytic > 0
    isi_sim, isi_ana = 1000.0 / fc.simulated[ok], 1000.0 / fc.analytic[ok]
    assert np.all(isi_sim >= isi_ana - 1e-9) and np.all(isi_sim < isi_ana + 0.1 + 1e-9)
    assert np.all(np.diff(fc.simulated) > 0)
    assert rheobase(p) == pytest.approx(375.0)                 # Table A.2: 15 mV · 250 pF / 10 ms
    below = fi_curve([0.999 * rheobase(p), 1.05 * rheobase(p)], p, duration_ms=2000.0)
    assert below.simulated[0] == 0.0 and below.simulated[1] > 0.0


def test_lif_response_is_simulate_lif_under_the_given_spikes():
    p = LIFParams(I_e=100.0)
    r = lif_response(p, [5.0, 5.0, 12.0], 400.0, [20.0], -300.0, duration_ms=30.0)
    ex, inh = np.zeros((300, 1)), np.zeros((300, 1))
    ex[[49, 119], 0] = 400.0                                   # a repeated time counts once
    inh[199, 0] = -300.0
    _, v = simulate_lif(p, ex, inh)
    np.testing.assert_array_equal(r.v, v[:, 0])
    assert r.t[0] == pytest.approx(0.1) and r.t.shape == (300,)
    # the current of what the membrane got: the repeated 5 ms spike once (it was drawn twice)
    from snakelab.snn.lif import alpha_psc

    once = alpha_psc(r.t - 5.0, 400.0, p.tau_syn_ex) + alpha_psc(r.t - 12.0, 400.0, p.tau_syn_ex)
    np.testing.assert_allclose(r.i_ex, once, rtol=1e-12, atol=1e-9)
    assert np.all(r.i_in <= 0.0)
    empty = lif_response(p, [], 0.0, duration_ms=5.0)
    assert empty.i_ex.shape == (50,) and np.all(empty.i_ex == 0.0) and empty.spike_times.size == 0
    with pytest.raises(ValueError, match="weight_in"):
        lif_response(p, [1.0], 100.0, [2.0], 50.0)


# --------------------------------------------------------------------------- inputs
def test_poisson_seeding_and_rate():
    rates = np.array([0.0, 50.0, 300.0])
    a = poisson_counts(rates, 500, 0.1, np.random.default_rng(4))
    b = poisson_counts(rates, 500, 0.1, np.random.default_rng(4))
    c = poisson_counts(rates, 500, 0.1, np.random.default_rng(5))
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert a.shape == (500, 3) and a[:, 0].sum() == 0
    rng = np.random.default_rng(1)
    total = sum(poisson_counts(rates, 500, 0.1, rng).sum(axis=0) for _ in range(200))
    mean_rate = total / (200 * 0.05)
    assert mean_rate[2] == pytest.approx(300.0, rel=0.03)
    assert mean_rate[1] == pytest.approx(50.0, rel=0.07)
    with pytest.raises(ValueError, match="≥ 0"):
        poisson_counts([-1.0], 10, 0.1, rng)
    with pytest.raises(ValueError, match="finite"):
        poisson_counts([np.nan], 10, 0.1, rng)
    with pytest.raises(TypeError):
        poisson_counts([1.0], 10, 0.1, 3)


def test_poisson_events_are_the_trains_of_poisson_counts():
    rates = np.array([0.0, 80.0, 300.0, 1500.0])
    counts = poisson_counts(rates, 500, 0.1, np.random.default_rng(12))
    steps, inputs = poisson_events(rates, 500, 0.1, np.random.default_rng(12))
    assert steps.size == counts.sum() and np.all(np.diff(steps * 4 + inputs) >= 0)
    dense = np.zeros_like(counts)
    np.add.at(dense, (steps, inputs), 1)
    assert np.array_equal(dense, counts) and counts.max() >= 2      # multiplicities too
    again = checked_poisson_events(check_rates(rates, 4), 500, 0.1, np.random.default_rng(12))
    assert all(np.array_equal(a, b) for a, b in zip(again, (steps, inputs)))   # the network's path
    with pytest.raises(ValueError, match="shape"):
        check_rates(rates, 5)
    with pytest.raises(ValueError, match="≥ 0"):
        poisson_events([-1.0], 10, 0.1, np.random.default_rng(0))


def test_spike_time_round_trip():
    times = [np.array([0.1, 0.5, 0.5, 4.9]), np.array([])]
    counts = spike_times_to_counts(times, 50, 0.1)
    assert counts[4, 0] == 2 and counts.sum() == 4
    back = counts_to_times(counts, 0.1)
    assert np.allclose(back[0], times[0]) and back[1].size == 0
    with pytest.raises(ValueError, match="grid"):
        spike_times_to_counts([np.array([0.15])], 10, 0.1)


# ----------------------------------------------------------------------------- STDP
def test_stdp_window_shape_and_signs():
    d = np.array([-40.0, -20.0, -1.0, 0.0, 1.0, 20.0, 40.0])
    w = stdp_window(d)
    assert w[3] == 0.0
    assert np.all(w[:3] < 0) and np.all(w[4:] > 0)
    assert w[5] == pytest.approx(math.exp(-1.0))
    assert w[1] == pytest.approx(-math.exp(-1.0))
    assert abs(w[4]) > abs(w[5]) > abs(w[6])
    w2 = stdp_window(d, RSTDPParams(A_minus=1.5))
    assert w2[1] == pytest.approx(1.5 * w[1])


def test_measured_window_equals_the_formula_and_has_the_right_signs():
    stdp, lif = RSTDPParams(A_plus=0.7, A_minus=1.3, tau_plus=15.0), LIFParams(tau_minus=25.0)
    dt, w = measured_window(np.array([-30.0, -5.0, 5.0, 30.0]), stdp, lif)
    np.testing.assert_allclose(w, stdp_window(dt, stdp, lif), rtol=1e-10, atol=1e-14)
    assert np.all(w[dt < 0] < 0) and np.all(w[dt > 0] > 0)


def test_eligibility_closed_form_matches_the_network():
    """Random pre trains and a driven output: c read from RSTDPNetwork at every ms equals the
    closed form (post spikes seen one delay late), except at samples less than one delay after
    a pre spike, which the network processes only when it reaches the synapse."""
    rng = np.random.default_rng(7)
    n_in, n_steps = 3, 3000
    drive = np.where(rng.random((n_steps, 1)) < 0.008, 1500.0, 0.0)
    probe = RSTDPNetwork(1, 1, w_init=np.zeros((1, 1)), dopamine="spikes")
    t_out = (np.nonzero(probe.run(np.zeros((n_steps, 1), np.int64), drive_ex=drive)[:, 0])[0] + 1) * 0.1
    x = (rng.random((n_steps, n_in)) < 0.004).astype(np.int64)
    t_in = (np.arange(n_steps) + 1) * 0.1
    # NEST counts a pair twice when a pre spike falls less than one delay after a post spike
    # (a delivery between the two moves t_last_update back): keep such pairs out
    near = np.any((t_in[:, None] > t_out[None] - 0.05) & (t_in[:, None] < t_out[None] + 1.05), axis=1)
    x[near] = 0
    net = RSTDPNetwork(n_in, 1, w_init=np.zeros((n_in, 1)), dopamine="spikes")
    c, post = [], []
    for k in range(0, n_steps, 10):
        out = net.run(x[k:k + 10], drive_ex=drive[k:k + 10])
        post.extend((k + np.nonzero(out[:, 0])[0] + 1) * 0.1)
        c.append(net.eligibility[:, 0])
    c, post = np.array(c), np.round(np.array(post), 6)
    t = np.arange(1, len(c) + 1) * 1.0
    assert post.size >= 5
    for i in range(n_in):
        pre = np.round((np.nonzero(x[:, i])[0] + 1) * 0.1, 6)
        assert not np.any(np.isclose(pre[:, None], post[None] + 1.0))          # no Δt = 0 pairs
        keep = ~np.any((pre[None] > t[:, None] - 1.0 - 1e-9) & (pre[None] <= t[:, None] + 1e-9), axis=1)
        expect = eligibility_trace(pre, post + 1.0, t)
        np.testing.assert_allclose(c[keep, i], expect[keep], rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("mode", ["spikes", "write"])
def test_rstdp_run_weight_is_the_integral_of_c_times_n(mode):
    run = rstdp_run(tau_c=800.0, tau_n=150.0, reward_time_ms=450.0, mode=mode)
    assert run.post_times.size == 3 and np.all(run.w[run.t < 450.0] == 0.0)
    assert run.n.max() == pytest.approx(1.0, rel=0.01)
    dw = _trapz(run.c * run.n, run.t)      # ẇ = c·n (b = 0), sampled every ms
    assert run.w[-1] == pytest.approx(dw, rel=0.02)
    assert run.w[-1] > 0                          # the rewarded pairs were potentiating
    late = rstdp_run(tau_c=800.0, tau_n=150.0, reward_time_ms=900.0, mode=mode)
    assert 0 < late.w[-1] < run.w[-1]


def test_rstdp_run_rejects_bad_modes_and_time_constants():
    with pytest.raises(ValueError, match="mode"):
        rstdp_run(mode="hold")
    with pytest.raises(ValueError, match="tau_c"):
        rstdp_run(tau_c=0.0)


def _quiet_net(mode, c0, w0=100.0, **kw):
    net = RSTDPNetwork(1, 1, w_init=np.array([[w0]]), dopamine=mode, **kw)
    net.state.synapses.c[:] = c0
    return net


@pytest.mark.parametrize("mode", ["write", "hold"])
def test_reward_modes_match_closed_form(mode):
    stdp = RSTDPParams()
    c0, reward = 3.0, 0.8
    net = _quiet_net(mode, c0)
    quiet = np.zeros((500, 1), dtype=np.int64)
    w = [net.weights[0, 0]]
    for _ in range(3):                   # three control steps, reward written each time
        net.step_spikes(quiet, reward)
        w.append(net.weights[0, 0])
    n0 = stdp.reward_factor * reward
    for k in range(3):
        ck = c0 * math.exp(-50.0 * k / stdp.tau_c)
        f = weight_change_write if mode == "write" else weight_change_hold
        assert w[k + 1] - w[k] == pytest.approx(float(f(ck, n0, 50.0, stdp)), rel=1e-10)
    # n: decays within a step in "write" mode, held in "hold" mode
    expect_n = n0 * (math.exp(-50.0 / stdp.tau_n) if mode == "write" else 1.0)
    assert net.dopamine[0, 0] == pytest.approx(expect_n, rel=1e-12)


def test_weight_clipping():
    stdp = RSTDPParams(W_min=0.0, W_max=150.0, reward_factor=1.0)
    net = _quiet_net("write", 50.0, stdp=stdp)
    net.step_spikes(np.zeros((500, 1), dtype=np.int64), 1.0)
    assert net.weights[0, 0] == 150.0
    net.state.synapses.c[:] = -50.0
    net.step_spikes(np.zeros((500, 1), dtype=np.int64), 1.0)
    assert net.weights[0, 0] == 0.0


def test_pre_before_post_raises_eligibility():
    """One pre spike 3 ms before a driven post spike: c = A₊e^{−(t_post + d − t_pre)/τ₊}."""
    net = RSTDPNetwork(1, 1, w_init=np.array([[1.0]]), dopamine="spikes")
    x = np.zeros((300, 1), dtype=np.int64)
    x[49, 0] = 1                                     # pre (parrot) spike at 5.0 ms
    drive = np.zeros((300, 1))
    drive[59, 0] = 1500.0                            # makes the output fire once, soon after 6 ms
    out = net.run(x, drive_ex=drive)
    t_post = (np.nonzero(out[:, 0])[0][0] + 1) * 0.1
    dt = t_post + 1.0 - 5.0                           # seen at the synapse after the delay
    expect = math.exp(-dt / 20.0) * math.exp(-(30.0 - (t_post + 1.0)) / 1000.0)
    assert out[:, 0].sum() == 1
    assert net.eligibility[0, 0] == pytest.approx(expect, rel=1e-12)


# --------------------------------------------------------------------------- network
def test_network_step_shapes_and_seed():
    a = RSTDPNetwork(rng=np.random.default_rng(3))
    b = RSTDPNetwork(rng=np.random.default_rng(3))
    rates = np.full(64, 120.0)
    ca = [a.step(rates, [0.5, -0.5]) for _ in range(3)]
    cb = [b.step(rates, [0.5, -0.5]) for _ in range(3)]
    assert np.array_equal(ca, cb)
    assert ca[0].shape == (2,) and np.all(ca[0] <= 25)
    assert np.array_equal(a.weights, b.weights)
    assert a.time == pytest.approx(150.0)
    assert RSTDPNetwork.engine() in ("numba", "python")


def test_network_recordings():
    net = RSTDPNetwork(4, 2, rng=np.random.default_rng(0))
    net.record("membrane", "spikes", "weights", "eligibility")
    counts = [net.step(np.full(4, 300.0), 1.0) for _ in range(2)]
    rec = net.recording
    assert len(rec["membrane"]) == 2 and rec["membrane"][0].shape == (500, 2)
    assert np.all(rec["membrane"][0] < LIFParams().V_th)
    spikes = np.concatenate(rec["spikes"])
    assert spikes.shape[0] == int(np.sum(counts))
    assert rec["weights"][1].shape == (4, 2)
    with pytest.raises(ValueError, match="can record"):
        net.record("voltage")


def test_save_load_round_trip(tmp_path):
    rng = np.random.default_rng(8)
    net = RSTDPNetwork(8, 2, rng=rng)
    trains = [poisson_counts(np.full(8, 200.0), 500, 0.1, rng) for _ in range(4)]
    for x in trains[:2]:
        net.step_spikes(x, [0.3, -0.3])
    path = tmp_path / "net.npz"
    net.save(path)
    other = RSTDPNetwork.load(path)
    for x in trains[2:]:
        assert np.array_equal(net.step_spikes(x, [1.0, -1.0]), other.step_spikes(x, [1.0, -1.0]))
    assert np.array_equal(net.weights, other.weights)
    wrong = RSTDPNetwork(9, 2)
    with pytest.raises(ValueError, match="shape"):
        wrong.load_state(path)
    data = dict(np.load(path))
    data["version"] = np.array(99)
    np.savez(tmp_path / "v99.npz", **data)
    with pytest.raises(ValueError, match="version 99"):
        RSTDPNetwork.load(tmp_path / "v99.npz")
    np.savez(tmp_path / "junk.npz", a=np.zeros(3))
    with pytest.raises(ValueError, match="not a snakelab"):
        RSTDPNetwork.load(tmp_path / "junk.npz")


def test_state_is_named_and_every_array_has_a_file_key():
    net = RSTDPNetwork(5, 3, rng=np.random.default_rng(0))
    st = net.state
    assert isinstance(st, NetworkState)
    assert st.synapses.w.shape == (15,) and st.neurons.u.shape == (3,)
    assert st.archive.t.shape[0] == 3 and st.pending.shape == (10, 5)
    assert np.array_equal(st.synapses.w.reshape(5, 3), net.weights)
    names = set(st.arrays())
    assert names == set(io.FILE_KEYS)                            # every array is saved
    assert len(set(io.FILE_KEYS.values())) == len(io.FILE_KEYS)  # under its own key
    # the live arrays are the network's: a change shows in the properties
    st.synapses.w[:] = 7.0
    assert np.all(net.weights == 7.0)
    # the kernel's plain tuples follow the field order of the named groups
    for group, fields in ((st.neurons, "u I_ex dI_ex I_in dI_in refractory ring_ex ring_in"),
                          (st.synapses, "w c n K_plus t_last n_time n_index")):
        assert group._fields == tuple(fields.split())
    assert _kernel.plain(st.synapses)[0][0] is st.synapses.w


def test_state_files_written_before_the_typed_state_still_load():
    """tests/fixtures/snn_*state_v1.npz were saved by the code with the string-keyed state;
    loaded now, the networks continue exactly as the saved ones did."""
    expect = np.load(FIXTURES / "snn_state_v1_expected.npz")
    rng = np.random.default_rng(9)
    xs = [poisson_counts(np.full(3, 400.0), 500, 0.1, rng) for _ in range(3)]
    net = RSTDPNetwork.load(FIXTURES / "snn_state_v1.npz")
    assert net.time == pytest.approx(150.0)
    got = [net.step_spikes(x, [1.0, -1.0]) for x in xs]
    assert np.array_equal(got, expect["counts"])
    assert np.array_equal(net.weights, expect["weights"])
    # the eligibility to a few ulp: the fixture was written under an earlier numpy/numba, and the
    # installed one's exponential differs in the last bit (measured: 1.2e-15 relative); the
    # spike counts and the weights stay exact
    np.testing.assert_allclose(net.eligibility, expect["eligibility"], rtol=1e-14, atol=0)
    hid = HiddenRSTDPNetwork.load(FIXTURES / "snn_hidden_state_v1.npz")
    got = [hid.step_spikes(x, [1.0, -1.0]) for x in xs]
    assert np.array_equal(got, expect["hidden_counts"])
    assert np.array_equal(hid.hidden_weights, expect["hidden_weights"])
    assert np.array_equal(hid.weights, expect["hidden_output_weights"])
    assert isinstance(io.load_network(FIXTURES / "snn_hidden_state_v1.npz"), HiddenRSTDPNetwork)
    assert isinstance(io.load_network(FIXTURES / "snn_state_v1.npz"), RSTDPNetwork)
    with pytest.raises(ValueError, match="with a hidden layer"):
        RSTDPNetwork.load(FIXTURES / "snn_hidden_state_v1.npz")


def test_the_io_layer_imports_no_network_and_the_kinds_register_with_it():
    """snn.io is one layer for every saved network: it imports no model (no import circle);
    the networks register their kinds with it, and the names that once moved there from
    snn.network (0.1) are gone from snn.network."""
    import ast
    from pathlib import Path

    import snakelab.snn.network as network

    tree = ast.parse(Path(io.__file__).read_text())
    imported = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
    imported |= {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    assert not [m for m in imported if m.startswith("snakelab.snn")], imported
    assert {"rstdp", "hidden"} <= set(io._STATE) and {"rstdp", "masked"} <= set(io._TRAINED)
    for name in ("STATE_VERSION", "write_state_file", "read_state_file", "strip_prefix"):
        assert not hasattr(network, name)
    with pytest.raises(TypeError, match="net must be one of the networks registered"):
        io.save_network(object(), "/tmp/never.npz")


def test_network_bad_input():
    with pytest.raises(ValueError, match="dopamine"):
        RSTDPNetwork(dopamine="pulse")
    with pytest.raises(ValueError, match="multiple"):
        RSTDPNetwork(step_ms=50.05)
    with pytest.raises(ValueError, match="W_max"):
        RSTDPParams(W_min=10.0, W_max=0.0)
    with pytest.raises(ValueError, match="tau_c"):
        RSTDPParams(tau_c=-1.0)
    net = RSTDPNetwork(4, 2)
    with pytest.raises(ValueError, match="shape"):
        net.step(np.ones(5))
    with pytest.raises(ValueError, match="≥ 0"):
        net.step(-np.ones(4))
    with pytest.raises(ValueError, match="≥ 0"):
        net.run(-np.ones((10, 4), dtype=int))
    with pytest.raises(ValueError, match="multiple"):
        net.run(np.zeros((15, 4), dtype=int))


@pytest.mark.slow
def test_compiled_and_interpreted_kernel_agree(monkeypatch):
    """The numba kernel and the same code run by the Python interpreter give equal numbers."""
    if _kernel.ENGINE != "numba":
        pytest.skip("numba not installed: only the interpreted kernel exists")
    rng = np.random.default_rng(2)
    x = poisson_counts(np.full(3, 250.0), 100, 0.1, rng)
    a = RSTDPNetwork(3, 2, rng=np.random.default_rng(1), step_ms=10.0)
    b = RSTDPNetwork(3, 2, rng=np.random.default_rng(1), step_ms=10.0)
    a.step_spikes(x, [1.0, -1.0])
    monkeypatch.setattr(_kernel, "run_kernel", _kernel.run_kernel.py_func)
    b.step_spikes(x, [1.0, -1.0])
    assert np.array_equal(a.state.neurons.u, b.state.neurons.u)
    assert np.allclose(a.weights, b.weights, rtol=1e-14, atol=0)
    assert np.allclose(a.eligibility, b.eligibility, rtol=1e-12, atol=1e-14)


# ---------------------------------------------------------------------- hidden layer
def test_hidden_network_shapes_seed_and_fixed_hidden_weights():
    kw = dict(w_hidden=(300.0, 900.0), w_init=(500.0, 501.0))
    a = HiddenRSTDPNetwork(16, 5, 2, rng=np.random.default_rng(4), **kw)
    b = HiddenRSTDPNetwork(16, 5, 2, rng=np.random.default_rng(4), **kw)
    wh0, wo0 = a.hidden_weights, a.weights
    assert wh0.shape == (16, 5) and wo0.shape == (5, 2)
    assert np.all((wh0 >= 300.0) & (wh0 <= 900.0))
    rates = np.full(16, 200.0)
    ca = [a.step(rates, [1.0, -1.0]) for _ in range(6)]
    cb = [b.step(rates, [1.0, -1.0]) for _ in range(6)]
    assert np.array_equal(ca, cb) and ca[0].shape == (2,) and ca[0].dtype.kind == "i"
    assert a.hidden_counts.shape == (5,) and a.hidden_counts.sum() > 0
    assert np.array_equal(a.hidden_weights, wh0)                    # fixed synapses
    assert np.max(np.abs(a.weights - wo0)) > 1e-3                   # plastic ones learn
    assert a.weights[:, 0].mean() > wo0[:, 0].mean() and a.weights[:, 1].mean() < wo0[:, 1].mean()
    assert a.time == pytest.approx(300.0) and a.membrane.shape == (2,) and a.hidden_membrane.shape == (5,)
    with pytest.raises(ValueError, match="hidden_plastic"):
        a.step(rates, 1.0, hidden_reward=1.0)
    with pytest.raises(ValueError, match="shape"):
        a.step(np.ones(5))


def test_hidden_spikes_drive_outputs_with_the_synaptic_delay():
    """Output membrane = simulate_lif under the hidden spikes × weights, arriving d later."""
    rng = np.random.default_rng(6)
    net = HiddenRSTDPNetwork(8, 3, 2, w_hidden=(700.0, 1200.0), w_init=(100.0, 300.0), rng=rng)
    net.record("membrane", "spikes")
    x = poisson_counts(np.full(8, 250.0), 1000, 0.1, rng)
    net.run(x)                                      # no reward: n = 0, weights stay fixed
    hs = np.concatenate(net.recording["hidden_spikes"])
    assert hs.shape[0] > 10
    d = 10
    ex = np.zeros((1000, 2))
    w = net.weights
    for t, i in hs:                                 # hidden spike at t arrives at t + d
        row = int(round(t / 0.1)) - 1 + d
        if row < 1000:
            ex[row] += w[int(i)]
    _, v = simulate_lif(LIFParams(), ex)
    assert np.max(np.abs(net.recording["membrane"][0] - v)) < 1e-9


def test_plastic_hidden_synapses_follow_the_rstdp_rule():
    stdp = RSTDPParams()
    net = HiddenRSTDPNetwork(2, 3, 2, hidden_plastic=True, w_hidden=np.full((2, 3), 100.0),
                             w_init=np.full((3, 2), 100.0))
    net.hidden.state.synapses.c[:] = 2.0
    quiet = np.zeros((500, 2), dtype=np.int64)
    reward = np.array([0.6, -0.2])                  # hidden synapses: the mean, 0.2
    net.step_spikes(quiet, reward)
    dw = float(weight_change_write(2.0, stdp.reward_factor * 0.2, 50.0, stdp))
    assert np.allclose(net.hidden_weights - 100.0, dw, rtol=1e-10, atol=0)
    assert np.allclose(net.hidden_dopamine, stdp.reward_factor * 0.2 * math.exp(-50.0 / stdp.tau_n))
    net.step_spikes(quiet, reward, hidden_reward=-1.0)
    assert net.hidden_dopamine[0, 0] == pytest.approx(-stdp.reward_factor * math.exp(-50.0 / stdp.tau_n))
    # pre before post on a hidden synapse: one strong input spike makes hidden neuron 0 fire
    net = HiddenRSTDPNetwork(1, 1, 1, hidden_plastic=True, w_hidden=np.array([[2500.0]]),
                             w_init=np.array([[1.0]]), dopamine="spikes")
    x = np.zeros((300, 1), dtype=np.int64)
    x[49, 0] = 1                                    # input spike at 5.0 ms
    net.record("spikes")
    net.run(x)
    t_post = net.recording["hidden_spikes"][0][:, 0]
    assert t_post.size == 1
    dt = t_post[0] + 1.0 - 5.0
    expect = math.exp(-dt / 20.0) * math.exp(-(30.0 - (t_post[0] + 1.0)) / 1000.0)
    assert net.hidden_eligibility[0, 0] == pytest.approx(expect, rel=1e-12)


def test_hidden_network_save_load(tmp_path):
    rng = np.random.default_rng(9)
    net = HiddenRSTDPNetwork(6, 4, 2, hidden_plastic=True, w_hidden=(600.0, 1200.0), rng=rng)
    trains = [poisson_counts(np.full(6, 250.0), 500, 0.1, rng) for _ in range(4)]
    for x in trains[:2]:
        net.step_spikes(x, [0.5, -0.5])
    path = tmp_path / "hidden.npz"
    net.save(path)
    other = HiddenRSTDPNetwork.load(path)
    assert other.n_hidden == 4 and other.hidden_plastic
    for x in trains[2:]:
        assert np.array_equal(net.step_spikes(x, [1.0, -1.0]), other.step_spikes(x, [1.0, -1.0]))
    assert np.array_equal(net.weights, other.weights)
    assert np.array_equal(net.hidden_weights, other.hidden_weights)
    with pytest.raises(ValueError, match="shape"):
        HiddenRSTDPNetwork(6, 5, 2, hidden_plastic=True).load_state(path)
    RSTDPNetwork(6, 2).save(tmp_path / "flat.npz")
    with pytest.raises(ValueError, match="without hidden layer"):
        HiddenRSTDPNetwork.load(tmp_path / "flat.npz")


# -- found by trying unseen cases (issue probe11) -------------------------------------------
def test_rates_beyond_max_rate_are_refused_not_drawn():
    """Rates of 10⁹ Hz drew 10⁸ spikes per input and step: MemoryError from deep inside."""
    from snakelab.snn import RSTDPNetwork, poisson_counts, poisson_events
    from snakelab.snn.inputs import MAX_RATE

    net = RSTDPNetwork(4, 2, rng=0)
    with pytest.raises(ValueError, match=r"rates must be in \[0, 100000\] Hz"):
        net.step(np.full(4, 1e9))
    rng = np.random.default_rng(0)
    for f in (poisson_counts, poisson_events):
        with pytest.raises(ValueError, match="rates must be in"):
            f(np.full(2, 2 * MAX_RATE), 10, 0.1, rng)
    with pytest.raises(ValueError, match="rates must be ≥ 0"):
        net.step(-np.ones(4))
    assert net.step(np.full(4, MAX_RATE)).shape == (2,)


@pytest.mark.parametrize("reward", [True, np.bool_(False), "1", b"1"])
def test_reward_refuses_bools_and_strings(reward):
    """A bool or a string reward was taken as 1.0 (or 0.0) silently."""
    from snakelab.snn import RSTDPNetwork

    with pytest.raises(TypeError, match="reward"):
        RSTDPNetwork(4, 2, rng=0).step(np.ones(4), reward)


@pytest.mark.parametrize("times", [[-5.0], [0.0], [0.05]])
def test_lif_response_refuses_arrivals_before_the_first_grid_step(times):
    """An arrival at or before t = 0 landed on row −1 and numpy put it at the end of the run
    (−5 ms gave spikes at 95.6 and 97.8 ms of a 100 ms run)."""
    from snakelab.snn import lif_response

    with pytest.raises(ValueError, match="ex_times must round to a grid time"):
        lif_response(LIFParams(), times, 20000.0)
    with pytest.raises(ValueError, match="in_times must round to a grid time"):
        lif_response(LIFParams(), [10.0], 400.0, times, -100.0)
    with pytest.raises(ValueError, match="dt"):
        lif_response(LIFParams(), [10.0], 400.0, dt=0.0)
    late = lif_response(LIFParams(), [10.0, 500.0], 20000.0)          # after the run: left out
    assert np.array_equal(late.spike_times, lif_response(LIFParams(), [10.0], 20000.0).spike_times)


def test_poisson_draw_that_asks_for_too_many_spikes_is_refused():
    """dt = 10⁹ ms asked for 3·10⁹ spikes per input: MemoryError."""
    from snakelab.snn import poisson_counts

    with pytest.raises(ValueError, match="at most 1e7 spikes per input"):
        poisson_counts(np.full(2, 300.0), 10, 1e9, np.random.default_rng(0))


def test_a_damaged_state_archive_is_a_clear_value_error(tmp_path):
    """Found by trying unseen cases: a file that starts like a zip archive but is not one
    raised zipfile.BadZipFile from deep inside numpy."""
    from snakelab.snn import load_network

    bad = tmp_path / "net.npz"
    bad.write_bytes(b"PK\x03\x04garbage")
    with pytest.raises(ValueError, match=r"is not a snakelab network state \(\.npz\)"):
        load_network(bad)


def test_initial_weights_must_lie_within_the_bounds_and_plastic_must_be_a_bool():
    # given weights beyond [W_min, W_max] were clipped at the first update without a word
    # (a drawn start keeps NEST's behaviour: a sweep of W_max below it relies on it)
    from snakelab.snn import RSTDPNetwork, RSTDPParams

    stdp = RSTDPParams(W_min=-1000.0, W_max=10000.0)
    with pytest.raises(ValueError, match=r"w_init must lie within .*\[-1000, 10000\] pA, got weights in \[50000"):
        RSTDPNetwork(4, 2, stdp=stdp, w_init=np.full((4, 2), 50000.0))
    RSTDPNetwork(4, 2, stdp=stdp, w_init=(-2000.0, 0.0))     # drawn: clipped at the first update
    RSTDPNetwork(4, 2, stdp=stdp, w_init=np.full((4, 2), 10000.0))          # the bound itself
    with pytest.raises(TypeError, match="plastic must be a bool, got 'no'"):
        RSTDPNetwork(4, 2, plastic="no")


def test_a_static_network_drawn_beyond_the_bounds_can_be_frozen():
    """Found by a probe: static synapses never update, so their weights are not clipped; a
    ``plastic=False`` network drawn at 500 pA with W_max = 100 pA could not be frozen (its
    weights, given back, were refused as beyond the bounds). The frozen copy keeps them."""
    from snakelab.snn import RSTDPNetwork, RSTDPParams

    net = RSTDPNetwork(4, 2, stdp=RSTDPParams(W_max=100.0), plastic=False,
                       rng=np.random.default_rng(0))
    assert net.weights.min() >= 500.0
    frozen = net.frozen(seed=1)
    np.testing.assert_array_equal(frozen.weights, net.weights)
    frozen.weights = np.full((4, 2), 700.0)                 # the setter agrees: static weights
    with pytest.raises(ValueError, match=r"w_init must lie within"):
        RSTDPNetwork(4, 2, stdp=RSTDPParams(W_max=100.0), w_init=np.full((4, 2), 500.0))


# -- long delays: the spike history and the slices (found by a probe) ---------------------------
def _driven_pair(k, **kw):
    """Input 0 spikes once at step k while output 0 is driven to fire every 2.1 ms for 1 s:
    the network's eligibility and eq. 5.5's closed form for the same spikes."""
    from snakelab.snn.stdp import eligibility_trace

    net = RSTDPNetwork(2, 1, w_init=np.zeros((2, 1)), dopamine="spikes", step_ms=1000.0, **kw)
    x = np.zeros((10000, 2), dtype=np.int64)
    x[k, 0] = 1
    out = net.run(x, drive_ex=np.full((10000, 1), 1e4))
    post = (np.nonzero(out[:, 0])[0] + 1) * 0.1
    return net, float(net.eligibility[0, 0]), float(
        eligibility_trace([(k + 1) * 0.1], post + net.delay, [1000.0])[0])


@pytest.mark.parametrize("k, kw", [(4999, {"delay": 100.0}), (4950, {"delay": 200.0}),
                                   (4999, {"delay": 1.0, "deliver_interval": 1000}),
                                   (4950, {"delay": 20.0})])
def test_long_delays_give_eq_5_5s_eligibility(k, kw):
    """A 100 ms delay holds about 48 post spikes per output, a 1 s delivery interval 476: the
    history has room for them (it held 64 and dropped the oldest: c was −5.80 against −0.315),
    and 1 ms slices send a mid-slice pre spike before the delivery passes it."""
    net, got, closed = _driven_pair(k, **kw)
    assert got == pytest.approx(closed, abs=1e-9)
    assert net.state.archive.t.shape[1] > 64 or kw["delay"] == 20.0


@pytest.mark.filterwarnings("error")
def test_a_long_delay_with_short_time_constants_builds_without_overflow():
    """Found by a probe: delay and step of 1 s with τ = 0.1 ms made the exponential tables
    overflow at their far k > 0 end (a RuntimeWarning); those entries are inf, as exp itself,
    and the looked-up ones stay finite: the weights after a driven step are finite."""
    stdp = RSTDPParams(tau_plus=0.1, tau_c=0.1, tau_n=0.1)
    net = RSTDPNetwork(4, 2, stdp=stdp, delay=1000.0, step_ms=1000.0,
                       rng=np.random.default_rng(0))
    net.step(np.full(4, 300.0))
    assert np.isfinite(net.weights).all()


def test_the_default_slice_is_one_ms_or_the_delay():
    assert RSTDPNetwork(2, 1, delay=20.0).min_delay == 1.0
    assert RSTDPNetwork(2, 1, delay=0.5).min_delay == 0.5
    assert RSTDPNetwork(2, 1, delay=20.0, min_delay=20.0, step_ms=100.0).min_delay == 20.0


def test_a_state_file_whose_history_length_exceeds_its_table_is_refused(tmp_path):
    net = RSTDPNetwork(2, 1)
    path = tmp_path / "net.npz"
    net.save(path)
    with np.load(path) as f:
        data = dict(f)
    data["state_h_len"] = np.array([1000])
    np.savez(path, **data)
    with pytest.raises(ValueError, match=r"damaged: state 'h_len' must hold integers in \[0, 64\]"):
        RSTDPNetwork.load(path)


def test_network_files_take_numpy_scalars_and_refuse_what_they_cannot_read(tmp_path):
    """Found by probes: numpy scalars failed only when saving (after a training), ``extra``
    could overwrite the file's own entries, an empty or .npy file crashed the readers."""
    from snakelab.snn.io import load_trained, read_trained, save_trained

    net = RSTDPNetwork(4, 2, lif=LIFParams(C_m=np.float32(250.0)), step_ms=np.int64(50))
    net.save(tmp_path / "state")                               # written as state.npz
    assert RSTDPNetwork.load(tmp_path / "state").lif.C_m == 250.0
    save_trained(tmp_path / "t.npz", net, task="demo", seed=np.int64(3),
                 extra={"steps": np.int64(4699), "rate": np.float32(0.5)})
    meta, _ = read_trained(tmp_path / "t.npz", "demo")
    assert meta["seed"] == 3 and meta["steps"] == 4699 and meta["rate"] == 0.5
    with pytest.raises(ValueError, match=r"extra must not set the file's own entries \['task'\]"):
        save_trained(tmp_path / "u.npz", net, task="demo", extra={"task": "tracking"})
    (tmp_path / "empty.npz").write_bytes(b"")
    np.save(tmp_path / "one.npy", np.zeros(3))
    for bad in ("empty.npz", "one.npy"):
        with pytest.raises(ValueError, match="not a"):
            RSTDPNetwork.load(tmp_path / bad)
        with pytest.raises(ValueError, match="not a readable snakelab trained-network file"):
            load_trained(tmp_path / bad, task="demo")


def test_the_trained_format_keeps_the_timing(tmp_path):
    """Found by a probe: a network saved with dt 0.5, delay 2 and step_ms 20 came back with the
    defaults (0.1, 1, 50)."""
    from snakelab.snn.io import load_trained, save_trained

    net = RSTDPNetwork(6, 2, dt=0.5, delay=2.0, min_delay=1.0, step_ms=20.0, dopamine="spikes",
                       deliver_interval=2)
    save_trained(tmp_path / "t.npz", net, task="demo")
    back, _ = load_trained(tmp_path / "t.npz", task="demo")
    for name in ("dt", "delay", "min_delay", "step_ms", "dopamine_mode", "deliver_interval"):
        assert getattr(back, name) == getattr(net, name), name


def test_loading_a_state_uses_up_no_random_numbers(tmp_path):
    """Found by a probe: load(path, rng=g) drew throwaway initial weights from g, so the loaded
    network and the saved one, both continued with default_rng(9), fired differently."""
    net = RSTDPNetwork(6, 2, rng=np.random.default_rng(3))
    net.step_spikes(poisson_counts(np.full(6, 300.0), 500, 0.1, np.random.default_rng(4)), [1, -1])
    net.save(tmp_path / "s.npz")
    back = RSTDPNetwork.load(tmp_path / "s.npz", rng=np.random.default_rng(9))
    net.rng = np.random.default_rng(9)
    rates = np.full(6, 250.0)
    assert [net.step(rates).tolist() for _ in range(3)] == [back.step(rates).tolist() for _ in range(3)]


def test_lif_response_draws_the_current_the_membrane_received():
    """Found by a probe: two spikes at 1.0 ms drew a current of 200 pA where the membrane, as
    documented, counted one; a spike at 1.04 ms drew its current from 1.04 ms, fed at 1.0."""
    from snakelab.snn.lif import lif_response

    p = LIFParams()
    one, two = lif_response(p, [1.0], 100.0), lif_response(p, [1.0, 1.0], 100.0)
    assert np.array_equal(two.v, one.v) and np.array_equal(two.i_ex, one.i_ex)
    off = lif_response(p, [1.04], 100.0)
    assert np.array_equal(off.i_ex, one.i_ex) and np.array_equal(off.v, one.v)


def test_load_state_refuses_a_file_of_another_configuration(tmp_path):
    """Found by a probe: weights of ~503 pA loaded into a network with W_max = 10 and another
    τ_m without a word (only the shapes were checked)."""
    RSTDPNetwork(4, 2).save(tmp_path / "s.npz")
    other = RSTDPNetwork(4, 2, stdp=RSTDPParams(W_min=-10.0, W_max=10.0), w_init=np.zeros((4, 2)))
    with pytest.raises(ValueError, match=r"another configuration \(stdp differ"):
        other.load_state(tmp_path / "s.npz")
    RSTDPNetwork(4, 2).load_state(tmp_path / "s.npz")        # the same configuration loads
