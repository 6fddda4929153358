"""certify on SwitchingNetwork: what is (and is not) certified.

The common-metric rate is recomputed here from hand-built Laplacians, and
the guarantee |x(t) - mean| <= exp(-lambda t) |x(0) - mean| is checked on
simulated responses (V = |x - mean|^2 decreases at least at rate 2 lambda_2
of the active mode's symmetric Laplacian, whatever the switching).
"""

import numpy as np
import pytest

import wavecontrol as wc

N = 5
RING, CHAIN = wc.ring_graph(N), wc.chain_graph(N)
# gains chosen so that the least algebraic connectivity is the ring's
# (0.5 * 1.382 = 0.691 < 3 * 0.382 = 1.146): the minimum, not the mode 0
GAIN_RING, GAIN_CHAIN = 0.5, 3.0


def laplacian(edges, n, gain=1.0, start=1):
    """Symmetric Laplacian of an undirected edge list, gain per edge."""
    L = np.zeros((n, n))
    for a, b in np.asarray(edges).tolist():
        i, j = a - start, b - start
        L[i, j] -= gain
        L[j, i] -= gain
        L[i, i] += gain
        L[j, j] += gain
    return L


def lambda2(L):
    return float(np.sort(np.linalg.eigvalsh(L))[1])


@pytest.fixture(scope="module")
def free_switching():
    modes = [wc.Network(RING, gain=GAIN_RING),
             wc.Network(CHAIN, gain=GAIN_CHAIN)]
    sched = wc.random_schedule(2, 0.3, 6.0, mean_extra=0.2, seed=3)
    return wc.SwitchingNetwork(modes, sched), modes


def test_delay_free_switching_certified_with_common_rate(free_switching):
    sn, modes = free_switching
    cert = wc.certify(sn)
    assert cert.holds and bool(cert)
    assert cert.theorem.startswith("Theorem 2 in a common metric")
    lam = min(lambda2(laplacian(RING, N, GAIN_RING)),
              lambda2(laplacian(CHAIN, N, GAIN_CHAIN)))
    np.testing.assert_allclose(lam, GAIN_RING * (2 - 2 * np.cos(2 * np.pi
                                                                / N)))
    rate = cert["common metric"]
    assert rate.holds
    np.testing.assert_allclose(rate.value, lam, rtol=1e-12)
    assert f"exp(-{lam:.4g} t)" in cert.guarantee
    # each mode's own certificate is Theorem 2 and listed as holding
    for q, mode in enumerate(modes):
        own = wc.certify(mode)
        assert own.holds and own.theorem.startswith("Theorem 2")
        assert cert[f"mode {q}"].holds
    assert cert["joint connectivity"].holds


def test_delay_free_switching_meets_the_guaranteed_decay(free_switching):
    sn, modes = free_switching
    lam = wc.certify(sn)["common metric"].value
    x0 = np.array([3.0, -1.0, 0.5, 2.0, -4.0])
    T = np.unique(np.concatenate([np.linspace(0.0, 6.0, 61),
                                  sn.schedule.times]))
    r = sn.simulate(T, x0, rtol=1e-10, atol=1e-12)
    assert r.success
    Y = np.asarray(r.y)
    mean = x0.mean()
    np.testing.assert_allclose(Y.mean(axis=0), mean, atol=1e-9)
    dist = np.linalg.norm(Y - mean, axis=0)
    bound = np.exp(-lam * r.time) * np.linalg.norm(x0 - mean)
    assert np.all(dist <= bound + 1e-9)
    # and the bound is not vacuous: a faster rate is violated somewhere
    # (the slowest mode is active for long enough)
    assert np.any(dist > np.exp(-3 * lam * r.time)
                  * np.linalg.norm(x0 - mean) + 1e-9)


def test_delayed_modes_not_certified_mode_verdicts_reported():
    ring = wc.Network(wc.ring_graph(4), delays=0.3)        # Theorem 3
    one_way = wc.Network(wc.chain_graph(4), directed=True,
                         delays=0.5)                       # not strongly c.
    sn = wc.SwitchingNetwork([ring, one_way],
                             wc.schedule([0.0, 1.0, 2.0], [0, 1, 0]))
    cert = wc.certify(sn)
    assert cert.theorem is None and not cert.holds and not bool(cert)
    for q, mode in enumerate([ring, one_way]):
        own = wc.certify(mode)
        assert cert[f"mode {q}"].holds == bool(own.holds)
    assert cert["mode 0"].holds and not cert["mode 1"].holds
    assert cert["joint connectivity"].holds
    assert any("delays switch" in s for s in cert.notes)
    assert cert.guarantee == ""


def test_delayed_modes_each_certified_still_not_certified():
    modes = [wc.Network(wc.ring_graph(4), delays=0.3),
             wc.Network(wc.chain_graph(4), delays=0.5)]
    cert = wc.certify(wc.SwitchingNetwork(modes, wc.schedule([0, 1],
                                                             [0, 1])))
    assert cert.theorem is None and not cert.holds
    for q, mode in enumerate(modes):
        own = wc.certify(mode)
        assert own.holds
        assert cert[f"mode {q}"].holds
        assert own.theorem in cert[f"mode {q}"].name


def test_failing_mode_breaks_delay_free_certificate():
    modes = [wc.Network(wc.ring_graph(4)),
             wc.Network(wc.chain_graph(4), directed=True)]
    own = wc.certify(modes[1])
    assert not own.holds
    cert = wc.certify(wc.SwitchingNetwork(modes, wc.schedule([0, 1],
                                                             [0, 1])))
    assert cert.theorem is None and not cert.holds
    assert cert["mode 0"].holds and not cert["mode 1"].holds
    assert any("no common metric" in s for s in cert.notes)
    with pytest.raises(KeyError):
        cert["common metric"]


def test_joint_connectivity_without_connected_modes():
    nodes = [1, 2, 3, 4]
    a = wc.Network([(1, 2), (3, 4)], nodes=nodes)
    b = wc.Network([(2, 3), (4, 1)], nodes=nodes)
    sched = wc.schedule([0, 1], [0, 1])
    cert = wc.certify(wc.SwitchingNetwork([a, b], sched))
    assert cert["joint connectivity"].holds
    assert not cert["mode 0"].holds and not cert["mode 1"].holds
    assert not wc.certify(a).holds and not wc.certify(b).holds
    assert cert.theorem is None and not cert.holds
    assert not any("not even jointly connected" in s for s in cert.notes)
    # not jointly connected: node 3 and 4 never talk to 1 and 2
    c = wc.Network([(1, 2)], nodes=nodes)
    d = wc.Network([(3, 4)], nodes=nodes)
    cert = wc.certify(wc.SwitchingNetwork([c, d], sched))
    assert not cert["joint connectivity"].holds
    assert cert.theorem is None and not cert.holds
    assert any("not even jointly connected" in s for s in cert.notes)


def test_timed_link_network_has_no_theorem():
    law = wc.varying_delay(lambda t: 0.3 + 0.1 * np.sin(t), 0.4)
    net = wc.Network(wc.ring_graph(3), delays=law)
    cert = wc.certify(net)
    assert cert.theorem is None and not cert.holds
    assert any("time-varying delay" in s for s in cert.notes)
    # the same law in a switching network: no theorem, modes uncertified
    sn = wc.SwitchingNetwork([net, wc.Network(wc.chain_graph(3),
                                              delays=law)],
                             wc.schedule([0, 2], [0, 1]))
    cs = wc.certify(sn)
    assert cs.theorem is None and not cs.holds
    assert not cs["mode 0"].holds and not cs["mode 1"].holds


def test_delays_given_to_the_switching_network_are_not_certified():
    # the modes are delay-free, the delays come with the SwitchingNetwork:
    # no common-metric certificate (it holds for delay-free modes only)
    ring = wc.Network(wc.ring_graph(4))
    path = wc.Network([(1, 2), (2, 3), (3, 4)], nodes=ring.nodes)
    sched = wc.schedule([0, 2, 4], [0, 1, 0])
    sw = wc.SwitchingNetwork([ring, path], sched, delays=0.2)
    assert sw.delayed
    c = wc.certify(sw)
    assert c.theorem is None and not c.holds
    free = wc.SwitchingNetwork([ring, path], sched)
    assert not free.delayed
    assert wc.certify(free).theorem.startswith("Theorem 2 in a common metric")
