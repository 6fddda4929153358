"""step_response, impulse_response, initial_response, forced_response and
step_info of delayed systems, each against an independent reference."""

import numpy as np
import pytest
import control as ct
from scipy.integrate import solve_ivp

import wavecontrol as wc

TIGHT = dict(rtol=1e-10, atol=1e-12)
s = wc.tf("s")


def fopdt():
    return 2 * np.exp(-3 * s) / (5 * s + 1)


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
    r = wc.step_response(nl, 6.0)             # a final time: 100 points
    assert r.t[-1] == 6.0 and r.t.size == 100
    with pytest.raises(ValueError, match="non-linear"):
        wc.step_response(nl)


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
    # a python-control system or arrays: python-control's step_info
    assert wc.step_info(ct.tf([1], [1, 1])) == ct.step_info(
        ct.tf([1], [1, 1]))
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
    # unstable: K e^{-s}/s with K > pi/2 grows; the horizon shows it
    sys = integrator_loop(2.0)
    r = wc.step_response(sys)
    assert np.max(np.abs(r.outputs)) > 100
    # a delayed integrator in open loop (root 0): a ramp after the delay
    r = wc.step_response(np.exp(-2 * s) / s)
    assert r.t[-1] >= 10
    assert r.outputs[-1] == pytest.approx(r.t[-1] - 2, rel=1e-6)
    # impulse and initial responses choose a horizon too
    h = wc.impulse_response(fopdt())
    assert h.outputs[-1] < 0.02 * h.outputs.max()
    i0 = wc.initial_response(fopdt(), initial_state=1.0)
    assert abs(i0.outputs[-1]) < 0.02
    # the rule itself
    T = wc.default_timepts(fopdt())
    assert T[-1] == pytest.approx(3 + 7 / 0.2)
    assert wc.default_timepts(fopdt(), timepts_num=11).size == 11
    assert wc.default_timepts(fopdt(), tfinal=4.0)[-1] == 4.0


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
    assert rl[0].t.size == rl[1].t.size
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
    with pytest.raises(ValueError, match="timepts_num"):
        wc.step_response(P, timepts_num=1)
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
