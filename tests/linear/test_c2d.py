"""Tests for wavecontrol.c2d / LinearDelaySystem.sample: the sampled delayed
systems against MATLAB's documented example, ControlSystems.jl's c2d tests,
python-control's sample_system and an independent exact reference (the
delay-free plant sampled by python-control on a finer grid on which every
delay is a whole number of samples)."""


import numpy as np
import pytest
import control as ct

import wavecontrol as wc
from wavecontrol.linear.modified_z import _merge_chains, channel_kinds


G = ct.tf(10, [1, 3, 10])            # MATLAB's c2d example plant
ZZ = np.exp(1j * np.array([0.3, 1.0, 3.0, 10.0, 25.0]) * 0.1)


def fine_reference(Gc, delays, Ts, m, u):
    """Samples y[k] of y_i = sum_j G_ij(s) e^{-s tau_ij} u_j for inputs u
    held over each Ts, computed by python-control alone: each G_ij sampled
    (ZOH) every Ts/m, where tau_ij is a whole number of steps, the input
    repeated m times and shifted, the output read every m-th step."""
    h = Ts / m
    ny, nu = Gc.noutputs, Gc.ninputs
    K = u.shape[1]
    U = np.repeat(u, m, axis=1)
    Y = np.zeros((ny, K * m))
    for i in range(ny):
        for j in range(nu):
            d = int(round(delays[i][j] / h))
            assert abs(d * h - delays[i][j]) < 1e-12
            gij = ct.sample_system(ct.ss(Gc[i, j]), h)
            uj = np.concatenate([np.zeros(d), U[j]])[:K * m]
            Y[i] += ct.forced_response(gij, U=uj).outputs.reshape(-1)
    return Y[:, ::m]


def sampled_response(Pd, u, Ts):
    t = np.arange(u.shape[1]) * Ts
    return np.atleast_2d(wc.forced_response(Pd, t, u).outputs)


# ---------------------------------------------------------------------------
# MATLAB's documented example
# ---------------------------------------------------------------------------

def test_matlab_c2d_example_numbers():
    # MATLAB documents c2d(e^{-0.25 s} 10/(s^2+3s+10), 0.1) =
    # z^-3 (0.01187 z^2 + 0.06408 z + 0.009721) / (z^2 - 1.655 z + 0.7408)
    H = wc.tf(10, [1, 3, 10], input_delay=0.25)
    Hd = wc.c2d(H, 0.1)
    assert Hd.dt == 0.1 and Hd.delays.tolist() == [2.0]
    ff = Hd.factored_form()
    num = np.trim_zeros(np.asarray(ff.rational.num[0][0], float), "f")
    den = np.asarray(ff.rational.den[0][0], float)
    assert den[-1] == pytest.approx(0, abs=1e-14)      # one more z^-1
    np.testing.assert_allclose(num, [0.01187, 0.06408, 0.009721],
                               rtol=5e-4)
    np.testing.assert_allclose(den[:-1], [1, -1.655, 0.7408], rtol=5e-4)
    # and as a transfer function of z, against those numbers exactly
    want = (0.01187324 * ZZ ** 2 + 0.06408355 * ZZ + 0.00972066) / (
        ZZ ** 2 - 1.65514078 * ZZ + 0.74081822) * ZZ ** -3
    np.testing.assert_allclose(Hd(ZZ), want, rtol=1e-6)


def test_matlab_example_step_is_the_sampled_continuous_step():
    H = wc.tf(10, [1, 3, 10], input_delay=0.25)
    Hd = wc.c2d(H, 0.1)
    k = np.arange(31)
    yd = wc.step_response(Hd, k * 0.1).outputs.reshape(-1)
    # closed form: the plant's own step response, shifted by 0.25 s
    # (python-control, on a grid of 0.05 s that holds t - 0.25)
    s = ct.step_response(G, np.arange(0, 3.0001, 0.05)).outputs.reshape(-1)
    exact = np.concatenate([[0, 0, 0], s[1::2][:28]])
    np.testing.assert_allclose(yd, exact, atol=1e-12)
    # the continuous delayed plant simulated by wavecontrol at k Ts
    yc = wc.step_response(H, k * 0.1, rtol=1e-10,
                          atol=1e-12).outputs.reshape(-1)
    np.testing.assert_allclose(yd, yc, atol=1e-8)


# ---------------------------------------------------------------------------
# exactness of the zero-order hold for input and output delays
# ---------------------------------------------------------------------------

CASES = [
    ("input 0.25", lambda: wc.tf(10, [1, 3, 10], input_delay=0.25), 0.25),
    ("output 0.25", lambda: wc.tf(10, [1, 3, 10], output_delay=0.25), 0.25),
    ("input 0.03 + output 0.17",
     lambda: wc.tf(10, [1, 3, 10], input_delay=0.03, output_delay=0.17),
     0.2),
    ("input below Ts", lambda: wc.tf(10, [1, 3, 10], input_delay=0.04),
     0.04),
    ("output below Ts", lambda: wc.tf(10, [1, 3, 10], output_delay=0.04),
     0.04),
    ("delay blocks at both ends",
     lambda: wc.delay(0.13) * G * wc.delay(0.21), 0.34),
    ("chain before", lambda: G * wc.delay(0.3) * wc.delay(0.25), 0.55),
    ("chain after", lambda: wc.delay(0.3) * wc.delay(0.25) * G, 0.55),
    ("exp(-T s)", lambda: np.exp(-0.37 * wc.tf('s')) * G, 0.37),
]


@pytest.mark.parametrize("label,make,tau", CASES, ids=[c[0] for c in CASES])
def test_zoh_exact_siso(label, make, tau):
    P = make()
    Pd = wc.c2d(P, 0.1)
    # every channel (chains merged) is at an input or an output: exact
    assert set(channel_kinds(_merge_chains(P._blocks()))) <= \
        {"input", "output"}
    u = np.random.default_rng(3).standard_normal((1, 40))
    yd = sampled_response(Pd, u, 0.1)
    np.testing.assert_allclose(yd, fine_reference(G, [[tau]], 0.1, 100, u),
                               atol=1e-12)


def test_zoh_exact_whole_samples_is_python_controls_times_z():
    # a total delay of two samples, split in a fractional input and output
    # delay, samples to python-control's ZOH times z^-2 exactly
    P = wc.tf(10, [1, 3, 10], input_delay=0.03, output_delay=0.17)
    Gd = ct.sample_system(G, 0.1)
    np.testing.assert_allclose(wc.c2d(P, 0.1)(ZZ), Gd(ZZ) * ZZ ** -2,
                               rtol=1e-12)


def test_zoh_exact_mimo_io_delays():
    G2 = ct.ss([[-1, 0.5], [0, -2]], [[1, 0], [0.5, 1]], [[1, 0], [0.3, 1]],
               [[0, 0], [0.2, 0]])
    u = np.random.default_rng(5).standard_normal((2, 30))
    T = [[0.05, 0.13], [0.2, 0.0]]
    Pd = wc.c2d(wc.ss(G2, io_delay=T), 0.1)
    np.testing.assert_allclose(sampled_response(Pd, u, 0.1),
                               fine_reference(G2, T, 0.1, 100, u),
                               atol=1e-12)
    P = wc.ss(G2, input_delay=[0.05, 0.13], output_delay=[0.02, 0.31])
    Tio = [[0.07, 0.15], [0.36, 0.44]]
    np.testing.assert_allclose(sampled_response(wc.c2d(P, 0.1), u, 0.1),
                               fine_reference(G2, Tio, 0.1, 100, u),
                               atol=1e-12)


def test_fraction_adds_one_state_per_channel():
    P = wc.tf(10, [1, 3, 10], input_delay=0.25)
    assert wc.c2d(P, 0.1).nstates == 3              # x, and u[k-3]
    assert wc.c2d(wc.tf(10, [1, 3, 10], input_delay=0.2), 0.1).nstates == 2


# ---------------------------------------------------------------------------
# ControlSystems.jl's c2d tests (internal delays, whole samples)
# ---------------------------------------------------------------------------

JW = np.array([0.5, 1.0, 1.5, 2.0])


@pytest.mark.parametrize("make,want", [
    (lambda: wc.feedback(ct.ss(0, 1, 1, 0), wc.delay(1.5)),
     lambda z: 0.5 / ((z - 1) + 0.5 * z ** -3)),
    (lambda: wc.feedback(wc.delay(1.5), wc.delay(1.0)),
     lambda z: z ** -3 / (1 + z ** -5)),
    (lambda: wc.feedback(0.5, wc.delay(1.5)),
     lambda z: 0.5 / (1 + 0.5 * z ** -3)),
])
def test_controlsystems_jl_cases(make, want):
    z = np.exp(1j * JW * 0.5)
    np.testing.assert_allclose(wc.c2d(make(), 0.5)(z), want(z), rtol=1e-12)


@pytest.mark.parametrize("tau", [0.5, 0.05])
def test_internal_delay_is_first_order_in_Ts(tau):
    # the documented approximation: an internal channel is held between
    # samples, an O(Ts) error that halves with Ts (tau = 0.05: below the
    # sampling times, the channel folded into the core)
    L = wc.feedback(ct.tf(1, [1, 1]), wc.delay(tau))
    assert channel_kinds(L._blocks()) == ["internal"]
    errs = []
    for Ts in [0.1, 0.05, 0.025]:
        k = np.arange(int(round(4.0 / Ts)) + 1)
        yd = wc.step_response(wc.c2d(L, Ts), k * Ts).outputs.reshape(-1)
        yc = wc.step_response(L, k * Ts, rtol=1e-10,
                              atol=1e-12).outputs.reshape(-1)
        errs.append(float(np.max(np.abs(yd - yc))))
    order = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((order > 0.9) & (order < 1.1)), (errs, order)


# ---------------------------------------------------------------------------
# first-order hold
# ---------------------------------------------------------------------------

def fine_foh_reference(Gc, tau, Ts, m, u):
    """Samples of G(s) e^{-s tau} for the linear interpolation of the
    samples u, by python-control alone: G sampled with its first-order
    hold every Ts/m (tau a whole number of those steps), driven by the
    interpolated input, read every m-th step."""
    h = Ts / m
    K = u.shape[1]
    tf_ = np.arange((K - 1) * m + 1) * h
    uf = np.interp(tf_, np.arange(K) * Ts, u[0])
    d = int(round(tau / h))
    assert abs(d * h - tau) < 1e-12
    g = ct.sample_system(ct.ss(Gc), h, "foh")
    uf = np.concatenate([np.zeros(d), uf])[:tf_.size]
    return ct.forced_response(g, U=uf).outputs.reshape(-1)[::m]


@pytest.mark.parametrize("Gc,tau", [(G, 0.25), (G, 0.04),
                                    (ct.tf([1, 2], [1, 3]), 0.27)])
def test_foh_fractional_input_delay_exact(Gc, tau):
    P = wc.tf(Gc.num[0][0], Gc.den[0][0], input_delay=tau)
    Pd = wc.c2d(P, 0.1, "foh")
    u = np.random.default_rng(4).standard_normal((1, 40))
    u[0, 0] = 0.0
    yd = sampled_response(Pd, u, 0.1).reshape(-1)
    np.testing.assert_allclose(yd, fine_foh_reference(Gc, tau, 0.1, 100, u),
                               atol=1e-12)


def test_foh_with_whole_sample_output_delay_and_chains():
    u = np.random.default_rng(6).standard_normal((1, 40))
    u[0, 0] = 0.0
    # (a SISO fractional output delay is moved to the input, exactly)
    for P, tau in ((wc.tf(10, [1, 3, 10], input_delay=0.25,
                          output_delay=0.2), 0.45),
                   (G * wc.delay(0.13) * wc.delay(0.2), 0.33),
                   (wc.tf(10, [1, 3, 10], output_delay=0.25), 0.25),
                   (wc.delay(0.13) * G * wc.delay(0.21), 0.34)):
        yd = sampled_response(wc.c2d(P, 0.1, "foh"), u, 0.1).reshape(-1)
        np.testing.assert_allclose(
            yd, fine_foh_reference(G, tau, 0.1, 100, u), atol=1e-12)


def test_foh_internal_delay_is_second_order_in_Ts():
    # the internal channel's signal interpolated linearly between samples
    L = wc.feedback(ct.tf(1, [1, 1]), wc.delay(0.55))
    errs = []
    for Ts in [0.1, 0.05, 0.025]:
        t = np.arange(int(round(4.0 / Ts)) + 1) * Ts
        u = t[None, :]                 # a ramp: what the hold reproduces
        yd = wc.forced_response(wc.c2d(L, Ts, "foh"), t, u).outputs
        yc = wc.forced_response(L, t, u, rtol=1e-10, atol=1e-12).outputs
        errs.append(float(np.max(np.abs(np.ravel(yd) - np.ravel(yc)))))
    order = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((order > 1.9) & (order < 2.1)), (errs, order)


# ---------------------------------------------------------------------------
# other methods, Thiran sections
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("method", ["foh", "tustin", "matched", "euler",
                                    "backward_diff"])
def test_methods_keep_whole_sample_delays(method):
    P = wc.tf(10, [1, 3, 10], input_delay=0.2)
    pc = "bilinear" if method == "tustin" else method
    Gd = ct.sample_system(G, 0.1, pc)
    np.testing.assert_allclose(wc.c2d(P, 0.1, method)(ZZ),
                               Gd(ZZ) * ZZ ** -2, rtol=1e-11)


def test_gbt_and_prewarp_are_python_controls():
    P = wc.tf(10, [1, 3, 10], output_delay=0.3)
    np.testing.assert_allclose(
        wc.c2d(P, 0.1, "gbt", alpha=0.3)(ZZ),
        ct.sample_system(G, 0.1, "gbt", alpha=0.3)(ZZ) * ZZ ** -3,
        rtol=1e-11)
    np.testing.assert_allclose(
        wc.c2d(P, 0.1, "tustin", prewarp_frequency=3.0)(ZZ),
        ct.sample_system(G, 0.1, "bilinear", prewarp_frequency=3.0)(ZZ)
        * ZZ ** -3, rtol=1e-11)


def test_thiran_sections():
    P = wc.tf(10, [1, 3, 10], input_delay=0.25)
    Gd = ct.sample_system(G, 0.1)
    Pd = wc.c2d(P, 0.1, fractional="thiran")
    np.testing.assert_allclose(Pd(ZZ), Gd(ZZ) * wc.thiran(0.25, 0.1)(ZZ),
                               rtol=1e-11)
    Pt = wc.c2d(P, 0.1, "tustin", fractional="thiran", thiran_order=1)
    np.testing.assert_allclose(
        Pt(ZZ), ct.sample_system(G, 0.1, "bilinear")(ZZ)
        * wc.thiran(0.25, 0.1, 1)(ZZ), rtol=1e-11)
    # matched, fractional: G matched times the Thiran section
    Pm = wc.c2d(P, 0.1, "matched", fractional="thiran")
    np.testing.assert_allclose(
        Pm(ZZ), ct.sample_system(G, 0.1, "matched")(ZZ)
        * wc.thiran(0.25, 0.1)(ZZ), rtol=1e-11)


# ---------------------------------------------------------------------------
# python-control's entry points and delay-free systems
# ---------------------------------------------------------------------------

def test_python_control_entry_points_sample_delayed_systems():
    P = wc.tf(10, [1, 3, 10], input_delay=0.25)
    for Pd in (ct.c2d(P, 0.1), ct.sample_system(P, 0.1), P.sample(0.1)):
        assert isinstance(Pd, wc.LinearDelaySystem)
        np.testing.assert_allclose(Pd(ZZ), wc.c2d(P, 0.1)(ZZ), rtol=1e-14)
    Pt = ct.sample_system(P, 0.1, "tustin", fractional="thiran")
    np.testing.assert_allclose(
        Pt(ZZ), wc.c2d(P, 0.1, "tustin", fractional="thiran")(ZZ),
        rtol=1e-14)


@pytest.mark.parametrize("method", ["zoh", "foh", "tustin", "euler",
                                    "backward_diff"])
def test_delay_free_is_python_control(method):
    S = ct.ss([[-1, 2], [0, -3]], [[1], [1]], [[1, 0]], [[0.5]])
    a = wc.c2d(S, 0.2, method)
    b = ct.sample_system(S, 0.2, "bilinear" if method == "tustin"
                         else method)
    for X in "ABCD":
        np.testing.assert_array_equal(getattr(a, X), getattr(b, X))
    assert a.dt == b.dt == 0.2


def test_delay_free_matched_is_python_controls_tf():
    a = wc.c2d(G, 0.1, "matched")
    b = ct.sample_system(G, 0.1, "matched")
    np.testing.assert_allclose(a(ZZ), b(ZZ), rtol=1e-14)
    a = wc.c2d(ct.ss(G), 0.1, "matched")
    np.testing.assert_allclose(a(ZZ), b(ZZ), rtol=1e-12)


def test_names_and_no_mutation():
    P = wc.tf(10, [1, 3, 10], input_delay=0.25, inputs="u", outputs="y",
              name="plant")
    core = P.core
    A0 = np.array(core.A)
    Pd = wc.c2d(P, 0.1)
    assert Pd.name == "plant$sampled"
    assert Pd.input_labels == ["u"] and Pd.output_labels == ["y"]
    assert wc.c2d(P, 0.1, name="Pd").name == "Pd"
    assert wc.c2d(P, 0.1, outputs=["q"]).output_labels == ["q"]
    assert P.isctime() and P.delays.tolist() == [0.25]
    np.testing.assert_array_equal(P.core.A, A0)


# ---------------------------------------------------------------------------
# error paths
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("Ts,err", [(0, ValueError), (-0.1, ValueError),
                                    (np.nan, ValueError),
                                    (np.inf, ValueError),
                                    ("0.1", TypeError), (True, TypeError)])
def test_bad_Ts(Ts, err):
    P = wc.tf(1, [1, 1], input_delay=0.2)
    with pytest.raises(err, match="Ts"):
        wc.c2d(P, Ts)
    with pytest.raises(err, match="Ts"):
        wc.c2d(G, Ts)


def test_bad_arguments():
    P = wc.tf(1, [1, 1], input_delay=0.25)
    with pytest.raises(ValueError, match="unknown method 'impulse'"):
        wc.c2d(P, 0.1, "impulse")
    with pytest.raises(ValueError, match="fractional must be"):
        wc.c2d(P, 0.1, fractional="round")
    with pytest.raises(ValueError, match="thiran_order is the order"):
        wc.c2d(P, 0.1, thiran_order=2)
    with pytest.raises(ValueError, match="thiran_order must be a positive"):
        wc.c2d(P, 0.1, fractional="thiran", thiran_order=0)
    with pytest.raises(ValueError, match="alpha"):
        wc.c2d(P, 0.1, alpha=0.5)
    with pytest.raises(ValueError, match="prewarp_frequency"):
        wc.c2d(P, 0.1, prewarp_frequency=1.0)
    # (an error of the system's constructor before)
    with pytest.raises(ValueError, match="Ts = 1e.300 s overflows"):
        wc.c2d(P, 1e300)
    for bad in (-1.0, 0.0, np.nan):     # was used as given
        with pytest.raises(ValueError, match=r"prewarp_frequency \(rad/s.*"
                           "finite and > 0"):
            wc.c2d(P, 0.1, "tustin", prewarp_frequency=bad)
    with pytest.raises(TypeError, match="unexpected keyword"):
        wc.c2d(P, 0.1, order=3)
    with pytest.raises(TypeError, match="unexpected keyword"):
        wc.c2d(G, 0.1, order=3)


def test_fractional_delay_needs_zoh_or_thiran():
    P = wc.tf(1, [1, 1], input_delay=0.25)
    for method in ("tustin", "matched", "euler"):
        with pytest.raises(ValueError, match="fractional='thiran'"):
            wc.c2d(P, 0.1, method)
    G2 = ct.ss([[-1, 0], [0, -2]], np.eye(2), np.eye(2), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="fractional output delay.*MIMO.*"
                       "fractional='thiran'"):
        wc.c2d(wc.ss(G2, output_delay=[0.25, 0.1]), 0.1, "foh")


def test_refusals():
    P = wc.tf(1, [1, 1], dt=0.1, input_delay=2)
    with pytest.raises(ValueError, match="already discrete-time"):
        wc.c2d(P, 0.1)
    with pytest.raises(ValueError, match="not continuous-time"):
        wc.c2d(ct.tf(1, [1, -0.5], 0.1), 0.1)
    loop = wc.feedback(ct.tf(1, [1, 1]), wc.delay(0.5))
    with pytest.raises(ValueError, match="method='matched'.*not e\\^\\(-sT\\)"):
        wc.c2d(loop, 0.1, "matched")
    with pytest.raises(ValueError, match="SISO"):
        wc.c2d(ct.ss([[-1.]], [[1., 1.]], [[1.]], [[0., 0.]]), 0.1,
               "matched")
    nl = ct.nlsys(lambda t, x, u, p: -x ** 3 + u, lambda t, x, u, p: x,
                  inputs=1, outputs=1, states=1, name="cubic")
    with pytest.raises(TypeError, match="linearize"):
        wc.c2d(wc.series(wc.delay(0.3), nl), 0.1)
    with pytest.raises(TypeError, match="delayed system or a python-"):
        wc.c2d(ct.frd([1, 1], [1, 2]), 0.1)
    with pytest.raises(TypeError, match="wavecontrol.c2d"):
        ct.sample_system(wc.series(wc.delay(0.3), nl), 0.1)


def test_python_control_samples_a_plain_delay_block():
    # a DelaySystem with a linear (static) core: sampled, not refused
    D = ct.sample_system(wc.delay(0.25), 0.1)
    assert D.dt == 0.1
    np.testing.assert_allclose(D(ZZ), ZZ ** -3, rtol=1e-14)


def test_timed_channels_are_refused():
    law = wc.varying_delay(lambda t: 0.5 + 0.2 * np.sin(t), max_delay=0.7,
                           min_delay=0.3)
    S = ct.ss(-1, 1, 1, 0) * wc.delay(law)
    with pytest.raises(ValueError, match="c2d needs constant delays"):
        wc.c2d(S, 0.1)
    with pytest.raises(ValueError, match="sample_system needs constant"):
        ct.sample_system(S, 0.1)


# ControlSystems.jl's test_discrete.jl: sampled state-space numbers
_AD = [[0.9509478368863918, -0.027970882212682433],
       [0.018647254808454958, 0.9136533272694819]]
CSJL = {
    "C_111": (ct.ss([-5], [2], [3], [0]),
              ([[0.951229424500714]], [[0.019508230199714396]], [[3]],
               [[0]]),
              ([[0.951229424500714]], [[0.01902855227625244]], [[3]],
               [[0.029506188017136226]])),
    "C_212": (ct.ss([[-5, -3], [2, -9]], [[1], [2]], np.eye(2), [[0], [0]]),
              (_AD, [[0.009466805409666932], [0.019219966830212765]],
               np.eye(2), [[0], [0]]),
              (_AD, [[0.008957940478201584], [0.018468989584974498]],
               np.eye(2), [[0.004820885889482196], [0.009738343195298675]])),
    "C_221": (ct.ss([[-5, -3], [2, -9]], [[1, 0], [0, 2]], [[1, 0]],
                    [[0, 0]]),
              (_AD, [[0.009753161420545834, -0.0002863560108789034],
                     [9.54520036263011e-5, 0.019124514826586465]],
               [[1, 0]], [[0, 0]]),
              (_AD, [[0.009511049106772921, -0.0005531086285713394],
                     [0.00018436954285711309, 0.018284620042117387]],
               [[1, 0]], [[0.004917457305816479, -9.657141633428213e-5]])),
}


@pytest.mark.parametrize("key", sorted(CSJL))
def test_controlsystems_jl_sampled_matrices(key):
    S, zoh, foh = CSJL[key]
    zpts = np.exp(1j * np.array([0.5, 5.0, 50.0]) * 0.01)
    Sd = wc.c2d(S, 0.01)
    for X, want in zip("ABCD", zoh):
        np.testing.assert_allclose(getattr(Sd, X), want, rtol=1e-12,
                                   atol=1e-15)
    # FOH: the realisations differ by a change of state; the transfer
    # functions are the same
    ref = ct.ss(*foh, 0.01)
    np.testing.assert_allclose(wc.c2d(S, 0.01, "foh")(zpts), ref(zpts),
                               rtol=1e-10)
    # with two samples of input delay: the same sampled core, times z^-2
    P = wc.ss(S, input_delay=0.02)
    Pd = wc.c2d(P, 0.01)
    np.testing.assert_allclose(Pd.A, zoh[0], rtol=1e-12)
    G = Pd(zpts, squeeze=False)
    R = ct.ss(*zoh, 0.01)(zpts, squeeze=False) * zpts ** -2
    np.testing.assert_allclose(G, R, rtol=1e-11, atol=1e-15)
    np.testing.assert_allclose(wc.c2d(P, 0.01, "foh")(zpts, squeeze=False),
                               ref(zpts, squeeze=False) * zpts ** -2,
                               rtol=1e-10, atol=1e-15)
