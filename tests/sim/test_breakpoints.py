"""Values at breakpoints are right limits (as python-control's and MATLAB's
step responses are right-continuous), and as accurate as between them."""

from fractions import Fraction

import numpy as np
import pytest
import control as ct

import wavecontrol as wc


def test_delayed_step_is_one_from_the_delay_on():
    # ControlSystems.jl's delay step test: y = 0 before t = 1, 1 from t = 1
    t = np.linspace(0, 3, 31)
    r = wc.simulate(wc.delay(1.0, inputs="u", outputs="y"), t, inputs=1.0)
    np.testing.assert_allclose(r.outputs, np.where(t >= 1.0, 1.0, 0.0),
                               atol=1e-12)
    # the last time point on the breakpoint: the right limit too
    r = wc.simulate(wc.delay(1.0, inputs="u", outputs="y"), [0, 0.5, 1.0],
                    inputs=1.0)
    np.testing.assert_array_equal(r.outputs, [0, 0, 1])


def test_delayed_ramp_is_continuous_at_the_delay():
    r = wc.simulate(wc.delay(1.0, inputs="u", outputs="y"),
                    np.linspace(0, 2, 5), inputs=lambda t: t)
    np.testing.assert_allclose(r.outputs, [0, 0, 0, 0.5, 1.0], atol=1e-12)


def test_delayed_step_in_a_loop_matches_closed_form():
    # y' = u(t - 1), u = 1: y = max(t - 1, 0); the output y + u(t - 1)
    # jumps at t = 1 from 0 to 1
    P = ct.ss([[0.]], [[1.]], [[1.], [1.]], [[0.], [1.]], inputs="ud",
              outputs=["y", "yd"])
    D = wc.delay(1.0, inputs="u", outputs="ud")
    sys = wc.interconnect([P, D], inplist="u", outlist=["y", "yd"],
                          inputs="u", outputs=["y", "s"])
    t = np.array([0, 0.5, 1.0, 1.5, 2.0])
    r = wc.simulate(sys, t, inputs=1.0)
    y = np.maximum(t - 1, 0)
    np.testing.assert_allclose(r.outputs[0], y, atol=1e-12)
    np.testing.assert_allclose(r.outputs[1], y + (t >= 1), atol=1e-12)


def _neutral_exact(levels=10):
    """x'(t) = -x(t - 1) + 0.5 x'(t - 1), x = 1 for t <= 0: the method of
    steps in exact rational arithmetic.  pieces[k]: coefficients of x on
    [k - 1, k] in s = t - (k - 1)."""
    def deriv(c):
        return [c[i] * i for i in range(1, len(c))] or [Fraction(0)]
    pieces = [None]
    prev, dprev = [Fraction(1)], [Fraction(0)]
    for _ in range(levels):
        n = max(len(prev), len(dprev))
        rhs = [-(prev[i] if i < len(prev) else 0)
               + Fraction(1, 2) * (dprev[i] if i < len(dprev) else 0)
               for i in range(n)]
        cur = [sum(prev)] + [c / (i + 1) for i, c in enumerate(rhs)]
        if len(pieces) == 1:
            cur[0] = Fraction(1)
        pieces.append(cur)
        prev, dprev = cur, deriv(cur)

    def value(c, s):
        return float(sum(ci * Fraction(s) ** i for i, ci in enumerate(c)))

    def x(t):
        k = min(int(np.floor(t)) + 1, levels)
        return value(pieces[k], t - (k - 1))

    def xdot_right(t):
        k = int(np.floor(t)) + 1           # the piece starting at t
        return value(deriv(pieces[k]), t - (k - 1))
    return x, xdot_right


def test_neutral_outputs_at_breakpoints_are_accurate_right_limits():
    # states x; outputs x and x' (x' jumps by 0.5^k at t = k)
    core = ct.ss([[0.]], [[-1., 0.5]], [[1.], [0.], [1.], [0.]],
                 [[0, 0], [-1., 0.5], [0, 0], [-1., 0.5]])
    sys = wc.DelaySystem(core, [1.0, 1.0])
    x, xdot = _neutral_exact(11)
    t = np.array([0, 5.99, 6, 6.01, 6.99, 7, 7.01, 8, 8.5, 9, 9.5, 10])
    r = wc.simulate(sys, t, history=1.0, channel_history=[1.0, 0.0],
                    rtol=1e-10, atol=1e-12)
    ex = np.array([x(s) for s in t])
    exd = np.array([xdot(s) for s in t])
    on = np.isin(t, [6, 7, 8, 9, 10])
    err_x, err_d = np.abs(r.outputs[0] - ex), np.abs(r.outputs[1] - exd)
    assert err_x.max() < 1e-9 and err_d.max() < 1e-9
    # the jump at t = 7 is 2^-7: a left limit would be off by that much
    assert abs(xdot(7.0) - xdot(6.9999999)) > 5e-3
    # on the breakpoints as accurate as between them (within 10x)
    assert err_d[on].max() <= 10 * max(err_d[~on].max(), 1e-12)
