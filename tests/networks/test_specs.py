"""Link and leader specifications: gains, gain factors, delays, leaders
and the per-node scaling, and the refusal of bad ones."""

import numpy as np
import pytest
import control as ct

from wavecontrol.networks.graphs import chain_graph
from wavecontrol.networks.network import consensus_network
from wavecontrol.networks.specs import Leader
from wavecontrol.networks.agreement import agreement_error

from network_cases import network_rejects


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
])
def test_network_rejects_bad_arguments(kw, exc, match):
    """Bad gains, delays, scales and leaders, each named."""
    network_rejects(kw, exc, match)


def test_discrete_delays_must_be_whole_samples():
    with pytest.raises(ValueError, match="whole number"):
        consensus_network(chain_graph(3), delays=0.5, dt=1)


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
