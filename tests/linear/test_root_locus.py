"""Tests for wavecontrol.linear.root_locus: the root locus of delayed loops
against Lambert W (k e^{-s}/s: s e^s = -k), the closed-form crossings of k
e^{-sT}/(s+1) (atan w + w T = (2m+1) pi, k = sqrt(1 + w^2)), allmargin's
gain margins, python-control's root locus of delay-free loops, and the
refusals of python-control's own root locus."""

import numpy as np
import pytest
import control as ct
from control.pzmap import PoleZeroData, PoleZeroList
from scipy.optimize import brentq
from scipy.special import lambertw

import wavecontrol as wc
from wavecontrol.linear.root_locus import RootLocusData

s = wc.tf("s")


def _match_error(row, ref):
    """Largest distance from each reference root to the nearest entry of
    the row, and from each finite row entry to the nearest reference."""
    row = row[np.isfinite(row)]
    d1 = np.abs(ref[:, None] - row[None, :]).min(axis=1)
    d2 = np.abs(row[:, None] - ref[None, :]).min(axis=1)
    return max(d1.max(), d2.max())


# ---------------------------------------------------------- Lambert W

def test_integrator_delay_follows_lambert_w():
    r = wc.root_locus_map(np.exp(-s) / s, num=4)
    assert isinstance(r, RootLocusData) and isinstance(r, PoleZeroData)
    assert r.complete and r.verified.all(), r.reason
    assert r.loci.shape == (r.gains.size, 4)
    # k = 0: the open loop's root 0; the others are still at -inf
    assert r.loci[0, 0] == 0 and np.isnan(r.loci[0, 1:]).all()
    assert np.allclose(r.poles, [0])
    for k, row in zip(r.gains[1:], r.loci[1:]):
        ref = np.array([lambertw(-k, j) for j in (0, -1, 1, -2)])
        assert _match_error(row, ref) < 1e-9 * max(1, np.abs(ref).max()), k


def test_integrator_delay_crossing_is_pi_over_2():
    r = wc.root_locus_map(np.exp(-s) / s, num=2)
    assert r.crossing_gains.size == 1
    assert abs(r.crossing_gains[0] - np.pi / 2) < 1e-12
    assert abs(r.crossing_frequencies[0] - np.pi / 2) < 1e-12
    # the default gains hold the crossing gain: the locus is on the axis
    i = int(np.argmin(np.abs(r.gains - np.pi / 2)))
    assert r.gains[i] == r.crossing_gains[0]
    on = r.loci[i][np.abs(r.loci[i].real) < 1e-9]
    assert np.allclose(np.sort(on.imag), [-np.pi / 2, np.pi / 2],
                       atol=1e-9)
    # right of the axis just above it, left just below
    assert r.loci[i + 1].real.max() > 0 > r.loci[i - 1].real.max()


def test_break_away_point_of_lambert_pair():
    # W_0 and W_{-1} meet at s = -1 when k = 1/e, then leave the real axis
    ke = np.exp(-1.0)
    g = np.array([0.0, 0.2, 0.3, 0.35, 0.4, 0.6, 1.0])
    r = wc.root_locus_map(np.exp(-s) / s, g, num=2)
    assert r.complete, r.reason
    for k, row in zip(g[1:], r.loci[1:]):
        ref = np.array([lambertw(-k, 0), lambertw(-k, -1)])
        assert _match_error(row, ref) < 1e-9
        assert (np.abs(row.imag).max() > 0) == (k > ke)


# ---------------------------------------------------------- k e^{-sT}/(s+1)

def _fopdt_crossings(T, kmax):
    """Closed-form crossings of k e^{-sT}/(s+1): atan w + w T = (2m+1) pi,
    k = sqrt(1 + w^2) (gains up to kmax)."""
    out = []
    m = 0
    while True:
        f = lambda w: np.arctan(w) + w * T - (2 * m + 1) * np.pi
        hi = (2 * m + 1) * np.pi / T + 1
        w = brentq(f, 1e-9, hi, xtol=1e-15, rtol=1e-15)
        k = np.hypot(1.0, w)
        if k > kmax:
            return np.array(out)
        out.append((k, w))
        m += 1


@pytest.mark.parametrize("T", [0.5, 2.0])
def test_fopdt_crossing_gains_closed_form_and_allmargin(T):
    L = np.exp(-T * s) / (s + 1)
    gains = np.linspace(0, 25, 26)
    r = wc.root_locus_map(L, gains, num=6)
    ref = _fopdt_crossings(T, 25.0)
    assert ref.shape[0] >= 2
    assert r.crossing_gains.size == ref.shape[0]
    assert np.allclose(r.crossing_gains, ref[:, 0], rtol=1e-10)
    assert np.allclose(r.crossing_frequencies, ref[:, 1], rtol=1e-10)
    gm = np.sort(wc.allmargin(L, omega_limits=(0, 30)).gain_margins)
    assert np.allclose(r.crossing_gains, gm[gm <= 25.0], rtol=1e-12)
    # the number of roots right of the axis rises by 2 at each crossing
    n_right = np.sum(np.nan_to_num(r.loci.real, nan=-1.0) > 0, axis=1)
    want = 2 * np.searchsorted(ref[:, 0], gains)
    assert np.array_equal(np.minimum(n_right, 6), np.minimum(want, 6))
    assert r.complete, r.reason


def test_fopdt_default_gains_hold_the_crossing():
    T = 0.5
    L = np.exp(-T * s) / (s + 1)
    r = wc.root_locus_map(L)
    (k1, w1), = _fopdt_crossings(T, 3.0 * 3.81)[:1]
    assert abs(r.gains.max() - 3 * k1) < 1e-9 * k1
    i = int(np.flatnonzero(r.gains == r.crossing_gains[0])[0])
    assert abs(r.crossing_gains[0] - k1) < 1e-10 * k1
    row = r.loci[i]
    j = int(np.argmax(row.real))
    assert abs(row[j].real) < 1e-9 and abs(abs(row[j].imag) - w1) < 1e-9
    # every root of the locus is a root of s + 1 + k e^{-sT}
    for k, row in zip(r.gains, r.loci):
        z = row[np.isfinite(row)]
        res = np.abs(z + 1 + k * np.exp(-z * T)) / (np.abs(z) + 1 + k *
                                                     np.abs(np.exp(-z * T)))
        assert res.max() < 1e-10


def test_unstable_open_loop_stabilising_window():
    # s - 1 + k e^{-0.2 s} = 0: a real root crosses at s = 0 when k = 1,
    # a pair at +-j w with atan(w) = 0.2 w, k = sqrt(1 + w^2)
    L = np.exp(-0.2 * s) / (s - 1)
    r = wc.root_locus_map(L)
    assert r.complete, r.reason
    w2 = brentq(lambda w: np.arctan(w) - 0.2 * w, 1.0, 20.0, xtol=1e-15,
                rtol=1e-15)
    assert np.allclose(r.crossing_gains, [1.0, np.hypot(1, w2)],
                       rtol=1e-10)
    assert np.allclose(r.crossing_frequencies, [0.0, w2], atol=1e-9)
    assert r.gains.max() > np.hypot(1, w2)     # the window is in view
    n_right = np.sum(np.nan_to_num(r.loci.real, nan=-1.0) > 1e-9, axis=1)
    k = r.gains
    assert np.all(n_right[k < 1] == 1)
    assert np.all(n_right[(k > 1) & (k < np.hypot(1, w2))] == 0)
    assert np.all(n_right[k > np.hypot(1, w2)] == 2)


def test_roots_entering_from_the_left_start_new_branches():
    # e^{-2s}/(s+1): at k = 0 one root (-1); a pair comes in from -inf and
    # overtakes it (its crossing at k = 1.52...); with num = 3 the branch
    # of -1 is followed on as well
    L = np.exp(-2 * s) / (s + 1)
    r = wc.root_locus_map(L, np.linspace(0, 3, 31), num=3)
    assert r.complete, r.reason
    assert np.isfinite(r.loci[0]).sum() == 1 and r.loci[0, 0] == -1
    assert r.restarts >= 1
    z = r.loci[1:]
    k = r.gains[1:, None]
    fin = np.isfinite(z)
    res = np.abs(z + 1 + k * np.exp(-2 * z))[fin]
    assert res.max() < 1e-9
    # at the last gain the rightmost three are those of a fresh search
    cl = wc.feedback(3.0 * L, 1)
    ref = wc.characteristic_roots(cl, num=3).roots
    assert _match_error(r.loci[-1], ref) < 1e-8 or \
        np.isfinite(r.loci[-1]).sum() > 3


@pytest.mark.parametrize("L", [
    np.exp(-0.3 * s) / ((s + 1) * (s ** 2 + 0.4 * s + 4)),
    (1 + 1 / (2 * s)) * np.exp(-s) / (3 * s + 1),
    wc.feedback(1 / (s + 1), np.exp(-0.5 * s)) * np.exp(-0.2 * s) / s,
])
def test_loci_against_fresh_roots_of_the_closed_loop(L):
    # the rightmost roots of each row are those of wavecontrol.feedback(k
    # L, 1) found afresh by characteristic_roots
    r = wc.root_locus_map(L)
    assert r.complete and r.verified.all(), r.reason
    for i in (5, 30, r.gains.size - 1):
        k = r.gains[i]
        ref = wc.characteristic_roots(wc.feedback(k * L, 1), num=r.num)
        row = r.loci[i][np.isfinite(r.loci[i])]
        top = row[np.argsort(-row.real)][:ref.roots.size]
        assert _match_error(top, ref.roots) < 1e-8 * max(
            1.0, np.abs(ref.roots).max()), k
    gm = np.sort(wc.allmargin(L).gain_margins)
    assert np.allclose(r.crossing_gains, gm[gm <= r.gains.max()],
                       rtol=1e-12)


def test_more_roots_than_the_open_loop_has():
    # num = 4 > n = 2: the roots still at -inf for k = 0 are searched at
    # the first gain and followed from there
    L = np.exp(-s) / (s * (s + 1))
    r = wc.root_locus_map(L, np.linspace(0, 3, 16), num=4)
    assert r.complete and r.loci.shape[1] >= 4, r.reason
    assert np.isfinite(r.loci[1:]).sum(axis=1).min() >= 4
    for i in (1, 8, 15):
        k = r.gains[i]
        ref = wc.characteristic_roots(wc.feedback(k * L, 1), num=4).roots
        row = r.loci[i][np.isfinite(r.loci[i])]
        top = row[np.argsort(-row.real)][:ref.size]
        assert _match_error(top, ref) < 1e-8 * max(1, np.abs(ref).max())


# ---------------------------------------------------------- delay-free

@pytest.mark.parametrize("P", [
    ct.tf([1, 3], [1, 7, 14, 8, 0]),
    ct.tf([1], [1, 3, 2, 0]),
    ct.tf([1, 1], [1, 0, -1]),
])
def test_delay_free_against_python_control(P):
    r = wc.root_locus_map(P)
    ref = ct.root_locus_map(P, r.gains)
    assert r.loci.shape == ref.loci.shape
    for a, b in zip(r.loci, ref.loci):
        fin = np.isfinite(b)
        err = _match_error(a, b[fin])
        assert err < 1e-7 * max(1.0, np.abs(b[fin]).max())
    gains = np.array([0.0, 0.5, 2.0, 7.0])
    r2 = wc.root_locus_map(P, gains)
    ref2 = ct.root_locus_map(P, gains)
    for a, b in zip(r2.loci, ref2.loci):
        assert _match_error(a, b) < 1e-8 * max(1.0, np.abs(b).max())


def test_delay_free_default_gains_are_python_controls():
    P = ct.tf([1], [1, 3, 2, 0])
    r = wc.root_locus_map(P)
    assert np.allclose(r.gains, np.unique(ct.root_locus_map(P).gains))
    # the crossing gain of 1/(s(s+1)(s+2)) is 6 at sqrt(2) rad/s
    assert np.allclose(r.crossing_gains, [6.0], rtol=1e-10)
    assert np.allclose(r.crossing_frequencies, [np.sqrt(2)], rtol=1e-10)


# ---------------------------------------------------------- budget, lists

def test_budget_gives_incomplete_result():
    r = wc.root_locus_map(np.exp(-s) / s, np.linspace(0, 3, 40),
                          timeout=1e-9)
    assert not r.complete and "timeout" in r.reason
    assert not np.isfinite(r.loci).any()
    assert "INCOMPLETE" in repr(r)


def test_list_gives_pole_zero_list():
    out = wc.root_locus_map([np.exp(-s) / s, ct.tf(1, [1, 1, 0])],
                            [0.0, 1.0])
    assert isinstance(out, PoleZeroList) and len(out) == 2
    assert np.allclose(np.sort_complex(out[1].loci[1]),
                       np.sort_complex(np.roots([1, 1, 1])))


def test_plot_returns_control_plot():
    import matplotlib.pyplot as plt
    cplt = wc.root_locus_plot(np.exp(-s) / s, num=2)
    assert isinstance(cplt, ct.ControlPlot)
    assert len(cplt.lines[0, 2]) == 2            # one line per branch
    x0, x1 = cplt.axes[0, 0].get_xlim()
    assert x1 > 0.8          # the branches that run right are in view
    plt.close("all")
    data = wc.root_locus_map(np.exp(-s) / s, num=2)
    cplt2 = wc.root_locus_plot(data, grid=False)
    assert isinstance(cplt2, ct.ControlPlot)
    plt.close("all")


# ---------------------------------------------------------- refusals

def test_python_control_root_locus_refuses_delayed_loops():
    L = 2 * np.exp(-s) / (s + 1)
    with pytest.raises(TypeError, match="wavecontrol.root_locus_map"):
        ct.root_locus_map(L)
    with pytest.raises(TypeError, match="wavecontrol.root_locus_plot"):
        ct.root_locus_plot(L)
    assert L.issiso()                    # elsewhere issiso answers


# ---------------------------------------------------------- errors

@pytest.mark.parametrize("gains, err, text", [
    ([-1.0, 1.0], ValueError, "gains must be >= 0"),
    ([0.0, np.nan], ValueError, "finite"),
    ([], ValueError, "empty"),
    ("1, 2", TypeError, "gains"),
    ([1 + 1j], TypeError, "gains"),
    ([[1.0, 2.0]], ValueError, "1-D list of gains"),
])
def test_bad_gains(gains, err, text):
    with pytest.raises(err, match=text):
        wc.root_locus_map(np.exp(-s) / s, gains)


def test_bad_loops_and_arguments():
    L = np.exp(-s) / s
    mimo = wc.LinearDelaySystem(ct.ss(-np.eye(2), np.eye(2), np.eye(2),
                                      0), [])
    with pytest.raises(ValueError, match="SISO"):
        wc.root_locus_map(mimo)
    with pytest.raises(ValueError, match="discrete"):
        wc.root_locus_map(wc.tf(1, [1, -0.5], dt=0.1) * wc.delay(2, dt=0.1))
    with pytest.raises(ValueError, match="neutral"):
        wc.root_locus_map((s + 1) / (s + 2) * np.exp(-s))
    with pytest.raises(ValueError, match="num"):
        wc.root_locus_map(L, num=0)
    with pytest.raises(TypeError, match="num"):
        wc.root_locus_map(L, num=1.5)
    with pytest.raises(ValueError, match="timeout"):
        wc.root_locus_map(L, timeout=-1)
    with pytest.raises(TypeError, match="unexpected keyword"):
        wc.root_locus_map(L, kvect=[1, 2])
    data = wc.root_locus_map(L, [0.0, 1.0])
    with pytest.raises(ValueError, match="already computed"):
        wc.root_locus_plot(data, gains=[1.0])
    with pytest.raises(TypeError, match="initial_gain"):
        wc.root_locus_plot(data, initial_gain=1.0)
