"""Tests for wavecontrol.contraction.

Every number is checked against an independent reference: numpy eigvalsh of
a matrix built here, a closed-form expression derived by hand (in comments),
or an analytic Jacobian evaluated in the test.
"""

import copy

import numpy as np
import pytest
import control as ct

from wavecontrol.contraction.rates import (
    ContractionResult,
    CouplingMetricResult,
    TauConditionResult,
    contraction_rate,
    coupling_metric_condition,
    pd_coupling_gain,
    tau_form_condition,
)

FD_TOL = 1e-7          # finite-difference Jacobians: error ~1e-10 relative


def lam_max_sym(M):
    return np.linalg.eigvalsh(0.5 * (M + M.T))[-1]


@pytest.fixture
def rand_A():
    rng = np.random.default_rng(1234)
    return rng.normal(size=(3, 3))


# ---------------------------------------------------------------------------
# Linear systems: rate = lambda_max((A + A^T)/2), three ways to pass them
# ---------------------------------------------------------------------------

def _three_forms(A):
    n = A.shape[0]
    B = np.ones((n, 1))
    yield "ss", ct.ss(A, B, np.eye(n), 0)
    yield "nlsys", ct.nlsys(lambda t, x, u, p: A @ x + B @ u, None,
                            inputs=1, states=n, outputs=n)
    yield "callable", (lambda t, x: A @ x)


def test_linear_rate_identity_metric(rand_A):
    ref = lam_max_sym(rand_A)
    pts = np.random.default_rng(0).normal(size=(5, 3)) * 10
    for label, sys in _three_forms(rand_A):
        res = contraction_rate(sys, pts)
        assert isinstance(res, ContractionResult)
        assert res.rate == pytest.approx(ref, abs=FD_TOL), label
        np.testing.assert_allclose(res.rates, ref, atol=FD_TOL)
        assert res.npoints == 5 and not res.sampled
        assert res.contracting == (ref < 0)
        # eigenvector: unit, and an eigenvector of the symmetric part
        v = res.eigenvector
        S = 0.5 * (rand_A + rand_A.T)
        assert np.linalg.norm(v) == pytest.approx(1.0)
        np.testing.assert_allclose(S @ v, ref * v, atol=1e-6)


def test_linear_rate_constant_metric(rand_A):
    rng = np.random.default_rng(7)
    Theta = rng.normal(size=(3, 3)) + 3 * np.eye(3)
    ref = lam_max_sym(Theta @ rand_A @ np.linalg.inv(Theta))
    for label, sys in _three_forms(rand_A):
        res = contraction_rate(sys, np.zeros(3), Theta)
        assert res.rate == pytest.approx(ref, abs=FD_TOL), label


def test_linear_rate_with_exact_jacobian_conventions(rand_A):
    # system: jacobian(t, x, u, params); callable: jacobian(t, x)
    calls = []

    def jac_sys(t, x, u, params):
        calls.append((t, x.shape, u.shape, params))
        return rand_A

    sys = ct.nlsys(lambda t, x, u, p: rand_A @ x, None, inputs=1, states=3,
                   outputs=3, params={"a": 1.0})
    res = contraction_rate(sys, np.ones(3), jacobian=jac_sys, t=2.5,
                           params={"b": 2.0})
    # exact: no differencing (eigh vs eigvalsh may differ in the last bit)
    assert res.rate == pytest.approx(lam_max_sym(rand_A), rel=1e-14)
    assert calls == [(2.5, (3,), (1,), {"a": 1.0, "b": 2.0})]

    # the jacobian given is really the one used (not finite differences)
    res = contraction_rate(lambda t, x: rand_A @ x, np.ones(3),
                           jacobian=lambda t, x: -np.eye(3))
    assert res.rate == -1.0


def test_params_and_inputs_used_and_system_not_mutated():
    # x' = -a x + u x^2 : J = -a + 2 u x
    sys = ct.nlsys(lambda t, x, u, p: -p["a"] * x + u[0] * x ** 2, None,
                   inputs=1, states=1, outputs=1, params={"a": 1.0})
    before = copy.deepcopy(sys.params)
    res = contraction_rate(sys, [[0.5]], params={"a": 3.0}, inputs=[2.0])
    assert res.rate == pytest.approx(-3.0 + 2 * 2.0 * 0.5, abs=FD_TOL)
    assert sys.params == before
    assert not hasattr(sys, "_current_params") or \
        sys._current_params.get("a", 1.0) == 1.0
    res = contraction_rate(sys, [[0.5]])                 # defaults: a=1, u=0
    assert res.rate == pytest.approx(-1.0, abs=FD_TOL)


def test_interconnected_system():
    A = np.array([[-2.0, 1.0], [0.0, -1.0]])
    updfcn = lambda t, x, u, p: A @ x + np.array([0.0, u[0]])
    Cblk = ct.nlsys(None, lambda t, x, u, p: -0.5 * u, inputs="y",
                    outputs="u", name="C")
    P2 = ct.nlsys(updfcn, lambda t, x, u, p: x[0], inputs="u",
                  outputs="y", states=2, name="P")
    sys = ct.interconnect([P2, Cblk], inputs=[], outputs="y")
    Acl = A + np.array([[0.0, 0.0], [-0.5, 0.0]])
    res = contraction_rate(sys, np.zeros(2))
    assert res.rate == pytest.approx(lam_max_sym(Acl), abs=FD_TOL)


# ---------------------------------------------------------------------------
# State- and time-dependent metrics with closed-form F
# ---------------------------------------------------------------------------
#
# Scalar f(x) = -x - x^3, Theta(x) = exp(c x^2 / 2):
#   Theta_dot = Theta * c x f(x),  F = Theta_dot / Theta + f'(x)
#             = -c x^2 (1 + x^2) - 1 - 3 x^2.
# With an extra time factor exp(d t): F gains + d.

def _f_cubic(t, x):
    return -x - x ** 3


def _F_closed(x, c, d=0.0):
    return -c * x ** 2 * (1 + x ** 2) - 1 - 3 * x ** 2 + d


@pytest.mark.parametrize("c", [0.7, -0.4])
def test_state_dependent_metric_closed_form(c):
    xs = np.array([[-1.3], [-0.2], [0.0], [0.6], [1.1]])
    theta = lambda x, t: np.array([[np.exp(c * x[0] ** 2 / 2)]])
    res = contraction_rate(_f_cubic, xs, theta)
    np.testing.assert_allclose(res.rates, _F_closed(xs[:, 0], c), atol=1e-6)
    k = np.argmax(_F_closed(xs[:, 0], c))
    assert res.rate == pytest.approx(_F_closed(xs[k, 0], c), abs=1e-6)
    np.testing.assert_array_equal(res.worst_point, xs[k])

    # with an exact Theta_dot and exact Jacobian: no finite differences
    dtheta = lambda x, t: theta(x, t) * c * x[0] * _f_cubic(t, x)[0]
    res2 = contraction_rate(_f_cubic, xs, theta, metric_derivative=dtheta,
                            jacobian=lambda t, x: np.array([[-1 - 3 * x[0] ** 2]]))
    np.testing.assert_allclose(res2.rates, _F_closed(xs[:, 0], c),
                               rtol=1e-13, atol=1e-13)


def test_time_dependent_metric_and_per_point_times():
    c, d = 0.5, 0.3
    xs = np.array([[0.4], [0.9], [-0.7]])
    ts = np.array([0.0, 1.0, 5.0])
    theta = lambda x, t: np.array([[np.exp(c * x[0] ** 2 / 2 + d * t)]])
    res = contraction_rate(_f_cubic, xs, theta, t=ts)
    np.testing.assert_allclose(res.rates, _F_closed(xs[:, 0], c, d),
                               atol=1e-6)
    np.testing.assert_array_equal(res.times, ts)


def test_state_dependent_metric_2d():
    # f = A x linear, Theta(x) = diag(exp(x1), 1):
    # Theta_dot = diag(exp(x1) f1, 0),
    # F = Theta_dot Theta^-1 + Theta A Theta^-1.
    A = np.array([[-1.0, 2.0], [-0.5, -2.0]])
    theta = lambda x, t: np.diag([np.exp(x[0]), 1.0])
    pts = np.array([[0.3, -0.2], [-1.0, 0.5]])
    res = contraction_rate(lambda t, x: A @ x, pts, theta)
    for i, x in enumerate(pts):
        T = theta(x, 0)
        f1 = (A @ x)[0]
        F = np.diag([f1, 0.0]) + T @ A @ np.linalg.inv(T)
        assert res.rates[i] == pytest.approx(lam_max_sym(F), abs=1e-6)


# ---------------------------------------------------------------------------
# The paper's mass-spring-damper in (x, y) coordinates
# ---------------------------------------------------------------------------

B_MSD, OMEGA = 0.5, np.sqrt(5.0)
A_MSD = np.array([[-B_MSD, OMEGA], [-OMEGA, 0.0]])


def _f_msd(t, z):
    x, y = z
    return np.array([OMEGA * y - B_MSD * x, -OMEGA * x])


def test_mass_spring_damper_identity_metric_is_only_semi_contracting():
    # symmetric part of [[-b, w], [-w, 0]] is diag(-b, 0): eigenvalues -b, 0
    # -> the rate in the identity metric is exactly 0, not -b/2.
    box = ([-2.0, -2.0], [2.0, 2.0])
    res = contraction_rate(_f_msd, box, seed=3)
    assert res.rate == pytest.approx(0.0, abs=1e-8)
    assert res.sampled and res.npoints == 200 + 4
    assert "marginal" in repr(res)
    exact = contraction_rate(_f_msd, box, seed=3,
                             jacobian=lambda t, z: A_MSD)
    assert exact.rate == 0.0 and not exact.contracting
    # the slowest direction is delta y (symmetric part diag(-b, 0))
    np.testing.assert_allclose(exact.eigenvector, [0.0, 1.0], atol=1e-12)


def test_mass_spring_damper_jordan_metric_gives_minus_b_over_2():
    # eigenvalues of A: roots of s^2 + b s + w^2, real part -b/2 (complex
    # pair since 4 w^2 > b^2). With Theta = [Re v, Im v]^-1 for an
    # eigenvector v, Theta A Theta^-1 = [[s, w_d], [-w_d, s]] whose
    # symmetric part is s I, s = -b/2.
    lam, V = np.linalg.eig(A_MSD)
    v = V[:, np.argmax(lam.imag)]
    Theta = np.linalg.inv(np.column_stack([v.real, v.imag]))
    res = contraction_rate(_f_msd, ([-1, -1], [1, 1]), Theta, seed=0)
    assert res.rate == pytest.approx(-B_MSD / 2, abs=FD_TOL)
    assert res.contracting


# ---------------------------------------------------------------------------
# Van der Pol and the tau-form condition
# ---------------------------------------------------------------------------
#
# x'' - mu (1 - x^2) x' + x = 0 with state (x1, x2) = (x, x'):
#   J   = [[0, 1], [-1 - 2 mu x1 x2, mu (1 - x1^2)]]
#   J_s = [[0, -mu x1 x2], [-mu x1 x2, mu (1 - x1^2)]]
#   lambda_max(J_s) = (a + sqrt(a^2 + 4 c^2)) / 2,  a = mu(1 - x1^2),
#                     c = mu x1 x2.
# It grows with |x2|; on |x2| <= 1 with s = x1^2:
#   lambda_max <= mu/2 [(1 - s) + sqrt((1 - s)^2 + 4 s)] = mu/2 [(1-s)+(1+s)]
#              = mu,
# attained at the origin and on |x2| = 1 (so at the corners). Hence on the
# box [-1, 1]^2 the exact supremum is mu, and at the corners (always
# evaluated) lambda_max = mu.

MU = 1.5


def _vdp_sys():
    return ct.nlsys(
        lambda t, x, u, p: np.array(
            [x[1], p["mu"] * (1 - x[0] ** 2) * x[1] - x[0]]),
        None, states=2, inputs=0, outputs=2, params={"mu": MU}, name="vdp")


def _vdp_Js(x, mu=MU):
    c = -mu * x[0] * x[1]
    return np.array([[0.0, c], [c, mu * (1 - x[0] ** 2)]])


VDP_BOX = ([-1.0, -1.0], [1.0, 1.0])


def test_van_der_pol_not_contracting_on_box_with_origin():
    res = contraction_rate(_vdp_sys(), VDP_BOX, seed=11)
    assert not res.contracting
    assert res.rate == pytest.approx(MU, abs=FD_TOL)     # exact supremum
    at_origin = contraction_rate(_vdp_sys(), [0.0, 0.0])
    assert at_origin.rate == pytest.approx(MU, abs=FD_TOL)
    assert "not a proof" in repr(res)


def test_tau_form_condition_exact_bound_on_box():
    k = 0.4
    bound = 2 * k * MU             # G G^T = g I must exceed 2 k sup lambda_max
    for g, holds in [(bound + 0.1, True), (bound - 0.1, False)]:
        res = tau_form_condition(_vdp_sys(), np.sqrt(g) * np.eye(2), k,
                                 VDP_BOX, seed=5)
        assert isinstance(res, TauConditionResult)
        assert res.holds is holds
        assert res.margin == pytest.approx(g - bound, abs=1e-6)
        assert res.sampled and res.npoints == 204
    # a single-channel G (damping the velocity only) on explicit points:
    # reference from the analytic J_s
    G = np.array([[0.3], [2.0]])
    pts = np.random.default_rng(2).uniform(-1, 1, size=(30, 2))
    res = tau_form_condition(_vdp_sys(), G, k, pts)
    ref = [np.linalg.eigvalsh(G @ G.T - 2 * k * _vdp_Js(x))[0] for x in pts]
    np.testing.assert_allclose(res.margins, ref, atol=1e-6)
    assert res.margin == pytest.approx(min(ref), abs=1e-6)
    assert not res.sampled
    # analytic jacobian convention for a system: jacobian(t, x, u, params)
    jac = lambda t, x, u, p: np.array(
        [[0.0, 1.0], [-1 - 2 * p["mu"] * x[0] * x[1],
                      p["mu"] * (1 - x[0] ** 2)]])
    res2 = tau_form_condition(_vdp_sys(), G, k, pts, jacobian=jac)
    np.testing.assert_allclose(res2.margins, ref, rtol=1e-12, atol=1e-12)


# ---------------------------------------------------------------------------
# Coupling gains and metrics
# ---------------------------------------------------------------------------

def test_pd_gain_fails_d_only_holds():
    kd, kp = 1.0, 5.0
    K = pd_coupling_gain(kd, kp, OMEGA)
    np.testing.assert_array_equal(K, [[kd, 0.0], [kp / OMEGA, 0.0]])
    res = coupling_metric_condition(K)
    assert isinstance(res, CouplingMetricResult)
    assert not res.holds and not res.symmetric
    # skew part [[0, -a], [a, 0]] with a = kp/(2 w): spectral norm a
    assert res.asymmetry == pytest.approx(kp / (2 * OMEGA))
    np.testing.assert_allclose(res.eigenvalues_sym,
                               np.linalg.eigvalsh(0.5 * (K + K.T)))
    assert not res.psd                      # det of sym part = -a^2 < 0
    assert "symmetric: NO" in res.explanation
    assert "symmetry" in res.explanation

    res0 = coupling_metric_condition(pd_coupling_gain(kd, 0.0, OMEGA))
    assert res0.holds and res0.symmetric and res0.psd
    np.testing.assert_allclose(res0.eigenvalues_sym, [0.0, kd])


def test_pd_gain_matches_the_coordinate_change_in_its_docstring():
    # y_i = (x_i' + b x_i - kd (x_j(t-T) - x_i)) / w. With the coupled ODE
    # x_i'' = -b x_i' - w^2 x_i + kd (xd_j' - x_i') + kp (xd_j - x_i),
    # check [x_i', y_i'] = f(x_i, y_i) + K [xd_j - x_i, yd_j - y_i].
    b, w, kd, kp = B_MSD, OMEGA, 0.8, 3.0
    rng = np.random.default_rng(4)
    K = pd_coupling_gain(kd, kp, w)
    for _ in range(5):
        x, xdot, xd, xddot, yd = rng.normal(size=5)
        xdd = -b * xdot - w ** 2 * x + kd * (xddot - xdot) + kp * (xd - x)
        y = (xdot + b * x - kd * (xd - x)) / w
        ydot = (xdd + b * xdot - kd * (xddot - xdot)) / w
        lhs = np.array([xdot, ydot])
        rhs = _f_msd(0, [x, y]) + K @ np.array([xd - x, yd - y])
        np.testing.assert_allclose(lhs, rhs, atol=1e-12)


def test_symmetric_psd_gain_fails_in_a_non_identity_metric():
    K = np.diag([1.0, 0.0])
    Theta = np.array([[1.0, 1.0], [0.0, 1.0]])
    assert coupling_metric_condition(K).holds
    res = coupling_metric_condition(K, Theta)
    Kt = Theta @ K @ np.linalg.inv(Theta)            # [[1, -1], [0, 0]]
    np.testing.assert_allclose(res.transformed, Kt, atol=1e-14)
    np.testing.assert_allclose(res.eigenvalues_sym,
                               np.linalg.eigvalsh(0.5 * (Kt + Kt.T)))
    assert not res.symmetric and not res.psd and not res.holds
    assert "NO" in repr(res)
    # an orthogonal metric keeps a symmetric PSD gain symmetric PSD
    c, s = np.cos(0.3), np.sin(0.3)
    R = np.array([[c, -s], [s, c]])
    assert coupling_metric_condition(K, R).holds


# ---------------------------------------------------------------------------
# TimeResponseData points
# ---------------------------------------------------------------------------

def test_time_response_points_use_own_time_and_recorded_inputs():
    # x' = -(2 + sin t) x + u x^2   ->  J = -(2 + sin t) + 2 u x
    sys = ct.nlsys(lambda t, x, u, p: -(2 + np.sin(t)) * x + u[0] * x ** 2,
                   None, inputs=1, states=1, outputs=1)
    T = np.linspace(0, 4, 41)
    U = 0.5 * np.cos(T)
    resp = ct.input_output_response(sys, T, U, X0=[0.8])
    res = contraction_rate(sys, resp)
    # raw (unsqueezed) arrays: resp.inputs is squeezed to 1-D for SISO
    xs, us = resp.x[0], resp.u[0]
    ref = -(2 + np.sin(resp.time)) + 2 * us * xs
    np.testing.assert_allclose(res.rates, ref, atol=FD_TOL)
    np.testing.assert_allclose(res.times, resp.time)
    k = np.argmax(ref)
    assert res.worst_time == pytest.approx(resp.time[k])
    assert res.npoints == 41 and not res.sampled
    # an explicit constant input overrides the recorded one
    res0 = contraction_rate(sys, resp, inputs=[0.0])
    np.testing.assert_allclose(res0.rates, -(2 + np.sin(resp.time)),
                               atol=FD_TOL)
    # the same trajectory for the tau-form condition
    tau = tau_form_condition(sys, [[2.0]], 0.5, resp)
    np.testing.assert_allclose(tau.margins, 4.0 - 2 * 0.5 * ref, atol=1e-6)


# ---------------------------------------------------------------------------
# Box sampling details
# ---------------------------------------------------------------------------

def test_box_corners_included_and_seed_reproducible():
    f = lambda t, x: -x
    res = contraction_rate(f, ([0, 1, 2], [1, 2, 3]), samples=10, seed=42)
    assert res.npoints == 10 + 8
    res2 = contraction_rate(f, ([0, 1, 2], [1, 2, 3]), samples=10, seed=42)
    np.testing.assert_array_equal(res.rates, res2.rates)
    # n > 10: no corners
    n = 11
    res = contraction_rate(f, (np.zeros(n), np.ones(n)), samples=7, seed=0)
    assert res.npoints == 7
    assert "no corners" in repr(res)


# ---------------------------------------------------------------------------
# Error paths
# ---------------------------------------------------------------------------

LIN = lambda t, x: -x
SS2 = ct.ss(-np.eye(2), np.zeros((2, 1)), np.eye(2), 0)


@pytest.mark.parametrize("kwargs, exc, match", [
    (dict(sys=42, points=[0.0]), TypeError, "python-control system"),
    (dict(sys=ct.tf([1], [1, 1]), points=[0.0]), TypeError, "control.ss"),
    (dict(sys=ct.ss(-0.5, 1, 1, 0, dt=0.1), points=[0.0]), ValueError,
     "discrete-time"),
    (dict(sys=ct.ss([], [], [], [[1.0]]), points=[0.0]), ValueError,
     "no states"),
    (dict(sys=LIN, points=[0.0], inputs=[1.0]), TypeError, "inputs"),
    (dict(sys=LIN, points=[0.0], params={"a": 1}), TypeError, "params"),
    (dict(sys=SS2, points=[0.0, 0.0], params={"a": 1}), ValueError,
     "StateSpace"),
    (dict(sys=SS2, points=[0.0, 0.0], params=[1]), TypeError, "dict"),
    (dict(sys=SS2, points=[0.0, 0.0], inputs=[1.0, 2.0]), ValueError,
     "inputs must be"),
    (dict(sys=SS2, points=[0.0, 0.0], inputs=[np.nan]), ValueError, "NaN"),
    (dict(sys=SS2, points=[0.0, 0.0, 0.0]), ValueError, "2 states"),
    (dict(sys=SS2, points=np.zeros((0, 2))), ValueError, "empty"),
    (dict(sys=SS2, points=[[0.0, np.nan]]), ValueError, "NaN"),
    (dict(sys=SS2, points=np.zeros((2, 2, 2))), ValueError, "shape"),
    (dict(sys=SS2, points="box"), TypeError, "unknown points form"),
    (dict(sys=SS2, points={"lower": 0}), TypeError, "unknown points form"),
    (dict(sys=SS2, points=[[0, 1], [2]]), TypeError, "unknown points form"),
    (dict(sys=SS2, points=([0, 0], [1, 1], [2, 2])), ValueError,
     "read as a box"),
    (dict(sys=SS2, points=([0, 0], [1])), ValueError, "same length"),
    (dict(sys=SS2, points=([0, 0, 0], [1, 1, 1])), ValueError, "2 states"),
    (dict(sys=SS2, points=([1, 0], [0, 1])), ValueError, "lower bound"),
    (dict(sys=SS2, points=([0, -np.inf], [1, 1])), ValueError, "NaN"),
    (dict(sys=SS2, points=([0, 0], [1, 1]), samples=0), ValueError,
     "samples"),
    (dict(sys=SS2, points=([0, 0], [1, 1]), samples=2.5), TypeError,
     "samples"),
    (dict(sys=SS2, points=([0, 0], [1, 1]), seed="x"), TypeError, "seed"),
    (dict(sys=SS2, points=[0.0, 0.0], seed=1), ValueError, "box"),
    (dict(sys=SS2, points=[0.0, 0.0], samples=50), ValueError, "box"),
    (dict(sys=SS2, points=[[0.0, 0.0]], t=[1.0, 2.0]), ValueError,
     "one time per point"),
    (dict(sys=SS2, points=[[0.0, 0.0]], t=np.inf), ValueError, "NaN"),
    (dict(sys=SS2, points=[0.0, 0.0], metric=np.eye(3)), ValueError,
     r"\(2, 2\)"),
    (dict(sys=SS2, points=[0.0, 0.0], metric=np.ones((2, 3))), ValueError,
     "square"),
    (dict(sys=SS2, points=[0.0, 0.0], metric=[[1, 2], [2, 4]]), ValueError,
     "singular"),
    (dict(sys=SS2, points=[0.0, 0.0], metric=[[1, np.nan], [0, 1]]),
     ValueError, "NaN"),
    (dict(sys=SS2, points=[0.0, 0.0], metric=np.eye(2),
          metric_derivative=lambda x, t: np.zeros((2, 2))), ValueError,
     "metric_derivative"),
    (dict(sys=SS2, points=[0.0, 0.0], jacobian=-np.eye(2)), TypeError,
     "jacobian must be callable"),
    (dict(sys=SS2, points=[0.0, 0.0],
          jacobian=lambda t, x, u, p: np.eye(3)), ValueError,
     "jacobian returned shape"),
    (dict(sys=SS2, points=[0.0, 0.0],
          jacobian=lambda t, x, u, p: np.eye(2), fd_step=1e-4), ValueError,
     "fd_step"),
    (dict(sys=SS2, points=[0.0, 0.0], fd_step=-1e-3), ValueError,
     "fd_step"),
    (dict(sys=LIN, points=[0.0, 0.0], metric=np.eye(2), jacobian=1),
     TypeError, "jacobian"),
    (dict(sys=lambda t, x: np.zeros(3), points=[0.0, 0.0]), ValueError,
     "returned shape"),
    (dict(sys=lambda t, x: np.full(2, np.nan), points=[0.0, 0.0]),
     ValueError, "not finite"),
])
def test_contraction_rate_errors(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        contraction_rate(**kwargs)


def test_state_dependent_metric_singular_at_a_point_names_the_point():
    theta = lambda x, t: np.array([[x[0], 0.0], [0.0, 1.0]])
    with pytest.raises(ValueError, match=r"singular.*point 1 \(x=\[0\., 2\.\]"):
        contraction_rate(LIN, [[1.0, 1.0], [0.0, 2.0]], theta)
    with pytest.raises(ValueError, match="square"):
        contraction_rate(LIN, [1.0, 1.0], lambda x, t: np.ones(2))
    with pytest.raises(ValueError, match="metric_derivative"):
        contraction_rate(LIN, [1.0, 1.0], lambda x, t: np.eye(2),
                         metric_derivative=lambda x, t: np.eye(3))


def test_time_response_errors():
    sys = ct.nlsys(lambda t, x, u, p: -x, None, inputs=1, states=1,
                   outputs=1)
    resp = ct.input_output_response(sys, np.linspace(0, 1, 5), 0, X0=[1.0])
    with pytest.raises(ValueError, match="drop t"):
        contraction_rate(sys, resp, t=1.0)
    with pytest.raises(ValueError, match="box"):
        contraction_rate(sys, resp, seed=0)
    with pytest.raises(ValueError, match="1 components but system .* 2 states"):
        contraction_rate(SS2, resp)


@pytest.mark.parametrize("args, exc, match", [
    ((np.eye(2), np.eye(3)), ValueError, r"\(2, 2\)"),
    ((np.ones((2, 3)),), ValueError, "square"),
    ((np.eye(2), [[1, 1], [1, 1]]), ValueError, "singular"),
    (([[1, np.nan], [0, 1]],), ValueError, "NaN"),
    ((np.eye(2), lambda x, t: np.eye(2)), TypeError, "constant matrix"),
    (([[1j, 0], [0, 1]],), TypeError, "real"),
])
def test_coupling_metric_errors(args, exc, match):
    with pytest.raises(exc, match=match):
        coupling_metric_condition(*args)
    with pytest.raises(ValueError, match="tol"):
        coupling_metric_condition(np.eye(2), tol=-1.0)


@pytest.mark.parametrize("args, exc, match", [
    ((1.0, 0.0, 0.0), ValueError, "omega"),
    ((1.0, np.nan, 2.0), ValueError, "kp"),
    (("a", 0.0, 2.0), TypeError, "kd"),
    ((True, 0.0, 2.0), TypeError, "kd"),
])
def test_pd_gain_errors(args, exc, match):
    with pytest.raises(exc, match=match):
        pd_coupling_gain(*args)


@pytest.mark.parametrize("G, k, exc, match", [
    (np.eye(2), 0.0, ValueError, "k must be > 0"),
    (np.eye(2), -1.0, ValueError, "k must be > 0"),
    (np.eye(2), np.inf, ValueError, "finite"),
    (np.eye(2), [1.0], TypeError, "k must be a real number"),
    (np.ones(2), 1.0, ValueError, "2-D"),
    (np.ones((3, 1)), 1.0, ValueError, "one row per state"),
    ([[np.nan], [1.0]], 1.0, ValueError, "NaN"),
])
def test_tau_form_errors(G, k, exc, match):
    with pytest.raises(exc, match=match):
        tau_form_condition(_vdp_sys(), G, k, VDP_BOX)


def test_tau_form_errors_callable_and_points():
    with pytest.raises(ValueError, match="one row per state"):
        tau_form_condition(LIN, np.ones((3, 1)), 1.0, [[0.0, 0.0]])
    with pytest.raises(ValueError, match="empty"):
        tau_form_condition(LIN, np.ones((2, 1)), 1.0, np.zeros((0, 2)))
    with pytest.raises(TypeError, match="params"):
        tau_form_condition(LIN, np.ones((2, 1)), 1.0, [0.0, 0.0],
                           params={"a": 1})


# ---------------------------------------------------------------------------
# Documentation and repr
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("func", [contraction_rate, coupling_metric_condition,
                                  pd_coupling_gain, tau_form_condition])
def test_every_keyword_is_documented(func):
    import inspect
    doc = func.__doc__
    assert "Notes\n    -----" in doc
    for name in inspect.signature(func).parameters:
        assert name in doc, f"{func.__name__}: {name} not documented"


def test_reprs_are_readable():
    res = contraction_rate(LIN, [[1.0, 2.0], [3.0, 4.0]])
    text = repr(res)
    assert "rate=-1" in text and "contracting at every evaluated point" in text
    assert "2 given point(s)" in text and "says nothing" in text
    tau = tau_form_condition(_vdp_sys(), 0.1 * np.eye(2), 1.0, [0.0, 0.0])
    assert "FAILS" in repr(tau) and not tau.holds
    assert tau.margin == pytest.approx(0.01 - 2 * MU, abs=1e-6)
