"""Graphs: the edge-list helpers, graph objects and edge lists as
`Network` input, and the refusal of bad graphs."""

import numpy as np
import pytest
import networkx as nx

from wavecontrol.networks.graphs import chain_graph, lattice_graph, ring_graph
from wavecontrol.networks.network import Network, consensus_network

from network_cases import network_rejects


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


def test_network_rejects_bad_graphs():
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


@pytest.mark.parametrize("kw,exc,match", [
    (dict(directed=True, graph=nx.path_graph(3)), ValueError,
     "contradicts"),
])
def test_network_rejects_contradicting_direction(kw, exc, match):
    """An explicit `directed` must agree with a graph object."""
    network_rejects(kw, exc, match)


def test_empty_and_unhashable_graphs_are_refused():
    import numpy as np
    import wavecontrol as wc
    for g in ([], np.empty((0, 2), dtype=int)):
        with pytest.raises(ValueError, match="the network has no nodes"):
            wc.Network(g)
    with pytest.raises(TypeError, match="labels must be hashable"):
        wc.Network([([1], [2])])
