"""The shared stepping loop's mechanics: the implicit method's Jacobian and
solves, stiffness detection and the switch of method='auto', long-run
warnings, progress bars, and the argument errors of the new options."""

import warnings

import control as ct
import numpy as np
import pytest
import scipy.sparse as sp

import wavecontrol as wc
from dde_references import method_of_steps_two_delays
from wavecontrol.sim.control import StepController
from wavecontrol.sim.jacobian import CoreJacobian, Factorised
from wavecontrol.sim.radau import RadauIIA5


def stiff_loop(tau=0.1):
    """PI control of 1/(s + 1) behind a 1e-4 s actuator and a delay."""
    s = ct.tf("s")
    C = 2 + 0.5 / s
    L = C * ct.tf(1, [1e-4, 1]) * ct.tf(1, [1, 1]) * wc.delay(tau)
    return wc.feedback(L, 1)


def test_radau_coefficients_are_the_collocation_method():
    m = RadauIIA5
    # stiffly accurate: the last row of A is the weights, which integrate
    # polynomials up to degree 2 s - 2 = 4 exactly on [0, 1]
    b = m.A[-1]
    for k in range(5):
        assert abs(b @ m.C ** k - 1 / (k + 1)) < 1e-14
    # T diagonalises A^-1 into the real and the complex eigenvalue
    Lam = m.TI @ np.linalg.inv(m.A) @ m.T
    expect = np.array([[m.MU_REAL, 0, 0],
                       [0, m.MU_COMPLEX.real, -m.MU_COMPLEX.imag],
                       [0, m.MU_COMPLEX.imag, m.MU_COMPLEX.real]])
    assert np.allclose(Lam, expect, atol=1e-12)
    # the real eigenvalue of A^-1 for 3-stage Radau IIA: 3 + 3^(2/3) - 3^(1/3)
    assert abs(m.MU_REAL - (3 + 3 ** (2 / 3) - 3 ** (1 / 3))) < 1e-12
    # the dense output reproduces the stages: Q = Z^T P at theta = c
    Z = np.random.default_rng(0).standard_normal((3, 2))
    Q = Z.T @ m.P
    for i, c in enumerate(m.C):
        assert np.allclose(Q @ np.array([c, c * c, c ** 3]), Z[i])


def test_block_differences_equal_dense_differences():
    rng = np.random.default_rng(1)
    blocks = np.repeat(np.arange(70), 3)          # 210 states: sparse path
    nx = blocks.size
    M = sp.block_diag([rng.standard_normal((3, 3)) for _ in range(70)],
                      format="csr")

    def f(t, x, u, w):
        return M @ x + np.sin(x) + w.sum()
    x = rng.standard_normal(nx)
    Jb = CoreJacobian(f, nx, blocks=blocks)(0.0, x, np.empty(0), np.ones(2))
    Jd = CoreJacobian(f, nx)(0.0, x, np.empty(0), np.ones(2))
    exact = M.toarray() + np.diag(np.cos(x))
    assert sp.issparse(Jb)
    assert np.max(np.abs(Jb.toarray() - exact)) < 1e-6
    assert np.max(np.abs(Jd - exact)) < 1e-6
    # the block version took 3 + 1 evaluations, the dense one nx + 1
    jb = CoreJacobian(f, nx, blocks=blocks)
    jb(0.0, x, np.empty(0), np.ones(2))
    assert jb.nfev == 4


@pytest.mark.parametrize("mu", [3.6, 2.7 - 3.05j])
def test_sparse_and_dense_solves_agree(mu):
    rng = np.random.default_rng(2)
    J = sp.random(300, 300, density=0.01, random_state=3, format="csr") - \
        sp.identity(300) * 2
    b = rng.standard_normal(300)
    xs = Factorised(J, mu).solve(b.astype(complex) if isinstance(mu, complex)
                                 else b)
    M = mu * np.eye(300) - J.toarray()
    assert np.max(np.abs(M @ xs - b)) < 1e-10


def test_auto_switches_to_radau_on_stiffness_and_matches_it():
    T = np.linspace(0, 5, 101)
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # auto switches silently
        ra = wc.simulate(stiff_loop(), T, inputs=1.0)
    assert ra.success and "radau5 from t =" in ra.message
    rr = wc.simulate(stiff_loop(), T, inputs=1.0, method="radau5")
    ref = wc.simulate(stiff_loop(), T, inputs=1.0, method="radau5",
                      rtol=1e-10, atol=1e-12)
    assert np.max(np.abs(ra.outputs - ref.outputs)) < 1e-5
    assert np.max(np.abs(rr.outputs - ref.outputs)) < 1e-5


@pytest.mark.slow
def test_explicit_method_warns_once_on_a_stiff_loop_and_stays_accurate():
    T = np.linspace(0, 2, 41)
    with pytest.warns(wc.StiffnessWarning, match="method='radau5'") as rec:
        r = wc.simulate(stiff_loop(), T, inputs=1.0, method="dopri5")
    assert len([w for w in rec if w.category is wc.StiffnessWarning]) == 1
    ref = wc.simulate(stiff_loop(), T, inputs=1.0, method="radau5",
                      rtol=1e-10, atol=1e-12)
    assert np.max(np.abs(r.outputs - ref.outputs)) < 1e-5


def test_user_jacobian_is_used_and_checked():
    # x' = -1000 (x - cos t) + 0.5 w, w = x(t - 0.05): a stiff scalar DDE
    calls = []

    def jac(t, x, u, w):
        calls.append(t)
        return np.array([[-1000.0]])
    core = ct.nlsys(lambda t, x, u, p: -1000 * (x - np.cos(t)) + 0.5 * u,
                    lambda t, x, u, p: x, inputs=1, outputs=1, states=1)
    sys = wc.DelaySystem(core, [0.05])
    T = np.linspace(0, 3, 31)
    r = wc.simulate(sys, T, method="radau5", jacobian=jac)
    rd = wc.simulate(sys, T, method="radau5")          # differences
    assert calls and r.success
    assert np.max(np.abs(r.states - rd.states)) < 1e-6
    with pytest.raises(ValueError, match=r"jacobian returned an array of "
                       r"shape \(2, 2\).*\(1, 1\)"):
        wc.simulate(sys, T, method="radau5",
                    jacobian=lambda t, x, u, w: np.eye(2))
    with pytest.raises(ValueError, match="non-finite"):
        wc.simulate(sys, T, method="radau5",
                    jacobian=lambda t, x, u, w: np.array([[np.nan]]))


@pytest.mark.parametrize("kw,err,match", [
    (dict(method="rk4"), ValueError, "'auto', 'dopri5', 'radau5'"),
    (dict(method="radau5", jacobian=np.eye(1)), TypeError, "callable"),
    (dict(method="dopri5", jacobian=lambda t, x, u, w: np.eye(1)),
     ValueError, "implicit method only"),
    (dict(progress="yes"), TypeError, "progress must be True or False"),
])
def test_new_options_reject_bad_values(kw, err, match):
    sys = wc.DelaySystem(ct.nlsys(lambda t, x, u, p: -u, lambda t, x, u, p: x,
                                  inputs=1, outputs=1, states=1), [1.0])
    with pytest.raises(err, match=match):
        wc.simulate(sys, [0, 1], **kw)


def test_long_run_warns_naming_the_limit():
    sys = wc.DelaySystem(ct.nlsys(lambda t, x, u, p: -u, lambda t, x, u, p: x,
                                  inputs=1, outputs=1, states=1), [1.0])
    with pytest.warns(wc.LongRunWarning, match="max_step limits every step"
                      ".*stop at max_steps = 100"):
        r = wc.simulate(sys, [0, 1], max_step=1e-4, max_steps=100)
    assert not r.success and "max_steps" in r.message
    # a neutral loop with a tiny delay keeps its steps within it
    core = ct.ss([[-1.0]], [[1.0, 0.0]], [[1.0], [1.0]], [[0, 0], [0, 0.5]])
    neutral = wc.DelaySystem(core, [1e-6])
    with pytest.warns(wc.LongRunWarning, match="smallest delay.*neutral"):
        wc.simulate(neutral, [0, 1], inputs=1.0, max_steps=10)


def test_progress_bar_reaches_the_end(capsys):
    sys = wc.DelaySystem(ct.nlsys(lambda t, x, u, p: -u, lambda t, x, u, p: x,
                                  inputs=1, outputs=1, states=1), [1.0])
    r0 = wc.simulate(sys, np.linspace(0, 5, 11), history=1.0)
    r1 = wc.simulate(sys, np.linspace(0, 5, 11), history=1.0, progress=True)
    err = capsys.readouterr().err
    assert "simulate" in err and "100%" in err
    np.testing.assert_array_equal(r0.states, r1.states)


def test_fixed_steps_longer_than_the_delay():
    # x' = -x(t - 0.01), x = 1 before 0: fixed steps 0.05 > tau; exact
    # solution by the method of steps at t = 0.5 (n = 51 pieces)
    from math import fsum, lgamma, exp, log
    tau, t = 0.01, 0.5
    n = int(np.floor(t / tau)) + 1
    exact = fsum((-1) ** k * exp(k * log(t - (k - 1) * tau) - lgamma(k + 1))
                 for k in range(n + 1) if t - (k - 1) * tau > 0)
    sys = wc.DelaySystem(ct.nlsys(lambda t, x, u, p: -u, lambda t, x, u, p: x,
                                  inputs=1, outputs=1, states=1), [tau])
    for method in ("dopri5", "radau5"):
        r = wc.simulate(sys, [0, t], history=1.0, fixed_step=0.05,
                        method=method, rtol=1e-12, atol=1e-14)
        assert r.success
        assert abs(r.states[0, -1] - exact) < 1e-7


@pytest.mark.slow
def test_stiff_network_block_jacobian_and_sparse_lu():
    # 120 nodes with a fast actuator each (x' = a, a' = -1e4 (a - u)), ring
    # coupling through delays in [0.05, 0.2]: 240 states, so radau5 takes
    # the block-diagonal Jacobian by differences over all nodes at once and
    # factorises with a sparse LU; reference: dopri5 at a tight tolerance
    # (stability-limited steps, a different method)
    k = 1e4
    node = ct.nlsys(lambda t, x, u, p: np.array([x[1], -k * (x[1] - u[0])]),
                    lambda t, x, u, p: x[:1], inputs=1, outputs=1, states=2,
                    name="node")
    n = 120
    net = wc.Network([(i, (i + 1) % n) for i in range(n)], node,
                     delays=("uniform", 0.05, 0.2, 1))
    sys = net.system()
    assert sys.state_blocks is not None
    x0 = np.zeros(2 * n)
    x0[::2] = np.random.default_rng(0).uniform(-1, 1, n)
    T = np.linspace(0, 1, 21)
    rr = net.simulate(T, x0, method="radau5")
    with pytest.warns(wc.StiffnessWarning):
        ref = net.simulate(T, x0, method="dopri5", rtol=1e-9, atol=1e-12)
    assert rr.success and ref.success
    assert np.max(np.abs(rr.outputs - ref.outputs)) < 1e-5


def test_user_jacobian_wins_over_the_linear_cores_own():
    # a linear core has its exact Jacobian; one given by the user is still
    # the one used (called), and the result is the same
    calls = []
    P = ct.ss([[-1e3, 1.0], [0.0, -1.0]], [[0.0], [1.0]], [[1.0, 0.0]], 0)
    sys = wc.feedback(P * wc.delay(0.05), 1)
    A = np.asarray(sys.core.A)

    def jac(t, x, u, w):
        calls.append(t)
        return A
    T = np.linspace(0, 2, 21)
    r0 = wc.simulate(sys, T, inputs=1.0, method="radau5")
    r1 = wc.simulate(sys, T, inputs=1.0, method="radau5", jacobian=jac)
    assert calls
    np.testing.assert_allclose(r1.outputs, r0.outputs, rtol=0, atol=1e-12)


def test_a_tentative_piece_ends_where_the_step_lands():
    # a step landing on a breakpoint ends on it exactly, also when t + h
    # rounds elsewhere: the step's tentative piece must end there too, or
    # the next piece could not follow it
    from wavecontrol.sim.delayed import StepReads
    from wavecontrol.sim.history import ChannelHistory
    hist = ChannelHistory(1, 4)
    hist.append(-2.0, 0.1, np.array([[1.0, 0, 0, 0, 0]]))
    reads = StepReads(hist, np.array([0.01]), 0, None, None, neutral=False,
                      Cz=None, atol=1e-9, rtol=1e-6, norm=np.max,
                      fixed=False)
    t, h = 0.1, 0.2
    land = np.nextafter(t + h, 1.0)          # one ulp past t + h
    reads.begin(t, h, np.array([1.0]), True, t_new=land)
    assert reads.inside and hist.t_end == land
    reads.accept(t, land, np.array([[1.0, 0, 0, 0, 0]]), None)
    hist.append(land, 0.5, np.array([[1.0, 0, 0, 0, 0]]))   # contiguous
    assert hist.t_end == 0.5


@pytest.mark.parametrize("method,match", [
    ("dopri5", "delayed values inside the step"),
    ("radau5", "Newton iteration"),
])
def test_a_fixed_step_whose_iteration_fails_stops_naming_it(method, match):
    # fixed steps of 40 delays from a held predictor: the iteration on the
    # step's own delayed values does not settle; a fixed step cannot be
    # shortened, so the run stops with the reason and the time, keeping
    # what it computed (up to t = 0.05, the method-of-steps solution)
    sys = wc.DelaySystem(ct.nlsys(lambda t, x, u, p: -u, lambda t, x, u, p: x,
                                  inputs=1, outputs=1, states=1), [0.01])
    r = wc.simulate(sys, np.linspace(0, 2, 41), history=1.0, fixed_step=0.4,
                    method=method, rtol=1e-12, atol=1e-14)
    assert not r.success
    assert match in r.message and "at t = 0.05" in r.message
    from math import factorial
    tau = 0.01
    exact = [sum((-1) ** k * (t - (k - 1) * tau) ** k / factorial(k)
                 for k in range(int(np.floor(t / tau)) + 2)
                 if t - (k - 1) * tau > 0 or k == 0) for t in r.time]
    assert r.time[-1] == pytest.approx(0.05)
    np.testing.assert_allclose(r.states[0], exact, atol=1e-10)


def test_steps_longer_than_the_delays_stop_failing_their_iteration(
        monkeypatch):
    # x' = -x(t - 1) + 0.5 sin x(t - 2) decays: the error control asks for
    # steps of 5 to 10 delays, where the iteration on the step's own
    # delayed values fails at about twice the length it converges at; the
    # step control grew back into the failure every other step (8 failures
    # on [0, 120]) before the failed length bounded its proposals
    lengths = []
    failed = StepController.iteration_failed

    def counted(self):
        lengths.append(self.h)
        failed(self)
    monkeypatch.setattr(StepController, "iteration_failed", counted)
    core = ct.nlsys(lambda t, x, u, p: -u[0:1] + 0.5 * np.sin(u[1:2]),
                    lambda t, x, u, p: np.r_[x, x, x], inputs=2, outputs=3,
                    states=1)
    T = np.linspace(0, 120, 1201)
    r = wc.simulate(wc.DelaySystem(core, [1.0, 2.0]), T, history=1.0,
                    rtol=1e-6, atol=1e-9)
    assert r.success
    ref = method_of_steps_two_delays(
        lambda t, x, a, b: -a + 0.5 * np.sin(b), 1.0, 1.0, T)
    err = np.abs(r.states[0] - ref)
    assert np.max(err) < 1e-5 and np.max(err[T > 50]) < 1e-7
    assert 1 <= len(lengths) <= 3, lengths
