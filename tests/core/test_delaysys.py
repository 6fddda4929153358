"""DelaySystem, delay blocks and interconnect."""

import numpy as np
import pytest
import control as ct

import wavecontrol as wc
from models import two_mass_pd


def test_delay_block_structure_and_names():
    D = wc.delay(0.5, inputs=["a", "b"], outputs=["ad", "bd"], name="D")
    assert D.nchannels == 2 and D.ninputs == 2 and D.noutputs == 2
    assert D.input_labels == ["a", "b"] and D.output_labels == ["ad", "bd"]
    np.testing.assert_array_equal(D.delays, [0.5, 0.5])
    assert D.nstates == 0 and D.name == "D"
    D3 = wc.delay([0.1, 0.2, 0.3], inputs=3)
    assert D3.input_labels == ["u[0]", "u[1]", "u[2]"]
    assert D3.output_labels == ["y[0]", "y[1]", "y[2]"]
    np.testing.assert_array_equal(D3.delays, [0.1, 0.2, 0.3])
    assert "channels" in repr(D3)
    with pytest.raises(ValueError):
        D3.delays[0] = 1.0          # read-only


def test_delay_response_is_shifted_input():
    D = wc.delay(0.7)
    T = np.linspace(0, 3, 301)
    r = wc.simulate(D, T, inputs=lambda t: np.sin(3 * t), rtol=1e-10,
                    atol=1e-12)
    # u = 0 before t0 (documented default): y = sin(3 (t - 0.7)) after 0.7
    exact = np.where(T >= 0.7, np.sin(3 * (T - 0.7)), 0.0)
    assert np.max(np.abs(r.outputs - exact)) < 1e-9


def test_zero_delay_is_pass_through():
    D = wc.delay(0.0, inputs=2)
    assert D.nchannels == 0
    T = np.linspace(0, 1, 11)
    U = np.vstack([T, T ** 2])
    r = wc.simulate(D, T, inputs=U)
    np.testing.assert_allclose(r.outputs, U, atol=1e-12)
    # mixed zero and positive delays: only the positive one is a channel
    D2 = wc.delay([0.0, 0.5], inputs=2)
    assert D2.nchannels == 1 and D2.delays[0] == 0.5


def test_discrete_delay_is_exact_shift_register():
    # loop x[n+1] = 0.9 x[n] + r - y, y = x[n - 4]
    P = ct.ss([[0.9]], [[1.0]], [[1.0]], [[0.0]], dt=1, inputs="e",
              outputs="x", name="P")
    D = wc.delay(4, inputs="x", outputs="y", dt=1, name="D")
    S = ct.summing_junction(inputs=["r", "-y"], output="e", dt=1, name="S")
    L = wc.interconnect([P, D, S], inputs="r", outputs="x")
    assert L.isdtime(strict=True) and L.delays[0] == 4
    T = np.arange(30.0)
    r = wc.simulate(L, T, inputs=1.0)
    x = np.zeros(31)
    for n in range(30):
        y = x[n - 4] if n >= 4 else 0.0
        x[n + 1] = 0.9 * x[n] + 1.0 - y
    np.testing.assert_allclose(r.outputs, x[:30], rtol=1e-12, atol=1e-12)


def test_delay_system_from_core_renames_channels_without_mutation():
    core = ct.nlsys(lambda t, x, u, p: -x + u[1:2],
                    lambda t, x, u, p: np.r_[x, x], inputs=["r", "wv"],
                    outputs=["y", "zv"], states=1, name="c")
    S = wc.DelaySystem(core, [0.3])
    assert S.input_labels == ["r"] and S.output_labels == ["y"]
    assert S.channel_inputs == ["w$[0]"] and S.channel_outputs == ["z$[0]"]
    assert core.input_labels == ["r", "wv"]        # user object untouched
    S2 = S.with_delays([0.6])
    assert S2.delays[0] == 0.6 and S.delays[0] == 0.3
    assert S.scaled(2.0).delays[0] == pytest.approx(0.6)
    assert "tau = 0.3" in str(S)


@pytest.mark.slow
def test_nested_interconnect_contributes_channels_and_matches_flat():
    flat = two_mass_pd(5.0)
    # the same diagram nested: node 1 with its outgoing delay as one block
    n1 = flat.core.syslist[0]
    sub = wc.interconnect([n1, wc.delay(2.0, inputs=2, name="d12")],
                          connections=[["d12.u[0]", "m1.x"],
                                       ["d12.u[1]", "m1.v"]],
                          inplist=["m1.xr", "m1.vr"],
                          outlist=["m1.x", "m1.v", "d12.y[0]", "d12.y[1]"],
                          inputs=["xr", "vr"],
                          outputs=["x", "v", "xo", "vo"], name="side1")
    assert sub.nchannels == 2
    from models import mass_pd_node
    n2 = mass_pd_node("m2", 0.5, 5.0, 1.0, 5.0)
    d21 = wc.delay(4.0, inputs=2, name="d21")
    top = wc.interconnect(
        [sub, n2, d21],
        connections=[["m2.xr", "side1.xo"], ["m2.vr", "side1.vo"],
                     ["d21.u[0]", "m2.x"], ["d21.u[1]", "m2.v"],
                     ["side1.xr", "d21.y[0]"], ["side1.vr", "d21.y[1]"]],
        outlist=["side1.x", "m2.x"], outputs=["x1", "x2"])
    assert top.nchannels == 4
    np.testing.assert_array_equal(np.sort(top.delays), [2, 2, 4, 4])
    T = np.linspace(0, 15, 151)
    x0 = [1.0, 0.0, -0.5, 0.3]
    a = wc.simulate(flat, T, initial_state=x0, rtol=1e-10, atol=1e-12)
    b = wc.simulate(top, T, initial_state=x0, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(b.outputs, a.outputs, atol=1e-9)


def test_interconnect_of_linear_blocks_has_linear_core():
    P = ct.tf(2, [1, 0], inputs="ed", outputs="y", name="P")
    D = wc.delay(1.0, inputs="e", outputs="ed", name="D")
    S = ct.summing_junction(inputs=["r", "-y"], output="e", name="S")
    L = wc.interconnect([P, D, S], inputs="r", outputs="y")
    assert isinstance(L.core, ct.StateSpace)
    # core from [r, w] to [y, z]: y = (2/s) w, z = e = r - y
    s = 0.7j
    G = L.core(s)
    np.testing.assert_allclose(G, [[0, 2 / s], [1, -2 / s]], atol=1e-8)


# -- error paths -------------------------------------------------------------
@pytest.mark.parametrize("T,match", [
    (-1.0, ">= 0"), (np.nan, "finite"), (np.inf, "finite"),
    ([[1.0, 2.0]], "1-D"), ([0.1, 0.2, 0.3], "3 delays for 2 signals")])
def test_delay_rejects_bad_delays(T, match):
    with pytest.raises(ValueError, match=match):
        wc.delay(T, inputs=2)


def test_delay_rejects_bad_signals_and_timebase():
    with pytest.raises(ValueError, match="as many outputs as inputs"):
        wc.delay(1.0, inputs=2, outputs=3)
    with pytest.raises(ValueError, match="unique"):
        wc.delay(1.0, inputs=["a", "a"])
    with pytest.raises(ValueError, match=">= 1"):
        wc.delay(1.0, inputs=0)
    with pytest.raises(TypeError, match="count or a list"):
        wc.delay(1.0, inputs=1.5)
    with pytest.raises(ValueError, match="whole number"):
        wc.delay(1.5, dt=1)
    with pytest.raises(ValueError, match="dt must be"):
        wc.delay(1.0, dt=-1)


def test_delay_system_rejects_bad_core_and_delays():
    core = ct.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]])
    with pytest.raises(ValueError, match="at least that many"):
        wc.DelaySystem(core, [1.0, 2.0])
    with pytest.raises(ValueError, match="> 0"):
        wc.DelaySystem(core, [0.0])
    with pytest.raises(ValueError, match="finite"):
        wc.DelaySystem(core, [np.nan])
    with pytest.raises(TypeError, match="python-control"):
        wc.DelaySystem("core", [1.0])
    with pytest.raises(TypeError, match="delay-free"):
        wc.DelaySystem(wc.delay(1.0), [1.0])
    S = wc.DelaySystem(core, [1.0])
    with pytest.raises(ValueError, match="1 channels"):
        S.with_delays([1.0, 2.0])
    with pytest.raises(ValueError, match="factor"):
        S.scaled(-1.0)
    # arithmetic is the exact algebra (tests/core/test_algebra.py); only
    # operands that are no systems or gains are refused
    for op in (lambda: S * "a", lambda: S + [1], lambda: "b" - S):
        with pytest.raises(TypeError):
            op()


def test_interconnect_rejects_bad_input():
    D = wc.delay(1.0, name="D")
    with pytest.raises(TypeError, match="non-empty list"):
        wc.interconnect(D)
    with pytest.raises(TypeError, match="syslist\\[1\\]"):
        wc.interconnect([D, 3.0])
    with pytest.raises(ValueError, match="find input signal"):
        wc.interconnect([D], inplist=["D.nosuch"], outlist=["D.y[0]"])
    with pytest.raises(ValueError, match="check_unused is False"):
        wc.interconnect([D], inplist=["D.u[0]"], outlist=["D.y[0]"],
                        check_unused=False, ignore_inputs=["x"])
    with pytest.raises(TypeError):
        wc.interconnect([D], inplist=["D.u[0]"], outlist=["D.y[0]"],
                        nosuchkeyword=1)


def _fanout_core(offset=0.0):
    """x' = -x + w0 + w1; both channels carry x (plus `offset` on the
    second: a broken sharing promise)."""
    return ct.nlsys(
        lambda t, x, u, p: -x + u[0] + u[1],
        lambda t, x, u, p: np.array([x[0], x[0], x[0] + offset]),
        inputs=2, outputs=3, states=1, name="fan")


def test_shared_entries_keep_one_history_with_the_same_result():
    T = np.linspace(0, 4, 41)
    plain = wc.DelaySystem(_fanout_core(), [0.3, 0.7])
    shared = wc.DelaySystem(_fanout_core(), [0.3, 0.7],
                            shared_entries=[0, 0])
    np.testing.assert_array_equal(shared.shared_entries, [0, 0])
    assert plain.shared_entries is None
    a = wc.simulate(plain, T, history=1.0)
    b = wc.simulate(shared, T, history=1.0)
    # the same steps; products of other shapes may differ in the last bit
    np.testing.assert_allclose(a.outputs, b.outputs, rtol=1e-13, atol=0)
    # the same through a network's vectorised core (4 channels per lattice
    # node share one sender): against the unshared block diagram
    net = wc.consensus_network(wc.lattice_graph(3, 3),
                               delays=("uniform", 0.3, 0.7, 1))
    v = net.vectorised()
    assert v.shared_entries is not None
    assert np.unique(v.shared_entries).size == 9
    x0 = np.linspace(-1, 1, 9)
    rv = net.simulate(T, x0, path="vectorised", fixed_step=0.01)
    rb = net.simulate(T, x0, path="block", fixed_step=0.01)
    assert np.max(np.abs(rv.outputs - rb.outputs)) < 1e-12


@pytest.mark.parametrize("shared, match", [
    ([0], "must be 2 integers"),
    ([0.0, 0.0], "must be 2 integers"),
    ([0, 2], "itself or an earlier"),
    ([0, -1], "itself or an earlier"),
])
def test_shared_entries_are_checked(shared, match):
    with pytest.raises(ValueError, match=match):
        wc.DelaySystem(_fanout_core(), [0.3, 0.7], shared_entries=shared)


def test_shared_entries_that_name_a_shared_channel_are_refused():
    core = ct.nlsys(lambda t, x, u, p: -x + u.sum(),
                    lambda t, x, u, p: np.repeat(x, 4),
                    inputs=3, outputs=4, states=1, name="fan3")
    with pytest.raises(ValueError, match="not its own representative"):
        wc.DelaySystem(core, [0.3, 0.5, 0.7], shared_entries=[0, 0, 1])


def test_broken_sharing_promise_is_an_error_not_a_wrong_answer():
    T = np.linspace(0, 1, 11)
    bad = wc.DelaySystem(_fanout_core(offset=0.5), [0.3, 0.7],
                         shared_entries=[0, 0])
    with pytest.raises(ValueError, match="channel 1 shares its entry"):
        wc.simulate(bad, T, history=1.0)          # its own line history
    with pytest.raises(ValueError, match="channel 1 to carry channel 0"):
        wc.simulate(bad, T, history=1.0, channel_history=1.0)
    good = wc.DelaySystem(_fanout_core(), [0.3, 0.7], shared_entries=[0, 0])
    with pytest.raises(ValueError, match="channel 1 shares its entry"):
        wc.simulate(good, T, history=1.0, channel_history=[1.0, 2.0])


def test_entry_map_gives_the_pieces_without_output_evaluations():
    T = np.linspace(0, 4, 41)
    plain = wc.DelaySystem(_fanout_core(), [0.3, 0.7])
    mapped = wc.DelaySystem(_fanout_core(), [0.3, 0.7],
                            entry_map=[[1.0], [1.0]])
    assert mapped.entry_map.shape == (2, 1) and plain.entry_map is None
    for kw in ({}, {"fixed_step": 0.05}):
        a = wc.simulate(plain, T, history=1.0, **kw)
        b = wc.simulate(mapped, T, history=1.0, **kw)
        # the same pieces up to rounding (a quartic through five points of
        # the quartic dense output is that quartic)
        assert np.max(np.abs(a.outputs - b.outputs)) < 1e-12
    net = wc.consensus_network(wc.ring_graph(5), delays=0.4)
    assert net.vectorised().entry_map is not None


def test_entry_map_that_is_not_a_selection():
    # z = [2 x, -x]: the mapped pieces (a product, not an index) match the
    # pieces through evaluated outputs
    core = ct.nlsys(lambda t, x, u, p: -x + 0.3 * u[0] - 0.2 * u[1],
                    lambda t, x, u, p: np.array([x[0], 2 * x[0], -x[0]]),
                    inputs=2, outputs=3, states=1, name="scaled")
    T = np.linspace(0, 4, 41)
    plain = wc.DelaySystem(core, [0.3, 0.7])
    mapped = wc.DelaySystem(core, [0.3, 0.7], entry_map=[[2.0], [-1.0]])
    a = wc.simulate(plain, T, history=1.0)
    b = wc.simulate(mapped, T, history=1.0)
    assert np.max(np.abs(a.outputs - b.outputs)) < 1e-12


@pytest.mark.parametrize("M, exc, match", [
    ([[1.0, 0.0]], ValueError, r"needs \(2, 1\)"),
    ([["a"], ["b"]], TypeError, "numeric"),
    ([[np.inf], [1.0]], ValueError, "not finite"),
])
def test_entry_map_is_checked(M, exc, match):
    with pytest.raises(exc, match=match):
        wc.DelaySystem(_fanout_core(), [0.3, 0.7], entry_map=M)


def test_wrong_entry_map_is_an_error_not_a_wrong_answer():
    wrong = wc.DelaySystem(_fanout_core(), [0.3, 0.7],
                           entry_map=[[1.0], [2.0]])
    with pytest.raises(ValueError, match="channel 1's entry is 1"):
        wc.simulate(wrong, np.linspace(0, 1, 11), history=1.0)


def test_entry_map_on_a_neutral_core_is_refused():
    core = ct.nlsys(lambda t, x, u, p: -x + u[0],
                    lambda t, x, u, p: np.array([x[0], x[0] + 0.5 * u[0]]),
                    inputs=1, outputs=2, states=1, name="refl")
    sys_ = wc.DelaySystem(core, [0.3], entry_map=[[1.0]])
    with pytest.raises(ValueError, match="depend on the delayed values"):
        wc.simulate(sys_, np.linspace(0, 1, 11), history=1.0)


def test_declarations_survive_new_delays():
    s = wc.DelaySystem(_fanout_core(), [0.3, 0.7], shared_entries=[0, 0],
                       entry_map=[[1.0], [1.0]])
    t = s.with_delays([0.4, 0.5])
    np.testing.assert_array_equal(t.shared_entries, [0, 0])
    assert (t.entry_map != s.entry_map).nnz == 0
    np.testing.assert_array_equal(t.delays, [0.4, 0.5])


def test_set_labels_names_signals_like_python_control():
    from wavecontrol.core.delaysys import set_labels
    a = ct.nlsys(lambda t, x, u, p: -x, lambda t, x, u, p: x, states=2,
                 inputs=2, outputs=2)
    b = ct.nlsys(lambda t, x, u, p: -x, lambda t, x, u, p: x,
                 states=["p", "q"], inputs=["r", "s"], outputs=["y", "z"])
    set_labels(a, ["r", "s"], ["y", "z"], ["p", "q"])
    for kind in ("input", "output", "state"):
        assert getattr(a, f"{kind}_index") == getattr(b, f"{kind}_index")
        assert getattr(a, f"n{kind}s") == getattr(b, f"n{kind}s")
    with pytest.raises(ValueError, match="'a.b'"):
        set_labels(a, inputs=["a.b", "c"])
    with pytest.raises(TypeError, match="strings"):
        set_labels(a, outputs=["y", 3])


# --------------------------------------------------------------------------
# changing delays: read-only attribute, zero delays as direct connections
# --------------------------------------------------------------------------
def test_setting_delays_points_to_with_delays():
    P = wc.tf(1, [1, 1], input_delay=1, name="P")
    with pytest.raises(AttributeError, match=r"'P' are read-only.*"
                       r"with_delays\(values\)"):
        P.delays = [2.0]
    np.testing.assert_array_equal(P.delays, [1.0])


def test_zero_delay_is_the_delay_free_loop():
    P = wc.tf(1, [1, 1], input_delay=1)
    T = wc.feedback(2 * P, 1)
    T0 = T.with_delays([0])
    assert T0.nchannels == 0
    w = np.logspace(-2, 2, 30)
    ref = ct.feedback(2 * ct.tf(1, [1, 1]), 1)          # 2 / (s + 3)
    np.testing.assert_allclose(wc.frequency_response(T0, w).frdata[0, 0],
                               ref(1j * w), rtol=1e-12)
    np.testing.assert_array_equal(T.delays, [1.0])      # T unchanged
    t = np.linspace(0, 5, 11)
    y = wc.step_response(T0, t).outputs
    np.testing.assert_allclose(np.squeeze(y), 2 / 3 * (1 - np.exp(-3 * t)),
                               atol=1e-6)


def test_some_zero_delays_keep_the_others():
    s = wc.tf("s")
    G = np.exp(-0.5 * s) / (s + 1) + np.exp(-2 * s) / (s + 2)
    assert G.nchannels == 2
    k = int(np.argmax(G.delays))                # the 2 s channel
    tau = np.array(G.delays)
    tau[1 - k] = 0.0
    G0 = G.with_delays(tau)
    assert G0.nchannels == 1 and G0.delays[0] == 2.0
    S = 1j * np.logspace(-2, 1, 20)
    want = 1 / (S + 1) + np.exp(-2 * S) / (S + 2)
    np.testing.assert_allclose(wc.frequency_response(
        G0, S.imag).frdata[0, 0], want, rtol=1e-12)


def test_zero_delay_in_a_loop_of_gain_one_is_refused():
    T = wc.feedback(wc.delay(1), 1, sign=1)          # y = u + y(t - 1)
    with pytest.raises(ValueError, match="ill-posed algebraic loop"):
        T.with_delays([0])


def test_with_delays_error_paths():
    P = wc.tf(1, [1, 1], input_delay=1, name="P")
    with pytest.raises(ValueError, match="'P' has 1 channels; got 2"):
        P.with_delays([1, 2])
    with pytest.raises(ValueError, match="not non-negative"):
        P.with_delays([-1])
    with pytest.raises(ValueError, match="not finite"):
        P.with_delays([np.nan])
    with pytest.raises(TypeError):
        P.with_delays(["a"])


def _named_pair(nd=4):
    """A core with deferred channel names and python-control's own core
    with the same names given in full."""
    from wavecontrol.core.join import name_core_deferred
    f = (lambda t, x, u, p: -x)
    g = (lambda t, x, u, p: np.concatenate([x, u[1:1 + nd]]))
    lazy = ct.nlsys(f, g, states=0, inputs=0, outputs=0, name="lazy")
    name_core_deferred(lazy, ["r"], ["y0", "y1"], ["p", "q"], nd)
    full = ct.nlsys(f, g, states=["p", "q"],
                    inputs=["r"] + [f"w$[{k}]" for k in range(nd)],
                    outputs=["y0", "y1"] + [f"z$[{k}]" for k in range(nd)],
                    name="full")
    return lazy, full


def test_deferred_channel_names_are_python_controls_when_asked_for():
    import copy
    import pickle
    from wavecontrol.core.join import DeferredNames, deferred_channels
    lazy, full = _named_pair()
    assert type(lazy) is ct.NonlinearIOSystem
    assert (lazy.ninputs, lazy.noutputs, lazy.nstates) == (5, 6, 2)
    assert deferred_channels(lazy, 4) == (["r"], ["y0", "y1"])
    assert deferred_channels(lazy, 3) is None
    assert deferred_channels(full, 4) is None
    # a DelaySystem around it keeps the names deferred, and names its own
    # signals as around the fully named core; so do copies
    a = wc.DelaySystem(lazy, [0.5, 1.0, 1.5, 2.0])
    b = wc.DelaySystem(full, [0.5, 1.0, 1.5, 2.0])
    assert deferred_channels(a.core, 4) is not None
    for kind in ("input", "output", "state"):
        assert getattr(a, f"{kind}_labels") == getattr(b, f"{kind}_labels")
    twin = copy.deepcopy(lazy)
    assert deferred_channels(twin, 4) is not None
    # read: python-control's dictionaries, and its lookups
    for core in (lazy, twin):
        for kind in ("input", "output", "state"):
            assert getattr(core, f"{kind}_index") == \
                getattr(full, f"{kind}_index")
        assert core.find_input("w$[2]") == 3
        assert core.find_outputs("z$[1:3]") == [3, 4]
        assert deferred_channels(core, 4) is None          # filled now
    # every kind of read fills it first
    reads = [len, list, dict, lambda d: "w$[3]" in d, lambda d: d["w$[0]"],
             lambda d: d.get("r"), lambda d: list(d.items()), repr,
             lambda d: d == {}, lambda d: d.copy(), lambda d: {**d},
             lambda d: pickle.loads(pickle.dumps(d))]
    ref = full.input_index
    for read in reads:
        got = read(DeferredNames(["r"], "w$", 4))
        assert got == read(dict(ref)), read
    d = DeferredNames(["r"], "w$", 4)
    d["extra"] = 9
    assert dict(d) == {**ref, "extra": 9}
    # set: the given names replace the deferred ones
    lazy, _ = _named_pair()
    lazy.set_inputs(["a", "b", "c", "d", "e"])
    assert lazy.input_labels == ["a", "b", "c", "d", "e"]
    assert deferred_channels(lazy, 4) is None
    # and a DelaySystem renames the channels of a copy, as for any core
    c = wc.DelaySystem(lazy, [1.0] * 4)
    assert c.core.input_labels == ["a"] + [f"w$[{k}]" for k in range(4)]
    assert c.input_labels == ["a"]
    assert lazy.input_labels == ["a", "b", "c", "d", "e"]


def test_deferred_channel_names_refuse_bad_input():
    from wavecontrol.core.join import name_core_deferred
    lazy, _ = _named_pair()
    for bad in (-1, 2.5, True, "3"):
        with pytest.raises(ValueError, match="nchannels must be a whole "
                                             "number >= 0"):
            name_core_deferred(lazy, [], [], [], bad)
    with pytest.raises(ValueError, match="'a.b'"):
        name_core_deferred(lazy, ["a.b"], [], [], 2)
