"""`Ensemble.step_info` and the automatic horizon on the members' own
steps (`wavecontrol.ensemble.own_info`): against each member's single
`wc.step_info` / `wc.step_response` call and closed forms; members that
do not settle; the refusals (the shared step then runs, saying why) and
the error paths."""

import warnings

import numpy as np
import control as ct
import pytest

import wavecontrol as wc

from test_ensemble import fopdt_pi, random_points
from test_own_steps import dead_time_lag

KEYS = ("RiseTime", "SettlingTime", "SettlingMin", "SettlingMax",
        "Overshoot", "Undershoot", "Peak", "PeakTime", "SteadyStateValue")
#: without the peak's time: on a monotone response it is where the flat
#: end first comes within 1e-12 of its maximum (moved far by rounding)
NO_PEAK_TIME = KEYS[:7] + KEYS[8:]


def assert_same_info(got, ref, rtol, atol=1e-12, keys=KEYS):
    for k in keys:
        a, b = got[k], ref[k]
        if np.isnan(b):
            assert np.isnan(a), k
        else:
            assert a == pytest.approx(b, rel=rtol, abs=atol), k


def assert_same_response(r, ref):
    """The same grid up to the steps' rounding drift (the final time is
    the last step's end: within 1e-6 relative, `own_steps`), the outputs
    within 1e-9 plus what that shift of the grid moves them by."""
    assert r.t.size == ref.t.size
    dt = np.max(np.abs(r.t - ref.t))
    assert dt <= 1e-6 * ref.t[-1]
    y = np.asarray(ref.y).reshape(-1, ref.t.size)
    slope = np.max(np.abs(np.diff(y, axis=1) / np.diff(ref.t)))
    assert np.max(np.abs(r.y - ref.y)) <= 1e-9 + 2 * slope * dt
    assert r.message == ref.message and r.success == ref.success


def single_response(m):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return wc.step_response(m)


def single_info(m, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return wc.step_info(m, *args, **kwargs)


@pytest.mark.parametrize("T", [40.0, None, np.linspace(0, 40, 401)],
                         ids=["final", "auto", "array"])
def test_step_info_equals_the_single_calls(T):
    pts = random_points(8, seed=31)
    ens = wc.ensemble(fopdt_pi, pts)
    S = ens.step_info(T)
    assert S.stepping == "own" and S.stepping_note == ""
    for m, s in zip(ens.members, S):
        assert_same_info(s, single_info(m, T), 1e-9)


def test_very_different_horizons_and_the_threshold():
    # lags from 0.05 to 200 time units: the single horizons differ 1000-fold
    members = [dead_time_lag(1.0, Tc, L) for Tc, L in
               [(0.05, 0.01), (2.0, 0.5), (200.0, 3.0)]]
    ens = wc.ensemble(members)
    R = ens.step_response()
    assert R.stepping == "own"
    ends = []
    for m, r in zip(members, R):
        assert_same_response(r, wc.step_response(m))
        ends.append(r.t[-1])
    assert ends[2] > 500 * ends[0]
    for thr in (0.02, 0.005):
        S = ens.step_info(SettlingTimeThreshold=thr,
                          RiseTimeLimits=(0.05, 0.95))
        for m, s in zip(members, S):
            assert_same_info(s, single_info(
                m, SettlingTimeThreshold=thr, RiseTimeLimits=(0.05, 0.95)),
                1e-9, keys=NO_PEAK_TIME)


def test_dead_time_lag_closed_form():
    # y = K (1 - e^{-(t - L)/T}) after L: rise time T ln 9, settling time
    # L + T ln(1/0.02), steady state K, no overshoot
    pts = [(1.0, 2.0, 0.7), (1.5, 0.8, 1.3), (-2.0, 5.0, 0.2)]
    ens = wc.ensemble([dead_time_lag(*p) for p in pts])
    for T in (None, 60.0):
        S = ens.step_info(T)
        assert S.stepping == "own"
        for (K, Tc, L), s in zip(pts, S):
            assert s["RiseTime"] == pytest.approx(Tc * np.log(9), rel=1e-5)
            assert s["SettlingTime"] == pytest.approx(
                L + Tc * np.log(50), rel=1e-5)
            assert s["SteadyStateValue"] == pytest.approx(K, rel=1e-12)
            # (in percent: the integration's error above K at most)
            assert s["Overshoot"] == pytest.approx(0.0, abs=1e-3)


def oscillator(w, tau, zeta=0.0):
    """An oscillator driven by the delayed step; undamped (zeta 0) it
    never settles (the single run stops it as oscillating)."""
    core = ct.ss([[0, 1], [-w * w, -2 * zeta * w]], [[0, 0], [0, w * w]],
                 [[1, 0], [0, 0]], [[0, 0], [1, 0]])
    return wc.DelaySystem(core, [tau])


def unstable(a, tau):
    """x' = a x + a w, w the delayed step (and a decaying second state):
    grows without bound."""
    core = ct.ss([[a, 0], [0, -1]], [[0, a], [0, 0]], [[1, 0], [0, 0]],
                 [[0, 0], [1, 0]])
    return wc.DelaySystem(core, [tau])


def test_members_that_do_not_settle_say_what_their_single_calls_say():
    members = [oscillator(1.0, 0.5, zeta=0.5), oscillator(1.3, 0.4),
               unstable(0.3, 0.2)]
    ens = wc.ensemble(members)
    with pytest.warns(UserWarning) as got:
        R = ens.step_response()
    assert R.stepping == "own"
    texts = [str(w.message) for w in got]
    assert all(w.filename == __file__ for w in got)     # the caller's line
    assert any("2 members (1, 2)" in t for t in texts)
    for m, r in zip(members, R):
        assert_same_response(r, single_response(m))
    assert "did not settle" in R[1].message
    assert "grows without bound" in R[2].message
    with pytest.warns(UserWarning) as got:
        S = ens.step_info()
    assert all(w.filename == __file__ for w in got)
    for m, s in zip(members[:2], S):
        assert_same_info(s, single_info(m), 1e-9)
    # the growing member's extremes are at its end, which moves with the
    # steps' rounding drift (1e-6 relative at most, `own_steps`), growing
    # with it
    assert_same_info(S[2], single_info(members[2]), 1e-6)


def test_the_budget_of_steps_is_the_single_runs(monkeypatch):
    # a budget of 50 steps: the slow member spends it, as its single run
    from wavecontrol.sim import horizon
    monkeypatch.setattr(horizon, "MAX_STEPS", 50)
    members = [oscillator(3.0, 0.1, zeta=0.7), oscillator(2.0, 0.3)]
    ens = wc.ensemble(members)
    with pytest.warns(UserWarning, match="budget"):
        R = ens.step_response()
    for m, r in zip(members, R):
        assert_same_response(r, single_response(m))
    assert "budget" in R[1].message


def test_fallbacks_say_why_and_agree_with_the_single_calls():
    # outputs read from the delay line, and two inputs: the shared step
    members = [dead_time_lag(1.0, 2.0, 0.7, delay_first=False),
               dead_time_lag(2.0, 1.0, 0.3, delay_first=False)]
    ens = wc.ensemble(members)
    S = ens.step_info(30.0)
    assert S.stepping == "shared"
    assert "outputs read the delay lines" in S.stepping_note
    for m, s in zip(members, S):
        # (the shared step: within the integration tolerance; the
        # overshoot is in percent)
        assert_same_info(s, single_info(m, 30.0), 1e-4, atol=1e-3,
                         keys=NO_PEAK_TIME)
    with pytest.raises(ValueError, match="steps='own', but the members' "
                       "outputs read"):
        ens.step_response(steps="own")
    pts = random_points(3, seed=2)
    fo = wc.ensemble(fopdt_pi, pts)
    R = fo.step_response(initial_state=[0.1, 0.0])
    assert R.stepping == "shared" and "initial state" in R.stepping_note
    T = fo.step_info(table=True)
    assert T.attrs["stepping"] == "own" and len(T) == 3
    assert T["SettlingTime"].tolist() == [s["SettlingTime"]
                                          for s in fo.step_info()]


def test_aliases_and_the_number_of_points():
    pts = random_points(3, seed=21)
    ens = wc.ensemble(fopdt_pi, pts)
    S = ens.step_info(T=30.0)
    assert S.stepping == "own"
    R = ens.step_response(T=25.0, T_num=77)
    assert R.stepping == "own"
    for m, s, r in zip(ens.members, S, R):
        assert_same_info(s, single_info(m, 30.0), 1e-9)
        ref = wc.step_response(m, 25.0, timepts_num=77)
        assert r.t.size == 77
        np.testing.assert_array_equal(r.t, ref.t)       # the final time
        assert np.max(np.abs(r.y - ref.y)) < 1e-9
    R = ens.step_response(rtol=1e-9, atol=1e-12)
    assert R.stepping == "own"
    for m, r in zip(ens.members, R):
        assert_same_response(r, wc.step_response(m, rtol=1e-9, atol=1e-12))
    with pytest.raises(TypeError, match="give timepts or T, not both"):
        ens.step_info(10.0, T=10.0)


def test_shared_step_is_kept():
    pts = random_points(3, seed=8)
    ens = wc.ensemble(fopdt_pi, pts)
    S = ens.step_info(40.0, steps="shared")
    O = ens.step_info(40.0)
    assert S.stepping == "shared" and O.stepping == "own"
    for s, o in zip(S, O):
        assert_same_info(s, o, 1e-4, atol=1e-3, keys=NO_PEAK_TIME)


def test_error_paths_are_the_single_calls():
    pts = random_points(2, seed=3)
    ens = wc.ensemble(fopdt_pi, pts)
    m = ens.members[0]
    cases = [((-1.0,), {}), ((np.inf,), {}), (("10",), {}),
             ((), dict(SettlingTimeThreshold=1.5)),
             ((), dict(RiseTimeLimits=(0.9, 0.1))),
             ((), dict(timepts_num=1))]
    for args, kw in cases:
        with pytest.raises((ValueError, TypeError)) as single:
            wc.step_info(m, *args, **kw)
        with pytest.raises(type(single.value)) as got:
            ens.step_info(*args, **kw)
        assert str(single.value) in str(got.value)
    with pytest.raises(ValueError, match="steps must be 'auto', 'own' or "
                       "'shared'"):
        ens.step_info(steps="mine")
    with pytest.raises(ValueError, match="final time must be finite"):
        ens.step_response(-2.0)
    nl = wc.ensemble([wc.DelaySystem(ct.nlsys(
        lambda t, x, u, p: -x + u[1], lambda t, x, u, p: [x[0], u[0]],
        inputs=2, outputs=2, states=1), [0.5])] * 2, linear=False)
    with pytest.raises(ValueError, match="steps='own', but the members' "
                       "cores are not linear"):
        nl.step_info(10.0, steps="own")
    members = list(ens.members)
    ens.step_info()
    assert list(ens.members) == members         # nothing mutated


def test_an_integrator_and_a_member_that_never_moves():
    # an integrator (no DC gain: the single run watches for a ramp) and a
    # member whose output the step never reaches (shown over 5 time units)
    integrator = wc.DelaySystem(ct.ss(
        [[0, 0], [0, -1]], [[0, 1.0], [0, 0]], [[1, 0], [0, 0]],
        [[0, 0], [1, 0]]), [0.5])
    still = wc.DelaySystem(ct.ss(
        [[-1, 0], [0, -2]], [[0, 0], [0, 0]], [[1, 0], [0, 0]],
        [[0, 0], [1, 0]]), [0.3])
    members = [integrator, still, oscillator(1.0, 0.2, zeta=0.6)]
    ens = wc.ensemble(members)
    R = ens.step_response()
    S = ens.step_info()
    assert R.stepping == S.stepping == "own"
    for m, r, s in zip(members, R, S):
        assert_same_response(r, single_response(m))
        assert_same_info(s, single_info(m), 1e-9)
    # the integrator's ramp: y = t - 0.5 after its delay
    np.testing.assert_allclose(R[0].y[0, 0, -1], R[0].t[-1] - 0.5,
                               rtol=1e-9)
    assert R[1].t[-1] == 5.0 and np.all(R[1].y == 0)
