"""step_response, impulse_response, initial_response, forced_response and
step_info of delayed systems, each against an independent reference."""

import numpy as np
import pytest
import control as ct
from scipy.integrate import solve_ivp

import wavecontrol as wc

import models

TIGHT = dict(rtol=1e-10, atol=1e-12)
s = wc.tf("s")


def fopdt():
    return 2 * np.exp(-3 * s) / (5 * s + 1)


def lti_step(sys, t):
    """Exact step response of a delay-free state-space system at times t
    (0 before 0): y = C int_0^t e^{A s} B ds + D, by one matrix
    exponential of [[A, B], [0, 0]] per time."""
    from scipy.linalg import expm
    ss = ct.ss(sys)
    A, B, C, D = (np.asarray(m, float) for m in (ss.A, ss.B, ss.C, ss.D))
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A, B
    out = np.zeros((C.shape[0], m, np.size(t)))
    for k, tk in enumerate(np.atleast_1d(t)):
        if tk >= 0:
            out[:, :, k] = C @ expm(M * tk)[:n, n:] + D
    return out


def integrator_loop(K):
    return (K * np.exp(-s) / s).feedback(1)


def mimo_ss(D=True):
    A = [[-1.0, 0.5, 0.0], [-0.3, -2.0, 1.0], [0.0, -1.0, -0.5]]
    B = [[1.0, 0.0], [0.0, 2.0], [0.5, -1.0]]
    C = [[1.0, 0.0, 1.0], [0.0, 1.0, -1.0]]
    Dm = [[0.1, 0.0], [0.0, -0.2]] if D else np.zeros((2, 2))
    return ct.ss(A, B, C, Dm, name="plant", inputs=["u1", "u2"],
                 outputs=["y1", "y2"])


# --------------------------------------------------------------------------
# closed forms and method-of-steps references
# --------------------------------------------------------------------------
def test_fopdt_step_closed_form():
    T = np.linspace(0, 30, 601)
    r = wc.step_response(fopdt(), T, **TIGHT)
    exact = np.where(T >= 3, 2 * (1 - np.exp(-(T - 3) / 5)), 0.0)
    assert r.outputs.shape == (T.size,)
    assert np.max(np.abs(r.outputs - exact)) < 1e-8
    assert r.trace_types == ["step"]
    assert r.trace_labels == ["From u[0]"]
    assert r.title.startswith("Step response for")


def test_fopdt_impulse_closed_form():
    # the impulse enters the delay line (an input delay): a state jump
    # B2 at t = 3, so h = 2/5 e^{-(t-3)/5} for t >= 3
    T = np.linspace(0, 30, 601)
    r = wc.impulse_response(fopdt(), T, **TIGHT)
    exact = np.where(T >= 3, 0.4 * np.exp(-(T - 3) / 5), 0.0)
    assert np.max(np.abs(r.outputs - exact)) < 1e-8
    assert r.trace_types == ["impulse"]


def test_impulse_and_step_from_a_later_start():
    # the step and the impulse act at timepts[0]
    T = np.linspace(1, 31, 301)
    h = wc.impulse_response(fopdt(), T, **TIGHT)
    r = wc.step_response(fopdt(), T, **TIGHT)
    assert np.max(np.abs(h.outputs - np.where(
        T >= 4, 0.4 * np.exp(-(T - 4) / 5), 0.0))) < 1e-8
    assert np.max(np.abs(r.outputs - np.where(
        T >= 4, 2 * (1 - np.exp(-(T - 4) / 5)), 0.0))) < 1e-8


def test_discrete_time_matches_python_control():
    G = ct.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], dt=0.1)
    sys = G * wc.delay(3, dt=0.1)
    ref_sys = G * ct.tf([1], [1, 0, 0, 0], dt=0.1)       # z^-3
    r = wc.step_response(sys)                           # automatic horizon
    assert np.allclose(np.diff(r.t), 0.1)
    assert abs(r.outputs[-1] - 2.0) < 0.02 * 2.0
    assert np.max(np.abs(r.outputs - ct.step_response(
        ref_sys, r.t).outputs)) < 1e-12
    h = wc.impulse_response(sys, r.t)
    assert np.max(np.abs(h.outputs - ct.impulse_response(
        ref_sys, r.t).outputs)) < 1e-12
    # a given count is that many samples; a final time, the samples to it
    assert wc.step_response(sys, timepts_num=7).t.size == 7
    np.testing.assert_allclose(wc.step_response(sys, 1.0).t,
                               0.1 * np.arange(11))
    with pytest.raises(ValueError, match="not both"):
        wc.step_response(sys, 1.0, timepts_num=7)


@pytest.mark.parametrize("K", [0.5, 1.3])
def test_delayed_integrator_feedback_method_of_steps(K):
    T = np.linspace(0, 3, 301)
    r = wc.step_response(integrator_loop(K), T, **TIGHT)
    exact = np.select([T <= 1, T <= 2],
                      [0.0 * T, K * (T - 1)],
                      K * (T - 1) - K ** 2 * (T - 2) ** 2 / 2)
    assert np.max(np.abs(r.outputs - exact)) < 1e-8
    # the impulse response is the derivative: 0, K, K - K^2 (t - 2)
    h = wc.impulse_response(integrator_loop(K), T, **TIGHT)
    dexact = np.select([T < 1, T < 2], [0.0 * T, K + 0.0 * T],
                       K - K ** 2 * (T - 2))
    assert np.max(np.abs(h.outputs - dexact)) < 1e-8


def _delayed_integrator_step(K, t):
    """The step response of `integrator_loop(K)` (method of steps, three
    delay intervals): 0, K (t - 1), K (t - 1) - K^2 (t - 2)^2 / 2."""
    return np.select([t <= 1, t <= 2], [0.0 * t, K * (t - 1)],
                     K * (t - 1) - K ** 2 * (t - 2) ** 2 / 2)


def test_forced_response_lands_on_the_given_input_jumps():
    # a callable step at t = 0.35 (between any steps' ends): the response
    # is the step response shifted by 0.35, with the jump given and found
    K, ts = 1.3, 0.35
    T = np.linspace(0, 3.35, 336)
    exact = _delayed_integrator_step(K, T - ts)
    step = lambda t: float(t >= ts)        # noqa: E731
    given = wc.forced_response(integrator_loop(K), T, step,
                               input_breakpoints=[ts], **TIGHT)
    found = wc.forced_response(integrator_loop(K), T, step, **TIGHT)
    assert given.success and found.success
    assert np.max(np.abs(given.outputs - exact)) < 1e-8
    assert np.max(np.abs(found.outputs - given.outputs)) < 1e-8
    # a pulse of 0.01 at 1.3: the difference of two shifted steps, for a
    # list of systems too (each gets the breakpoints)
    pulse = lambda t: float(1.3 <= t < 1.31)   # noqa: E731
    rs = wc.forced_response([integrator_loop(K), integrator_loop(0.5)], T,
                            pulse, input_breakpoints=[1.31, 1.3], **TIGHT)
    for r, k in zip(rs, (K, 0.5)):
        exact = _delayed_integrator_step(k, T - 1.3) - \
            _delayed_integrator_step(k, T - 1.31)
        assert np.max(np.abs(r.outputs - exact)) < 1e-8


@pytest.mark.parametrize("bad,match", [
    ([0.5, np.nan], "input_breakpoints must be finite; got nan"),
    ([[0.5, 1.0]], "must be a 1-D list of times; got shape"),
    ([4.0], "a time outside the simulated interval"),
    (["a"], "input_breakpoints"),
])
def test_forced_response_refuses_bad_input_breakpoints(bad, match):
    T = np.linspace(0, 3, 31)
    step = lambda t: float(t >= 0.5)       # noqa: E731
    # the same messages as simulate's
    with pytest.raises((ValueError, TypeError), match=match) as e:
        wc.simulate(integrator_loop(1.0), T, step, input_breakpoints=bad)
    with pytest.raises(type(e.value), match=match) as e2:
        wc.forced_response(integrator_loop(1.0), T, step,
                           input_breakpoints=bad)
    assert str(e2.value) == str(e.value)


def test_forced_response_refuses_input_breakpoints_in_discrete_time():
    P = wc.DelaySystem(ct.ss(0.5, 1, 1, 0, dt=0.1), [])
    with pytest.raises(ValueError, match="continuous-time systems only"):
        wc.forced_response(P, np.arange(10) * 0.1, 1.0,
                           input_breakpoints=[0.3])


def _fopdt_p_reference(Kp, tend, L=3.0, tc=5.0, k=2.0):
    """5 y' + y = 2 Kp (1 - y(t - 3)), y = 0 for t <= 3: solve_ivp on
    each delay interval with the previous interval's dense solution."""
    pieces = []                   # (a, b, dense) with y on [a, b]

    def y_of(t):
        if t <= L:
            return 0.0
        for a, b, sol in pieces:
            if a <= t <= b:
                return float(sol(t)[0])
        raise AssertionError(t)

    a, y0 = L, 0.0
    while a < tend:
        b = a + L

        def rhs(t, y):
            yd = y_of(t - L)
            return [(k * Kp * (1 - yd) - y[0]) / tc]
        sol = solve_ivp(rhs, (a, b), [y0], rtol=1e-12, atol=1e-14,
                        dense_output=True, method="DOP853")
        pieces.append((a, b, sol.sol))
        a, y0 = b, float(sol.y[0, -1])
    return np.vectorize(y_of)


def test_fopdt_p_control_feedback_method_of_steps():
    Kp = 0.8
    T = np.linspace(0, 24, 481)
    r = wc.step_response((Kp * fopdt()).feedback(1), T, **TIGHT)
    ref = _fopdt_p_reference(Kp, T[-1])(T)
    assert np.max(np.abs(r.outputs - ref)) < 1e-7
    # settles towards 2 Kp / (1 + 2 Kp)
    info = wc.step_info((Kp * fopdt()).feedback(1))
    assert info["SteadyStateValue"] == pytest.approx(1.6 / 2.6)


# --------------------------------------------------------------------------
# python-control agreement on delay-free systems: shapes, labels, values
# --------------------------------------------------------------------------
def test_mimo_step_matches_python_control():
    sys = mimo_ss()
    T = np.linspace(0, 10, 201)
    ours = wc.step_response(sys, T, **TIGHT)
    ref = ct.step_response(sys, T)
    assert ours.outputs.shape == ref.outputs.shape == (2, 2, T.size)
    assert ours.states.shape == ref.states.shape
    assert ours.inputs.shape == ref.inputs.shape
    assert np.max(np.abs(ours.outputs - ref.outputs)) < 1e-8
    assert np.max(np.abs(ours.inputs - ref.inputs)) == 0
    for attr in ("trace_labels", "trace_types", "output_labels",
                 "input_labels", "state_labels", "plot_inputs", "issiso",
                 "ntraces"):
        assert getattr(ours, attr) == getattr(ref, attr), attr
    assert ours.title == ref.title
    # one input and / or one output, as python-control selects them
    for kw in (dict(input_indices=1), dict(output_indices=0),
               dict(input=1, output=0)):
        o, p = wc.step_response(sys, T, **kw, **TIGHT), \
            ct.step_response(sys, T, **kw)
        assert o.outputs.shape == p.outputs.shape, kw
        assert o.trace_labels == p.trace_labels
        assert np.max(np.abs(o.outputs - p.outputs)) < 1e-8
    # signal names too
    o = wc.step_response(sys, T, input_indices="u2", output_indices="y1")
    assert o.outputs.shape == (T.size,)
    # tuple unpacking, return_x, squeeze=False, transpose
    t, y, x = wc.step_response(sys, T, return_states=True)
    assert x.shape == (3, 2, T.size)
    assert wc.step_response(fopdt(), T, squeeze=False).outputs.shape == \
        (1, 1, T.size)
    assert wc.step_response(sys, T, transpose=True).outputs.shape == \
        ct.step_response(sys, T, transpose=True).outputs.shape


def test_mimo_impulse_initial_forced_match_python_control():
    sys = mimo_ss(D=False)
    T = np.linspace(0, 8, 161)
    o, p = wc.impulse_response(sys, T, **TIGHT), ct.impulse_response(sys, T)
    assert o.outputs.shape == p.outputs.shape
    assert o.trace_labels == p.trace_labels and o.trace_types == \
        p.trace_types
    assert np.max(np.abs(o.outputs - p.outputs)) < 1e-8
    x0 = [1.0, -0.5, 2.0]
    o, p = wc.initial_response(sys, T, x0, **TIGHT), \
        ct.initial_response(sys, T, x0)
    assert o.outputs.shape == p.outputs.shape and o.trace_types == \
        p.trace_types
    assert np.max(np.abs(o.outputs - p.outputs)) < 1e-8
    o = wc.initial_response(sys, T, x0, output_indices=1)
    assert o.outputs.shape == ct.initial_response(
        sys, T, x0, output=1).outputs.shape
    U = np.vstack([np.sin(T), np.cos(2 * T)])
    o, p = wc.forced_response(sys, T, U, x0, **TIGHT), \
        ct.forced_response(sys, T, U, x0)
    assert o.outputs.shape == p.outputs.shape
    assert o.trace_types == p.trace_types and o.plot_inputs
    # python-control interpolates the inputs linearly, as simulate does;
    # the input's kink at every time point costs the step control accuracy
    assert np.max(np.abs(o.outputs - p.outputs)) < 1e-7


def test_impulse_feedthrough_warns_as_python_control():
    sys = mimo_ss(D=True)
    T = np.linspace(0, 5, 51)
    with pytest.warns(UserWarning, match="direct feedthrough"):
        o = wc.impulse_response(sys, T, **TIGHT)
    with pytest.warns(UserWarning, match="direct feedthrough"):
        p = ct.impulse_response(sys, T)
    assert np.max(np.abs(o.outputs - p.outputs)) < 1e-8


def test_impulse_through_delay_to_output_warns():
    # y = u(t - 1): the impulse reaches the output without a state
    with pytest.warns(UserWarning, match="does not appear"):
        wc.impulse_response(wc.delay(1.0), np.linspace(0, 3, 31))


def test_impulse_refused_for_reflecting_channels_and_nonlinear():
    lin = wc.LinearDelaySystem.from_matrices(
        [[-1.0]], B1=[[0.0]], B2=[[1.0, 0.0]], C1=[[1.0]],
        C2=[[0.0], [1.0]], D21=[[1.0], [0.0]],
        D22=[[0.0, 0.0], [0.5, 0.0]], delays=[1.0, 2.0])
    with pytest.raises(ValueError, match="circulate"):
        wc.impulse_response(lin, np.linspace(0, 5, 11))
    nl = _nonlinear_delayed()
    with pytest.raises(ValueError, match="non-linear core"):
        wc.impulse_response(nl, np.linspace(0, 5, 11))


def _nonlinear_delayed():
    core = ct.nlsys(lambda t, x, u, p: -x + np.tanh(u[1]) + u[0],
                    lambda t, x, u, p: np.array([x[0], x[0]]),
                    inputs=2, outputs=2, states=1, name="nl")
    return wc.DelaySystem(core, [0.5])


def test_nonlinear_step_with_timepts():
    nl = _nonlinear_delayed()
    T = np.linspace(0, 6, 61)
    r = wc.step_response(nl, T)
    ref = wc.simulate(nl, T, inputs=1.0)
    assert np.max(np.abs(r.outputs - ref.outputs)) < 1e-12
    r = wc.step_response(nl, 6.0)             # a final time: kept
    assert r.t[0] == 0 and r.t[-1] == 6.0 and 101 <= r.t.size <= 5001
    ref = wc.simulate(nl, r.t, inputs=1.0, rtol=1e-10, atol=1e-12)
    assert np.max(np.abs(r.outputs - ref.outputs)) < 1e-5
    # no timepts: the response itself says when it has settled, at the
    # equilibrium x = tanh(x) + 1 of x' = -x + tanh(x(t - 0.5)) + 1
    from scipy.optimize import brentq
    xeq = brentq(lambda x: x - np.tanh(x) - 1, 0, 3)
    r = wc.step_response(nl)
    assert r.success and "settled" in r.message
    assert abs(r.outputs[-1] - xeq) < 2e-3 * xeq
    ref = wc.simulate(nl, r.t, inputs=1.0, rtol=1e-10, atol=1e-12)
    assert np.max(np.abs(r.outputs - ref.outputs)) < 1e-5


# --------------------------------------------------------------------------
# step_info
# --------------------------------------------------------------------------
def test_step_info_matches_python_control_on_same_data():
    sys = integrator_loop(0.5)
    r = wc.step_response(sys, np.linspace(0, 40, 2001))
    ours = wc.step_info(r)
    ref = ct.step_info(r.outputs, r.t)
    assert ours == ref
    ours = wc.step_info(sys, np.linspace(0, 40, 2001))
    ref = ct.step_info(r.outputs, r.t, yfinal=1.0)
    assert ours.keys() == ref.keys()
    for key in ref:
        assert ours[key] == pytest.approx(ref[key], rel=1e-6, abs=1e-9), key
    assert ours["Overshoot"] > 0 and ours["SteadyStateValue"] == 1.0
    # the same keyword names as python-control
    a = wc.step_info(r, SettlingTimeThreshold=0.05, RiseTimeLimits=(0.2,
                                                                    0.8))
    b = ct.step_info(r.outputs, r.t, SettlingTimeThreshold=0.05,
                     RiseTimeLimits=(0.2, 0.8))
    assert a == b


def test_step_info_mimo_and_delegation():
    sys = mimo_ss()
    T = np.linspace(0, 15, 1501)
    ours = wc.step_info(wc.step_response(sys, T, **TIGHT))
    resp = ct.step_response(sys, T)
    for i in range(2):
        for j in range(2):
            ref = ct.step_info(resp.outputs[i, j], T)
            for key in ref:
                assert ours[i][j][key] == pytest.approx(
                    ref[key], rel=1e-6, abs=1e-9)
    # a linear python-control system takes the path of a delayed one (the
    # dense output of the automatic horizon): 1/(s + 1) rises in ln 9 and
    # settles (2 %) in ln 50; arrays are python-control's step_info
    first = wc.step_info(ct.tf([1], [1, 1]))
    assert first["RiseTime"] == pytest.approx(np.log(9), rel=1e-5)
    assert first["SettlingTime"] == pytest.approx(np.log(50), rel=1e-5)
    y = 1 - np.exp(-T)
    assert wc.step_info(y, T) == ct.step_info(y, T)


# --------------------------------------------------------------------------
# the automatic horizon
# --------------------------------------------------------------------------
@pytest.mark.parametrize("make", [
    fopdt, lambda: (0.8 * fopdt()).feedback(1),
    lambda: integrator_loop(0.5), lambda: integrator_loop(1.3),
    lambda: (1 / (s ** 2 + 0.2 * s + 1)) * np.exp(-0.5 * s)])
def test_automatic_horizon_covers_settling(make):
    sys = make()
    r = wc.step_response(sys)
    yf = float(np.real(sys(0)))
    assert r.t[0] == 0 and 100 <= r.t.size <= 5000
    assert r.t[-1] > sum(sys.delays)
    assert abs(r.outputs[-1] - yf) <= 0.02 * abs(yf)
    info = wc.step_info(sys)
    assert info["SettlingTime"] < r.t[-1]


def test_automatic_horizon_unstable_and_marginal():
    # unstable: K e^{-s}/s with K > pi/2 grows; the run stops early with
    # a warning saying so
    sys = integrator_loop(2.0)
    with pytest.warns(UserWarning, match="grows without bound"):
        r = wc.step_response(sys)
    assert "unstable" in r.message and np.max(np.abs(r.outputs)) > 10
    ref = wc.simulate(sys, r.t, inputs=1.0, rtol=1e-10, atol=1e-12)
    assert np.max(np.abs(r.outputs - ref.outputs)) < 1e-4 * np.max(
        np.abs(ref.outputs))
    # a delayed integrator in open loop (root 0, no final value): a ramp
    # of slope 1 after the delay, shown until its slope has settled
    r = wc.step_response(np.exp(-2 * s) / s)
    assert r.t[-1] >= 4 and "settled" in r.message
    np.testing.assert_allclose(r.outputs, np.maximum(r.t - 2, 0), atol=1e-6)
    info = wc.step_info(np.exp(-2 * s) / s)
    ref = ct.step_info(ct.tf(1, [1, 0]))        # no final value: NaN
    for key in ("RiseTime", "SettlingTime", "Overshoot", "SteadyStateValue"):
        assert np.isnan(info[key]) and np.isnan(ref[key]), key
    # impulse and initial responses choose a horizon too
    h = wc.impulse_response(fopdt())
    np.testing.assert_allclose(h.outputs, np.where(
        h.t >= 3, 0.4 * np.exp(-(h.t - 3) / 5), 0.0), atol=1e-6)
    assert h.outputs[-1] < 1e-3 * h.outputs.max()
    i0 = wc.initial_response(fopdt(), initial_state=1.0)
    assert abs(i0.outputs[-1]) < 1e-3 * np.max(np.abs(i0.outputs))
    # the rule: 2 (1 - e^{-(t-3)/5}) enters the 0.1% band at
    # t_in = 3 + 5 ln 1000, and is shown for a quarter of that longer
    t_in = 3 + 5 * np.log(1000)
    T = wc.default_timepts(fopdt())
    assert 1.25 * t_in <= T[-1] <= 1.5 * t_in
    assert wc.default_timepts(fopdt(), timepts_num=11).size == 11
    assert wc.default_timepts(fopdt(), tfinal=4.0)[-1] == 4.0


def test_sustained_oscillation_stops_with_a_warning():
    # an undamped oscillator behind a delay never settles: the run stops
    # after ten swings of constant amplitude, and says so
    P = np.exp(-0.5 * s) / (s ** 2 + 1)
    with pytest.warns(UserWarning, match="did not settle.*oscillates"):
        r = wc.step_response(P)
    t = r.t
    exact = np.where(t >= 0.5, 1 - np.cos(t - 0.5), 0.0)
    np.testing.assert_allclose(r.outputs, exact, atol=1e-5)
    assert 20 * np.pi <= t[-1] <= 200 * np.pi


def test_given_timepts_are_never_changed():
    P = fopdt()
    T = np.array([0.0, 0.5, 2.0, 3.0, 3.5, 100.0])     # not equally spaced
    r = wc.step_response(P, T)
    assert np.array_equal(r.t, T)
    for final in (1.0, 500.0):            # before and long after settling
        r = wc.step_response(P, final)
        assert r.t[0] == 0 and r.t[-1] == final
    r = wc.step_response(P, timepts_num=37)
    assert r.t.size == 37 and r.t[-1] > 3
    r = wc.step_response(P, 20.0, timepts_num=7)
    np.testing.assert_array_equal(r.t, np.linspace(0, 20, 7))
    # python-control's names T and T_num
    np.testing.assert_array_equal(wc.step_response(P, T=20.0, T_num=7).t,
                                  r.t)
    np.testing.assert_array_equal(wc.impulse_response(P, T=T).t, T)
    np.testing.assert_allclose(r.outputs, np.where(
        r.t >= 3, 2 * (1 - np.exp(-(r.t - 3) / 5)), 0.0), atol=1e-6)
    # an unstable response on a given horizon is not cut short
    r = wc.step_response(integrator_loop(2.0), 12.0)
    assert r.t[-1] == 12.0 and np.all(np.isfinite(r.outputs))
    for f in (wc.impulse_response, wc.initial_response):
        assert f(P, 42.0).t[-1] == 42.0
        assert f(P, timepts_num=13).t.size == 13


def test_huge_output_counts_warn_or_are_refused(monkeypatch):
    P = fopdt()
    with pytest.raises(ValueError, match=r"step_response: timepts_num="
                       r"100000000 output points would need .* GiB .*give "
                       r"fewer points"):
        wc.step_response(P, timepts_num=10 ** 8)
    with pytest.raises(ValueError, match="timepts_num=100000000"):
        wc.impulse_response(P, timepts_num=10 ** 8)
    # past a million points a warning with the count and the cost (the
    # threshold lowered here to keep the test fast)
    from wavecontrol.sim import responses
    monkeypatch.setattr(responses, "_WARN_POINTS", 10 ** 4)
    with pytest.warns(wc.LongRunWarning, match=r"2e\+04 output points "
                      r"\(timepts_num\).*about .* s"):
        r = wc.step_response(P, 30.0, timepts_num=2 * 10 ** 4)
    assert r.t.size == 2 * 10 ** 4
    i = 12_345
    assert r.outputs[i] == pytest.approx(2 * (1 - np.exp(-(r.t[i] - 3) / 5)),
                                         abs=1e-6)


def test_automatic_horizon_of_a_mimo_system_matches_python_control():
    sys = mimo_ss()
    r = wc.step_response(sys)
    ref = ct.step_response(sys, r.t)
    assert r.outputs.shape == ref.outputs.shape
    assert np.max(np.abs(r.outputs - ref.outputs)) < 1e-5
    assert np.max(np.abs(r.states - ref.states)) < 1e-5
    G0 = ct.dcgain(sys)
    assert np.max(np.abs(r.outputs[..., -1] - G0)) < 2e-3 * np.max(
        np.abs(G0))
    # the traces run as one (the copies stacked), from a non-zero state
    # too: each against its own simulate
    x0 = [1.0, 0.0, -0.5]
    A, B, C = (np.asarray(m) for m in (sys.A, sys.B, sys.C))
    delayed = wc.LinearDelaySystem.from_matrices(    # input delays 0.3, 0.8
        A, B1=np.zeros((3, 2)), B2=B, C1=C, C2=np.zeros((2, 3)),
        D21=np.eye(2), delays=[0.3, 0.8])
    r = wc.step_response(delayed, initial_state=x0)
    for k, u in enumerate(([1.0, 0.0], [0.0, 1.0])):
        ref = wc.simulate(delayed, r.t, inputs=u,
                          initial_state=x0, rtol=1e-10, atol=1e-12)
        assert np.max(np.abs(r.outputs[:, k] - ref.outputs)) < 1e-5
        assert np.max(np.abs(r.states[:, k] - ref.states)) < 1e-5
    # and with a callable history, fed back through the delay lines
    fed = wc.LinearDelaySystem.from_matrices(
        A, B1=np.zeros((3, 2)), B2=B, C1=C, C2=[[0.2, 0, 0], [0, 0, 0.2]],
        D21=np.eye(2), delays=[0.3, 0.8])

    def hist(t):
        return np.array([np.cos(t), 0.5, t])
    r = wc.step_response(fed, history=hist)
    for k, u in enumerate(([1.0, 0.0], [0.0, 1.0])):
        ref = wc.simulate(fed, r.t, inputs=u, history=hist,
                          initial_state=0.0, rtol=1e-10, atol=1e-12)
        assert np.max(np.abs(r.outputs[:, k] - ref.outputs)) < 1e-5


# --------------------------------------------------------------------------
# step_info against closed forms and python-control
# --------------------------------------------------------------------------
def test_step_info_of_a_delayed_first_order_closed_form():
    # K (1 - e^{-(t - L)/T}): rise T ln 9, 2% settling T ln 50 + L
    K, L, Tc = 2.0, 3.0, 5.0
    info = wc.step_info(fopdt())
    assert info["RiseTime"] == pytest.approx(Tc * np.log(9), abs=1e-4)
    assert info["SettlingTime"] == pytest.approx(Tc * np.log(50) + L,
                                                 abs=1e-3)
    assert info["Overshoot"] == 0 and info["Undershoot"] == 0
    assert info["SteadyStateValue"] == pytest.approx(K, rel=1e-12)
    assert info["SettlingMin"] == pytest.approx(0.9 * K, abs=1e-3)
    assert info["SettlingMax"] == pytest.approx(K, rel=1e-12)
    # other thresholds and limits: T ln(1/thr) + L, T ln((1-a)/(1-b))
    info = wc.step_info(fopdt(), SettlingTimeThreshold=0.05,
                        RiseTimeLimits=(0.2, 0.8))
    assert info["SettlingTime"] == pytest.approx(Tc * np.log(20) + L,
                                                 abs=1e-3)
    assert info["RiseTime"] == pytest.approx(Tc * np.log(4), abs=1e-4)


def test_step_info_of_a_delayed_second_order_loop_matches_python_control():
    # 4 / (s (s + 1)) in unity feedback (zeta = 1/4, wn = 2) behind a
    # 0.7 s delay: python-control's figures of the delay-free loop on a
    # very fine grid, the times shifted by the delay
    Tcl = ct.feedback(ct.tf(4, [1, 1, 0]), 1)
    L = 0.7
    t = np.linspace(0, 40, 40001)                      # dt = 1 ms
    ref = ct.step_info(Tcl, t)
    ours = wc.step_info(Tcl * wc.delay(L))
    for key in ("Overshoot", "Peak", "SettlingMin", "SettlingMax",
                "SteadyStateValue", "Undershoot"):
        assert ours[key] == pytest.approx(ref[key], rel=1e-4, abs=1e-4), key
    assert ours["RiseTime"] == pytest.approx(ref["RiseTime"], abs=2e-3)
    for key in ("SettlingTime", "PeakTime"):
        assert ours[key] == pytest.approx(ref[key] + L, abs=5e-3), key
    # closed forms: overshoot e^{-pi zeta / sqrt(1 - zeta^2)}, peak at
    # pi / wd after the delay
    zeta, wn = 0.25, 2.0
    wd = wn * np.sqrt(1 - zeta ** 2)
    assert ours["Overshoot"] == pytest.approx(
        100 * np.exp(-np.pi * zeta / np.sqrt(1 - zeta ** 2)), rel=1e-5)
    assert ours["PeakTime"] == pytest.approx(L + np.pi / wd, abs=5e-3)
    # and the response itself, on the automatic horizon
    r = wc.step_response(Tcl * wc.delay(L))
    exact = lti_step(Tcl, r.t - L)[0, 0]
    assert np.max(np.abs(r.outputs - exact)) < 1e-5
    # the MIMO figures pair by pair
    sys = mimo_ss()
    ours = wc.step_info(wc.DelaySystem(sys, []))
    t = np.linspace(0, 30, 30001)
    ref = ct.step_info(sys, t)
    for i in range(2):
        for j in range(2):
            for key in ("RiseTime", "SettlingTime", "Peak", "Overshoot"):
                assert ours[i][j][key] == pytest.approx(
                    ref[i][j][key], rel=1e-3, abs=3e-3), (i, j, key)


def _smith():
    """MATLAB's Smith-predictor example: plant 5.6 e^{-93.9 s}/(40.2 s +
    1), PI 0.574 (1 + 1/(40.1 s)), a model with the same delay, set-point
    filter 1/(20 s + 1)."""
    Kp, Ti = 0.574, 40.1
    loop = models.smith_predictor()
    # a perfect model: the delay-free loop F C G / (1 + C G), delayed
    G = ct.tf(5.6, [40.2, 1])
    Cpi = ct.tf([Kp * Ti, Kp], [Ti, 0])
    ref = ct.tf(1, [20, 1]) * ct.feedback(Cpi * G, 1)
    return loop, ref, 93.9


def test_smith_predictor_step_info_and_response():
    loop, ref_sys, L = _smith()
    info = wc.step_info(loop)
    t = np.linspace(0, 600, 60001)                   # dt = 10 ms
    ref = ct.step_info(ref_sys, t)
    for key in ("Peak", "SettlingMin", "SettlingMax", "SteadyStateValue"):
        assert info[key] == pytest.approx(ref[key], rel=1e-4, abs=1e-4), key
    assert info["RiseTime"] == pytest.approx(ref["RiseTime"], abs=0.02)
    assert info["SettlingTime"] == pytest.approx(ref["SettlingTime"] + L,
                                                 abs=0.02)
    assert info["Overshoot"] == pytest.approx(ref["Overshoot"], abs=1e-3)
    r = wc.step_response(loop)
    assert r.t[-1] > ref["SettlingTime"] + L and "settled" in r.message
    exact = lti_step(ref_sys, r.t - L)[0, 0]
    assert np.max(np.abs(r.outputs - exact)) < 1e-5


# --------------------------------------------------------------------------
# step_info's arguments
# --------------------------------------------------------------------------
@pytest.mark.parametrize("thr", [0.0, -0.02, np.nan, 1.0, 2.0])
def test_step_info_refuses_a_bad_settling_threshold(thr):
    msg = ("step_info: SettlingTimeThreshold must be a fraction strictly "
           "between 0 and 1 (0.02 is a 2% band), got ")
    for data in (fopdt(), ct.tf(1, [1, 1])):
        with pytest.raises(ValueError) as e:
            wc.step_info(data, SettlingTimeThreshold=thr)
        assert str(e.value) == msg + repr(thr)
    with pytest.raises(TypeError, match="SettlingTimeThreshold must be a "
                       "number"):
        wc.step_info(fopdt(), SettlingTimeThreshold="2%")


def test_step_info_refuses_bad_rise_time_limits():
    P = fopdt()
    with pytest.raises(ValueError) as e:
        wc.step_info(P, RiseTimeLimits=(0.9, 0.1))
    assert str(e.value) == ("step_info: RiseTimeLimits must be (low, high) "
                            "with low < high; got (0.9, 0.1) (reversed? "
                            "give (0.1, 0.9))")
    with pytest.raises(ValueError) as e:
        wc.step_info(P, RiseTimeLimits=(0.1, 0.5, 0.9))
    assert str(e.value) == ("step_info: RiseTimeLimits must be two numbers "
                            "(low, high), e.g. (0.1, 0.9); got 3 values "
                            "(0.1, 0.5, 0.9)")
    with pytest.raises(ValueError) as e:
        wc.step_info(P, RiseTimeLimits=(-0.1, 0.9))
    assert str(e.value) == ("step_info: RiseTimeLimits must be fractions in "
                            "[0, 1], e.g. (0.1, 0.9); got (-0.1, 0.9)")
    with pytest.raises(ValueError, match="fractions in"):
        wc.step_info(P, RiseTimeLimits=(0.1, np.nan))
    with pytest.raises(ValueError, match="low < high"):
        wc.step_info(P, RiseTimeLimits=(0.5, 0.5))
    with pytest.raises(TypeError, match="RiseTimeLimits must be two numbers"):
        wc.step_info(P, RiseTimeLimits="ab")


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_step_info_refuses_a_non_finite_final_output(bad):
    msg = (f"step_info: final_output must be finite; got {bad!r} (omit it "
           "to use the DC gain, or the last value of response data)")
    r = wc.step_response(fopdt(), np.linspace(0, 30, 31))
    y = np.asarray(r.outputs)
    for data, args in ((fopdt(), ()), (r, ()), (y, (r.t,)),
                       (ct.tf(1, [1, 1]), ())):
        with pytest.raises(ValueError) as e:
            wc.step_info(data, *args, final_output=bad)
        assert str(e.value) == msg
    with pytest.raises(ValueError, match="final_output must be non-zero"):
        wc.step_info(fopdt(), final_output=0.0)


def test_zero_delay_gain_matches_python_control():
    from wavecontrol.sim.horizon import zero_delay_gain
    # a PI controller (an integrator in the core) around a delayed plant:
    # the DC gain of the loop with the delay at zero
    C = ct.tf([2, 0.5], [1, 0])
    P = ct.tf(1, [4, 1])
    G0, root0 = zero_delay_gain(wc.feedback(C * P * wc.delay(2.0), 1))
    assert not root0 and G0[0, 0] == pytest.approx(
        ct.dcgain(ct.feedback(C * P, 1)), rel=1e-12)
    G0, root0 = zero_delay_gain(wc.DelaySystem(mimo_ss(), []))
    np.testing.assert_allclose(G0, ct.dcgain(mimo_ss()), rtol=1e-12)
    # an integrator: no DC gain, a root at 0
    G0, root0 = zero_delay_gain(np.exp(-s) / s)
    assert root0 and np.isnan(G0).all()


# --------------------------------------------------------------------------
# plots, lists, argument errors
# --------------------------------------------------------------------------
def test_plot_and_lists():
    import matplotlib.pyplot as plt
    cp = wc.step_response(mimo_ss(), np.linspace(0, 5, 51)).plot()
    assert isinstance(cp, ct.ControlPlot)
    cp = wc.impulse_response(fopdt(), np.linspace(0, 20, 51)).plot()
    assert isinstance(cp, ct.ControlPlot)
    cp = wc.forced_response(fopdt(), np.linspace(0, 20, 51), 1.0).plot()
    assert isinstance(cp, ct.ControlPlot)
    rl = wc.step_response([fopdt(), integrator_loop(0.5)])
    assert isinstance(rl, ct.TimeResponseList) and len(rl) == 2
    # each its own horizon, as python-control
    assert np.array_equal(rl[0].t, wc.step_response(fopdt()).t)
    assert np.array_equal(rl[1].t, wc.step_response(integrator_loop(0.5)).t)
    assert isinstance(rl.plot(), ct.ControlPlot)
    plt.close("all")


def test_argument_errors():
    P, T = fopdt(), np.linspace(0, 5, 11)
    with pytest.raises(TypeError, match="unrecognized keyword.*bogus"):
        wc.step_response(P, T, bogus=1)
    with pytest.raises(TypeError, match="unrecognized keyword"):
        wc.step_info(P, T, bogus=1)
    with pytest.raises(ValueError, match="out of range.*1 inputs"):
        wc.step_response(P, T, input_indices=3)
    with pytest.raises(ValueError, match="unknown output 'v'"):
        wc.step_response(P, T, output_indices="v")
    with pytest.raises(NotImplementedError, match="list of input"):
        wc.step_response(mimo_ss(), T, input_indices=[0, 1])
    with pytest.raises(TypeError, match="input_indices must be"):
        wc.impulse_response(P, T, input_indices=1.5)
    with pytest.raises(ValueError, match="at least two"):
        wc.step_response(P, [[0.0]])
    with pytest.raises(ValueError, match="timepts is required"):
        wc.forced_response(P)
    with pytest.raises(ValueError, match="timepts_num must be an integer"):
        wc.step_response(P, timepts_num=1)
    with pytest.raises(TypeError, match="final time as a number"):
        wc.step_response(P, "10")
    with pytest.raises(ValueError, match="final time"):
        wc.step_response(P, -1.0)
    with pytest.raises(TypeError, match="sysdata must be"):
        wc.step_response("P", T)
    r = wc.step_response(P, T)
    with pytest.raises(ValueError, match="its own times"):
        wc.step_info(r, T)
    with pytest.raises(ValueError, match=r"needs \(2, 2\)"):
        wc.step_info(wc.step_response(mimo_ss(), T), final_output=[1, 2])
    # an initial state of the wrong size names the argument (simulate)
    with pytest.raises(ValueError, match="initial_state"):
        wc.step_response(P, T, initial_state=[1, 2, 3])
    # python-control's aliases are taken
    r2 = wc.step_response(P, T=T, X0=0.0, input=0, output=0)
    assert np.array_equal(r.outputs, r2.outputs)


def test_unstable_blowup_gives_nan_and_warning():
    with pytest.warns(RuntimeWarning, match="stopped"):
        r = wc.step_response((10 / (s - 5)) * np.exp(-0.1 * s),
                             np.linspace(0, 10, 101))
    assert not r.success and np.isnan(r.outputs[-1])


# --------------------------------------------------------------------------
# the machinery: simulate's monitor, responses that never move, memory
# --------------------------------------------------------------------------
def test_simulate_monitor_sees_the_dense_output_and_can_stop():
    seen = []

    def monitor(t, t_new, values):
        tp = np.array([t, 0.5 * (t + t_new), t_new])
        x, y = values(tp)
        seen.append((tp, y[0].copy()))
        return "enough" if t_new >= 10 else None
    r = wc.simulate(fopdt(), [0, 100], inputs=1.0, monitor=monitor,
                    rtol=1e-10, atol=1e-12)
    assert r.success and r.message == "enough"
    tp = np.concatenate([a for a, _ in seen])
    y = np.concatenate([b for _, b in seen])
    assert 10 <= tp.max() < 100
    exact = np.where(tp >= 3, 2 * (1 - np.exp(-(tp - 3) / 5)), 0.0)
    assert np.max(np.abs(y - exact)) < 1e-8
    with pytest.raises(ValueError, match="monitor must be a callable"):
        wc.simulate(fopdt(), [0, 1], monitor="stop")
    G = ct.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], dt=0.1)
    with pytest.raises(ValueError, match="continuous-time systems only"):
        wc.simulate(G * wc.delay(3, dt=0.1), [0, 0.1], monitor=monitor)


def test_responses_that_never_move_and_pure_delays():
    # a static gain has no time scale: 5 s, as python-control
    r = wc.step_response(ct.ss([], [], [], [[2.0]]))
    assert r.t[-1] == 5.0 and np.allclose(r.outputs, 2.0, atol=1e-12)
    # a pure delay: 0 before, 1 from t = 2 on (right-continuous)
    r = wc.step_response(wc.delay(2.0))
    assert r.t[-1] >= 4.0
    np.testing.assert_allclose(r.outputs, np.where(r.t >= 2, 1.0, 0.0),
                               rtol=0, atol=1e-12)


def test_states_dropped_past_the_memory_limit(monkeypatch):
    from wavecontrol.sim import horizon
    monkeypatch.setattr(horizon, "MAX_VALUES", 50)
    r = wc.step_response(fopdt())
    assert np.all(np.isnan(r.states[..., -1]))
    assert "states not kept" in r.message
    exact = np.where(r.t >= 3, 2 * (1 - np.exp(-(r.t - 3) / 5)), 0.0)
    assert np.max(np.abs(r.outputs - exact)) < 1e-5
    monkeypatch.undo()
    full = wc.step_response(fopdt())
    ref = wc.simulate(fopdt(), full.t, inputs=1.0, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(np.squeeze(full.states), np.squeeze(ref.states),
                               atol=1e-5)


def test_forced_response_with_huge_timepts_warns(monkeypatch):
    from wavecontrol.sim import responses
    monkeypatch.setattr(responses, "_WARN_POINTS", 1000)
    T = np.linspace(0, 1, 2001)
    with pytest.warns(wc.LongRunWarning, match="2e\\+03 output points "
                      "\\(timepts\\)"):
        wc.forced_response(ct.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]]), T,
                           1.0)


def test_budget_of_the_automatic_horizon(monkeypatch):
    from wavecontrol.sim import horizon
    monkeypatch.setattr(horizon, "MAX_STEPS", 12)
    with pytest.warns(UserWarning, match=r"did not settle within T = .* "
                      r"budget\); pass timepts \(or T\)"):
        r = wc.step_response(fopdt())
    # cut short (a settled run shows 1.25 times its entry into the band)
    assert r.t[-1] < 1.25 * (3 + 5 * np.log(1000))
    exact = np.where(r.t >= 3, 2 * (1 - np.exp(-(r.t - 3) / 5)), 0.0)
    assert np.max(np.abs(r.outputs - exact)) < 1e-5


def test_discrete_automatic_horizon_unstable_and_oscillating():
    # z^-3 / (z - 1.1): grows; a sampled undamped oscillator: swings
    G = ct.ss([[1.1]], [[1.0]], [[1.0]], [[0.0]], dt=0.1)
    z3 = ct.tf([1], [1, 0, 0, 0], dt=0.1)
    with pytest.warns(UserWarning, match="grows without bound"):
        r = wc.step_response(G * wc.delay(3, dt=0.1))
    np.testing.assert_allclose(np.diff(r.t), 0.1)
    ref = ct.step_response(G * z3, r.t).outputs
    np.testing.assert_allclose(r.outputs, ref, rtol=1e-12, atol=1e-12)
    osc = ct.c2d(ct.ss([[0.0, 1.0], [-1.0, 0.0]], [[0.0], [1.0]],
                       [[1.0, 0.0]], [[0.0]]), 0.1)
    with pytest.warns(UserWarning, match="did not settle.*oscillates"):
        r = wc.step_response(osc * wc.delay(3, dt=0.1))
    ref = ct.step_response(osc * z3, r.t).outputs
    np.testing.assert_allclose(r.outputs, ref, rtol=1e-12, atol=1e-12)


def test_a_long_chain_of_lags_is_not_called_unstable():
    # the impulse response of (s + 1)^-10 starts as t^9 / 9!: a 512-fold
    # growth from every half to the next at first, which is not instability
    G = ct.ss(ct.tf(1, np.poly(-np.ones(10))))
    r = wc.impulse_response(wc.DelaySystem(G, []))
    assert "settled" in r.message
    ref = ct.impulse_response(G, r.t).outputs
    assert np.max(np.abs(r.outputs - ref)) < 1e-6
    assert abs(r.outputs[-1]) < 1e-3 * np.max(np.abs(r.outputs))


@pytest.mark.parametrize("K", [0.5, 1.3])
def test_automatic_horizon_against_the_method_of_steps(K):
    # K e^{-s}/s in unity feedback: 0, K (t - 1), K (t - 1) - K^2 (t - 2)^2
    # / 2 on [0, 3]; then the delayed P loop's reference by solve_ivp on
    # each delay interval, over the whole automatic horizon
    r = wc.step_response(integrator_loop(K))
    t = r.t[r.t <= 3]
    exact = np.select([t <= 1, t <= 2], [0.0 * t, K * (t - 1)],
                      K * (t - 1) - K ** 2 * (t - 2) ** 2 / 2)
    assert np.max(np.abs(r.outputs[:t.size] - exact)) < 1e-6
    assert abs(r.outputs[-1] - 1) < 2e-3
    loop = (0.8 * fopdt()).feedback(1)
    r = wc.step_response(loop)
    ref = _fopdt_p_reference(0.8, r.t[-1])(r.t)
    assert np.max(np.abs(r.outputs - ref)) < 1e-5
    assert abs(r.outputs[-1] - 1.6 / 2.6) < 2e-3 * 1.6 / 2.6


# ------------------------------------ review findings (regression tests)

def test_step_info_of_a_discrete_delayed_plant_is_the_shifted_one():
    # 2 s at dt = 0.1 is 20 samples: the figures of the delay-free plant,
    # shifted by 2 s (python-control on its samples as the reference)
    Pd = ct.tf([0.1], [1, -0.9], dt=0.1)
    got = wc.step_info(wc.delay(2.0) * Pd)
    ref = ct.step_info(Pd, T=np.arange(0, 20, 0.1))
    assert got["RiseTime"] == pytest.approx(ref["RiseTime"], abs=1e-9)
    assert got["SettlingTime"] == pytest.approx(ref["SettlingTime"] + 2.0,
                                                abs=1e-9)
    assert got["SteadyStateValue"] == pytest.approx(1.0, rel=1e-12)


def test_step_info_with_a_zero_final_value_gives_the_peak():
    # s/(s^2 + s + 1) behind 1 s: the step response is the impulse
    # response of 1/(s^2 + s + 1), e^{-t/2} sin(wd t)/wd, peak at
    # tan(wd t) = 2 wd
    got = wc.step_info(wc.tf([1, 0], [1, 1, 1], input_delay=1))
    wd = np.sqrt(3) / 2
    tp = np.arctan(2 * wd) / wd
    assert got["PeakTime"] == pytest.approx(1 + tp, abs=1e-4)
    assert got["Peak"] == pytest.approx(np.exp(-tp / 2) * np.sin(wd * tp)
                                        / wd, rel=1e-6)
    assert got["SteadyStateValue"] == 0.0 and np.isnan(got["RiseTime"])


def test_a_delay_only_shifts_the_step_info_of_a_delay_free_plant():
    # zeta = 0.1, wn = 1: peak time pi / sqrt(1 - zeta^2), overshoot
    # exp(-pi zeta / sqrt(1 - zeta^2)); the plain python-control plant
    # takes the same path as the delayed one
    zeta = 0.1
    tp = np.pi / np.sqrt(1 - zeta ** 2)
    os_ = 100 * np.exp(-np.pi * zeta / np.sqrt(1 - zeta ** 2))
    free = wc.step_info(ct.tf(1, [1, 2 * zeta, 1]))
    late = wc.step_info(wc.tf(1, [1, 2 * zeta, 1], input_delay=2.0))
    assert free["PeakTime"] == pytest.approx(tp, rel=1e-5)
    assert late["PeakTime"] == pytest.approx(tp + 2.0, rel=1e-5)
    assert free["Overshoot"] == pytest.approx(os_, rel=1e-4)
    assert late["Overshoot"] == pytest.approx(os_, rel=1e-4)
    assert late["RiseTime"] == pytest.approx(free["RiseTime"], rel=1e-4)


def test_a_pure_delay_peaks_when_it_arrives_without_overshoot():
    got = wc.step_info(wc.delay(2.0))
    assert got["PeakTime"] == 2.0 and got["Peak"] == pytest.approx(1.0)
    assert got["Overshoot"] == 0.0


def test_a_nonlinear_loop_settling_slowly_is_not_taken_for_a_ramp():
    """x' = -2 x + tanh(u + x(t - 0.5)) settles to the fixed point
    2 x = tanh(1 + x); its slope decays to zero, which the horizon took
    for a constant slope (a ramp), so step_info gave NaN figures and an
    infinite peak.  Reference: the fixed point (brentq) and python-
    control's step_info on a fine simulation to t = 30 with that final
    value."""
    from scipy.optimize import brentq
    core = ct.nlsys(lambda t, x, u, p: -2.0 * x + np.tanh(u[0] + u[1]),
                    lambda t, x, u, p: np.array([x[0], x[0]]), states=1,
                    inputs=2, outputs=2)
    sys = wc.DelaySystem(core, [0.5])
    xf = brentq(lambda x: 2 * x - np.tanh(1 + x), 0.0, 1.0)
    info = wc.step_info(sys)
    assert info["SteadyStateValue"] == pytest.approx(xf, rel=1e-3)
    T = np.linspace(0, 30, 30001)
    y = np.asarray(wc.simulate(sys, T, 1.0, rtol=1e-9, atol=1e-12).y)[0]
    ref = ct.step_info(y, T, final_output=xf)
    for k in ("RiseTime", "SettlingTime"):
        assert info[k] == pytest.approx(ref[k], abs=2e-3)
