"""certify: the paper's results applied to pairs, coupled systems and
networks, each verdict checked against an independent reference (closed
forms, dense grids, simulations)."""

import numpy as np
import pytest
import control as ct

import wavecontrol as wc
from wavecontrol.contraction.certify import Certificate, Condition, DiffusionPair, certify
from wavecontrol.waves.channels import couple, wave_channel
from wavecontrol.sim.rest import rest_history
from wavecontrol.networks.graphs import chain_graph, lattice_graph, ring_graph
from wavecontrol.networks.network import Network, consensus_network

B, W2, KD = 0.5, 5.0, 1.0
OMEGA = np.sqrt(W2)


def mass_f(t, x):
    """The paper's f_i = [omega y - b x, -omega x] (two-mass PD example)."""
    return np.array([OMEGA * x[1] - B * x[0], -OMEGA * x[0]])


def pd_system(kp, T12=2.0, T21=4.0):
    """x_i'' + b x_i' + w^2 x_i = kd (x_j'(t-T) - x_i') + kp (x_j(t-T) - x_i),
    written by hand in (x, v) with the delayed partner (x, v) as channels."""
    def upd(t, s, w, p):
        x1, v1, x2, v2 = s
        a1 = -B * v1 - W2 * x1 + KD * (w[1] - v1) + kp * (w[0] - x1)
        a2 = -B * v2 - W2 * x2 + KD * (w[3] - v2) + kp * (w[2] - x2)
        return [v1, a1, v2, a2]
    core = ct.nlsys(upd, lambda t, s, w, p: np.r_[s[2], s[3], s[0], s[1]],
                    states=4, inputs=4, outputs=4, name="pd")
    return wc.DelaySystem(core, [T21, T21, T12, T12])


BOX4 = (-3 * np.ones(4), 3 * np.ones(4))


# ---------------------------------------------------------------------------
# Theorem 1: the two-mass PD example and its D-only version
# ---------------------------------------------------------------------------
def test_pd_example_fails_the_coupling_metric_condition():
    kp = 5.0
    # the paper's transformed gain, written from the text
    K_paper = np.array([[KD, 0.0], [kp / OMEGA, 0.0]])
    cert = certify(DiffusionPair(mass_f, mass_f, wc.pd_coupling_gain(
        KD, kp, OMEGA), T12=2.0, T21=4.0), region=BOX4)
    assert isinstance(cert, Certificate)
    assert not cert.holds and not bool(cert) and cert.applies
    assert cert.theorem.startswith("Theorem 1")
    failed = [c.name for c in cert.failed]
    assert len(failed) == 1 and "coupling-metric condition" in failed[0]
    c = cert["coupling-metric condition"]
    np.testing.assert_allclose(c.value.transformed, K_paper, rtol=1e-15)
    # K is not symmetric: its skew part has norm kp / (2 omega)
    assert c.value.asymmetry == pytest.approx(kp / OMEGA / 2, rel=1e-12)
    text = str(cert)
    assert "NOT certified" in text and "coupling-metric condition" in text
    assert "2.2361" in text                       # kp / omega, shown
    # the subsystems themselves pass (semi-contracting: J_s = diag(-b, 0))
    assert cert["subsystem f1"].holds and cert["subsystem f1"].sampled
    assert abs(cert["subsystem f1"].value.rate) < 1e-9
    # and the delayed PD loop is indeed unstable (measured, T12=2, T21=4)
    T = np.linspace(0, 60, 601)
    r = wc.simulate(pd_system(kp), T, 0, [1.0, 0.0, -0.5, 0.3])
    assert r.success
    amp = np.abs(r.states)
    assert amp[:, T > 50].max() > 2 * amp[:, T < 10].max()


def test_d_only_example_is_certified_by_theorem_1():
    cert = certify(DiffusionPair(mass_f, mass_f, wc.pd_coupling_gain(
        KD, 0.0, OMEGA)), region=BOX4)
    assert cert.holds and cert.theorem.startswith("Theorem 1")
    np.testing.assert_array_equal(
        cert["coupling-metric condition"].value.transformed,
        [[KD, 0.0], [0.0, 0.0]])
    # semi-contracting subsystems: the guarantee is weakened, and says so
    assert cert.sampled and "non-increasing" in cert.guarantee
    assert any("semi-contracting" in n for n in cert.notes)
    # the simulation agrees: the D-coupled masses come to rest
    T = np.linspace(0, 60, 601)
    r = wc.simulate(pd_system(0.0), T, 0, [1.0, 0.0, -0.5, 0.3])
    assert np.abs(r.states[:, T > 50]).max() < 1e-2


def test_strictly_contracting_pair_gets_the_full_guarantee_and_metrics():
    A = np.array([[-1.0, 2.0], [-2.0, -1.0]])       # J_s = -I
    f = ct.ss(A, np.zeros((2, 1)), np.eye(2), 0, name="lin")
    K = np.array([[2.0, 1.0], [1.0, 1.0]])
    cert = certify(DiffusionPair(f, f, K, 3 * K), region=BOX4)
    assert cert.holds
    assert "single trajectory" in cert.guarantee
    assert cert["subsystem f2"].value.rate == pytest.approx(-1.0, abs=1e-6)
    assert cert["gains proportional"].value == pytest.approx(3.0)
    # gains that are not proportional fall outside Theorem 1's form
    bad = certify(DiffusionPair(f, f, K, np.diag([1.0, 2.0])), region=BOX4)
    assert not bad.holds
    assert [c.name for c in bad.failed][0].startswith("gains proportional")
    # a metric in which K is not symmetric: Theta K Theta^-1
    Th = np.array([[1.0, 0.0], [1.0, 1.0]])
    cm = certify(DiffusionPair(f, f, K), region=BOX4, metric=Th)
    Kt = Th @ K @ np.linalg.inv(Th)
    np.testing.assert_allclose(cm["coupling-metric"].value.transformed, Kt)
    assert cm["coupling-metric"].holds == bool(np.allclose(Kt, Kt.T))


# ---------------------------------------------------------------------------
# Theorem 1 on a CoupledSystem of the 'feedback' form
# ---------------------------------------------------------------------------
G21N = np.array([[1.0, 0.5], [0.0, 1.0]])
G12N = np.array([[1.0, 0.0], [0.3, 1.0], [0.0, 0.7]])


def nl_nodes(a2=-1.0):
    A1 = np.array([[-1.0, 2.0], [-2.0, -1.0]])
    A2 = np.array([[a2, 1.0, 0.0], [-1.0, -1.0, 1.0], [0.0, -1.0, -1.5]])
    n1 = ct.nlsys(lambda t, x, u, p: A1 @ x - x ** 3 + G21N @ u[:2], None,
                  states=2, inputs=["tau[0]", "tau[1]"],
                  outputs=["x[0]", "x[1]"], name="n1")
    n2 = ct.nlsys(lambda t, x, u, p: A2 @ x - 0.5 * x ** 3 + G12N @ u[:2],
                  None, states=3, inputs=["tau[0]", "tau[1]"],
                  outputs=["x[0]", "x[1]", "x[2]"], name="n2")
    return n1, n2


def test_feedback_coupled_system_is_certified_by_theorem_1():
    sys = couple(*nl_nodes(), wave_channel("feedback", G12N, G21N, 0.5, 1.3,
                                            0.7, 1.9))
    box = (-np.ones(5), np.ones(5))
    cert = certify(sys, region=box)
    assert cert.holds and cert.theorem.startswith("Theorem 1")
    # lambda_max of the symmetric part of A1 - 3 diag(x^2) on the box is -1
    assert cert["subsystem f1"].value.rate == pytest.approx(-1.0, abs=1e-6)
    assert cert["node 1 has the paper's form"].holds
    # a node that is not contracting: A2[0,0] = +2 makes J_s indefinite; on
    # the box, lambda_max(J_s) is largest at x = 0, where it is that of A2_s
    A2 = np.array([[2.0, 1.0, 0.0], [-1.0, -1.0, 1.0], [0.0, -1.0, -1.5]])
    lam = np.linalg.eigvalsh(0.5 * (A2 + A2.T))[-1]
    assert lam > 0
    bad = certify(couple(*nl_nodes(2.0), wave_channel(
        "feedback", G12N, G21N, 0.5, 1.3, 0.7, 1.9)), region=box)
    assert not bad.holds
    assert [c.name for c in bad.failed] == ["subsystem f2 contracting in "
                                            "the identity metric"]
    # a maximum over samples: below the supremum, and close to it
    assert lam - 0.1 < bad["subsystem f2"].value.rate <= lam + 1e-6


def test_node_not_of_the_papers_form_is_reported():
    n1, n2 = nl_nodes()
    # node 2 scales its coupling input by 2: x' = f + 2 G tau
    n2b = ct.nlsys(lambda t, x, u, p: n2.updfcn(t, x, u, p) + G12N @ u[:2],
                   None, states=3, inputs=["tau[0]", "tau[1]"],
                   outputs=["x[0]", "x[1]", "x[2]"], name="n2")
    cert = certify(couple(n1, n2b, wave_channel("feedback", G12N, G21N, 0.5,
                                                1.3, 0.7, 1.9)),
                   region=(-np.ones(5), np.ones(5)))
    assert not cert.holds
    assert cert["node 2 has the paper's form"].holds is False


# ---------------------------------------------------------------------------
# tau form: Van der Pol oscillators
# ---------------------------------------------------------------------------
MU, KT = 1.0, 0.5


def vdp(name, g):
    def upd(t, x, u, p):
        return [x[1], -x[0] + MU * (1 - x[0] ** 2) * x[1]] + g * u
    return ct.nlsys(upd, None, states=2, inputs=["tau[0]", "tau[1]"],
                    outputs=["x[0]", "x[1]"], name=name)


def vdp_pair(g):
    G = g * np.eye(2)
    return couple(vdp("o1", g), vdp("o2", g),
                  wave_channel("tau", G, G, KT, KT, 1.0, 2.0))


def grid_margin(g, half):
    """min over a dense grid of lambda_min(g^2 I - k (J + J^T)) for VdP,
    J + J^T = [[0, -2 mu x1 x2], [-2 mu x1 x2, 2 mu (1 - x1^2)]]."""
    s = np.linspace(-half, half, 201)
    x1, x2 = np.meshgrid(s, s)
    a = g ** 2 * np.ones_like(x1)
    c = 2 * KT * MU * x1 * x2
    d = g ** 2 - 2 * KT * MU * (1 - x1 ** 2)
    lam = 0.5 * (a + d) - np.sqrt(0.25 * (a - d) ** 2 + c ** 2)
    return lam.min()


@pytest.mark.parametrize("g,half", [(2.0, 1.5), (2.0, 2.5), (0.3, 1.0)])
def test_van_der_pol_tau_form_certified_exactly_where_the_condition_holds(
        g, half):
    ref = grid_margin(g, half)
    box = (-half * np.ones(4), half * np.ones(4))
    cert = certify(vdp_pair(g), region=box)
    assert cert.theorem.startswith("Section 2.4")
    assert cert.holds == (ref > 0)
    for node in ("node 1: ", "node 2: "):
        c = cert["tau-form condition, " + node]
        assert c.sampled
        # samples + corners never go below the dense-grid minimum
        assert c.value.margin >= ref - 1e-6
        assert c.value.margin == pytest.approx(ref, abs=0.05 * abs(ref)
                                               + 0.02)
    assert "not proven" in str(cert) and cert.sampled


def test_van_der_pol_certified_on_its_own_trajectory_and_converges():
    sys = vdp_pair(2.0)
    T = np.linspace(0, 12, 241)
    xa = [1.0, 0.5, -0.8, 1.0]
    r = wc.simulate(sys, T, [], xa, channel_history=rest_history(sys, xa))
    cert = certify(sys, region=r)
    assert cert.holds
    assert "241 given point(s)" in cert["tau-form condition, node 1"].detail
    # and it does converge to the origin (measured)
    assert np.max(np.abs(r.states[:, T > 10])) < 0.05


def test_other_wave_forms_get_no_theorem():
    for form, kw in [("scattering", dict(b=1.0)), ("original", {}),
                     ("negative", dict(k12=1.0, k21=1.0))]:
        G = np.eye(2)
        s = couple(vdp("o1", 1.0), vdp("o2", 1.0),
                   wave_channel(form, G, G, T12=1.0, T21=1.0, **kw))
        cert = certify(s, region=(-np.ones(4), np.ones(4)))
        assert not cert.holds and not cert.applies and cert.theorem is None
        assert "no theorem of the paper applies" in str(cert)


# ---------------------------------------------------------------------------
# networks: Theorems 2-5
# ---------------------------------------------------------------------------
DELAYS = ("uniform", 0.3, 0.7, 1)


@pytest.mark.parametrize("net", [
    consensus_network(chain_graph(6), gain=5.0, delays=DELAYS),
    consensus_network(lattice_graph(3, 4), gain=2.0, delays=DELAYS),
    consensus_network(ring_graph(5), directed=True, gain=2.0, delays=DELAYS),
    consensus_network(lattice_graph(3, 3, periodic=True), gain=np.diag(
        [1.0, 2.0]), delays=DELAYS),
], ids=["chain", "mesh", "ring", "torus-m2"])
def test_networks_meeting_theorem_3_are_certified(net):
    cert = certify(net)
    assert cert.holds and cert.theorem == "Theorem 3"
    assert "x_1 = ... = x_n" in cert.guarantee and not cert.sampled
    assert all(isinstance(c, Condition) and c.holds for c in cert.conditions)


def test_no_delay_network_is_theorem_2_and_leaders_theorem_4():
    assert certify(consensus_network(chain_graph(4))).theorem == \
        "Theorem 2 (no delays)"
    c4 = certify(consensus_network(chain_graph(6), gain=5.0, delays=DELAYS,
                                   leader=10.0))
    assert c4.holds and c4.theorem.startswith("Theorem 4")
    assert "x0" in c4.guarantee
    # time-varying leader: convergence to one trajectory, not to x0
    cs = certify(consensus_network(chain_graph(6), gain=5.0, delays=DELAYS,
                                   leader=lambda t: [10 * np.sin(t / 2)]))
    assert cs.holds and "single trajectory" in cs.guarantee


def test_asymmetric_bidirectional_network_is_not_certified_but_agrees():
    gains = {(1, 2): 1.0, (2, 1): 4.0, (2, 3): 1.0, (3, 2): 4.0}
    net = consensus_network(chain_graph(3), gain=gains, delays=0.5)
    cert = certify(net)
    assert not cert.holds and cert.theorem == "Theorem 3"
    assert [c.name for c in cert.failed] == ["gain condition"]
    assert "nothing is guaranteed" in cert.guarantee
    # measured: the theorem's conditions are sufficient only -- this
    # network still agrees (spread shrinks by > 1e3 in 8 s)
    T = np.linspace(0, 8, 81)
    r = net.simulate(T, [1.0, -2.0, 0.5])
    spread = np.ptp(r.outputs, axis=0)
    assert spread[-1] < 1e-3 * spread[0]


def test_disconnected_network_fails_connectivity():
    net = consensus_network([(1, 2), (3, 4)], delays=0.3)
    cert = certify(net)
    assert not cert.holds and cert.failed[0].name == "strongly connected"


def test_discrete_time_network_is_certified_by_theorem_5():
    net = consensus_network(chain_graph(5), dt=1,
                            delays=("uniform", 1, 4, 0))
    cert = certify(net)
    assert cert.holds and cert.theorem.startswith("Theorem 5")
    # measured: the averaging law agrees for these integer delays
    T = np.arange(0, 301)
    r = net.simulate(T, [3.0, -1.0, 0.0, 2.0, -4.0])
    spread = np.ptp(r.outputs, axis=0)
    assert spread[-1] < 1e-4 * spread[0]
    # weights too large (gain 1 on every link, no averaging): not Theorem 5
    bad = certify(consensus_network(chain_graph(5), dt=1, delays=2,
                                    scale=None))
    assert not bad.holds and bad.theorem.startswith("Theorem 5")


def test_nonlinear_agents_get_no_theorem():
    agent = ct.nlsys(lambda t, x, u, p: -x ** 3 + u, None, states=1,
                     inputs=1, outputs=1, name="cubic")
    cert = certify(Network(chain_graph(3), agent, delays=0.2))
    assert not cert.applies and not cert.holds
    assert "no theorem of the paper applies" in str(cert)


def test_unknown_systems_get_a_verdict_not_an_exception():
    for sys in (ct.rss(2, 1, 1), ct.tf([1], [1, 1]),
                wc.DelaySystem(ct.ss(-1, 1, 1, 0), [0.5])):
        cert = certify(sys)
        assert not cert.applies and not cert.holds
        assert "no theorem of the paper applies" in repr(cert)


# ---------------------------------------------------------------------------
# error paths
# ---------------------------------------------------------------------------
def test_certify_rejects_bad_arguments():
    pair = DiffusionPair(mass_f, mass_f, np.eye(2))
    net = consensus_network(chain_graph(3))
    with pytest.raises(TypeError, match="expected a DiffusionPair"):
        certify("network")
    with pytest.raises(TypeError, match="region is required"):
        certify(pair)
    with pytest.raises(ValueError, match="one value per state"):
        certify(pair, region=(np.zeros(2), np.ones(2)))
    with pytest.raises(ValueError, match=r"shape \(N, 4\)"):
        certify(pair, region=np.zeros((3, 2)))
    with pytest.raises(TypeError, match="region must be"):
        certify(pair, region={"lo": 0})
    with pytest.raises(ValueError, match="box"):
        certify(pair, region=(np.zeros(4), np.ones(4), 1))
    with pytest.raises(TypeError, match="constant matrix"):
        certify(pair, region=BOX4, metric=lambda x, t: np.eye(2))
    with pytest.raises(ValueError, match="do not apply to a Network"):
        certify(net, region=BOX4)
    with pytest.raises(ValueError, match="apply to a DiffusionPair"):
        certify(ct.rss(2, 1, 1), metric=np.eye(2))
    with pytest.raises(ValueError, match="tol"):
        certify(net, tol=-1.0)
    with pytest.raises(TypeError, match="tol"):
        certify(net, tol="small")
    with pytest.raises(ValueError, match="samples"):
        certify(pair, region=BOX4, samples=0)
    with pytest.raises(TypeError, match="samples"):
        certify(pair, region=BOX4, samples=2.5)
    with pytest.raises(ValueError, match="identity metric"):
        certify(vdp_pair(2.0), region=BOX4, metric=np.eye(2))
    with pytest.raises(ValueError, match="G12 = G21"):
        certify(couple(*nl_nodes(), wave_channel(
            "feedback", G12N, G21N, 0.5, 1.3, 0.7, 1.9)),
            region=(-np.ones(5), np.ones(5)), metric=np.eye(2))
    with pytest.raises(KeyError, match="no condition named"):
        certify(net)["nonsense"]


def test_diffusion_pair_rejects_bad_arguments():
    f = mass_f
    with pytest.raises(TypeError, match="f1"):
        DiffusionPair(3.0, f, np.eye(2))
    with pytest.raises(TypeError, match="delay-free"):
        DiffusionPair(wc.DelaySystem(ct.ss(-1, 1, 1, 0), [0.5]), f, 1.0)
    with pytest.raises(TypeError, match="gain"):
        DiffusionPair(f, f, "K")
    with pytest.raises(ValueError, match="square"):
        DiffusionPair(f, f, np.ones((2, 3)))
    with pytest.raises(ValueError, match="finite"):
        DiffusionPair(f, f, [[np.nan, 0], [0, 1]])
    with pytest.raises(ValueError, match="differ in size"):
        DiffusionPair(f, f, np.eye(2), np.eye(3))
    with pytest.raises(ValueError, match="states"):
        DiffusionPair(ct.ss(-np.eye(3), np.zeros((3, 1)), np.eye(3), 0), f,
                      np.eye(2))
    with pytest.raises(ValueError, match="T12"):
        DiffusionPair(f, f, np.eye(2), T12=-1.0)
    with pytest.raises(TypeError, match="T21"):
        DiffusionPair(f, f, np.eye(2), T21="long")
    with pytest.raises(TypeError, match="name"):
        DiffusionPair(f, f, np.eye(2), name=3)
    assert "n = 2" in repr(DiffusionPair(f, f, np.eye(2)))
