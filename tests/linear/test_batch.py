"""Tests for wavecontrol.linear.batch: the responses and margins of many
members against the single-system functions member by member, against
closed forms (the loop k e^{-sT}/s, the FOPDT+PI loop evaluated in
closed form) and against python-control's own margins of delay-free
loops; mixed structures, budgets and error paths."""

import warnings

import numpy as np
import pytest
import control as ct
from scipy.optimize import brentq

import wavecontrol as wc
from wavecontrol.linear.batch import (batch_allmargin, batch_frequency_response,
                                      batch_stability_margins)

s = wc.tf("s")


def fopdt_pi(K, T, L):
    """SIMC-tuned PI on K e^{-sL}/(Ts + 1) (tc = L): the loop and its
    closed form L(jw)."""
    Kc, Ti = T / (K * 2 * L), min(T, 8 * L)
    loop = Kc * (1 + 1 / (Ti * s)) * K / (T * s + 1) * wc.exp(-L * s)

    def exact(w):
        jw = 1j * np.asarray(w, float)
        return Kc * (1 + 1 / (Ti * jw)) * K / (T * jw + 1) * np.exp(-jw * L)
    return loop, exact


def members(n, seed=0):
    rng = np.random.default_rng(seed)
    return [fopdt_pi(K, T, L) for K, T, L in zip(
        rng.uniform(0.5, 2, n), rng.uniform(1, 10, n),
        rng.uniform(0.1, 2, n))]


def second_order_two_delays(k, T1, T2, L1, L2):
    """PI on k/((T1 s + 1)(T2 s + 1)) with an input and an output delay
    (two channels in series: one total path delay L1 + L2)."""
    C = ct.tf([1.0, 0.5], [2.0, 0.0])                 # 0.5 (1 + 1/(2s))
    P = ct.tf([k], np.polymul([T1, 1], [T2, 1]))
    loop = C * wc.delay(L1) * P * wc.delay(L2)         # two channels

    def exact(w):
        jw = 1j * np.asarray(w, float)
        return 0.5 * (1 + 1 / (2 * jw)) * k / ((T1 * jw + 1) * (T2 * jw + 1)) \
            * np.exp(-jw * (L1 + L2))
    return loop, exact


def _close(a, b, rtol):
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert a.shape == b.shape
    np.testing.assert_allclose(a, b, rtol=rtol, atol=0)


def _same_margins(a, b, rtol=1e-9):
    for f in ("gain_margins", "gm_frequencies", "phase_margins",
              "pm_frequencies", "delay_margins", "dm_frequencies",
              "omega_limits"):
        _close(getattr(a, f), getattr(b, f), rtol)
    assert a.stable == b.stable and a.n_unstable == b.n_unstable
    assert a.n_gain_margins == b.n_gain_margins
    assert a.stability_method == b.stability_method
    assert a.complete == b.complete


def _gain_crossover(exact, lo, hi):
    return brentq(lambda w: abs(exact(w)) - 1, lo, hi, xtol=1e-15)


# --------------------------------------------------------------- reference

def test_fopdt_pi_members_equal_single_calls_and_closed_forms():
    pairs = members(25)
    loops = [p[0] for p in pairs]
    fr = batch_frequency_response(loops)
    am = batch_allmargin(loops)
    sm = batch_stability_margins(loops)
    assert fr.complete and am.complete and sm.complete
    assert am.fallback == [] and sm.fallback == []
    for i, (loop, exact) in enumerate(pairs):
        one = wc.frequency_response(loop, fr[i].omega)
        np.testing.assert_allclose(fr[i].frdata, one.frdata, rtol=1e-12)
        np.testing.assert_allclose(fr[i].frdata[0, 0], exact(fr[i].omega),
                                   rtol=1e-10)
        _same_margins(am[i], wc.allmargin(loop))
        ref = wc.stability_margins(loop)
        _close(sm[i][:5], ref[:5], 1e-9)
        _close(sm[i][5], ref[5], 1e-6)   # the flat minimum's frequency
        # independent: the gain crossover of the closed form, its phase
        wc_ = am[i].pm_frequencies[0]
        w_ref = _gain_crossover(exact, 0.5 * wc_, 2 * wc_)
        assert wc_ == pytest.approx(w_ref, rel=1e-12)
        pm = np.degrees(np.angle(exact(w_ref))) + 180
        assert am[i].phase_margins[0] == pytest.approx(pm, rel=1e-10)
        # the -180 deg crossovers: L real negative there
        for w, g in zip(am[i].gm_frequencies, am[i].gain_margins):
            v = exact(w)
            assert abs(v.imag) <= 1e-9 * abs(v) and v.real < 0
            assert g == pytest.approx(1 / abs(v), rel=1e-10)
        assert am[i].stable            # SIMC: about 60 deg phase margin


def test_second_order_plant_with_two_delays():
    pairs = [second_order_two_delays(k, T1, T2, L1, L2) for k, T1, T2, L1, L2
             in [(1.0, 3.0, 0.5, 0.2, 0.3), (0.7, 5.0, 1.0, 0.5, 0.1),
                 (1.4, 2.0, 2.0, 0.05, 0.4)]]
    loops = [p[0] for p in pairs]
    assert wc.linear.lft._lft_data(loops[0]).m == 2
    am = batch_allmargin(loops)
    sm = batch_stability_margins(loops)
    fr = batch_frequency_response(loops, np.logspace(-2, 1, 50))
    assert am.fallback == []
    for i, (loop, exact) in enumerate(pairs):
        _same_margins(am[i], wc.allmargin(loop))
        ref = wc.stability_margins(loop)
        _close(sm[i][:5], ref[:5], 1e-9)
        np.testing.assert_allclose(fr[i].frdata[0, 0], exact(fr[i].omega),
                                   rtol=1e-10)
        w = am[i].pm_frequencies[0]
        assert w == pytest.approx(_gain_crossover(exact, w / 2, 2 * w),
                                  rel=1e-12)


@pytest.mark.parametrize("k, T", [(0.2, 3.0), (1.0, 0.5), (0.05, 10.0)])
def test_closed_form_integrator_with_delay(k, T):
    """k e^{-sT}/s: phase margin 90 - k T 180/pi deg at w = k, gain margin
    pi/(2 k T) at w = pi/(2T)."""
    loops = [k * wc.exp(-T * s) / s, 2 * k * wc.exp(-T * s) / s]
    am = batch_allmargin(loops)
    sm = batch_stability_margins(loops)
    for m, kk in zip(am, (k, 2 * k)):
        assert m.pm_frequencies[0] == pytest.approx(kk, rel=1e-12)
        assert m.phase_margins[0] == pytest.approx(
            90 - kk * T * 180 / np.pi, rel=1e-10)
        assert m.gm_frequencies[0] == pytest.approx(np.pi / (2 * T),
                                                    rel=1e-12)
        assert m.gain_margins[0] == pytest.approx(np.pi / (2 * kk * T),
                                                  rel=1e-10)
        assert m.stable == (kk * T < np.pi / 2)
    assert sm[0][1] == pytest.approx(90 - k * T * 180 / np.pi, rel=1e-10)
    assert sm[0][4] == pytest.approx(k, rel=1e-12)


def test_delay_free_loops_against_python_control():
    loops = [ct.tf([2.0], [1, 3, 3, 1]), ct.tf([4.0, 1.0], [1, 2, 3, 0]),
             ct.tf([1.0], [0.5, 1.5, 1, 0])]
    am = batch_allmargin(loops)
    sm = batch_stability_margins(loops)
    fr = batch_frequency_response(loops, np.logspace(-1, 1, 20))
    assert am.fallback == [0, 1, 2] and sm.fallback == [0, 1, 2]
    for i, L in enumerate(loops):
        ref = ct.stability_margins(L)       # gm, pm, sm, wpc, wgc, wms
        np.testing.assert_allclose(sm[i][:5], ref[:5], rtol=1e-6)
        g_all, p_all, _, wpc_all, wgc_all, _ = ct.stability_margins(
            L, returnall=True)
        np.testing.assert_allclose(np.sort(am[i].pm_frequencies),
                                   np.sort(wgc_all), rtol=1e-6)
        np.testing.assert_allclose(np.sort(am[i].gm_frequencies),
                                   np.sort(wpc_all), rtol=1e-6)
        np.testing.assert_allclose(fr[i].frdata,
                                   ct.frequency_response(L, fr[i].omega)
                                   .frdata, rtol=1e-12)


def _wrap180(x):
    return (np.asarray(x, float) + 180.0) % 360.0 - 180.0


def test_random_fopdt_pi_against_python_control_on_the_delay_free_part():
    """L = R e^{-sL} with R = C P delay-free: |L| = |R|, so the gain
    crossovers are python-control's of R, the phase margins its phase
    margins less w_c L (deg), the delay margins pm / w_c, and L(jw) =
    R(jw) e^{-jwL} -- python-control on R is an independent reference for
    every member of the vectorised path."""
    rng = np.random.default_rng(11)
    Ks, Ts, Ls = rng.uniform(0.5, 2, 40), rng.uniform(1, 10, 40), \
        rng.uniform(0.1, 2, 40)
    Rs, loops = [], []
    for K, T, L in zip(Ks, Ts, Ls):
        Kc, Ti = T / (K * 2 * L), min(T, 8 * L)
        R = Kc * ct.tf([Ti, 1.0], [Ti, 0.0]) * ct.tf([K], [T, 1.0])
        Rs.append(R)
        loops.append(wc.LinearDelaySystem.from_lti(R, input_delay=L))
    omega = np.logspace(-3, 2, 300)
    fr = batch_frequency_response(loops, omega)
    am = batch_allmargin(loops)
    sm = batch_stability_margins(loops)
    assert am.fallback == [] and sm.fallback == []
    for i, (R, L) in enumerate(zip(Rs, Ls)):
        np.testing.assert_allclose(
            fr[i].frdata[0, 0],
            ct.frequency_response(R, omega).frdata[0, 0]
            * np.exp(-1j * omega * L), rtol=1e-12)
        _, pm_R, _, _, wgc_R, _ = ct.stability_margins(R, returnall=True)
        order = np.argsort(wgc_R)
        wgc_R, pm_R = np.asarray(wgc_R)[order], np.asarray(pm_R)[order]
        np.testing.assert_allclose(am[i].pm_frequencies, wgc_R, rtol=1e-9)
        pm = _wrap180(pm_R - np.degrees(wgc_R * L))
        np.testing.assert_allclose(_wrap180(am[i].phase_margins), pm,
                                   rtol=0, atol=1e-7)
        np.testing.assert_allclose(am[i].delay_margins,
                                   np.radians(pm) / wgc_R, rtol=1e-8)
        assert sm[i][4] == pytest.approx(wgc_R[0], rel=1e-9)
        assert _wrap180(sm[i][1]) == pytest.approx(pm[0], abs=1e-7)


def test_random_delay_free_members_against_python_control():
    """Delay-free PI loops (the single path, listed in ``fallback``):
    python-control's margins and responses of the same loops."""
    rng = np.random.default_rng(5)
    loops = []
    for K, T, T2 in zip(rng.uniform(0.5, 2, 8), rng.uniform(1, 10, 8),
                        rng.uniform(0.2, 1, 8)):
        Kc, Ti = T / (K * 2 * T2), min(T, 8 * T2)
        loops.append(Kc * ct.tf([Ti, 1.0], [Ti, 0.0])
                     * ct.tf([K], np.polymul([T, 1.0], [T2, 1.0])))
    omega = np.logspace(-2, 2, 100)
    am = batch_allmargin(loops)
    sm = batch_stability_margins(loops)
    fr = batch_frequency_response(loops, omega)
    assert am.fallback == list(range(8))
    for i, L in enumerate(loops):
        ref = ct.stability_margins(L)
        np.testing.assert_allclose(sm[i][:5], ref[:5], rtol=1e-6)
        _, p_all, _, _, wgc_all, _ = ct.stability_margins(L, returnall=True)
        np.testing.assert_allclose(np.sort(am[i].pm_frequencies),
                                   np.sort(wgc_all), rtol=1e-6)
        np.testing.assert_allclose(
            fr[i].frdata, ct.frequency_response(L, omega).frdata,
            rtol=1e-12)


def test_blocks_of_members_give_the_single_results(monkeypatch):
    """Small blocks (members split over many stacked calls, a block
    boundary inside a structure group) change nothing."""
    from wavecontrol.linear import batch as batch_mod, batch_margins
    pairs = members(11, seed=9)
    loops = [p[0] for p in pairs]
    loops.insert(4, ct.tf([2.0], [1, 3, 3, 1]))        # another group
    monkeypatch.setattr(batch_margins, "_BLOCK", 3)
    monkeypatch.setattr(batch_mod, "_BLOCK_POINTS", 4 * 1000)
    fr = batch_frequency_response(loops)
    am = batch_allmargin(loops)
    sm = batch_stability_margins(loops)
    assert am.fallback == [4] and sm.fallback == [4]
    for i, L in enumerate(loops):
        np.testing.assert_allclose(
            fr[i].frdata, wc.frequency_response(L, fr[i].omega).frdata,
            rtol=1e-12)
        _same_margins(am[i], wc.allmargin(L))
        _close(sm[i][:5], wc.stability_margins(L)[:5], 1e-9)


def test_lightly_damped_member_among_others():
    """A loop with a lightly damped resonance (its grid gets the dense
    points around the pole) searched in the same stack as FOPDT+PI loops
    of its size: each member as by its single call, and the resonance's
    gain crossovers those of the closed form."""
    res = 0.1 * ct.tf([1.0], [1.0, 0.02, 1.0]) * wc.exp(-0.2 * s)
    loops = [p[0] for p in members(3, seed=8)]
    loops.insert(1, res)
    am = batch_allmargin(loops)
    sm = batch_stability_margins(loops)
    assert am.fallback == [] and sm.fallback == []
    for i, L in enumerate(loops):
        _same_margins(am[i], wc.allmargin(L))
        _close(sm[i][:5], wc.stability_margins(L)[:5], 1e-9)

    def mag(w):
        return 0.1 / abs(1 - w ** 2 + 0.02j * w)
    for w in am[1].pm_frequencies:
        assert mag(w) == pytest.approx(1.0, rel=1e-10)
    assert am[1].pm_frequencies.size == 2      # either side of w = 1


def test_members_of_other_sizes_frequency_response():
    """SISO, 2 x 3 and delay-free members in one call: one group each,
    every response the single one (shape included)."""
    loop = members(1)[0][0]
    mimo = wc.delayss(-np.diag([1.0, 2.0]), np.ones((2, 3)),
                      [[1.0, 0.0], [0.5, 1.0]], None,
                      [(0.4, 0.2 * np.eye(2))])
    free = ct.tf([1.0], [1.0, 1.0])
    omega = np.logspace(-2, 1, 40)
    fr = batch_frequency_response([loop, mimo, free, loop], omega)
    assert [f.frdata.shape for f in fr] == [(1, 1, 40), (2, 3, 40),
                                            (1, 1, 40), (1, 1, 40)]
    for sys, f in zip([loop, mimo, free, loop], fr):
        np.testing.assert_allclose(
            f.frdata, wc.frequency_response(sys, omega).frdata, rtol=1e-12)
    np.testing.assert_allclose(fr[2].frdata,
                               ct.frequency_response(free, omega).frdata,
                               rtol=1e-12)


def test_mixed_structures_grouped():
    fo = members(3, seed=4)
    two = second_order_two_delays(1.0, 3.0, 0.5, 0.2, 0.3)
    free = ct.tf([2.0], [1, 3, 3, 1])
    long = 0.5 * wc.exp(-2.0 * s) / s      # > 10 -180 deg crossovers
    loops = [fo[0][0], two[0], free, fo[1][0], long, fo[2][0]]
    am = batch_allmargin(loops)
    sm = batch_stability_margins(loops)
    fr = batch_frequency_response(loops)
    assert am.fallback == [2, 4] and sm.fallback == [2, 4]
    assert am[4].n_gain_margins > 10
    for i, L in enumerate(loops):
        _same_margins(am[i], wc.allmargin(L))
        ref = wc.stability_margins(L)
        _close(sm[i][:5], ref[:5], 1e-9)
        np.testing.assert_allclose(
            fr[i].frdata, wc.frequency_response(L, fr[i].omega).frdata,
            rtol=1e-12)
    # the shared grid covers every member's own default band
    for L in loops:
        own = wc.frequency_response(L).omega
        assert fr[0].omega[0] <= own[0] * (1 + 1e-12)
        assert fr[0].omega[-1] >= own[-1] * (1 - 1e-12)


def test_mimo_and_discrete_frequency_responses():
    rng = np.random.default_rng(3)
    mimo = []
    for x in rng.uniform(0.1, 1, 4):       # x' = A x + B u + a1 x(t - x)
        A = -np.diag(rng.uniform(1, 3, 3))
        mimo.append(wc.delayss(A, rng.standard_normal((3, 2)),
                               rng.standard_normal((2, 3)), None,
                               [(x, 0.3 * rng.standard_normal((3, 3)))]))
    fr = batch_frequency_response(mimo)
    for m, f in zip(mimo, fr):
        np.testing.assert_allclose(
            f.frdata, wc.frequency_response(m, f.omega).frdata, rtol=1e-12,
            atol=1e-14 * np.abs(f.frdata).max())
    z = ct.tf([1, 0], [1], dt=0.1)
    disc = [0.5 / (z - 0.8) * wc.delay(3, dt=0.1),
            0.2 / (z - 0.5) * wc.delay(1, dt=0.1)]
    frd = batch_frequency_response(disc)
    assert frd[0].omega[-1] == pytest.approx(np.pi / 0.1)
    for m, f in zip(disc, frd):
        np.testing.assert_allclose(
            f.frdata, wc.frequency_response(m, f.omega).frdata, rtol=1e-12)
    am = batch_allmargin(disc)
    assert am.fallback == [0, 1]
    for m, a in zip(disc, am):
        _same_margins(a, wc.allmargin(m))


# --------------------------------------------------------------- budgets

def test_timeout_leaves_members_out_and_says_so():
    loops = [p[0] for p in members(4, seed=2)]
    for func in (batch_frequency_response, batch_allmargin,
                 batch_stability_margins):
        with pytest.warns(RuntimeWarning, match="members 0, 1, 2, 3"):
            res = func(loops, timeout=1e-9)
        assert not res.complete and res.not_done == [0, 1, 2, 3]
        assert all(r is None for r in res)
    res = batch_allmargin(loops, timeout=None)
    assert res.complete and res.not_done == [] and None not in res


# --------------------------------------------------------------- errors

def test_error_paths():
    loop = members(1)[0][0]
    for func in (batch_frequency_response, batch_allmargin,
                 batch_stability_margins):
        with pytest.raises(ValueError, match="systems is empty"):
            func([])
        with pytest.raises(TypeError, match=r"systems\[1\]"):
            func([loop, "not a system"])
        with pytest.raises(TypeError, match="list or tuple of systems"):
            func(loop)
        z = ct.tf([1, 0], [1], dt=0.1)
        with pytest.raises(ValueError, match=r"systems\[1\].*timebase"):
            func([loop, 0.5 / (z - 0.8)])
        with pytest.raises((TypeError, ValueError), match="timeout"):
            func([loop], timeout=-1.0)
        with pytest.raises(TypeError, match="timeout"):
            func([loop], timeout="1 s")
    mimo = wc.delayss(-np.eye(2), np.eye(2), np.eye(2), None,
                      [(0.1, 0.5 * np.eye(2))])
    for func in (batch_allmargin, batch_stability_margins):
        with pytest.raises(ValueError, match=r"systems\[1\] must be SISO"):
            func([loop, mimo])
    for bad in ([], [-1.0, 1.0], [np.nan, 1.0], "fast"):
        with pytest.raises((TypeError, ValueError), match="omega"):
            batch_frequency_response([loop], bad)
    with pytest.raises(ValueError, match="omega or omega_num"):
        batch_frequency_response([loop], [1.0, 2.0], omega_num=10)
    with pytest.raises(ValueError, match="omega_num"):
        batch_frequency_response([loop], omega_num=1)
    with pytest.raises(ValueError, match="Nyquist"):
        batch_frequency_response([0.5 / (ct.tf([1, 0], [1], dt=0.1) - 0.8)],
                                 [1.0, 40.0])


def test_batch_allmargin_plot_draws_the_loop():
    """The Bode plot of a batch result (its response built when plotted)
    is the loop's closed form on the searched grid."""
    loop, exact = members(2, seed=6)[1]
    m = batch_allmargin([members(1)[0][0], loop])[1]
    cplt = m.plot()
    w, mag = cplt.lines[0, 0][0].get_data()
    np.testing.assert_allclose(mag, np.abs(exact(w)), rtol=1e-10)
    assert w[0] == pytest.approx(m.omega_limits[0], rel=1e-12)
    assert w[-1] == pytest.approx(m.omega_limits[1], rel=1e-12)
    w2, ph = cplt.lines[1, 0][0].get_data()
    np.testing.assert_allclose(np.exp(1j * np.radians(ph)),
                               np.exp(1j * np.angle(exact(w2))), atol=1e-9)
    assert m.plot().lines.shape == (2, 1)      # plotted again: same data


def test_error_paths_non_linear_and_ill_posed_members():
    """A non-linear member is refused with the way to linearise it (the
    batch functions take no operating point); a member whose analysis
    fails is named by its index in `systems`."""
    loop = members(1)[0][0]
    nl = ct.nlsys(lambda t, x, u, p: -x + np.sin(u),
                  lambda t, x, u, p: x, states=1, inputs=1, outputs=1)
    for func in (batch_frequency_response, batch_allmargin,
                 batch_stability_margins):
        for bad in (nl, wc.exp(-0.2 * s) * nl):
            with pytest.raises(ValueError, match=r"systems\[1\].*"
                               r"wavecontrol\.linearize"):
                func([loop, bad])
    improper = ct.tf([1.0, 1.0, 1.0], [1.0, 1.0])
    for func in (batch_frequency_response, batch_allmargin,
                 batch_stability_margins):
        with pytest.raises(ValueError, match=r"systems\[1\] .*no state-space form.*non-proper"):
            func([loop, improper])
    z2 = ct.tf([1, 0], [1], dt=0.2)
    z1 = ct.tf([1, 0], [1], dt=0.1)
    with pytest.raises(ValueError, match=r"systems\[1\] has timebase "
                       r"dt=0\.2"):
        batch_frequency_response([0.5 / (z1 - 0.8), 0.5 / (z2 - 0.8)])
    neutral = -1.0 * wc.exp(-0.1 * s) * ct.tf([1.0], [1.0])   # 1 + L = 0
    with pytest.raises(ValueError, match=r"batch_allmargin: systems\[2\]"):
        batch_allmargin([ct.tf([1.0], [1.0, 1.0]), loop, neutral])
    with pytest.raises(ValueError, match="omega"):
        batch_frequency_response([loop], [1.0, np.inf])


def test_members_not_mutated_and_exported():
    loop = members(1)[0][0]
    before = (loop.core.A.copy(), np.array(loop.delays).copy())
    batch_allmargin([loop])
    assert np.array_equal(loop.core.A, before[0])
    assert np.array_equal(np.array(loop.delays), before[1])
    assert wc.batch_allmargin is batch_allmargin
    assert wc.batch_frequency_response is batch_frequency_response
    assert wc.batch_stability_margins is batch_stability_margins


def test_an_ensemble_is_taken_as_its_members():
    """`batch_*` of an Ensemble (as a user passes the object whose members
    they built) equal the single calls on its members, and the ensemble's
    own methods."""
    pts = [dict(K=K, L=L) for K, L in ((0.5, 0.2), (1.0, 0.9), (2.0, 0.4))]
    ens = wc.ensemble(lambda K, L: fopdt_pi(K, 4.0, L)[0], pts)
    single = [wc.stability_margins(m) for m in ens.members]
    assert batch_stability_margins(ens) == single
    assert ens.stability_margins() == single
    am = batch_allmargin(ens)
    for m, a in zip(ens.members, am):
        np.testing.assert_array_equal(a.gain_margins,
                                      wc.allmargin(m).gain_margins)
    fr = batch_frequency_response(ens, [0.1, 1.0])
    for (loop, exact), r in zip((fopdt_pi(p["K"], 4.0, p["L"])
                                 for p in pts), fr):
        np.testing.assert_allclose(np.asarray(r.complex).ravel(),
                                   exact([0.1, 1.0]), rtol=1e-12)
