"""Inputs that jump (simulate's input_breakpoints, and the jumps of a
callable input found on the way) and array inputs' kinks, against exact
solutions: closed forms, the matrix exponential of the method of steps,
python-control on a delay-free system."""

import itertools

import numpy as np
import pytest
import control as ct

import wavecontrol as wc
from wavecontrol.sim.breakpoints import (BreakpointSchedule,
                                         propagate_breakpoints)
from wavecontrol.sim.jumps import input_kinks, locate_jump

from dde_references import linear_dde_expm

T10 = np.linspace(0, 10, 101)


def _step_at(tb, strict=False):
    if strict:
        return lambda t: 1.0 if t > tb else 0.0
    return lambda t: 1.0 if t >= tb else 0.0


def _lag_exact(t, start, gain=2.0, tc=5.0):
    """gain (1 - e^{-(t - start)/tc}) from `start` on, 0 before."""
    return np.where(t >= start, gain * (1 - np.exp(-(t - start) / tc)), 0.0)


@pytest.mark.parametrize("delay_first", [False, True])
@pytest.mark.parametrize("given", [False, True])
def test_delayed_lag_step_at_0p2_matches_the_exact_solution(delay_first,
                                                            given):
    # 2 e^{-3.05 s}/(5 s + 1), u = 1 from t = 0.2: y = 2 (1 - e^{-(t -
    # 3.25)/5}) from 3.25.  With the delay first the channel entry is u
    # itself, whose jump stopped the run (step size underflow at 0.2)
    P = ct.tf(2, [5, 1]) * wc.delay(3.05) if delay_first else \
        2 * wc.delay(3.05) * wc.tf(1, [5, 1])
    kw = dict(input_breakpoints=[0.2]) if given else {}
    r = wc.simulate(P, T10, inputs=_step_at(0.2), rtol=1e-9, **kw)
    assert r.success, r.message
    exact = _lag_exact(T10, 3.25)
    assert np.max(np.abs(r.outputs - exact)) <= 1e-6 * np.max(exact)


@pytest.mark.parametrize("method", ["dopri5", "radau5"])
def test_both_methods_land_on_a_found_jump(method):
    P = ct.tf(2, [5, 1]) * wc.delay(3.05)
    r = wc.simulate(P, T10, inputs=_step_at(0.2), rtol=1e-8, method=method)
    assert r.success, r.message
    np.testing.assert_allclose(r.outputs, _lag_exact(T10, 3.25), atol=1e-6)


def test_jump_just_after_the_given_time_is_taken_as_the_right_limit():
    # u = 1 for t > 0.2 (not at 0.2): with input_breakpoints=[0.2] the
    # right limit is taken an ulp after 0.2
    P = ct.tf(2, [5, 1]) * wc.delay(3.05)
    r = wc.simulate(P, T10, inputs=_step_at(0.2, strict=True), rtol=1e-9,
                    input_breakpoints=[0.2])
    assert r.success, r.message
    np.testing.assert_allclose(r.outputs, _lag_exact(T10, 3.25), atol=1e-8)


@pytest.mark.parametrize("given", [False, True])
def test_delay_free_lag_with_a_jump(given):
    # no delay lines: the jump is still landed on (left limit before it)
    P = ct.tf(2, [5, 1])
    kw = dict(input_breakpoints=[0.23]) if given else {}
    r = wc.simulate(P, T10, inputs=_step_at(0.23), rtol=1e-9, **kw)
    assert r.success, r.message
    np.testing.assert_allclose(r.outputs, _lag_exact(T10, 0.23), atol=1e-8)


@pytest.mark.parametrize("given", [False, True])
def test_outputs_at_the_jump_are_right_limits(given):
    # y = u(t - 1) (a pure delay) and y = x + u (direct feedthrough, no
    # delay): both 1 from the jump on, at the jump itself too
    t = np.array([0.0, 0.2, 0.25, 1.2, 1.25, 2.0])
    kw = dict(input_breakpoints=[0.25]) if given else {}
    r = wc.simulate(wc.delay(1.0), t, inputs=_step_at(0.25), **kw)
    np.testing.assert_allclose(r.outputs, [0, 0, 0, 0, 1, 1], atol=1e-9)
    G = ct.ss([[-1.0]], [[1.0]], [[1.0]], [[1.0]])     # y = x + u
    r = wc.simulate(G, t, inputs=_step_at(0.25), rtol=1e-10,
                    input_breakpoints=[0.25] if given else None)
    x = np.where(t >= 0.25, 1 - np.exp(-(t - 0.25)), 0.0)
    np.testing.assert_allclose(r.outputs, x + (t >= 0.25), atol=1e-8)


def _loop(a, tau):
    """x' = -a x + w, w = z(t - tau), z = u - x, y = x: x' = -a x +
    u(t - tau) - x(t - tau)."""
    core = ct.ss([[-a]], [[0.0, 1.0]], [[1.0], [-1.0]],
                 [[0.0, 0.0], [1.0, 0.0]])
    return wc.DelaySystem(core, [tau])


@pytest.mark.parametrize("given", [False, True])
def test_jump_into_a_loop_closed_through_a_delay(given):
    # a step at tb enters a feedback loop through the delay: x = 0 until
    # tb + tau, then x'(s) = -a x(s) + 1 - x(s - tau) in s = t - tb - tau
    # from rest, solved exactly by the matrix exponential of the method of
    # steps (the forcing a constant state)
    a, tau, tb = 0.5, 1.0, 0.37
    t = np.linspace(0, 8, 161)
    kw = dict(input_breakpoints=[tb]) if given else {}
    r = wc.simulate(_loop(a, tau), t, inputs=_step_at(tb), rtol=1e-9, **kw)
    assert r.success, r.message
    A = np.array([[-a, 1.0], [0.0, 0.0]])
    B = np.array([[-1.0, 0.0], [0.0, 0.0]])
    s = t - tb - tau
    on = s >= 0
    exact = np.zeros_like(t)
    exact[on] = linear_dde_expm(A, B, tau, [0.0, 1.0], s[on])[0]
    assert np.max(np.abs(r.outputs - exact)) <= 1e-6 * np.max(np.abs(exact))


def test_jump_in_a_neutral_loop_is_exact_at_every_echo():
    # z = u + w / 2, w = z(t - 1), y = w: the step at tb comes back every
    # second halved, y = sum_k 2^-(k-1) for t >= tb + k (k >= 1); the
    # state x' = -x only makes the core dynamic
    core = ct.ss([[-1.0]], [[0.0, 0.0]], [[0.0], [0.0]],
                 [[0.0, 1.0], [1.0, 0.5]])
    sys = wc.DelaySystem(core, [1.0])
    tb = 0.3
    t = np.linspace(0, 5, 51)
    exact = sum(0.5 ** (k - 1) * (t >= tb + k - 1e-12) for k in range(1, 6))
    for kw in ({}, dict(input_breakpoints=[tb])):
        r = wc.simulate(sys, t, inputs=_step_at(tb), **kw)
        assert r.success, r.message
        np.testing.assert_allclose(r.outputs, exact, atol=1e-9)


def _square(t):
    return 1.0 if int(np.floor(t / 0.5)) % 2 == 0 else -1.0


def _square_lag_exact(t, delay):
    """x' = -x + u(t - delay), u the square wave (+1 on [0, 0.5), -1 on
    [0.5, 1), ...), zero before 0: exponentials between the switches."""
    out = np.zeros_like(t)
    edges = delay + 0.5 * np.arange(int((t[-1] - delay) / 0.5) + 2)
    x0 = 0.0
    for k in range(edges.size - 1):
        a, b = edges[k], edges[k + 1]
        target = 1.0 if k % 2 == 0 else -1.0
        sel = (t >= a) & (t < b)
        out[sel] = target + (x0 - target) * np.exp(-(t[sel] - a))
        x0 = target + (x0 - target) * np.exp(-(b - a))
    return out


@pytest.mark.parametrize("given", [False, True])
def test_square_wave_through_a_delayed_lag(given):
    P = ct.tf(1, [1, 1]) * wc.delay(0.3)
    t = np.linspace(0, 6, 121)
    # the switches given in reverse order: sorted for the user
    kw = dict(input_breakpoints=np.arange(0.5, 6.01, 0.5)[::-1]) if given \
        else {}
    r = wc.simulate(P, t, inputs=_square, rtol=1e-9, **kw)
    assert r.success, r.message
    exact = _square_lag_exact(t, 0.3)
    assert np.max(np.abs(r.outputs - exact)) <= 1e-6


def test_fixed_steps_land_on_the_given_jumps():
    P = ct.tf(2, [5, 1]) * wc.delay(3.05)
    r = wc.simulate(P, T10, inputs=_step_at(0.23), fixed_step=0.05,
                    input_breakpoints=[0.23])
    np.testing.assert_allclose(r.outputs, _lag_exact(T10, 3.28), atol=1e-8)


@pytest.mark.parametrize("delay_first", [False, True])
def test_array_input_kinks_are_landed_on(delay_first):
    # an array input is linear between its time points; the reference is
    # python-control's exact response of the delay-free lag to it, on a
    # grid holding the input's and the delayed times, shifted by the delay
    rng = np.random.default_rng(3)
    U = rng.standard_normal(T10.size)
    d = 3.05
    G = np.linspace(0, 10, 201)
    yf = ct.forced_response(ct.tf(2, [5, 1]), G, np.interp(G, T10, U)).outputs
    exact = np.where(T10 >= d, np.interp(T10 - d, G, yf), 0.0)
    P = ct.tf(2, [5, 1]) * wc.delay(d) if delay_first else \
        2 * wc.delay(d) * wc.tf(1, [5, 1])
    r = wc.simulate(P, T10, inputs=U, rtol=1e-6)
    assert np.max(np.abs(r.outputs - exact)) <= 1e-6 * np.max(np.abs(exact))


def test_input_kinks_are_the_bends_of_the_interpolant():
    t = np.linspace(0, 4, 9)
    tri = np.maximum(0, 1 - np.abs(t - 2))
    np.testing.assert_array_equal(input_kinks(t, tri[None], 10),
                                  [1.0, 2.0, 3.0])
    ramp = np.vstack([3 * t + 1, np.ones_like(t)])
    assert input_kinks(t, ramp, 10).size == 0
    assert input_kinks(t, tri[None], 2).size == 0       # too many


def test_locate_jump_finds_the_first_float_of_the_new_value():
    def u(t):
        return np.array([np.sin(t), 5.0 * (t >= 0.3) + t])
    tb, n, _ = locate_jump(u, 0.1, 0.9, 1e-9, 1e-9)
    assert tb == 0.3 and n < 100
    tb, _, _ = locate_jump(lambda t: np.array([float(t > 0.3)]), 0.1, 0.9,
                        1e-9, 1e-9)
    assert tb == np.nextafter(0.3, 1.0)
    # steep but smooth: no jump at the scale of an ulp
    tb, _, _ = locate_jump(lambda t: np.array([np.tanh(1e6 * (t - 0.3))]),
                        0.1, 0.9, 1e-9, 1e-9)
    assert tb is None


def test_propagate_breakpoints_from_sources_are_their_sums_of_delays():
    tau = np.array([1.0, 1.5])
    got = propagate_breakpoints(0.0, 3.6, tau, neutral=False, max_level=2,
                                max_count=100, sources=[0.2, 0.5])
    want = {s + sum(c) for s in (0.2, 0.5) for n in (1, 2)
            for c in itertools.product(tau, repeat=n) if s + sum(c) <= 3.6}
    np.testing.assert_allclose(got, sorted(want), rtol=0, atol=1e-14)


def test_schedule_lands_on_input_jumps_and_their_pushed_arrivals():
    s = BreakpointSchedule(0.0, 5.0, [], tau=np.empty(0), jumps=[0.4, 5.0],
                           jump_arrivals=lambda b: b + np.array([1.0, 9.0]))
    assert s.left_at(0.4) and not s.left_at(1.4) and s.at_end
    assert s.land(0.0, 1.0, False) == (True, 0.4, 0.4)
    s.push_input_jump(2.0)
    assert s.left_at(2.0) and not s.left_at(3.0)
    assert s.next_after(0.4) == 2.0 and s.next_after(2.0) == 3.0
    assert s.next_after(3.0) == 5.0


def test_a_breakpoint_a_rounding_error_from_a_jump_is_the_jump():
    # 0.1 + 0.2 != 0.3: an arrival computed as a sum of delays must not be
    # landed on instead of the jump (whose left limit it would miss)
    s = BreakpointSchedule(0.0, 5.0, [0.1 + 0.2, 1.0], tau=np.array([0.1]),
                           jumps=[0.3])
    assert s.land(0.0, 1.0, False) == (True, 0.3, 0.3)
    s.push(0.3 - 1e-16)
    s.push(np.nextafter(1.5, 0.0))
    s.push_input_jump(1.5)                  # found on the way
    assert s.next_after(0.3) == 1.0 and s.next_after(1.0) == 1.5
    assert s.left_at(1.5) and s.next_after(1.5) == 5.0


@pytest.mark.parametrize("bad, match", [
    ([0.2, np.nan], "finite"),
    ([np.inf], "finite"),
    ([-0.5], "outside the simulated interval"),
    ([3.0, 10.5], "outside the simulated interval"),
    ([[0.2, 0.3]], "1-D"),
])
def test_bad_input_breakpoints_are_refused(bad, match):
    with pytest.raises(ValueError, match=match):
        wc.simulate(wc.delay(1.0), T10, inputs=1.0, input_breakpoints=bad)


def test_input_breakpoints_of_text_or_discrete_systems_are_refused():
    with pytest.raises(TypeError, match="input_breakpoints must be real"):
        wc.simulate(wc.delay(1.0), T10, inputs=1.0, input_breakpoints="0.2")
    # True is not the time 1.0
    with pytest.raises(TypeError, match="input_breakpoints must be the "
                       "times where the inputs jump; got True"):
        wc.simulate(wc.delay(1.0), T10, inputs=1.0, input_breakpoints=True)
    G = ct.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], dt=1.0)
    with pytest.raises(ValueError, match="continuous-time systems only"):
        wc.simulate(G, np.arange(5.0), inputs=1.0, input_breakpoints=[2.0])


def test_input_breakpoints_leave_the_users_array_alone():
    bp = np.array([0.7, 0.2])
    wc.simulate(ct.tf(2, [5, 1]) * wc.delay(3.05), T10,
                inputs=_step_at(0.2), input_breakpoints=bp)
    np.testing.assert_array_equal(bp, [0.7, 0.2])


@pytest.mark.parametrize("given", [False, True])
def test_jump_through_a_timing_law(given):
    # a channel with a (constant) timing law: the jump's arrival comes from
    # the law's arrival times, as t0's
    law = wc.varying_delay(lambda t: 3.05 + 0 * t, max_delay=3.05,
                           min_delay=3.05)
    P = ct.tf(2, [5, 1]) * wc.delay(law)
    kw = dict(input_breakpoints=[0.2]) if given else {}
    r = wc.simulate(P, T10, inputs=_step_at(0.2), rtol=1e-9, **kw)
    assert r.success, r.message
    np.testing.assert_allclose(r.outputs, _lag_exact(T10, 3.25), atol=1e-8)


def _fopdt_pi(K=1.0, T=2.0, L=0.5):
    """FOPDT plant K e^{-Ls}/(Ts+1) under a SIMC-tuned PI (tc = L), as in
    the ensemble tests: a simple delayed loop."""
    Kc, Ti = T / (K * 2 * L), min(T, 8 * L)
    return wc.feedback(wc.tf(K, [T, 1]) * wc.delay(L)
                       * wc.tf([Kc * Ti, Kc], [Ti, 0]), 1)


def _against_given_jumps(u, T, jumps, **kw):
    """max |y - ref|: the run finding the jumps of u against the run given
    them (input_breakpoints) at rtol 1e-10, atol 1e-13."""
    m = _fopdt_pi()
    r = wc.simulate(m, T, u, **kw)
    assert r.success, r.message
    ref = wc.simulate(m, T, u, input_breakpoints=jumps, rtol=1e-10,
                      atol=1e-13)
    assert ref.success, ref.message
    return np.max(np.abs(r.outputs - ref.outputs))


def test_a_pulse_inside_a_step_is_found():
    # u(a) = u(b) over the rejected attempts: the search concluded
    # "smooth" and the pulse was integrated over (error 2e-2, success)
    err = _against_given_jumps(lambda t: float(5.0 <= t < 5.02),
                               np.linspace(0, 20, 201), [5.0, 5.02])
    assert err <= 1e-8


def test_a_square_wave_with_periods_inside_the_steps_is_followed():
    # switches every 1e-3: the run stopped with a step size underflow
    # at t = 0.016
    err = _against_given_jumps(lambda t: float(int(t * 1e3) % 2),
                               np.linspace(0, 0.1, 11),
                               np.arange(1, 100) * 1e-3)
    assert err <= 1e-8


def test_locate_jump_probes_inside_a_bracket_whose_ends_agree():
    def pulse(t):
        return np.array([float(5.0 <= t < 5.02)])
    # probes 0.02 apart: 5.01 is inside, the first edge is bisected to
    tb, n, _ = locate_jump(pulse, 4.97, 5.13, 1e-9, 1e-9)
    assert tb == 5.0 and n < 9 + 120
    # probes 0.05 apart miss it: the sub-interval of the largest change
    # (none) is the bracket searched in vain, not the whole (a, b)
    tb, _, searched = locate_jump(pulse, 4.93, 5.33, 1e-9, 1e-9)
    assert tb is None
    assert searched[1] - searched[0] == pytest.approx(0.05)


def test_locate_jump_at_0_reaches_the_first_float_after_it():
    # halving toward 0 went through the subnormals: 200 bisections were
    # not enough and no jump was returned
    tb, n, _ = locate_jump(lambda t: np.array([float(t > 0)]), 0.0, 0.01,
                           1e-9, 1e-6)
    assert tb == np.nextafter(0.0, 1.0) and n <= 2 + 60 + 64
    tb, _, _ = locate_jump(lambda t: np.array([float(t >= 0)]), -0.01,
                           0.01, 1e-9, 1e-6)
    assert tb == 0.0


@pytest.mark.parametrize("kw", [{}, dict(input_breakpoints=[0.0]),
                                dict(input_breakpoints=[0.0],
                                     fixed_step=0.01)])
def test_an_input_that_jumps_just_after_t0_is_a_step_from_rest(kw):
    # u = 1 for t > 0: a unit step at 0 from rest (u = 1 throughout).
    # Both ways stopped with a step size underflow at t = 0 (the given
    # t0 was dropped); with fixed steps u(0) = 0 entered the first step
    m, T = _fopdt_pi(), np.linspace(0, 10, 101)
    r = wc.simulate(m, T, lambda t: float(t > 0), rtol=1e-9, atol=1e-12,
                    **kw)
    assert r.success, r.message
    ref = wc.simulate(m, T, lambda t: 1.0, rtol=1e-10, atol=1e-13)
    tol = 1e-7 if "fixed_step" in kw else 1e-8
    assert np.max(np.abs(r.outputs - ref.outputs)) <= tol


def test_a_step_at_0_inside_the_run_is_found():
    # T from -1: the step u = (t >= 0) stopped the run at t = -9e-16
    err = _against_given_jumps(lambda t: float(t >= 0),
                               np.linspace(-1, 10, 111), [0.0], rtol=1e-9,
                               atol=1e-12)
    assert err <= 1e-8


@pytest.mark.parametrize("seed", range(6))
def test_the_jumps_known_at_the_start_are_scheduled_as_one_by_one(seed):
    # the schedule from many given jumps, built at once (sorted, merged,
    # one heapify), equals the one pushing them one by one; some
    # breakpoints lie a rounding error from a jump, some jumps from each
    # other, at t0 and t_end
    rng = np.random.default_rng(seed)
    t0, t_end = -1.0 + seed, 7.0 + 3 * seed
    jumps = rng.uniform(t0, t_end, 200)
    jumps = np.concatenate([jumps, jumps[:5] + 1e-14, [t0, t_end,
                                                       t_end - 1e-13]])
    bps = np.concatenate([rng.uniform(t0 - 1, t_end + 1, 300),
                          jumps[10:40] + rng.uniform(-2e-12, 2e-12, 30),
                          [t_end]])
    tau = np.array([0.5])
    new = BreakpointSchedule(t0, t_end, bps, tau=tau,
                             jumps=rng.permutation(jumps))
    old = BreakpointSchedule(t0, t_end, bps, tau=tau)
    for b in jumps:
        if b > t0:
            old._push_jump(float(b))
    # (one by one, the breakpoints a jump stands for stay in the heap until
    # they come up, and are dropped then)
    assert sorted(new.pending) == new.live_pending() == old.live_pending()
    lands_new, lands_old, t = [], [], t0
    while t < t_end:
        lands_new.append(new.land(t, np.inf, False)[2])
        lands_old.append(old.land(t, np.inf, False)[2])
        t = lands_new[-1]
    assert lands_new == lands_old
    # (one by one, a jump at t_end twice is listed twice)
    assert new._sorted_jumps == sorted(set(old._sorted_jumps))
    assert {b: r for b, r in new.jumps.items() if b > t0} == old.jumps
    assert new.at_end == old.at_end and new.right_of(t0) > t0


def test_the_found_jumps_arrivals_share_one_max_breakpoints_budget():
    # each found jump pushed up to max_breakpoints arrivals of its own
    from wavecontrol.sim.simulate import _shared_budget
    tau = np.array([0.5, 0.7])

    def arrivals(sources, count):
        return propagate_breakpoints(0.0, 10.0, tau, neutral=False,
                                     max_level=5, max_count=count,
                                     sources=sources)
    found = _shared_budget(arrivals, 40)
    got = [found(tb) for tb in np.arange(0.05, 5, 0.1)]
    sizes = [a.size for a in got]
    assert sum(sizes) <= 40 and sizes[0] > 0 and sizes[-1] == 0
    # while the budget lasts, a jump's arrivals are its whole levels
    np.testing.assert_array_equal(got[0], arrivals(0.05, 40))


def test_a_square_wave_found_switch_by_switch_within_a_small_budget():
    err = _against_given_jumps(lambda t: float(int(t * 10) % 2),
                               np.linspace(0, 10, 101),
                               np.arange(1, 100) * 0.1, max_breakpoints=20)
    assert err <= 1e-5


@pytest.mark.parametrize("budget", [500, 100_000])
def test_many_switches_found_one_by_one_match_the_given_times(budget):
    # 320 switches of a square wave (period 1/8, exact in binary) into a
    # lag behind a delay of 4 periods: each switch's arrivals fall on later
    # switches, which stand for them; found one by one (each an
    # O(log pending) update of the schedule), and given
    P = ct.tf(2, [5, 1]) * wc.delay(0.5)
    dt = 0.0625
    sq = lambda t: 1.0 if int(t // dt) % 2 == 0 else -1.0   # noqa: E731
    T = np.linspace(0, 320 * dt + dt / 2, 401)
    found = wc.simulate(P, T, sq, max_breakpoints=budget)
    given = wc.simulate(P, T, sq, max_breakpoints=budget,
                        input_breakpoints=np.arange(1, 321) * dt)
    assert found.success and given.success
    assert np.max(np.abs(found.outputs - given.outputs)) < 1e-8
    tight = wc.simulate(P, T, sq, input_breakpoints=np.arange(1, 321) * dt,
                        rtol=1e-11, atol=1e-13)
    assert np.max(np.abs(found.outputs - tight.outputs)) < 1e-8
