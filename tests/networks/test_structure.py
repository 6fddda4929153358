"""Structure checks: each theorem's hypotheses, with the offending links."""

import numpy as np
import pytest
import networkx as nx

from wavecontrol.networks.graphs import chain_graph, lattice_graph, ring_graph
from wavecontrol.networks.network import Network, consensus_network
from wavecontrol.networks.specs import Leader
from wavecontrol.networks.structure import (
    StructureCheck, StructureReport, check_connected, check_bidirectional,
    check_symmetric_gains, check_rings, check_node_scaled_gains,
    check_leader_reachability, check_leader_gains, check_discrete_weights,
    check_structure)


def test_two_way_chain_meets_theorem3():
    net = consensus_network(chain_graph(6), gain=5.0, delays=0.5)
    rep = check_structure(net)
    assert rep.holds and rep.theorem == "Theorem 3"
    assert check_connected(net).holds and check_bidirectional(net).holds
    assert check_symmetric_gains(net).holds
    assert "hypotheses hold" in repr(rep)
    assert rep["gain condition"].holds and bool(rep)


def test_no_delays_is_theorem2_with_average():
    rep = check_structure(consensus_network(lattice_graph(3, 3)))
    assert rep.theorem.startswith("Theorem 2") and "average" in rep.conclusion


def test_asymmetric_bidirectional_gains_are_outside():
    # (node 2 receives 1 and 3: not the per-node form of the remark either)
    gains = {(1, 2): 1.0, (2, 1): 2.0, (2, 3): 1.0, (3, 2): 3.0}
    net = Network(chain_graph(3), gain=gains, delays=0.2)
    sym = check_symmetric_gains(net)
    assert not sym.holds and sym.offending == [(1, 2), (2, 3)]
    assert not check_node_scaled_gains(net).holds
    assert "K_ij != K_ji" in sym.detail
    rep = check_structure(net)
    assert not rep.holds and "OUTSIDE" in repr(rep)
    assert rep["gain condition"].offending == [(1, 2), (2, 3)]
    assert [c.name for c in rep.failed] == ["gain condition"]


def test_non_spd_matrix_gain_is_reported():
    K = np.array([[1.0, 2.0], [2.0, 1.0]])        # symmetric, indefinite
    net = Network(chain_graph(3), gain=K, delays=0.2)
    sym = check_symmetric_gains(net)
    assert not sym.holds and "positive definite" in sym.detail
    assert len(sym.offending) == 2


def test_one_way_chain_is_not_a_ring():
    net = consensus_network(chain_graph(4), directed=True, delays=0.3)
    rings = check_rings(net)
    assert not rings.holds
    assert rings.offending == [(1, 2), (2, 3), (3, 4)]
    assert not check_connected(net).holds
    assert check_connected(net, "weak").holds
    rep = check_structure(net)
    assert not rep.holds


def test_unidirectional_ring_needs_identical_gains():
    ok = consensus_network(ring_graph(4), directed=True, gain=2.0,
                           delays=0.3)
    assert check_rings(ok).holds and check_structure(ok).holds
    bad = Network(ring_graph(4), directed=True, gain=[1, 1, 1, 3.0],
                  delays=0.3)
    r = check_rings(bad)
    assert not r.holds and "different gains" in r.detail
    assert len(r.offending) == 4


def test_mixed_two_way_links_and_ring():
    edges = [(1, 2), (2, 1), (2, 3), (3, 4), (4, 2)]
    net = Network(edges, directed=True, delays=0.1)
    assert not check_bidirectional(net).holds
    assert check_rings(net).holds
    assert check_structure(net).holds
    # an unbalanced group of one-way links (figure-eight sharing node 2 with
    # an extra chord) is not a set of closed rings
    edges2 = [(1, 2), (2, 3), (3, 1), (2, 4), (4, 1)]
    r = check_rings(Network(edges2, directed=True))
    assert not r.holds and "different numbers" in r.detail


def test_per_node_scaled_gains_remark():
    net = consensus_network(chain_graph(4), gain=2.0, delays=0.3,
                            scale=[1.0, 2.0, 3.0, 4.0])
    assert not check_symmetric_gains(net).holds
    assert check_node_scaled_gains(net).holds
    assert check_structure(net).holds
    G = np.array([[1.0, 0.0], [0.5, 1.0]])
    gains = {}
    for j, i in [(1, 2), (2, 1), (2, 3), (3, 2)]:
        gains[(j, i)] = G @ G.T / i
    gains[(3, 2)] = G @ G.T / 7.0           # node 2 receives two multiples
    r = check_node_scaled_gains(Network(chain_graph(3), gain=gains))
    assert not r.holds and (3, 2) in r.offending


def test_leader_checks():
    net = consensus_network(chain_graph(4), delays=0.2, leader=10.0)
    assert check_leader_reachability(net).holds
    assert check_structure(net).theorem.startswith("Theorem 4")
    far = consensus_network([(1, 2), (3, 4)], leader=10.0, followers=[1])
    r = check_leader_reachability(far)
    assert not r.holds and r.offending == [3, 4]
    # one-way links away from the leader still reach
    down = consensus_network(chain_graph(3), directed=True, leader=1.0)
    assert check_leader_reachability(down).holds
    up = consensus_network(chain_graph(3), directed=True, leader=1.0,
                           followers=[3])
    assert check_leader_reachability(up).offending == [1, 2]
    neg = consensus_network(chain_graph(3), leader=Leader(1.0, [1],
                                                          gain=-1.0))
    lg = check_leader_gains(neg)
    assert not lg.holds and lg.offending == [("x0", 1)]
    assert not check_leader_reachability(
        consensus_network(chain_graph(3))).holds


def test_discrete_weights():
    net = consensus_network(chain_graph(4), delays=2, dt=1)
    assert check_discrete_weights(net).holds
    assert check_structure(net).theorem.startswith("Theorem 5")
    big = consensus_network(chain_graph(4), delays=2, dt=1, gain=2.0)
    r = check_discrete_weights(big)
    assert not r.holds and (1, 2) in r.offending
    cont = consensus_network(chain_graph(3))
    assert not check_discrete_weights(cont).holds
    lead = consensus_network(chain_graph(3), dt=1, leader=1.0)
    assert check_structure(lead).holds


def test_repr_and_bool():
    c = StructureCheck("x", False, "because", [(1, 2)] * 10)
    s = repr(c)
    assert "FAILS" in s and "1 -> 2" in s and "+2 more" in s
    assert not c
    net = consensus_network(chain_graph(3))
    rep = check_structure(net)
    with pytest.raises(KeyError, match="no check named"):
        rep["nope"]
    assert rep["bidirectional links"].holds


def test_networkx_graph_and_errors():
    net = consensus_network(nx.cycle_graph(5), delays=0.1)
    assert check_structure(net).holds
    with pytest.raises(TypeError, match="Network"):
        check_structure(nx.path_graph(3))
    with pytest.raises(ValueError, match="strong"):
        check_connected(net, "full")
    for f in (check_connected, check_bidirectional, check_symmetric_gains,
              check_rings, check_node_scaled_gains, check_leader_reachability,
              check_leader_gains, check_discrete_weights):
        with pytest.raises(TypeError, match="Network"):
            f([(1, 2)])


def test_large_lattice_is_fast_and_holds():
    net = consensus_network(lattice_graph(100, 100), delays=("uniform", 0.3,
                                                            0.7, 0))
    rep = check_structure(net)
    assert rep.holds
