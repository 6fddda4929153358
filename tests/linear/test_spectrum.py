"""Tests for wavecontrol.linear.spectrum: characteristic roots and stability,
against closed forms (Lambert W), numpy/scipy root finders and an
independent RK4 simulation."""


import numpy as np
import pytest
import control as ct

from wavecontrol.linear.system import LinearDelaySystem, delayss
from wavecontrol.linear.spectrum import (characteristic_roots,
                                         spectral_abscissa, is_stable)
from wavecontrol.linear.roots_result import CharacteristicRoots
from wavecontrol.linear.margin import delay_margin
from dde_models import scalar, chain_adjacency, paper_consensus, lambert_roots


# ---------------------------------------------------------- Lambert W

@pytest.mark.parametrize("a, b, tau", [
    (0.0, -1.0, 1.0), (-1.0, -2.0, 0.5), (0.5, -2.0, 1.0),
    (1.0, 0.5, 2.0), (-2.0, 3.0, 0.3), (0.3, -4.0, 0.8)])
def test_lambert_w_roots(a, b, tau):
    r = characteristic_roots(scalar(a, b, tau), real_min=-4.0)
    assert isinstance(r, CharacteristicRoots)
    assert r.complete and r.real_min == -4.0
    # enough branches: the chains reach Re = -4 at |Im| ~ |b| e^{4 tau}
    exact = lambert_roots(a, b, tau, r.real_min, kmax=3000)
    # every exact root in the guaranteed region is found, nothing else
    assert len(r.roots) == exact.size
    for e in exact:
        assert np.min(np.abs(r.roots - e)) < 1e-10 * max(1, abs(e))
    for z in r.roots:
        assert np.min(np.abs(exact - z)) < 1e-10 * max(1, abs(z))
    # rounding of e^{-lambda tau} grows with |lambda tau| (the phase)
    assert np.all(r.residuals < 1e-15 * (100 + np.abs(r.roots) * tau))
    # rightmost first; spectral abscissa = principal branch
    assert r.roots[0].real == pytest.approx(r.roots.real.max())
    assert spectral_abscissa(scalar(a, b, tau)) == pytest.approx(
        lambert_roots(a, b, tau, -np.inf).real.max(), abs=1e-10)


def test_lambert_default_region_and_num():
    s = scalar(0.0, -1.0, 1.0)
    r = characteristic_roots(s)
    assert r.complete
    ex = lambert_roots(0.0, -1.0, 1.0, r.real_min)
    assert len(r.roots) == ex.size >= 4
    r2 = characteristic_roots(s, num=3)            # a pair is not split
    assert len(r2.roots) == 4
    np.testing.assert_allclose(np.sort_complex(r2.roots),
                               np.sort_complex(ex[np.argsort(-ex.real)][:4]),
                               atol=1e-12)
    assert "residual" in repr(r) and "stable: True" in repr(r)


def test_multiple_roots_and_matrix_case():
    """Two identical decoupled DDEs: every root is double."""
    A1 = -np.eye(2)
    r = characteristic_roots(delayss(np.zeros((2, 2)),
                                     delayterms=[(1.0, A1)]), real_min=-3)
    ex = lambert_roots(0.0, -1.0, 1.0, -3)
    assert len(r.roots) == ex.size
    assert np.all(r.multiplicities == 2)
    for e in ex:
        assert np.min(np.abs(r.roots - e)) < 1e-9
    # a genuinely coupled 2x2 system: compare with the determinant
    A0 = np.array([[-1., 2.], [-0.5, -0.3]])
    Ad = np.array([[0.2, -0.4], [0.6, -1.0]])
    r = characteristic_roots(delayss(A0, delayterms=[(0.7, Ad)]),
                             real_min=-5)
    for lam in r.roots:
        M = lam * np.eye(2) - A0 - Ad * np.exp(-0.7 * lam)
        assert abs(np.linalg.det(M)) < 1e-11 * (1 + abs(lam)) ** 2


def test_no_delays_and_plain_systems():
    A = np.array([[-1., 3.], [-3., -1.]])
    r = characteristic_roots(ct.ss(A, np.zeros((2, 1)), np.eye(2),
                                   np.zeros((2, 1))))
    np.testing.assert_allclose(np.sort_complex(r.roots),
                               np.sort_complex(np.linalg.eigvals(A)))
    assert is_stable(ct.tf([1.], [1., 2., 1.]))
    assert not is_stable(ct.tf([1.], [1., -1.]))


def test_sparse_solver_agrees_with_dense():
    rng = np.random.default_rng(0)
    tau = 0.5 + 0.1 * rng.uniform(-1, 1, 10)
    sys6 = paper_consensus(chain_adjacency(6), 5.0, tau)
    dense = characteristic_roots(sys6, num=8)
    sparse = characteristic_roots(sys6, num=8, dense_max=50)
    assert "ARPACK" in sparse.method and "dense" in dense.method
    np.testing.assert_allclose(sparse.roots, dense.roots, atol=1e-10)
    assert sparse.residuals.max() < 1e-12


# ---------------------------------------------------------- structural roots

def test_consensus_all_delayed_structural_root_and_critical_delay():
    Adj = chain_adjacency(5)
    Lap = np.diag(Adj.sum(1)) - Adj
    lmax = np.linalg.eigvalsh(Lap).max()
    tau = 0.2
    sys_ = delayss(np.zeros((5, 5)), delayterms=[(tau, -Lap)])
    r = characteristic_roots(sys_)
    assert r.n_structural == 1
    assert r.structural.sum() == 1 and abs(r.roots[r.structural][0]) < 1e-12
    assert r.stable_except_structural and not r.stable
    assert r.verdict == "marginal"          # the agreement mode, at 0
    with pytest.raises(ValueError, match="structural root"):
        is_stable(sys_)
    assert is_stable(sys_, exclude_structural=True)
    assert not is_stable(sys_, exclude_structural=False)
    dm = delay_margin(sys_)
    assert dm.n_structural == 1
    assert dm.delay == pytest.approx(np.pi / (2 * lmax), rel=1e-10)
    assert dm.frequency == pytest.approx(lmax, rel=1e-10)
    # just beyond the margin: a pair in the right half plane
    r2 = characteristic_roots(sys_.scaled(dm.factor * 1.01))
    assert not r2.stable_except_structural


# ---------------------------------------------------------- two-mass PD

def _rk4_two_mass(kp, kd=1.0, b=0.5, w2=5.0, T12=2.0, T21=4.0, h=1 / 100,
                  tf=140.0):
    """Independent fixed-step RK4 with the delays on the grid (T/h whole):
    delayed values at half steps from a cubic Hermite of the stored past."""
    n = int(round(tf / h))
    d12, d21 = int(round(T12 / h)), int(round(T21 / h))
    X = np.zeros((n + 1, 4))                    # x1, v1, x2, v2
    X[0] = [1.0, 0.0, -0.5, 0.3]                # held constant for t <= 0
    F = np.zeros((n + 1, 4))

    def f(x, xr1, xr2):
        # xr1 = (x2, v2)(t - T21) seen by mass 1, xr2 = (x1, v1)(t - T12)
        x1, v1, x2, v2 = x
        a1 = -b * v1 - w2 * x1 + kd * (xr1[1] - v1) + kp * (xr1[0] - x1)
        a2 = -b * v2 - w2 * x2 + kd * (xr2[1] - v2) + kp * (xr2[0] - x2)
        return np.array([v1, a1, v2, a2])

    def past(k, d, half):
        """State at step k - d (+ 1/2 if half), constant history."""
        j = k - d
        if j < 0:
            return X[0]
        if not half:
            return X[j]
        if j + 1 > k:                           # d = 0 never happens here
            return X[j]
        return 0.5 * (X[j] + X[j + 1]) + h / 8 * (F[j] - F[j + 1])

    F[0] = f(X[0], X[0][2:], X[0][:2])
    for k in range(n):
        x = X[k]
        r1 = [past(k, d21, 0)[2:], past(k, d21, 1)[2:],
              past(k + 1, d21, 0)[2:]]
        r2 = [past(k, d12, 0)[:2], past(k, d12, 1)[:2],
              past(k + 1, d12, 0)[:2]]
        k1 = f(x, r1[0], r2[0])
        k2 = f(x + h / 2 * k1, r1[1], r2[1])
        k3 = f(x + h / 2 * k2, r1[1], r2[1])
        k4 = f(x + h * k3, r1[2], r2[2])
        X[k + 1] = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        F[k + 1] = f(X[k + 1], past(k + 1, d21, 0)[2:],
                     past(k + 1, d12, 0)[:2])
    return np.arange(n + 1) * h, X


def test_two_mass_pd_growth_rate_matches_simulation():
    from models import two_mass_pd
    pd = two_mass_pd(kp=5.0)
    r = characteristic_roots(pd, xeq=np.zeros(4), num=4)
    alpha = r.roots[0].real
    assert alpha > 0 and not r.stable
    t, X = _rk4_two_mass(kp=5.0)
    amp = np.linalg.norm(X, axis=1)
    # envelope: maxima over windows of one period of the dominant root
    period = 2 * np.pi / abs(r.roots[0].imag)
    sel = t > 60
    tt, aa = t[sel], amp[sel]
    edges = np.arange(tt[0], tt[-1], period)
    tm, am = [], []
    for lo in edges[:-1]:
        w = (tt >= lo) & (tt < lo + period)
        i = np.argmax(aa[w])
        tm.append(tt[w][i])
        am.append(aa[w][i])
    rate = np.polyfit(tm, np.log(am), 1)[0]
    assert rate == pytest.approx(alpha, rel=0.05)


def test_two_mass_d_only_is_stable_and_needs_operating_point():
    from models import two_mass_pd
    pd0 = two_mass_pd(kp=0.0)
    assert is_stable(pd0, xeq=np.zeros(4))
    with pytest.raises(ValueError, match="operating point"):
        characteristic_roots(pd0)


def test_discrete_time_roots():
    # x[k+1] = a x[k] + b x[k - d]: roots of z^{d+1} - a z^d - b
    a, b, d = 0.5, -0.4, 3
    sysd = delayss([[a]], delayterms=[(d, [[b]])], dt=0.1)
    r = characteristic_roots(sysd)
    ref = np.roots(np.concatenate([[1, -a], np.zeros(d - 1), [-b]]))
    np.testing.assert_allclose(np.sort_complex(r.roots),
                               np.sort_complex(ref), atol=1e-12)
    assert r.stable == bool(np.abs(ref).max() < 1)
    assert spectral_abscissa(sysd) == pytest.approx(np.abs(ref).max())
    # the paper's discrete consensus x_i+ = x_i + (x_j(t - T) - x_i)/(1+n_i)
    n = 4
    Adj = chain_adjacency(n)
    edges = [(i, j) for i in range(n) for j in range(n) if Adj[i, j]]
    B2 = np.zeros((n, len(edges)))
    C2 = np.zeros((len(edges), n))
    for c, (i, j) in enumerate(edges):
        B2[i, c] = 1 / (1 + Adj[i].sum())
        C2[c, j] = 1
    A = np.eye(n) - np.diag(Adj.sum(1) / (1 + Adj.sum(1)))
    net = LinearDelaySystem.from_matrices(
        A, None, B2, np.eye(n), C2, delays=[1, 2, 3, 1, 2, 4], dt=1)
    r = characteristic_roots(net)
    assert r.n_structural == 1 and r.structural.sum() == 1
    assert abs(r.roots[r.structural][0] - 1) < 1e-12
    assert r.stable_except_structural and not r.stable
    with pytest.raises(ValueError, match="discrete-time"):
        delay_margin(net)


# ---------------------------------------------------------- neutral

def test_neutral_system_roots_and_strong_abscissa():
    """x' = a x + w, w(t) = c x(t - tau) + d w(t - tau): the neutral
    equation x' - d x'(t - tau) = a x - a d x(t - tau) + c x(t - tau)."""
    a, c, d, tau = -1.0, 0.5, 0.5, 1.0
    neut = LinearDelaySystem.from_matrices([[a]], None, [[1.]], [[1.]],
                                           [[c]], D22=[[d]], delays=[tau])
    r = characteristic_roots(neut, real_min=-0.5)
    assert r.neutral
    assert r.strong_abscissa == pytest.approx(np.log(abs(d)) / tau, rel=1e-8)
    for lam in r.roots:
        f = (lam - a) * (1 - d * np.exp(-lam * tau)) - c * np.exp(-lam * tau)
        assert abs(f) < 1e-10 * (1 + abs(lam))
    # reference: a dense grid of Newton starts on the same function
    g = lambda l: (l - a) * (1 - d * np.exp(-l * tau)) - c * np.exp(-l * tau)
    dg = lambda l: (1 - d * np.exp(-l * tau)) + (l - a) * d * tau * \
        np.exp(-l * tau) + c * tau * np.exp(-l * tau)
    ref = []
    for x0 in np.linspace(-0.5, 1, 7):
        for y0 in np.linspace(0, 40, 81):
            l = complex(x0, y0)
            for _ in range(60):
                l = l - g(l) / dg(l)
            if abs(g(l)) < 1e-12 and l.real >= -0.5 + 1e-6 and l.imag >= 0 \
                    and l.imag < 30:
                ref.append(l)
    ref = np.unique(np.round(ref, 9))
    found = r.roots[(r.roots.imag >= 0) & (r.roots.imag < 30)]
    for z in ref:
        assert np.min(np.abs(found - z)) < 1e-8
    assert r.stable == (r.roots.real.max() < 0)
    with pytest.raises(ValueError, match="strong spectral abscissa"):
        characteristic_roots(neut, real_min=-1.0)


def test_neutral_not_strongly_stable():
    neut = LinearDelaySystem.from_matrices([[-1.]], None, [[1.]], [[1.]],
                                           [[0.1]], D22=[[1.2]],
                                           delays=[1.0])
    assert spectral_abscissa(neut) >= np.log(1.2) - 1e-9
    assert not is_stable(neut)
    assert delay_margin(neut).factor == 0.0


# ---------------------------------------------------------- error paths

def test_error_paths():
    s = scalar(0.0, -1.0, 1.0)
    with pytest.raises(TypeError, match="unexpected keyword"):
        characteristic_roots(s, bogus=1)
    with pytest.raises(ValueError, match="num must be >= 1"):
        characteristic_roots(s, num=0)
    with pytest.raises(ValueError, match="real_min must be finite"):
        characteristic_roots(s, real_min=np.nan)
    with pytest.raises(TypeError, match="LinearDelaySystem, a DelaySystem"):
        characteristic_roots(np.eye(2))
    nl = ct.nlsys(lambda t, x, u, p: -x ** 3, None, states=1, inputs=0,
                  outputs=1)
    with pytest.raises(ValueError, match="operating point"):
        is_stable(nl)
    with pytest.raises(TypeError, match="unexpected keyword"):
        spectral_abscissa(s, foo=2)
    with pytest.raises(TypeError, match="unexpected keyword"):
        is_stable(s, foo=2)


def test_delayed_integrator_root_at_zero_without_warnings():
    import wavecontrol as wc
    # e^{-2s}/s: A = 0 and no channel in a loop; the only root is 0
    import warnings
    s = wc.tf("s")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = wc.characteristic_roots(np.exp(-2 * s) / s, num=1)
    np.testing.assert_allclose(np.asarray(r.roots), [0.0], atol=1e-12)
