"""Ensemble members on their own steps (`wavecontrol.ensemble.own_steps`):
against each member's own `wc.simulate` run, the shared step and closed
forms; the eligibility refusals (the shared step then runs, saying why)
and the error paths."""

import numpy as np
import control as ct
import pytest

import wavecontrol as wc
from wavecontrol.ensemble import own_iteration, own_steps

from test_ensemble import fopdt_pi, random_points, sopdt_pi

T60 = np.linspace(0, 60, 301)
TIGHT = dict(rtol=1e-9, atol=1e-12)


def dead_time_lag(K, T, L, delay_first=True):
    """K e^{-Ls}/(Ts+1) open loop: the delay before the lag (the output a
    state) or after it (the output the delayed value itself)."""
    lag = wc.tf(K, [T, 1])
    return lag * wc.delay(L) if delay_first else wc.delay(L) * lag


def test_members_agree_with_their_own_tight_runs():
    pts = random_points(6, seed=5)
    ens = wc.ensemble(fopdt_pi, pts)
    R = ens.simulate(T60, 1.0, **TIGHT)
    assert R.stepping == "own" and R.stepping_note == ""
    for m, r in zip(ens.members, R):
        ref = wc.simulate(m, T60, 1.0, **TIGHT)
        assert np.max(np.abs(r.y - ref.y)) < 2e-8
        assert np.max(np.abs(r.x - ref.x)) < 2e-8
        assert r.success and r.message == ref.message


def test_default_tolerance_against_single_runs_shared_step_and_exact():
    # the single runs and the shared step are independent references
    # within their own tolerance of the exact (tight) responses
    pts = random_points(5, seed=17)
    ens = wc.ensemble(fopdt_pi, pts)
    R = ens.step_response(T60)
    S = ens.step_response(T60, steps="shared")
    assert R.stepping == "own" and S.stepping == "shared"
    for m, r, s in zip(ens.members, R, S):
        single = wc.step_response(m, T60)
        exact = wc.step_response(m, T60, **TIGHT)
        assert np.max(np.abs(r.y - exact.y)) < 1.5e-6
        assert np.max(np.abs(r.y - single.y)) < 3e-6
        assert np.max(np.abs(r.y - s.y)) < 3e-6
        assert r.trace_labels == single.trace_labels
        assert np.shape(r.outputs) == np.shape(single.outputs)


@pytest.mark.parametrize("delay_first", [True, False])
def test_dead_time_first_order_closed_form(delay_first):
    # y = K (1 - e^{-(t - L)/T}) for t > L, 0 before; delay_first=False
    # reads the output from the delay line itself (right limits at L)
    pts = [dict(K=1.0, T=2.0, L=0.7), dict(K=1.5, T=0.8, L=1.3),
           dict(K=0.6, T=5.0, L=0.25)]
    ens = wc.ensemble([dead_time_lag(**p, delay_first=delay_first)
                       for p in pts])
    t = np.linspace(0, 12, 241)
    R = ens.step_response(t, rtol=1e-9, atol=1e-12)
    assert R.stepping == "own"
    for p, r in zip(pts, R):
        K, T, L = p["K"], p["T"], p["L"]
        exact = np.where(t > L, K * (1 - np.exp(-np.maximum(t - L, 0) / T)),
                         0.0)
        assert np.max(np.abs(r.y - exact)) < 1e-8


def test_method_of_steps_with_a_constant_history():
    # x' = -x(t - tau), x = 1 before 0: tau = 1: x(2) = -1/2, x(3) = -1/6;
    # tau = 2: x = 1 - t on [0, 2], then -1 - s + s^2/2 (s = t - 2)
    def member(tau):
        core = ct.ss([[0.0]], [[-1.0]], [[1.0]], [[0.0]])
        return wc.DelaySystem(core, [tau])
    ens = wc.ensemble([member(1.0), member(2.0)])
    R = ens.simulate([0, 1, 2, 3, 4], 0, history=1.0, rtol=1e-10,
                     atol=1e-13)
    assert R.stepping == "own"
    np.testing.assert_allclose(R[0].states[0][:4], [1, 0, -0.5, -1 / 6],
                               atol=1e-9)
    np.testing.assert_allclose(R[1].states[0], [1, 0, -1, -1.5, -1],
                               atol=1e-9)


def test_per_member_initial_states_and_histories():
    pts = random_points(3, seed=8)
    ens = wc.ensemble(fopdt_pi, pts)
    x0 = [np.array([0.3, -0.2]), np.array([0.0, 1.0]), 0.5]
    hist = [np.array([0.1, 0.1]), 0.0, np.array([-1.0, 2.0])]
    R = ens.simulate(T60, 1.0, initial_state=x0, history=hist, **TIGHT)
    assert R.stepping == "own"
    for m, r, a, h in zip(ens.members, R, x0, hist):
        ref = wc.simulate(m, T60, 1.0, initial_state=a, history=h, **TIGHT)
        assert np.max(np.abs(r.y - ref.y)) < 2e-8


@pytest.mark.parametrize("case", ["callable input", "varying input",
                                  "other sizes", "option", "nonlinear",
                                  "callable history"])
def test_ineligible_members_fall_back_to_the_shared_step(case):
    pts = random_points(3, seed=2)
    members = [fopdt_pi(**p) for p in pts]
    kw, args = dict(TIGHT), {"inputs": 1.0}
    if case == "callable input":
        args["inputs"] = lambda t: [1.0 if t >= 1 else 0.0]
    elif case == "varying input":
        args["inputs"] = np.minimum(T60 / 10, 1.0)
    elif case == "other sizes":
        members[1] = sopdt_pi(**pts[1])
    elif case == "option":
        kw["method"] = "dopri5"
    elif case == "nonlinear":
        members = [wc.DelaySystem(ct.nlsys(
            lambda t, x, u, p: -x + u[1] + np.tanh(u[0]),
            lambda t, x, u, p: [x[0], x[0]], inputs=2, outputs=2,
            states=1), [0.5])
            for _ in range(2)]
    ens = wc.ensemble(members)
    if case == "callable history":
        with pytest.raises(TypeError, match="callable is not supported"):
            ens.simulate(T60, 1.0, history=lambda t: [0.0, 0.0])
        return
    R = ens.simulate(T60, **args, **kw)
    assert R.stepping == "shared" and R.stepping_note
    with pytest.raises(ValueError, match="steps='own', but"):
        ens.simulate(T60, **args, steps="own", **kw)
    for m, r in zip(members, R):
        ref = wc.simulate(m, T60, **args, **kw)
        assert np.max(np.abs(np.asarray(r.y) - ref.y)) < 1e-6


def test_eligibility_reasons():
    pts = random_points(2, seed=4)
    ens = wc.ensemble(fopdt_pi, pts)
    s, mats = ens._systems, ens._data
    assert own_steps.eligible(s, mats, 1.0, 60.0, {}) == ""
    assert "vary in time" in own_steps.eligible(s, mats, lambda t: 1.0,
                                                60.0, {})
    assert "shared step" in own_steps.eligible(s, mats, 1.0, 60.0,
                                               {"fixed_step": 0.1})
    assert "not linear" in own_steps.eligible(s, None, 1.0, 60.0, {})
    neutral = []
    for A, B, C, D in mats:
        D = D.copy()
        D[1:, 1:] = 0.5         # (one output, one input: z depends on w)
        neutral.append((A, B, C, D))
    assert "neutral" in own_steps.eligible(s, neutral, 1.0, 60.0, {})
    stiff = [(A - 1e3 * np.eye(A.shape[0]), B, C, D) for A, B, C, D in mats]
    assert "stiff" in own_steps.eligible(s, stiff, 1.0, 60.0, {})
    free = wc.ensemble([ct.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]])] * 2)
    assert "no delays" in own_steps.eligible(free._systems, free._data,
                                             1.0, 60.0, {})
    R = free.simulate(T60, 1.0)
    assert R.stepping == "shared" and "no delays" in R.stepping_note


def test_step_response_options_of_the_shared_step():
    # (without timepts: the members' own horizons, tests/ensemble/
    # test_own_info.py)
    ens = wc.ensemble(fopdt_pi, random_points(2, seed=6))
    R = ens.step_response(history=0.0)
    assert R.stepping == "shared" and "history" in R.stepping_note
    with pytest.raises(ValueError, match="steps='own', but the options "
                       r"\['history'\]"):
        ens.step_response(steps="own", history=0.0)
    R = ens.step_response(T60, timepts_num=None, steps="auto")
    assert R.stepping == "shared" and "timepts_num" in R.stepping_note


def test_failures_per_member_as_their_own_runs():
    # an unstable member (positive feedback) blows up; the others finish
    stable = fopdt_pi(1.0, 3.0, 0.5)
    unstable = wc.feedback(wc.tf(1.0, [3, 1]) * wc.delay(0.5)
                           * wc.tf([20, 10], [1, 0]), 1)
    ens = wc.ensemble([stable, unstable])
    R = ens.simulate(T60, 1.0, max_abs=1e3)
    assert R.stepping == "own"
    ref = wc.simulate(unstable, T60, 1.0, max_abs=1e3)
    assert R[0].success and not R[1].success
    assert "max_abs" in R[1].message and not ref.success
    assert R[1].t.size == ref.t.size
    with pytest.warns(RuntimeWarning, match="stopped early"):
        S = ens.step_response(T60, rtol=1e-6)
    assert np.isnan(np.asarray(S[1].y).reshape(-1)[-1]) and S[0].success
    R = ens.simulate(T60, 1.0, max_steps=5)
    assert not R[0].success and "max_steps = 5" in R[0].message
    assert R[0].t.size == wc.simulate(stable, T60, 1.0, max_steps=5).t.size


def test_error_paths_of_the_own_steps():
    ens = wc.ensemble(fopdt_pi, random_points(2, seed=9))
    with pytest.raises(ValueError, match="steps must be"):
        ens.simulate(T60, 1.0, steps="mine")
    with pytest.raises(ValueError, match="steps must be"):
        ens.step_response(T60, steps=None)
    with pytest.raises(ValueError, match="rtol"):
        ens.simulate(T60, 1.0, rtol=-1.0)
    with pytest.raises(TypeError, match="timepts is missing"):
        ens.simulate(None, 1.0)
    with pytest.raises(ValueError, match="increasing"):
        ens.simulate([0.0, 2.0, 1.0], 1.0)
    with pytest.raises(ValueError, match="initial_state has 3"):
        ens.simulate(T60, 1.0, initial_state=[1.0, 2.0, 3.0])
    members = list(ens.members)
    ens.simulate(T60, 1.0)
    assert list(ens.members) == members         # nothing mutated


def test_each_member_takes_its_single_runs_steps_and_breakpoints(
        monkeypatch):
    monkeypatch.setattr(own_steps, "COMPACT", False)    # keep every piece
    pts = random_points(4, seed=12)
    ens = wc.ensemble(fopdt_pi, pts)
    N = len(pts)
    o = own_steps.OwnSteps(ens._systems, ens._data, 1.0, np.zeros((N, 2)),
                           np.zeros((N, 2)), T60).run()
    assert o.success.all() and np.all(o.t == 60.0)
    for k in range(N):              # follow each member's linked pieces
        p, mine = k, []
        while p >= 0:
            mine.append(p)
            p = o.nxt[p]
        ends = o.pt1[mine[1:]]
        # the step ends of the member's own simulate run (its monitor)
        single = []
        wc.simulate(ens.members[k], T60, 1.0,
                    monitor=lambda t, t_new, v: single.append(t_new))
        assert ends.size == len(single)
        np.testing.assert_allclose(ends, single, rtol=1e-4)
        L = pts[k]["L"]
        assert np.max(np.diff(o.pt1[mine])) > 2 * L     # over the delay
        # its own breakpoints t0 + j L (level 5) are step ends
        for b in wc.sim.breakpoints.propagate_breakpoints(
                0.0, 60.0, np.array([L]), neutral=False, max_level=5,
                max_count=500):
            assert np.min(np.abs(ends - b)) < 1e-12


def test_shared_breakpoint_propagation_equals_each_members_own():
    from wavecontrol.sim.breakpoints import propagate_breakpoints
    # one distinct delay (propagated all at once) and several: tiny
    # delays whose sums merge, a delay just past the span and one within
    # its rounding, levels cut by the span and by max_count
    tau = np.array([[0.3, 0.3], [1.7, 1.7], [0.25, 0.6], [7.0, 7.0],
                    [30.0, 30.0], [0.2, 0.9], [1e-12, 1e-12],
                    [4e-12, 4e-12], [10.0, 10.0], [10.0 + 5e-14] * 2,
                    [10.0 + 1e-9] * 2, [3.3, 3.3], [0.1, 0.1]])
    for t0, t_end in ((1.0, 11.0), (0.0, 60.0), (-2.0, -1.5)):
        for max_count in (500, 3, 1, 0):
            got = own_steps._member_breakpoints(t0, t_end, tau, max_count)
            for k, b in enumerate(got):
                ref = propagate_breakpoints(t0, t_end, tau[k],
                                            neutral=False, max_level=5,
                                            max_count=max_count)
                np.testing.assert_array_equal(b, ref)


def test_mimo_step_traces_agree_with_single_step_responses():
    # two inputs (one with direct feedthrough), an output reading the
    # delay line: one trace per input, as wc.step_response gives them
    def member(a, tau):
        core = ct.ss([[-a, 0.3], [0.0, -1.0]],
                     [[1.0, 0.0, 0.5], [0.0, 1.0, 0.0]],
                     [[1.0, 0.0], [0.0, 1.0], [1.0, 0.0]],
                     [[0.0, 0.0, 0.0], [0.0, 0.2, 1.0], [0.0, 1.0, 0.0]])
        return wc.DelaySystem(core, [tau])
    members = [member(1.0, 0.4), member(2.5, 1.1)]
    t = np.linspace(0, 8, 161)
    R = wc.ensemble(members).step_response(t, **TIGHT)
    assert R.stepping == "own"
    for m, r in zip(members, R):
        ref = wc.step_response(m, t, **TIGHT)
        assert np.shape(r.outputs) == np.shape(ref.outputs) == (2, 2, 161)
        assert np.max(np.abs(r.outputs - ref.outputs)) < 1e-9
        assert np.max(np.abs(r.states - ref.states)) < 1e-9
        assert r.trace_labels == ref.trace_labels
        np.testing.assert_array_equal(r.inputs, ref.inputs)


def lag_with_delayed_feedback(tau):
    """x' = -x + u + x(t - tau) / 2, y = x."""
    return wc.DelaySystem(ct.ss(-1, [[1, .5]], [[1], [1]], 0), [tau])


def test_a_tiny_delay_keeps_the_other_members_breakpoints():
    # one member's delay of 1e-12 once merged away the levels 2..5 of the
    # others (one propagation over span / smallest delay for all)
    T = np.linspace(0, 5, 51)
    members = [lag_with_delayed_feedback(1e-12),
               lag_with_delayed_feedback(0.5)]
    ens = wc.ensemble(members)
    o = own_steps.OwnSteps(ens._systems, ens._data, 1.0, np.zeros((2, 1)),
                           np.zeros((2, 1)), T)
    ref = wc.sim.breakpoints.propagate_breakpoints(
        0.0, 5.0, np.array([0.5]), neutral=False, max_level=5,
        max_count=500)
    # (then t_end)
    np.testing.assert_array_equal(o.bps[1][np.isfinite(o.bps[1])],
                                  np.append(ref, 5.0))
    R = ens.simulate(T, 1.0)
    assert R.stepping == "own"
    for m, r in zip(members, R):
        single = wc.simulate(m, T, 1.0)
        exact = wc.simulate(m, T, 1.0, rtol=1e-11, atol=1e-13)
        assert np.max(np.abs(r.y - exact.y)) < 1e-6
    assert np.max(np.abs(R[1].y - single.y)) < 1e-10


def test_max_abs_passed_on_the_last_step_is_a_failure():
    # x' = g u: x = g t exactly; |x(2)| = 2 > 1.99 on the last step for
    # g = 1, 1 < 1.99 for g = 1/2 (the same verdicts as the single runs)
    def member(g):
        return wc.DelaySystem(ct.ss(0, [[g, 0]], [[1], [1]], 0), [0.3])
    T = np.linspace(0, 2, 5)
    members = [member(1.0), member(0.5), member(1.0)]
    R = wc.ensemble(members).simulate(T, 1.0, max_abs=1.99)
    assert R.stepping == "own"
    for g, m, r in zip((1.0, 0.5, 1.0), members, R):
        single = wc.simulate(m, T, 1.0, max_abs=1.99)
        assert r.success == single.success == (g == 0.5)
        assert r.message == single.message
        np.testing.assert_allclose(r.y[0], g * T, rtol=1e-12, atol=1e-14)
    assert "|x| = 2 > max_abs = 1.99 at t = 2" in R[0].message


@pytest.mark.parametrize("inputs", [np.nan, np.inf, 1 + 1j, np.ones((1, 1)),
                                    "1.0", [1.0, 2.0]])
def test_bad_inputs_are_refused_as_simulate_refuses_them(inputs):
    import warnings
    T = np.linspace(0, 5, 51)
    m = lag_with_delayed_feedback(0.3)
    ens = wc.ensemble([m, lag_with_delayed_feedback(0.5)])
    with pytest.raises((TypeError, ValueError)) as single:
        wc.simulate(m, T, inputs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # (no ComplexWarning)
        with pytest.raises(single.type) as got:
            ens.simulate(T, inputs)
    # the same message, but for the system's name
    assert str(got.value).split("'")[0] == str(single.value).split("'")[0]


def test_inputs_constant_in_time_but_given_per_time_point():
    # [scalar, one value per time point] on two inputs: simulate's form,
    # run by the shared step, as the single runs
    def member(tau):
        return wc.DelaySystem(ct.ss(-1, [[1, 1, .5]], [[1], [1]], 0), [tau])
    T = np.linspace(0, 5, 51)
    members = [member(0.3), member(0.5)]
    ens = wc.ensemble(members)
    for u in ([1.0, np.ones(T.size)], [1.0, np.linspace(0, 1, T.size)]):
        R = ens.simulate(T, u)
        assert R.stepping == "shared"
        for m, r in zip(members, R):
            ref = wc.simulate(m, T, u, rtol=1e-11, atol=1e-13)
            assert np.max(np.abs(r.y - ref.y)) < 2e-6
    R = ens.simulate(T, np.array([1.0, 2.0]))
    assert R.stepping == "own"
    for m, r in zip(members, R):
        ref = wc.simulate(m, T, [1.0, 2.0], rtol=1e-11, atol=1e-13)
        assert np.max(np.abs(r.y - ref.y)) < 2e-6


@pytest.mark.parametrize("steps", ["auto", "shared"])
def test_members_without_states_as_their_single_runs(steps):
    # pure delays with gains: y = g u(t - L) exactly (right limits at L)
    T = np.linspace(0, 3, 37)
    members = [wc.delay(0.5) * 2, wc.delay(1.3) * 3]
    ens = wc.ensemble(members)
    assert "no states" in ens._own_reason(T, 1.0, {})
    R = ens.simulate(T, 1.0, steps=steps)
    assert R.stepping == "shared"
    u = lambda t: np.sin(t)                                 # noqa: E731
    S = ens.simulate(T, u, steps=steps)
    for (g, L), m, r, s in zip(((2, 0.5), (3, 1.3)), members, R, S):
        single = wc.simulate(m, T, 1.0)
        assert r.success and r.x.shape == single.x.shape == (0, T.size)
        np.testing.assert_allclose(r.y[0], np.where(T >= L, g, 0.0),
                                   rtol=0, atol=1e-12)
        np.testing.assert_allclose(s.y[0], g * np.sin(np.maximum(T - L, 0)),
                                   rtol=0, atol=1e-5)
        # (the shared steps are not the single run's: within tolerance)
        np.testing.assert_allclose(s.y, wc.simulate(m, T, u).y, rtol=0,
                                   atol=2e-6)


def test_a_core_without_states_in_a_single_run():
    # a NonlinearIOSystem core with no states (no update function)
    core = ct.nlsys(None, lambda t, x, u, p: np.array([2 * u[1], u[0]]),
                    inputs=2, outputs=2)
    T = np.linspace(0, 3, 37)
    r = wc.simulate(wc.DelaySystem(core, [0.5]), T, 1.0)
    assert r.success and r.x.shape == (0, T.size)
    np.testing.assert_allclose(r.y[0], np.where(T >= 0.5, 2.0, 0.0),
                               rtol=0, atol=1e-12)


def test_the_pool_keeps_only_the_pieces_reads_can_reach(monkeypatch):
    # lightly damped oscillators over a long span: many steps per member;
    # dropping the pieces behind the cursors changes no result (the same
    # reads), and the pool stays at a few times its first capacity
    def member(w, tau):
        core = ct.ss([[0, 1], [-w * w, -0.02]], [[0, 0], [1, 0.05]],
                     [[1, 0], [1, 0]], 0)
        return wc.DelaySystem(core, [tau])
    members = [member(1.3, 0.4), member(2.7, 1.9), member(2.0, 0.25)]
    ens = wc.ensemble(members)
    T = np.linspace(0, 250, 501)
    runs = {}
    for compact in (True, False):
        monkeypatch.setattr(own_steps, "COMPACT", compact)
        runs[compact] = own_steps.OwnSteps(
            ens._systems, ens._data, 1.0, np.zeros((3, 2)),
            np.zeros((3, 2)), T).run()
    kept, every = runs[True], runs[False]
    assert kept.success.all() and every.success.all()
    np.testing.assert_array_equal(kept.Y, every.Y)
    np.testing.assert_array_equal(kept.X, every.X)
    assert every.size == 3 + every.nacc.sum() > 20 * 64 * 3
    assert kept.pt0.size <= 4 * 64 * 3
    # each member's chain from its cursor to its tail is intact
    for k in range(3):
        p, ends = kept.cur[k, 0], []
        while p >= 0:
            assert kept.owner[p] == k
            ends.append(kept.pt1[p])
            p = kept.nxt[p]
        assert ends[-1] == 250.0 and np.all(np.diff(ends) > 0)
        assert ends[0] >= 250.0 - ens._systems[k].delays[0] - 2.0
    for m, y in zip(members, kept.Y):
        single = wc.simulate(m, T, 1.0)
        assert np.max(np.abs(y - single.y)) < 1e-9 * np.max(np.abs(y)) + 1e-9


def test_read_polynomials_are_the_stage_recursion():
    # the stages, step end and piece of one Dormand-Prince step of
    # x' = A x + Bw w(node) (own_steps._dopri) move with a change of the
    # reads at node l as the polynomials in h A say
    from wavecontrol.sim.dopri import DormandPrince54 as DP
    rng = np.random.default_rng(3)
    n, m, h = 3, 2, 0.37
    A, Bw = rng.standard_normal((n, n)), rng.standard_normal((n, m))
    x, K0 = rng.standard_normal(n), rng.standard_normal(n)
    W = rng.standard_normal((6, m))

    def step(W):
        BW = W @ Bw.T
        return own_iteration._dopri(lambda v: A @ v, x, np.full(n, h), BW, K0)

    x1, K1 = step(W)
    CK, CX, CG = own_iteration._read_polynomials()
    hA = [np.linalg.matrix_power(h * A, j) @ Bw for j in range(6)]
    for l in range(5):
        e = np.zeros((6, m))
        e[l + 1] = rng.standard_normal(m)
        x2, K2 = step(W + e)
        dK = [sum(CK[i, l, j] * hA[j] for j in range(6)) @ e[l + 1]
              for i in range(7)]
        np.testing.assert_allclose(K2 - K1, dK, atol=1e-12)
        np.testing.assert_allclose(x2 - x1, h * sum(
            CX[l, j] * hA[j] for j in range(6)) @ e[l + 1], atol=1e-12)
        # the piece's coefficients of theta^1..4 (h K^T P)
        dG = h * DP.P.T @ (K2 - K1)
        np.testing.assert_allclose(dG, [h * sum(
            CG[p, l, j] * hA[j] for j in range(6)) @ e[l + 1]
            for p in range(4)], atol=1e-12)


def test_rounds_stop_as_the_single_runs_loop():
    # the rounds of all members at once stop, fail and keep the reads as
    # the single run's loop (DormandPrince54.attempt) does member by
    # member: contracting, slowly contracting (12 rounds), growing,
    # oscillating, not finite, not inside
    from wavecontrol.sim.method import ITERATION_MAX, ITERATION_TOL
    rng = np.random.default_rng(5)
    k, nb, atol, rtol = 7, 5, 1e-9, 1e-6
    scale = [0.3, 0.97, 1.5, -1.0, 0.5, 0.2, 0.5]
    M = np.array([s * np.eye(nb) + 1e-3 * rng.standard_normal((nb, nb))
                  for s in scale])
    E = 1e-3 * rng.standard_normal((k, nb))
    E[4, 2] = np.nan
    W0 = rng.standard_normal((k, nb))
    inside = np.array([True] * 6 + [False])
    change, failed = np.zeros(k), np.zeros(k, dtype=bool)
    dW = own_iteration._rounds(M.transpose(1, 2, 0), E.T, W0.T, inside,
                           change, failed, atol, rtol).T
    for s in range(k):
        if not inside[s]:
            assert change[s] == 0 and not failed[s] and not dW[s].any()
            continue
        W, previous, bad = W0[s], np.inf, True
        for rnd in range(ITERATION_MAX):
            Wn = W0[s] + E[s] + M[s] @ (W - W0[s])
            ch = np.max(np.abs(Wn - W) / (atol + rtol * np.abs(Wn)))
            ch = np.inf if np.isnan(ch) else ch
            if ch <= ITERATION_TOL:
                bad = False
                break
            if ch >= previous and rnd >= 2:
                break
            previous, W = ch, Wn
        assert failed[s] == bad
        np.testing.assert_allclose(change[s], ch, rtol=1e-6)
        np.testing.assert_allclose(dW[s], W - W0[s], rtol=1e-9, atol=1e-15)
    assert failed.tolist() == [False, True, True, True, True, False, False]


@pytest.mark.parametrize("steps", ["own", "shared"])
def test_member_responses_as_the_constructor_makes_them(steps):
    # the members' responses after the first are copies made with their
    # own data: attribute by attribute what TimeResponseData makes
    ens = wc.ensemble(fopdt_pi, random_points(3, seed=4))
    for R, traces in ((ens.step_response(T60, steps=steps), True),
                      (ens.simulate(T60, 1.0, steps=steps), False)):
        for i, r in enumerate(R):
            s = ens._systems[i]
            ref = ct.TimeResponseData(
                r.t, r.y, r.x, r.u, issiso=s.issiso(),
                output_labels=s.output_labels, state_labels=s.state_labels,
                input_labels=s.input_labels, sysname=s.name, title=r.title,
                trace_labels=r.trace_labels if traces else None,
                trace_types=["step"] if traces else None,
                multi_trace=traces, plot_inputs=not traces,
                success=r.success, message=r.message)
            assert vars(r).keys() == vars(ref).keys()
            for name, v in vars(ref).items():
                got = getattr(r, name)
                if isinstance(v, np.ndarray):
                    assert np.array_equal(got, v) and got.shape == v.shape
                else:
                    assert got == v, name
            assert f"(member {i})" in r.title and r.sysname == s.name
        # each member's data and labels are its own
        assert R[0].y is not R[1].y and R[0].u is not R[1].u
        assert R[0].output_labels is not R[1].output_labels
