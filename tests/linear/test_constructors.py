"""MATLAB's ways of writing a delay: s = wc.tf('s') with exp(-T*s), and
tf/ss with input_delay, output_delay and io_delay, against direct
evaluation of the same transfer functions."""

import numpy as np
import pytest
import control as ct

import wavecontrol as wc

S = 1j * np.array([0.0, 0.1, 1.0, 3.0, 20.0])


def test_laplace_variable_and_exp_give_the_exact_delay():
    s = wc.tf("s")
    P = 2 * np.exp(-3 * s) / (5 * s + 1)          # MATLAB: 2*exp(-3*s)/(5*s+1)
    assert isinstance(P, wc.LinearDelaySystem)
    np.testing.assert_allclose(P(S), 2 * np.exp(-3 * S) / (5 * S + 1),
                               rtol=1e-13, atol=1e-15)
    # wc.exp, and the closed loop of the FOPDT plant under PI control
    C = 0.5 + 0.1 / s
    T = (C * P).feedback(1)
    w = S[1:]                                     # C has a pole at 0
    L = (0.5 + 0.1 / w) * 2 * np.exp(-3 * w) / (5 * w + 1)
    np.testing.assert_allclose(T(w), L / (1 + L), rtol=1e-12)
    D = wc.exp(-0.25 * s)
    np.testing.assert_allclose(D(S), np.exp(-0.25 * S), rtol=1e-14)
    assert wc.exp(0 * s)(S[2]) == pytest.approx(1.0)


def test_the_algebra_of_s_stays_a_python_control_transfer_function():
    s = wc.tf("s")
    G = (s + 1) / (s ** 2 + 2 * s + 5)
    assert isinstance(G, ct.TransferFunction)
    ref = ct.tf([1, 1], [1, 2, 5])
    np.testing.assert_allclose(G(S), ref(S), rtol=1e-14)
    np.testing.assert_allclose((1 / s)(S[1:]), 1 / S[1:], rtol=1e-14)
    np.testing.assert_allclose((2 - s)(S), 2 - S, rtol=1e-14)


@pytest.mark.parametrize("bad,match", [
    (lambda s: 2 * s, "prediction"),
    (lambda s: s + 1, "must be -T\\*s"),
    (lambda s: -1 / s, "must be -T\\*s"),
])
def test_exp_of_anything_but_minus_T_s_is_refused(bad, match):
    s = wc.tf("s")
    with pytest.raises(ValueError, match=match):
        np.exp(bad(s))


def test_exp_refuses_non_systems_and_mimo():
    with pytest.raises(TypeError, match="expected -T\\*s"):
        wc.exp(1.0)
    with pytest.raises(ValueError, match="continuous-time Laplace"):
        wc.exp(ct.tf([[[-1, 0]], [[-1, 0]]], [[[1]], [[1]]]))


def test_input_and_output_delays():
    Q = wc.tf(2, [5, 1], input_delay=3, name="Q")
    assert isinstance(Q, wc.LinearDelaySystem) and Q.name == "Q"
    np.testing.assert_allclose(Q(S), 2 * np.exp(-3 * S) / (5 * S + 1),
                               rtol=1e-13)
    A, B, C = [[-1., 0], [0, -2]], [[1., 0], [0, 1]], [[1., 1]]
    G = wc.ss(A, B, C, 0, input_delay=[0.5, 0], output_delay=0.2)
    ref = np.stack([np.exp(-0.2 * S) / (S + 1) * np.exp(-0.5 * S),
                    np.exp(-0.2 * S) / (S + 2)])
    np.testing.assert_allclose(G(S)[0], ref, rtol=1e-13)
    # no delays: the plain python-control objects
    assert type(wc.ss(A, B, C, 0)) is ct.StateSpace
    assert isinstance(wc.tf(1, [1, 1]), ct.TransferFunction)


def test_io_delays_per_pair():
    G = wc.tf([[[1], [2]], [[3], [1, 1]]],
              [[[1, 1], [1, 2]], [[1, 3], [1, 4]]],
              io_delay=[[0.1, 0.2], [0.3, 0.0]], inputs=["a", "b"],
              outputs=["p", "q"], name="G")
    assert (G.input_labels, G.output_labels, G.name) == (["a", "b"],
                                                         ["p", "q"], "G")
    assert G.nchannels == 3                    # the zero delay adds none
    for s in S:
        ref = np.array([[np.exp(-0.1 * s) / (s + 1),
                         2 * np.exp(-0.2 * s) / (s + 2)],
                        [3 * np.exp(-0.3 * s) / (s + 3), (s + 1) / (s + 4)]])
        np.testing.assert_allclose(G(s), ref, rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("kw,exc,match", [
    (dict(input_delay=-1.0), ValueError, "input_delay must be finite and"),
    (dict(output_delay=[1.0, 2.0]), ValueError, "output_delay must be a "
                                               "scalar or have shape"),
    (dict(io_delay=np.nan), ValueError, "io_delay must be finite"),
    (dict(io_delay="1"), TypeError, "io_delay must be real numbers"),
    (dict(input_delay=1j), TypeError, "input_delay must be real"),
])
def test_bad_delays_are_named(kw, exc, match):
    with pytest.raises(exc, match=match):
        wc.tf(1, [1, 1], **kw)


def test_discrete_time_delays_are_sent_to_delay():
    with pytest.raises(ValueError, match="in samples"):
        wc.tf(1, [1, -0.5], 0.1, input_delay=2)
