"""Sub-steps at the kinks t0 + tau_k (DelaySystem's state_blocks)."""

import numpy as np
import pytest
import control as ct

import wavecontrol as wc
from wavecontrol.core.delaysys import DelaySystem


def _ring(n=40, seed=3, **kw):
    """A ring network's declared core and the same core undeclared."""
    net = wc.consensus_network(wc.ring_graph(n),
                               delays=("uniform", 0.3, 0.7, seed), **kw)
    sys = net.vectorised()
    return sys, DelaySystem(sys.core, sys.delays,
                            shared_entries=sys.shared_entries,
                            entry_map=sys.entry_map)


def _errors(sys, plain, T, x0, **kw):
    """Largest errors at rtol 1e-6, breakpoints off, of the declared core
    (sub-steps) and of the undeclared one (stepping over the kinks),
    against landing on every sum of one and two delays at rtol 1e-11 (an
    independent treatment); and the reference's largest value."""
    ref = wc.simulate(plain, T, 0, x0, rtol=1e-11, atol=1e-13,
                      max_breakpoints=10 ** 4, **kw).outputs
    split = wc.simulate(sys, T, 0, x0, rtol=1e-6, breakpoints="none",
                        **kw).outputs
    over = wc.simulate(plain, T, 0, x0, rtol=1e-6, breakpoints="none",
                       **kw).outputs
    return (np.abs(split - ref).max(), np.abs(over - ref).max(),
            np.abs(ref).max())


def test_network_declares_its_nodes_as_blocks():
    sys, plain = _ring(6)
    sb, cb = sys.state_blocks
    np.testing.assert_array_equal(sb, np.arange(6))
    # the channels follow the links sorted by receiver (link order among
    # one receiver's): channel k is received by that link's receiver
    net = wc.consensus_network(wc.ring_graph(6),
                               delays=("uniform", 0.3, 0.7, 3))
    by_receiver = sorted(range(net.nlinks), key=lambda k: net.link_dst[k])
    np.testing.assert_array_equal(cb, net.link_dst[by_receiver])
    np.testing.assert_array_equal(cb, np.sort(cb))
    assert plain.state_blocks is None
    assert sys.with_delays(sys.delays * 2).state_blocks is sys.state_blocks
    # a leader that is a function of time makes its followers
    # time-dependent blocks; a constant one does not; leader systems
    # declare no blocks
    led = wc.consensus_network(wc.ring_graph(6), delays=0.5,
                               leader=lambda t: np.sin(t), followers=[2, 5])
    np.testing.assert_array_equal(led.vectorised().state_blocks[2], [1, 4])
    led = wc.consensus_network(wc.ring_graph(6), delays=0.5, leader=1.0)
    assert len(led.vectorised().state_blocks) == 2
    led = wc.consensus_network(wc.ring_graph(6), delays=0.5,
                               leader=ct.nlsys(
                                   lambda t, x, u, p: -x,
                                   lambda t, x, u, p: x, states=1,
                                   inputs=0, outputs=1))
    assert led.vectorised().state_blocks is None


def test_followers_of_a_moving_leader_step_over_their_kinks():
    # x0(t) = 10 sin(t / 2) on followers 1 and 11 (delayed 0.4 s): those two
    # nodes depend on time and take no sub-steps, the others do; against
    # landing on every sum of one and two delays at rtol 1e-11
    sys, plain = _ring(30, 5, leader=lambda t: 10 * np.sin(t / 2),
                       followers=[1, 11], leader_delays=0.4)
    x0 = np.random.default_rng(6).uniform(-1, 1, 30)
    T = np.linspace(0, 3, 31)
    e_split, e_over, scale = _errors(sys, plain, T, x0)
    # (measured: 6.6e-7 and 3.8e-6 relative)
    assert e_split / scale < 2e-6
    assert e_split < e_over / 2
    # declared time-invariant, the followers are caught at t0
    sb, cb, _ = sys.state_blocks
    bad = DelaySystem(sys.core, sys.delays, entry_map=sys.entry_map,
                      state_blocks=(sb, cb))
    with pytest.raises(ValueError, match="block 0 time-invariant.*"
                                         "time-dependent ones"):
        wc.simulate(bad, T, 0, x0)


def test_constant_leaders_keep_the_sub_steps_accurate():
    # x0 = 2 on followers 1 and 11 through delayed links (0.4 s): against
    # landing on every sum of one and two delays at rtol 1e-11
    sys, plain = _ring(30, 5, leader=2.0, followers=[1, 11],
                       leader_delays=0.4)
    x0 = np.random.default_rng(6).uniform(-1, 1, 30)
    e_split, e_over, _ = _errors(sys, plain, np.linspace(0, 3, 31), x0)
    # (measured: 1.5e-6 split, 9.9e-6 stepping over; the same ring without
    # the leader: 2.5e-6 and 6.2e-6.  Stepping over, 36-45 of ~120 steps
    # are rejected, and last-bit changes move that error: 4.2e-6 to 1.0e-5
    # over x0 scaled by 1 + k 2e-16, k < 8, with numpy's or the compiled
    # stage sums; the sub-steps' 1.53e-6 does not move)
    assert e_split < 2e-6
    assert e_split < e_over / 2


def test_sub_steps_at_kinks_are_as_accurate_as_landing_on_them():
    # 80 distinct delays: the reference lands on every kink of levels 1
    # and 2 (breakpoints), an independent treatment; stepping over the
    # kinks without sub-steps is ten times less accurate at the same rtol
    sys, plain = _ring()
    x0 = np.random.default_rng(4).uniform(-1, 1, 40)
    e_split, e_over, _ = _errors(sys, plain, np.linspace(0, 3, 31), x0)
    assert e_split < 1e-6
    assert e_split < e_over / 4


def test_a_history_that_jumps_at_t0_is_split_at_two_levels():
    # history cos(t) x0 from t0 = 5: the entries jump at t0, the delayed
    # values jump at t0 + tau_k (a fresh derivative after each) and the
    # states they reach send kinks on to t0 + tau_k + tau_j.  Reference:
    # landing on every sum of one and two delays (breakpoints), rtol 1e-11
    sys, plain = _ring(30)
    x0 = np.random.default_rng(4).uniform(-1, 1, 30)
    T = np.linspace(5.0, 8.0, 31)

    def hist(t):
        return np.cos(t) * x0

    e_split, e_over, _ = _errors(sys, plain, T, x0, history=hist)
    # (measured: 4.9e-7 split, 4.0e-5 stepping over; 4.7e-6 and 3.5e-5
    # split at the first level without the fresh derivative)
    assert e_split < 1e-6
    assert e_split < e_over / 20


def test_second_level_kinks_are_the_sums_along_two_links():
    # a chain 0 -> 1 -> 2 (channels 0: 0 -> 1, 1: 1 -> 2); only channel
    # 0's entry jumps: block 1 kinks at t0 + tau_0, so channel 1 carries a
    # kink to block 2 at t0 + tau_0 + tau_1
    import scipy.sparse as sp
    from wavecontrol.sim.kinks import KinkSplitter
    em = sp.csr_matrix(np.array([[1.0, 0, 0], [0, 1.0, 0]]))
    tau = np.array([0.3, 0.5])
    ks = KinkSplitter(2.0, tau, [0, 1, 2], [1, 2], em,
                      jumps=np.array([True, False]), entry_map=em)
    np.testing.assert_allclose(ks.kt, [2.3, 2.5, 2.8])
    np.testing.assert_array_equal(ks.kb, [1, 2, 2])
    # no jumps: the first level only
    ks = KinkSplitter(2.0, tau, [0, 1, 2], [1, 2], em,
                      jumps=np.array([False, False]), entry_map=em)
    np.testing.assert_allclose(ks.kt, [2.3, 2.5])


def test_outputs_inside_split_steps_follow_the_sub_steps():
    # dense output times: many outputs inside the first passage through
    # the delays, against the landing reference
    sys, plain = _ring(20, seed=8)
    x0 = np.random.default_rng(1).uniform(-1, 1, 20)
    # also outputs at kink times themselves (the bounds of sub-steps)
    T = np.union1d(np.linspace(0, 1.5, 301), sys.delays[:10])
    ref = wc.simulate(plain, T, 0, x0, rtol=1e-11, atol=1e-13,
                      max_breakpoints=10 ** 4).outputs
    got = wc.simulate(sys, T, 0, x0, rtol=1e-7, breakpoints="none").outputs
    assert np.all(np.isfinite(got))
    assert np.abs(got - ref).max() < 5e-7


def _pair(c=0.0, wt=0.0):
    """Two scalar blocks exchanging their states through two channels;
    `c` couples them directly, `wt` adds a time-varying term."""
    def upd(t, x, w, params):
        return np.array([-x[0] + w[1] + c * x[1] + wt * np.sin(t),
                         -x[1] + w[0]])

    def out(t, x, w, params):
        return np.array(x)
    core = ct.nlsys(upd, out, states=2, inputs=2, outputs=2, name="pair")
    return dict(core=core, delays=[0.4, 0.7], entry_map=np.eye(2),
                state_blocks=([0, 1], [1, 0]))


def _pair_errors(kw):
    """Largest state errors at rtol 1e-7, breakpoints off, of the pair `kw`
    as declared and undeclared, against the undeclared pair at rtol 1e-11
    (landing on its breakpoints)."""
    with_b = DelaySystem(**kw)
    kw = {k: v for k, v in kw.items() if k != "state_blocks"}
    without = DelaySystem(**kw)
    T = np.linspace(0, 3, 61)
    ref = wc.simulate(without, T, 0, [1.0, -0.5], rtol=1e-11,
                      atol=1e-13).states
    errs = []
    for s_ in (with_b, without):
        got = wc.simulate(s_, T, 0, [1.0, -0.5], rtol=1e-7,
                          breakpoints="none").states
        errs.append(np.abs(got - ref).max())
    return errs


def test_hand_written_blocks_match_the_undeclared_system():
    e_got, _ = _pair_errors(_pair())
    assert e_got < 2e-7


@pytest.mark.parametrize("kw, match", [
    (dict(c=0.5), "independent of the other blocks"),
    (dict(wt=1.0), "block 0 time-invariant"),
])
def test_wrong_block_declarations_are_caught_at_t0(kw, match):
    sys = DelaySystem(**_pair(**kw))
    with pytest.raises(ValueError, match=match):
        wc.simulate(sys, [0, 1], 0, [1.0, -0.5])


def test_a_block_declared_time_dependent_steps_over_its_kinks():
    kw = _pair(wt=1.0)
    kw["state_blocks"] += ([0],)
    # block 1 takes sub-steps, but it reads block 0's unsplit kinks: as
    # accurate as stepping over them all (3.5e-7 and 3.6e-7 measured)
    e_got, e_over = _pair_errors(kw)
    assert e_got < 1e-6 and e_got <= 1.05 * e_over


@pytest.mark.parametrize("blocks, match", [
    (([0, 1],), "pair"),
    (5, "pair"),
    (([0, 1, 2], [1, 0]), "state_block must be 2 integers"),
    (([0, 1], [1.0, 0.0]), "channel_block must be 2 integers"),
    (([0, -1], [1, 0]), "negative block"),
    (([0, 0], [1, 0]), "block 1, which has no states"),
    (([0, 1], [1, 0], [2]), "time-dependent block 2 has no states"),
    (([0, 1], [1, 0], [0.5]), "time-dependent blocks must be a list"),
    (([0, 1], [1, 0], [0], [1]), "or a triple"),
])
def test_bad_state_blocks_are_refused(blocks, match):
    kw = _pair()
    kw["state_blocks"] = blocks
    with pytest.raises((TypeError, ValueError), match=match):
        DelaySystem(**kw)


def test_state_blocks_without_an_entry_map_are_checked_at_t0():
    # without an entry map the blocks serve the implicit method's Jacobian
    # only: a coupled pair declared independent is caught at t0 anyway
    kw = _pair(c=0.5)
    kw.pop("entry_map")
    sys = DelaySystem(**kw)
    with pytest.raises(ValueError, match="independent of the other blocks"):
        wc.simulate(sys, [0, 1], 0, [1.0, -0.5])
    # a correct one gives radau5 a block-diagonal Jacobian: the same
    # solution as the undeclared pair
    kw = _pair()
    kw.pop("entry_map")
    T = np.linspace(0, 3, 31)
    got = wc.simulate(DelaySystem(**kw), T, 0, [1.0, -0.5], method="radau5",
                      rtol=1e-9, atol=1e-12).states
    kw.pop("state_blocks")
    ref = wc.simulate(DelaySystem(**kw), T, 0, [1.0, -0.5], rtol=1e-11,
                      atol=1e-13).states
    assert np.max(np.abs(got - ref)) < 1e-7


def test_state_blocks_need_no_inputs():
    kw = _pair()
    core = kw.pop("core")
    upd3 = (lambda t, x, u, p: np.array([-x[0] + u[2], -x[1] + u[1]]))
    kw["core"] = ct.nlsys(upd3, lambda t, x, u, p: np.array(x), states=2,
                          inputs=3, outputs=2)
    with pytest.raises(ValueError, match="without external inputs"):
        DelaySystem(**kw)
    assert core.nstates == 2


def test_an_entry_reading_two_blocks_is_refused():
    kw = _pair()
    kw["entry_map"] = np.array([[1.0, 0.5], [0.0, 1.0]])
    with pytest.raises(ValueError, match="row 0 reads the states of blocks"):
        DelaySystem(**kw)


def test_outputs_declared_as_a_map_of_the_states():
    # y = 2 x0 - x1 declared: the same outputs as evaluating the core;
    # a wrong declaration is caught at t0, a wrong shape at once
    def upd(t, x, w, params):
        return np.array([-x[0] + w[1], -x[1] + w[0]])

    def out(t, x, w, params):
        return np.array([2 * x[0] - x[1], x[0], x[1]])
    core = ct.nlsys(upd, out, states=2, inputs=2, outputs=3, name="pair")
    kw = dict(delays=[0.4, 0.7], entry_map=np.eye(2))
    plain = DelaySystem(core, **kw)
    mapped = DelaySystem(core, state_output_map=[[2.0, -1.0]], **kw)
    assert mapped.state_output_map.shape == (1, 2)
    T = np.linspace(0, 3, 61)
    a = wc.simulate(plain, T, 0, [1.0, -0.5]).outputs
    b = wc.simulate(mapped, T, 0, [1.0, -0.5]).outputs
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-14)
    X = wc.simulate(plain, T, 0, [1.0, -0.5]).states
    np.testing.assert_allclose(b[0], 2 * X[0] - X[1], rtol=0, atol=1e-14)
    wrong = DelaySystem(core, state_output_map=[[1.0, 0.0]], **kw)
    with pytest.raises(ValueError, match="state_output_map declares"):
        wc.simulate(wrong, T, 0, [1.0, -0.5])
    with pytest.raises(ValueError, match=r"needs \(1, 2\)"):
        DelaySystem(core, state_output_map=np.eye(2), **kw)
    with pytest.raises(TypeError, match="numeric"):
        DelaySystem(core, state_output_map=[["a", "b"]], **kw)


def test_network_outputs_come_from_the_states():
    sys, _ = _ring(6)
    M = sys.state_output_map.toarray()
    np.testing.assert_array_equal(M, np.eye(6))


def test_second_level_kinks_need_the_entry_map():
    from wavecontrol.sim.kinks import KinkSplitter
    with pytest.raises(ValueError, match="jumps need the entry_map"):
        KinkSplitter(0.0, [0.3], [0, 1], [1], None, jumps=np.array([True]))


def _two_blocks():
    """Blocks 0 and 1 (one state each), channel 0 into block 1 (kink at
    0.3), channel 1 into block 0 (kink at 0.5); a step over [0.25, 0.35],
    its stage reads 1..5 on channel 0 and 11..15 on channel 1."""
    import scipy.sparse as sp
    from wavecontrol.sim.dopri import DormandPrince54 as tab
    from wavecontrol.sim.kinks import KinkSplitter
    ks = KinkSplitter(0.0, np.array([0.3, 0.5]), [0, 1], [1, 0],
                      sp.identity(2, format="csr"))
    W = np.array([[1.0, 11], [2, 12], [3, 13], [4, 14], [5, 15]])
    K = np.zeros((7, 2))

    def read(times, shift, chans):
        return 100.0 + times + 0 * chans
    kw = dict(A=tab.A, B=tab.B, C=tab.C, E=tab.E, P=tab.P, atol=1e-9,
              rtol=1e-6)
    return ks, W, K, read, kw


def test_sub_steps_see_the_step_reads_on_the_other_channels():
    # block 1 takes sub-steps at its kink: each of its core evaluations
    # sees its own channel (0) at the sub-step's times and channel 1 at
    # the step's stage reads, and the step's reads are left as they were
    ks, W, K, read, kw = _two_blocks()
    W0 = W.copy()
    seen = []

    def rhs(t, x, w):
        seen.append(w.copy())
        return -x + w[::-1]
    split = ks.split(0.25, 0.35, np.array([1.0, 2.0]), K, W, rhs, read,
                     **kw)
    assert split is not None
    np.testing.assert_array_equal(split.states, [1])
    np.testing.assert_array_equal(W, W0)
    rows = [0, 1, 2, 3, 4, 4] * 2          # the stage rows, two rounds
    assert len(seen) == len(rows)
    for w, r in zip(seen, rows):
        assert w[1] == W0[r, 1]
        assert 100.25 <= w[0] <= 100.35


def test_sub_steps_leave_the_step_reads_when_the_core_fails():
    ks, W, K, read, kw = _two_blocks()
    W0 = W.copy()

    def rhs(t, x, w):
        raise FloatingPointError("core failed")
    with pytest.raises(FloatingPointError, match="core failed"):
        ks.split(0.25, 0.35, np.array([1.0, 2.0]), K, W, rhs, read, **kw)
    np.testing.assert_array_equal(W, W0)
    # read-only reads (a copy is written instead)
    W.setflags(write=False)
    split = ks.split(0.25, 0.35, np.array([1.0, 2.0]), K, W,
                     lambda t, x, w: -x + w[::-1], read, **kw)
    np.testing.assert_array_equal(split.states, [1])


@pytest.mark.parametrize("top", [10, 10 ** 12])
def test_the_first_block_missing_is_the_smallest_not_declared(top):
    # against numpy's set difference, on block numbers near the arrays'
    # sizes (a table) and far above them (a sort), some of them negative
    from wavecontrol.core.declarations import _first_missing
    rng = np.random.default_rng(7)
    for _ in range(50):
        b = rng.integers(0, top, rng.integers(0, 30))
        a = rng.integers(-2 if top == 10 else 0, top, rng.integers(0, 30))
        if rng.random() < 0.3:
            a = b[rng.integers(0, max(b.size, 1), a.size)] if b.size else a
        want = np.setdiff1d(a, b)
        got = _first_missing(a, b)
        assert got == (int(want[0]) if want.size else None)


def test_the_block_named_missing_is_the_smallest():
    # channels received by blocks 3 and 2, neither of which has states
    import scipy.sparse as sp
    core = ct.nlsys(lambda t, x, u, p: -x, lambda t, x, u, p: x,
                    states=2, inputs=2, outputs=2)
    with pytest.raises(ValueError, match="block 2, which has no states"):
        DelaySystem(core, [0.1, 0.2], state_blocks=([0, 1], [3, 2]),
                    entry_map=sp.identity(2, format="csr"))
