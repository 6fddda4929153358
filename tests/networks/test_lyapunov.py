"""network_lyapunov: the Lyapunov-Krasovskii function of Theorem 3's proof,
against its closed form at t0, a hand-written quadrature, and the proof's
V' (non-increasing exactly when the theorem's gain condition holds)."""

import numpy as np
import pytest
import control as ct
from scipy.integrate import cumulative_simpson

from wavecontrol.contraction.certify import certify
from wavecontrol.networks.lyapunov import LyapunovKrasovskii, network_lyapunov
from wavecontrol.networks.graphs import chain_graph, lattice_graph, ring_graph
from wavecontrol.networks.network import Network, consensus_network

DELAYS = ("uniform", 0.3, 0.7, 1)
T = np.linspace(0, 4, 401)
SIM = dict(rtol=1e-9, atol=1e-11, path="vectorised")


def two_responses(net, seed=0):
    rng = np.random.default_rng(seed)
    xa = rng.normal(size=net.n * net.m)
    xb = rng.normal(size=net.n * net.m)
    ra = net.simulate(T, xa, **SIM)
    rb = net.simulate(T, xb, **SIM)
    assert ra.success and rb.success
    return xa, xb, ra, rb


CERTIFIED = {
    "chain": lambda: consensus_network(chain_graph(6), gain=5.0,
                                       delays=DELAYS),
    "mesh": lambda: consensus_network(lattice_graph(3, 3), gain=2.0,
                                      delays=DELAYS),
    "ring": lambda: consensus_network(ring_graph(5), directed=True,
                                      gain=2.0, delays=DELAYS),
    "leader": lambda: consensus_network(chain_graph(4), gain=2.0,
                                        delays=DELAYS, leader=3.0),
    "per-node": lambda: consensus_network(chain_graph(5), gain=4.0,
                                          delays=DELAYS, scale="average"),
    "m=2": lambda: consensus_network(chain_graph(3), gain=[[2.0, 0.5],
                                                           [0.5, 1.0]],
                                     delays=DELAYS),
}


@pytest.mark.parametrize("name", list(CERTIFIED))
def test_nonincreasing_along_certified_networks(name):
    net = CERTIFIED[name]()
    assert certify(net).holds
    xa, xb, ra, rb = two_responses(net)
    L = network_lyapunov(net, ra, rb)
    assert isinstance(L, LyapunovKrasovskii)
    # t = 0: the integral terms start at zero, V = 1/2 sum w_i |dx_i(0)|^2
    w = np.ones(net.n) if net.node_scale is None else net.node_scale
    d0 = (xa - xb).reshape(net.n, net.m)
    V0 = 0.5 * np.sum(w[:, None] * d0 ** 2)
    assert L.V[0] == pytest.approx(V0, rel=1e-14)
    assert L.links[0] == 0.0
    # tight: no step of V increases at all, and V really moves
    assert L.nonincreasing(tol=1e-12)
    assert L.max_increase < 0 and L.V[-1] < 0.9 * L.V[0]
    # the theorem's gain condition: the imbalance term vanishes, V' <= 0
    assert np.max(np.abs(L.imbalance)) <= 1e-12 * V0
    assert np.all(L.rate <= 1e-12 * V0)
    # the proof's V', integrated, gives back V (two independent routes)
    I = cumulative_simpson(L.rate, x=L.time, initial=0.0)
    assert np.max(np.abs(L.V - L.V[0] - I)) < 2e-4 * np.ptp(L.V)


def test_matches_a_hand_written_quadrature_for_two_nodes():
    k, T12, T21 = 3.0, 0.4, 0.9
    net = consensus_network([(1, 2)], gain=k, delays={(1, 2): T12,
                                                      (2, 1): T21})
    Tf = np.linspace(0, 3, 3001)
    xa, xb = [1.0, -1.0], [0.2, 0.7]
    ra = net.simulate(Tf, xa, **SIM)
    rb = net.simulate(Tf, xb, **SIM)
    L = network_lyapunov(net, ra, rb)
    d = ra.states - rb.states                        # (2, N), held before 0

    def integral(j, t, Tl):
        s = np.linspace(t - Tl, t, 4001)
        v = np.interp(s, Tf, d[j], left=d[j][0])
        return np.trapezoid(k * v ** 2, s) - Tl * k * d[j][0] ** 2
    for t in (0.25, 0.6, 1.3, 2.9):
        n = int(round(t / (Tf[1] - Tf[0])))
        # link 1 -> 2 (delay T12) carries x1, link 2 -> 1 (T21) carries x2
        ref = 0.5 * (d[0][n] ** 2 + d[1][n] ** 2) + 0.5 * (
            integral(0, t, T12) + integral(1, t, T21))
        assert L.V[n] == pytest.approx(ref, rel=1e-5)


def test_asymmetric_gains_break_monotonicity_yet_the_network_agrees():
    gains = {(1, 2): 1.0, (2, 1): 4.0, (2, 3): 1.0, (3, 2): 4.0}
    net = consensus_network(chain_graph(3), gain=gains, delays=0.5)
    assert not certify(net).holds
    xa, xb, ra, rb = two_responses(net, seed=3)
    L = network_lyapunov(net, ra, rb)
    # measured: V increases (the imbalance term is positive somewhere) ...
    assert L.max_increase > 1e-5 * L.V[0] and not L.nonincreasing(1e-6)
    assert np.max(L.imbalance) > 0.01 * L.V[0]
    assert np.max(L.rate) > 1e-3 * L.V[0]         # the proof's V' > 0
    # ... the formula with the imbalance still integrates back to V ...
    I = cumulative_simpson(L.rate, x=L.time, initial=0.0)
    assert np.max(np.abs(L.V - L.V[0] - I)) < 2e-4 * np.ptp(L.V)
    # ... and the network agrees anyway: the theorem is sufficient only
    spread = np.ptp(ra.outputs, axis=0)
    assert spread[-1] < 0.05 * spread[0]


def test_weights_and_plot_and_repr():
    net = consensus_network(chain_graph(3), gain=2.0, delays=0.4)
    _, _, ra, rb = two_responses(net)
    L1 = network_lyapunov(net, ra, rb)
    L2 = network_lyapunov(net, ra, rb, weights=2.0)
    np.testing.assert_allclose(L2.V, 2 * L1.V, rtol=1e-12)
    assert "LyapunovKrasovskii" in repr(L1)
    import matplotlib.pyplot as plt
    ax = L1.plot()
    assert len(ax.lines) == 3
    plt.close("all")


def test_network_lyapunov_rejects_bad_arguments():
    net = consensus_network(chain_graph(3), delays=0.3)
    r = net.simulate(T[:50], [1.0, 0.0, -1.0])
    r2 = net.simulate(T[:40], [0.0, 1.0, -1.0])
    with pytest.raises(TypeError, match="Network"):
        network_lyapunov("net", r, r)
    with pytest.raises(TypeError, match="TimeResponseData"):
        network_lyapunov(net, np.zeros((3, 5)), r)
    with pytest.raises(ValueError, match="share their time points"):
        network_lyapunov(net, r, r2)
    other = consensus_network(chain_graph(4), delays=0.3)
    with pytest.raises(ValueError, match="states per time"):
        network_lyapunov(other, r, r)
    with pytest.raises(ValueError, match="discrete-time"):
        network_lyapunov(consensus_network(chain_graph(3), dt=1), r, r)
    agent = ct.nlsys(lambda t, x, u, p: -x ** 3 + u, None, states=1,
                     inputs=1, outputs=1, name="cubic")
    with pytest.raises(ValueError, match="protocol"):
        network_lyapunov(Network(chain_graph(3), agent, delays=0.2), r, r)
    with pytest.raises(ValueError, match="weights"):
        network_lyapunov(net, r, r, weights=[1.0, -1.0, 1.0])
    with pytest.raises(TypeError, match="weights"):
        network_lyapunov(net, r, r, weights="ones")
    with pytest.raises(ValueError, match="at least 3"):
        network_lyapunov(net, *(2 * [net.simulate(T[:2], [1.0, 0, 0])]))
    L = network_lyapunov(net, r, r)
    with pytest.raises(ValueError, match="tol"):
        L.nonincreasing(-1.0)
