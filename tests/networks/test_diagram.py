"""The block diagram: its blocks are named and wired as documented (one
per node, one delay block per delayed link, a source block per constant
or function leader, the leader system with its own delay blocks, one
static coupling block per node)."""

import numpy as np
import control as ct

from wavecontrol.networks.graphs import chain_graph
from wavecontrol.networks.network import consensus_network
from wavecontrol.networks.specs import Leader


def test_block_diagram_blocks_are_named_and_wired_as_documented():
    osc = ct.nlsys(lambda t, x, u, p: -x, lambda t, x, u, p: x, states=1,
                   inputs=0, outputs=1, name="osc")
    # links 1->2, 2->1 (no delay: a direct connection), 2->3, 3->2
    net = consensus_network(chain_graph(3), gain=2.0,
                            delays=[0.1, 0.0, 0.2, 0.3],
                            leader=[Leader(1.0, {1: 3.0}),
                                    Leader(osc, [3], delays=0.5, name="L")])
    sys = net.block_diagram()
    assert isinstance(sys.core, ct.InterconnectedSystem)
    assert [b.name for b in sys.core.syslist] == [
        "node1", "node2", "node3", "L", "d1_2", "d2_3", "d3_2", "x0src",
        "dL_3", "c1", "c2", "c3"]
    assert sys.nchannels == 4
    assert np.array_equal(sys.delays, [0.1, 0.2, 0.3, 0.5])
    # coupling blocks: [K_ji for each incoming term, -sum K] on [w; y_i]
    D = {b.name: np.asarray(b.D) for b in sys.core.syslist
         if b.name.startswith("c")}
    assert np.array_equal(D["c1"], [[2.0, 3.0, -5.0]])     # node 2, leader
    assert np.array_equal(D["c2"], [[2.0, 2.0, -4.0]])     # nodes 1, 3
    assert np.array_equal(D["c3"], [[2.0, 1.0, -3.0]])     # node 2, L
    assert sys.output_labels == ["x1", "x2", "x3"]
