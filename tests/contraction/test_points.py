"""Where the contraction functions evaluate
(wavecontrol.contraction._points): TimeResponseData points at their own
times with their recorded inputs, box sampling, and the errors about the
points, samples, seed and t.

Every number is checked against an independent reference: numpy eigvalsh of
a matrix built here, a closed-form expression derived by hand (in comments),
or an analytic Jacobian evaluated in the test.
"""

import numpy as np
import pytest
import control as ct

from wavecontrol.contraction.conditions import tau_form_condition
from wavecontrol.contraction.rates import contraction_rate

from contraction_systems import FD_TOL, SS2


# ---------------------------------------------------------------------------
# TimeResponseData points
# ---------------------------------------------------------------------------

def test_time_response_points_use_own_time_and_recorded_inputs():
    # x' = -(2 + sin t) x + u x^2   ->  J = -(2 + sin t) + 2 u x
    sys = ct.nlsys(lambda t, x, u, p: -(2 + np.sin(t)) * x + u[0] * x ** 2,
                   None, inputs=1, states=1, outputs=1)
    T = np.linspace(0, 4, 41)
    U = 0.5 * np.cos(T)
    resp = ct.input_output_response(sys, T, U, X0=[0.8])
    res = contraction_rate(sys, resp)
    # raw (unsqueezed) arrays: resp.inputs is squeezed to 1-D for SISO
    xs, us = resp.x[0], resp.u[0]
    ref = -(2 + np.sin(resp.time)) + 2 * us * xs
    np.testing.assert_allclose(res.rates, ref, atol=FD_TOL)
    np.testing.assert_allclose(res.times, resp.time)
    k = np.argmax(ref)
    assert res.worst_time == pytest.approx(resp.time[k])
    assert res.npoints == 41 and not res.sampled
    # an explicit constant input overrides the recorded one
    res0 = contraction_rate(sys, resp, inputs=[0.0])
    np.testing.assert_allclose(res0.rates, -(2 + np.sin(resp.time)),
                               atol=FD_TOL)
    # the same trajectory for the tau-form condition
    tau = tau_form_condition(sys, [[2.0]], 0.5, resp)
    np.testing.assert_allclose(tau.margins, 4.0 - 2 * 0.5 * ref, atol=1e-6)


# ---------------------------------------------------------------------------
# Box sampling details
# ---------------------------------------------------------------------------

def test_box_corners_included_and_seed_reproducible():
    f = lambda t, x: -x
    res = contraction_rate(f, ([0, 1, 2], [1, 2, 3]), samples=10, seed=42)
    assert res.npoints == 10 + 8
    res2 = contraction_rate(f, ([0, 1, 2], [1, 2, 3]), samples=10, seed=42)
    np.testing.assert_array_equal(res.rates, res2.rates)
    # n > 10: no corners
    n = 11
    res = contraction_rate(f, (np.zeros(n), np.ones(n)), samples=7, seed=0)
    assert res.npoints == 7
    assert "no corners" in repr(res)



# ---------------------------------------------------------------------------
# Error paths (through contraction_rate)
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, exc, match", [
    (dict(sys=SS2, points=[0.0, 0.0, 0.0]), ValueError, "2 states"),
    (dict(sys=SS2, points=np.zeros((0, 2))), ValueError, "empty"),
    (dict(sys=SS2, points=[[0.0, np.nan]]), ValueError, "NaN"),
    (dict(sys=SS2, points=np.zeros((2, 2, 2))), ValueError, "shape"),
    (dict(sys=SS2, points="box"), TypeError, "unknown points form"),
    (dict(sys=SS2, points={"lower": 0}), TypeError, "unknown points form"),
    (dict(sys=SS2, points=[[0, 1], [2]]), TypeError, "unknown points form"),
    (dict(sys=SS2, points=([0, 0], [1, 1], [2, 2])), ValueError,
     "read as a box"),
    (dict(sys=SS2, points=([0, 0], [1])), ValueError, "same length"),
    (dict(sys=SS2, points=([0, 0, 0], [1, 1, 1])), ValueError, "2 states"),
    (dict(sys=SS2, points=([1, 0], [0, 1])), ValueError, "lower bound"),
    (dict(sys=SS2, points=([0, -np.inf], [1, 1])), ValueError, "NaN"),
    (dict(sys=SS2, points=([0, 0], [1, 1]), samples=0), ValueError,
     "samples"),
    (dict(sys=SS2, points=([0, 0], [1, 1]), samples=2.5), TypeError,
     "samples"),
    (dict(sys=SS2, points=([0, 0], [1, 1]), seed="x"), TypeError, "seed"),
    (dict(sys=SS2, points=[0.0, 0.0], seed=1), ValueError, "box"),
    (dict(sys=SS2, points=[0.0, 0.0], samples=50), ValueError, "box"),
    (dict(sys=SS2, points=[[0.0, 0.0]], t=[1.0, 2.0]), ValueError,
     "one time per point"),
    (dict(sys=SS2, points=[[0.0, 0.0]], t=np.inf), ValueError, "NaN"),
])
def test_points_errors(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        contraction_rate(**kwargs)


def test_time_response_errors():
    sys = ct.nlsys(lambda t, x, u, p: -x, None, inputs=1, states=1,
                   outputs=1)
    resp = ct.input_output_response(sys, np.linspace(0, 1, 5), 0, X0=[1.0])
    with pytest.raises(ValueError, match="drop t"):
        contraction_rate(sys, resp, t=1.0)
    with pytest.raises(ValueError, match="box"):
        contraction_rate(sys, resp, seed=0)
    with pytest.raises(ValueError, match="1 components but system .* 2 states"):
        contraction_rate(SS2, resp)
