"""Systems and references shared by the contraction tests (test_rates,
test_conditions, test_dynamics, test_points): the paper's mass-spring-damper
in (x, y) coordinates, Van der Pol with its analytic J_s, and small linear
systems for the error paths."""

import inspect

import numpy as np
import control as ct

FD_TOL = 1e-7          # finite-difference Jacobians: error ~1e-10 relative


def lam_max_sym(M):
    return np.linalg.eigvalsh(0.5 * (M + M.T))[-1]


def assert_documented(func):
    """Every keyword of `func` is named in its docstring, which has Notes."""
    doc = func.__doc__
    assert "Notes\n    -----" in doc
    for name in inspect.signature(func).parameters:
        assert name in doc, f"{func.__name__}: {name} not documented"


# The paper's mass-spring-damper in (x, y) coordinates
B_MSD, OMEGA = 0.5, np.sqrt(5.0)
A_MSD = np.array([[-B_MSD, OMEGA], [-OMEGA, 0.0]])


def f_msd(t, z):
    x, y = z
    return np.array([OMEGA * y - B_MSD * x, -OMEGA * x])


# Van der Pol
#
# x'' - mu (1 - x^2) x' + x = 0 with state (x1, x2) = (x, x'):
#   J   = [[0, 1], [-1 - 2 mu x1 x2, mu (1 - x1^2)]]
#   J_s = [[0, -mu x1 x2], [-mu x1 x2, mu (1 - x1^2)]]
#   lambda_max(J_s) = (a + sqrt(a^2 + 4 c^2)) / 2,  a = mu(1 - x1^2),
#                     c = mu x1 x2.
# It grows with |x2|; on |x2| <= 1 with s = x1^2:
#   lambda_max <= mu/2 [(1 - s) + sqrt((1 - s)^2 + 4 s)] = mu/2 [(1-s)+(1+s)]
#              = mu,
# attained at the origin and on |x2| = 1 (so at the corners). Hence on the
# box [-1, 1]^2 the exact supremum is mu, and at the corners (always
# evaluated) lambda_max = mu.

MU = 1.5


def vdp_sys():
    return ct.nlsys(
        lambda t, x, u, p: np.array(
            [x[1], p["mu"] * (1 - x[0] ** 2) * x[1] - x[0]]),
        None, states=2, inputs=0, outputs=2, params={"mu": MU}, name="vdp")


def vdp_Js(x, mu=MU):
    c = -mu * x[0] * x[1]
    return np.array([[0.0, c], [c, mu * (1 - x[0] ** 2)]])


VDP_BOX = ([-1.0, -1.0], [1.0, 1.0])


# error paths
LIN = lambda t, x: -x
SS2 = ct.ss(-np.eye(2), np.zeros((2, 1)), np.eye(2), 0)
