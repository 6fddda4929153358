"""Delayed linear models shared by the tests of wavecontrol.linear (beside
the package-wide ones in tests/models.py)."""

import numpy as np
import control as ct
from scipy.special import lambertw

import wavecontrol as wc
from wavecontrol.linear.system import LinearDelaySystem, delayss


def scalar(a, b, tau):
    """x' = a x + b x(t - tau)."""
    return delayss([[a]], delayterms=[(tau, [[b]])], name="scalar")


def chain_adjacency(n):
    Adj = np.zeros((n, n))
    for i in range(n - 1):
        Adj[i, i + 1] = Adj[i + 1, i] = 1
    return Adj


def paper_consensus(Adj, k, delays):
    """x_i' = sum_j k (x_j(t - T_ji) - x_i(t)): neighbours delayed, own state
    not; one channel per directed edge j -> i (paper, Section 3.1)."""
    n = Adj.shape[0]
    edges = [(i, j) for i in range(n) for j in range(n) if Adj[i, j]]
    B2 = np.zeros((n, len(edges)))
    C2 = np.zeros((len(edges), n))
    for c, (i, j) in enumerate(edges):
        B2[i, c] = k
        C2[c, j] = 1.0
    return LinearDelaySystem.from_matrices(
        -k * np.diag(Adj.sum(1)), None, B2, np.eye(n), C2, delays=delays,
        name="consensus")


def lambert_roots(a, b, tau, real_min, kmax=400):
    k = np.arange(-kmax, kmax + 1)
    r = a + lambertw(b * tau * np.exp(-a * tau), k) / tau
    r = np.unique(np.round(r, 13))
    return r[r.real >= real_min]


def cubic_delay_system():
    """x' = -x^3 + u + 0.5 w, y = x, z = sin(x)  (w = z delayed)."""
    core = ct.nlsys(lambda t, x, u, p: -x ** 3 + u[0] + 0.5 * u[1],
                    lambda t, x, u, p: np.array([x[0], np.sin(x[0])]),
                    inputs=["u", "w"], outputs=["y", "z"], states=["x"],
                    name="cubic")
    return wc.DelaySystem(core, [0.3])


def lti_with_input_delay():
    """e^{-0.25 s} / (s + 2) built by interconnect: a DelaySystem whose
    core is a LinearICSystem."""
    blk = ct.ss([[-2.]], [[1.]], [[1.]], [[0.]], inputs="e", outputs="v",
                name="blk")
    return wc.interconnect([blk, wc.delay(0.25, inputs=["v"],
                                          outputs=["vd"], name="D")],
                           inplist=["e"], outlist=["D.vd"], name="ic")
