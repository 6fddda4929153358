"""wavecontrol.testing: each assertion passes and fails with the numbers."""

import re

import numpy as np
import pytest
import control as ct
from scipy.special import lambertw

import wavecontrol as wc
from wavecontrol.linear.system import delayss
from wavecontrol.testing import (assert_agreement, assert_contracting,
                                 assert_delay_margin_at_least, assert_stable)


def test_assert_stable_passes_and_fails_with_rightmost_root():
    assert_stable(delayss([[-1.0]], delayterms=[(1.0, [[0.5]])]))
    a, b, tau = 0.1, 0.05, 1.0
    with pytest.raises(AssertionError) as e:
        assert_stable(delayss([[a]], delayterms=[(tau, [[b]])]))
    lam = a + lambertw(b * tau * np.exp(-a * tau), 0).real / tau
    m = re.search(r"rightmost root ([-\d.]+(?:e[-+]\d+)?)", str(e.value))
    assert m and abs(float(m.group(1)) - lam) < 1e-5, str(e.value)
    # a required decay rate beyond the rightmost root fails too
    with pytest.raises(AssertionError, match="with margin 2"):
        assert_stable(delayss([[-1.0]], delayterms=[(1.0, [[0.5]])]),
                      margin=2.0)


def test_assert_agreement_passes_and_reports_worst_disagreement():
    core = ct.nlsys(lambda t, x, u, p: u[:2] - x,
                    lambda t, x, u, p: np.r_[x, x[::-1]],
                    states=2, inputs=2, outputs=4)
    sys = wc.DelaySystem(core, [0.3, 0.5])
    r = wc.simulate(sys, np.linspace(0, 20, 201), initial_state=[1.0, -1.0])
    assert_agreement(r, 1e-4, after=15.0)
    with pytest.raises(AssertionError) as e:
        assert_agreement(r, 1e-4, after=0.0)
    msg = str(e.value)
    # the worst disagreement is the initial one, |1 - (-1)| = 2, at t = 0
    assert "worst disagreement 2 at t = 0" in msg, msg
    with pytest.raises(ValueError, match="beyond the response"):
        assert_agreement(r, 1e-4, after=50.0)
    with pytest.raises(ValueError, match="tol"):
        assert_agreement(r, -1.0)


def _loop():
    P = ct.tf(1, [1, 1, 0], inputs="ud", outputs="y", name="P")
    D = wc.delay(0.5, inputs="u", outputs="ud", name="D")
    return wc.interconnect([P, D], inputs="u", outputs="y")


def test_assert_delay_margin_against_closed_form():
    # L = e^{-0.5 s} / (s (s + 1)): |L| = 1 at w^2 = (sqrt 5 - 1) / 2
    wc_ = np.sqrt((np.sqrt(5) - 1) / 2)
    pm = np.pi / 2 - np.arctan(wc_) - 0.5 * wc_
    dm = pm / wc_
    assert_delay_margin_at_least(_loop(), 0.99 * dm)
    with pytest.raises(AssertionError) as e:
        assert_delay_margin_at_least(_loop(), 1.01 * dm)
    m = re.search(r"delay margin ([\d.e+-]+) at the crossover ([\d.e+-]+)",
                  str(e.value))
    assert m, str(e.value)
    assert abs(float(m.group(1)) - dm) < 1e-6
    assert abs(float(m.group(2)) - wc_) < 1e-6
    with pytest.raises(ValueError, match="tau"):
        assert_delay_margin_at_least(_loop(), -1.0)


def test_assert_contracting_passes_and_fails_with_eigenvalue():
    A = np.array([[-1.0, 2.0], [0.0, -1.0]])      # lambda_max sym = 0
    B = np.array([[-2.0, 1.0], [0.0, -2.0]])      # sym eigs -2 +- 0.5
    pts = np.zeros((1, 2))
    assert_contracting(lambda t, x: B @ x, pts)
    assert_contracting(lambda t, x: B @ x, pts, rate=1.4)
    with pytest.raises(AssertionError) as e:
        assert_contracting(lambda t, x: A @ x, pts, rate=0.5)
    m = re.search(r"largest eigenvalue ([-\d.e+]+)", str(e.value))
    exact = np.linalg.eigvalsh((A + A.T) / 2).max()
    assert m and abs(float(m.group(1)) - exact) < 1e-6
