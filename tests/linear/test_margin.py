"""Tests for wavecontrol.linear.margin: delay margins against closed forms
(pi / 2a, Hayes' stability region, commensurate delays by numpy.roots),
cross-checked by characteristic roots."""


import numpy as np
import pytest
import control as ct
from scipy.optimize import brentq

from wavecontrol.linear.system import delayss
from wavecontrol.linear.spectrum import (characteristic_roots,
                                         spectral_abscissa, is_stable)
from wavecontrol.linear.margin import delay_margin, DelayMargin
from dde_models import scalar, chain_adjacency, paper_consensus


# ---------------------------------------------------------- delay margin

def test_paper_consensus_stable_for_every_scaling():
    rng = np.random.default_rng(1)
    Adj = chain_adjacency(6)
    tau = 0.5 + 0.1 * rng.uniform(-1, 1, int(Adj.sum()))
    net = paper_consensus(Adj, 5.0, tau)
    dm = delay_margin(net)
    assert dm.factor == np.inf and dm.bound == np.inf
    assert "delay-independent" in dm.method and dm.n_structural == 1
    for s in [0.2, 1.0, 2.0]:
        r = characteristic_roots(net.scaled(s), num=8)
        assert r.n_structural == 1 and r.stable_except_structural
        assert not r.stable                    # the agreement mode
        assert abs(r.roots[0]) < 1e-12 and r.structural[0]


@pytest.mark.parametrize("a", [0.5, 1.0, 3.0])
def test_delay_margin_scalar_pi_over_2a(a):
    dm = delay_margin(scalar(0.0, -a, 1.0))
    assert isinstance(dm, DelayMargin)
    assert abs(dm.delay - np.pi / (2 * a)) < 1e-8
    assert abs(dm.factor - np.pi / (2 * a)) < 1e-8
    assert dm.frequency == pytest.approx(a, rel=1e-10)
    dm2 = delay_margin(scalar(0.0, -a, 0.25))       # factor scales delays
    assert abs(dm2.factor - np.pi / (2 * a) / 0.25) < 1e-8
    np.testing.assert_allclose(dm2.critical_delays, [np.pi / (2 * a)])
    assert "DelayMargin" in repr(dm)


def hayes_b(a):
    """Hayes (1950): for lambda = a + b e^{-lambda} (tau = 1), a < 1, the
    stability boundary b < -a is b = -sqrt(a^2 + xi^2), xi = a tan xi."""
    if a == 0:
        xi = np.pi / 2
    elif a < 0:
        xi = brentq(lambda x: a * np.sin(x) - x * np.cos(x), np.pi / 2 + 1e-12,
                    np.pi - 1e-12)
    else:
        xi = brentq(lambda x: a * np.sin(x) - x * np.cos(x), 1e-9,
                    np.pi / 2 - 1e-12)
    return -np.sqrt(a * a + xi * xi)


@pytest.mark.parametrize("a, b", [(-2.0, -3.0), (-0.5, -1.2), (0.0, -2.0),
                                  (0.4, -1.5), (0.8, -3.0)])
def test_hayes_region_boundary(a, b):
    """The critical delay tau* puts (a tau*, b tau*) on Hayes' boundary."""
    dm = delay_margin(scalar(a, b, 1.0))
    t = dm.delay
    assert b * t == pytest.approx(hayes_b(a * t), rel=1e-9)
    # inside / outside the region, by characteristic roots
    assert is_stable(scalar(a, b, 0.98 * t))
    assert not is_stable(scalar(a, b, 1.02 * t))


def test_hayes_region_points():
    # a >= 1 (tau = 1) or b >= -a: unstable for every delay
    assert not is_stable(scalar(1.2, -5.0, 1.0))
    assert not is_stable(scalar(-1.0, 1.1, 1.0))
    # |b| <= -a: delay-independent stability
    dm = delay_margin(scalar(-2.0, 1.5, 1.0))
    assert dm.factor == np.inf and dm.bound == np.inf
    dm0 = delay_margin(scalar(0.5, 0.0 + 0.2, 1.0))      # unstable at 0
    assert dm0.factor == 0.0


def test_delay_margin_two_commensurate_delays():
    """x' = -b1 x(t - s) - b2 x(t - 2 s): crossing where z = e^{-j w s}
    solves b2 z^2 + b1 z + j w = 0 with |z| = 1 (numpy.roots)."""
    b1, b2 = 1.0, 0.6

    def g(w):
        z = np.roots([b2, b1, 1j * w])
        return np.min(np.abs(z)) - 1.0
    ws = np.linspace(0.01, 3, 3000)
    vals = np.array([g(w) for w in ws])
    cands = []
    for i in np.flatnonzero(np.sign(vals[1:]) != np.sign(vals[:-1])):
        w = brentq(g, ws[i], ws[i + 1], xtol=1e-15)
        z = np.roots([b2, b1, 1j * w])
        z = z[np.argmin(np.abs(np.abs(z) - 1))]
        s = (-np.angle(z)) % (2 * np.pi) / w
        cands.append((s, w))
    s_ref, w_ref = min(cands)
    sysd = delayss([[0.]], delayterms=[(1.0, [[-b1]]), (2.0, [[-b2]])])
    dm = delay_margin(sysd)
    assert dm.delay is None and dm.bound == 10.0
    assert dm.factor == pytest.approx(s_ref, rel=1e-9)
    assert dm.frequency == pytest.approx(w_ref, rel=1e-9)
    np.testing.assert_allclose(dm.critical_delays, [s_ref, 2 * s_ref],
                               rtol=1e-9)


def test_delay_margin_error_paths():
    s = scalar(0.0, -1.0, 1.0)
    with pytest.raises(ValueError, match="scale_max"):
        delay_margin(s, scale_max=-1)
    with pytest.raises(ValueError, match="no delays"):
        delay_margin(ct.ss([[-1.]], [[1.]], [[1.]], [[0.]]))
    with pytest.raises(TypeError, match="unexpected keyword"):
        delay_margin(s, bogus=1)


@pytest.mark.slow
def test_two_mass_pd_delay_margin_cross_checked_by_roots():
    """Two distinct delays (winding search): the factor brackets the sign
    change of the spectral abscissa, and j omega is a root there."""
    from models import two_mass_pd
    from wavecontrol.linear.linearize import linearize
    lin = linearize(two_mass_pd(5.0), np.zeros(4))
    dm = delay_margin(lin)
    assert 0 < dm.factor < 1 and dm.bound == 10.0
    assert spectral_abscissa(lin.scaled(0.98 * dm.factor)) < 0
    assert spectral_abscissa(lin.scaled(1.02 * dm.factor)) > 0
    r = characteristic_roots(lin.scaled(dm.factor), num=2)
    assert abs(r.roots[0].real) < 1e-9
    assert abs(abs(r.roots[0].imag) - dm.frequency) < 1e-9
    # the D-only coupling: certified for every delay (Theorem 1 of the paper)
    dm0 = delay_margin(linearize(two_mass_pd(0.0), np.zeros(4)))
    assert dm0.factor == np.inf and dm0.bound == np.inf
