"""Tests for wavecontrol.linear.linearize: linearize and
find_operating_point."""

import numpy as np
import pytest
import control as ct

import wavecontrol as wc
from wavecontrol.linear.system import LinearDelaySystem
from wavecontrol.linear.linearize import linearize, find_operating_point
from dde_models import cubic_delay_system


def test_linearize_nonlinear_delay_system_at_operating_point():
    sys = cubic_delay_system()
    op = find_operating_point(sys, [1.0], [1.0])
    x = op.states[0]
    # steady state: -x^3 + 1 + 0.5 sin x = 0 (independent check by brentq)
    from scipy.optimize import brentq
    xs = brentq(lambda v: -v ** 3 + 1 + 0.5 * np.sin(v), 0, 2)
    assert abs(x - xs) < 1e-10
    lin = linearize(sys, op)                     # an OperatingPoint
    assert isinstance(lin, LinearDelaySystem)
    np.testing.assert_allclose(lin.A, [[-3 * xs ** 2]], rtol=1e-5)
    np.testing.assert_allclose(lin.B1, [[1.]], rtol=1e-6)
    np.testing.assert_allclose(lin.B2, [[0.5]], rtol=1e-6)
    np.testing.assert_allclose(lin.C2, [[np.cos(xs)]], rtol=1e-5)
    np.testing.assert_array_equal(lin.delays, [0.3])
    lin2 = linearize(sys, op.states, op.inputs)
    np.testing.assert_allclose(lin2.A, lin.A)
    assert lin.name.endswith("$linearized")


def test_linearize_solves_channel_loop_d22():
    """z = 0.5 w + x^2 with w = z at steady state: w = 2 x^2."""
    core = ct.nlsys(lambda t, x, u, p: -x + u[1] * x,
                    lambda t, x, u, p: np.array([x[0],
                                                 0.5 * u[1] + x[0] ** 2]),
                    inputs=["u", "w"], outputs=["y", "z"], states=1)
    sys = wc.DelaySystem(core, [1.0])
    xe = 0.4
    lin = linearize(sys, [xe])
    we = 2 * xe ** 2
    np.testing.assert_allclose(lin.A, [[-1 + we]], rtol=1e-5)
    np.testing.assert_allclose(lin.B2, [[xe]], rtol=1e-5)
    np.testing.assert_allclose(lin.C2, [[2 * xe]], rtol=1e-5)
    np.testing.assert_allclose(lin.D22, [[0.5]], rtol=1e-5)
    assert lin.is_neutral


def test_linearize_plain_system_is_control_linearize():
    sys = ct.nlsys(lambda t, x, u, p: [-x[0] ** 3 + u[0]],
                   lambda t, x, u, p: x, states=1, inputs=1, outputs=1)
    lin = linearize(sys, [2.0], [8.0])
    ref = ct.linearize(sys, [2.0], [8.0])
    assert isinstance(lin, ct.StateSpace)
    np.testing.assert_allclose(lin.A, ref.A)
    op = ct.find_operating_point(sys, [1.5], [8.0])
    np.testing.assert_allclose(linearize(sys, op).A, [[-12.]], rtol=1e-5)


def test_linearize_errors():
    sys = cubic_delay_system()
    with pytest.raises(ValueError, match="xeq has 2 entries"):
        linearize(sys, [1., 2.])
    with pytest.raises(ValueError, match="ueq has 3 entries"):
        linearize(sys, [1.], [1., 2., 3.])
    with pytest.raises(TypeError, match="unexpected keyword"):
        linearize(sys, [1.], bogus=1)
    with pytest.raises(TypeError, match="DelaySystem or a python-control"):
        linearize(np.eye(2), [1.])
    with pytest.raises(ValueError, match="required"):
        linearize(sys, None)
    from control.nlsys import OperatingPoint
    with pytest.raises(ValueError, match="no states"):
        linearize(sys, OperatingPoint(None, None))


def test_find_operating_point_closes_channels_by_identity():
    # x' = -x + w + u, z = 0.5 w + x: at steady state w = 2x, x' = x + u
    core = ct.ss([[-1.]], [[1., 1.]], [[1.], [1.]], [[0., 0.], [0., 0.5]],
                 inputs=["u", "w"], outputs=["y", "z"])
    sys = LinearDelaySystem(core, [0.7])
    op = find_operating_point(sys, [0.3], [2.0], return_outputs=True)
    np.testing.assert_allclose(op.states, [-2.0], atol=1e-10)
    np.testing.assert_allclose(op.outputs, [-2.0], atol=1e-10)
    xe, ue, ye = op                                # unpacks like control's
    # fixed output, free input
    op2 = find_operating_point(sys, [0.], [0.], y0=[3.0], iu=[])
    np.testing.assert_allclose(op2.inputs, [-3.0], atol=1e-9)
    # the paper's two-mass example: equilibrium at the origin
    from models import two_mass_pd
    pd = two_mass_pd(5.0)
    op3 = find_operating_point(pd, [0.1, -0.2, 0.3, 0.05])
    np.testing.assert_allclose(op3.states, 0, atol=1e-9)
    # plain system
    plain = ct.nlsys(lambda t, x, u, p: -x + u, None, states=1, inputs=1,
                     outputs=1)
    np.testing.assert_allclose(find_operating_point(plain, 0., 2.).states,
                               [2.0])
    with pytest.raises(TypeError, match="unrecognized keyword"):
        find_operating_point(sys, [0.], [0.], bogus=3)
    with pytest.raises(TypeError, match="DelaySystem or a python-control"):
        find_operating_point([1, 2], [0.])


# ------------------------------------ lossless reflecting channel (singular)

def _tau_coupled(b=0.5, w=np.sqrt(5), k=0.2, T12=0.3, T21=0.4):
    from wavecontrol.waves.channels import couple, wave_channel
    from wavecontrol.paper.tau_form import node
    G = np.diag([0.0, 1.0])
    ch = wave_channel("tau", G, G, k, k, T12, T21)
    return couple(node("m1", b, w, True), node("m2", b, w, False), ch)


def test_find_operating_point_lossless_reflecting_channel():
    """'tau' wave channel between two mass nodes, force Fe = 1 on node 1.
    Closed form (as tests/waves): y1 = y2, k21 tau21 + k12 tau12 = -y1,
    -w x1 + Fe/w + tau21 = 0, -w x2 + tau12 = 0, y_i = b x_i / w."""
    b, w, k, Fe = 0.5, np.sqrt(5), 0.2, 1.0
    sys = _tau_coupled(b, w, k)
    M = np.array([[-w, 0, 1, 0], [0, -w, 0, 1], [b / w, -b / w, 0, 0],
                  [b / w, 0, k, k]])
    x1, x2, t21, t12 = np.linalg.solve(M, [-Fe / w, 0, 0, 0])
    ref = np.array([x1, b * x1 / w, x2, b * x2 / w])
    # the channel equations alone are singular: a clear error, not a
    # generic solver message
    with pytest.raises(ValueError, match="singular.*lossless reflecting"):
        linearize(sys, [0.0, 1.0, 0.0, 0.0], [Fe])     # y1 != y2
    op = find_operating_point(sys, np.zeros(4), [Fe])
    np.testing.assert_allclose(op.states, ref, rtol=1e-10, atol=1e-12)
    assert op.channel_values.shape == (sys.nchannels,)
    # the channel values solve w = g(x, u, w) at that state
    uw = np.concatenate([[Fe], op.channel_values])
    z = np.asarray(sys.core.output(0, op.states, uw)).reshape(-1)
    np.testing.assert_allclose(z[-sys.nchannels:], op.channel_values,
                               atol=1e-12)
    # the forces: tau21, tau12 are outputs of the coupled system
    i21, i12 = (sys.output_labels.index(s) for s in ("tau21[1]",
                                                      "tau12[1]"))
    np.testing.assert_allclose(z[[i21, i12]], [t21, t12], rtol=1e-10)
    # linearise there: from the operating point, or with weq= given
    lin = linearize(sys, op)
    lin2 = linearize(sys, op.states, op.inputs, weq=op.channel_values)
    np.testing.assert_allclose(lin.A, lin2.A, atol=1e-12)
    # the nodes are linear: x' = A x + B1 u + B2 w vanishes at the point
    np.testing.assert_allclose(lin.A @ op.states + lin.B1 @ [Fe]
                               + lin.B2 @ op.channel_values, 0, atol=1e-9)
    # a guess of the channel values starts the joint search directly
    op2 = find_operating_point(sys, np.zeros(4), [Fe],
                               channel_values=np.zeros(sys.nchannels))
    np.testing.assert_allclose(op2.states, ref, rtol=1e-10, atol=1e-12)


def test_channel_value_argument_errors():
    sys = _tau_coupled()
    with pytest.raises(ValueError, match="channel_values has 1 entries"):
        find_operating_point(sys, np.zeros(4), [1.0], channel_values=[0.])
    with pytest.raises(ValueError, match="weq .* has 1 entries"):
        linearize(sys, np.zeros(4), [1.0], weq=[0.])
    plain = ct.ss([[-1.]], [[1.]], [[1.]], [[0.]])
    with pytest.raises(ValueError, match="without delay channels"):
        find_operating_point(plain, [0.], [0.], channel_values=[0.])
    with pytest.raises(ValueError, match="without delay channels"):
        linearize(plain, [0.], [0.], weq=[0.])


@pytest.mark.parametrize("xeq,exc,match", [
    ([np.nan, 0.0], ValueError, "xeq must be finite"),
    ([np.inf, 0.0], ValueError, "xeq must be finite"),
    (["a", 0.0], TypeError, "xeq must be real numbers"),
    ([1j, 0.0], TypeError, "xeq must be real"),
])
def test_bad_operating_points_are_named(xeq, exc, match):
    sys = wc.delayss([[-1., 0], [0, -1]], delayterms=[(1.0, -np.eye(2))])
    with pytest.raises(exc, match=match):
        wc.linearize(sys, xeq)
