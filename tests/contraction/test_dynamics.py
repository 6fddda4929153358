"""The dynamics as the contraction functions see them
(wavecontrol.contraction._dynamics): the Jacobian conventions, params and
inputs (and the system left unmutated), interconnected systems, and the
errors about the system, its inputs, params and Jacobian.

Every number is checked against an independent reference: numpy eigvalsh of
a matrix built here, a closed-form expression derived by hand (in comments),
or an analytic Jacobian evaluated in the test.
"""

import copy

import numpy as np
import pytest
import control as ct

from wavecontrol.contraction.rates import contraction_rate

from contraction_systems import FD_TOL, LIN, SS2, lam_max_sym


def test_linear_rate_with_exact_jacobian_conventions(rand_A):
    # system: jacobian(t, x, u, params); callable: jacobian(t, x)
    calls = []

    def jac_sys(t, x, u, params):
        calls.append((t, x.shape, u.shape, params))
        return rand_A

    sys = ct.nlsys(lambda t, x, u, p: rand_A @ x, None, inputs=1, states=3,
                   outputs=3, params={"a": 1.0})
    res = contraction_rate(sys, np.ones(3), jacobian=jac_sys, t=2.5,
                           params={"b": 2.0})
    # exact: no differencing (eigh vs eigvalsh may differ in the last bit)
    assert res.rate == pytest.approx(lam_max_sym(rand_A), rel=1e-14)
    assert calls == [(2.5, (3,), (1,), {"a": 1.0, "b": 2.0})]

    # the jacobian given is really the one used (not finite differences)
    res = contraction_rate(lambda t, x: rand_A @ x, np.ones(3),
                           jacobian=lambda t, x: -np.eye(3))
    assert res.rate == -1.0


def test_params_and_inputs_used_and_system_not_mutated():
    # x' = -a x + u x^2 : J = -a + 2 u x
    sys = ct.nlsys(lambda t, x, u, p: -p["a"] * x + u[0] * x ** 2, None,
                   inputs=1, states=1, outputs=1, params={"a": 1.0})
    before = copy.deepcopy(sys.params)
    res = contraction_rate(sys, [[0.5]], params={"a": 3.0}, inputs=[2.0])
    assert res.rate == pytest.approx(-3.0 + 2 * 2.0 * 0.5, abs=FD_TOL)
    assert sys.params == before
    assert not hasattr(sys, "_current_params") or \
        sys._current_params.get("a", 1.0) == 1.0
    res = contraction_rate(sys, [[0.5]])                 # defaults: a=1, u=0
    assert res.rate == pytest.approx(-1.0, abs=FD_TOL)


def test_interconnected_system():
    A = np.array([[-2.0, 1.0], [0.0, -1.0]])
    updfcn = lambda t, x, u, p: A @ x + np.array([0.0, u[0]])
    Cblk = ct.nlsys(None, lambda t, x, u, p: -0.5 * u, inputs="y",
                    outputs="u", name="C")
    P2 = ct.nlsys(updfcn, lambda t, x, u, p: x[0], inputs="u",
                  outputs="y", states=2, name="P")
    sys = ct.interconnect([P2, Cblk], inputs=[], outputs="y")
    Acl = A + np.array([[0.0, 0.0], [-0.5, 0.0]])
    res = contraction_rate(sys, np.zeros(2))
    assert res.rate == pytest.approx(lam_max_sym(Acl), abs=FD_TOL)


# ---------------------------------------------------------------------------
# Error paths (through contraction_rate)
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, exc, match", [
    (dict(sys=42, points=[0.0]), TypeError, "python-control system"),
    (dict(sys=ct.tf([1], [1, 1]), points=[0.0]), TypeError, "control.ss"),
    (dict(sys=ct.ss(-0.5, 1, 1, 0, dt=0.1), points=[0.0]), ValueError,
     "discrete-time"),
    (dict(sys=ct.ss([], [], [], [[1.0]]), points=[0.0]), ValueError,
     "no states"),
    (dict(sys=LIN, points=[0.0], inputs=[1.0]), TypeError, "inputs"),
    (dict(sys=LIN, points=[0.0], params={"a": 1}), TypeError, "params"),
    (dict(sys=SS2, points=[0.0, 0.0], params={"a": 1}), ValueError,
     "StateSpace"),
    (dict(sys=SS2, points=[0.0, 0.0], params=[1]), TypeError, "dict"),
    (dict(sys=SS2, points=[0.0, 0.0], inputs=[1.0, 2.0]), ValueError,
     "inputs must be"),
    (dict(sys=SS2, points=[0.0, 0.0], inputs=[np.nan]), ValueError, "NaN"),
    (dict(sys=SS2, points=[0.0, 0.0], jacobian=-np.eye(2)), TypeError,
     "jacobian must be callable"),
    (dict(sys=SS2, points=[0.0, 0.0],
          jacobian=lambda t, x, u, p: np.eye(3)), ValueError,
     "jacobian returned shape"),
    (dict(sys=LIN, points=[0.0, 0.0], metric=np.eye(2), jacobian=1),
     TypeError, "jacobian"),
    (dict(sys=lambda t, x: np.zeros(3), points=[0.0, 0.0]), ValueError,
     "returned shape"),
    (dict(sys=lambda t, x: np.full(2, np.nan), points=[0.0, 0.0]),
     ValueError, "not finite"),
])
def test_dynamics_errors(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        contraction_rate(**kwargs)
