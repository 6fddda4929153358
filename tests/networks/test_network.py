"""Network builder: paper examples against closed forms, hand-written
models and the exact discrete recursion; the two build paths; error paths."""

import numpy as np
import pytest
import control as ct
import networkx as nx
from hypothesis import given, settings, HealthCheck, strategies as st
from scipy.linalg import expm

import wavecontrol as wc
from wavecontrol.networks.network import (Network, Leader, Link, consensus_network,
                                 random_delays, chain_graph, ring_graph,
                                 lattice_graph, BLOCK_DIAGRAM_MAX_NODES)
from wavecontrol.networks.agreement import agreement_error, time_to_agreement

X0 = np.array([3.0, -1.0, 4.0, 1.0, -5.0, 9.0])
TIGHT = dict(rtol=1e-10, atol=1e-12)


def explicit_model(n, src, dst, gains, delays, m=1):
    """The delayed consensus written out by hand: states x (n*m, node-major),
    one channel per (delayed link, component) in link order, z = x_src,
    x_i' = sum_l K_l (w_l - x_i) (zero-delay links use x_src directly)."""
    src, dst = list(src), list(dst)
    dl = [k for k in range(len(src)) if delays[k] > 0]

    def upd(t, x, u, p):
        x = np.asarray(x).reshape(n, m)
        xd = np.zeros((n, m))
        for k in range(len(src)):
            i, j = dst[k], src[k]
            if delays[k] > 0:
                c = dl.index(k)
                xj = np.asarray(u[c * m:(c + 1) * m])
            else:
                xj = x[j]
            xd[i] += gains[k] @ (xj - x[i])
        return xd.reshape(-1)

    def out(t, x, u, p):
        x = np.asarray(x).reshape(n, m)
        z = [x[src[k]] for k in dl]
        return np.concatenate([x.reshape(-1)] + z) if z else x.reshape(-1)

    core = ct.nlsys(upd, out, states=n * m, inputs=len(dl) * m,
                    outputs=n * m + len(dl) * m)
    return wc.DelaySystem(core, np.repeat([delays[k] for k in dl], m))


def delayed_agreement_value(net, x0):
    """Closed form for symmetric two-way links and a constant history:
    I = sum_i x_i + sum_l K_l int_{t-T_l}^t x_src(l) is conserved, so the
    agreement value is I(0) / (n + sum_l K_l T_l)."""
    K = net.link_gains[:, 0, 0]
    T = net.link_delays
    s = net.link_src
    return (x0.sum() + (K * T * x0[s]).sum()) / (net.n + (K * T).sum())


# -- leaderless two-way chain (paper Example 3.1) ----------------------------
def test_chain_without_delays_agrees_at_average():
    net = consensus_network(chain_graph(6), gain=5.0)
    assert net.system("block").nchannels == 0
    T = np.linspace(0, 20, 101)
    r = net.simulate(T, X0, **TIGHT)
    assert r.output_labels == [f"x{i}" for i in range(1, 7)]
    np.testing.assert_allclose(r.outputs[:, -1], X0.mean(), atol=1e-6)
    # and the whole trajectory is expm(-k L t) x0
    L = nx.laplacian_matrix(nx.path_graph(6)).toarray()
    ref = np.array([expm(-5.0 * L * t) @ X0 for t in T]).T
    assert np.max(np.abs(r.outputs - ref)) < 1e-8


def test_chain_with_delays_agrees_elsewhere():
    net = consensus_network(chain_graph(6), gain=5.0,
                            delays=("uniform", 0.3, 0.7, 1))
    assert len(np.unique(net.link_delays)) == 10
    T = np.linspace(0, 80, 161)
    r = net.simulate(T, X0, rtol=1e-9, atol=1e-11)
    assert agreement_error(r)[0, -1] < 1e-6
    c = delayed_agreement_value(net, X0)
    np.testing.assert_allclose(r.outputs[:, -1], c, atol=1e-6)
    assert abs(c - X0.mean()) > 0.5         # generally not the average


@pytest.mark.slow
def test_chain_with_delays_matches_hand_written_model():
    net = consensus_network(chain_graph(6), gain=5.0,
                            delays=("uniform", 0.3, 0.7, 3))
    ref = explicit_model(6, net.link_src, net.link_dst, net.link_gains,
                         net.link_delays)
    T = np.linspace(0, 3, 16)
    r_ref = wc.simulate(ref, T, initial_state=X0, **TIGHT)
    for path in ("block", "vectorised"):
        r = net.simulate(T, X0, path=path, **TIGHT)
        assert np.max(np.abs(r.outputs - r_ref.outputs)) < 1e-9, path


def test_unidirectional_ring_agrees_at_average_without_delays():
    net = consensus_network(ring_graph(5), gain=2.0, directed=True)
    assert net.nlinks == 5
    x0 = np.arange(5.0)
    r = net.simulate(np.linspace(0, 30, 31), x0, **TIGHT)
    np.testing.assert_allclose(r.outputs[:, -1], x0.mean(), atol=1e-6)


def test_unidirectional_ring_with_delays_reaches_agreement():
    net = consensus_network(ring_graph(5), gain=1.0, directed=True,
                            delays=random_delays(
                                [(j, (j % 5) + 1) for j in range(1, 6)],
                                mean=0.5, spread=0.2, seed=4))
    r = net.simulate(np.linspace(0, 80, 81), np.arange(5.0),
                     path="vectorised")
    assert agreement_error(r)[0, -1] < 1e-5


# -- leaders ------------------------------------------------------------------
@pytest.mark.parametrize("seed", [0, pytest.param(1, marks=pytest.mark.slow)])
def test_followers_converge_to_constant_leader_whatever_the_delays(seed):
    net = consensus_network(chain_graph(6), gain=5.0,
                            delays=("uniform", 0.3, 0.7, seed), leader=10.0,
                            followers=[1], leader_gain=5.0)
    r = net.simulate(np.linspace(0, 400, 401), X0, path="vectorised",
                     rtol=1e-8, atol=1e-10)
    e = agreement_error(r, reference=10.0)[0]
    assert e[-1] < 1e-6
    assert e[200:300].max() < 1e-2 * e[100:200].max()    # decaying


def test_leader_delayed_link_and_matrix_gain_match_hand_model():
    # a delayed constant leader is the constant itself after T_01
    G = np.array([[1.0, 0.3], [0.0, 0.8]])
    net = consensus_network(chain_graph(3), gain_factor=G, delays=0.4,
                            leader=Leader([1.0, -2.0], {1: 2.0}, delays=0.2))
    K = G @ G.T
    assert np.allclose(net.link_gains[0], K)
    # hand model: add leader as a node with zero dynamics and a 0.2 s link
    n, m = 4, 2
    src = list(net.link_src + 1) + [0]
    dst = list(net.link_dst + 1) + [1]
    gains = list(net.link_gains) + [2.0 * np.eye(2)]
    dl = list(net.link_delays) + [0.2]
    ref = explicit_model(n, src, dst, gains, dl, m=m)
    x0 = np.array([0.5, 0.1, -1.0, 2.0, 3.0, 0.0])
    T = np.linspace(0, 6, 31)
    rr = wc.simulate(ref, T, initial_state=np.r_[1.0, -2.0, x0], **TIGHT)
    for path in ("block", "vectorised"):
        r = net.simulate(T, x0, path=path, **TIGHT)
        assert r.output_labels[:2] == ["x1[0]", "x1[1]"]
        assert np.max(np.abs(r.outputs - rr.outputs[2:])) < 1e-9, path


def measured_period(t, y):
    """Mean spacing of upward zero crossings of y - mean(y)."""
    y = y - y.mean()
    k = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
    tc = t[k] - y[k] * (t[k + 1] - t[k]) / (y[k + 1] - y[k])
    return np.diff(tc)


@pytest.mark.slow
def test_followers_of_sine_leader_become_periodic_with_period_4pi():
    x0f = lambda t: 10 * np.sin(t / 2)
    net = consensus_network(chain_graph(6), gain=5.0,
                            delays=("uniform", 0.3, 0.7, 2), leader=x0f,
                            leader_gain=5.0)
    T = np.linspace(0, 240, 12001)
    r = net.simulate(T, X0, path="vectorised")
    late = T > 160
    for i in range(6):
        per = measured_period(T[late], r.outputs[i, late])
        assert per.size >= 4
        np.testing.assert_allclose(per, 4 * np.pi, rtol=2e-4)
    # and periodic: x(t + 4 pi) = x(t) late (linear interpolation on the
    # 0.02 s grid: error ~ 0.02^2 / 8 * |x''| ~ 1e-4)
    t_late = T[late]
    for i in range(6):
        yi = np.interp(t_late[t_late < 220] + 4 * np.pi, T, r.outputs[i])
        assert np.max(np.abs(yi - r.outputs[i, late][t_late < 220])) < 1e-2


@pytest.mark.slow
def test_system_leader_agrees_with_function_leader():
    # leader x0' = A x0 with output 10 sin(t/2): a python-control system
    A = np.array([[0.0, 0.5], [-0.5, 0.0]])
    osc = ct.nlsys(lambda t, x, u, p: A @ x, lambda t, x, u, p: [10 * x[0]],
                   states=2, inputs=0, outputs=1, name="osc")
    lead_sys = Leader(osc, [1, 4], delays={1: 0.3, 4: 0.0}, gain=2.0,
                      initial_state=[0.0, 1.0])
    lead_fn = Leader(lambda t: 10 * np.sin(t / 2), [1, 4],
                     delays={1: 0.3, 4: 0.0}, gain=2.0)
    kw = dict(gain=1.0, delays=("uniform", 0.2, 0.6, 5))
    net_s = consensus_network(chain_graph(6), leader=lead_sys, **kw)
    net_f = consensus_network(chain_graph(6), leader=lead_fn, **kw)
    assert net_s.nstates == 8
    T = np.linspace(0, 4, 21)
    rf = net_f.simulate(T, X0, path="vectorised", **TIGHT)
    # same history before t0: nodes held, the oscillator on its orbit
    hist = lambda t: np.r_[X0, np.sin(t / 2), np.cos(t / 2)]
    for path in ("block", "vectorised"):
        rs = net_s.simulate(T, history=hist, path=path, **TIGHT)
        np.testing.assert_allclose(rs.states[6], np.sin(T / 2), atol=1e-9)
        # differences: the delayed channel's dense output of the sine
        assert np.max(np.abs(rs.outputs - rf.outputs)) < 1e-7, path


# -- the two build paths -------------------------------------------------------
def random_connected_graph(n, extra, seed):
    rng = np.random.default_rng(seed)
    edges = [(int(rng.integers(0, k)), k) for k in range(1, n)]
    while len(edges) < n - 1 + extra:
        a, b = sorted(rng.choice(n, 2, replace=False).tolist())
        if (a, b) not in edges:
            edges.append((a, b))
    return edges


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


def test_auto_path_threshold():
    small = consensus_network(chain_graph(BLOCK_DIAGRAM_MAX_NODES),
                              delays=0.1)
    big = consensus_network(chain_graph(BLOCK_DIAGRAM_MAX_NODES + 1),
                            delays=0.1)
    assert isinstance(small.system().core, ct.InterconnectedSystem)
    assert not isinstance(big.system().core, ct.InterconnectedSystem)
    assert small.system() is small.block_diagram()      # cached


def cubic_node(name="cubic"):
    return ct.nlsys(lambda t, x, u, p: -p["a"] * x ** 3 + u,
                    lambda t, x, u, p: x, states=["q"], inputs=["u"],
                    outputs=["q"], params={"a": 0.5}, name=name)


def scalar_only_node():
    return ct.nlsys(lambda t, x, u, p: [-float(x[0]) ** 3 * 0.5
                                        + float(u[0])],
                    lambda t, x, u, p: [float(x[0])], states=["q"],
                    inputs=["u"], outputs=["q"])


def test_nonlinear_node_model_broadcasts_or_loops_with_same_result():
    edges = chain_graph(7)
    T = np.linspace(0, 5, 26)
    x0 = np.linspace(-2, 2, 7)
    kw = dict(gain=1.0, delays=("uniform", 0.2, 0.6, 0))
    n_vec = Network(edges, cubic_node(), **kw)
    n_loop = Network(edges, cubic_node(), vectorised=False, **kw)
    n_scal = Network(edges, scalar_only_node(), **kw)
    r = [n.simulate(T, x0, path=p, **TIGHT) for n, p in
         [(n_vec, "vectorised"), (n_loop, "vectorised"),
          (n_scal, "vectorised"), (n_vec, "block")]]
    assert n_vec._cache["vec_info"]["groups"][0].kind == "vec"
    assert n_loop._cache["vec_info"]["groups"][0].kind == "loop"
    assert n_scal._cache["vec_info"]["groups"][0].kind == "loop"
    for ri in r[1:]:
        assert np.max(np.abs(ri.outputs - r[0].outputs)) < 1e-9
    assert r[0].output_labels[0] == "q1"
    with pytest.raises(ValueError, match="do not broadcast"):
        Network(edges, scalar_only_node(), vectorised=True, **kw).vectorised()


def test_per_node_models_with_same_param_names_keep_their_params():
    a_vals = {1: 0.2, 2: 1.0, 3: 3.0}
    models = {i: ct.nlsys(lambda t, x, u, p: -p["a"] * x + u, None,
                          states=1, inputs=1, outputs=1,
                          params={"a": a_vals[i]}, name=f"m{i}")
              for i in (1, 2, 3)}
    net = Network(chain_graph(3), models, gain=0.0, delays=0.5)
    x0 = np.ones(3)
    T = np.linspace(0, 2, 11)
    for path in ("block", "vectorised"):
        r = net.simulate(T, x0, path=path, **TIGHT)
        for k, i in enumerate((1, 2, 3)):
            np.testing.assert_allclose(r.outputs[k], np.exp(-a_vals[i] * T),
                                       rtol=1e-8)


def test_per_node_gain_variant_reaches_agreement():
    # remark after Theorem 3: K_i = G G^T / k_i, K_ij != K_ji
    net = consensus_network(chain_graph(5), gain=3.0, delays=0.3,
                            scale={1: 1.0, 2: 2.0, 3: 0.5, 4: 4.0, 5: 1.5})
    assert not np.allclose(net.link_gains[0], net.link_gains[1])
    assert net.check_structure().holds
    r = net.simulate(np.linspace(0, 150, 76), np.arange(5.0),
                     path="vectorised")
    e = agreement_error(r)[0]
    assert e[-1] < 1e-7 * e[0]


def test_networkx_graph_and_digraph_inputs():
    g = nx.path_graph([1, 2, 3])
    net = consensus_network(g, delays={(1, 2): 0.1, (2, 1): 0.2,
                                       (2, 3): 0.3, (3, 2): 0.4})
    assert [(lk.src, lk.dst, lk.delay) for lk in net.links] == [
        (1, 2, 0.1), (2, 1, 0.2), (2, 3, 0.3), (3, 2, 0.4)]
    assert "1 -> 2" in repr(net.links[0])
    d = nx.DiGraph([("a", "b"), ("b", "c"), ("c", "a")])
    net = consensus_network(d)
    assert net.directed and net.nlinks == 3 and net.nodes == ["a", "b", "c"]
    assert net.output_labels == ["xa", "xb", "xc"]


def test_graph_helpers():
    assert chain_graph(3).tolist() == [[1, 2], [2, 3]]
    assert ring_graph(3).tolist() == [[1, 2], [2, 3], [3, 1]]
    e = lattice_graph(2, 3)
    assert len(e) == 7 and e.min() == 1 and e.max() == 6
    assert len(lattice_graph(3, 3, periodic=True)) == 18
    g = nx.grid_2d_graph(2, 3)
    assert len(e) == g.number_of_edges()
    with pytest.raises(ValueError, match="n >= 3"):
        ring_graph(2)
    with pytest.raises(ValueError, match="positive integer"):
        chain_graph(0)
    with pytest.raises(ValueError, match="rows, cols >= 3"):
        lattice_graph(2, 3, periodic=True)


def test_random_delays_helper():
    links = [(1, 2), (2, 1), (2, 3)]
    d = random_delays(links, mean=0.5, spread=0.2, seed=3)
    assert set(d) == set(links)
    assert all(0.3 <= v <= 0.7 for v in d.values())
    assert d == random_delays(links, seed=3)
    di = random_delays(links, mean=3, spread=2, seed=1, dt=1)
    assert all(v == int(v) and 1 <= v <= 5 for v in di.values())
    links4 = [(1, 2), (2, 1), (2, 3), (3, 2)]
    d4 = random_delays(links4, seed=5)
    net = consensus_network(chain_graph(3), delays=d4)
    assert net.link_delays.tolist() == [d4[k] for k in links4]
    assert set(random_delays(consensus_network(chain_graph(3)))) == {
        (1, 2), (2, 1), (2, 3), (3, 2)}
    with pytest.raises(ValueError, match="mean - spread"):
        random_delays(links, mean=0.1, spread=0.2)
    with pytest.raises(ValueError, match="no whole number"):
        random_delays(links, mean=0.5, spread=0.1, dt=1)


def test_history_dict_and_initial_state_forms():
    net = consensus_network(chain_graph(3), delays=0.5)
    T = np.linspace(0, 1, 3)
    r1 = net.simulate(T, {1: 1.0, 2: 2.0, 3: 3.0})
    r2 = net.simulate(T, [1.0, 2.0, 3.0])
    assert np.array_equal(r1.outputs, r2.outputs)
    r3 = net.simulate(T, [1.0, 2.0, 3.0], history={1: 0.0, 2: 0.0, 3: 0.0})
    assert not np.allclose(r3.outputs, r2.outputs)


# -- discrete time --------------------------------------------------------------
def discrete_reference(n, src, dst, delays, x0, steps, gamma=None, x0l=0.0):
    """x_i(t+1) = x_i + 1/k_i (sum_j (x_j(t - T_ji) - x_i) + gamma_i (x0 - x_i)),
    k_i = 1 + n_i + gamma_i, x(t) = x(0) for t < 0 (numpy loop)."""
    gamma = np.zeros(n) if gamma is None else np.asarray(gamma, float)
    nin = np.bincount(dst, minlength=n)
    k = 1.0 + nin + gamma
    X = np.empty((steps, n))
    X[0] = x0
    for t in range(steps - 1):
        s = gamma * (x0l - X[t])
        for l in range(len(src)):
            tt = max(t - int(delays[l]), 0)
            s[dst[l]] += X[tt, src[l]] - X[t, dst[l]]
        X[t + 1] = X[t] + s / k
    return X


def test_discrete_model_is_exact_recursion_both_paths():
    edges = random_connected_graph(7, 3, seed=5)
    net = consensus_network(edges, delays=("uniform", 0, 4, 9), dt=1)
    assert net.isdtime() and set(net.link_delays) <= {0, 1, 2, 3, 4}
    assert 0 in net.link_delays
    x0 = np.random.default_rng(0).uniform(-1, 1, 7)
    T = np.arange(60.0)
    X = discrete_reference(7, net.link_src, net.link_dst, net.link_delays,
                           x0, 60)
    for path in ("block", "vectorised"):
        r = net.simulate(T, x0, path=path)
        np.testing.assert_allclose(r.outputs, X.T, rtol=0, atol=1e-13)


def test_discrete_leader_version():
    net = consensus_network(chain_graph(5), delays=("uniform", 1, 3, 2),
                            dt=1, leader=10.0, followers=[1, 4])
    x0 = np.arange(5.0)
    X = discrete_reference(5, net.link_src, net.link_dst, net.link_delays,
                           x0, 400, gamma=[1, 0, 0, 1, 0], x0l=10.0)
    r = net.simulate(np.arange(400.0), x0, path="vectorised")
    np.testing.assert_allclose(r.outputs, X.T, atol=1e-12)
    assert np.max(np.abs(r.outputs[:, -1] - 10)) < 1e-8


@st.composite
def connected_graphs(draw):
    n = draw(st.integers(2, 9))
    parents = [draw(st.integers(0, k - 1)) for k in range(1, n)]
    edges = {(p, k) for k, p in zip(range(1, n), parents)}
    pairs = [(a, b) for a in range(n) for b in range(a + 1, n)]
    extra = draw(st.lists(st.sampled_from(pairs), max_size=n)) if pairs \
        else []
    edges |= set(extra)
    edges = sorted(edges)
    delays = draw(st.lists(st.integers(0, 6), min_size=2 * len(edges),
                           max_size=2 * len(edges)))
    x0 = draw(st.lists(st.floats(-10, 10), min_size=n, max_size=n))
    return n, edges, delays, x0


@settings(max_examples=20, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(connected_graphs())
def test_theorem5_random_graphs_random_integer_delays_agree(case):
    n, edges, delays, x0 = case
    net = consensus_network(edges, delays=np.array(delays, float), dt=1,
                            nodes=range(n))
    assert net.check_structure().holds
    steps = 2000
    r = net.simulate(np.arange(float(steps)), x0, path="vectorised")
    spread0 = max(x0) - min(x0)
    err = agreement_error(r)[0]
    assert err[-1] <= 1e-6 * max(spread0, 1.0)
    # the agreement value lies within the initial range (averaging)
    assert min(x0) - 1e-9 <= r.outputs[0, -1] <= max(x0) + 1e-9


# -- error paths -----------------------------------------------------------------
@pytest.mark.parametrize("kw,exc,match", [
    (dict(delays=-0.1), ValueError, "1 -> 2.*>= 0"),
    (dict(delays=np.nan), ValueError, "finite"),
    (dict(delays={(1, 2): 0.1}), ValueError, "no delay for"),
    (dict(delays={(1, 9): 0.1}), ValueError, "node 9"),
    (dict(delays={(1, 3): 0.1}), ValueError, "no link 1 -> 3"),
    (dict(delays=[0.1, 0.2]), ValueError, "one per link"),
    (dict(delays=("normal", 0.5, 0.1)), ValueError, "uniform"),
    (dict(delays=("uniform", 0.5, 0.1, 0)), ValueError, "low <= high"),
    (dict(delays="abc"), TypeError, "must be a number"),
    (dict(gain=np.ones((2, 3))), ValueError, r"\(1, 1\) matrix"),
    (dict(gain={(1, 2): 1.0}), ValueError, "no value for links"),
    (dict(gain=np.inf), ValueError, "finite"),
    (dict(gain="average"), ValueError, "scale='average'"),
    (dict(gain=[1.0, 2.0, 3.0, 4.0], symmetric=True), ValueError,
     "differs from the reverse"),
    (dict(gain=-1.0, symmetric=True), ValueError,
     "not symmetric positive definite"),
    (dict(gain=2.0, gain_factor=1.0), ValueError, "not both"),
    (dict(scale="degree"), ValueError, "average"),
    (dict(scale={1: 1.0}), ValueError, "no k_i"),
    (dict(scale=[1.0, 0.0, 1.0]), ValueError, "> 0"),
    (dict(dt=-1), ValueError, "dt must be"),
    (dict(leader=Leader(1.0, [7])), ValueError, "follower 7"),
    (dict(leader=Leader(1.0, [1, 1])), ValueError, "twice"),
    (dict(leader=Leader([1.0, 2.0], [1])), ValueError, "m = 1"),
    (dict(leader=Leader(lambda t: [1.0, 2.0], [1])), ValueError,
     "returned 2"),
    (dict(leader=Leader("x", [1])), TypeError, "signal must be"),
    (dict(leader=Leader(1.0, [1], delays={2: 0.1})), ValueError,
     "not a follower"),
    (dict(leader=Leader(1.0, [1], initial_state=[0.0])), ValueError,
     "only for leader systems"),
    (dict(leader=Leader(ct.ss(-1, 1, 1, 0), [1])), ValueError,
     "no inputs"),
    (dict(leaders=[1.0]), TypeError, "Leader"),
    (dict(vectorised="yes"), TypeError, "vectorised"),
    (dict(directed=True, graph=nx.path_graph(3)), ValueError,
     "contradicts"),
])
def test_network_rejects_bad_arguments(kw, exc, match):
    graph = kw.pop("graph", chain_graph(3))
    leader = kw.pop("leader", None)
    if leader is not None:
        kw["leaders"] = leader
    with pytest.raises(exc, match=match):
        Network(graph, **kw)


def test_network_rejects_bad_graphs_and_models():
    with pytest.raises(ValueError, match="self-loop"):
        Network([(1, 1)])
    with pytest.raises(ValueError, match="given twice"):
        Network([(1, 2), (2, 1)])
    with pytest.raises(ValueError, match="not a .j, i. pair"):
        Network([(1, 2, 3)])
    with pytest.raises(TypeError, match="graph must be"):
        Network(5)
    with pytest.raises(ValueError, match="shape"):
        Network(np.zeros((3, 3), int))
    with pytest.raises(ValueError, match="no nodes"):
        Network([])
    with pytest.raises(ValueError, match="not in `nodes`"):
        Network(chain_graph(3), nodes=[1, 2])
    with pytest.raises(ValueError, match="feedthrough"):
        Network(chain_graph(3), ct.ss(-1, 1, 1, 1))
    with pytest.raises(ValueError, match="feedthrough"):
        Network(chain_graph(3), ct.nlsys(lambda t, x, u, p: -x,
                                         lambda t, x, u, p: x + u,
                                         states=1, inputs=1, outputs=1))
    with pytest.raises(TypeError, match="delay-free"):
        Network(chain_graph(3), wc.DelaySystem(
            ct.ss(-1, [[1, 1]], [[1], [1]], 0), [0.5]))
    with pytest.raises(ValueError, match="m=2 but the node model has 1"):
        Network(chain_graph(3), ct.ss(-1, 1, 1, 0), m=2)
    with pytest.raises(ValueError, match="has no system for nodes"):
        Network(chain_graph(3), {1: ct.ss(-1, 1, 1, 0)})
    with pytest.raises(ValueError, match="dt="):
        Network(chain_graph(3), ct.ss(1, 1, 1, 0, dt=1), dt=2)
    with pytest.raises(ValueError, match="whole number"):
        consensus_network(chain_graph(3), delays=0.5, dt=1)


def test_simulate_and_system_reject_bad_arguments():
    net = consensus_network(chain_graph(3), delays=0.2)
    T = np.linspace(0, 1, 5)
    with pytest.raises(TypeError, match="no inputs"):
        net.simulate(T, 0.0, inputs=1.0)
    with pytest.raises(ValueError, match="has 2 values"):
        net.simulate(T, [1.0, 2.0])
    with pytest.raises(ValueError, match="no value for nodes"):
        net.simulate(T, {1: 1.0})
    with pytest.raises(ValueError, match="path must be"):
        net.system("fast")
    with pytest.raises(ValueError, match="not a node"):
        net.index(9)
    with pytest.raises(ValueError, match="followers given without"):
        consensus_network(chain_graph(3), followers=[1])


def test_repr_and_user_objects_untouched():
    node = cubic_node()
    p = dict(node.params)
    net = Network(chain_graph(4), node, delays=0.3)
    net.block_diagram()
    net.vectorised()
    assert node.params == p and node.name == "cubic"
    s = repr(net)
    assert "4 nodes" in s and "6 links" in s and "two-way" in s
    assert isinstance(net.links[0], Link)
    with pytest.raises(ValueError):
        net.link_delays[0] = 1.0
