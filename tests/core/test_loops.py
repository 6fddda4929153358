"""Diagrams python-control alone cannot build: autonomous linear loops,
well-posed algebraic loops through delays, empty connection lists; and
python-control's own builders refusing delayed systems."""

import numpy as np
import pytest
import control as ct
from scipy.special import lambertw

import wavecontrol as wc


def _scalar_loop(a=-1.0, b=-0.5, tau=1.0):
    P = ct.ss([[a]], [[b]], [[1.]], [[0.]], inputs="w", outputs="x",
              name="P")
    D = wc.delay(tau, inputs="x", outputs="w", name="D")
    return P, D


def test_autonomous_linear_loop_builds_simulates_and_analyses():
    # x' = -x - 0.5 x(t - 1): ct.ss plus a delay in a loop, no inputs
    P, D = _scalar_loop()
    sys = wc.interconnect([P, D], outlist="x", outputs="x")
    assert sys.ninputs == 0 and sys.nchannels == 1
    # simulation against the method of steps on [0, 1]: x = -1/2 + 3/2 e^-t
    t = np.linspace(0, 1, 11)
    r = wc.simulate(sys, t, history=1.0, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(r.outputs[0], -0.5 + 1.5 * np.exp(-t),
                               atol=1e-9)
    # the rightmost root: lambda = -1 + W0(-e/2) (Lambert W)
    lam = -1 + lambertw(-0.5 * np.e, 0)
    roots = wc.characteristic_roots(wc.linearize(sys, 0), num=2)
    np.testing.assert_allclose(sorted(np.asarray(roots).imag),
                               sorted([lam.imag, -lam.imag]), atol=1e-10)
    np.testing.assert_allclose(np.asarray(roots).real, lam.real, atol=1e-10)
    # the same diagram with nonlinear blocks gives the same response
    Pn = ct.nlsys(lambda t, x, u, p: -x - 0.5 * u, lambda t, x, u, p: x,
                  inputs="w", outputs="x", states=1, name="P")
    rn = wc.simulate(wc.interconnect([Pn, D], outlist="x", outputs="x"),
                     t, history=1.0, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(r.outputs, rn.outputs, atol=1e-12)


def test_autonomous_static_loop_without_channels():
    # two gains in a loop with no inputs and no delays: x-free, y = 0
    K = ct.ss([], [], [], [[1.0]], inputs="y", outputs="e", name="K")
    K2 = ct.ss([], [], [], [[0.5]], inputs="e", outputs="y", name="K2")
    sys = wc.interconnect([K, K2], inplist=[], outlist="y")
    assert (sys.ninputs, sys.noutputs, sys.nchannels) == (0, 1, 0)


def test_well_posed_algebraic_loop_through_a_delay():
    # ControlSystems.jl: feedback(1, P2 * 0.5 * (1 + delay(2))),
    # P2 = (s + 1)/(s + 2), which has direct feedthrough
    P2 = ct.tf([0.5, 0.5], [1, 2], inputs="e", outputs="p", name="P2")
    D = wc.delay(2.0, inputs="p", outputs="pd", name="D")
    S = ct.summing_junction(inputs=["r", "-p", "-pd"], output="e",
                            name="S")
    sys = wc.interconnect([P2, D, S], inplist="r", outlist="e")
    w = np.array([0.0, 0.3, 1.0, 5.0, 40.0])
    s = 1j * w
    P = 0.5 * (s + 1) / (s + 2)
    G = wc.frequency_response(sys, w).frdata.ravel()
    np.testing.assert_allclose(G, 1 / (1 + P * (1 + np.exp(-2 * s))),
                               rtol=1e-12, atol=1e-14)
    # and in time: a step r = 1, e(0+) = 1/(1 + 0.5) from the loop algebra
    r = wc.simulate(sys, [0, 1e-9, 1.0], inputs=1.0, rtol=1e-10)
    assert r.outputs[0] == pytest.approx(1 / 1.5, abs=1e-8)


def test_ill_posed_algebraic_loop_is_refused_naming_it():
    K = ct.ss([], [], [], [[1.0]], inputs="y", outputs="e", name="K")
    K2 = ct.ss([], [], [], [[1.0]], inputs="e", outputs="y", name="K2")
    D = wc.delay(1.0, inputs="y", outputs="yd", name="D")
    with pytest.raises(ValueError, match=r"ill-posed algebraic loop.*K"):
        wc.interconnect([K, K2, D], inplist=[], outlist="yd")


def test_empty_connection_list_means_no_connections():
    P, D = _scalar_loop()
    sys = wc.interconnect([P, D], connections=[], inplist=["P.w"],
                          outlist=["P.x", "D.w"], check_unused=False)
    assert sys.ninputs == 1 and sys.noutputs == 2
    # nothing connected: x' = -x - 0.5 u, the delay line open
    r = wc.simulate(sys, np.linspace(0, 1, 5), inputs=0.0,
                    initial_state=1.0, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(r.outputs[0], np.exp(-np.linspace(0, 1, 5)),
                               atol=1e-9)


def test_python_control_interconnect_refuses_a_delay_system():
    P, D = _scalar_loop()
    with pytest.raises(TypeError, match="wavecontrol.interconnect"):
        ct.interconnect([P, D], inplist=[], outlist="x")


def test_python_control_nlsys_of_a_delay_system_fails_on_first_use():
    # ct.nlsys takes the system as its update function; python-control
    # gives nothing to hook into before the first evaluation
    _, D = _scalar_loop()
    n = ct.nlsys(D, None, inputs=1, outputs=0, states=1)
    with pytest.raises(TypeError, match="wavecontrol.interconnect"):
        ct.input_output_response(n, [0, 1], 0, initial_state=[0])


def test_delay_system_params_still_readable():
    P, D = _scalar_loop()
    sys = wc.interconnect([P, D], outlist="x", outputs="x")
    assert sys.params == {}
