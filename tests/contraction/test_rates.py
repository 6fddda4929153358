"""contraction_rate (wavecontrol.contraction.rates): linear systems in
constant metrics, state- and time-dependent metrics, the paper's
mass-spring-damper, Van der Pol, and the metric and finite-difference
arguments.

Every number is checked against an independent reference: numpy eigvalsh of
a matrix built here, a closed-form expression derived by hand (in comments),
or an analytic Jacobian evaluated in the test.
"""

import numpy as np
import pytest
import control as ct

from wavecontrol.contraction.rates import ContractionResult, contraction_rate

from contraction_systems import (FD_TOL, LIN, MU, SS2, VDP_BOX, A_MSD, B_MSD,
                                 assert_documented, f_msd, lam_max_sym,
                                 vdp_sys)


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

def test_mass_spring_damper_identity_metric_is_only_semi_contracting():
    # symmetric part of [[-b, w], [-w, 0]] is diag(-b, 0): eigenvalues -b, 0
    # -> the rate in the identity metric is exactly 0, not -b/2.
    box = ([-2.0, -2.0], [2.0, 2.0])
    res = contraction_rate(f_msd, box, seed=3)
    assert res.rate == pytest.approx(0.0, abs=1e-8)
    assert res.sampled and res.npoints == 200 + 4
    assert "marginal" in repr(res)
    exact = contraction_rate(f_msd, box, seed=3,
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
    res = contraction_rate(f_msd, ([-1, -1], [1, 1]), Theta, seed=0)
    assert res.rate == pytest.approx(-B_MSD / 2, abs=FD_TOL)
    assert res.contracting


# ---------------------------------------------------------------------------
# Van der Pol (J_s: see contraction_systems; its tau-form condition is in
# test_conditions)
# ---------------------------------------------------------------------------

def test_van_der_pol_not_contracting_on_box_with_origin():
    res = contraction_rate(vdp_sys(), VDP_BOX, seed=11)
    assert not res.contracting
    assert res.rate == pytest.approx(MU, abs=FD_TOL)     # exact supremum
    at_origin = contraction_rate(vdp_sys(), [0.0, 0.0])
    assert at_origin.rate == pytest.approx(MU, abs=FD_TOL)
    assert "not a proof" in repr(res)


# ---------------------------------------------------------------------------
# Error paths: the metric and the finite-difference step (the system's and
# the points' errors are in test_dynamics and test_points)
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, exc, match", [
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
    (dict(sys=SS2, points=[0.0, 0.0],
          jacobian=lambda t, x, u, p: np.eye(2), fd_step=1e-4), ValueError,
     "fd_step"),
    (dict(sys=SS2, points=[0.0, 0.0], fd_step=-1e-3), ValueError,
     "fd_step"),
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


# ---------------------------------------------------------------------------
# Documentation and repr
# ---------------------------------------------------------------------------

def test_every_keyword_is_documented():
    assert_documented(contraction_rate)


def test_reprs_are_readable():
    res = contraction_rate(LIN, [[1.0, 2.0], [3.0, 4.0]])
    text = repr(res)
    assert "rate=-1" in text and "contracting at every evaluated point" in text
    assert "2 given point(s)" in text and "says nothing" in text
