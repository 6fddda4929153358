"""Shared pieces of the network tests: tolerances, random connected
graphs, a nonlinear node model and the check that `Network` refuses an
argument."""

import numpy as np
import pytest
import control as ct

from wavecontrol.networks.graphs import chain_graph
from wavecontrol.networks.network import Network

TIGHT = dict(rtol=1e-10, atol=1e-12)


def random_connected_graph(n, extra, seed):
    rng = np.random.default_rng(seed)
    edges = [(int(rng.integers(0, k)), k) for k in range(1, n)]
    while len(edges) < n - 1 + extra:
        a, b = sorted(rng.choice(n, 2, replace=False).tolist())
        if (a, b) not in edges:
            edges.append((a, b))
    return edges


def cubic_node(name="cubic"):
    return ct.nlsys(lambda t, x, u, p: -p["a"] * x ** 3 + u,
                    lambda t, x, u, p: x, states=["q"], inputs=["u"],
                    outputs=["q"], params={"a": 0.5}, name=name)


def network_rejects(kw, exc, match):
    """`Network(graph, **kw)` raises `exc` matching `match`; `kw` may give
    the graph (default: a 3-node chain) and a `leader` (passed as
    `leaders`)."""
    kw = dict(kw)
    graph = kw.pop("graph", chain_graph(3))
    leader = kw.pop("leader", None)
    if leader is not None:
        kw["leaders"] = leader
    with pytest.raises(exc, match=match):
        Network(graph, **kw)
