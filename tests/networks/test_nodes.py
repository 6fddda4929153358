"""Node models: nonlinear models evaluated on stacked arrays or in a
loop, per-node models keeping their own parameters, and the refusal of
bad models and time bases."""

import numpy as np
import pytest
import control as ct

import wavecontrol as wc
from wavecontrol.networks.graphs import chain_graph
from wavecontrol.networks.network import Network

from network_cases import TIGHT, cubic_node, network_rejects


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


def test_network_rejects_bad_models():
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


@pytest.mark.parametrize("kw,exc,match", [
    (dict(dt=-1), ValueError, "dt must be"),
    (dict(vectorised="yes"), TypeError, "vectorised"),
])
def test_network_rejects_bad_time_base_and_flags(kw, exc, match):
    """A bad `dt` or `vectorised` flag is refused."""
    network_rejects(kw, exc, match)
