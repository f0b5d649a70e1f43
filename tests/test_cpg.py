"""Tests of snakelab.cpg: fixed point, filters, integrator order, peers, scalar references, errors."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from snakelab.cpg import (MODELS, CPGCommand, GradientCPG, GradientCPGParams, HopfCPG, HopfCPGParams,
                          KuramotoCPG, KuramotoCPGParams, VanDerPolCPG, VanDerPolCPGParams, convergence_time,
                          convergence_tolerance, coupling_matrices, euler_step, incidence_matrix,
                          phase_difference_paths, potential_grid, printed_matrices, rk4_step)
from snakelab.cpg.scalar import count_operations, scalar_model, time_ratios


def test_incidence_matrix_rows():
    T = incidence_matrix(4)
    assert T.shape == (3, 4)
    np.testing.assert_array_equal(T @ np.array([4.0, 3.0, 1.0, 7.0]), [1.0, 2.0, -6.0])
    np.testing.assert_array_equal(T.sum(axis=1), 0.0)


@pytest.mark.parametrize("mu", [0.7, (0.5, 2.0, 3.0), (1.0, 2.0, 0.5, 4.0)])
def test_rhs_equals_matrix_form(mu):
    rng = np.random.default_rng(1)
    theta = rng.uniform(-1, 1, 3)
    cpg = GradientCPG(4, CPGCommand(frequency=2.0, phase_lag=tuple(theta)), GradientCPGParams(mu=mu),
                      phases=rng.uniform(-3, 3, 4))
    A, B = coupling_matrices(4, mu)
    np.testing.assert_allclose(cpg.rhs(cpg.y)[0], 2.0 + A @ cpg.y[0] + B @ theta, atol=1e-12)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(2, 6), per=st.sampled_from(["shared", "edge", "osc"]))
def test_fixed_point_is_commanded_phase_lag(seed, n, per):
    rng = np.random.default_rng(seed)
    theta = rng.uniform(-math.pi, math.pi, n - 1)
    mu = {"shared": float(rng.uniform(2, 10)), "edge": tuple(rng.uniform(2, 10, n - 1)),
          "osc": tuple(rng.uniform(2, 10, n))}[per]
    cpg = GradientCPG(n, CPGCommand(frequency=3.0, phase_lag=tuple(theta)), GradientCPGParams(mu=mu),
                      phases=rng.uniform(-math.pi, math.pi, n))
    cpg.run(np.arange(0.0, 25.0, 0.01), max_step=0.01)
    np.testing.assert_allclose(cpg.phase_differences, theta, atol=1e-6)
    np.testing.assert_allclose(cpg.rhs(cpg.y)[0], 3.0, atol=1e-5)   # locked at the common ω


def test_printed_matrices_have_the_wrong_fixed_point():
    n, mu, theta = 3, 2.5, np.array([0.4, -0.3])
    A, B = printed_matrices(n, mu)
    phi = np.zeros(n)
    for _ in range(20000):
        phi = phi + 0.001 * (A @ phi + B @ theta)
    diff = incidence_matrix(n) @ phi
    np.testing.assert_allclose(diff, theta / mu, atol=1e-6)       # not θ̃: the erratum
    assert np.max(np.abs(diff - theta)) > 0.1


@pytest.mark.parametrize("a", [1.0, 10.0])
def test_filters_critically_damped_no_overshoot(a):
    cpg = GradientCPG(3, CPGCommand(amplitude=0.2, bias=-0.1), GradientCPGParams(a=a), start="steady")
    cpg.set_command(amplitude=0.8, bias=0.5)
    tr = cpg.run(np.arange(0.0, 20.0 / a, 0.005))
    assert tr.amplitude.max() <= 0.8 + 1e-12 and tr.bias.max() <= 0.5 + 1e-12
    assert np.all(np.diff(tr.amplitude[:, 0]) >= -1e-15)         # monotone rise
    exact = 0.8 - 0.6 * (1 + a * tr.t / 2) * np.exp(-a * tr.t / 2)
    np.testing.assert_allclose(tr.amplitude[:, 0], exact, atol=1e-7)


def _error(method, dt, t_end=1.0):
    cpg = GradientCPG(3, CPGCommand(frequency=2.0, phase_lag=(0.5, 0.5), amplitude=0.6),
                      GradientCPGParams(mu=3.0, a=6.0), start="rest", phases=[1.0, 0.0, -2.0])
    e0 = cpg.phase_differences - 0.5
    cpg.advance(t_end, max_step=dt, method=method)
    # exact: Θ − Θ̃ = exp(−μ T Tᵀ t)(Θ0 − Θ̃);  r = R(1 − (1 + at/2)e^{−at/2})
    T = incidence_matrix(3)
    w, V = np.linalg.eigh(T @ T.T)
    e = V @ (np.exp(-3.0 * w * t_end) * (V.T @ e0))
    r = 0.6 * (1 - (1 + 3.0 * t_end) * np.exp(-3.0 * t_end))
    return max(np.abs(cpg.phase_differences - 0.5 - e).max(), np.abs(cpg.y[1] - r).max())


@pytest.mark.parametrize("method, order", [("rk4", 4.0), ("euler", 1.0)])
def test_integrator_order(method, order):
    dts = [0.04, 0.02, 0.01] if method == "rk4" else [0.004, 0.002, 0.001]
    errs = [_error(method, dt) for dt in dts]
    slopes = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(slopes - order) < 0.25), slopes


def test_generic_steppers_on_exponential():
    f = lambda y: -y                                               # noqa: E731
    assert abs(rk4_step(f, np.array([1.0]), 0.1)[0] - math.exp(-0.1)) < 1e-7
    assert euler_step(f, np.array([1.0]), 0.1)[0] == pytest.approx(0.9)


def _freq_amp(trace, t_from):
    m = trace.t >= t_from
    x = trace.output[m] - trace.bias[m]
    t = trace.t[m]
    amp = (x.max(axis=0) - x.min(axis=0)) / 2
    freqs, crossings = [], []
    for j in range(x.shape[1]):                                     # upward zero crossings
        s = np.nonzero((x[:-1, j] < 0) & (x[1:, j] >= 0))[0]
        tc = t[s] - x[s, j] * (t[s + 1] - t[s]) / (x[s + 1, j] - x[s, j])
        freqs.append(2 * math.pi / np.mean(np.diff(tc)))
        crossings.append(tc)
    freqs = np.array(freqs)
    lags = []                                                       # delay of i+1 behind i, as phase
    for j in range(x.shape[1] - 1):
        a, b = crossings[j], crossings[j + 1]
        d = [b[b > ta][0] - ta for ta in a[:-1] if np.any(b > ta)]
        lags.append(freqs[j] * np.mean(d))
    return freqs, amp, np.array(lags)


@pytest.mark.parametrize("name", list(MODELS))
def test_models_oscillate_at_commanded_frequency_amplitude_and_lag(name):
    cmd = CPGCommand(frequency=1.5 * math.pi, phase_lag=2 * math.pi / 9, amplitude=math.radians(40),
                     bias=0.1)
    cpg = MODELS[name](4, cmd, start="steady", phases=[0.0, 1.0, -1.0, 2.5])
    cpg.y[:-2] *= 0.8                                               # perturbed amplitude too
    tr = cpg.run(np.arange(0.0, 25.0, 0.005))
    freqs, amp, lag = _freq_amp(tr, 20.0)
    tol = 0.02 if name == "vanderpol" else 1e-3
    np.testing.assert_allclose(freqs, 1.5 * math.pi, rtol=tol)
    np.testing.assert_allclose(amp, math.radians(40), rtol=tol)
    np.testing.assert_allclose(lag, 2 * math.pi / 9, atol=0.02 if name == "vanderpol" else 1e-3)
    np.testing.assert_allclose(tr.bias[-1], 0.1, atol=1e-6)


@pytest.mark.parametrize("name", list(MODELS))
def test_scalar_reference_matches_vectorised_step(name):
    rng = np.random.default_rng(3)
    cmd = CPGCommand(frequency=(3.0, 3.5, 2.5), phase_lag=(0.4, -0.2), amplitude=0.5, bias=0.1,
                     profile=(0.5, 0.8, 1.0))
    cpg = MODELS[name](3, cmd, start="steady", phases=rng.uniform(-3, 3, 3))
    cpg.y = cpg.y * rng.uniform(0.8, 1.2, cpg.y.shape)
    ref = scalar_model(cpg)
    x = ref.step()
    cpg.step(0.005)
    np.testing.assert_allclose(ref.y, cpg.y.ravel(), atol=1e-13)
    np.testing.assert_allclose(x, cpg.output(), atol=1e-13)


def test_operation_counts_are_counted_from_the_code():
    cmd = CPGCommand(frequency=2 * math.pi, phase_lag=1.0, amplitude=0.5)
    ops = {k: count_operations(cls(3, cmd)) for k, cls in MODELS.items()}
    # gradient, n = 3: per rhs 2 edges × 5 + 3 × 2 filters × 4 = 34; RK4 on 15 states: 3·15·2 + 15·6;
    # outputs: 3 × (sin, ×, +)
    g = ops["gradient"]
    assert g.arithmetic == 4 * 34 + 15 * 12 + 6 and g.trig == 3
    assert ops["kuramoto"].trig == 4 * 2 + 3                        # one sine per edge per stage
    assert ops["hopf"].trig == 0 and ops["vanderpol"].trig == 0


class _VirtualMachine:
    """Scalar models that cost ``cost[name]`` virtual seconds per step on a clock of their own;
    the reference's steps numbered in ``slow`` run ``factor`` times slower (a moment of load)."""

    def __init__(self, cost, reference, slow=range(0), factor=1.0):
        self.now, self.cost, self.reference = 0.0, cost, reference
        self.slow, self.factor, self.ref_steps = slow, factor, 0

    def clock(self):
        return self.now

    def model(self, cpg, dt):
        vm, name = self, cpg.name

        class _Model:
            def step(self):
                k = 1.0
                if name == vm.reference:
                    k = vm.factor if vm.ref_steps in vm.slow else 1.0
                    vm.ref_steps += 1
                vm.now += vm.cost[name] * k

        return _Model()


def _three_models():
    cmd = CPGCommand(frequency=2 * math.pi, phase_lag=1.0, amplitude=0.5)
    return {k: MODELS[k](3, cmd) for k in ("gradient", "kuramoto", "hopf")}


def test_time_ratios_are_medians_of_paired_rounds(monkeypatch):
    import snakelab.cpg.scalar as scalar

    cost = {"gradient": 2.0, "kuramoto": 2.5, "hopf": 3.0}
    vm = _VirtualMachine(cost, "gradient")
    monkeypatch.setattr(scalar, "scalar_model", vm.model)
    r = time_ratios(_three_models(), "gradient", steps=10, rounds=7, clock=vm.clock)
    assert r.ratio == pytest.approx({"gradient": 1.0, "kuramoto": 1.25, "hopf": 1.5})
    assert r.seconds == pytest.approx(cost)
    assert r.quartiles["hopf"] == pytest.approx((1.5, 1.5))
    assert (r.rounds, r.steps, r.reference) == (7, 10, "gradient")
    # one round in which the reference alone ran 10× slower (a loaded moment): an outlier
    # among the per-round ratios, which moves neither their median nor their quartiles
    vm = _VirtualMachine(cost, "gradient", slow=range(20, 30), factor=10.0)
    monkeypatch.setattr(scalar, "scalar_model", vm.model)
    r = time_ratios(_three_models(), "gradient", steps=10, rounds=7, clock=vm.clock)
    assert r.ratio == pytest.approx({"gradient": 1.0, "kuramoto": 1.25, "hopf": 1.5})
    assert r.quartiles["kuramoto"] == pytest.approx((1.25, 1.25))


def test_time_ratios_refuse_a_reference_not_among_the_models_and_empty_rounds():
    models = _three_models()
    with pytest.raises(ValueError, match="reference must name one of the models"):
        time_ratios(models, "vanderpol", steps=1, rounds=1)
    with pytest.raises(ValueError, match="rounds must be an integer in"):
        time_ratios(models, "gradient", steps=1, rounds=0)
    with pytest.raises(ValueError, match="steps must be an integer in"):
        time_ratios(models, "gradient", steps=0, rounds=1)
    with pytest.raises(TypeError, match="models must be a dict"):
        time_ratios([models["gradient"]], "gradient")
    with pytest.raises(ValueError, match="taking no time"):
        time_ratios(models, "gradient", steps=1, rounds=2, clock=lambda: 0.0)


def test_convergence_tolerance_and_time():
    x = np.array([[0.0, 1.0, 3.0], [1.0, 1.0, 1.0]])
    np.testing.assert_allclose(convergence_tolerance(x), [1.5, 0.0])
    t = np.arange(5.0)
    assert convergence_time(t, np.array([1.0, 0.0, 1.0, 0.0, 0.0]), 0.5) == 3.0
    assert convergence_time(t, np.ones(5), 0.5) == math.inf


def test_commands_can_change_while_running_and_output_stays_continuous():
    cpg = GradientCPG(4, CPGCommand(frequency=2 * math.pi, phase_lag=0.0, amplitude=0.35))

    def schedule(t, c):
        if abs(t - 1.0) < 1e-9:
            c.set_command(frequency=math.pi, bias=0.2, amplitude=0.5)

    tr = cpg.run(np.arange(0.0, 4.0, 0.005), schedule=schedule)
    steady = np.abs(np.diff(tr.output[tr.t < 1.0], axis=0)).max()
    assert np.abs(np.diff(tr.output, axis=0)).max() < 2 * steady
    np.testing.assert_allclose(np.gradient(tr.output[:, 0], tr.t)[300:700], tr.rate[300:700, 0], atol=0.02)
    # a phase-lag switch 0 → π slews the phases at ≈ μ·π rad/s: fast but still continuous,
    # |Δx| per step ≤ dt·r·max|φ̇| (+ the filters' small share)
    cpg.set_command(phase_lag=math.pi)
    tr2 = cpg.run(np.arange(4.0, 8.0, 0.005))
    assert np.abs(np.diff(tr2.output, axis=0)).max() <= 0.005 * np.abs(tr2.rate).max() * 1.05
    np.testing.assert_allclose(cpg.phase_differences, math.pi, atol=1e-4)


@pytest.mark.parametrize("cls, kw", [(GradientCPGParams, {"mu": 0.0}), (GradientCPGParams, {"mu": -1.0}),
                                     (GradientCPGParams, {"mu": (1.0, -2.0)}), (GradientCPGParams, {"a": 0.0}),
                                     (KuramotoCPGParams, {"coupling": 0.0}), (HopfCPGParams, {"gamma": -1.0}),
                                     (VanDerPolCPGParams, {"alpha": 0.0})])
def test_nonpositive_gains_raise(cls, kw):
    with pytest.raises(ValueError, match=list(kw)[0]):
        cls(**kw)


@pytest.mark.parametrize("field, value", [("frequency", math.nan), ("phase_lag", math.inf),
                                          ("amplitude", (0.1, math.nan, 0.1)), ("bias", -math.inf),
                                          ("amplitude", -0.1), ("frequency", -1.0)])
def test_bad_commands_raise(field, value):
    with pytest.raises(ValueError, match=field):
        CPGCommand(**{field: value})


def test_wrong_lengths_raise_clear_errors():
    with pytest.raises(ValueError, match=r"phase_lag must be a number or have length 3"):
        GradientCPG(4, CPGCommand(phase_lag=(0.1, 0.2)))
    with pytest.raises(ValueError, match=r"frequency .* length 4"):
        GradientCPG(4, CPGCommand(frequency=(1.0, 2.0, 3.0)))
    with pytest.raises(ValueError, match=r"mu must be a number, have length 3 .* or 4"):
        GradientCPG(4, params=GradientCPGParams(mu=(1.0, 2.0)))
    cpg = GradientCPG(4)
    with pytest.raises(ValueError, match="profile"):
        cpg.set_command(profile=(1.0, 1.0))
    with pytest.raises(ValueError, match="phases"):
        cpg.reset(phases=[0.0, 1.0])
    with pytest.raises(TypeError, match="command must be a CPGCommand"):
        cpg.command = {"frequency": 1.0}
    with pytest.raises(ValueError, match="method"):
        cpg.step(0.005, method="rk45")
    with pytest.raises(ValueError, match="t must not lie before"):
        cpg.advance(-1.0)


# -- the landscape of a 3-oscillator chain (snakelab.cpg.landscape) ---------------------------
def test_potential_is_zero_at_the_target_and_quadratic_around_it():
    t1, t2, v = potential_grid(3.0, [0.4, -0.2], span=1.0, points=21)
    k = np.unravel_index(np.argmin(v), v.shape)
    assert v[k] == pytest.approx(0.0) and t1[k] == pytest.approx(0.4) and t2[k] == pytest.approx(-0.2)
    assert v[0, 0] == pytest.approx(0.5 * 3.0 * 2.0)          # corner: (±1, ±1) away
    with pytest.raises(ValueError, match="mu"):
        potential_grid(0.0, [0.0, 0.0])


def test_paths_follow_the_linear_error_dynamics_and_reach_the_target():
    mu, tgt = 2.0, np.array([0.5, -0.3])
    starts = np.array([[2.0, 1.0], [-1.0, 0.5]])
    t, paths = phase_difference_paths(mu, tgt, starts, 1.0)
    # exact solution E(t) = expm(−μ T Tᵀ t) E(0), by eigen-decomposition
    T = incidence_matrix(3)
    w, q = np.linalg.eigh(T @ T.T)
    exact = (q @ np.diag(np.exp(-mu * w * t[-1])) @ q.T @ (starts - tgt).T).T + tgt
    np.testing.assert_allclose(paths[:, -1], exact, atol=1e-8)
    np.testing.assert_allclose(paths[:, 0], starts)
    _, long = phase_difference_paths(mu, tgt, starts, 10.0)
    np.testing.assert_allclose(long[:, -1], np.tile(tgt, (2, 1)), atol=1e-6)
    _, bad = phase_difference_paths(mu, tgt, starts, 10.0, printed=True)
    np.testing.assert_allclose(bad[:, -1], np.tile(tgt / mu, (2, 1)), atol=1e-6)
    with pytest.raises(ValueError, match="starts"):
        phase_difference_paths(mu, tgt, [1.0, 2.0, 3.0], 1.0)


# -- compiled loops --------------------------------------------------------------------------
@pytest.mark.parametrize("n, mu, method", [(2, 5.0, "rk4"), (8, (0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0), "rk4"),
                                           (5, (1.0, 2.0, 3.0, 4.0, 5.0), "euler")])
def test_compiled_integration_is_bit_identical_to_numpy(n, mu, method):
    # the compiled RK4/Euler and read-out do the numpy operations in the same order
    cmd = CPGCommand(frequency=2.5, phase_lag=0.7, amplitude=0.4, bias=-0.1)
    a = GradientCPG(n, cmd, GradientCPGParams(mu=mu, a=7.0), start="rest", method=method)
    b = GradientCPG(n, cmd, GradientCPGParams(mu=mu, a=7.0), start="rest", method=method)
    b._compiled = False
    for k in range(300):
        if k == 100:
            for c in (a, b):
                c.set_command(bias=0.3, amplitude=0.6, frequency=3.0)
        t = 0.0043 * (k + 1)
        a.advance(t, 0.002)
        b.advance(t, 0.002)
        assert np.array_equal(a.y, b.y)
        # the read-out's sin/cos come from libm in the loop and from numpy in the reference:
        # the same bits here, but numpy may use its own routines on other CPUs
        xa, ra = a._output_and_rate()
        np.testing.assert_allclose(xa, b.output(), rtol=0, atol=1e-15)
        np.testing.assert_allclose(ra, b.output_rate(), rtol=0, atol=1e-15)
    a.step(0.005, method="euler")
    b.step(0.005, method="euler")
    assert np.array_equal(a.y, b.y)


@pytest.mark.parametrize("method", ["rk4", "euler"])
def test_fused_advance_and_read_is_bit_identical_to_advance_then_read(method):
    # _advance_and_read (one compiled call) = advance, then _output_and_rate, then the largest
    # |x_i| beyond the first; the numpy fallback gives the same
    cmd = CPGCommand(frequency=2.5, phase_lag=0.7, amplitude=0.4, bias=-0.1)
    a, b, c = (GradientCPG(6, cmd, start="rest", method=method) for _ in range(3))
    c._compiled = False
    for k in range(200):
        if k == 80:
            for cpg in (a, b, c):
                cpg.set_command(bias=0.3, amplitude=1.2)
        t = 0.005 * (k + 1) + (0.0 if k % 7 else 0.0)
        x, rate, worst = a._advance_and_read(t, 0.005)
        b.advance(t, 0.005)
        xb, rb = b._output_and_rate()
        xc, rc, wc = c._advance_and_read(t, 0.005)
        assert a.t == b.t == c.t and np.array_equal(a.y, b.y) and np.array_equal(a.y, c.y)
        assert np.array_equal(x, xb) and np.array_equal(rate, rb)
        np.testing.assert_allclose(xc, xb, rtol=0, atol=1e-15)
        assert worst == np.abs(xb[1:]).max()
        np.testing.assert_allclose(wc, worst, rtol=0, atol=1e-15)
    x, _, _ = a._advance_and_read(a.t, 0.005)            # no time to go: read out only
    assert np.array_equal(x, b._output_and_rate()[0])
    with pytest.raises(ValueError, match="before"):
        a._advance_and_read(a.t - 1.0, 0.005)


@pytest.mark.parametrize("method", ["rk4", "euler"])
def test_compiled_run_records_what_the_python_loop_records(method, monkeypatch):
    # run() without a schedule: one compiled loop over the sample times; the Python loop of
    # ChainCPG.run (with the same compiled steps) gives the same trace and the same end state,
    # sample spacings below max_step, of several steps, and below 1e-12 s (no step) included
    cmd = CPGCommand(frequency=2.5, phase_lag=0.7, amplitude=0.4, bias=-0.1)
    t = np.concatenate([[0.3, 0.3 + 1e-13, 0.301], 0.301 + np.cumsum(np.tile([0.004, 0.013, 0.005], 40))])
    a, b, c = (GradientCPG(6, cmd, GradientCPGParams(mu=(1, 2, 3, 4, 5)), start="rest",
                           phases=np.linspace(0, 2, 6), method=method) for _ in range(3))
    monkeypatch.setattr(b, "_run_compiled", lambda *args: False)
    c._compiled = False                                   # numpy throughout
    ta, tb, tc = (cpg.run(t, max_step=0.005) for cpg in (a, b, c))
    assert a.t == b.t == c.t == t[-1] and np.array_equal(a.y, b.y) and np.array_equal(a.y, c.y)
    for name in ("t", "phase", "amplitude", "bias"):
        assert np.array_equal(getattr(ta, name), getattr(tb, name)), name
        assert np.array_equal(getattr(ta, name), getattr(tc, name)), name
    assert np.array_equal(ta.output, tb.output) and np.array_equal(ta.rate, tb.rate)
    # the read-out's sin/cos: libm in the loop, numpy in the reference (see above)
    np.testing.assert_allclose(ta.output, tc.output, rtol=0, atol=1e-15)
    np.testing.assert_allclose(ta.rate, tc.rate, rtol=0, atol=1e-14)
    with pytest.raises(ValueError, match="max_step"):
        a.run(t[-1] + np.array([0.0, 1.0]), max_step=-1.0)
    with pytest.raises(ValueError, match="strictly increasing"):
        a.run(np.array([t[-1], t[-1]]))


def test_subclass_with_its_own_rhs_keeps_numpy_integration():
    class Slower(GradientCPG):
        def rhs(self, y):
            return 0.5 * super().rhs(y)

    cpg = Slower(3, CPGCommand(frequency=2.0))
    assert not cpg._compiled
    ref = GradientCPG(3, CPGCommand(frequency=2.0))
    cpg.advance(1.0)
    ref.advance(0.5)
    np.testing.assert_allclose(cpg.y[0], ref.y[0], atol=1e-9)     # half speed: half the phase


def test_step_returns_a_new_state_array():
    cpg = GradientCPG(3, CPGCommand())
    y0 = cpg.y
    cpg.step(0.005)
    cpg.advance(0.1)
    assert cpg.y is not y0 and not np.array_equal(cpg.y, y0)
    with pytest.raises(ValueError, match="method"):
        cpg.step(0.005, method="midpoint")
    with pytest.raises(ValueError, match="max_step"):
        cpg.advance(0.2, max_step=float("nan"))


# -- found by trying unseen cases (issue probe11) -------------------------------------------
@pytest.mark.parametrize("make, max_step, match", [
    # Hopf and Van der Pol know their stiffest rates too (19.75/s and 21.2/s here): refused
    # before any step (they diverged after some steps, and gave finite garbage before that)
    (lambda: HopfCPG(8), 0.2, r"max_step = 0.2 s is too long for the hopf CPG's gains"),
    (lambda: VanDerPolCPG(8), 0.1, r"max_step = 0.1 s is too long for the vanderpol CPG's gains"),
    # the gradient CPG knows its stiffest rate (4·μ = 2,000/s here): refused before any step
    (lambda: GradientCPG(8, params=GradientCPGParams(mu=500.0)), 0.005,
     r"max_step = 0.005 s is too long for the gradient CPG's gains")])
def test_run_that_diverges_is_an_error_not_nan(make, max_step, match):
    """Hopf at max_step 0.2 s, Van der Pol at 0.1 s (1 s between samples) and the gradient CPG
    with mu = 500 at the default 0.005 s returned NaN/inf outputs silently."""
    with np.errstate(all="ignore"), pytest.raises(ValueError, match=match):
        make().run(np.linspace(0.0, 20.0, 11), max_step=max_step)
    with np.errstate(all="ignore"), pytest.raises(ValueError, match=match):
        make().run(np.linspace(0.0, 20.0, 11), max_step=max_step, schedule=lambda t, c: None)


@pytest.mark.parametrize("a", [800.0, 1100.0])
def test_gradient_gains_too_stiff_for_the_step_are_refused_not_integrated(a):
    # a = 800/s overshot the 0.698 rad command to 0.923, 1,100/s to 20.4 (finite, no error);
    # mu = 500 made advance() leave NaN in the state
    from snakelab.control import CPGController

    with pytest.raises(ValueError, match="too long for the gradient CPG's gains"):
        GradientCPG(8, params=GradientCPGParams(a=a), start="rest").run(np.linspace(0, 3, 601))
    with pytest.raises(ValueError, match="max_step = 0.005 s is too long"):
        CPGController(cpg_params=GradientCPGParams(a=a))
    c = GradientCPG(8, params=GradientCPGParams(mu=500.0), start="rest")
    with pytest.raises(ValueError, match="too long"):
        c.advance(1.0)
    assert c.t == 0.0 and np.all(np.isfinite(c.y))
    tr = GradientCPG(8, params=GradientCPGParams(a=a), start="rest").run(
        np.linspace(0, 3, 601), max_step=0.5 / a)               # a step the gains allow
    assert np.abs(tr.output).max() < 0.7


class _HopfOfUnknownRate(HopfCPG):
    """A model of one's own that does not say its stiffest rate (``rate_max = None``): only
    the state's divergence can tell that a step was too long."""

    def _prepare(self) -> None:
        super()._prepare()
        self.rate_max = None


@pytest.mark.parametrize("make, h, rate", [
    (lambda: HopfCPG(8), 0.2, "19.75"), (lambda: VanDerPolCPG(8), 0.1, "21.22"),
    (lambda: KuramotoCPG(8, params=KuramotoCPGParams(a=100.0), start="rest"), 0.1, "50")])
def test_a_single_long_step_is_refused_not_integrated_to_garbage(make, h, rate):
    """Found by a probe: one step of 1 s gave a finite 7.7e60 (Van der Pol), a Kuramoto filter
    of a = 100/s from rest with a 0.1 s step a finite 2·10⁷; the models now know their
    fastest linear rates, and the state is left as it was."""
    cpg = make()
    y, t = cpg.y.copy(), cpg.t
    with pytest.raises(ValueError, match=rf"dt = {h} s is too long .* its fastest rate is "
                                         rf"{rate} 1/s and an integration step must keep"):
        cpg.step(h)
    assert cpg.t == t and np.array_equal(cpg.y, y)
    cpg.step(0.5 / float(rate))                                     # within the limit: a finite step
    assert np.isfinite(cpg.y).all()


def test_a_step_that_diverges_is_an_error_and_keeps_the_state():
    cpg = _HopfOfUnknownRate(4)
    with np.errstate(all="ignore"):
        cpg.step(0.5)
        cpg.step(0.5)
        y, t = cpg.y.copy(), cpg.t
        with pytest.raises(ValueError, match=r"diverged.*dt = 0.5"):
            cpg.step(0.5)
    assert cpg.t == t and np.array_equal(cpg.y, y)


def test_convergence_run_takes_a_scalar_theta():
    """A number for theta (one phase lag for every edge, as CPGCommand takes) was
    "TypeError: 'float' object is not iterable"; NaN is refused by name."""
    from snakelab.cpg import convergence_run

    one = convergence_run(1.0, [0.0, 1.0], 0.7, 1.0)
    assert one[2] == convergence_run(1.0, [0.0, 1.0], (0.7,), 1.0)[2]
    with pytest.raises(ValueError, match="theta"):
        convergence_run(1.0, [0.0, 1.0], math.nan, 1.0)
