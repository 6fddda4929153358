"""The vectorised core against the block diagram: the same model (to
round-off on the same steps) with many distinct delays, leaders and
matrix gains."""

import numpy as np

import wavecontrol as wc
from wavecontrol.networks.network import Network, consensus_network
from wavecontrol.networks.specs import Leader

from network_cases import random_connected_graph


def test_block_diagram_and_vectorised_paths_agree_on_20_nodes():
    edges = random_connected_graph(20, 10, seed=11)
    net = consensus_network(edges, gain=2.0,
                            delays=("uniform", 0.2, 0.8, 12))
    assert len(np.unique(net.link_delays)) == net.nlinks == 58
    a, b = net.block_diagram(), net.vectorised()
    assert a.nstates == b.nstates == 20 and a.state_labels == b.state_labels
    assert np.array_equal(np.sort(a.delays), np.sort(b.delays))
    x0 = np.random.default_rng(13).uniform(-5, 5, 20)
    T = np.linspace(0, 6, 31)
    # the same steps: the same model up to round-off
    ra = wc.simulate(a, T, initial_state=x0, fixed_step=0.02)
    rb = wc.simulate(b, T, initial_state=x0, fixed_step=0.02)
    assert ra.output_labels == rb.output_labels
    assert np.max(np.abs(ra.outputs - rb.outputs)) < 1e-12
    # adaptive steps: round-off-level differences in the error estimates
    # change the step sequences, so the paths differ by the integration
    # error (a few 1e-9 here: 58 distinct delays, breakpoints kept to 2
    # levels)
    ra = wc.simulate(a, T, initial_state=x0, rtol=1e-11, atol=1e-13)
    rb = wc.simulate(b, T, initial_state=x0, rtol=1e-11, atol=1e-13)
    assert np.max(np.abs(ra.outputs - rb.outputs)) < 2e-8


def test_paths_agree_with_leaders_and_matrix_gains():
    edges = random_connected_graph(6, 3, seed=3)
    rng = np.random.default_rng(8)
    G = rng.standard_normal((2, 2))
    net = Network(edges, gain_factor=G, m=2,
                  delays=("uniform", 0.2, 0.8, 1),
                  leaders=[Leader([1.0, 2.0], [0], delays=0.3),
                           Leader(lambda t: [np.sin(t), np.cos(t)], {4: 0.5},
                                  delays=0.0, name="x00")])
    x0 = rng.uniform(-1, 2, 12)
    T = np.linspace(0, 3, 16)
    ra = net.simulate(T, x0, path="block", fixed_step=0.05)
    rb = net.simulate(T, x0, path="vectorised", fixed_step=0.05)
    assert np.max(np.abs(ra.outputs - rb.outputs)) < 1e-12


def test_vectorised_coupling_same_compiled_and_in_scipy(monkeypatch):
    # the compiled coupling pass against scipy's products (the extension
    # switched off for the coupling only): the same trajectories, and both
    # against the block diagram's
    from wavecontrol.sim import kernels
    net = consensus_network(wc.ring_graph(12), delays=("uniform", 0.3, 0.7,
                                                       5))
    x0 = np.random.default_rng(3).uniform(-1, 1, 12)
    T = np.linspace(0, 3, 31)
    kernels._load()
    assert kernels._state["coupling"] is not None or \
        not kernels.available()
    fast = net.simulate(T, x0, path="vectorised").outputs
    monkeypatch.setitem(kernels._state, "coupling", None)
    slow = net.simulate(T, x0, path="vectorised").outputs
    np.testing.assert_array_equal(fast, slow)
    ref = net.simulate(T, x0, path="block", rtol=1e-10, atol=1e-12).outputs
    np.testing.assert_allclose(fast, ref, atol=1e-5)


def test_channels_follow_the_receivers_and_rows_sum_in_link_order():
    # the channels are the delayed links sorted by receiver (stably); each
    # row of Kw still adds its terms in link order: Kw @ w equals, to the
    # bit, the sums written out link by link in Python floats; and each
    # row holds consecutive channels (the form of the reduced reads)
    rng = np.random.default_rng(4)
    edges = random_connected_graph(15, 12, seed=4)
    net = Network(edges, gain=rng.uniform(0.5, 2.0, 2 * len(edges)),
                  delays=("uniform", 0.2, 0.8, 9))
    sys = net.vectorised()
    Kw = net._cache["vec_info"]["Kw"]
    links = sorted(range(net.nlinks), key=lambda k: net.link_dst[k])
    np.testing.assert_array_equal(sys.delays, net.link_delays[links])
    np.testing.assert_array_equal(Kw.indices, np.arange(Kw.shape[1]))
    M, _ = sys.delayed_input_map
    assert (M != Kw).nnz == 0
    channel = {k: j for j, k in enumerate(links)}
    w = rng.standard_normal(Kw.shape[1])
    want = np.zeros(Kw.shape[0])
    for k in range(net.nlinks):                       # link order
        i = net.link_dst[k]
        want[i] = want[i] + net.link_gains[k, 0, 0] * w[channel[k]]
    np.testing.assert_array_equal(Kw @ w, want)
