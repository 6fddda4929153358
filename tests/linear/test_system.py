"""Tests for wavecontrol.linear.system: LinearDelaySystem and delayss."""

import numpy as np
import pytest
import control as ct

import wavecontrol as wc
from wavecontrol.linear.system import LinearDelaySystem, delayss
from wavecontrol.linear.linearize import linearize, find_operating_point
from dde_models import lti_with_input_delay


def _direct_dde_tf(s, A, B, C, D, terms):
    """(C + sum c e^-st)(sI - A - sum a e^-st)^-1 (B + sum b e^-st)
    + D + sum d e^-st, evaluated directly."""
    n = A.shape[0]
    Aa, Bb, Cc, Dd = A.astype(complex), B.astype(complex), \
        C.astype(complex), D.astype(complex)
    for t in terms:
        e = np.exp(-s * t["delay"])
        Aa = Aa + e * np.asarray(t.get("a", np.zeros_like(A)))
        Bb = Bb + e * np.asarray(t.get("b", np.zeros_like(B)))
        Cc = Cc + e * np.asarray(t.get("c", np.zeros_like(C)))
        Dd = Dd + e * np.asarray(t.get("d", np.zeros_like(D)))
    return Cc @ np.linalg.solve(s * np.eye(n) - Aa, Bb) + Dd


# --------------------------------------------------------------- builders

def test_from_matrices_transfer_matches_lft_formula():
    rng = np.random.default_rng(0)
    n, nu, ny, m = 3, 2, 2, 2
    M = {k: rng.standard_normal(sh) for k, sh in dict(
        A=(n, n), B1=(n, nu), B2=(n, m), C1=(ny, n), C2=(m, n),
        D11=(ny, nu), D12=(ny, m), D21=(m, nu), D22=(m, m)).items()}
    M["D22"] *= 0.2
    tau = np.array([0.3, 0.7])
    sys = LinearDelaySystem.from_matrices(**M, delays=tau, name="g")
    assert (sys.nstates, sys.ninputs, sys.noutputs, sys.nchannels) == \
        (n, nu, ny, m)
    assert sys.is_neutral and isinstance(sys, wc.DelaySystem)
    for s in [0.3j, 1 + 2j, 5j]:
        P = lambda C, D, B: C @ np.linalg.solve(s * np.eye(n) - M["A"], B) + D
        P11, P12 = P(M["C1"], M["D11"], M["B1"]), P(M["C1"], M["D12"],
                                                     M["B2"])
        P21, P22 = P(M["C2"], M["D21"], M["B1"]), P(M["C2"], M["D22"],
                                                     M["B2"])
        G = P11 + P12 @ np.linalg.solve(np.diag(np.exp(s * tau)) - P22, P21)
        np.testing.assert_allclose(sys(s), G, rtol=1e-12, atol=1e-13)
    for name in ["A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22"]:
        np.testing.assert_array_equal(getattr(sys, name), M[name])
    assert "LinearDelaySystem g" in repr(sys) and "neutral" in repr(sys)


def test_constructor_from_core_and_copy_semantics():
    core = ct.ss([[-1.]], [[1., 2.]], [[1.], [3.]], [[0., 0.], [0., 0.]],
                 inputs=["u", "w"], outputs=["y", "z"], name="core")
    sys = LinearDelaySystem(core, [0.5])
    assert sys.ninputs == 1 and sys.noutputs == 1 and sys.nchannels == 1
    assert sys.input_labels == ["u"] and sys.output_labels == ["y"]
    assert core.input_labels == ["u", "w"]        # user's core untouched
    # a LinearICSystem core is kept exact
    ds = lti_with_input_delay()
    lin = linearize(ds, [0.])
    w = np.array([0.1, 1.0, 7.0])
    np.testing.assert_allclose(lin(1j * w), np.exp(-0.25j * w) / (1j * w + 2),
                               rtol=1e-12)


def test_from_lti_input_and_output_delays():
    G = ct.tf([1.], [1., 1., 0.])
    L = LinearDelaySystem.from_lti(G, input_delay=0.5)
    w = np.logspace(-2, 2, 7)
    np.testing.assert_allclose(L(1j * w),
                               np.exp(-0.5j * w) / (1j * w * (1j * w + 1)),
                               rtol=1e-12)
    rng = np.random.default_rng(3)
    G2 = ct.ss(-np.eye(3) + 0.3 * rng.standard_normal((3, 3)),
               rng.standard_normal((3, 2)), rng.standard_normal((2, 3)),
               rng.standard_normal((2, 2)))
    L2 = LinearDelaySystem.from_lti(G2, input_delay=[0.1, 0.0],
                                    output_delay=[0.0, 0.3])
    assert L2.nchannels == 2
    s = 0.7j
    expect = np.diag([1, np.exp(-0.3 * s)]) @ G2(s) @ \
        np.diag([np.exp(-0.1 * s), 1])
    np.testing.assert_allclose(L2(s), expect, rtol=1e-12)
    with pytest.raises(ValueError, match="input_delay"):
        LinearDelaySystem.from_lti(G2, input_delay=[0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="not finite"):
        LinearDelaySystem.from_lti(G, output_delay=np.nan)
    with pytest.raises(TypeError, match="StateSpace or TransferFunction"):
        LinearDelaySystem.from_lti("G")


def test_delayss_dde_form_and_matlab_terms():
    A0 = np.array([[-1., 0.5], [0., -2.]])
    A1 = np.array([[0., 1.], [0., 0.]])
    A2 = np.array([[-0.5, 0.], [0.3, 0.]])
    sys = delayss(A0, delayterms=[(0.4, A1), (1.1, A2)])
    assert sys.nchannels == 2                    # one per used column
    A, h, Ak = sys.to_dde()
    np.testing.assert_array_equal(A, A0)
    np.testing.assert_array_equal(h, [0.4, 1.1])
    np.testing.assert_allclose(Ak[0], A1)
    np.testing.assert_allclose(Ak[1], A2)
    # MATLAB DelayT with state, input, output and feedthrough delays
    B = np.array([[1.], [0.]])
    C = np.array([[1., 1.]])
    D = np.array([[0.5]])
    terms = [dict(delay=0.3, a=A1, b=[[0.], [1.]], c=[[0., 2.]],
                  d=[[0.1]]), dict(delay=0.8, a=A2), dict(delay=0.0,
                                                           a=0.1 * A1)]
    sys2 = delayss(A0, B, C, D, terms)
    for s in [0.2j, 1 + 1j, 4j]:
        np.testing.assert_allclose(
            sys2(s), _direct_dde_tf(s, A0, B, C, D, terms)[0, 0],
            rtol=1e-12)


def test_delayss_errors():
    with pytest.raises(ValueError, match="square"):
        delayss([[1., 2.]])
    with pytest.raises(ValueError, match=r"a has shape"):
        delayss(np.eye(2), delayterms=[(0.5, np.eye(3))])
    with pytest.raises(ValueError, match="not non-negative"):
        delayss(np.eye(2), delayterms=[(-0.5, np.eye(2))])
    with pytest.raises(ValueError, match="not finite"):
        delayss(np.eye(2), delayterms=[(np.inf, np.eye(2))])
    with pytest.raises(ValueError, match="optional keys"):
        delayss(np.eye(1), delayterms=[dict(delay=1., e=[[1.]])])
    with pytest.raises(TypeError, match=r"\(tau, a\)"):
        delayss(np.eye(1), delayterms=[3.0])
    with pytest.raises(ValueError, match="C must have 2 columns"):
        delayss(np.eye(2), C=np.eye(3))
    with pytest.raises(ValueError, match="integer number of samples"):
        delayss(np.eye(1) * 0.5, delayterms=[(1.5, [[0.1]])], dt=1)


def test_from_matrices_errors():
    with pytest.raises(ValueError, match="A must be a square"):
        LinearDelaySystem.from_matrices([[1., 2.]], None, [[1.]], None,
                                        [[1.]], delays=[1.])
    with pytest.raises(ValueError, match=r"B2 has shape .*one column per"):
        LinearDelaySystem.from_matrices(np.eye(2), None, np.ones((2, 2)),
                                        None, np.ones((1, 2)), delays=[1.])
    with pytest.raises(ValueError, match=r"C2 has shape .*one row per"):
        LinearDelaySystem.from_matrices(np.eye(2), None, np.ones((2, 1)),
                                        None, np.ones((2, 2)), delays=[1.])
    with pytest.raises(ValueError, match="is not positive"):
        LinearDelaySystem.from_matrices(np.eye(1), None, [[1.]], None,
                                        [[1.]], delays=[-1.])
    with pytest.raises(ValueError, match="finite"):
        LinearDelaySystem.from_matrices(np.eye(1), None, [[1.]], None,
                                        [[1.]], delays=[np.nan])
    with pytest.raises(ValueError, match="NaN or inf"):
        LinearDelaySystem.from_matrices([[np.nan]], None, [[1.]], None,
                                        [[1.]], delays=[1.])
    with pytest.raises(ValueError, match="integer number of samples"):
        LinearDelaySystem.from_matrices(np.eye(1), None, [[1.]], None,
                                        [[1.]], delays=[1.5], dt=0.1)
    with pytest.raises(TypeError, match="core must be a control.StateSpace"):
        LinearDelaySystem(ct.nlsys(lambda t, x, u, p: -x, None, states=1,
                                   inputs=1, outputs=1), [1.])
    with pytest.raises(ValueError, match="2 delays were given"):
        LinearDelaySystem(ct.ss([[-1.]], [[1.]], [[1.]], [[0.]]), [1., 2.])
    with pytest.raises(TypeError, match="unexpected keyword"):
        LinearDelaySystem(ct.ss([[-1.]], [[1.]], [[1.]], [[0.]]), [1.],
                          dt=3)
    neutral = LinearDelaySystem.from_matrices(
        np.eye(1), None, [[1.]], None, [[1.]], D22=[[0.5]], delays=[1.])
    with pytest.raises(ValueError, match="neutral"):
        neutral.to_dde()


def test_discrete_time_lft():
    # x[k+1] = 0.5 x[k] + 0.3 x[k-2] as delayss with dt = 1
    sys = delayss([[0.5]], delayterms=[(2, [[0.3]])], dt=1)
    assert sys.dt == 1
    z = np.exp(0.4j)
    np.testing.assert_allclose(sys(z), 1 / (z - 0.5 - 0.3 * z ** -2),
                               rtol=1e-12)
    op = find_operating_point(delayss([[0.5]], [[1.]], delayterms=[(
        2, [[0.3]])], dt=1), [0.], [1.0])
    np.testing.assert_allclose(op.states, [1 / 0.2], rtol=1e-9)


def test_delayss_without_delay_channels():
    """An all-zero delay term adds no channel; with an input the result is
    a LinearDelaySystem with no delay channel whose response is that of
    control.ss (reference); without an input it is a clear error."""
    A, B, C = [[-2.]], [[1.]], [[3.]]
    ref = ct.ss(A, B, C, [[0.]])
    w = np.array([0.0, 0.7, 5.0])
    for terms in ([], [(1.0, [[0.]])], [{"delay": 0.4, "b": [[0.]]}]):
        sys = delayss(A, B, C, delayterms=terms)
        assert sys.nchannels == 0
        np.testing.assert_allclose(sys(1j * w), ref(1j * w), rtol=1e-14)
    # a zero term next to a real one: one channel only
    sys = delayss(A, B, C, delayterms=[(1.0, [[0.]]), (0.5, [[-1.]])])
    assert sys.nchannels == 1
    s = 0.3j
    assert sys(s) == pytest.approx(3.0 / (s + 2 + np.exp(-0.5 * s)),
                                   rel=1e-13)
    for terms in ([], [(1.0, [[0.]])], [(0.0, [[-1.]])]):
        with pytest.raises(ValueError, match="no input and no delayed "
                                             "channel"):
            delayss([[-1.]], delayterms=terms)
    with pytest.raises(ValueError, match="no input .* and no delay"):
        LinearDelaySystem.from_matrices([[-1.]], delays=[])


def test_algebra_of_linear_parts_gives_a_linear_delay_system():
    # every part linear: the result is a LinearDelaySystem (its exact
    # transfer function available as sys(s)); a nonlinear part: not
    D = wc.delay(1.0)
    assert isinstance(D, LinearDelaySystem)
    P = ct.tf(2, [5, 1])
    L = P * D
    CL = L.feedback()
    assert isinstance(L, LinearDelaySystem) and isinstance(CL,
                                                         LinearDelaySystem)
    s = np.array([0.3j, 1.0 + 2j])
    Ls = 2 / (5 * s + 1) * np.exp(-s)
    np.testing.assert_allclose(CL(s), Ls / (1 + Ls), rtol=1e-12)
    N = ct.nlsys(lambda t, x, u, p: -x + u, lambda t, x, u, p: x,
                 inputs=1, outputs=1, states=1)
    assert type(D * N) is wc.DelaySystem
