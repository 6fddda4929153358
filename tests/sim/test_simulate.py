"""simulate(): exact solutions, python-control agreement, error paths."""

from math import factorial

import numpy as np
import pytest
import control as ct
from scipy.integrate import solve_ivp
from scipy.optimize import brentq
from scipy.special import lambertw

import wavecontrol as wc
from models import scalar_dde, two_mass_pd


def exact_minus_delayed(t):
    """x' = -x(t - 1), x = 1 for t <= 0: method of steps, on [n-1, n]
    x(t) = sum_{k=0}^{n} (-1)^k (t - k + 1)^k / k!."""
    out = np.empty_like(t)
    for i, tt in enumerate(t):
        n = int(np.floor(tt)) + 1
        out[i] = sum((-1) ** k * (tt - k + 1) ** k / factorial(k)
                     for k in range(n + 1))
    return out


T10 = np.linspace(0, 10, 201)


def test_minus_delayed_exact_tight():
    r = wc.simulate(scalar_dde(0.0, -1.0, 1.0), T10, history=1.0,
                    rtol=1e-10, atol=1e-12)
    assert r.success
    assert np.max(np.abs(r.states[0] - exact_minus_delayed(T10))) < 1e-8


def test_error_falls_with_tolerance():
    errs = []
    for tol in (1e-4, 1e-6, 1e-8, 1e-10):
        r = wc.simulate(scalar_dde(0.0, -1.0, 1.0), T10, history=1.0,
                        rtol=tol, atol=tol * 1e-2)
        errs.append(np.max(np.abs(r.states[0] - exact_minus_delayed(T10))))
    assert all(b < a / 10 for a, b in zip(errs, errs[1:])), errs
    # the error is of the size asked for, not orders above it
    assert errs[-1] < 1e-8


def test_fixed_step_order():
    hs = np.array([0.5, 0.25, 0.125, 0.0625])
    errs = np.array([np.max(np.abs(
        wc.simulate(scalar_dde(0.0, -1.0, 1.0), T10, history=1.0,
                    fixed_step=h).states[0] - exact_minus_delayed(T10)))
        for h in hs])
    orders = np.log2(errs[:-1] / errs[1:])
    assert np.all(np.abs(orders - 5) < 0.5), orders


def test_fixed_step_order_with_two_delays_and_nonlinearity():
    # x' = -x(t - 1) + 0.5 sin(x(t - 0.5)): reference = finest fixed step
    core = ct.nlsys(lambda t, x, u, p: -u[0:1] + 0.5 * np.sin(u[1:2]),
                    lambda t, x, u, p: np.r_[x, x], inputs=2, outputs=2,
                    states=1)
    sys = wc.DelaySystem(core, [1.0, 0.5])
    T = np.linspace(0, 6, 61)
    ref = wc.simulate(sys, T, history=0.8, rtol=1e-12, atol=1e-14).states[0]
    hs = [0.25, 0.125, 0.0625]
    errs = [np.max(np.abs(wc.simulate(sys, T, history=0.8, fixed_step=h
                                      ).states[0] - ref)) for h in hs]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(orders - 5) < 0.5), orders


@pytest.mark.parametrize("a,b,tau", [(0.0, -1.0, 1e-3), (-0.5, 0.3, 0.7),
                                     (0.2, -1.0, 0.2)])
def test_exponential_solution_via_lambert_w(a, b, tau):
    # x = exp(s t) with s = a + W0(b tau e^{-a tau}) / tau solves
    # x' = a x + b x(t - tau) exactly when the history is exp(s t).
    s = a + lambertw(b * tau * np.exp(-a * tau), 0).real / tau
    T = np.linspace(0, 3, 31)
    r = wc.simulate(scalar_dde(a, b, tau), T, history=lambda t: [np.exp(s * t)],
                    rtol=1e-10, atol=1e-12)
    assert r.success
    np.testing.assert_allclose(r.states[0], np.exp(s * T), rtol=1e-8,
                               atol=1e-10)


def test_step_response_of_delayed_integrator_loop():
    K = 2.0
    P = ct.tf(K, [1, 0], inputs="ed", outputs="y", name="P")
    D = wc.delay(1.0, inputs="e", outputs="ed", name="D")
    S = ct.summing_junction(inputs=["r", "-y"], output="e", name="S")
    L = wc.interconnect([P, D, S], inputs="r", outputs="y")
    T = np.linspace(0, 3, 301)
    r = wc.simulate(L, T, inputs=1.0, rtol=1e-10, atol=1e-12)
    t = r.time
    exact = np.where(t < 1, 0.0, np.where(
        t < 2, K * (t - 1), K * (t - 1) - K ** 2 * (t - 2) ** 2 / 2))
    assert np.max(np.abs(r.outputs - exact)) < 1e-8


def test_plain_python_control_system_agrees_with_input_output_response():
    sys = ct.nlsys(lambda t, x, u, p: [-x[0] + np.sin(x[1]) + u[0],
                                       -x[1] * x[0]],
                   lambda t, x, u, p: x, inputs=1, outputs=2, states=2,
                   name="nl")
    T = np.linspace(0, 5, 51)
    ref = ct.input_output_response(
        sys, T, 0.7, [1, 0.5], solve_ivp_kwargs=dict(rtol=1e-11, atol=1e-13))
    r = wc.simulate(sys, T, 0.7, [1, 0.5], rtol=1e-11, atol=1e-13)
    np.testing.assert_allclose(r.outputs, ref.outputs, atol=1e-9)
    # array inputs, interpolated linearly like python-control
    U = np.sin(T)
    ref = ct.input_output_response(
        sys, T, U, [1, 0.5], solve_ivp_kwargs=dict(rtol=1e-11, atol=1e-13))
    r = wc.simulate(sys, T, U, [1, 0.5], rtol=1e-11, atol=1e-13)
    np.testing.assert_allclose(r.outputs, ref.outputs, atol=1e-6)
    assert r.output_labels == ref.output_labels


def test_callable_inputs_match_array_inputs_when_linear_in_time():
    sys = ct.ss([[-1.0]], [[1.0]], [[1.0]], 0)
    T = np.linspace(0, 2, 21)
    r1 = wc.simulate(sys, T, inputs=2 * T, rtol=1e-11, atol=1e-13)
    r2 = wc.simulate(sys, T, inputs=lambda t: 2 * t, rtol=1e-11, atol=1e-13)
    # exact: x' = -x + 2t, x0 = 0 -> x = 2(t - 1 + e^{-t})
    exact = 2 * (T - 1 + np.exp(-T))
    np.testing.assert_allclose(r1.outputs, exact, atol=1e-9)
    np.testing.assert_allclose(r2.outputs, exact, atol=1e-9)


def _pd_reference(kp, T_end, x0, kd=1.0, b=0.5, w2=5.0, T12=2.0, T21=4.0):
    """Method of steps with scipy's DOP853: on [2k, 2k + 2] the delayed
    states (delays >= 2) come from the dense output of earlier intervals."""
    pieces = []

    def state_at(t):
        if t <= 0:
            return np.asarray(x0, dtype=float)
        for a, bnd, sol in pieces:
            if a <= t <= bnd:
                return sol(t)
        raise RuntimeError(t)

    def f(t, s):
        x1, v1, x2, v2 = s
        x2d, v2d = state_at(t - T21)[2:]
        x1d, v1d = state_at(t - T12)[:2]
        return [v1, -b * v1 - w2 * x1 + kd * (v2d - v1) + kp * (x2d - x1),
                v2, -b * v2 - w2 * x2 + kd * (v1d - v2) + kp * (x1d - x2)]

    s = np.asarray(x0, dtype=float)
    t = 0.0
    while t < T_end - 1e-12:
        t1 = min(t + 2.0, T_end)
        sol = solve_ivp(f, (t, t1), s, method="DOP853", rtol=1e-12,
                        atol=1e-13, dense_output=True).sol
        pieces.append((t, t1, sol))
        s, t = sol(t1), t1
    return state_at


@pytest.mark.slow
@pytest.mark.parametrize("kp", [5.0, 0.0])
def test_two_mass_pd_against_method_of_steps(kp):
    x0 = [1.0, 0.0, -0.5, 0.3]
    T = np.linspace(0, 30, 301)
    r = wc.simulate(two_mass_pd(kp), T, initial_state=x0, rtol=1e-10,
                    atol=1e-12)
    ref = _pd_reference(kp, 30.0, x0)
    X = np.array([ref(t) for t in T]).T
    assert np.max(np.abs(r.states - X)) < 1e-5


def test_two_mass_pd_grows_with_pd_and_decays_with_d_only():
    x0 = [1.0, 0.0, -0.5, 0.3]
    T = np.linspace(0, 80, 801)
    env = {}
    for kp in (5.0, 0.0):
        y = wc.simulate(two_mass_pd(kp), T, initial_state=x0).outputs
        env[kp] = [np.max(np.abs(y[:, (T >= a) & (T < a + 20)]))
                   for a in (20, 40, 60)]
    assert env[5.0][0] < env[5.0][1] < env[5.0][2]        # growing
    assert env[0.0][0] > env[0.0][1] > env[0.0][2]        # decaying
    assert env[0.0][2] < 1e-2


def test_vanishing_delays_approach_delay_free_simulation():
    T = np.linspace(0, 10, 101)
    x0 = [1.0, 0.0, -0.5, 0.3]
    # the same two masses coupled without delay (kp = 5)
    b, w2, kd, kp = 0.5, 5.0, 1.0, 5.0
    free = ct.nlsys(
        lambda t, s, u, p: [s[1], -b * s[1] - w2 * s[0] + kd * (s[3] - s[1])
                            + kp * (s[2] - s[0]),
                            s[3], -b * s[3] - w2 * s[2] + kd * (s[1] - s[3])
                            + kp * (s[0] - s[2])],
        lambda t, s, u, p: s[[0, 2]], states=4, inputs=0, outputs=2)
    ref = ct.input_output_response(free, T, 0, x0, solve_ivp_kwargs=dict(
        rtol=1e-10, atol=1e-12)).outputs
    errs = []
    for eps in (1e-1, 1e-2, 1e-3):
        sys = two_mass_pd(kp, T12=2 * eps, T21=4 * eps)
        y = wc.simulate(sys, T, initial_state=x0, rtol=1e-9).outputs
        errs.append(np.max(np.abs(y - ref)))
    assert errs[0] > 5 * errs[1] > 25 * errs[2]
    assert errs[2] < 1e-2


def test_neutral_channel_with_jumps_is_exact():
    # x' = w, z = 1 - w, w(t) = z(t - 1), empty line before t = 0:
    # w alternates 0, 1, 0, 1 on unit intervals, x is piecewise linear.
    core = ct.ss([[0.0]], [[1.0]], [[1.0]], [[0.0]])
    core = ct.nlsys(lambda t, x, u, p: u[0:1],
                    lambda t, x, u, p: np.r_[x, 1 - u[0]], inputs=["w"],
                    outputs=["x", "z"], states=1)
    sys = wc.DelaySystem(core, [1.0])
    T = np.linspace(0, 7, 71)
    r = wc.simulate(sys, T, channel_history=0.0, rtol=1e-8)
    w = np.floor(T) % 2            # value of w on [k, k + 1)
    exact = np.floor(np.floor(T) / 2) + np.where(w == 1, T - np.floor(T), 0)
    assert np.max(np.abs(r.outputs - exact)) < 1e-10


@pytest.mark.parametrize("bp", ["auto", "none"])
def test_neutral_exponential_solution(bp):
    # x' = -x + w, z = x - 0.5 w: x = e^{st}, z = c e^{st} with
    # c = 1 / (1 + 0.5 e^{-s}) and s = -1 + c e^{-s}.
    core = ct.nlsys(lambda t, x, u, p: -x + u[0:1],
                    lambda t, x, u, p: np.r_[x, x - 0.5 * u[0]],
                    inputs=["w"], outputs=["x", "z"], states=1)
    sys = wc.DelaySystem(core, [1.0])
    g = lambda s: s + 1 - np.exp(-s) / (1 + 0.5 * np.exp(-s))
    s = brentq(g, -5, 5)
    c = 1 / (1 + 0.5 * np.exp(-s))
    T = np.linspace(0, 5, 51)
    r = wc.simulate(sys, T, history=lambda t: [np.exp(s * t)],
                    channel_history=lambda t: [c * np.exp(s * t)],
                    rtol=1e-10, atol=1e-12, breakpoints=bp)
    np.testing.assert_allclose(r.outputs[0], np.exp(s * T), rtol=1e-8)


def test_blow_up_stops_with_message():
    # x' = x(t - 0.5)^2 with x = 1 before 0 blows up in finite time
    core = ct.nlsys(lambda t, x, u, p: u[0:1] ** 2, lambda t, x, u, p: x,
                    inputs=1, outputs=1, states=1)
    r = wc.simulate(wc.DelaySystem(core, [0.5]), np.linspace(0, 10, 101),
                    history=1.0)
    assert not r.success
    assert "blew up" in r.message
    assert r.time[-1] < 10


def test_max_steps_stops():
    r = wc.simulate(scalar_dde(0.0, -1.0, 1.0), T10, history=1.0,
                    rtol=1e-10, max_steps=5)
    assert not r.success and "max_steps" in r.message


def test_result_is_python_control_response():
    r = wc.simulate(two_mass_pd(5.0), np.linspace(0, 5, 11),
                    initial_state=[1, 0, 0, 0])
    t, y = r
    assert y.shape == (2, 11)
    df = r.to_pandas()
    assert list(df.columns[:3]) == ["time", "x1", "x2"]
    assert r.state_labels[0].startswith("m1")
    r.plot()


def test_discrete_time_delay_is_exact():
    # x[n+1] = 0.5 x[n] + w[n], w[n] = x[n - 3]
    core = ct.nlsys(lambda t, x, u, p: 0.5 * x + u[0:1],
                    lambda t, x, u, p: x, inputs=1, outputs=1, states=1,
                    dt=1)
    sys = wc.DelaySystem(core, [3])
    T = np.arange(0, 20.0)
    r = wc.simulate(sys, T, history=1.0)
    x = [1.0]
    hist = {-3: 1.0, -2: 1.0, -1: 1.0}
    for n in range(19):
        past = x[n - 3] if n - 3 >= 0 else hist[n - 3]
        x.append(0.5 * x[n] + past)
    np.testing.assert_allclose(r.states[0], x, rtol=0, atol=0)


def test_user_system_is_not_mutated():
    sys = two_mass_pd(5.0)
    params_before = dict(sys.core.params)
    wc.simulate(sys, np.linspace(0, 1, 5), initial_state=1.0,
                params={"unused": 1.0})
    assert sys.core.params == params_before


# -- error paths -------------------------------------------------------------
@pytest.mark.parametrize("kw,match", [
    (dict(history=[1.0, 2.0]), "history has 2 values"),
    (dict(initial_state=[1.0, 2.0, 3.0]), "initial_state has 3 values"),
    (dict(history=lambda t: [1.0, 2.0]), "returned 2 values"),
    (dict(channel_history=[1.0, 2.0]), "1 channels"),
    (dict(rtol=-1.0), "rtol"),
    (dict(breakpoints="some"), "breakpoints"),
    (dict(error_norm="l1"), "error_norm"),
    (dict(initial_state=np.nan), "finite"),
])
def test_simulate_rejects_bad_arguments(kw, match):
    with pytest.raises(ValueError, match=match):
        wc.simulate(scalar_dde(0.0, -1.0, 1.0), T10, **kw)


def test_fixed_steps_longer_than_a_delay_need_a_retarded_system():
    # a neutral channel (z depends on w) keeps steps within the delay
    core = ct.ss([[-1.0]], [[1.0, 0.0]], [[1.0], [1.0]], [[0, 0], [0, 0.5]])
    with pytest.raises(ValueError, match="exceeds the smallest delay 1: a "
                       "neutral system"):
        wc.simulate(wc.DelaySystem(core, [1.0]), T10, fixed_step=2.0)
    # a retarded one takes them (the reads inside a step are iterated)
    r = wc.simulate(scalar_dde(0.0, -1.0, 1.0), T10, fixed_step=2.0,
                    rtol=1e-10)
    assert r.success


def test_simulate_rejects_bad_timepts_and_inputs():
    sys = ct.ss([[-1.0]], [[1.0]], [[1.0]], 0)
    with pytest.raises(ValueError, match="increasing"):
        wc.simulate(sys, [0.0, 1.0, 0.5])
    with pytest.raises(ValueError, match="1-D"):
        wc.simulate(sys, 5.0)
    with pytest.raises(ValueError, match="do not fit"):
        wc.simulate(sys, np.linspace(0, 1, 5), inputs=np.ones(3))
    with pytest.raises(ValueError, match="returned 2 values"):
        wc.simulate(sys, np.linspace(0, 1, 5), inputs=lambda t: [1, 2])
    with pytest.raises(TypeError, match="unexpected keyword"):
        wc.simulate(sys, np.linspace(0, 1, 5), foo=1)
    with pytest.raises(TypeError, match="params"):
        wc.simulate(sys, np.linspace(0, 1, 5), params=[1])
    with pytest.raises(TypeError, match="expected a python-control"):
        wc.simulate("not a system", np.linspace(0, 1, 5))
    with pytest.raises(TypeError, match="initial_state must be real numbers"):
        wc.simulate(sys, np.linspace(0, 1, 5), initial_state="one")


def test_neutral_jumps_are_found_on_the_way():
    # two independent neutral channels with incommensurate delays, no static
    # breakpoints: z1 = 1 - w1 (tau 1), z2 = 0.5 - w2 (tau sqrt 2), x' = w1 + w2
    core = ct.nlsys(lambda t, x, u, p: u[0:1] + u[1:2],
                    lambda t, x, u, p: np.r_[x, 1 - u[0], 0.5 - u[1]],
                    inputs=2, outputs=3, states=1)
    r2 = np.sqrt(2.0)
    sys = wc.DelaySystem(core, [1.0, r2])
    T = np.linspace(0, 9, 91)
    r = wc.simulate(sys, T, channel_history=0.0, max_breakpoints=0,
                    rtol=1e-9)
    assert r.success, r.message

    def integral_of_square_wave(t, period, amp):
        k = np.floor(t / period)       # w = amp on odd intervals
        return amp * (np.floor(k / 2) * period
                      + np.where(k % 2 == 1, t - k * period, 0.0))
    exact = integral_of_square_wave(T, 1.0, 1.0) + \
        integral_of_square_wave(T, r2, 0.5)
    assert np.max(np.abs(r.outputs - exact)) < 1e-9


def test_params_reach_blocks_without_touching_them():
    # x' = -a x, a from params; inside an interconnection and alone
    blk = ct.nlsys(lambda t, x, u, p: -p["a"] * x + u[0:1],
                   lambda t, x, u, p: x, inputs=["u"], outputs=["y"],
                   states=1, params={"a": 1.0}, name="blk")
    D = wc.delay(0.5, inputs="y", outputs="yd", name="D")
    loop = wc.interconnect([blk, D], inplist=["blk.u"],
                           outlist=["D.yd"], inputs="u", outputs="yd")
    T = np.linspace(0, 2, 21)
    for sys in (blk, loop):
        before = dict(blk.params)
        r = wc.simulate(sys, T, initial_state=1.0, params={"a": 3.0},
                        rtol=1e-10, atol=1e-12)
        assert blk.params == before
        np.testing.assert_allclose(r.states[0], np.exp(-3.0 * T), rtol=1e-8)


def test_rms_error_norm_is_accurate_on_a_smooth_problem():
    T = np.linspace(0, 10, 201)
    r = wc.simulate(scalar_dde(0.0, -1.0, 1.0), T, history=1.0, rtol=1e-10,
                    atol=1e-12, error_norm="rms")
    assert np.max(np.abs(r.states[0] - exact_minus_delayed(T))) < 1e-8


def test_breakpoint_within_rounding_of_the_end_time():
    # sums of these delays reach 3 - 4e-16: a landing there used to leave a
    # step of a few ulps to t_end and stop with a step-size underflow
    net = wc.consensus_network(
        [(0, 1), (1, 2), (2, 0)],
        delays={(0, 1): 0.4, (1, 0): 0.6, (1, 2): 0.45, (2, 1): 0.55,
                (2, 0): 0.5, (0, 2): 0.65})
    T = np.linspace(0, 3, 31)
    runs = [net.simulate(T, [1.0, -0.5, 0.2], path="vectorised", rtol=1e-10,
                         atol=1e-12, breakpoints=bp)
            for bp in ("auto", "none")]
    for r in runs:
        assert r.success, r.message
        assert r.time.size == T.size
    # landing on the breakpoints or not: the same solution (the run that
    # steps over the derivative jumps is the less accurate one)
    assert np.max(np.abs(runs[0].outputs - runs[1].outputs)) < 1e-7


def test_a_discrete_delay_longer_than_the_run_reads_only_its_history():
    """y[n] = u[n - d]: with d = 1e8 samples and 10 samples run, the
    outputs are the channel history at t = (n - d) dt (closed form); the
    history was evaluated at all d samples before (minutes), now at the
    samples read.  d = 3 checks the switch from history to inputs."""
    dt = 0.5
    T = np.arange(0, 5.0, dt)
    for d in (3, 10 ** 8):
        S = wc.c2d(wc.delay(d * dt), dt)
        calls = []

        def hist(t):
            calls.append(t)
            return np.array([t])
        r = wc.simulate(S, T, np.sin(T), channel_history=hist)
        assert len(calls) <= T.size          # the samples read, no more
        n = np.arange(T.size)
        ref = np.where(n >= d, np.sin(T[np.maximum(n - d, 0)]),
                       (n - d) * dt)
        np.testing.assert_allclose(np.asarray(r.y).ravel(), ref, rtol=0,
                                   atol=1e-9)
