"""The gang of four and the sensitivity peaks of delayed loops, against
python-control on delay-free loops, the exact block algebra (another code
path) with delays, and closed forms."""


import matplotlib
import numpy as np
import pytest
import scipy.optimize as opt
import control as ct

import wavecontrol as wc

matplotlib.use("Agg")


def test_gangof4_matches_python_control_without_delays():
    P = ct.tf(1, [1, 1]) ** 4
    C = ct.tf([0.8, 0.4], [1, 0])
    w = np.logspace(-2, 2, 300)
    ours = wc.gangof4_response(P, C, w)
    ref = ct.gangof4_response(P, C, w)
    np.testing.assert_allclose(ours.frdata, ref.frdata, rtol=1e-11,
                               atol=1e-14)
    assert ours.output_labels == ref.output_labels == ["y", "u"]
    assert ours.input_labels == ref.input_labels == ["r", "d"]


def test_gangof4_with_delay_equals_the_exact_closed_loops():
    # the closed loops built by the LFT algebra, evaluated by their own
    # exact response: T = feedback(PC, 1), PS = feedback(P, C),
    # CS = feedback(C, P), S = feedback(1, PC)
    s = wc.tf("s")
    P = 2 * wc.exp(-0.8 * s) / (s ** 2 + s + 1)
    C = ct.tf([0.3, 0.2], [1, 0])
    w = np.logspace(-2, 1.5, 400)
    g = wc.gangof4_response(P, C, w).frdata
    loops = [[wc.feedback(P * C, 1), wc.feedback(P, C)],
             [wc.feedback(wc.LinearDelaySystem.from_lti(C), P),
              wc.feedback(1, P * C)]]
    for i in range(2):
        for j in range(2):
            ref = wc.frequency_response(loops[i][j], w).frdata[0, 0]
            np.testing.assert_allclose(g[i, j], ref, rtol=1e-10)


def test_two_frequencies_are_limits_as_in_python_control():
    s = wc.tf("s")
    g = wc.gangof4_response(wc.exp(-s) / (s + 1), ct.tf(1, 1), [0.1, 10],
                            omega_num=50)
    assert g.omega.size == 50
    assert g.omega[0] == pytest.approx(0.1) and g.omega[-1] == \
        pytest.approx(10)


def test_gangof4_plot_draws_four_magnitudes():
    s = wc.tf("s")
    cplt = wc.gangof4_plot(wc.exp(-s) / (s + 1), ct.tf([0.5, 0.5], [1, 0]))
    assert np.asarray(cplt.axes).size == 4


def _peak_reference(f, wmax=30.0):
    w = np.linspace(0, wmax, 300_001)
    v = f(w)
    i = int(np.argmax(v))
    a, b = w[max(i - 1, 0)], w[i + 1]
    r = opt.minimize_scalar(lambda x: -f(np.array([a + x * (b - a)]))[0],
                            bounds=(0, 1), method="bounded",
                            options={"xatol": 1e-13})
    return max(-r.fun, v[i])


def test_sensitivity_peaks_of_a_delay_loop():
    s = wc.tf("s")
    k = 0.8
    L = k * wc.exp(-s) / (s + 1)

    def Lw(w):
        return k * np.exp(-1j * w) / (1 + 1j * w)
    res = wc.sensitivity(L)
    ms = _peak_reference(lambda w: np.abs(1 / (1 + Lw(w))))
    mt = _peak_reference(lambda w: np.abs(Lw(w) / (1 + Lw(w))))
    assert res.stable is True and res.complete
    assert res.Ms == pytest.approx(ms, rel=1e-8)
    assert res.Mt == pytest.approx(mt, rel=1e-8)
    # the stability margin of stability_margins is min |1 + L| = 1 / Ms
    sm = wc.stability_margins(L)[2]
    assert res.stability_margin == pytest.approx(sm, rel=1e-7)
    assert abs(res.S(1j * res.wMs)) == pytest.approx(res.Ms, rel=1e-12)
    assert "Ms =" in repr(res) and "stable = True" in repr(res)


def test_sensitivity_of_a_sampled_loop_with_delay_states():
    # z^-3 delay states are poles at z = 0 (no s-plane image): no warning
    # (RuntimeWarnings are errors here), and the peak of the exact
    # frequency response on the unit circle
    Ts, k = 0.1, 0.3
    L = wc.tf(k * 0.5, [1, -0.5], dt=Ts, input_delay=3)
    Pd = wc.absorb_delay(L)

    def Lw(w):
        z = np.exp(1j * w * Ts)
        return k * 0.5 / (z - 0.5) * z ** -3.0
    res = wc.sensitivity(L)
    ms = _peak_reference(lambda w: np.abs(1 / (1 + Lw(w))), np.pi / Ts)
    assert res.stable is True and res.complete
    assert res.Ms == pytest.approx(ms, rel=1e-8)
    assert wc.sensitivity(Pd).Ms == pytest.approx(ms, rel=1e-8)


def test_sensitivity_of_a_plant_sampled_with_a_fractional_delay():
    # ZOH of K e^{-sL}/(T s + 1), L = N Ts + theta: the modified z-transform
    # K z^-N ((1 - b) z + (b - a)) / (z (z - a)), a = e^{-Ts/T},
    # b = e^{-(Ts - theta)/T}; its extra state is a pole at z = 0
    K, T, Ts, N, theta, k = 2.0, 5.0, 0.2, 15, 0.05, 0.3
    Pd = wc.c2d(wc.tf(K, [T, 1], input_delay=N * Ts + theta), Ts)
    a, b = np.exp(-Ts / T), np.exp(-(Ts - theta) / T)

    def Lw(w):
        z = np.exp(1j * w * Ts)
        return k * K * z ** -float(N) * ((1 - b) * z + (b - a)) / (
            z * (z - a))
    res = wc.sensitivity(k * Pd)
    ms = _peak_reference(lambda w: np.abs(1 / (1 + Lw(w))), np.pi / Ts)
    assert res.stable is True and res.complete
    assert res.Ms == pytest.approx(ms, rel=1e-8)


def test_sensitivity_of_an_unstable_loop_says_so():
    # k e^{-s}/(s+1) is unstable in closed loop above Ku = 2.26
    s = wc.tf("s")
    res = wc.sensitivity(3 * wc.exp(-s) / (s + 1))
    assert res.stable is False
    assert "not margins" in repr(res)


def test_sensitivity_of_a_python_control_loop_has_delayed_systems():
    res = wc.sensitivity(ct.tf([2], [1, 2, 1]))
    assert isinstance(res.S, wc.LinearDelaySystem)
    # S = (s+1)^2 / (s^2 + 2s + 3): |S|^2 = (1+w^2)^2 / ((3-w^2)^2 + 4w^2)
    ref = _peak_reference(lambda w: (1 + w ** 2) / np.sqrt(
        (3 - w ** 2) ** 2 + 4 * w ** 2), wmax=100.0)
    assert res.Ms == pytest.approx(ref, rel=1e-8)


def test_error_paths():
    s = wc.tf("s")
    P = wc.exp(-s) / (s + 1)
    mimo = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0]], [[0.0, 0.0]])
    with pytest.raises(ct.ControlMIMONotImplemented, match="P must be SISO"):
        wc.gangof4_response(mimo, ct.tf(1, 1))
    with pytest.raises(ct.ControlMIMONotImplemented, match="C must be SISO"):
        wc.gangof4_response(P, mimo)
    with pytest.raises(ValueError, match="timebases"):
        wc.gangof4_response(P, ct.tf([1], [1, -0.5], 0.1))
    C = ct.tf([1, 0.5], [1, 0])
    with pytest.raises(TypeError, match="Hz must be True or False"):
        wc.gangof4_response(P, C, Hz="yes")
    with pytest.raises(TypeError, match="omega_num must be an integer"):
        wc.gangof4_response(P, C, omega_num=2.5)
    with pytest.raises(ValueError, match="omega_num=1000000000 points is "
                       "more than"):
        wc.gangof4_response(P, C, omega_num=10 ** 9)
    # sensitivity's own options under its own name (not linfnorm's)
    with pytest.raises(ValueError, match="sensitivity: tol"):
        wc.sensitivity(P * C, tol=-1)
    with pytest.raises(ValueError, match="sensitivity: timeout"):
        wc.sensitivity(P * C, timeout=-1)
    with pytest.raises(ValueError, match="not both"):
        wc.gangof4_response(P, ct.tf(1, 1), [1, 2, 3], omega_limits=[1, 2])
    with pytest.raises(ValueError, match="omega_num"):
        wc.gangof4_response(P, ct.tf(1, 1), omega_num=1)
    with pytest.raises(ValueError, match="L must be SISO"):
        wc.sensitivity(mimo)
    with pytest.raises(ValueError, match="ill-posed"):
        wc.sensitivity(ct.tf(-1, 1))
    with pytest.raises(TypeError, match="unexpected keyword"):
        wc.sensitivity(P, omega=[1, 2])
    with pytest.raises(ValueError, match="tol"):
        wc.sensitivity(P, tol=5)


def test_python_controls_gangof4_names_the_exact_function():
    s = wc.tf("s")
    with pytest.raises(TypeError, match=r"wavecontrol.gangof4_response"):
        ct.gangof4_response(wc.exp(-s) / (s + 1), ct.tf(1, 1))


def test_a_nonlinear_loop_is_refused_naming_linearize():
    nl = ct.nlsys(lambda t, x, u, p: -x + np.tanh(u), lambda t, x, u, p: x,
                  states=1, inputs=1, outputs=1)
    with pytest.raises(ValueError, match="linearize"):
        wc.sensitivity(nl)
    with pytest.raises(ValueError, match="P is non-linear"):
        wc.gangof4_response(nl, ct.tf(1, 1))
    with pytest.raises(ValueError, match="pid_tune: P is non-linear"):
        wc.pid_tune(nl)
