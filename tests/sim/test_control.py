"""The step controller on its own: caps, the retry/shrink sequence, growth
after accepted steps, the first step, the long-run warning, and the
stiffness switch of method='auto'."""

import warnings

import numpy as np
import pytest

import wavecontrol as wc
from wavecontrol.sim import control
from wavecontrol.sim.control import (FAC_MAX, FAC_MIN, INSIDE_FROM,
                                     ITERATION_BACKOFF, ITERATION_RELAX,
                                     StepController, StiffnessSwitch,
                                     initial_step, initial_steps,
                                     warn_many_steps, warn_pace)


class FixedFactor:
    """A method whose step-size factor is given (the controller's only
    question to a method)."""

    def __init__(self, f):
        self.f = f

    def factor(self, err, attempt, accepted):
        return self.f


def test_caps_max_step_and_the_smallest_delay():
    c = StepController(1.0, 0.0, max_step=0.5)
    assert c.h == 0.5 and c.proposal(0.0) == 0.5 and c.reads_inside(0.0)
    # neutral: within the smallest delay, always
    c = StepController(1.0, 0.0, max_step=np.inf, min_tau=0.1, neutral=True)
    assert c.h == 0.1 and c.proposal(3.0) == 0.1
    assert not c.reads_inside(3.0)
    # kink sub-steps pending until t = 2: within the delay before, free
    # after (the step may then read its own extension)
    c = StepController(1.0, 0.0, max_step=np.inf, min_tau=0.1,
                       kinks_until=2.0)
    assert c.h == 0.1
    c.h = 1.0
    assert c.proposal(1.0) == 0.1 and c.proposal(2.5) == 1.0
    assert c.reads_inside(2.5) and not c.reads_inside(1.0)


def test_a_step_a_little_longer_than_the_delay_is_kept_within_it():
    c = StepController(1.0, 0.0, max_step=np.inf, min_tau=0.1)
    for h, expect in [(0.05, 0.05), (0.15, 0.1), (INSIDE_FROM * 0.1, 0.1),
                      (0.25, 0.25)]:
        c.h = h
        assert c.proposal(0.0) == expect


def test_retry_shrink_sequence_stops_at_the_rounding_floor():
    c = StepController(1.0, 0.0, max_step=np.inf)
    hs = [c.h]
    while c.retry(0.5, 1.0):
        hs.append(c.h)
    # halved each time, until the floor 1e-12 max(1, |t|) is passed
    n = len(hs) - 1
    assert hs == [0.5 ** k for k in range(n + 1)]
    assert hs[-1] <= 1e-12 < hs[-2]
    assert c.nrej == n and c.fac_max == 1.0


def test_fixed_steps_are_not_retried():
    c = StepController(0.05, 0.0, max_step=np.inf, fixed_step=0.05)
    assert c.proposal(0.0) == 0.05
    assert not c.retry(0.5, 0.0) and c.nrej == 0 and c.h == 0.05
    c.accepted(FixedFactor(5.0), 0.1, None, False)
    assert c.h == 0.05                        # no growth either


def test_growth_after_rejection_and_landing():
    c = StepController(0.1, 0.0, max_step=np.inf)
    # a rejection by the method's factor (at least FAC_MIN) ...
    c.reject(0.01)
    assert c.h == pytest.approx(0.1 * FAC_MIN) and c.nrej == 1
    # ... and no growth on the next accepted step (fac_max 1)
    h = c.h
    c.accepted(FixedFactor(3.0), 0.5, None, False)
    assert c.h == h
    # then up to FAC_MAX
    c.accepted(FixedFactor(50.0), 0.0, None, False)
    assert c.h == pytest.approx(h * FAC_MAX)
    # a step shortened to land resumes from the proposal it came from
    c.attempt(0.001, 0.4)
    c.accepted(FixedFactor(1.0), 0.5, None, True)
    assert c.h == 0.4
    # never below FAC_MIN
    c.accepted(FixedFactor(0.0), 0.5, None, False)
    assert c.h == pytest.approx(0.4 * FAC_MIN)


def test_an_iteration_failing_again_bounds_the_proposals():
    c = StepController(8.0, 0.0, max_step=np.inf, min_tau=0.5)
    # failed twice from the same start (halved in between): no bound yet
    c.iteration_failed()
    assert c.retry(0.5, 0.0)
    c.iteration_failed()
    assert c.retry(0.5, 0.0) and c.proposal(0.0) == 2.0
    # accepted, grown back by the error control to 8, failed there again:
    # the proposals stay below ITERATION_BACKOFF * 8 ...
    c.accepted(FixedFactor(4.0), 0.1, None, False)
    c.accepted(FixedFactor(4.0), 0.1, None, False)
    assert c.h == 8.0 and c.proposal(0.0) == 8.0
    c.iteration_failed()
    assert c.retry(0.5, 0.0)
    bound = ITERATION_BACKOFF * 8.0
    c.accepted(FixedFactor(10.0), 0.1, None, False)
    assert c.h == 4.0                     # (no growth after the failure)
    c.accepted(FixedFactor(10.0), 0.1, None, False)
    assert c.h == 40.0
    assert c.proposal(0.0) == pytest.approx(bound * ITERATION_RELAX ** 2)
    # ... a bound that grows with every accepted step
    for _ in range(200):
        c.accepted(FixedFactor(1.0), 0.1, None, False)
    assert c.proposal(0.0) == 40.0


def test_initial_step():
    x, k1 = np.array([1.0, 2.0]), np.array([-1.0, 4.0])
    rtol, atol = 1e-3, 1e-6
    # 1 % of the ratio of the scaled rms norms of x and x'
    sc = atol + rtol * np.abs(x)
    d0 = np.sqrt(np.mean((x / sc) ** 2))
    d1 = np.sqrt(np.mean((k1 / sc) ** 2))
    assert initial_step(x, k1, 0.0, 10.0, rtol=rtol, atol=atol) == \
        pytest.approx(0.01 * d0 / d1, rel=1e-14)
    # at most a tenth of the span; given lengths win
    assert initial_step(x, k1, 0.0, 1e-4, rtol=rtol, atol=atol) == \
        pytest.approx(1e-5)
    assert initial_step(x, k1, 0, 1, rtol=rtol, atol=atol,
                        first_step=0.3) == 0.3
    assert initial_step(x, k1, 0, 1, rtol=rtol, atol=atol, fixed_step=0.2,
                        first_step=0.3) == 0.2
    # x = 0: 1e-6
    assert initial_step(np.zeros(2), k1, 0, 1, rtol=rtol, atol=atol) == 1e-6


def test_initial_steps_per_row():
    # rows of every kind: plain, x = 0, a state starting at 0 with a
    # slope (1e-6 or the ratio), squares that would overflow, not finite
    X = np.array([[1.0, 2.0], [0.0, 0.0], [0.0, 3.0], [1e200, -3e199],
                  [1.0, np.nan], [np.nan, 1.0], [2.0, 1e-300]])
    K1 = np.array([[-1.0, 4.0], [5.0, 1.0], [1e-3, 7.0], [2e199, 1e200],
                   [1.0, 1.0], [1.0, 1.0], [0.0, 0.0]])
    rtol, atol = 1e-3, np.array([1e-6, 1e-9])
    h = initial_steps(X, K1, 0.0, 10.0, rtol=rtol, atol=atol)
    # the closed form on the plain row, each row as its own initial_step
    sc = atol + rtol * np.abs(X[0])
    d0 = np.sqrt(np.mean((X[0] / sc) ** 2))
    d1 = np.sqrt(np.mean((K1[0] / sc) ** 2))
    assert h[0] == pytest.approx(0.01 * d0 / d1, rel=1e-14)
    assert h[1] == 1e-6
    # (scaled before squaring: the ratio of the norms stays finite)
    assert np.isfinite(h[3]) and h[3] == pytest.approx(0.01 * np.sqrt(
        np.mean((X[3] / (rtol * np.abs(X[3]))) ** 2)) / np.sqrt(np.mean((
            K1[3] / (rtol * np.abs(X[3]))) ** 2)), rel=1e-12)
    assert np.isnan(h[5])
    for k in range(len(X)):
        assert np.array_equal(h[k], initial_step(
            X[k], K1[k], 0.0, 10.0, rtol=rtol, atol=atol), equal_nan=True)
    assert initial_steps(np.zeros((3, 0)), np.zeros((3, 0)), 0.0, 1.0,
                         rtol=rtol, atol=1e-9).tolist() == [1e-6] * 3


def test_long_run_warning_names_the_tightest_limit():
    caps = [("max_step", 1e-3), ("the smallest delay", 1e-7)]
    with pytest.warns(wc.LongRunWarning, match=r"at least 1e\+07 steps: "
                      "the smallest delay limits every step to 1e-07; it "
                      "will stop at max_steps = 1000"):
        warn_many_steps(1.0, caps, 1000)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warn_many_steps(1.0, caps[:1], 10_000)          # 1000 steps: fine
        warn_many_steps(1.0, [("max_step", np.inf)], 10)



def test_pace_warning_projects_from_the_steps_taken():
    """warn_pace's projection is the steps so far scaled by the span left:
    1000 steps to t = 10 of 1e6 need 1e8 steps."""
    with pytest.warns(wc.LongRunWarning, match=r"reached t = 10 of 1e\+06 "
                      r"in 1000 steps \(mean step 0.01\): at this pace it "
                      r"needs about 1e\+08 steps; it will stop at max_steps "
                      r"= 100000 near t = 1e\+03"):
        warn_pace(0.0, 10.0, 1e6, 1000, 100_000)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warn_pace(0.0, 10.0, 1e3, 1000, 10**6)      # 1e5 steps: fine
        warn_pace(0.0, 0.0, 1e6, 1000, 10**6)       # no progress measured


def test_a_run_held_to_short_steps_over_a_long_horizon_warns_early(
        monkeypatch):
    """A PI loop with a delay over 1e7 s: its steps are held near a few
    delays (the iteration on the values inside a step), which no limit
    known before the run shows; after PACE_STEPS steps the run warns, at
    the caller's line, and where it says the budget ends is where the run
    stops (within its steps' growth)."""
    monkeypatch.setattr(control, "PACE_STEPS", 300)
    s = wc.tf("s")
    loop = wc.feedback((1 + 1 / (2 * s)) / (s + 1) * wc.delay(0.5), 1)
    with pytest.warns(wc.LongRunWarning, match="at this pace") as rec:
        r = wc.simulate(loop, [0.0, 1e7], inputs=1, max_steps=1000)
    (w,) = [w for w in rec if issubclass(w.category, wc.LongRunWarning)]
    assert w.filename == __file__
    near = float(str(w.message).split("near t = ")[1].split(";")[0])
    assert not r.success and "max_steps = 1000" in r.message
    t_stop = float(r.message.split("stopped at t = ")[1].split()[0])
    assert 0.5 * t_stop < near < 2 * t_stop
    with warnings.catch_warnings():
        warnings.simplefilter("error", wc.LongRunWarning)
        # a span the pace covers within MANY_STEPS, and a monitored run
        # (it ends where its monitor says): no warning
        wc.simulate(loop, [0.0, 2e3], inputs=1)
        wc.simulate(loop, [0.0, 1e7], inputs=1, max_steps=400,
                    monitor=lambda t0, t1, values: None)


def test_stiffness_switch():
    made = []

    def implicit():
        made.append(1)
        return "radau"
    sw = StiffnessSwitch("auto", implicit)
    with warnings.catch_warnings():
        warnings.simplefilter("error")               # auto: silently
        assert sw(2.5, "dopri") == "radau"
    assert made == [1] and sw.switched_at == 2.5
    assert sw.note() == " (stiffness detected: radau5 from t = 2.5 on)"
    # an explicit method chosen by the user: a warning, once, and it stays
    sw = StiffnessSwitch("dopri5", implicit)
    with pytest.warns(wc.StiffnessWarning, match="t = 1.5.*method='radau5'"):
        assert sw(1.5, "dopri") == "dopri"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert sw(2.0, "dopri") == "dopri"
    assert sw.switched_at is None and sw.note() == "" and made == [1]
