"""The paper's conditions (wavecontrol.contraction.conditions): the
tau-form condition on Van der Pol, the PD coupling gain and the
coupling-metric condition.

Every number is checked against an independent reference: numpy eigvalsh of
a matrix built here, a closed-form expression derived by hand (in comments),
or an analytic Jacobian evaluated in the test.
"""

import numpy as np
import pytest

from wavecontrol.contraction.conditions import (
    CouplingMetricResult,
    TauConditionResult,
    coupling_metric_condition,
    pd_coupling_gain,
    tau_form_condition,
)

from contraction_systems import (LIN, MU, VDP_BOX, B_MSD, OMEGA,
                                 assert_documented, f_msd, vdp_Js, vdp_sys)


# ---------------------------------------------------------------------------
# The tau-form condition on Van der Pol (J_s: see contraction_systems)
# ---------------------------------------------------------------------------

def test_tau_form_condition_exact_bound_on_box():
    k = 0.4
    bound = 2 * k * MU             # G G^T = g I must exceed 2 k sup lambda_max
    for g, holds in [(bound + 0.1, True), (bound - 0.1, False)]:
        res = tau_form_condition(vdp_sys(), np.sqrt(g) * np.eye(2), k,
                                 VDP_BOX, seed=5)
        assert isinstance(res, TauConditionResult)
        assert res.holds is holds
        assert res.margin == pytest.approx(g - bound, abs=1e-6)
        assert res.sampled and res.npoints == 204
    # a single-channel G (damping the velocity only) on explicit points:
    # reference from the analytic J_s
    G = np.array([[0.3], [2.0]])
    pts = np.random.default_rng(2).uniform(-1, 1, size=(30, 2))
    res = tau_form_condition(vdp_sys(), G, k, pts)
    ref = [np.linalg.eigvalsh(G @ G.T - 2 * k * vdp_Js(x))[0] for x in pts]
    np.testing.assert_allclose(res.margins, ref, atol=1e-6)
    assert res.margin == pytest.approx(min(ref), abs=1e-6)
    assert not res.sampled
    # analytic jacobian convention for a system: jacobian(t, x, u, params)
    jac = lambda t, x, u, p: np.array(
        [[0.0, 1.0], [-1 - 2 * p["mu"] * x[0] * x[1],
                      p["mu"] * (1 - x[0] ** 2)]])
    res2 = tau_form_condition(vdp_sys(), G, k, pts, jacobian=jac)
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
        rhs = f_msd(0, [x, y]) + K @ np.array([xd - x, yd - y])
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
# Error paths
# ---------------------------------------------------------------------------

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
        tau_form_condition(vdp_sys(), G, k, VDP_BOX)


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

@pytest.mark.parametrize("func", [coupling_metric_condition,
                                  pd_coupling_gain, tau_form_condition])
def test_every_keyword_is_documented(func):
    assert_documented(func)


def test_tau_repr_is_readable():
    tau = tau_form_condition(vdp_sys(), 0.1 * np.eye(2), 1.0, [0.0, 0.0])
    assert "FAILS" in repr(tau) and not tau.holds
    assert tau.margin == pytest.approx(0.01 - 2 * MU, abs=1e-6)
